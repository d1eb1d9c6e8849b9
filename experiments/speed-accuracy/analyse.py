#!/usr/bin/python3
"""Tables and the Pareto plot of the speed-accuracy study (run.sh; docs/speed-accuracy.md).

Reads OUT/sweep.csv and the members' cells.nc. The trajectory error of a member after d days is the
RMS distance, over the cells alive in both runs, between its cells and the reference member's
(row 0) cells of the same id at day d, over the cells of the initial lattice only (cells created
later are numbered in order of creation, which differs between runs): defined for members on the
reference's 100 km lattice. Members at another resolution have other cells: their
error is left blank and their buoy statistics speak for them.
"""
import argparse
import csv
import glob
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import netCDF4  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import plotting  # noqa: E402


def positions_at(path, day):
    with netCDF4.Dataset(path) as d:
        t = d["time"][:]
        sel = np.abs(t - day * 86400.0) < 1.0
        ids = d["cell_id"][:][sel]
        return dict(zip(ids.tolist(), zip(d["x"][:][sel].tolist(), d["y"][:][sel].tolist())))


def trajectory_error(member, reference, initial_ids):
    # Only the cells of the initial lattice: cells created later get ids in order of creation,
    # which differs between runs, so an id of a created cell names different ice in each run.
    common = set(member) & set(reference) & initial_ids
    if not common:
        return math.nan, 0
    d2 = [(member[i][0] - reference[i][0]) ** 2 + (member[i][1] - reference[i][1]) ** 2
          for i in common]
    return math.sqrt(sum(d2) / len(d2)), len(common)


def label(row, keys):
    parts = [f"{k.replace('numerics.', '')}={row[k]}" for k in keys if row[k]]
    return ", ".join(parts) if parts else "default (the Arctic scene: converged mEVP, 14 400 s outer steps)"


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--days", type=float, default=30.0)
    parser.add_argument("--wall-seconds", type=float, default=math.nan)
    parser.add_argument("--load-before", default="")
    parser.add_argument("--load-after", default="")
    parser.add_argument("--threads", default="2")
    parser.add_argument("--figure", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument("--reference", default="",
                        help="cells.nc of a reference run made elsewhere (the main study's "
                             "reference for a supplementary sweep); default: member 0")
    parser.add_argument("--reference-spacing-km", default="100",
                        help="the initial spacing of --reference's lattice")
    args = parser.parse_args()
    with open(os.path.join(args.out, "sweep.csv")) as f:
        rows = list(csv.DictReader(f))
    keys = [k for k in rows[0] if k.startswith("numerics.")]
    check_days = [d for d in (10.0, 30.0) if d <= args.days + 1e-9] or [args.days]

    def cells_nc(row):
        # Member directories are INDEX_NAME, the index padded to the width of the largest
        # (docs/sweep.md), so match the index as a number.
        for path in glob.glob(os.path.join(args.out, "members", "*_*", "cells.nc")):
            prefix = os.path.basename(os.path.dirname(path)).split("_")[0]
            if prefix.isdigit() and int(prefix) == int(row["index"]):
                return path
        return None

    if args.reference:
        reference_row, reference_path = None, args.reference
        spacing_ref = args.reference_spacing_km
    else:
        reference_row = rows[0]
        reference_path = cells_nc(reference_row)
        spacing_ref = reference_row.get("numerics.initial_spacing_km") or "100"
    reference = {d: positions_at(reference_path, d) for d in check_days}
    initial_ids = set(positions_at(reference_path, 0.0))
    table = []
    for row in rows:
        entry = {"label": label(row, keys), "status": row["status"],
                 "wall": number(row["wall_seconds"]),
                 "substeps": number(row["substeps_accepted"]) / args.days,
                 "rhs": number(row["rhs_evaluations"]) / args.days,
                 "rms": number(row["rms_vector_difference_m_per_s"]),
                 "speed_bias": number(row["speed_bias_fraction"]),
                 "r2": number(row["median_binned_r2"]),
                 "errors": {}, "reference": row is reference_row}
        same_lattice = (row.get("numerics.initial_spacing_km") or "100") == spacing_ref
        path = cells_nc(row)
        for d in check_days:
            if row["status"] == "ok" and same_lattice and path and row is not reference_row:
                entry["errors"][d] = trajectory_error(positions_at(path, d), reference[d],
                                                     initial_ids)
            else:
                entry["errors"][d] = (math.nan, 0)
        table.append(entry)

    def fmt(v, digits):
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"

    commit = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse",
                             "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = [f"`experiments/speed-accuracy/run.sh {args.days:g}` at commit {commit}: "
             f"runs of the 2024 scene from 1 January over {args.days:g} days, "
             f"{len(rows)} members, {args.threads} at a time with one model thread each; "
             f"{fmt(args.wall_seconds, 0)} s in all; load average {args.load_before} before, "
             f"{args.load_after} after (2-core AMD EPYC). Trajectory error: RMS distance to the "
             "reference member's cells of the same id, initial cells alive in both (km; the "
             "count of cells in brackets).", "",
             "| member | wall (s) | substeps/day | RHS/day | " +
             " | ".join(f"traj. error {d:g} d (km)" for d in check_days) +
             " | buoy RMS (m/s) | speed bias | median R^2 |",
             "|---|---:|---:|---:|" + "---:|" * len(check_days) + "---:|---:|---:|"]
    for e in table:
        name = e["label"] + (" **(reference)**" if e["reference"] else "")
        if e["status"] != "ok":
            name += f" ({e['status']})"
        errors = " | ".join(
            f"{fmt(e['errors'][d][0] / 1e3, 2)} ({e['errors'][d][1]})" if e["errors"][d][1] else ""
            for d in check_days)
        lines.append(f"| {name} | {fmt(e['wall'], 1)} | {fmt(e['substeps'], 0)} | "
                     f"{fmt(e['rhs'], 0)} | {errors} | {fmt(e['rms'], 4)} | "
                     f"{fmt(e['speed_bias'], 3)} | {fmt(e['r2'], 3)} |")
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    plotting.write_text(args.output, "\n".join(lines) + "\n")

    last = check_days[-1]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    points = [(e["wall"], e["errors"][last][0] / 1e3, e["label"]) for e in table
              if not e["reference"] and not math.isnan(e["errors"][last][0])]
    for wall, error, name in points:
        explicit = "explicit" in name
        ax.scatter(wall, max(error, 1e-3), color="tab:red" if explicit else "tab:blue", s=25)
        ax.annotate(name.replace("stress_solver=explicit, ", "explicit "), (wall, max(error, 1e-3)),
                    fontsize=6, xytext=(3, 2), textcoords="offset points")
    front = sorted(points)
    best = math.inf
    xs, ys = [], []
    for wall, error, _ in front:
        if error < best:
            best = error
            xs.append(wall)
            ys.append(max(error, 1e-3))
    ax.step(xs, ys, where="post", color="0.5", linewidth=0.8, label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time of the member (s, one model thread)")
    ax.set_ylabel(f"trajectory error after {last:g} days (km)")
    ax.set_title("Cost against error (blue: mEVP, red: explicit RKF45/RKCK)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    plotting.save(fig, args.figure, dpi=130)


if __name__ == "__main__":
    main()
