#!/usr/bin/python3
"""Figures of a model run (docs/figures.md), from a run directory written by `seaice run`:

  plot_run.py RUNDIR [--output DIR] [--start DATE] [--days 10] [--mean-days 30]
              [--dates D1,D2,...] [--grid-km 200]

writes, under DIR (default RUNDIR/figures), each to a temporary name and then renamed:
  trajectories_10day.png                 trajectories of all cells over --days days from --start,
                                         coloured by thickness, a black dot at each end point
                                         (Lindsay and Stern 2003, Fig. 1)
  trajectories_30day_mean_velocity.png   trajectories over --mean-days days and the cells' mean
                                         velocity over them, Gaussian-averaged onto a regular grid
                                         of --grid-km and drawn as red vectors (their Fig. 2)
  thickness_<date>.png, compactness_<date>.png   maps at each of --dates (default: the first and
                                         the last output time)

Coastlines: GSHHG (crude) for projection EPSG:3413; for cartesian runs the domain box and the
coastal cells of the run's latest restart_*.nc. Exits 1 with a message naming the path or the
argument on bad input. Runs with Debian's /usr/bin/python3 (numpy, scipy, matplotlib, netCDF4).
"""
import argparse
import datetime
import glob
import os
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cells_nc  # noqa: E402
import map_geometry  # noqa: E402
import plotting  # noqa: E402

# matplotlib is imported by load_matplotlib() once the input has been checked: it costs a second
# or two, and refusing bad input should be quick.
plt = LineCollection = Rectangle = Triangulation = None


def load_matplotlib():
    global plt, LineCollection, Rectangle, Triangulation
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot
    import matplotlib.collections
    import matplotlib.patches
    import matplotlib.tri
    plt = matplotlib.pyplot
    LineCollection = matplotlib.collections.LineCollection
    Rectangle = matplotlib.patches.Rectangle
    Triangulation = matplotlib.tri.Triangulation


DAY = 86400.0  # s
KM = 1000.0  # m
DPI = 120  # of the PNG figures


class PlotError(Exception):
    """Bad input: the message names the file or the argument."""


# ----------------------------------------------------------------------------- reading the run


def parse_date(text, what):
    """'YYYY-MM-DD' or 'YYYY-MM-DD HH:MM[:SS]' (or with a 'T') -> naive datetime (UTC)."""
    try:
        return datetime.datetime.fromisoformat(text.strip().replace("Z", ""))
    except ValueError:
        raise PlotError(f"{what}: '{text}' is not a date (expected YYYY-MM-DD)") from None


