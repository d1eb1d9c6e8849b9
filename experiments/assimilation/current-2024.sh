#!/bin/sh
# The ocean-current correction estimated from the 2024 buoys (docs/current-correction.md, "The
# 2024 buoys"): January 2024, the 6-hourly IABP subset shipped in data/, Gaussian radial basis
# functions 800 km apart over the used buoys' box, 5-day windows, converged (Ceres's default
# limits). Three runs: 10 days from either half of the buoys (--split 1/2 and 2/2, each scored at
# the other half) and 30 days from the first half. From the repository root, after building;
# about 30 minutes on 2 cores.
#
#   experiments/assimilation/current-2024.sh
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default data/iabp-2024-6h), OUT (default
# runs/current-2024), REPORT (default docs/estimation/current-2024.md), THREADS (default 2), RUNS
# (default "10:1 10:2 30:1", DAYS:PART each), REPORT_ONLY (1: write the report from OUT's runs).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-data/iabp-2024-6h}
OUT=${OUT:-runs/current-2024}
REPORT=${REPORT:-docs/estimation/current-2024.md}
THREADS=${THREADS:-2}
RUNS=${RUNS:-10:1 10:2 30:1}
REPORT_ONLY=${REPORT_ONLY:-0}
mkdir -p "$OUT" "$(dirname "$REPORT")"
for run in $RUNS; do
  [ "$REPORT_ONLY" = 1 ] && break
  days=${run%%:*}
  part=${run##*:}
  dir="$OUT/days$days-split$part"
  before=$(cut -d' ' -f1-3 /proc/loadavg)
  "$SEAICE" estimate experiments/scenes/arctic-2024.toml --buoys "$BUOYS" --current-correction \
    --correction-spacing-km 800 --split "$part/2" --days "$days" --window-days 5 \
    --threads "$THREADS" --output "$dir"
  after=$(cut -d' ' -f1-3 /proc/loadavg)
  printf '%s\n%s\n' "$before" "$after" > "$dir/load.txt"
done
/usr/bin/python3 - "$OUT" "$REPORT" "$THREADS" "$BUOYS" "$RUNS" <<'PY'
import json, math, subprocess, sys
out, report, threads, buoys, runs = sys.argv[1:]
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
results = []
for run in runs.split():
    days, part = run.split(":")
    d = f"{out}/days{days}-split{part}"
    e = json.load(open(f"{d}/estimate.json"))
    before, after = open(f"{d}/load.txt").read().split("\n")[:2]
    results.append((int(days), int(part), e, before, after))
with open(report, "w") as f:
    f.write("# An ocean-current correction from the 2024 buoys\n\n")
    f.write(f"`experiments/assimilation/current-2024.sh` at commit {commit}, {threads} threads, "
            f"buoys `{buoys}`: `seaice estimate experiments/scenes/arctic-2024.toml "
            f"--current-correction --correction-spacing-km 800 --split K/2 --days D "
            f"--window-days 5` from 1 January 2024, each run scored at the other half of the "
            f"buoys (daily velocities of `seaice validate`). The method, the settings and what "
            f"the field can and cannot say: `docs/current-correction.md`.\n\n")
    f.write("| days | split | used, withheld buoys | coefficients | residuals | Ceres | converged "
            "| iterations, runs | wall (load before, after) |\n"
            "|---:|---|---:|---:|---:|---|---|---:|---:|\n")
    for days, part, e, before, after in results:
        g = e["current_correction"]["grid"]
        f.write(f"| {days} | {part}/2 | {e['buoys_used']['count'] if isinstance(e['buoys_used'], dict) else len(e['buoys_used'])}, "
                f"{e['buoys_withheld']['count'] if isinstance(e['buoys_withheld'], dict) else len(e['buoys_withheld'])} | "
                f"{2 * g['nx'] * g['ny']} ({g['nx']} x {g['ny']} centres) | {e['residuals']} | "
                f"{e['termination'].split('.')[0]} | {e['converged']} | "
                f"{e['iterations']}, {e['model_runs']} | {e['wall_seconds']:.0f} s ({before}; {after}) |\n")
    f.write("\n| days | split | buoys | n | run | speed bias | angle bias (deg) | RMS (m/s) | "
            "vector correlation |\n|---:|---|---|---:|---|---:|---:|---:|---:|\n")
    for days, part, e, _, _ in results:
        for which in ("used", "withheld"):
            v = e["validation"][which]
            for name in ("initial", "estimated"):
                r = v[name]
                f.write(f"| {days} | {part}/2 | {which} | {v['n_observations']} | {name} | "
                        f"{r['speed_bias_fraction']:+.3f} | {r['angle_bias_deg']:+.1f} | "
                        f"{r['rms_vector_difference_m_per_s']:.4f} | {r['vector_correlation']:.3f} |\n")
            f.write(f"| {days} | {part}/2 | {which} | | reduction | | | "
                    f"{v['rms_reduction_fraction'] * 100:.1f}% | |\n")
    f.write("\nThe estimated field at the centres (east, north; m/s), with the standard error of "
            "the east coefficient clustered by trajectory (the one to quote: "
            "`uncertainty.warnings` of `estimate.json`); the field RMS over the centres in the "
            "last row.\n\n")
    head = "| centre | lon, lat |" + "".join(f" {d} d, {p}/2 |" for d, p, *_ in results)
    f.write(head + "\n|---|---|" + "---|" * len(results) + "\n")
    grids = [r[2]["current_correction"] for r in results]
    # The grids cover each run's used buoys' box: the same centres where the boxes agree to a
    # tenth of the spacing.
    spacing = 800e3
    shift = max(max(abs(c["grid"][k] - grids[0]["grid"][k]) for k in
                    ("x_min_m", "x_max_m", "y_min_m", "y_max_m")) for c in grids)
    same = (len({(c["grid"]["nx"], c["grid"]["ny"]) for c in grids}) == 1
            and shift < 0.1 * spacing)
    for k, node in enumerate(grids[0]["nodes"]):
        row = f"| {k} | {abs(node['lon_deg']):.1f} {'E' if node['lon_deg'] >= 0 else 'W'}, {node['lat_deg']:.1f} N |"
        for c in grids:
            if k < len(c["nodes"]):
                n = c["nodes"][k]
                row += (f" {n['east_m_per_s']:+.3f}, {n['north_m_per_s']:+.3f} "
                        f"(+-{n['a_std_error_clustered']:.3f}) |")
            else:
                row += " |"
        f.write(row + "\n")
    f.write("| RMS | |" + "".join(f" {c['rms_at_nodes_m_per_s']:.3f} |" for c in grids) + "\n")
    if same:
        f.write(f"\nThe grids cover each run's used buoys' box: their centres agree to "
                f"{shift / 1e3:.0f} km (the longitudes and latitudes are the first run's).\n")
    else:
        f.write("\nThe runs' grids differ (the used buoys' boxes differ by more than a tenth of "
                "the spacing), so a row is not the same centre in every run; the longitudes and "
                "latitudes are the first run's.\n")
    if len(results) >= 2 and same:
        a, b = grids[0]["nodes"], grids[1]["nodes"]
        diff = [math.hypot(p["east_m_per_s"] - q["east_m_per_s"],
                           p["north_m_per_s"] - q["north_m_per_s"]) for p, q in zip(a, b)]
        f.write(f"\nThe first two runs' fields differ by "
                f"{math.sqrt(sum(x * x for x in diff) / len(diff)):.3f} m/s RMS over the centres "
                f"(largest {max(diff):.3f} m/s, at centre {diff.index(max(diff))}).\n")
    f.write("\nWarnings on the error bars (each run):\n\n")
    for days, part, e, _, _ in results:
        for w in e["uncertainty"]["warnings"][:3]:
            f.write(f"- {days} d, {part}/2: {w}\n")
        if len(e["uncertainty"]["warnings"]) > 3:
            f.write(f"- {days} d, {part}/2: and {len(e['uncertainty']['warnings']) - 3} more "
                    f"(`estimate.json`)\n")
print(open(report).read())
PY
