#!/bin/sh
# The paper's sensitivity study (Tables 2 and 3) on the 2024 scene, as one `seaice sweep`, then
# docs/sensitivity.md from its sweep.csv. From the repository root, after building:
#
#   experiments/sensitivity/run.sh [DAYS [EXPLICIT_DAYS]]
#
# DAYS (default 244, the whole 2024 season; about 7 minutes on 2 cores): the mEVP members of
# members.csv; EXPLICIT_DAYS
# (default 5; 0 skips them): the explicit-solver members of members-explicit.csv (the e_u rows).
#
# Environment: SEAICE (the program, default build/bin/seaice), BUOYS (default
# ../shared/data/iabp-2024, else data/iabp-2024-6h), OUT (default runs/sensitivity), THREADS
# (members at once, default 2), MPIRUN (e.g. "mpirun -np 2" to spread members over ranks instead),
# BASE (KEY=VALUE settings, space-separated, added to every member: the tables for another model
# setting, written to REPORT and FIGURE instead of docs/sensitivity.md and its figure; the paper's
# discussion is then left out), e.g. the paper's centred stress differences:
#
#   BASE="numerics.stress_divergence=centred numerics.free_edge_pressure=false" \
#   OUT=runs/sensitivity-centred REPORT=runs/sensitivity-centred.md \
#   FIGURE=runs/sensitivity_centred.png experiments/sensitivity/run.sh 60 0
set -eu
DAYS=${1:-244}
EXPLICIT_DAYS=${2:-5}
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
[ -d "$BUOYS" ] || BUOYS=data/iabp-2024-6h
OUT=${OUT:-runs/sensitivity}
THREADS=${THREADS:-2}
MPIRUN=${MPIRUN:-}
BASE=${BASE:-}
REPORT=${REPORT:-docs/sensitivity.md}
FIGURE=${FIGURE:-docs/figures/sensitivity.png}
MEMBERS=experiments/sensitivity/members.csv
BASE_ARGS=""
DISCUSSION=""
if [ -n "$BASE" ]; then
  # members.csv with one column per base key, set on every member row.
  mkdir -p "$OUT"
  MEMBERS="$OUT/members-with-base.csv"
  /usr/bin/python3 - "$BASE" experiments/sensitivity/members.csv "$MEMBERS" <<'PY'
import sys
base = [item.split("=", 1) for item in sys.argv[1].split()]
lines = [l.rstrip("\n") for l in open(sys.argv[2]) if not l.startswith("#")]
with open(sys.argv[3], "w") as out:
    out.write(lines[0] + "".join("," + k for k, _ in base) + "\n")
    for line in lines[1:]:
        out.write(line + "".join("," + v for _, v in base) + "\n")
PY
  for item in $BASE; do BASE_ARGS="$BASE_ARGS --base $item"; done
  DISCUSSION="--discussion /nonexistent"
fi
start=$(date +%s)
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
$MPIRUN "$SEAICE" sweep experiments/scenes/arctic-2024.toml \
  --members "$MEMBERS" --days "$DAYS" \
  --validate-buoys "$BUOYS" --threads "$THREADS" --model-threads 1 --output "$OUT"
if [ "$EXPLICIT_DAYS" != 0 ]; then
  $MPIRUN "$SEAICE" sweep experiments/scenes/arctic-2024.toml \
    --members experiments/sensitivity/members-explicit.csv --days "$EXPLICIT_DAYS" \
    --validate-buoys "$BUOYS" --threads "$THREADS" --model-threads 1 --output "$OUT-explicit"
  EXPLICIT="--explicit-csv $OUT-explicit/sweep.csv --explicit-days $EXPLICIT_DAYS"
else
  EXPLICIT=""
fi
end=$(date +%s)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/sensitivity/tables.py "$OUT/sweep.csv" \
  --days "$DAYS" --buoys "$BUOYS" --wall-seconds $((end - start)) \
  --load-before "$load_before" --load-after "$load_after" \
  --threads "$THREADS" --mpirun "$MPIRUN" $EXPLICIT \
  --figure "$FIGURE" --output "$REPORT" $BASE_ARGS $DISCUSSION