class Run:
    """Everything the figures need from a run directory."""

    def __init__(self, run_dir):
        self.dir = run_dir
        if not os.path.isdir(run_dir):
            raise PlotError(f"{run_dir}: no such run directory")
        self.cells_path = os.path.join(run_dir, "cells.nc")
        if not os.path.isfile(self.cells_path):
            raise PlotError(f"{self.cells_path}: missing; {run_dir} is not a run directory "
                            "(seaice run writes cells.nc, scene.toml, summary.json)")
        try:
            self.data = cells_nc.load_cells(self.cells_path)
        except (OSError, ValueError, KeyError) as error:
            raise PlotError(f"{self.cells_path}: cannot read ({error})") from None
        for name in ("x", "y", "u", "v", "thickness", "compactness"):
            if name not in self.data:
                raise PlotError(f"{self.cells_path}: missing variable '{name}'")
        if self.data["time"].size == 0:
            raise PlotError(f"{self.cells_path}: holds no records")
        units = self.data["time_units"]
        if not units.startswith("seconds since "):
            raise PlotError(f"{self.cells_path}: time units '{units}' are not 'seconds since ...'")
        self.origin = parse_date(units[len("seconds since "):], f"{self.cells_path}: time units")
        attributes = self.data["attributes"]
        self.projection = str(attributes.get("projection", "cartesian"))
        self.scene_name = str(attributes.get("scene", os.path.basename(os.path.normpath(run_dir))))
        self.output_times = np.unique(self.data["time"])  # s since origin, increasing
        self.scene = self._read_scene()
        self.coast = self._read_coast()

    def _read_scene(self):
        path = os.path.join(self.dir, "scene.toml")
        if not os.path.isfile(path):
            return {}
        try:
            with open(path, "rb") as handle:
                return tomllib.load(handle)
        except (OSError, tomllib.TOMLDecodeError) as error:
            raise PlotError(f"{path}: cannot read ({error})") from None

    def domain_box(self):
        """(x_min, x_max, y_min, y_max) in m from scene.toml [domain], or None."""
        domain = self.scene.get("domain", {})
        keys = ("x_min_km", "x_max_km", "y_min_km", "y_max_km")
        if not all(key in domain for key in keys):
            return None
        return tuple(float(domain[key]) * KM for key in keys)

    def _read_coast(self):
        """Coastal cell positions (m) from the latest restart_*.nc (group /coast), or None."""
        restarts = sorted(glob.glob(os.path.join(self.dir, "restart_*.nc")))
        if not restarts:
            return None
        import netCDF4
        try:
            with netCDF4.Dataset(restarts[-1]) as nc:
                if "coast" not in nc.groups:
                    return None
                coast = nc.groups["coast"]
                return np.asarray(coast.variables["x"][:]), np.asarray(coast.variables["y"][:])
        except (OSError, KeyError) as error:
            raise PlotError(f"{restarts[-1]}: cannot read the coastal cells ({error})") from None

    def date_of(self, seconds):
        return self.origin + datetime.timedelta(seconds=float(seconds))

    def seconds_of(self, date):
        return (date - self.origin).total_seconds()

    def nearest_output(self, date, what):
        """The output time (s) nearest to `date`; refuses a date outside the run by more than
        one output interval."""
        t = self.seconds_of(date)
        times = self.output_times
        interval = np.diff(times).min() if times.size > 1 else DAY
        if t < times[0] - interval or t > times[-1] + interval:
            raise PlotError(f"{what}: {date:%Y-%m-%d %H:%M} is outside the run "
                            f"({self.date_of(times[0]):%Y-%m-%d %H:%M} to "
                            f"{self.date_of(times[-1]):%Y-%m-%d %H:%M})")
        return times[np.argmin(np.abs(times - t))]

    def window(self, start, days):
        """Records with start <= time <= start + days; returns (rows, covered days)."""
        time = self.data["time"]
        end = start + days * DAY
        eps = 1.0  # s
        rows = np.flatnonzero((time >= start - eps) & (time <= end + eps))
        covered = (time[rows].max() - time[rows].min()) / DAY if rows.size else 0.0
        return rows, covered

    def tracks(self, rows):
        subset = {name: value[rows] for name, value in self.data.items()
                  if isinstance(value, np.ndarray) and value.shape == self.data["time"].shape}
        return cells_nc.trajectories(subset)


# ----------------------------------------------------------------------------- drawing


def new_axes(run):
    fig, ax = plt.subplots(figsize=(7.5, 7.0))
    ax.set_aspect("equal")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    if run.projection != "cartesian":
        ax.set_xlabel(f"x (km, {run.projection})")
        ax.set_ylabel(f"y (km, {run.projection})")
    return fig, ax


def set_extent(run, ax, x, y):
    """Axes limits: the domain box (cartesian) or the cells (others), with a margin."""
    box = run.domain_box() if run.projection == "cartesian" else None
    if box is not None:
        x_min, x_max, y_min, y_max = box
        x_min, x_max = min(x_min, np.min(x)), max(x_max, np.max(x))
        y_min, y_max = min(y_min, np.min(y)), max(y_max, np.max(y))
    else:
        x_min, x_max, y_min, y_max = np.min(x), np.max(x), np.min(y), np.max(y)
    margin = 0.05 * max(x_max - x_min, y_max - y_min, 100.0 * KM)
    ax.set_xlim((x_min - margin) / KM, (x_max + margin) / KM)
    ax.set_ylim((y_min - margin) / KM, (y_max + margin) / KM)


def draw_coast(run, ax):
    """GSHHG land for EPSG:3413; the domain box and the coastal cells for cartesian runs.
    Call after set_extent (the land polygons are clipped to the axes)."""
    if run.projection == "EPSG:3413":
        map_geometry.draw_arctic_land(ax, "plot_run.py", KM)
    elif run.projection == "cartesian":
        box = run.domain_box()
        if box is not None:
            x_min, x_max, y_min, y_max = (v / KM for v in box)
            ax.add_patch(Rectangle((x_min, y_min), x_max - x_min, y_max - y_min, fill=False,
                                   edgecolor="black", linewidth=1.0, zorder=1))
        if run.coast is not None and run.coast[0].size:
            ax.scatter(run.coast[0] / KM, run.coast[1] / KM, s=3, marker="s", color="0.45",
                       linewidths=0, zorder=1, label="coastal cells")
    else:
        print(f"plot_run.py: warning: no coastlines for projection '{run.projection}'",
              file=sys.stderr)


