#!/bin/sh
# The ensemble filter over the 2024 season against the cycled analysis (docs/ensemble.md; report
# docs/ensemble/season.md): experiments/scenes/arctic-2024.toml for the whole scene (244 days), the
# hourly IABP buoys, half of them used (--split 1/2 by id):
#
#   seaice assimilate --method letkf --members MEMBERS --split 1/2   (OUT/letkf)
#   seaice assimilate --method analysis --split 1/2                   (OUT/analysis)
#
# then season_report.py's tables: per month, the daily-velocity RMS at the withheld half of the free
# run, the ensemble-mean run and the deterministic analysis, and the ensemble forecast's
# spread-skill ratio at the withheld buoys; the cost.
#
# From the repository root, after building. The ensemble's members run THREADS at a time (2, the
# machine's cores; the deterministic analysis on one thread). The time it takes is on the report.
#
#   sh experiments/ensemble/season.sh
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/ensemble-season), REPORT (default docs/ensemble/season.md), MEMBERS (20), DAYS
# (default: the scene's), THREADS (2), SETS (more options for the ensemble, e.g. "--set KEY=VALUE"),
# METHODS (default "letkf analysis": the runs made; the report reads the others from OUT as they
# are, e.g. METHODS=analysis after a change of the deterministic analysis alone).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/ensemble-season}
REPORT=${REPORT:-docs/ensemble/season.md}
MEMBERS=${MEMBERS:-20}
DAYS=${DAYS:-}
THREADS=${THREADS:-2}
SETS=${SETS:-}
METHODS=${METHODS:-letkf analysis}
SCENE=experiments/scenes/arctic-2024.toml
days_option=""
[ -n "$DAYS" ] && days_option="--days $DAYS"
mkdir -p "$OUT" "$(dirname "$REPORT")"
touch "$OUT/commands.txt"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for method in $METHODS; do
  members_option="--threads 1"
  [ "$method" = letkf ] && members_option="--members $MEMBERS --threads $THREADS $SETS"
  # The method's command replaces its line, the others' stay.
  grep -v -e "--method $method " "$OUT/commands.txt" > "$OUT/commands.tmp" || true
  echo "seaice assimilate $SCENE --buoys $BUOYS $days_option --split 1/2 --method $method" \
    "$members_option --output $OUT/$method" >> "$OUT/commands.tmp"
  sort -r "$OUT/commands.tmp" > "$OUT/commands.txt"  # letkf before analysis
  rm -f "$OUT/commands.tmp"
  # shellcheck disable=SC2086 # the options are lists of arguments
  OMP_WAIT_POLICY=passive "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" $days_option \
    --split 1/2 --method "$method" $members_option --quiet --output "$OUT/$method"
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/ensemble/season_report.py --out "$OUT" --report "$REPORT" \
  --load "$load_before" "$load_after" --commands "$OUT/commands.txt"
echo "report: $REPORT"
