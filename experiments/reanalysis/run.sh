#!/bin/sh
# The cycled analysis against nudging, the free run and the statistical baselines, at the buoys it
# did not use (docs/assimilation.md, "Cycled analysis"; report docs/assimilation/analysis.md).
# experiments/scenes/arctic-2024.toml from 2024-01-01 for DAYS days (30), the hourly IABP buoys,
# for both halves of the split by id (--split 1/2 and 2/2):
#
#   seaice assimilate --method analysis --split K/2   (OUT/analysis-K, free run in .../free)
#   seaice assimilate --method nudging  --split K/2   (OUT/nudging-K)
#   seaice assimilate --method analysis --mode smoother --split K/2   (OUT/smoother-K)
#
#   seaice forecast --lead-days LEADS --split K/2     (OUT/forecast-K: forecasts of 1 to LEADS days
#                                                      from the analysis at every day)
#
# then `seaice reanalysis --folds FOLDS` (OUT/reanalysis: the analysis with every buoy, and FOLDS
# analyses each withholding one fold of the buoys), and report.py's tables from their
# assimilation.json, forecast.json and reanalysis.json: the daily-velocity RMS at the withheld half
# of the free run, the nudged run, the analysis (the filter) and the smoother, the analysis's one-cycle forecast (observed
# minus forecast displacement over each day, from the previous day's analysis: the filter's
# forecast), the two interpolation baselines on the same buoy-days, per month and over the run,
# the analysis's covariance diagnostics, and the forecasts' RMS per lead against persistence, the
# free run and climatology (the same buoy-days per lead).
#
# From the repository root, after building. On the project's 2-core machine at load 2 the 30 days
# take about 8 minutes.
#
#   experiments/reanalysis/run.sh
#   DAYS=2 OUT=runs/tmp-analysis REPORT=runs/tmp-analysis/analysis.md experiments/reanalysis/run.sh
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/analysis), REPORT (default docs/assimilation/analysis.md), THREADS (OpenMP threads
# of each model, default 1), DAYS (default 30), LEADS (default 3), FOLDS (default 5; 0 skips the
# reanalysis).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/analysis}
REPORT=${REPORT:-docs/assimilation/analysis.md}
THREADS=${THREADS:-1}
DAYS=${DAYS:-30}
LEADS=${LEADS:-3}
FOLDS=${FOLDS:-5}
SCENE=experiments/scenes/arctic-2024.toml
case "$DAYS" in
  '' | *[!0-9]* | 0) echo "run.sh: DAYS must be a whole number of days >= 1, not '$DAYS'" >&2
    exit 2 ;;
esac
mkdir -p "$OUT" "$(dirname "$REPORT")"
: > "$OUT/commands.txt"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for part in 1 2; do
  for method in analysis nudging; do
    echo "seaice assimilate $SCENE --buoys $BUOYS --days $DAYS --split $part/2 --method $method" \
      "--threads $THREADS --output $OUT/$method-$part" >> "$OUT/commands.txt"
    "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" --split "$part/2" \
      --method "$method" --threads "$THREADS" --output "$OUT/$method-$part"
  done
  echo "seaice assimilate $SCENE --buoys $BUOYS --days $DAYS --split $part/2 --method analysis" \
    "--mode smoother --threads $THREADS --output $OUT/smoother-$part" >> "$OUT/commands.txt"
  "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" --split "$part/2" \
    --method analysis --mode smoother --threads "$THREADS" --output "$OUT/smoother-$part"
  echo "seaice forecast $SCENE --buoys $BUOYS --days $DAYS --lead-days $LEADS --split $part/2" \
    "--threads $THREADS --output $OUT/forecast-$part" >> "$OUT/commands.txt"
  "$SEAICE" forecast "$SCENE" --buoys "$BUOYS" --days "$DAYS" --lead-days "$LEADS" \
    --split "$part/2" --threads "$THREADS" --quiet --output "$OUT/forecast-$part"
done
if [ "$FOLDS" != 0 ]; then
  echo "seaice reanalysis $SCENE --buoys $BUOYS --days $DAYS --folds $FOLDS --threads 2" \
    "--output $OUT/reanalysis" >> "$OUT/commands.txt"
  "$SEAICE" reanalysis "$SCENE" --buoys "$BUOYS" --days "$DAYS" --folds "$FOLDS" --threads 2 \
    --quiet --output "$OUT/reanalysis"
fi
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/reanalysis/report.py --out "$OUT" --report "$REPORT" --days "$DAYS" \
  --load "$load_before" "$load_after" --commands "$OUT/commands.txt"
echo "report: $REPORT"