def coverage_note(covered, wanted):
    if covered + 1e-6 >= wanted:
        return ""
    return f" (run covers only {covered:.1f} of {wanted:g} days)"


def track_segments(tracks):
    """Line segments (km) of every track and the mean thickness of each segment's end points."""
    segments, thickness, ends = [], [], []
    for track in tracks.values():
        x, y, h = track["x"] / KM, track["y"] / KM, track["thickness"]
        if x.size >= 2:
            points = np.column_stack([x, y])
            segments.append(np.stack([points[:-1], points[1:]], axis=1))
            thickness.append(0.5 * (h[:-1] + h[1:]))
        ends.append((x[-1], y[-1]))
    if segments:
        return np.concatenate(segments), np.concatenate(thickness), np.array(ends)
    return np.zeros((0, 2, 2)), np.zeros(0), np.array(ends).reshape(-1, 2)


def plot_trajectories(run, start, days, path):
    """Lindsay and Stern (2003) Fig. 1: trajectories coloured by thickness, a black dot at the
    end of each."""
    rows, covered = run.window(start, days)
    tracks = run.tracks(rows)
    segments, thickness, ends = track_segments(tracks)
    fig, ax = new_axes(run)
    set_extent(run, ax, run.data["x"][rows], run.data["y"][rows])
    draw_coast(run, ax)
    vmax = float(np.percentile(thickness, 95)) if thickness.size else 1.0
    lines = LineCollection(segments, array=thickness, cmap="viridis", linewidths=0.8,
                           norm=plt.Normalize(0.0, max(vmax, 1e-3)), zorder=2)
    ax.add_collection(lines)
    ax.scatter(ends[:, 0], ends[:, 1], s=2.5, color="black", linewidths=0, zorder=3)
    fig.colorbar(lines, ax=ax, shrink=0.8, label="mean ice thickness h (m)")
    ax.set_title(f"{run.scene_name}: {days:g}-day trajectories of {len(tracks)} cells from "
                 f"{run.date_of(start):%Y-%m-%d}{coverage_note(covered, days)}\n"
                 "colour: thickness; black dot: end of the trajectory", fontsize=10)
    plotting.save(fig, path, DPI)


def mean_cell_velocity(tracks):
    """Per cell living at least two records of the window: its mean position (m) and mean
    velocity over the window (m/s), the net displacement divided by the elapsed time (the exact
    time mean of the trajectory's velocity)."""
    x, y, u, v = [], [], [], []
    for track in tracks.values():
        elapsed = track["time"][-1] - track["time"][0]
        if elapsed <= 0.0:
            continue
        x.append(track["x"].mean())
        y.append(track["y"].mean())
        u.append((track["x"][-1] - track["x"][0]) / elapsed)
        v.append((track["y"][-1] - track["y"][0]) / elapsed)
    return np.array(x), np.array(y), np.array(u), np.array(v)


def gaussian_grid_average(x, y, u, v, x_nodes, y_nodes, length, reach):
    """SPH-style interpolation of the cells' (u, v) to grid nodes: the Gaussian-weighted average
    sum_j W(r_ij) u_j / sum_j W(r_ij), W = exp(-(r/length)^2), over cells within 3 lengths.
    A node with no cell within `reach` (m) is masked (no ice there). Returns (U, V) on
    meshgrid(x_nodes, y_nodes) as masked arrays."""
    from scipy.spatial import cKDTree
    gx, gy = np.meshgrid(x_nodes, y_nodes)
    nodes = np.column_stack([gx.ravel(), gy.ravel()])
    uu = np.full(nodes.shape[0], np.nan)
    vv = np.full(nodes.shape[0], np.nan)
    if x.size:
        tree = cKDTree(np.column_stack([x, y]))
        nearest, _ = tree.query(nodes)
        neighbours = tree.query_ball_point(nodes, 3.0 * length)
        for k, found in enumerate(neighbours):
            if not found or nearest[k] > reach:
                continue
            found = np.asarray(found)
            r2 = (x[found] - nodes[k, 0]) ** 2 + (y[found] - nodes[k, 1]) ** 2
            weight = np.exp(-r2 / length ** 2)
            uu[k] = np.dot(weight, u[found]) / weight.sum()
            vv[k] = np.dot(weight, v[found]) / weight.sum()
    shape = gx.shape
    return (np.ma.masked_invalid(uu.reshape(shape)), np.ma.masked_invalid(vv.reshape(shape)))


