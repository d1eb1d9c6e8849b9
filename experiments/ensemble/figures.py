#!/usr/bin/python3
"""Figures of an ensemble run (`seaice assimilate --method letkf`) from its assimilation.json: the
forecast's RMSE of the ensemble mean and its total spread per cycle at the used and withheld buoys,
the rank histograms, every member's analysed parameters per cycle (the parameters' ensemble
trajectories) and, when it is on, the adaptive inflation per cycle. Writes OUT (a PNG).

    /usr/bin/python3 experiments/ensemble/figures.py RUN/assimilation.json OUT.png
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    with open(argv[0]) as f:
        j = json.load(f)
    e = j["ensemble"]
    sigma_o = e["settings"]["observation_sd_m_per_s"]
    cycles = e["cycles"]
    days = [c["time_s"] / 86400.0 for c in cycles]
    parameters = e["parameters"]
    fig, axes = plt.subplots(2, 1 + len(parameters), figsize=(4.2 * (1 + len(parameters)), 7.0))
    for row, group in enumerate(("used", "withheld")):
        ax = axes[row][0]
        rmse = [c["forecast"][group]["rmse_m_per_s"] for c in cycles]
        spread = [math.sqrt(c["forecast"][group]["spread_m_per_s"] ** 2 + 2 * sigma_o ** 2)
                  if c["forecast"][group]["spread_m_per_s"] is not None else None for c in cycles]
        ax.plot(days, rmse, label="RMSE of the mean")
        ax.plot(days, spread, label="total spread")
        ax.set_title("forecast at the %s buoys (ratio %s)" % (
            group, "%.2f" % e["spread_skill_ratio_" + group]
            if e["spread_skill_ratio_" + group] is not None else "-"))
        ax.set_xlabel("day")
        ax.set_ylabel("m/s")
        ax.legend(fontsize=8)
    for p, parameter in enumerate(parameters):
        ax = axes[0][1 + p]
        members = list(zip(*[c["member_parameters"] for c in cycles]))
        for member in members:
            ax.plot(days, [v[p] for v in member], color="0.6", lw=0.6)
        ax.plot(days, [c["parameter_mean"][p] for c in cycles], color="k", lw=1.5, label="mean")
        ax.set_title(parameter["key"].split(".")[-1])
        ax.set_xlabel("day")
        ax.set_ylabel(parameter["units"])
        ax = axes[1][1 + p]
        if p == 0:
            for group, colour in (("used", "C0"), ("withheld", "C1")):
                counts = e["rank_histogram_" + group]
                total = max(1, sum(counts))
                ax.step(range(len(counts)), [c / total for c in counts], where="mid",
                        color=colour, label=group)
            ax.axhline(1.0 / len(e["rank_histogram_used"]), color="k", lw=0.6)
            ax.set_title("rank histograms")
            ax.set_xlabel("rank of the observation")
            ax.legend(fontsize=8)
        elif p == 1 and any(c.get("inflation", 1.0) != 1.0 for c in cycles):
            ax.plot(days, [c["inflation"] for c in cycles], color="k")
            ax.set_title("adaptive inflation of the forecast")
            ax.set_xlabel("day")
            ax.set_ylabel("variance factor")
        else:
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(argv[1], dpi=90)


if __name__ == "__main__":
    main(sys.argv[1:])
