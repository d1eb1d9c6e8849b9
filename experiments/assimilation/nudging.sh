#!/bin/sh
# Nudging half the 2024 buoys and scoring at the other half (docs/assimilation.md, "Results";
# report docs/assimilation/nudging.md). experiments/scenes/arctic-2024.toml from 2024-01-01 for
# DAYS days (30), the hourly IABP buoys:
#
#   1. `seaice assimilate --split 1/2` (nudged into OUT/split1, free run into OUT/split1/free),
#      then the roles swapped, `--split 2/2` (OUT/split2);
#   2. for each, `seaice validate` of the nudged and the free run at the withheld half (the other
#      part of the split) and at the used half, over the days both runs cover, with validate's
#      baselines (the linear geostrophic-wind model fitted in sample, zero motion, the NSIDC-0116
#      climatology);
#   3. the simplest statistical use of the same observations, scored on the same withheld
#      buoy-days (DESIGN.md, "What an analysis must show"): an optimal interpolation of the used
#      buoys' daily velocities, and the free run plus an optimal interpolation of its innovations at
#      the used buoys (Gaussian covariance exp(-d^2/L^2), L = OI_LENGTH_KM, observation-to-signal
#      variance ratio OI_NOISE; computed here from validate's pairs.csv, same day only);
#   4. with SCAN=1, the settings behind the defaults on split 1/2: the time scale tau, the radius R,
#      the target form, a 12 h velocity window, position relaxation (TRAM) and 2 h mEVP outer
#      steps, each one `seaice assimilate` scored at the withheld half by assimilation.json.
#
# From the repository root, after building. On the project's 2-core machine, scaled from a 2-day
# run (13 s for the splits, 18 s for the scan, at load 2): about 1 minute for the two splits and
# their validation and 3 more for the scan. Every `seaice assimilate` runs two models of THREADS
# threads each at once.
#
#   experiments/assimilation/nudging.sh
#   DAYS=2 OUT=runs/tmp-nudging-test REPORT=runs/tmp-nudging-test/nudging.md \
#     experiments/assimilation/nudging.sh        # a quick check of the script (seconds)
#
# Environment: SEAICE (default build/bin/seaice), BUOYS (default ../shared/data/iabp-2024), OUT
# (default runs/nudging), REPORT (default docs/assimilation/nudging.md), THREADS (OpenMP threads of
# each of the two models, default 1), DAYS (default 30, whole days), SCAN (default 1; 0 skips step
# 4), OI_LENGTH_KM (default 300, the nudging's R), OI_NOISE (default 0.1).
set -eu
SEAICE=${SEAICE:-build/bin/seaice}
BUOYS=${BUOYS:-../shared/data/iabp-2024}
OUT=${OUT:-runs/nudging}
REPORT=${REPORT:-docs/assimilation/nudging.md}
THREADS=${THREADS:-1}
DAYS=${DAYS:-30}
SCAN=${SCAN:-1}
OI_LENGTH_KM=${OI_LENGTH_KM:-300}
OI_NOISE=${OI_NOISE:-0.1}
SCENE=experiments/scenes/arctic-2024.toml
START=2024-01-01  # the scene's start_date
case "$DAYS" in
  '' | *[!0-9]* | 0) echo "nudging.sh: DAYS must be a whole number of days >= 1, not '$DAYS'" >&2
    exit 2 ;;