def plot_mean_velocity(run, start, days, grid_km, path):
    """Lindsay and Stern (2003) Fig. 2: trajectories and the mean velocity on a regular grid."""
    rows, covered = run.window(start, days)
    tracks = run.tracks(rows)
    segments, _, ends = track_segments(tracks)
    fig, ax = new_axes(run)
    set_extent(run, ax, run.data["x"][rows], run.data["y"][rows])
    draw_coast(run, ax)
    ax.add_collection(LineCollection(segments, colors="0.25", linewidths=0.5, zorder=2))
    ax.scatter(ends[:, 0], ends[:, 1], s=1.5, color="black", linewidths=0, zorder=3)
    x, y, u, v = mean_cell_velocity(tracks)
    spacing = grid_km * KM
    x_lo, x_hi = (lim * KM for lim in ax.get_xlim())
    y_lo, y_hi = (lim * KM for lim in ax.get_ylim())
    x_nodes = np.arange(np.ceil(x_lo / spacing), np.floor(x_hi / spacing) + 1) * spacing
    y_nodes = np.arange(np.ceil(y_lo / spacing), np.floor(y_hi / spacing) + 1) * spacing
    # A node counts as in the ice when a cell is within one typical cell spacing of it (in a
    # lattice of spacing s every point has a cell within 0.71 s).
    reach = typical_spacing(x, y)
    grid_u, grid_v = gaussian_grid_average(x, y, u, v, x_nodes, y_nodes, spacing, reach)
    box = run.domain_box() if run.projection == "cartesian" else None
    if box is not None:
        gx, gy = np.meshgrid(x_nodes, y_nodes)
        outside = (gx < box[0]) | (gx > box[1]) | (gy < box[2]) | (gy > box[3])
        grid_u = np.ma.masked_where(outside, grid_u)
        grid_v = np.ma.masked_where(outside, grid_v)
    speed = np.ma.sqrt(grid_u ** 2 + grid_v ** 2)
    note = ""
    if speed.count():
        reference = nice_number(float(np.ma.max(speed)))  # m/s
        gx, gy = np.meshgrid(x_nodes / KM, y_nodes / KM)
        # Vectors in km on the map: the fastest draws 0.9 grid spacings long.
        quiver = ax.quiver(gx, gy, grid_u, grid_v, color="red", angles="xy", scale_units="xy",
                           scale=float(np.ma.max(speed)) / (0.9 * grid_km), width=0.004,
                           zorder=4)
        # The key inside the axes on a white patch (bbox_inches="tight" ignores keys outside).
        ax.add_patch(Rectangle((0.74, 0.0), 0.26, 0.07, transform=ax.transAxes, facecolor="white",
                               edgecolor="0.3", linewidth=0.5, zorder=5))
        key = ax.quiverkey(quiver, 0.78, 0.035, reference, f"{100 * reference:g} cm/s",
                           labelpos="E", coordinates="axes", color="red")
        key.set_zorder(6)
    else:
        note = " (no cell lived two outputs: no mean velocity)"
    ax.set_title(f"{run.scene_name}: {days:g}-day trajectories from {run.date_of(start):%Y-%m-%d}"
                 f"{coverage_note(covered, days)}{note}\nred: mean velocity, Gaussian average "
                 f"on a {grid_km:g} km grid", fontsize=10, loc="left")
    plotting.save(fig, path, DPI)


def typical_spacing(x, y):
    """Median distance (m) from a cell to its nearest neighbour; 0 for fewer than 2 cells."""
    if x.size < 2:
        return 0.0
    from scipy.spatial import cKDTree
    distances, _ = cKDTree(np.column_stack([x, y])).query(np.column_stack([x, y]), k=2)
    return float(np.median(distances[:, 1]))


def nice_number(value):
    """1, 2 or 5 times a power of ten, at or just below `value` (> 0)."""
    if not value > 0.0:
        return 1.0
    power = 10.0 ** np.floor(np.log10(value))
    for factor in (5.0, 2.0, 1.0):
        if factor * power <= value:
            return factor * power
    return power


