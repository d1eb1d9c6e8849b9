#!/usr/bin/python3
"""The stability study (issue "Experiments"; docs/stability.md): the model at and beyond the
extremes of its settings, on the walled box of box.toml.

Each case is `seaice run box.toml --set ...`; a case passes when the run completes and its state
is physical: finite, the fastest cell below 1.5 m/s (the validation's spike threshold for real ice),
and no cell thicker than 10 times the thickest initial ice (the walls ridge the ice, but by
factors of a few in these 1-4 days). A case fails when the program refuses the scene (exit code
and message recorded), when the run stops with an error (message recorded), when it exceeds its
time limit, or when the state is unphysical (which limit). Writes, into OUT (docs/stability by
default): results.md (one row per case), results.csv, and single_cell_velocity.png (velocity of an
interior and a wall-side cell, hourly, with and without smoothing).

    /usr/bin/python3 experiments/stability/run.py [--output DIR] [--work DIR] [--only PREFIX ...]
        [--base KEY=VALUE ...]

--base adds settings to every case and to the figure's runs, e.g. the paper's centred stress
differences: `--base numerics.stress_divergence=centred --base numerics.free_edge_pressure=false
--only mEVP --only "full step" --only "extreme, 4" --only "extreme, 10" --output
docs/stability/centred --work build/experiments/stability-centred`.
"""
import argparse
import csv
import io
import json
import math
import os
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import netCDF4  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import plotting  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SEAICE = os.environ.get("SEAICE", os.path.join(ROOT, "build", "bin", "seaice"))
SCENE = os.path.join(HERE, "box.toml")
EXPLICIT = ['numerics.stress_solver="explicit"']
FIXED = ["numerics.mevp_residual_target=0", "numerics.mevp_cell_residual_target=0"]
# The explicit solver's cases get 15 minutes: the wall contact makes the right-hand side switch,
# which shortens its steps (rk8pd most), and P* x100 is the stiffest case.
EXPLICIT_LIMIT = 900


def case(group, name, sets, days=4.0, limit=300):
    return {"group": group, "name": name, "sets": sets, "days": days, "limit": limit}


