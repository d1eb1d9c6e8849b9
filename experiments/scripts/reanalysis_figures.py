#!/usr/bin/python3
"""The figures of `seaice reanalysis` (assimilation/include/seaice/assimilation/reanalysis.h):

  reanalysis_monthly.png  daily-velocity RMS per month at the withheld buoy-days, the analysis
                          against the free run and both statistical baselines, for the folds by
                          buoy id and (when run) the leave-region-out folds;
  reanalysis_maps.png     maps of the product: the mean daily ice speed, the mean of the
                          analysis's error estimate (gridded_daily.nc velocity_error, where the
                          product has one) and, with corrections.nc, the mean ocean-current
                          correction (colour: its speed; arrows: its direction).

    reanalysis_figures.py DIR

DIR holds reanalysis.json and the product's gridded_daily.nc (and corrections.nc). Prints the
names of the figures it wrote, one per line."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import map_geometry  # noqa: E402
import plotting  # noqa: E402

KM = 1e3
DPI = 110
ROWS = [("rms_withheld_m_per_s", "analysis", "o-"),
        ("rms_free_m_per_s", "free run", "^-."),
        ("rms_interpolation_m_per_s", "interpolation of the used buoys", "s--"),
        ("rms_free_plus_oi_m_per_s", "free run + interpolated innovations", "d:")]


def monthly_figure(report, path):
    plt = plotting.pyplot()
    panels = [("monthly", "folds by buoy id")]
    if report.get("region_monthly"):
        panels.append(("region_monthly", "leave-region-out"))
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8), squeeze=False,
                             sharey=True)
    for ax, (key, title) in zip(axes[0], panels):
        months = report[key]
        labels = [m["month"] for m in months]
        for field, label, style in ROWS:
            values = [m.get(field) for m in months]
            if all(v is not None for v in values):
                ax.plot(range(len(labels)), values, style, label=label)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels([m[5:] for m in labels])
        ax.set_xlabel(labels[0][:4] + " month" if labels else "month")
        ax.set_title(title, fontsize=10)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("daily-velocity RMS at withheld buoys (m/s)")
    axes[0][0].legend(fontsize=7)
    plotting.save(fig, path, dpi=DPI)


def masked(dataset, name):
    import numpy as np
    values = dataset[name][:]
    return np.ma.masked_invalid(np.ma.masked_greater(values, 1e30))


def map_panel(ax, fig, x, y, field, label, cmap, projection, extent):
    """A field on its raster (x, y in m) under the land (drawn over it: the corrections are defined
    over land too), in the product's extent (km)."""
    mesh = ax.pcolormesh(x / KM, y / KM, field, cmap=cmap, shading="nearest", zorder=-1)
    fig.colorbar(mesh, ax=ax, shrink=0.8)
    ax.set_title(label, fontsize=9)
    if projection == "EPSG:3413":
        map_geometry.draw_arctic_land(ax, "reanalysis_figures.py", KM)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (km)")


def maps_figure(directory, path):
    import netCDF4
    import numpy as np
    plt = plotting.pyplot()
    gridded = netCDF4.Dataset(os.path.join(directory, "gridded_daily.nc"))
    gridded.set_auto_mask(False)
    projection = "EPSG:3413" if "grid_mapping_name" in gridded["crs"].ncattrs() else "cartesian"
    x, y = gridded["x"][:], gridded["y"][:]
    u, v = masked(gridded, "u"), masked(gridded, "v")
    speed = np.ma.sqrt(u * u + v * v).mean(axis=0)
    panels = [(x, y, speed, "mean daily ice speed (m/s)", "viridis")]
    if "velocity_error" in gridded.variables:
        error = masked(gridded, "velocity_error").mean(axis=0)
        panels.append((x, y, error, "mean error estimate, each component (m/s)", "magma_r"))
    corrections_path = os.path.join(directory, "corrections.nc")
    arrows = None
    if os.path.exists(corrections_path):
        corrections = netCDF4.Dataset(corrections_path)
        corrections.set_auto_mask(False)
        cx, cy = corrections["x"][:], corrections["y"][:]
        cu = masked(corrections, "current_correction_u").mean(axis=0)
        cv = masked(corrections, "current_correction_v").mean(axis=0)
        panels.append((cx, cy, np.ma.sqrt(cu * cu + cv * cv),
                       "mean ocean-current correction (m/s)", "cividis"))
        step = max(1, len(cx) // 16)
        arrows = (cx[::step], cy[::step], cu[::step, ::step], cv[::step, ::step])
    fig, axes = plt.subplots(1, len(panels), figsize=(4.8 * len(panels), 4.4), squeeze=False,
                             layout="constrained")
    for k, (ax, (px, py, field, label, cmap)) in enumerate(zip(axes[0], panels)):
        map_panel(ax, fig, px, py, field, label, cmap, projection,
                  (x[0] / KM, x[-1] / KM, y[0] / KM, y[-1] / KM))
        if k == len(panels) - 1 and arrows is not None:
            ax_x, ax_y, au, av = arrows
            gx, gy = np.meshgrid(ax_x / KM, ax_y / KM)
            ax.quiver(gx, gy, au, av, color="white", zorder=3, width=0.004)
    axes[0][0].set_ylabel("y (km)")
    days = len(gridded["time"][:])
    fig.suptitle(f"The reanalysis over {days} days", fontsize=10)
    plotting.save(fig, path, dpi=DPI)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    directory = sys.argv[1]
    with open(os.path.join(directory, "reanalysis.json")) as f:
        report = json.load(f)
    monthly = os.path.join(directory, "reanalysis_monthly.png")
    monthly_figure(report, monthly)
    print(os.path.basename(monthly))
    if os.path.exists(os.path.join(directory, "gridded_daily.nc")):
        maps = os.path.join(directory, "reanalysis_maps.png")
        maps_figure(directory, maps)
        print(os.path.basename(maps))


if __name__ == "__main__":
    main()
