#!/bin/sh
# Calibrate on one period, score on another (docs/estimation.md, "Calibrated on winter, scored on
# spring and summer"): C_a, alpha and P* estimated from January-February 2024 at half the public
# buoys (--split 1/2, 60 days, 5-day windows), then the free run of the whole season with those
# parameters and with the defaults (and with the 30-day January estimate of C_a and alpha,
# experiments/assimilation/estimate-2024.sh), all scored over March-August on the same buoy-days at
# every public buoy and at the half the estimation did not use, beside the in-sample linear
# geostrophic baseline. From the repository root, after building; about 35 minutes on 2 cores (the
# estimation 28 of them).
#
#   experiments/assimilation/calibrate.sh [DAYS]
#
# DAYS (default 60, January-February): the calibration period from 1 January. The reduced version,
# `calibrate.sh 30` (January alone), estimates on runs half as long (not timed).
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/calibrate), REPORT (default docs/estimation/calibration.md), THREADS (default 2),
# JANUARY (the January estimate's estimate.json, default runs/estimate-2024/estimate.json; its
# free run is left out when the file is missing).
set -eu
DAYS=${1:-60}
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/calibrate}
REPORT=${REPORT:-docs/estimation/calibration.md}
THREADS=${THREADS:-2}
JANUARY=${JANUARY:-runs/estimate-2024/estimate.json}
SCENE=experiments/scenes/arctic-2024.toml
KEYS=physics.air_drag_coefficient,physics.air_turning_angle_deg,physics.ice_strength_pstar
mkdir -p "$OUT" "$(dirname "$REPORT")"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$SEAICE" estimate "$SCENE" --buoys "$BUOYS" --params "$KEYS" --split 1/2 --days "$DAYS" \
  --window-days 5 --max-iterations 30 --threads "$THREADS" --output "$OUT/estimate"
# The estimate's parameters as --set options.
settings() {
  /usr/bin/python3 -c "
import json, sys
p = json.load(open(sys.argv[1]))['parameters']
print(' '.join('--set %s=%.17g' % (k, v['estimate']) for k, v in p.items()))" "$1"
}
"$SEAICE" run "$SCENE" --output "$OUT/calibrated" --threads "$THREADS" -q \
  $(settings "$OUT/estimate/estimate.json")
runs="--run $OUT/calibrated"
# The 30-day January estimate of C_a and alpha (experiments/assimilation/estimate-2024.sh), when
# it has been run: its own split of the 6-hourly subset, so its "withheld" row is not withheld.
if [ -f "$JANUARY" ]; then
  "$SEAICE" run "$SCENE" --output "$OUT/january-estimate" --threads "$THREADS" -q \
    $(settings "$JANUARY")
  runs="$runs --run $OUT/january-estimate"
fi
"$SEAICE" run "$SCENE" --output "$OUT/default" --threads "$THREADS" -q
for part in all withheld; do
  split=""
  [ "$part" = withheld ] && split="--split 2/2"
  "$SEAICE" validate $runs --run "$OUT/default" --buoys "$BUOYS" \
    --from 2024-03-01 --to 2024-08-31 $split --output "$OUT/validation-$part"
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 - "$OUT" "$REPORT" "$load_before" "$load_after" "$THREADS" "$DAYS" <<'PY'
import datetime, json, subprocess, sys
out, report, before, after, threads, days = sys.argv[1:]
last = datetime.date(2024, 1, 1) + datetime.timedelta(days=int(days) - 1)
period = f"1 January to {last.day} {last.strftime('%B')} 2024"
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
e = json.load(open(f"{out}/estimate/estimate.json"))
with open(report, "w") as f:
    f.write(f"# Calibrated on {period}, scored on March-August\n\n")
    f.write(f"`experiments/assimilation/calibrate.sh` at commit {commit}, {threads} threads, load "
            f"{before} before and {after} after.\n\n## The estimate ({days} days, half the buoys)\n\n")
    f.write(f"Ceres: {e['termination']} ({e['iterations']} iterations, {e['model_runs']} runs, "
            f"{e['wall_seconds']:.0f} s); converged: {e['converged']}.\n\n")
    f.write("| parameter | default | estimate | formal sd | clustered sd |\n|---|---:|---:|---:|---:|\n")
    for k, v in e["parameters"].items():
        f.write(f"| {k} | {v['initial']:.6g} | {v['estimate']:.6g} | {v['std_error']:.3g} | "
                f"{v['std_error_clustered']:.3g} |\n")
    val = e["validation"]
    f.write(f"\nIn sample ({period}): RMS at the used buoys "
            f"{val['used']['initial']['rms_vector_difference_m_per_s']:.4f} -> "
            f"{val['used']['estimated']['rms_vector_difference_m_per_s']:.4f} m/s, at the withheld "
            f"{val['withheld']['initial']['rms_vector_difference_m_per_s']:.4f} -> "
            f"{val['withheld']['estimated']['rms_vector_difference_m_per_s']:.4f} m/s.\n\n")
    f.write("## March-August, free runs from 1 January\n\n| buoys | run | n | speed bias | angle "
            "bias (deg) | RMS (m/s) | vector correlation | median R^2 |\n"
            "|---|---|---:|---:|---:|---:|---:|---:|\n")
    for part in ("all", "withheld"):
        m = json.load(open(f"{out}/validation-{part}/metrics.json"))
        rows = [(r["run"].split("/")[-1], r) for r in m["runs"]]
        rows.append(("linear geostrophic (in-sample)", m["baselines"]["linear_geostrophic"]))
        for name, r in rows:
            f.write(f"| {part} | {name} | {r['n_observations']} | {r['speed_bias_fraction']:+.3f} | "
                    f"{r['angle_bias_deg']:+.1f} | {r['rms_vector_difference_m_per_s']:.4f} | "
                    f"{r['vector_correlation']:.3f} | {r['median_binned_r2']:.3f} |\n")
print(open(report).read())
PY
