#!/usr/bin/python3
"""The figure of `seaice forecast` (assimilation/include/seaice/assimilation/forecast.h): RMS of
the daily velocity against lead time for the forecast from the analysis, persistence, the free run
and climatology.

    forecast_figure.py LEADS.json OUT.png

LEADS.json holds {"leads": [{lead_days, rms_forecast_m_per_s, rms_persistence_m_per_s,
rms_free_m_per_s, rms_climatology_m_per_s}, ...]} as forecast.json does."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotting  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        leads = json.load(f)["leads"]
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    lead = [e["lead_days"] for e in leads]
    for key, label, style in [("rms_forecast_m_per_s", "forecast from the analysis", "o-"),
                              ("rms_persistence_m_per_s", "persistence", "s--"),
                              ("rms_free_m_per_s", "free run", "^-."),
                              ("rms_climatology_m_per_s", "climatology (NSIDC-0116)", "d:")]:
        values = [e[key] for e in leads]
        if all(v is not None for v in values):
            ax.plot(lead, values, style, label=label)
    ax.set_xlabel("lead time (days)")
    ax.set_ylabel("daily-velocity RMS (m/s)")
    ax.set_xticks(lead)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    plotting.save(fig, sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
