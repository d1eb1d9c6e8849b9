#!/bin/sh
# The cycled analysis with RGPS-style observation times on real buoys (docs/assimilation.md,
# "Fixes at irregular times"; report docs/assimilation/irregular.md). January 2024 (DAYS, 30), the
# hourly IABP buoys, split 1/2 by id: the used half thinned to a fix every 1.5, 2.25 or 3 days in
# turn, each buoy's first fix at its own hour (5 j h, j its rank among the used ids), the withheld
# half kept hourly for the daily-velocity scores, and thinned the same way (j its rank among the
# withheld ids) for the scores at the observations' own intervals (`seaice validate
# --max-fix-interval-days 4`). Three analyses, scored at the same withheld buoy-days and at the same
# withheld fix intervals:
#
#   hourly        the used half as observed (every fix)
#   thinned, D=0  the thinned half with analysis_max_fix_interval_days = 0 (the default: a buoy
#                 needs fixes within max_gap_hours of both ends of a cycle)
#   thinned, D=4  the thinned half with fix intervals of up to 4 days analysed, (A1')
#   the same with the ensemble filter (--method letkf, 20 members on the machine's cores;
#                 docs/ensemble.md, "Observations")
#
# From the repository root, after building; about 8 minutes on 2 cores.
#
#   experiments/reanalysis/irregular.sh
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/irregular), REPORT (default docs/assimilation/irregular.md), DAYS (default 30),
# REPORT_ONLY (1: write the report from OUT's runs).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/irregular}
REPORT=${REPORT:-docs/assimilation/irregular.md}
DAYS=${DAYS:-30}
REPORT_ONLY=${REPORT_ONLY:-0}
SCENE=experiments/scenes/arctic-2024.toml
mkdir -p "$OUT" "$(dirname "$REPORT")"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
if [ "$REPORT_ONLY" != 1 ]; then
# The thinned copies: the used half thinned (buoys-thinned), and both halves thinned
# (buoys-thinned-all), each buoy by its rank j within its half. BuoySelection's split: FNV-1a
# 64-bit hash of the id text, mod 2, plus 1.
/usr/bin/python3 - "$BUOYS" "$OUT/buoys-thinned" "$OUT/buoys-thinned-all" <<'PY'
import csv, datetime, os, sys
src, used_only, both = sys.argv[1:]
def part(text, parts=2):
    h = 0xcbf29ce484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001b3) % (1 << 64)
    return h % parts + 1
intervals = [1.5, 2.25, 3.0]  # days, in turn
ids = sorted(f[:-4] for f in os.listdir(src) if f.endswith(".csv"))
rank = {}
for p in (1, 2):
    for j, bid in enumerate(i for i in ids if part(i) == p):
        rank[bid] = j
def write(dst, thinned):  # the copy with the parts `thinned` thinned
    os.makedirs(dst, exist_ok=True)
    for name in sorted(os.listdir(src)):
        if not name.endswith(".csv"):
            continue
        with open(os.path.join(src, name), newline="") as f:
            rows = list(csv.reader(f))
        bid = name[:-4]
        if part(bid) in thinned:
            j = rank[bid]
            header, body = rows[0], rows[1:]
            year, doy = header.index("Year"), header.index("POS_DOY")
            # Fix times in days since the start of the buoy's first year.
            t = [float(r[doy]) - 1.0 for r in body]
            kept, step = [], j
            when = ((5 * j) % 24) / 24.0
            i = 0
            while i < len(t) and when <= t[-1]:
                # The first fix at or after `when`, within an hour of it.
                while i < len(t) and t[i] < when - 1e-9:
                    i += 1
                if i < len(t) and t[i] - when <= 1.0 / 24.0:
                    kept.append(body[i])
                when += intervals[step % len(intervals)]
                step += 1
            rows = [header] + kept
        with open(os.path.join(dst, name), "w", newline="") as f:
            csv.writer(f).writerows(rows)
for dst, thinned in ((used_only, (1,)), (both, (1, 2))):
    write(dst, thinned)
PY
run() {  # name buoys D method
  "$SEAICE" assimilate "$SCENE" --buoys "$2" --days "$DAYS" --split 1/2 --method "$4" \
    --threads 1 --quiet --set "assimilation.analysis_max_fix_interval_days=$3" --output "$OUT/$1"
}
run hourly "$BUOYS" 0 analysis
run thinned-0 "$OUT/buoys-thinned" 0 analysis
run thinned-4 "$OUT/buoys-thinned" 4 analysis
run thinned-4-letkf "$OUT/buoys-thinned" 4 letkf
# The withheld half at its own fix intervals: every run against the used half's interpolation (the
# free run first, so that "+ interpolated innovations" is the free run's).
"$SEAICE" validate --run "$OUT/hourly/free" --run "$OUT/hourly" --run "$OUT/thinned-0" \
  --run "$OUT/thinned-4" --run "$OUT/thinned-4-letkf" --buoys "$OUT/buoys-thinned-all" \
  --split 2/2 --max-fix-interval-days 4 --output "$OUT/validate-fix-intervals" >/dev/null
