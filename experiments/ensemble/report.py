#!/usr/bin/python3
"""The table of experiments/ensemble/january.sh from its runs' assimilation.json."""
import argparse
import json
import os
import subprocess


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", required=True)
    parser.add_argument("--report", required=True)
    parser.add_argument("--load", nargs=2, required=True)
    parser.add_argument("--commands", required=True)
    a = parser.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    rows, ensemble_rows, parameter_rows = [], [], []
    days = None
    for part in (1, 2):
        e = load(os.path.join(a.out, "letkf-%d" % part, "assimilation.json"))
        d = load(os.path.join(a.out, "analysis-%d" % part, "assimilation.json"))
        days = e["model_days"]
        b = e["baselines"]
        rows.append("| %d/2 | %d | %.4f | %.4f | %.4f | %.4f | %.4f |" % (
            part, e["innovations"]["analysis"]["withheld"]["count"],
            e["withheld_rms_free_m_per_s"], e["withheld_rms_analysis_m_per_s"],
            d["withheld_rms_analysis_m_per_s"], b["interpolation"]["withheld_rms_m_per_s"],
            b["free_plus_interpolated_innovations"]["withheld_rms_m_per_s"]))
        en = e["ensemble"]
        ensemble_rows.append("| %d/2 | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.0f |" % (
            part, en["members"], en["spread_skill_ratio_used"], en["spread_skill_ratio_withheld"],
            en["ensemble_spread_skill_ratio_used"], en["ensemble_spread_skill_ratio_withheld"],
            e["wall_seconds"]["total"], d["wall_seconds"]["total"]))
        for p in en["parameters"]:
            parameter_rows.append("| %d/2 | %s | %.6g | %.6g | %.3g |" % (
                part, p["key"], p["scene_value"], p["final_mean"], p["final_sd"]))
    with open(a.commands) as f:
        commands = f.read().strip()
    text = f"""# The ensemble filter on the January 2024 buoys

Written by `sh experiments/ensemble/january.sh` at commit {commit} on the project's 2-core machine
(load {a.load[0]} before, {a.load[1]} after); {days:g} days from 2024-01-01,
experiments/scenes/arctic-2024.toml, the hourly IABP buoys split in halves by id. The method is in
[docs/ensemble.md](../ensemble.md).

Daily-velocity RMS (m/s) at the withheld half, every column on the same buoy-days (the ensemble
run's scoring; the deterministic analysis on its own buoy-days, the same buoys):

| split | withheld buoy-days | free run | ensemble-mean run | deterministic analysis | interpolation of the used buoys | free run + interpolated innovations |
|---|---:|---:|---:|---:|---:|---:|
{chr(10).join(rows)}

The ensemble: the forecast's spread-skill ratio after the spin-up (total spread, with the
observation error; and the ensemble's spread alone), and the wall time (s) of the ensemble and of
the deterministic analysis runs (each with its free run beside it):

| split | members | used | withheld | ensemble only, used | ensemble only, withheld | ensemble s | analysis s |
|---|---:|---:|---:|---:|---:|---:|---:|
{chr(10).join(ensemble_rows)}

The analysed parameters after the last cycle (ensemble mean and sd):

| split | key | scene | ensemble mean | sd |
|---|---|---:|---:|---:|
{chr(10).join(parameter_rows)}

![The forecast's RMSE and spread, the parameters' ensemble trajectories and the rank histograms,
split 2/2](january.png)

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
