#!/usr/bin/python3
"""The tables of experiments/ensemble/season.sh from its two runs' assimilation.json."""
import argparse
import datetime
import json
import math
import os
import subprocess


def load(path):
    with open(path) as f:
        return json.load(f)


def monthly_rms(j, run):
    """Per month: (count, RMS) of observed minus model daily velocity at the withheld buoys."""
    out = {}
    for day in j["daily"]:
        s = day[run]["withheld"]
        if s["count"] == 0:
            continue
        month = day["day"][:7]
        n, e2 = out.get(month, (0, 0.0))
        out[month] = (n + s["count"], e2 + s["count"] * s["rms_m_per_s"] ** 2)
    return {m: (n, math.sqrt(e2 / n)) for m, (n, e2) in out.items()}


def monthly_spread_skill(j, start_date, spinup_days, sigma_o):
    """Per month: the forecast's total spread over the RMSE of its mean at the withheld buoys."""
    out = {}
    start = datetime.date.fromisoformat(start_date)
    for c in j["ensemble"]["cycles"]:
        if c["time_s"] < spinup_days * 86400.0 - 1.0:
            continue
        s = c["forecast"]["withheld"]
        if s["count"] == 0:
            continue
        month = (start + datetime.timedelta(seconds=c["time_s"])).isoformat()[:7]
        n, sp2, e2 = out.get(month, (0, 0.0, 0.0))
        out[month] = (n + s["count"], sp2 + s["count"] * (s["spread_m_per_s"] ** 2 + 2 * sigma_o ** 2),
                      e2 + s["count"] * s["rmse_m_per_s"] ** 2)
    return {m: math.sqrt(sp2 / e2) for m, (n, sp2, e2) in out.items() if e2 > 0}


def monthly_inflation(j, start_date):
    """Per month: the mean adaptive inflation the forecasts took (1 without it)."""
    out = {}
    start = datetime.date.fromisoformat(start_date)
    for c in j["ensemble"]["cycles"]:
        month = (start + datetime.timedelta(seconds=c["time_s"])).isoformat()[:7]
        n, s = out.get(month, (0, 0.0))
        out[month] = (n + 1, s + c.get("inflation", 1.0))
    return {m: s / n for m, (n, s) in out.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", required=True)
    parser.add_argument("--report", required=True)
    parser.add_argument("--load", nargs=2, required=True)
    parser.add_argument("--commands", required=True)
    a = parser.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    e = load(os.path.join(a.out, "letkf", "assimilation.json"))
    d = load(os.path.join(a.out, "analysis", "assimilation.json"))
    settings = e["ensemble"]["settings"]
    free = monthly_rms(e, "free")
    ens = monthly_rms(e, "analysis")
    det = monthly_rms(d, "analysis")
    ssr = monthly_spread_skill(e, e["start"][:10], settings["diagnostics_spinup_days"],
                               settings["observation_sd_m_per_s"])
    inflation = monthly_inflation(e, e["start"][:10])
    rows = []
    for month in sorted(ens):
        rows.append("| %s | %d | %.4f | %.4f | %.4f | %s | %.2f |" % (
            month, ens[month][0], free[month][1], ens[month][1],
            det[month][1] if month in det else float("nan"),
            "%.2f" % ssr[month] if month in ssr else "-", inflation.get(month, 1.0)))
    b = e["baselines"]
    en = e["ensemble"]
    parameters = "; ".join("%s %.4g (sd %.2g; scene %.4g)" % (p["key"], p["final_mean"],
                                                               p["final_sd"], p["scene_value"])
                           for p in en["parameters"])
    with open(a.commands) as f:
        commands = f.read().strip()
    text = f"""# The ensemble filter over the 2024 season

Written by `sh experiments/ensemble/season.sh` at commit {commit} on the project's 2-core machine
(load {a.load[0]} before, {a.load[1]} after); experiments/scenes/arctic-2024.toml, {e["model_days"]:g}
days from {e["start"][:10]}, the hourly IABP buoys, half of them used (split 1/2 by id),
{en["members"]} members. The method is in [docs/ensemble.md](../ensemble.md).

Daily-velocity RMS (m/s) at the withheld half per month (each run on its own buoy-days, the same
buoys), and the ensemble forecast's spread-skill ratio at the withheld buoys (total spread over the
RMSE of the mean; 1 for a consistent ensemble; the issue's target 0.7-1.3 in every month), with
the month's mean adaptive inflation of the forecasts (`ensemble.adaptive_inflation`
{settings.get("adaptive_inflation", "off")}; {settings.get("iterations", 1)} analysis step(s) per cycle):

| month | withheld buoy-days | free run | ensemble-mean run | deterministic analysis | spread-skill | inflation |
|---|---:|---:|---:|---:|---:|---:|
{chr(10).join(rows)}

Over the season: the ensemble-mean run {e["withheld_rms_analysis_m_per_s"]:.4f} m/s, the deterministic
analysis {d["withheld_rms_analysis_m_per_s"]:.4f}, the free run {e["withheld_rms_free_m_per_s"]:.4f}; the
interpolation of the used buoys {b["interpolation"]["withheld_rms_m_per_s"]:.4f} and the free run plus
interpolated innovations {b["free_plus_interpolated_innovations"]["withheld_rms_m_per_s"]:.4f} on the
ensemble run's buoy-days. Spread-skill over the season (after the spin-up): used
{en["spread_skill_ratio_used"]:.2f}, withheld {en["spread_skill_ratio_withheld"]:.2f}. The analysed
parameters at the end: {parameters}.

Wall time: the ensemble {e["wall_seconds"]["total"]:.0f} s (its free run beside it), the deterministic
analysis {d["wall_seconds"]["total"]:.0f} s.

Commands:

```
{commands}
```
"""
    with open(a.report, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