printf '%s\n%s\n' "$load_before" "$(cut -d' ' -f1-3 /proc/loadavg)" > "$OUT/load.txt"
fi
load_before=$(sed -n 1p "$OUT/load.txt")
load_after=$(sed -n 2p "$OUT/load.txt")
/usr/bin/python3 - "$OUT" "$REPORT" "$DAYS" "$load_before" "$load_after" <<'PY'
import json, subprocess, sys
out, report, days, before, after = sys.argv[1:]
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
rows = [("hourly", "the used half hourly", "0"), ("thinned-0", "thinned, D = 0", "0"),
        ("thinned-4", "thinned, D = 4 days", "4"),
        ("thinned-4-letkf", "thinned, D = 4 days, ensemble filter (20 members)", "4")]
with open(report, "w") as f:
    f.write("# The cycled analysis with RGPS-style observation times, January 2024\n\n")
    f.write(f"`experiments/reanalysis/irregular.sh` at commit {commit}, {days} days, load {before} "
            f"before and {after} after. `seaice assimilate experiments/scenes/arctic-2024.toml "
            f"--method analysis --split 1/2 --set assimilation.analysis_max_fix_interval_days=D`; "
            f"the used half of the hourly IABP buoys thinned to a fix every 1.5, 2.25 or 3 days "
            f"in turn (each buoy's first at its own hour), the withheld half hourly; every row "
            f"scored at the same withheld buoy-days (daily velocities). Method: "
            f"`docs/assimilation.md`, \"Fixes at irregular times\".\n\n")
    f.write("| used buoys | D | used observations (cycles analysed) | withheld buoy-days | free run "
            "| analysis | change | interpolation of the used buoys | free run + interpolated "
            "innovations |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n")
    for name, label, d in rows:
        j = json.load(open(f"{out}/{name}/assimilation.json"))
        if "analysis" in j:
            cycles = j["analysis"]["cycles"]
            used = sum(c["used"] for c in cycles)
        else:  # the ensemble filter's cycles
            cycles = j["ensemble"]["cycles"]
            used = sum(c["forecast"]["used"]["count"] for c in cycles)
        analysed = sum(1 for c in cycles if c["analysed"])
        b = j.get("baselines") or {}
        def base(key):
            v = b.get(key) or {}
            r = v.get("withheld_rms_m_per_s") if isinstance(v, dict) else None
            return f"{r:.4f}" if isinstance(r, (int, float)) else "none"
        n = j["skill"]["analysis"]["withheld"].get("n_observations", "")
        f.write(f"| {label} | {d} | {used} ({analysed}) | {n} | "
                f"{j['withheld_rms_free_m_per_s']:.4f} | {j['withheld_rms_analysis_m_per_s']:.4f} | "
                f"{-100 * j['withheld_rms_reduction']:+.1f}% | {base('interpolation')} | "
                f"{base('free_plus_interpolated_innovations')} |\n")
    e = json.load(open(f"{out}/thinned-4-letkf/assimilation.json"))
    f.write(f"\nThe ensemble filter's spread-skill ratio (spread over the RMSE of its mean, daily "
            f"cycles after the spin-up): {e['ensemble']['spread_skill_ratio_used']:.2f} at the "
            f"used buoys' intervals, {e['ensemble']['spread_skill_ratio_withheld']:.2f} at the "
            f"withheld buoys; its run {e['wall_seconds']['total']:.0f} s, the deterministic "
            f"analysis's {json.load(open(f'{out}/thinned-4/assimilation.json'))['wall_seconds']['total']:.0f} s.\n")
    f.write("\nThe baselines interpolate the used buoys' daily velocities and, where the "
            "analysis takes fix intervals (D > 0), each used interval's mean velocity on the days "
            "it spans (`usedFixIntervalDays`, assimilation_scores.h). The thinned buoys have no "
            "daily velocity (it needs fixes within 12 h of both ends of a UTC day), so with D = 0 "
            "there is no baseline (\"none\").\n")
    v = json.load(open(f"{out}/validate-fix-intervals/metrics.json"))["fix_intervals"]
    f.write(f"\n## At the withheld buoys' own fix intervals\n\nThe withheld half thinned the same "
            f"way and scored by `seaice validate --split 2/2 --max-fix-interval-days 4` "
            f"(docs/validation-methods.md, \"Fix intervals\"): {v['n_intervals']} intervals of "
            f"{v['n_buoys']} buoys, mean {v['mean_interval_days']:.2f} days; each interval's mean "
            f"velocity against the model's mean over the same interval, every row on the same "
            f"intervals. The interpolation baselines take the used half's thinned fixes.\n\n"
            f"| run | RMS (m/s) | change against the free run | speed bias | angle bias (deg) |\n"
            f"|---|---:|---:|---:|---:|\n")
    labels = ["free run", "analysis, the used half hourly", "analysis, thinned, D = 0",
              "analysis, thinned, D = 4 days", "ensemble filter, thinned, D = 4 days"]
    free_rms = v["runs"][0]["rms_vector_difference_m_per_s"]
    def vrow(label, m):
        rms = m["rms_vector_difference_m_per_s"]
        angle = m["angle_bias_deg"]
        f.write(f"| {label} | {rms:.4f} | {100 * (rms / free_rms - 1):+.1f}% | "
                f"{m['speed_bias_fraction']:+.3f} | "
                f"{'n/a' if angle is None else f'{angle:+.1f}'} |\n")
    for label, m in zip(labels, v["runs"]):
        vrow(label, m)
    vrow("interpolation of the used buoys' fixes", v["baselines"]["interpolation"])
    vrow("free run + interpolated innovations",
         v["baselines"]["model_plus_interpolated_innovations"])
    vrow("zero motion", v["baselines"]["zero"])
print(open(report).read())
PY
