#!/usr/bin/python3
"""Figures for `seaice validate` (run by runValidation with /usr/bin/python3).

Reads OUTPUT/pairs.csv and OUTPUT/bins.csv written by the validation and writes, under
OUTPUT/figures/ (each to a temporary name, then renamed):
  speed_scatter.png    model (first run) against buoy speed
  angle_histogram.png  angle from buoy to model velocity (deg, counter-clockwise positive)
  rms_map.png          RMS vector difference per 160 km bin (all months pooled) in the model plane
  r2_map.png           median over months of the binned R^2 per 160 km bin (bins of >= 10 pairs)
  time_series.png      model and buoy velocity components at the longest-lived buoys
  trajectories.png     buoy tracks and the model's progressive-vector tracks from the same starts
The maps of an EPSG:3413 validation show the GSHHG land and coastline (map_geometry.py), as the
run figures do (plot_run.py).
"""
import argparse
import csv
import math
import os
import statistics
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import map_geometry  # noqa: E402
import plotting  # noqa: E402

KM = 1e3
DPI = 110  # of the PNG figures


def draw_land(ax, projection, extent):
    """GSHHG land and coastline under the data of an EPSG:3413 map, clipped to `extent` (km:
    x_min, x_max, y_min, y_max); nothing for other planes."""
    if projection != "EPSG:3413" or not map_geometry.draw_arctic_land(ax, "validation_figures.py", KM):
        return
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])


def extent_of(xs, ys, pad):
    """Bounds (km) of the points with a margin of `pad` km and 5 %."""
    if not xs:
        return (-1.0, 1.0, -1.0, 1.0)
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    margin = pad + 0.05 * max(x1 - x0, y1 - y0, 100.0)
    return (x0 - margin, x1 + margin, y0 - margin, y1 + margin)


