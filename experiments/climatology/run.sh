#!/usr/bin/env bash
# The climatology study (issue "Experiments"): a climatological year forced by the FNOC monthly
# winds averaged per calendar month over 1980-1990 (make_fnoc_climatology.py; the scene
# experiments/scenes/arctic-fnoc-climatology.toml otherwise, which alone runs the actual months of
# 1985), its monthly mean drift against the NSIDC-0116 monthly motion climatology, figures and
# table into docs/climatology/.
#   bash experiments/climatology/run.sh [DAYS]      (default 365; about 2 minutes on 2 cores)
# Needs a build (bash scripts/build.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
days="${1:-365}"
work="${SEAICE_WORK:-$root/build/experiments/climatology}"
out="$root/docs/climatology"
mkdir -p "$work" "$out"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s)
/usr/bin/python3 "$root/experiments/climatology/make_fnoc_climatology.py" "$work/fnoc_climatology.nc"
"$root/build/bin/seaice" run "$root/experiments/scenes/arctic-fnoc-climatology.toml" \
  --output "$work/run" --days "$days" --threads 2 \
  --set "forcing.wind.file=\"$work/fnoc_climatology.nc\""
run_end=$(date +%s)
"$root/build/bin/seaice" compare-climatology --run "$work/run" --output "$work/comparison"
end=$(date +%s)
header="Run of $days days on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), \
load average before the run $load_before; model run $((run_end - start)) s, \
comparison $((end - run_end)) s, load average after $(cut -d' ' -f1-3 /proc/loadavg). Made by \
experiments/climatology/run.sh at commit $(git -C "$root" rev-parse --short HEAD) on $(date -u +%Y-%m-%d)."
/usr/bin/python3 "$root/experiments/climatology/figures.py" "$work/comparison" --output "$out" \
  --header "$header"
# The comparison's paths relative to the repository (the page names no machine's folders).
/usr/bin/python3 - "$work/comparison/climatology.json" "$out/climatology.json" "$root" <<'PY'
import sys
src, dst, root = sys.argv[1:]
text = open(src).read().replace(root.rstrip("/") + "/", "")
open(dst, "w").write(text)
PY
echo "results in $out (results.md, monthly_skill.png, drift_maps.png, climatology.json)"