esac
LAST=$(/usr/bin/python3 -c "import datetime, sys
print(datetime.date.fromisoformat(sys.argv[1]) + datetime.timedelta(days=int(sys.argv[2]) - 1))" \
  "$START" "$DAYS")
mkdir -p "$OUT" "$(dirname "$REPORT")"
: > "$OUT/commands.txt"
# Runs a command and records it for the report.
run() {
  echo "$*" >> "$OUT/commands.txt"
  "$@"
}
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
t0=$(date +%s)
for k in 1 2; do
  other=$((3 - k))
  run "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" --split "$k/2" \
    --threads "$THREADS" -q --output "$OUT/split$k"
  run "$SEAICE" validate --run "$OUT/split$k" --run "$OUT/split$k/free" --buoys "$BUOYS" \
    --split "$other/2" --from "$START" --to "$LAST" --output "$OUT/split$k/validation-withheld"
  run "$SEAICE" validate --run "$OUT/split$k" --run "$OUT/split$k/free" --buoys "$BUOYS" \
    --split "$k/2" --from "$START" --to "$LAST" --output "$OUT/split$k/validation-used"
done
t1=$(date +%s)
scan_list=""
: > "$OUT/scan.txt"
if [ "$SCAN" = 1 ]; then
  # name, then the --set overrides (none: the defaults, which split1 already ran)
  for entry in \
    "tau-0.25h assimilation.time_scale_hours=0.25" \
    "tau-0.1h assimilation.time_scale_hours=0.1" \
    "tau-0.01h assimilation.time_scale_hours=0.01" \
    "R-150km assimilation.radius_km=150" \
    "R-200km assimilation.radius_km=200" \
    "R-400km assimilation.radius_km=400" \
    "R-500km assimilation.radius_km=500" \
    "target-R-150km assimilation.nudging_form=target assimilation.radius_km=150" \
    "target-R-300km assimilation.nudging_form=target" \
    "target-R-500km assimilation.nudging_form=target assimilation.radius_km=500" \
    "W-12h assimilation.velocity_window_hours=12" \
    "TRAM-T-24h assimilation.position_relaxation=true assimilation.position_time_scale_hours=24" \
    "TRAM-T-48h assimilation.position_relaxation=true" \
    "outer-step-2h numerics.mevp_outer_step_s=7200"; do
    # shellcheck disable=SC2086 # the entry's words: the name, then the overrides
    set -- $entry
    name=$1
    shift
    sets=""
    for s in "$@"; do sets="$sets --set $s"; done
    # shellcheck disable=SC2086 # $sets is a list of words
    run "$SEAICE" assimilate "$SCENE" --buoys "$BUOYS" --days "$DAYS" --split 1/2 \
      --threads "$THREADS" -q $sets --output "$OUT/scan/$name"
    echo "$name $*" >> "$OUT/scan.txt"
    scan_list="$scan_list $name"
  done
fi
t2=$(date +%s)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 - "$OUT" "$REPORT" "$load_before" "$load_after" "$THREADS" "$BUOYS" "$DAYS" \
  "$START" "$LAST" "$OI_LENGTH_KM" "$OI_NOISE" "$((t1 - t0))" "$((t2 - t1))" "$scan_list" <<'PY'
import csv, json, math, subprocess, sys
from collections import defaultdict

import numpy as np

(out, report, before, after, threads, buoys, days, start, last, oi_length_km, oi_noise, main_s,
 scan_s, scan_list) = sys.argv[1:]
oi_length, oi_noise = float(oi_length_km) * 1e3, float(oi_noise)
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                        text=True).stdout.strip()
dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                       capture_output=True, text=True).stdout.strip()


def pairs(path):
    """validate's pairs.csv: run0 is the nudged run, run1 the free one."""
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append({"id": r["buoy_id"], "day": r["day"], "x": float(r["x"]),
                         "y": float(r["y"]), "b": (float(r["buoy_u"]), float(r["buoy_v"])),
                         "nudged": (float(r["run0_u"]), float(r["run0_v"])),
                         "free": (float(r["run1_u"]), float(r["run1_v"]))})
    return rows


def rms(rows, key):
    return math.sqrt(sum((r["b"][0] - r[key][0]) ** 2 + (r["b"][1] - r[key][1]) ** 2
                         for r in rows) / len(rows)) if rows else float("nan")


