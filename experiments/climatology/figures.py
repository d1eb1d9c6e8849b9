#!/usr/bin/python3
"""Figures and the results table of the climatology study (experiments/climatology/run.sh).

Reads COMPARISON/climatology.json and COMPARISON/climatology_points.csv written by
`seaice compare-climatology` and writes into OUT:
  monthly_skill.png   vector RMS difference, speed ratio and pattern correlation per month
  drift_maps.png      monthly mean drift of the model and the NSIDC-0116 climatology (4 months)
  results.md          the table of monthly statistics
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import map_geometry  # noqa: E402
import plotting  # noqa: E402

KM = 1e3
DPI = 130  # of the PNG figures
MONTHS = "Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("comparison", help="output directory of seaice compare-climatology")
    parser.add_argument("--output", required=True)
    parser.add_argument("--header", default="", help="text placed above the table")
    args = parser.parse_args()
    with open(os.path.join(args.comparison, "climatology.json")) as f:
        summary = json.load(f)
    with open(os.path.join(args.comparison, "climatology_points.csv")) as f:
        points = list(csv.DictReader(f))
    os.makedirs(args.output, exist_ok=True)
    months = summary["months"]

    def value(m, key):
        v = m[key]
        return float("nan") if v is None else v

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    labels = [MONTHS[m["month"] - 1] for m in months]
    for ax, key, label in zip(axes, ["rms_difference_m_per_s", "speed_ratio", "vector_correlation"],
                              ["vector RMS difference (m/s)", "speed ratio model/clim.",
                               "pattern correlation"]):
        ax.bar(labels, [value(m, key) for m in months], color="tab:blue")
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[1].axhline(1.0, color="black", linewidth=0.8)
    fig.suptitle("Model monthly mean drift against the NSIDC-0116 climatology")
    plotting.save(fig, os.path.join(args.output, "monthly_skill.png"), DPI)

    shown = [m for m in (1, 4, 7, 10) if any(int(p["month"]) == m for p in points)]
    if shown:
        # Every other point (200 km apart), arrows of 100 km per 2 cm/s: quiver's scale is the
        # velocity per unit of arrow length, here (m/s) per km.
        per_km = 0.02 / 100.0
        fig, axes = plt.subplots(2, 2, figsize=(11, 11), squeeze=False)
        for ax, month in zip(axes.flat, shown):
            sel = [p for p in points if int(p["month"]) == month
                   and round(float(p["x_m"]) / 1e5) % 2 == 0 and round(float(p["y_m"]) / 1e5) % 2 == 0]
            if not sel:
                sel = [p for p in points if int(p["month"]) == month]
            x = [float(p["x_m"]) / KM for p in sel]
            y = [float(p["y_m"]) / KM for p in sel]
            map_geometry.draw_arctic_land(ax, "climatology figures.py", KM)
            for u_key, v_key, colour, label in (("climatology_u", "climatology_v", "tab:red",
                                                 "NSIDC-0116 climatology"),
                                                ("model_u", "model_v", "tab:blue", "model")):
                ax.quiver(x, y, [float(p[u_key]) for p in sel], [float(p[v_key]) for p in sel],
                          color=colour, angles="xy", scale_units="xy", scale=per_km, width=0.003,
                          label=label)
            margin = 300.0
            ax.set_xlim(min(x) - margin, max(x) + margin)
            ax.set_ylim(min(y) - margin, max(y) + margin)
            ax.set_aspect("equal")
            ax.set_title(MONTHS[month - 1] + " mean drift (arrow of 100 km = 2 cm/s)")
            ax.set_xlabel("x (km, EPSG:3413)")
            ax.set_ylabel("y (km)")
        axes[0][0].legend(loc="lower left", fontsize=8)
        plotting.save(fig, os.path.join(args.output, "drift_maps.png"), DPI)

    lines = [args.header, "",
             "| month | days | points | model speed (m/s) | clim. speed (m/s) | speed ratio | "
             "vector RMS (m/s) | pattern corr. |",
             "|---|---|---|---|---|---|---|---|"]

    def row(name, m):
        def f(key, digits):
            v = m[key]
            return "n/a" if v is None else f"{v:.{digits}f}"
        return (f"| {name} | {m['days']} | {m['points']} | {f('model_speed_m_per_s', 4)} | "
                f"{f('climatology_speed_m_per_s', 4)} | {f('speed_ratio', 2)} | "
                f"{f('rms_difference_m_per_s', 4)} | {f('vector_correlation', 3)} |")
    for m in months:
        lines.append(row(MONTHS[m["month"] - 1], m))
    lines.append(row("all", summary["all"]))
    plotting.write_text(os.path.join(args.output, "results.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
