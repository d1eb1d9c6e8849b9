#!/bin/sh
# The Google Benchmark programs (benchmarks/): the momentum equation's right-hand side and one
# model full step against the number of cells and threads (rhs_benchmark), the engine calls on the
# Arctic scene (engine_benchmark), and the numerical kit: neighbour lists, Voronoi areas, kernels
# (numerics_benchmark). Each writes JSON into OUT; table.py writes docs/benchmarks.md from them with
# the commit and the load. From the repository root, after `bash scripts/build.sh` (which builds the
# benchmarks); about 5 minutes on 2 cores.
#
#   experiments/benchmarks/run.sh
#
# Environment: BIN (default build/bin), OUT (default runs/benchmarks), REPORT (default
# docs/benchmarks.md), MIN_TIME (seconds per benchmark, default 0.5).
set -eu
BIN=${BIN:-build/bin}
OUT=${OUT:-runs/benchmarks}
REPORT=${REPORT:-docs/benchmarks.md}
MIN_TIME=${MIN_TIME:-0.5}
mkdir -p "$OUT"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date +%s)
for program in numerics_benchmark rhs_benchmark engine_benchmark; do
  [ -x "$BIN/$program" ] || { echo "no $BIN/$program: build with bash scripts/build.sh" >&2; exit 1; }
  "$BIN/$program" --benchmark_min_time="$MIN_TIME" --benchmark_format=console \
    --benchmark_out="$OUT/$program.json" --benchmark_out_format=json
done
end=$(date +%s)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/benchmarks/table.py "$OUT" --output "$REPORT" \
  --load-before "$load_before" --load-after "$load_after" --wall-seconds $((end - start))