def bin_map(ax, fig, cells, size_km, label, cmap, vmin=None, vmax=None):
    """Squares of side size_km centred on the (x, y) km keys of `cells`, coloured by the value."""
    if not cells:
        return
    squares = [Rectangle((x - size_km / 2, y - size_km / 2), size_km, size_km) for x, y in cells]
    collection = PatchCollection(squares, cmap=cmap, edgecolor="none", zorder=2)
    collection.set_array(list(cells.values()))
    collection.set_clim(vmin, vmax)
    ax.add_collection(collection)
    fig.colorbar(collection, ax=ax, label=label)


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--output", required=True)
    parser.add_argument("--time-series-buoys", type=int, default=3)
    parser.add_argument("--projection", default="EPSG:3413", help="plane of x, y in the CSVs")
    parser.add_argument("--bin-size-km", type=float, default=160.0)
    args = parser.parse_args()
    rows = read_csv(os.path.join(args.output, "pairs.csv"))
    bins = read_csv(os.path.join(args.output, "bins.csv"))
    figures = os.path.join(args.output, "figures")
    os.makedirs(figures, exist_ok=True)
    f = lambda row, key: float(row[key])  # noqa: E731

    bs = [math.hypot(f(r, "buoy_u"), f(r, "buoy_v")) for r in rows]
    ms = [math.hypot(f(r, "run0_u"), f(r, "run0_v")) for r in rows]
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.scatter(bs, ms, s=4, alpha=0.4)
    top = max(bs + ms + [0.01])
    ax.plot([0, top], [0, top], "k--", lw=1)
    ax.set_xlabel("buoy speed (m/s)")
    ax.set_ylabel("model speed (m/s)")
    ax.set_title(f"Daily speeds, {len(rows)} buoy-days")
    plotting.save(fig, os.path.join(figures, "speed_scatter.png"), DPI)

    angles = []
    for r in rows:
        b = complex(f(r, "buoy_u"), f(r, "buoy_v"))
        m = complex(f(r, "run0_u"), f(r, "run0_v"))
        if abs(b) > 0.005 and abs(m) > 0.005:
            angles.append(math.degrees(math.atan2((m / b).imag, (m / b).real)))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.hist(angles, bins=72, range=(-180, 180))
    ax.set_xlabel("angle from buoy to model velocity (deg, counter-clockwise positive)")
    ax.set_ylabel("buoy-days")
    plotting.save(fig, os.path.join(figures, "angle_histogram.png"), DPI)

    plane = f"km, {args.projection}"
    size = args.bin_size_km
    pooled = defaultdict(lambda: [0.0, 0])
    r2_by_bin = defaultdict(list)
    for b in bins:
        key = (float(b["x_centre"]) / KM, float(b["y_centre"]) / KM)
        pooled[key][0] += float(b["rms_vector_difference"]) ** 2 * int(b["count"])
        pooled[key][1] += int(b["count"])
        if b["r2"] != "":
            r2_by_bin[key].append(float(b["r2"]))
    rms = {k: math.sqrt(v[0] / v[1]) for k, v in pooled.items() if v[1] > 0}
    extent = extent_of([k[0] for k in rms], [k[1] for k in rms], 2.0 * size)
    fig, ax = plt.subplots(figsize=(6, 5))
    bin_map(ax, fig, rms, size, "RMS vector difference (m/s)", "viridis")
    draw_land(ax, args.projection, extent)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({plane})")
    ax.set_ylabel(f"y ({plane})")
    ax.set_title(f"RMS per {size:g} km bin, all months pooled")
    plotting.save(fig, os.path.join(figures, "rms_map.png"), DPI)

    r2 = {k: statistics.median(v) for k, v in r2_by_bin.items()}
    fig, ax = plt.subplots(figsize=(6, 5))
    bin_map(ax, fig, r2, size, "median over months of R^2", "magma", 0.0, 1.0)
    draw_land(ax, args.projection, extent)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({plane})")
    ax.set_ylabel(f"y ({plane})")
    ax.set_title(f"Binned R^2, {size:g} km x month, >= 10 pairs")
    plotting.save(fig, os.path.join(figures, "r2_map.png"), DPI)

    by_buoy = defaultdict(list)
    for r in rows:
        by_buoy[r["buoy_id"]].append(r)
    longest = sorted(by_buoy, key=lambda k: -len(by_buoy[k]))[: max(args.time_series_buoys, 1)]
    fig, axes = plt.subplots(len(longest) or 1, 1, figsize=(8, 2.6 * max(len(longest), 1)),
                             squeeze=False)
    for ax, buoy in zip(axes[:, 0], longest):
        series = sorted(by_buoy[buoy], key=lambda r: int(r["day"]))
        days = [int(r["day"]) for r in series]
        for key, colour in (("u", "tab:blue"), ("v", "tab:red")):
            ax.plot(days, [f(r, "buoy_" + key) for r in series], color=colour, label="buoy " + key)
            ax.plot(days, [f(r, "run0_" + key) for r in series], color=colour, ls="--",
                    label="model " + key)
        ax.set_title(f"buoy {buoy}")
        ax.set_ylabel("m/s")
        ax.legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("day (days since 1970-01-01)")
    plotting.save(fig, os.path.join(figures, "time_series.png"), DPI)

    fig, ax = plt.subplots(figsize=(6, 6))
    track_x, track_y = [], []
    for buoy, series in by_buoy.items():
        series = sorted(series, key=lambda r: int(r["day"]))
        bx = [f(r, "x") / 1e3 for r in series]
        by = [f(r, "y") / 1e3 for r in series]
        ax.plot(bx, by, color="k", lw=0.8)
        # Progressive vector of the model velocity from the buoy's first position.
        mx, my = [bx[0]], [by[0]]
        for r in series[:-1]:
            mx.append(mx[-1] + f(r, "run0_u") * 86.4)
            my.append(my[-1] + f(r, "run0_v") * 86.4)
        ax.plot(mx, my, color="tab:orange", lw=0.8)
        track_x += bx + mx
        track_y += by + my
    ax.plot([], [], color="k", label="buoy")
    ax.plot([], [], color="tab:orange", label="model (progressive vector)")
    ax.legend()
    track_extent = extent_of(track_x, track_y, 200.0)
    draw_land(ax, args.projection, track_extent)
    ax.set_xlim(track_extent[0], track_extent[1])
    ax.set_ylim(track_extent[2], track_extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({plane})")
    ax.set_ylabel(f"y ({plane})")
    plotting.save(fig, os.path.join(figures, "trajectories.png"), DPI)


if __name__ == "__main__":
    main()