def interpolate(used, withheld, length, noise):
    """Optimal interpolation, day by day, of the used buoys onto the withheld buoy-days.

    'oi': the used buoys' velocities about their daily mean; 'free+oi': the free run plus the
    interpolated innovations (buoy minus free run) at the used buoys. Covariance
    exp(-d^2 / length^2) (the nudging's spreading weight), plus noise on the diagonal."""
    by_day = defaultdict(list)
    for r in used:
        by_day[r["day"]].append(r)
    missing = 0
    for w in withheld:
        u = by_day.get(w["day"], [])
        if not u:
            missing += 1
            w["oi"], w["free+oi"] = (0.0, 0.0), w["free"]
            continue
        xy = np.array([(r["x"], r["y"]) for r in u])
        d2 = ((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1)
        gain = np.linalg.solve(np.exp(-d2 / length ** 2) + noise * np.eye(len(u)),
                               np.exp(-((xy - (w["x"], w["y"])) ** 2).sum(-1) / length ** 2))
        b = np.array([r["b"] for r in u])
        f = np.array([r["free"] for r in u])
        mean = b.mean(0)
        w["oi"] = tuple(mean + gain @ (b - mean))
        w["free+oi"] = tuple(np.array(w["free"]) + gain @ (b - f))
    return missing


def pct(a, b):
    return f"{(1 - b / a) * 100:.1f}%"


split_rows, validation, daily, positions = [], {}, None, []
for k in (1, 2):
    d = f"{out}/split{k}"
    a = json.load(open(f"{d}/assimilation.json"))
    inn, o = a["innovations"], a["observations"]
    split_rows.append(
        f"| {k}/2 | {o['used_count']} / {o['withheld_count']} | {inn['free']['withheld']['count']} "
        f"| {a['withheld_rms_free_m_per_s']:.4f} | {a['withheld_rms_nudged_m_per_s']:.4f} "
        f"| **{a['withheld_rms_reduction'] * 100:.1f}%** | {inn['free']['used']['rms_m_per_s']:.4f}"
        f" -> {inn['nudged']['used']['rms_m_per_s']:.4f} | {a['wall_seconds']['total']:.1f} s |")
    p = a["final_position_rms_m"]
    positions.append(f"| {k}/2 | {p['free']['used'] / 1e3:.0f} | {p['nudged']['used'] / 1e3:.0f} "
                     f"| {p['free']['withheld'] / 1e3:.0f} | {p['nudged']['withheld'] / 1e3:.0f} |")
    s = a["skill"]
    skill = {run: s[run]["withheld"] for run in ("free", "nudged")}
    if k == 1:
        daily = a["daily"]
    mw = json.load(open(f"{d}/validation-withheld/metrics.json"))
    withheld = pairs(f"{d}/validation-withheld/pairs.csv")
    used = pairs(f"{d}/validation-used/pairs.csv")
    # The statistics recomputed here must be validate's (the same buoy-days, the same RMS).
    for i, key in enumerate(("nudged", "free")):
        ours, theirs = rms(withheld, key), mw["runs"][i]["rms_vector_difference_m_per_s"]
        if abs(ours - theirs) > 1e-9 * max(1.0, theirs):
            sys.exit(f"nudging.sh: pairs.csv RMS {ours} is not metrics.json's {theirs} ({key})")
    missing = interpolate(used, withheld, oi_length, oi_noise)
    sensitivity = []
    for length_km in (150, 300, 600):
        for noise in (0.01, 0.1, 1.0):
            rows = [dict(r) for r in withheld]
            interpolate(used, rows, length_km * 1e3, noise)
            sensitivity.append((length_km, noise, rms(rows, "oi"), rms(rows, "free+oi")))
    validation[k] = (mw, withheld, used, missing, skill, sensitivity, a)

with open(report, "w") as f:
    f.write(f"# Nudging half the 2024 buoys ({days} days)\n\n")
    f.write(f"`experiments/assimilation/nudging.sh` at commit {commit}"
            f"{' (with uncommitted changes)' if dirty else ''}, DAYS={days} ({start} to {last}), "
            f"THREADS={threads} (threads of each of the two models), buoys `{buoys}`, load {before} "
            f"before and {after} after; {main_s} s for the two splits and their validation"
            f"{f', {scan_s} s for the scan' if scan_list.split() else ''}. Scene "
            "`experiments/scenes/arctic-2024.toml`, the `[assimilation]` defaults (innovation form, "
            "tau = 0.03 h, R = 300 km, W = 24 h, no position relaxation).\n\n")
    f.write("## Withheld daily-velocity RMS (`assimilation.json`)\n\n"
            "Observed minus model, sqrt(<|b - m|^2>), over the buoy-days both runs cover; wall time "
            "of the whole command (the nudged and the free run at once).\n\n"
            "| split | used / withheld buoys | withheld buoy-days | free (m/s) | nudged (m/s) | "
            "reduction | used buoys, free -> nudged (m/s) | wall |\n"
            "|---|---|---:|---:|---:|---:|---|---:|\n")
    f.write("\n".join(split_rows) + "\n\n")
    f.write("Target: at least 30% at the withheld half over 30 days: "
            + ", ".join(f"split {k}/2 {'met' if v[6]['withheld_rms_reduction'] >= 0.30 else 'not met'}"
                        for k, v in validation.items())
            + (f" (this run is {days} days, not 30)" if days != "30" else "") + ".\n\n")
    f.write("## Scored by `seaice validate` at the withheld half, beside the baselines\n\n"
            f"The interpolations use only the used buoys' daily velocities of the same day (and, "
            f"for the second, the free run at those buoys): covariance exp(-d^2/L^2), "
            f"L = {float(oi_length_km):g} km, noise ratio {oi_noise:g}; the first about the used "
            "buoys' daily mean. Like the nudging (a centred 24 h velocity window) they are "
            "analyses within the day, not forecasts. The linear geostrophic-wind model is fitted "
            "per 160 km x month bin to the scored buoys themselves (in sample: a bound, not a "
            "competitor that could be run without them).\n\n")
    for k, (mw, withheld, used, missing, skill, sensitivity, a) in validation.items():
        base = mw["baselines"]
        n = mw["n_observations"]
        f.write(f"### Split {k}/2 (scored at split {3 - k}/2: {mw['n_buoys']} buoys, {n} "
                f"buoy-days; {len(used)} used buoy-days)\n\n"
                "| prediction | speed bias | angle bias (deg) | RMS (m/s) | vector correlation | "
                "median R^2 |\n|---|---:|---:|---:|---:|---:|\n")
        def row(name, r):
            def num(key, form):  # null (e.g. no bin with 10 buoy-days): blank
                return "" if r.get(key) is None else format(r[key], form)
            f.write(f"| {name} | {num('speed_bias_fraction', '+.3f')} | "
                    f"{num('angle_bias_deg', '+.1f')} | "
                    f"{num('rms_vector_difference_m_per_s', '.4f')} | "
                    f"{num('vector_correlation', '.3f')} | {num('median_binned_r2', '.3f')} |\n")
        row("nudged run", mw["runs"][0])
        row("free run", mw["runs"][1])
        f.write(f"| optimal interpolation of the used buoys | | | {rms(withheld, 'oi'):.4f} | | |\n")
        f.write(f"| free run + interpolated innovations | | | {rms(withheld, 'free+oi'):.4f} | | |\n")
        for name, key in (("linear geostrophic wind (in sample)", "linear_geostrophic"),
                          ("zero motion", "zero"), ("NSIDC-0116 climatology", "climatology")):
            if base.get(key):
                row(name, base[key])
        nudged, best = rms(withheld, "nudged"), min(rms(withheld, "oi"), rms(withheld, "free+oi"))
        f.write(f"\nThe nudged run {'beats' if nudged < best else '**does not beat**'} both "
                f"interpolations at the withheld buoys ({nudged:.4f} against {best:.4f} m/s for "
                "the better one).")
        if missing:
            f.write(f" {missing} withheld buoy-days had no used buoy that day (interpolation: "
                    "zero motion, and the free run).")
        f.write(f" `assimilation.json`'s own score of the same half: "
                f"{a['withheld_rms_free_m_per_s']:.4f} -> {a['withheld_rms_nudged_m_per_s']:.4f} "
                f"m/s on {a['innovations']['free']['withheld']['count']} buoy-days; speed bias "
                f"{skill['free']['speed_bias_fraction']:+.3f} -> "
                f"{skill['nudged']['speed_bias_fraction']:+.3f}, angle bias "
                f"{skill['free']['angle_bias_deg']:+.1f} -> {skill['nudged']['angle_bias_deg']:+.1f}"
                f" deg, vector correlation {skill['free']['vector_correlation']:.3f} -> "
                f"{skill['nudged']['vector_correlation']:.3f}.\n\n")
        f.write("The interpolations' RMS (m/s) at other lengths and noise ratios (not tuned: the "
                "headline uses the fixed values above):\n\n| L (km) | noise ratio | interpolation | "
                "free + innovations |\n|---:|---:|---:|---:|\n")
        for length_km, noise, r_oi, r_free in sensitivity:
            f.write(f"| {length_km} | {noise:g} | {r_oi:.4f} | {r_free:.4f} |\n")
        f.write("\n")
    f.write("## Passive points after the run\n\nRMS distance (km) of each buoy's passive point "
            "(started at its first fix) from the buoy at its last fix:\n\n"
            "| split | used, free | used, nudged | withheld, free | withheld, nudged |\n"
            "|---|---:|---:|---:|---:|\n" + "\n".join(positions) + "\n\n")
    f.write("## Per day, split 1/2 (`assimilation.json` `daily`, withheld buoys)\n\n"
            "| day | buoy-days | free RMS (m/s) | nudged RMS (m/s) |\n|---|---:|---:|---:|\n")
    for day in daily:
        fw, nw = day["free"]["withheld"], day["nudged"]["withheld"]
        if fw["count"]:
            f.write(f"| {day['day']} | {fw['count']} | {fw['rms_m_per_s']:.4f} | "
                    f"{nw['rms_m_per_s']:.4f} |\n")
    if scan_list.split():
        a1 = validation[1][6]
        f.write("\n## Settings (split 1/2; scored by `assimilation.json` at the withheld half)\n\n"
                "Each row changes the defaults as shown (a free run of its own beside it: the same "
                "as the default's except with the outer step). Tuned on this split: the "
                "roles-swapped split 2/2 is the check.\n\n"
                "| run | settings | withheld RMS free (m/s) | nudged (m/s) | reduction | "
                "used RMS nudged (m/s) | wall |\n|---|---|---:|---:|---:|---:|---:|\n")
        def scan_row(name, settings, a):
            f.write(f"| {name} | {settings} | {a['withheld_rms_free_m_per_s']:.4f} | "
                    f"{a['withheld_rms_nudged_m_per_s']:.4f} | "
                    f"{a['withheld_rms_reduction'] * 100:.1f}% | "
                    f"{a['innovations']['nudged']['used']['rms_m_per_s']:.4f} | "
                    f"{a['wall_seconds']['total']:.1f} s |\n")
        scan_row("default", "(split 1/2 above)", a1)
        for line in open(f"{out}/scan.txt"):
            name, *sets = line.split()
            scan_row(name, ", ".join(f"`{s}`" for s in sets),
                     json.load(open(f"{out}/scan/{name}/assimilation.json")))
    f.write("\n## Commands\n\n")
    for line in open(f"{out}/commands.txt"):
        f.write(f"    {line}")
print(open(report).read())
PY
