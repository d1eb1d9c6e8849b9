#!/bin/sh
# The speed-accuracy study (docs/speed-accuracy.md): every numerical choice of members.csv as one
# `seaice sweep` of the 2024 scene, validated against the buoys, then each member's cell
# trajectories against the reference member (row 0: the explicit RKF45 solver at the paper's
# tolerances, with the default energy-consistent force) after 10 days (and 30 with DAYS=30), cost
# against error, and the Pareto plot. From the repository root, after building:
#
#   experiments/speed-accuracy/run.sh [DAYS]        (default 10; about 4 minutes on 2 cores, the
#                                                    reference member 222 s of it)
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024, else
# data/iabp-2024-6h), OUT (default runs/speed-accuracy), THREADS (members at once, default 2),
# MEMBERS (default experiments/speed-accuracy/members.csv; its first row is the reference), REPORT
# and FIGURE (default docs/speed-accuracy/results.md and docs/figures/speed_accuracy.png). The
# explicit integrators' supplement (rk2, rk4 against RKF45; hours for 30 days) is
#
#   MEMBERS=experiments/speed-accuracy/members-integrators.csv OUT=runs/speed-accuracy-integrators \
#   REPORT=docs/speed-accuracy/integrators.md \
#   FIGURE=docs/figures/speed_accuracy_integrators.png experiments/speed-accuracy/run.sh 10
set -eu
DAYS=${1:-10}
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
[ -d "$BUOYS" ] || BUOYS=data/iabp-2024-6h
OUT=${OUT:-runs/speed-accuracy}
THREADS=${THREADS:-2}
MEMBERS=${MEMBERS:-experiments/speed-accuracy/members.csv}
REPORT=${REPORT:-docs/speed-accuracy/results.md}
FIGURE=${FIGURE:-docs/figures/speed_accuracy.png}
start=$(date +%s)
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$SEAICE" sweep experiments/scenes/arctic-2024.toml \
  --members "$MEMBERS" --days "$DAYS" \
  --validate-buoys "$BUOYS" --threads "$THREADS" --model-threads 1 --output "$OUT"
end=$(date +%s)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/speed-accuracy/analyse.py "$OUT" --days "$DAYS" \
  --wall-seconds $((end - start)) --load-before "$load_before" --load-after "$load_after" \
  --threads "$THREADS" --figure "$FIGURE" \
  --output "$REPORT"