def field_map(ax, x, y, values, cmap, vmin, vmax):
    """Fills between the cells (Gouraud-shaded Delaunay triangles, leaving out the triangles with
    an edge longer than 3 typical cell spacings: openings, coasts, the domain edge); falls back
    to a scatter of the cells when there are too few for triangles."""
    norm = plt.Normalize(vmin, vmax)
    if x.size >= 3:
        try:
            tri = Triangulation(x / KM, y / KM)
            cx, cy = tri.x[tri.triangles], tri.y[tri.triangles]  # (triangles, 3) corners, km
            edges = np.hypot(cx - np.roll(cx, 1, axis=1), cy - np.roll(cy, 1, axis=1))
            longest = edges.max(axis=1)
            tri.set_mask(longest > 3.0 * np.median(edges))
            return ax.tripcolor(tri, values, shading="gouraud", cmap=cmap, norm=norm, zorder=2)
        except (ValueError, RuntimeError) as error:
            print(f"plot_run.py: warning: no triangulation of the cells ({error}); scatter instead",
                  file=sys.stderr)  # collinear cells: no triangulation
    return ax.scatter(x / KM, y / KM, c=values, s=8, cmap=cmap, norm=norm, zorder=2)


def plot_field(run, time, field, path):
    rows = np.flatnonzero(run.data["time"] == time)
    x, y, values = run.data["x"][rows], run.data["y"][rows], run.data[field][rows]
    fig, ax = new_axes(run)
    set_extent(run, ax, x, y)
    draw_coast(run, ax)
    if field == "thickness":
        vmax = max(float(np.percentile(values, 95)) if values.size else 1.0, 1e-3)
        mappable = field_map(ax, x, y, values, "viridis", 0.0, vmax)
        label, name = "mean ice thickness h (m)", "Thickness"
    else:
        mappable = field_map(ax, x, y, values, "Blues_r", 0.0, 1.0)
        label, name = "compactness A (1)", "Compactness"
    ax.scatter(x / KM, y / KM, s=0.3, color="black", linewidths=0, zorder=3)
    fig.colorbar(mappable, ax=ax, shrink=0.8, label=label)
    ax.set_title(f"{run.scene_name}: {name} at {run.date_of(time):%Y-%m-%d %H:%M} "
                 f"({rows.size} cells, dots)", fontsize=10)
    plotting.save(fig, path, DPI)


# ----------------------------------------------------------------------------- command


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUNDIR", help="directory written by `seaice run`")
    parser.add_argument("--output", help="where the PNGs go (default RUNDIR/figures)")
    parser.add_argument("--start", help="start date of the trajectories (default: first output)")
    parser.add_argument("--days", type=float, default=10.0,
                        help="length of the trajectories of trajectories_10day.png (days)")
    parser.add_argument("--mean-days", type=float, default=30.0,
                        help="length of the trajectories and of the velocity mean of "
                             "trajectories_30day_mean_velocity.png (days)")
    parser.add_argument("--dates", help="comma-separated dates of the thickness and compactness "
                                        "maps (default: the first and the last output)")
    parser.add_argument("--grid-km", type=float, default=200.0,
                        help="spacing of the mean-velocity grid (km)")
    args = parser.parse_args(argv)
    for name in ("days", "mean_days", "grid_km"):
        if not getattr(args, name) > 0.0:
            raise PlotError(f"--{name.replace('_', '-')}: must be positive, got "
                            f"{getattr(args, name)}")
    return args


def main(argv=None):
    try:
        args = parse_arguments(argv)
        run = Run(args.run_dir)
        output = args.output or os.path.join(args.run_dir, "figures")
        start = run.output_times[0]
        if args.start:
            start = run.nearest_output(parse_date(args.start, "--start"), "--start")
        if args.dates:
            map_times = [run.nearest_output(parse_date(text, "--dates"), "--dates")
                         for text in args.dates.split(",") if text.strip()]
        else:
            map_times = sorted({run.output_times[0], run.output_times[-1]})
        try:
            os.makedirs(output, exist_ok=True)
        except OSError as error:
            raise PlotError(f"{output}: cannot create the output directory "
                            f"({error.strerror})") from None
        load_matplotlib()
        written = [os.path.join(output, "trajectories_10day.png"),
                   os.path.join(output, "trajectories_30day_mean_velocity.png")]
        plot_trajectories(run, start, args.days, written[0])
        plot_mean_velocity(run, start, args.mean_days, args.grid_km, written[1])
        for time in map_times:
            stamp = f"{run.date_of(time):%Y-%m-%d}"
            if run.date_of(time).time() != datetime.time(0, 0):
                stamp = f"{run.date_of(time):%Y-%m-%dT%H%M}"
            for field in ("thickness", "compactness"):
                path = os.path.join(output, f"{field}_{stamp}.png")
                plot_field(run, time, field, path)
                written.append(path)
    except PlotError as error:
        print(f"plot_run.py: error: {error}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