def cases():
    out = []
    for dt in (900, 3600, 7200, 14400, 21600, 43200):
        out.append(case("mEVP outer step", f"{dt} s", [f"numerics.mevp_outer_step_s={dt}"]))
    # The default adds blocks of numerics.mevp_subcycles until the residual targets are met; the
    # block size sets how often the residual is checked, the targets what "converged" means.
    for n in (10, 30, 60, 120, 240):
        out.append(case("mEVP block size", f"{n}", [f"numerics.mevp_subcycles={n}"]))
    for target, cell_target in ((0.1, 0.4), (0.03, 0.12), (0.003, 0.012), (0.001, 0.004)):
        out.append(case("mEVP residual targets", f"{target:g} / {cell_target:g}",
                        [f"numerics.mevp_residual_target={target}",
                         f"numerics.mevp_cell_residual_target={cell_target}"]))
    # Without targets: a fixed count per outer step, the paper's mEVP configuration.
    for n in (10, 60, 120, 480):
        out.append(case("mEVP fixed subcycles (no targets)", f"{n}", FIXED + [
            f"numerics.mevp_subcycles={n}"]))
    for days in (0.25, 1.0, 2.0):
        out.append(case("full step (mEVP)", f"{days} day", [f"numerics.full_step_days={days}",
                                                            f"numerics.neighbour_update_days={max(days, 1.0)}"]))
    for stepper in ("rkf45", "rkck", "rk8pd", "rk4", "rk2"):
        out.append(case("explicit integrator", stepper,
                        EXPLICIT + [f'numerics.integrator="{stepper}"'], days=1.0,
                        limit=EXPLICIT_LIMIT))
    # The same without the walls: what the wall contact costs each stepper (rk8pd's error estimate
    # rejects the substeps that cross a contact switch).
    for stepper in ("rkf45", "rkck", "rk8pd", "rk4", "rk2"):
        out.append(case("explicit integrator, open box", stepper,
                        EXPLICIT + [f'numerics.integrator="{stepper}"', 'domain.west="open"',
                                    'domain.south="open"'], days=1.0, limit=EXPLICIT_LIMIT))
    for factor in (10, 100, 400):  # 400: e_x = 10 km, the largest the schema accepts
        out.append(case("explicit tolerance (rkf45)", f"x{factor}",
                        EXPLICIT + [f"numerics.position_tolerance_m={25 * factor}",
                                    f"numerics.velocity_tolerance_m_per_s={1e-4 * factor}"],
                        days=1.0, limit=EXPLICIT_LIMIT))
    extremes = [
        ("thin ice 1 cm", ["initial.thickness_m=0.01"]),
        ("thick ice 20 m", ["initial.thickness_m=20"]),
        ("wind 40 m/s", ["forcing.wind.u_m_per_s=-28.28", "forcing.wind.v_m_per_s=-28.28"]),
        ("P* x100", ["physics.ice_strength_pstar=500000"]),
        ("no viscosity cap (zeta_max/P = 1e12 s)", ["physics.viscosity_cap_s=1e12"]),
        ("one cell alone", ["domain.x_max_km=60", "domain.y_max_km=60"]),
        ("dense cluster (5 km cells, 100 km box)",
         ["numerics.initial_spacing_km=5", "numerics.sph_length_km=7.5",
          "numerics.coast_spacing_km=2.5", "numerics.smoothing_length_km=5",
          "domain.x_max_km=100", "domain.y_max_km=100"]),
        ("20 m/s into the walls (10 days)",
         ["forcing.wind.u_m_per_s=-14.14", "forcing.wind.v_m_per_s=-14.14"]),
    ]
    # Both solvers over the same first day (the explicit solver is too slow for more in some
    # cases), and the mEVP solver on over the whole case.
    for name, sets in extremes:
        days = 10.0 if "10 days" in name else 4.0
        out.append(case("extreme, 1 day (mEVP)", name, sets, days=1.0))
        out.append(case("extreme, 1 day (explicit)", name, EXPLICIT + sets, days=1.0,
                        limit=EXPLICIT_LIMIT))
        out.append(case(f"extreme, {days:g} days (mEVP)", name, sets, days=days))
    # What the residual targets buy on the extremes: their first day at a fixed 120 subcycles.
    for name, sets in extremes:
        out.append(case("extreme, 1 day (mEVP, fixed 120 subcycles)", name,
                        sets + FIXED + ["numerics.mevp_subcycles=120"], days=1.0))
    return out


def physical(run_dir, thickest_initial):
    """(ok, reason, max speed, max thickness) of a finished run's cells.nc."""
    with netCDF4.Dataset(os.path.join(run_dir, "cells.nc")) as d:
        u = np.ma.filled(d["u"][:], np.nan)
        v = np.ma.filled(d["v"][:], np.nan)
        h = np.ma.filled(d["thickness"][:], np.nan)
    speed = np.hypot(u, v)
    if not (np.all(np.isfinite(speed)) and np.all(np.isfinite(h))):
        return False, "non-finite state", math.nan, math.nan
    max_speed, max_h = float(speed.max()), float(h.max())
    if max_speed > 1.5:
        return False, f"speed {max_speed:.2f} m/s > 1.5", max_speed, max_h
    if max_h > 10.0 * thickest_initial:
        return False, f"thickness {max_h:.1f} m > 10 x initial", max_speed, max_h
    return True, "", max_speed, max_h


