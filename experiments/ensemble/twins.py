#!/usr/bin/python3
"""The identical twins of the ensemble filter (docs/ensemble.md) on experiments/scenes/twin-box.toml:
20 members over 10 daily cycles, C_a and alpha analysed, the truth at C_a 0.0015 and alpha 24 deg
against the scene's 0.0012 and 30. Cases: the truth's forcing known (no wind error in truth or
members); a wind error of 0.5 m/s and of 1 m/s per component (one realisation of the members' own
error model each, six realisations); the wind error of 0.5 m/s with P* analysed as well. Writes
OUT/twins.md with the commit, the load and every command (about 2 minutes on 2 cores).

    /usr/bin/python3 experiments/ensemble/twins.py [--output DIR] [--work DIR] [--seeds N]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SEAICE = os.environ.get("SEAICE", os.path.join(ROOT, "build", "bin", "seaice"))
SCENE = "experiments/scenes/twin-box.toml"
TRUTH = "physics.air_drag_coefficient=0.0015,physics.air_turning_angle_deg=24"
COMMON = ["ensemble.observation_sd_m_per_s=0.005", "ensemble.current_sd_m_per_s=0"]
PSTAR = ('ensemble.parameters="physics.air_drag_coefficient,physics.air_turning_angle_deg,'
         'physics.ice_strength_pstar"')
COMMANDS = []


def twin(directory, wind_sd, seed, extra=()):
    sets = COMMON + ["ensemble.wind_sd_m_per_s=%g" % wind_sd] + list(extra)
    args = ["ensemble-twin", SCENE, "--output", directory, "--truth", TRUTH, "--days", "10",
            "--members", "20", "--truth-seed", str(seed)]
    for s in sets:
        args += ["--set", s]
    COMMANDS.append(" ".join(["seaice"] + [a if " " not in a and '"' not in a else "'%s'" % a
                                           for a in args]).replace(ROOT + os.sep, ""))
    subprocess.run([SEAICE] + args, check=True, capture_output=True)
    with open(os.path.join(directory, "ensemble_twin.json")) as f:
        return json.load(f)


def row(name, results):
    def rms(v):
        return math.sqrt(sum(x * x for x in v) / len(v))
    drag = [100 * r["parameters"][0]["relative_error"] for r in results]
    turning = [r["parameters"][1]["error"] for r in results]
    z = [r["parameters"][p]["error_in_sds"] for r in results for p in (0, 1)]
    ssr = [r["spread_skill_ratio_withheld"] for r in results]
    mean_run = [r["withheld_rms_m_per_s"]["ensemble_mean_run"] for r in results]
    free = [r["withheld_rms_m_per_s"]["free"] for r in results]
    best = [min(r["withheld_rms_m_per_s"]["interpolation"],
                r["withheld_rms_m_per_s"]["free_plus_interpolated_innovations"]) for r in results]
    within = sum(1 for d, t in zip(drag, turning) if abs(d) <= 5 and abs(t) <= 3)
    extra = ""
    if len(results[0]["parameters"]) > 2:
        extra = " (P* ln error RMS %.2f)" % rms([math.log(r["parameters"][2]["estimate"] /
                                                         r["parameters"][2]["truth"])
                                                for r in results])
    return ("| %s | %d | %.1f (%.1f) | %.2f (%.2f) | %.2f | %d of %d | %.2f-%.2f | %.4f | %.4f | "
            "%.4f |%s" % (name, len(results), rms(drag), max(map(abs, drag)), rms(turning),
                          max(map(abs, turning)), rms(z), within, len(results), min(ssr), max(ssr),
                          sum(mean_run) / len(mean_run), sum(best) / len(best),
                          sum(free) / len(free), extra))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=os.path.join(ROOT, "docs", "ensemble"))
    parser.add_argument("--work", default=os.path.join(ROOT, "build", "experiments", "ensemble"))
    parser.add_argument("--seeds", type=int, default=6)
    args = parser.parse_args(argv)
    os.chdir(ROOT)
    os.makedirs(args.output, exist_ok=True)
    os.makedirs(args.work, exist_ok=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    with open("/proc/loadavg") as f:
        load_before = " ".join(f.read().split()[:3])
    start = time.time()
    seeds = range(1, args.seeds + 1)
    cases = [("forcing known", [twin(os.path.join(args.work, "known"), 0.0, 0)])]
    for wind in (0.5, 1.0):
        cases.append(("wind error %.1f m/s" % wind,
                      [twin(os.path.join(args.work, "wind%g-%d" % (wind, s)), wind, s)
                       for s in seeds]))
    cases.append(("wind error 0.5 m/s, P* analysed too",
                  [twin(os.path.join(args.work, "pstar-%d" % s), 0.5, s, [PSTAR]) for s in seeds]))
    elapsed = time.time() - start
    with open("/proc/loadavg") as f:
        load_after = " ".join(f.read().split()[:3])
    lines = [
        "# Identical twins of the ensemble filter",
        "",
        "Written by `/usr/bin/python3 experiments/ensemble/twins.py` at commit %s; %.0f s on the "
        "project's 2-core machine, load %s before and %s after. The method and the settings are "
        "in [docs/ensemble.md](../ensemble.md)." % (commit, elapsed, load_before, load_after),
        "",
        "The twin box, 20 members, 10 daily cycles, half the synthetic buoys used (split 1/2 by "
        "id), C_a and alpha analysed (truth 0.0015 and 24 deg, the members' priors centred on "
        "the scene's 0.0012 and 30 deg). Errors are the ensemble mean's after the last cycle; the "
        "error in sds is over both parameters; the spread-skill ratio is the forecast's at the "
        "withheld buoys after the 3-day spin-up (1 for a consistent ensemble); the RMS columns "
        "are the daily velocity at the withheld buoys (m/s) of the ensemble-mean run, of the "
        "better of the two statistical baselines and of the free run.",
        "",
        "| case | truths | C_a error %, RMS (max) | alpha error deg, RMS (max) | error in sds, RMS | "
        "within 5% and 3 deg | spread-skill | mean run | best baseline | free |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    lines += [row(name, results) for name, results in cases]
    lines += ["", "Commands:", "", "```"] + COMMANDS + ["```", ""]
    with open(os.path.join(args.output, "twins.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines[:16]))


if __name__ == "__main__":
    main(sys.argv[1:])
