#!/usr/bin/python3
"""docs/sensitivity.md from a sensitivity sweep's sweep.csv: the paper's Tables 2 and 3
(Lindsay and Stern 2003) with this model's numbers beside the paper's, a figure of each adjusted
value's change from the standard case, the run's facts (machine, load, wall time), and the
discussion kept in experiments/sensitivity/discussion.md.

    /usr/bin/python3 experiments/sensitivity/tables.py runs/sensitivity/sweep.csv --days 60 \\
        --buoys PATH --wall-seconds S --output docs/sensitivity.md --figure docs/figures/sensitivity.png
"""
import argparse
import csv
import math
import os
import platform
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import plotting  # noqa: E402

# The paper's Tables 2 and 3: (scene key, scene-file value) -> (label, standard, adjusted,
# speed bias fraction, angle bias deg, RMS m/s, median binned R^2). The standard case first.
PAPER_STANDARD = (0.021, 2.9, 0.062, 0.637)
TABLE2 = [
    ("numerics.sph_length_km", "100", "L (km)", "150", "100", (0.042, 2.6, 0.061, 0.628)),
    ("numerics.sph_length_km", "300", "L (km)", "150", "300", (0.051, 3.0, 0.063, 0.632)),
    ("numerics.neighbours", "10", "N_neibs", "20", "10", (0.046, 2.1, 0.064, 0.631)),
    ("numerics.neighbours", "30", "N_neibs", "20", "30", (0.038, 2.7, 0.063, 0.632)),
    ("numerics.velocity_tolerance_m_per_s", "0.001", "e_u (m/s)", "0.0001", "0.001",
     (0.021, 1.9, 0.064, 0.629)),
    ("numerics.velocity_tolerance_m_per_s", "0.0005", "e_u (m/s)", "0.0001", "0.0005",
     (0.023, 2.7, 0.064, 0.636)),
    ("numerics.smoothing_length_km", "0", "L_smth (km)", "100", "none", (0.046, 4.9, 0.064, 0.626)),
    ("numerics.smoothing_length_km", "200", "L_smth (km)", "100", "200", (0.005, 3.0, 0.062, 0.636)),
]
TABLE3 = [
    ("physics.air_drag_coefficient", "0.0011", "C_g", "0.0012", "0.0011",
     (-0.036, 3.0, 0.062, 0.640)),
    ("physics.air_drag_coefficient", "0.0013", "C_g", "0.0012", "0.0013", (0.079, 3.5, 0.064, 0.633)),
    ("physics.air_turning_angle_deg", "20", "alpha (deg)", "30", "20", (0.026, -7.0, 0.063, 0.637)),
    ("physics.air_turning_angle_deg", "40", "alpha (deg)", "30", "40", (0.039, 14.3, 0.066, 0.630)),
    ("physics.ice_strength_pstar", "2500", "P* (N/m^2)", "5000", "2500", (0.046, 1.6, 0.062, 0.632)),
    ("physics.ice_strength_pstar", "10000", "P* (N/m^2)", "5000", "10000",
     (-0.094, 6.2, 0.061, 0.607)),
    ("physics.ellipse_aspect_ratio", "1", "e", "2", "1", (-0.013, 3.6, 0.061, 0.615)),
    ("physics.ellipse_aspect_ratio", "4", "e", "2", "4", (0.034, 2.0, 0.062, 0.638)),
]
STATS = ["speed_bias_fraction", "angle_bias_deg", "rms_vector_difference_m_per_s",
         "median_binned_r2"]
STAT_LABELS = ["speed bias (fraction)", "angle bias (deg)", "RMS (m/s)", "median binned R^2"]
FORMATS = ["{:+.3f}", "{:+.1f}", "{:.4f}", "{:.3f}"]


def number(text):
    return float(text) if text not in ("", None) else math.nan


