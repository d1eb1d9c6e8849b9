#!/usr/bin/python3
"""How much the instantaneous velocity written to cells.nc (u, v: after the step's smoothing with
the coastal cells at rest, new cells and cells returned from land at rest) falls short of the
velocity consistent with the trajectory (u_mean, v_mean: displacement / interval), by distance to
the nearest coastal cell (from the run's last restart file).

    /usr/bin/python3 experiments/scripts/velocity_coast_bias.py RUNDIR
"""
import glob
import sys

import netCDF4
import numpy as np


def main(run):
    restarts = sorted(glob.glob(run + "/restart_*.nc"))
    if not restarts:
        sys.exit(f"velocity_coast_bias.py: {run}: no restart_*.nc (the coastal cells are read there)")
    with netCDF4.Dataset(restarts[-1]) as restart:
        coast_x, coast_y = restart["coast"]["x"][:], restart["coast"]["y"][:]
    with netCDF4.Dataset(run + "/cells.nc") as nc:
        for name in ("u_mean", "v_mean"):
            if name not in nc.variables:
                sys.exit(f"velocity_coast_bias.py: {run}/cells.nc: no variable '{name}'")
        x, y = nc["x"][:], nc["y"][:]
        u, v = nc["u"][:], nc["v"][:]
        u_mean, v_mean = nc["u_mean"][:], nc["v_mean"][:]
    keep = ~np.ma.getmaskarray(u_mean)
    x, y, u, v, u_mean, v_mean = (np.asarray(a)[keep] for a in (x, y, u, v, u_mean, v_mean))
    distance = np.empty(x.size)
    for start in range(0, x.size, 2000):
        dx = x[start:start + 2000, None] - coast_x[None, :]
        dy = y[start:start + 2000, None] - coast_y[None, :]
        distance[start:start + 2000] = np.sqrt((dx * dx + dy * dy).min(axis=1))
    instantaneous, mean = np.hypot(u, v), np.hypot(u_mean, v_mean)
    print(f"{x.size} records with a mean velocity")
    print("| distance to coast | records | mean speed of u, v (m/s) | mean speed of u_mean, v_mean (m/s) | u, v low by |")
    print("|---|---|---|---|---|")
    for low, high in ((0, 100), (100, 200), (200, 400), (400, None)):
        chosen = (distance >= low * 1e3) & (distance < (high or 1e9) * 1e3)
        short = 100.0 * (1.0 - instantaneous[chosen].sum() / mean[chosen].sum())
        band = f"{low}-{high} km" if high else f"> {low} km"
        print(f"| {band} | {chosen.sum()} | {instantaneous[chosen].mean():.4f} | "
              f"{mean[chosen].mean():.4f} | {short:.1f} % |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
