#!/bin/sh
# The ensemble filter against the deterministic cycled analysis on real buoys (docs/ensemble.md;
# report docs/ensemble/january.md): experiments/scenes/arctic-2024.toml from 2024-01-01 for DAYS
# days (30), the hourly IABP buoys, both halves of the split by id (--split 1/2 and 2/2):
#
#   seaice assimilate --method letkf --members MEMBERS --split K/2   (OUT/letkf-K)
#   seaice assimilate --method analysis --split K/2                   (OUT/analysis-K)
#
# then report.py's table (and figures.py's january.png of split 2/2 beside the report): the
# daily-velocity RMS at the withheld half of the free run, the
# ensemble-mean run, the deterministic analysis and the two statistical baselines on the same
# buoy-days; the ensemble's spread-skill ratios at the used and withheld buoys, the analysed
# parameters, and the cost.
#
# From the repository root, after building. On the project's 2-core machine at load 2 the default
# (30 days, 20 members) takes about 12 minutes.
#
#   sh experiments/ensemble/january.sh
#   DAYS=3 MEMBERS=6 OUT=runs/tmp-letkf REPORT=runs/tmp-letkf/january.md sh experiments/ensemble/january.sh
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/ensemble), REPORT (default docs/ensemble/january.md), DAYS (30), MEMBERS (20),
# SETS (extra --set arguments for the ensemble runs, e.g. "--set ensemble.wind_sd_m_per_s=1"),
# METHODS (default "letkf analysis": the runs made; the report reads the others from OUT as they
# are, e.g. METHODS=analysis after a change of the deterministic analysis alone; METHODS=none:
# the report alone).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/ensemble}
REPORT=${REPORT:-docs/ensemble/january.md}
DAYS=${DAYS:-30}
MEMBERS=${MEMBERS:-20}
SETS=${SETS:-}
METHODS=${METHODS:-letkf analysis}
SCENE=experiments/scenes/arctic-2024.toml
case "$DAYS" in
  '' | *[!0-9]* | 0) echo "january.sh: DAYS must be a whole number of days >= 1, not '$DAYS'" >&2
    exit 2 ;;
esac
mkdir -p "$OUT" "$(dirname "$REPORT")"
touch "$OUT/commands.txt"
# A method's command replaces its line of commands.txt, with the commit it ran at; the others'
# stay.
commit=$(git rev-parse --short HEAD)
record() {
  { grep -v -e "--output $OUT/$1  #" "$OUT/commands.txt" || true
    echo "$2 --output $OUT/$1  # at commit $commit"; } | sort > "$OUT/commands.tmp"
  mv "$OUT/commands.tmp" "$OUT/commands.txt"
}
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for part in 1 2; do
  case " $METHODS " in *" letkf "*)
    record "letkf-$part" "seaice assimilate $SCENE --buoys $BUOYS --days $DAYS --split $part/2 \
--method letkf --members $MEMBERS $SETS"
    # shellcheck disable=SC2086 # SETS is a list of arguments
    OMP_WAIT_POLICY=passive "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" \
      --split "$part/2" --method letkf --members "$MEMBERS" $SETS --threads 1 --quiet \
      --output "$OUT/letkf-$part" ;;
  esac
  case " $METHODS " in *" analysis "*)
    record "analysis-$part" "seaice assimilate $SCENE --buoys $BUOYS --days $DAYS --split \
$part/2 --method analysis --threads 1"
    OMP_WAIT_POLICY=passive "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" \
      --split "$part/2" --method analysis --threads 1 --quiet --output "$OUT/analysis-$part" ;;
  esac
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 experiments/ensemble/report.py --out "$OUT" --report "$REPORT" \
  --load "$load_before" "$load_after" --commands "$OUT/commands.txt"
/usr/bin/python3 experiments/ensemble/figures.py "$OUT/letkf-2/assimilation.json" \
  "$(dirname "$REPORT")/january.png"
echo "report: $REPORT"