def run_case(c, work, base):
    run_dir = os.path.join(work, f"{c['group']}-{c['name']}".replace(" ", "_").replace("/", "_"))
    command = [SEAICE, "run", SCENE, "--output", run_dir, "--days", str(c["days"]),
               "--threads", "1", "--set", "output.interval_hours=6"]
    for s in base + c["sets"]:
        command += ["--set", s]
    start = time.time()
    row = {"group": c["group"], "case": c["name"], "days": c["days"], "status": "", "reason": "",
           "wall_s": math.nan, "substeps_per_day": math.nan, "rhs_per_day": math.nan,
           "max_speed": math.nan, "max_thickness": math.nan, "mevp_residual_mean": math.nan,
           "mevp_alpha_max": math.nan, "mevp_subcycles_per_step": math.nan,
           "mevp_cell_residual_p95": math.nan, "mevp_unconverged_steps": math.nan}
    env = dict(os.environ, OMP_NUM_THREADS="1")
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=c["limit"], env=env)
    except subprocess.TimeoutExpired:
        row.update(status="timeout", reason=f"over {c['limit']} s", wall_s=time.time() - start)
        return row
    row["wall_s"] = time.time() - start
    if done.returncode != 0:
        lines = [l for l in (done.stderr + done.stdout).splitlines() if l.strip()]
        message = lines[-1] if lines else ""
        message = message.split("] ", 2)[-1] if "] [" in message else message
        row.update(status="refused" if done.returncode == 2 else "failed",
                   reason=f"exit {done.returncode}: {message[:160]}")
        return row
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    row["substeps_per_day"] = summary["substeps_accepted"] / summary["model_days"]
    row["rhs_per_day"] = summary["rhs_evaluations"] / summary["model_days"]
    row["mevp_residual_mean"] = summary.get("mevp_residual_mean", math.nan)
    # The 95th percentile of the cells' own residuals and the outer steps that missed a target
    # (docs/numerics.md): an outer step only counts as converged when it met both targets.
    row["mevp_cell_residual_p95"] = summary.get("mevp_cell_residual_p95", math.nan)
    row["mevp_unconverged_steps"] = summary.get("mevp_unconverged_steps", math.nan)
    # The largest mEVP alpha: a pack at the viscosity cap needs about 5 alpha subcycles
    # (docs/stability.md). 0 for the explicit solver.
    row["mevp_alpha_max"] = summary.get("mevp_alpha_max", math.nan)
    # Subcycles an outer step took (more than numerics.mevp_subcycles with a residual target).
    if summary.get("stress_solver") == "mevp" and summary["substeps_accepted"] > 0:
        row["mevp_subcycles_per_step"] = summary["mevp_subcycles"] / summary["substeps_accepted"]
    thickest = 2.0
    for s in c["sets"]:
        if s.startswith("initial.thickness_m="):
            thickest = float(s.split("=")[1])
    ok, reason, max_speed, max_h = physical(run_dir, thickest)
    row.update(status="stable" if ok else "unphysical", reason=reason, max_speed=max_speed,
               max_thickness=max_h)
    return row


