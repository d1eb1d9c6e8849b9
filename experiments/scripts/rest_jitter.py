#!/usr/bin/python3
"""Motion of ice that should be at rest (ridging-1d: docs/scenes.md, open problems), by band.

Reads a run's cells.nc and reports, over the records from --from-day on, the RMS instantaneous
speed (u, v: written after the full step's velocity smoothing) and the RMS displacement speed
(u_mean, v_mean: the displacement over the output interval divided by it), for all cells and in
three bands: the 50 km next to the pack's free edge (the smallest x of the cells, the wind blowing
toward +x), the 50 km next to the wall at --wall-km, and the interior between them. In the steady
state of ridging-1d both speeds are zero.

    /usr/bin/python3 experiments/scripts/rest_jitter.py RUN/cells.nc [--from-day 30] [--wall-km 500]
"""
import argparse

import netCDF4
import numpy as np


def rms(values):
    return float(np.sqrt(np.mean(values ** 2))) if values.size else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cells_nc")
    parser.add_argument("--from-day", type=float, default=30.0)
    parser.add_argument("--wall-km", type=float, default=500.0)
    parser.add_argument("--band-km", type=float, default=50.0)
    args = parser.parse_args()
    with netCDF4.Dataset(args.cells_nc) as d:
        t = np.ma.filled(d["time"][:], np.nan)
        x = np.ma.filled(d["x"][:], np.nan)
        speed = np.hypot(np.ma.filled(d["u"][:], np.nan), np.ma.filled(d["v"][:], np.nan))
        moved = np.hypot(np.ma.filled(d["u_mean"][:], np.nan),
                         np.ma.filled(d["v_mean"][:], np.nan))
    keep = t >= args.from_day * 86400.0
    if not keep.any():
        raise SystemExit(f"{args.cells_nc}: no record from day {args.from_day:g} on")
    x, speed, moved, t = x[keep], speed[keep], moved[keep], t[keep]
    records = len(np.unique(t))
    band = args.band_km * 1e3
    edge = float(np.min(x))
    wall = args.wall_km * 1e3
    bands = [("all", np.ones_like(x, dtype=bool)),
             (f"free edge ({args.band_km:g} km)", x < edge + band),
             ("interior", (x >= edge + band) & (x < wall - band)),
             (f"wall ({args.band_km:g} km)", x >= wall - band)]
    print(f"{args.cells_nc}: {records} records from day {args.from_day:g}, "
          f"pack edge at {edge / 1e3:.0f} km")
    print("| band | cells per record | RMS speed (m/s) | RMS displacement speed (m/s) |")
    print("|---|---:|---:|---:|")
    for name, m in bands:
        print(f"| {name} | {m.sum() / records:.0f} | {rms(speed[m]):.4f} | {rms(moved[m]):.4f} |")


if __name__ == "__main__":
    main()