def read_rows(path, base=()):
    """Rows by their setting: the varied keys that are set, less the base keys every member has."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    keys = [k for k in rows[0].keys() if "." in k and k not in base]
    by_setting = {}
    for row in rows:
        set_keys = [(k, row[k]) for k in keys if row[k] != ""]
        by_setting[tuple(set_keys)] = row
    return by_setting


def same_value(a, b):
    try:
        return float(a) == float(b)
    except ValueError:
        return a == b


def find(by_setting, key, value):
    for setting, row in by_setting.items():
        if len(setting) == 1 and setting[0][0] == key and same_value(setting[0][1], value):
            return row
    return None


def cell(row, stat, fmt):
    if row is None:
        return "not run"
    if row["status"] != "ok":
        return "failed"
    v = number(row[stat])
    return "n/a" if math.isnan(v) else fmt.format(v)


def table(title, entries, standard, by_setting):
    lines = [f"### {title}", "",
             "| parameter | standard | adjusted | " +
             " | ".join(f"{s} model / paper" for s in STAT_LABELS) + " | vector corr. | wall (s) |",
             "|---|---|---|" + "---|" * (len(STATS) + 2)]

    def line(label, std, adjusted, row, paper):
        values = []
        for stat, fmt, p in zip(STATS, FORMATS, paper):
            values.append(f"{cell(row, stat, fmt)} / {fmt.format(p)}")
        corr = cell(row, "vector_correlation", "{:.3f}")
        wall = row["wall_seconds"] if row is not None else ""
        return f"| {label} | {std} | {adjusted} | " + " | ".join(values) + f" | {corr} | {wall} |"

    lines.append(line("standard case", "", "", standard, PAPER_STANDARD))
    for key, value, label, std, adjusted, paper in entries:
        lines.append(line(label, std, adjusted, find(by_setting, key, value), paper))
    return lines


def figure(path, standard, by_setting, explicit_standard=None, explicit=None):
    plt = plotting.pyplot()
    import matplotlib.ticker
    entries = TABLE2 + TABLE3
    labels = [f"{e[2]} {e[4]}" for e in entries]
    fig, axes = plt.subplots(1, 4, figsize=(16, 6), sharey=True)
    y = list(range(len(entries)))
    for ax, stat, name, ps in zip(axes, STATS, STAT_LABELS, range(4)):
        model = []
        for key, value, *_ in entries:
            # The e_u rows against the explicit solver's own standard case.
            use_explicit = key == "numerics.velocity_tolerance_m_per_s" and explicit is not None
            row = find(explicit if use_explicit else by_setting, key, value)
            base = explicit_standard if use_explicit else standard
            ok = row is not None and row["status"] == "ok" and base is not None
            model.append(number(row[stat]) - number(base[stat]) if ok else math.nan)
        paper = [e[5][ps] - PAPER_STANDARD[ps] for e in entries]
        ax.barh([v + 0.2 for v in y], model, height=0.4, label="this model (2024)")
        ax.barh([v - 0.2 for v in y], paper, height=0.4, label="paper (1998)")
        ax.axvline(0, color="k", lw=0.8)
        ax.set_title(f"change of {name}\nfrom the standard case", fontsize=10)
        ax.grid(axis="x", alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
        ax.tick_params(axis="x", labelsize=8)
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(labels)
    axes[0].invert_yaxis()
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    plotting.save(fig, path, dpi=110, tight=False, make_dirs=True)


def machine():
    return f"{plotting.cpu_model()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("sweep_csv")
    parser.add_argument("--days", type=float, required=True)
    parser.add_argument("--buoys", default="")
    parser.add_argument("--wall-seconds", type=float, default=math.nan)
    parser.add_argument("--load-before", default="")
    parser.add_argument("--load-after", default="")
    parser.add_argument("--threads", default="")
    parser.add_argument("--mpirun", default="")
    parser.add_argument("--explicit-csv", default="",
                        help="sweep.csv of members-explicit.csv (the e_u rows)")
    parser.add_argument("--explicit-days", type=float, default=math.nan)
    parser.add_argument("--output", required=True)
    parser.add_argument("--figure", required=True)
    parser.add_argument("--discussion",
                        default=os.path.join(os.path.dirname(__file__), "discussion.md"))
    parser.add_argument("--base", action="append", default=[],
                        help="KEY=VALUE set on every member (not a sensitivity row); repeatable")
    args = parser.parse_args()

    base = dict(item.split("=", 1) for item in args.base)
    by_setting = read_rows(args.sweep_csv, base)
    standard = by_setting.get(())
    commit = plotting.git_commit()
    n_obs = standard["n_observations"] if standard else "?"
    if base:
        setting = " ".join(f"{k}={v}" for k, v in base.items())
        generated = ("Generated by `BASE=\"" + setting + "\" experiments/sensitivity/run.sh` "
                     "(`seaice sweep` over `experiments/sensitivity/members.csv` with those "
                     "settings added to every member, then `experiments/sensitivity/tables.py "
                     "--base ...`); the paper's discussion is in `docs/sensitivity.md`, which "
                     "has the same tables for the default model.")
    else:
        generated = ("Generated by `experiments/sensitivity/run.sh` (`seaice sweep` over "
                     "`experiments/sensitivity/members.csv`, then "
                     "`experiments/sensitivity/tables.py`); the discussion at the end is "
                     "`experiments/sensitivity/discussion.md`.")
    title = "# Sensitivity study: the paper's Tables 2 and 3 on the 2024 scene"
    if base:
        title += ", " + ", ".join(f"{k} = {v}" for k, v in base.items())
    out = [title, "", generated, "",
           f"- Scene: `experiments/scenes/arctic-2024.toml` (mEVP stress solver, the project's "
           f"defaults"
           + "".join(f", `{k} = {v}`" for k, v in base.items())
           + f"), **{args.days:g} days from 1 January 2024** "
           + ("(the whole season the buoy and forcing data cover; "
              if args.days >= 244 else "(reduced window; ")
           + "the paper scored the whole of 1998 after a one-year spin-up).",
           f"- Buoys: `{args.buoys}`; {n_obs} buoy-days in the standard case; every member is "
           f"scored by `seaice validate`'s statistics (displacement velocity, 100 km SPH "
           f"operator, 160 km x 1 month bins with >= 10 observations).",
           f"- Machine: {machine()}; members {args.threads} at a time"
           + (f" under `{args.mpirun}`" if args.mpirun else " on std::threads")
           + ", 1 OpenMP thread each.",
           f"- Wall time of the sweeps (the mEVP members, then the explicit ones): "
           f"**{args.wall_seconds:.0f} s** "
           f"(load average before {args.load_before}, after {args.load_after}: the machine was "
           f"shared with other jobs); commit {commit}.", "",
           "Each cell is *this model / the paper*. Angle bias: the unweighted mean of the "
           "turning angle, positive when the model turns left (counter-clockwise) of the buoy, "
           "as in the paper's tables. \"n/a\": no value (e.g. no bin with 10 observations).", ""]
    out += table("Table 2: numerical parameters", TABLE2, standard, by_setting)
    out += ["", "The e_u rows of this table are \"not run\" with the default mEVP solver, which "
            "has no velocity tolerance; they are below with the paper's explicit solver.", ""]
    if args.explicit_csv:
        explicit = read_rows(args.explicit_csv)

        def explicit_row(tolerance):
            for setting, row in explicit.items():
                values = dict(setting)
                if same_value(values.get("numerics.velocity_tolerance_m_per_s", ""), tolerance):
                    return row
            return None

        rows = [("numerics.velocity_tolerance_m_per_s", v, "e_u (m/s), explicit", "0.0001", v, p)
                for (k, v, _, _, _, p) in TABLE2 if k == "numerics.velocity_tolerance_m_per_s"]
        shadow = {(("numerics.velocity_tolerance_m_per_s", v),): explicit_row(v)
                  for _, v, *_ in rows}
        out += table(f"Table 2, e_u rows: explicit RKF45 solver, {args.explicit_days:g} days from "
                     "1 January 2024", rows, explicit_row("0.0001"), shadow)
        out += ["", "(The standard case of this table is the explicit solver at the paper's "
                "e_u = 0.0001 m/s on the same shorter window, so the rows compare with it, not "
                f"with the {args.days:g}-day mEVP standard case.) Substeps and RHS evaluations of "
                "the explicit "
                "members:", "", "| e_u (m/s) | substeps accepted | rejected | RHS evaluations | "
                "wall (s) |", "|---:|---:|---:|---:|---:|"]
        for tolerance in ("0.0001", "0.0005", "0.001"):
            row = explicit_row(tolerance)
            if row is not None and row["status"] == "ok":
                out.append(f"| {tolerance} | {row['substeps_accepted']} | "
                           f"{row['substeps_rejected']} | {row['rhs_evaluations']} | "
                           f"{row['wall_seconds']} |")
        out.append("")
    out += table("Table 3: physical parameters", TABLE3, standard, by_setting)
    failed = [(s, r) for s, r in by_setting.items() if r["status"] != "ok"]
    if failed:
        out += ["", "Failed members:", ""]
        for s, r in failed:
            out.append(f"- {r['name']}: {r['status']}")
    explicit_shadow, explicit_standard = None, None
    if args.explicit_csv:
        explicit_shadow = {(("numerics.velocity_tolerance_m_per_s", v),): explicit_row(v)
                           for v in ("0.001", "0.0005")}
        explicit_standard = explicit_row("0.0001")
    figure(args.figure, standard, by_setting, explicit_standard, explicit_shadow)
    rel = os.path.relpath(args.figure, os.path.dirname(args.output))
    out += ["", f"![Change from the standard case, this model and the paper]({rel})", "",
            "(The e_u bars of this model: the explicit members against the explicit standard "
            "case.)", ""]
    if os.path.exists(args.discussion):
        out += [open(args.discussion).read().rstrip(), ""]
    plotting.write_text(args.output, "\n".join(out))
    print(f"wrote {args.output} and {args.figure}")


if __name__ == "__main__":
    main()