def single_cell_figure(work, output, base):
    """Velocity of an interior cell and a cell next to the south wall at every full step (cells.nc
    records at full steps, 12 h) over 10 days, with and without smoothing. Returns, per smoothing
    length, the median over the initial cells of the standard deviation of a cell's speed change
    from one record to the next over days 2-10 (the paper's "oscillatory behavior") and the mean
    speed there."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    stats = {}
    for smoothing, style in ((50, "-"), (0, "--")):
        run_dir = os.path.join(work, f"single-cell-smoothing-{smoothing}")
        command = [SEAICE, "run", SCENE, "--output", run_dir, "--days", "10", "--threads", "1",
                   "--set", "output.interval_hours=12",
                   "--set", f"numerics.smoothing_length_km={smoothing}"]
        for s in base:
            command += ["--set", s]
        subprocess.run(command, check=True, capture_output=True,
                       env=dict(os.environ))
        with netCDF4.Dataset(os.path.join(run_dir, "cells.nc")) as d:
            t = d["time"][:] / 86400.0
            cell = d["cell_id"][:]
            x0, y0 = d["x"][:], d["y"][:]
            first = d["time"][:] == d["time"][0]
            ids = cell[first]
            xs, ys = x0[first], y0[first]
            interior = ids[np.argmin((xs - 5.25e5) ** 2 + (ys - 5.25e5) ** 2)]
            wall = ids[np.argmin((xs - 5.25e5) ** 2 + (ys - 2.5e4) ** 2)]
            speed_all = np.hypot(d["u"][:], d["v"][:])
            spreads, means = [], []
            for one in ids:
                sel = (cell == one) & (t >= 2.0)
                if sel.sum() >= 3:
                    spreads.append(float(np.std(np.diff(speed_all[sel]))))
                    means.append(float(np.mean(speed_all[sel])))
            stats[smoothing] = (float(np.median(spreads)), float(np.mean(means)))
            for ax, which, label in ((axes[0], interior, "interior cell"),
                                     (axes[1], wall, "cell next to the south wall")):
                sel = cell == which
                ax.plot(t[sel], np.hypot(d["u"][:][sel], d["v"][:][sel]), style,
                        label=f"{label}, smoothing {smoothing} km" if smoothing else
                        f"{label}, no smoothing")
    for ax in axes:
        ax.set_ylabel("speed (m/s)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("day")
    fig.suptitle("Speed of single cells at every full step (12 h), 10 m/s wind into the corner")
    plotting.save(fig, os.path.join(output, "single_cell_velocity.png"), dpi=120)
    return stats


def fmt(v, digits):
    return "" if isinstance(v, float) and math.isnan(v) else f"{v:.{digits}f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=os.path.join(ROOT, "docs", "stability"))
    parser.add_argument("--work", default=os.path.join(ROOT, "build", "experiments", "stability"))
    parser.add_argument("--only", action="append", default=[],
                        help="run only the cases whose group starts so (repeatable)")
    parser.add_argument("--base", action="append", default=[],
                        help="KEY=VALUE added to every case (repeatable)")
    parser.add_argument("--figure-only", action="store_true", help="only the single-cell figure")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    os.makedirs(args.work, exist_ok=True)
    if args.figure_only:
        print(single_cell_figure(args.work, args.output, args.base))
        return 0
    with open("/proc/loadavg") as f:
        load_before = " ".join(f.read().split()[:3])
    start = time.time()
    rows = []
    for c in cases():
        if args.only and not any(c["group"].startswith(p) for p in args.only):
            continue
        row = run_case(c, args.work, args.base)
        print(f"{row['group']:28s} {row['case']:40s} {row['status']:10s} {row['reason']}",
              flush=True)
        rows.append(row)
    smoothing_stats = single_cell_figure(args.work, args.output, args.base)
    wall = time.time() - start
    keys = list(rows[0].keys())
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    plotting.write_text(os.path.join(args.output, "results.csv"), table.getvalue(), newline="")
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    lines = [f"Made by experiments/stability/run.py at commit {commit} on "
             f"{time.strftime('%Y-%m-%d', time.gmtime())}: "
             f"{len(rows)} cases in {wall:.0f} s on {os.cpu_count()} cores, one thread per run, "
             f"load average before {load_before}"
             + (f"; every case with {', '.join(args.base)}" if args.base else "") + ".", "",
             "| group | case | days | status | reason | wall (s) | substeps/day | RHS/day | "
             "max speed (m/s) | max h (m) | mEVP residual | cells' residual p95 | "
             "unconverged outer steps | mEVP largest alpha | mEVP subcycles/outer step |",
             "|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['group']} | {r['case']} | {r['days']:g} | {r['status']} | "
                     f"{r['reason'].replace('|', '/')} | {fmt(r['wall_s'], 1)} | "
                     f"{fmt(r['substeps_per_day'], 0)} | {fmt(r['rhs_per_day'], 0)} | "
                     f"{fmt(r['max_speed'], 3)} | {fmt(r['max_thickness'], 2)} | "
                     f"{fmt(r['mevp_residual_mean'], 3)} | "
                     f"{fmt(r['mevp_cell_residual_p95'], 3)} | "
                     f"{fmt(r['mevp_unconverged_steps'], 0)} | {fmt(r['mevp_alpha_max'], 0)} | "
                     f"{fmt(r['mevp_subcycles_per_step'], 0)} |")
    lines += ["", "Single cells, 10 days, smoothing on (50 km) and off (`single_cell_velocity.png`): "
              "median over the cells of the standard deviation of the 12-hourly speed change over "
              "days 2-10, and the mean speed:", "",
              "| smoothing | sd of the speed change (m/s) | mean speed (m/s) |", "|---|---:|---:|"]
    for smoothing, (spread, mean) in smoothing_stats.items():
        lines.append(f"| {f'{smoothing} km' if smoothing else 'none'} | {spread:.4f} | "
                     f"{mean:.3f} |")
    plotting.write_text(os.path.join(args.output, "results.md"), "\n".join(lines) + "\n")
    print(f"results in {args.output}")


if __name__ == "__main__":
    sys.exit(main())
