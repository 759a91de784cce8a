#!/usr/bin/env python3
"""Static optimization per frame on the 92-muscle gait model with ground reactions: OpenSim 4.6
against sinew, in the same run, with the ratio.

The case is the Estimating_Joint_Reaction_Loads tutorial as `scripts/make_gait_so_reference.py`
sets it up (`crates/sinew-analyses/tests/data/gait_so/jrl_setup.xml`: gait2392 with 92 muscles,
GRF on both feet, weak pelvis residuals as PointActuators and TorqueActuators, 1 kHz states,
step_interval 10, IPOPT criterion 1e-4 as the tutorial) over the tutorial's whole range
0.5-1.999 s (151 frames) and over 0.5-0.52 s (3 frames).

* OpenSim: `AnalyzeTool(setup).run()` in a fresh Python process per run. `run/frame` = run() of
  151 frames / 151 (includes initSystem, reading and splining the 1 kHz input, the analysis,
  writing); `marginal/frame` = (run(151) - run(3)) / 148.
* sinew: `sinew static-optimization` on the same model, force set, loads and motion
  (`--actuators --external-loads --start --end --step-interval`), median of `--repeats` runs.
  `SO/frame` is the time the command reports for `run_static_optimization` over the 151 frames
  (target splines over all 1500+ rows, kinematics, paths, mass matrix, A and b, the exact solve)
  divided by 151; `e2e/frame` is the whole process (model and GRF reading included) / 151;
  `marginal/frame` = (SO time of all 1500 rows at step_interval 1 - SO time of 3 frames) / 1497,
  the per-frame cost without the fixed spline fits (more frames than OpenSim's marginal, since
  sinew's per-frame time is below the machine's timing noise over 148 frames).

Each figure is the median of `--rounds` rounds (sinew and OpenSim alternate within a round).
The load average is printed before and after: on a shared machine every figure degrades once it
exceeds the core count.

Usage: python3 scripts/bench_gait_so_vs_opensim.py [--rounds 3] [--python PY]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
data = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "gait_so")
tutorial = os.path.join(repo, "testdata", "opensim-models", "Tutorials", "Estimating_Joint_Reaction_Loads")
FULL = (0.5, 1.999)
SHORT = (0.5, 0.52)

OPENSIM_RUN = r"""
import os, sys, time
import opensim as osim
osim.Logger.setLevelString("error")
os.chdir(sys.argv[1])
tool = osim.AnalyzeTool("jrl_setup.xml")
tool.setResultsDir(sys.argv[2])
tool.setInitialTime(float(sys.argv[3]))
tool.setFinalTime(float(sys.argv[4]))
t = time.perf_counter()
tool.run()
print("SECONDS", time.perf_counter() - t)
"""


def opensim_seconds(py, t0, t1):
    with tempfile.TemporaryDirectory() as work:
        out = subprocess.run([py, "-c", OPENSIM_RUN, data, work, repr(t0), repr(t1)], check=True, capture_output=True, text=True).stdout
        frames = len([l for l in open(os.path.join(work, "jrl_StaticOptimization_activation.sto")).read().split("endheader")[1].splitlines()[2:] if l.strip()])
    return float(re.search(r"SECONDS (\S+)", out).group(1)), frames


def sinew_binary():
    b = os.path.join(repo, "target", "release", "sinew")
    if not os.path.exists(b):
        subprocess.run(["cargo", "build", "--release", "-p", "sinew-cli"], cwd=repo, check=True)
    return b


def sinew_seconds(binary, t0, t1, step=10):
    with tempfile.TemporaryDirectory() as work:
        cmd = [binary, "static-optimization",
               "--model", os.path.join(tutorial, "subject01_simbody_adjusted_StaticOp.osim"),
               "--motion", os.path.join(tutorial, "subject01_walk1_Kinematics.sto"),
               "--actuators", os.path.join(tutorial, "gait2392_SO_weak_Residual_Actuators.xml"),
               "--external-loads", os.path.join(tutorial, "foot_floor_loads.xml"),
               "--start", repr(t0), "--end", repr(t1), "--step-interval", str(step), "--out", work]
        clock = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=tutorial).stdout
        wall = time.perf_counter() - clock
    m = re.search(r"(\d+) frames, \d+ actuators: .*?, (\d+) failed frames, ([0-9.]+) us/frame", out)
    return wall, int(m.group(1)), float(m.group(3)) * 1e-6, int(m.group(2))


def ms(v):
    return "%.3f ms" % (v * 1e3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5, help="sinew runs per measurement (median)")
    ap.add_argument("--python", default=os.environ.get("OPENSIM_PYTHON", sys.executable))
    a = ap.parse_args()
    binary = sinew_binary()
    print("load average before: %.2f %.2f %.2f on %d cores" % (os.getloadavg() + (os.cpu_count(),)))
    rows = {k: [] for k in ("os_run", "os_marg", "sw_frame", "sw_e2e", "sw_marg")}
    for r in range(a.rounds):
        def med_of(t0, t1, step=10):
            runs = [sinew_seconds(binary, t0, t1, step) for _ in range(a.repeats)]
            return tuple(statistics.median(r[k] for r in runs) for k in range(4))
        sw_full = med_of(*FULL)
        sw_short = med_of(*SHORT)
        sw_all = med_of(*FULL, step=1)
        os_full, nf = opensim_seconds(a.python, *FULL)
        os_short, ns = opensim_seconds(a.python, *SHORT)
        assert nf == sw_full[1] and ns == sw_short[1], (nf, sw_full[1], ns, sw_short[1])
        assert sw_full[3] == 0, "sinew failed frames"
        rows["os_run"].append(os_full / nf)
        rows["os_marg"].append((os_full - os_short) / (nf - ns))
        rows["sw_frame"].append(sw_full[2])
        rows["sw_e2e"].append(sw_full[0] / nf)
        rows["sw_marg"].append((sw_all[2] * sw_all[1] - sw_short[2] * sw_short[1]) / (sw_all[1] - sw_short[1]))
        print("round %d: OpenSim run %.2f s (%d frames) and %.2f s (%d); sinew e2e %.3f s, SO %s/frame (151), marginal %s/frame (%d vs 3); load %.2f"
              % (r + 1, os_full, nf, os_short, ns, sw_full[0], ms(sw_full[2]), ms(rows["sw_marg"][-1]), sw_all[1], os.getloadavg()[0]))
    med = {k: statistics.median(v) for k, v in rows.items()}
    print("\nSO per frame, 92-muscle gait2392 with GRF and residuals (medians of %d rounds):" % a.rounds)
    print("  OpenSim 4.6  run/frame %s   marginal/frame %s" % (ms(med["os_run"]), ms(med["os_marg"])))
    print("  sinew        SO/frame %s   e2e/frame %s   marginal/frame %s" % (ms(med["sw_frame"]), ms(med["sw_e2e"]), ms(med["sw_marg"])))
    print("  ratios (goal >= 200x): run/frame over e2e/frame %.0fx; run/frame over SO/frame %.0fx; marginal over marginal %.0fx"
          % (med["os_run"] / med["sw_e2e"], med["os_run"] / med["sw_frame"], med["os_marg"] / max(med["sw_marg"], 1e-9)))
    print("load average after: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
