#!/bin/sh
# The speed-accuracy study (issue "Experiments"; docs/speed-accuracy.md): every numerical choice of
# members.csv as one `seaice sweep` of the 2024 scene, validated against the buoys, then each
# member's cell trajectories against the reference member (explicit RKF45 at a tenth of the paper's
# tolerances) after 10 and 30 days, cost against error, and the Pareto plot. From the repository
# root, after building:
#
#   experiments/speed-accuracy/run.sh [DAYS]        (default 30; about 10 minutes on 2 cores)
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024, else
# data/iabp-2024-6h), OUT (default runs/speed-accuracy), THREADS (members at once, default 2).
set -eu
DAYS=${1:-30}
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
[ -d "$BUOYS" ] || BUOYS=data/iabp-2024-6h
OUT=${OUT:-runs/speed-accuracy}
THREADS=${THREADS:-2}
export OMP_WAIT_POLICY=passive
start=$(date +%s)
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$SEAICE" sweep experiments/scenes/arctic-2024.toml \
  --members experiments/speed-accuracy/members.csv --days "$DAYS" \
  --validate-buoys "$BUOYS" --threads "$THREADS" --model-threads 1 --output "$OUT"
end=$(date +%s)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/speed-accuracy/analyse.py "$OUT" --days "$DAYS" \
  --wall-seconds $((end - start)) --load-before "$load_before" --load-after "$load_after" \
  --threads "$THREADS" --figure docs/figures/speed_accuracy.png \
  --output docs/speed-accuracy/results.md
