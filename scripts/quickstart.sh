#!/usr/bin/env bash
# Installs what is missing, builds, runs the default real scene (the pan-Arctic 2024 hindcast,
# experiments/scenes/arctic-2024.toml) and its buoy-validation report, and prints where the outputs are.
#
#   SEAICE_DAYS=244 bash scripts/quickstart.sh   # the full Jan-Sep 2024 run (docs/arctic.md: wall time)
#   SEAICE_SCENE=experiments/scenes/hunke2001-box.toml bash scripts/quickstart.sh   # another scene
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
# Only the program (about 2 minutes on 2 cores from a fresh clone); the tests and benchmarks are
# built by scripts/test.sh (about 4 minutes for everything from a fresh clone).
bash "$root/scripts/build.sh" --target seaice
seaice="$root/build/bin/seaice"
scene="${SEAICE_SCENE:-$root/experiments/scenes/arctic-2024.toml}"
days="${SEAICE_DAYS:-10}"
name="$(basename "$scene" .toml)"
out="${SEAICE_OUTPUT:-$root/runs/$name}"

echo "== running $name for $days days into $out"
"$seaice" run "$scene" --output "$out/model" --days "$days"

buoys="${SEAICE_BUOYS:-$root/../shared/data/iabp-2024}"
[ -d "$buoys" ] || buoys="$root/data/iabp-2024-6h"  # the 6-hourly subset shipped in data/
if [ "$name" = "arctic-2024" ] && [ -d "$buoys" ]; then
  echo "== free-drift baseline (the same scene, rheology off)"
  "$seaice" run "$scene" --output "$out/free-drift" --days "$days" --set physics.rheology=none -q
  echo "== validation against the IABP 2024 buoys"
  "$seaice" validate --run "$out/model" --free-drift-run "$out/free-drift" --buoys "$buoys" \
    --output "$out/validation"
elif [ "$name" = "arctic-2024" ]; then
  echo "(no buoy data at $buoys: validation skipped; set SEAICE_BUOYS to the IABP 2024 folder)"
fi
if [ -f "$root/experiments/scripts/plot_run.py" ]; then
  echo "== figures"
  /usr/bin/python3 "$root/experiments/scripts/plot_run.py" "$out/model" || echo "(figures failed; see above)"
fi

echo
echo "Outputs of $name:"
echo "  model run:   $out/model  (cells.nc, summary.json, scene.toml, restart_*.nc, figures/)"
[ -d "$out/validation" ] && echo "  validation:  $out/validation  (report.md, metrics.json, qc.json, figures/)"
exit 0
