#!/usr/bin/env python3
"""Per-frame marker IK time of OpenSim 4.6 and sinew on Hamner running (600 frames, 37 tracked
markers of the 41 in the trial, 37 clamped coordinates), in one script, and their ratio.

* OpenSim: the setup's task set and accuracy (Pipelines/Hamner/Setup_IK.xml, accuracy 1e-4,
  model outputReference/subject02_registered.osim, which the setup's missing
  subject01_registered.osim stands for), solved with `InverseKinematicsSolver` exactly as
  `InverseKinematicsTool::run` does (assemble at the first frame, then `track` every frame), each
  `track` call timed with `time.perf_counter`; plus the whole `InverseKinematicsTool.run()` once
  (run/frame, including reading the trial and writing the outputs).
* sinew: `target/release/sinew inverse-kinematics` on the same setup, model and trial; the
  command prints the median per-frame solve time (and the whole run is timed too).

Both run sequentially on one thread. Prints the medians and the ratios; the goal is >= 100x.

Usage: python3 scripts/bench_ik.py [--repeats N]   (needs `pip install opensim==4.6` and
`cargo build --release -p sinew-cli`)
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
HAMNER = ROOT / "testdata" / "opensim-models" / "Pipelines" / "Hamner"
SINEW = ROOT / "target" / "release" / "sinew"


def opensim_per_frame(stage: Path):
    tool = opensim.InverseKinematicsTool(str(stage / "Setup_IK.xml"))
    model = opensim.Model(str(stage / "subject01_registered.osim"))
    s = model.initSystem()
    weights = opensim.SetMarkerWeights()
    coord_refs = opensim.SimTKArrayCoordinateReference()
    tasks = tool.getIKTaskSet()
    for i in range(tasks.getSize()):
        t = tasks.get(i)
        if not t.getApply():
            continue
        if t.getConcreteClassName() == "IKMarkerTask":
            weights.cloneAndAppend(opensim.MarkerWeight(t.getName(), t.getWeight()))
    mref = opensim.MarkersReference(str(stage / "subject02_running.trc"), weights)
    solver = opensim.InverseKinematicsSolver(model, mref, coord_refs, tool.get_constraint_weight())
    solver.setAccuracy(tool.get_accuracy())
    times = list(mref.getMarkerTable().getIndependentColumn())
    s.setTime(times[0])
    solver.assemble(s)
    dts = []
    for t in times:
        s.setTime(t)
        t0 = time.perf_counter()
        solver.track(s)
        dts.append(time.perf_counter() - t0)
    return dts


def opensim_tool_run(stage: Path):
    out = stage / "results"
    out.mkdir(exist_ok=True)
    cwd = os.getcwd()
    os.chdir(stage)
    try:
        tool = opensim.InverseKinematicsTool(str(stage / "Setup_IK.xml"))
        tool.setResultsDir(str(out))
        tool.setOutputMotionFileName(str(out / "run.mot"))
        t0 = time.perf_counter()
        tool.run()
        return time.perf_counter() - t0
    finally:
        os.chdir(cwd)


def sinew_run(stage: Path):
    t0 = time.perf_counter()
    p = subprocess.run(
        [str(SINEW), "inverse-kinematics", "--setup", str(stage / "Setup_IK.xml"), "--model", str(stage / "subject01_registered.osim"),
         "--markers", str(stage / "subject02_running.trc"), "--out", str(stage / "sinew")],
        capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    m = re.search(r"solved (\d+) frames in ([0-9.]+) s \(median ([0-9.]+) ms per frame", p.stderr)
    if not m:
        sys.exit(f"unexpected sinew output:\n{p.stderr}")
    return int(m.group(1)), float(m.group(2)), float(m.group(3)) * 1e-3, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    if not SINEW.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "sinew-cli"], cwd=ROOT, check=True)
    opensim.Logger.setLevelString("error")
    with tempfile.TemporaryDirectory() as d:
        stage = Path(d)
        shutil.copyfile(HAMNER / "Setup_IK.xml", stage / "Setup_IK.xml")
        shutil.copyfile(HAMNER / "outputReference" / "subject02_registered.osim", stage / "subject01_registered.osim")
        shutil.copyfile(HAMNER / "subject02_running.trc", stage / "subject02_running.trc")
        os_frames, os_runs, s_meds, s_walls, s_totals = [], [], [], [], []
        for _ in range(a.repeats):
            n, total, med, wall = sinew_run(stage)
            s_meds.append(med)
            s_walls.append(wall / n)
            s_totals.append(total)
            dts = opensim_per_frame(stage)
            os_frames.append(statistics.median(dts))
            os_runs.append(opensim_tool_run(stage) / len(dts))
        os_med = statistics.median(os_frames)
        s_med = statistics.median(s_meds)
        print(f"Hamner running, {n} frames, accuracy from the setup")
        print(f"OpenSim 4.6 track(): median per frame {os_med * 1e3:.3f} ms   (tool run()/frame {statistics.median(os_runs) * 1e3:.3f} ms)")
        print(f"sinew solve:         median per frame {s_med * 1e3:.4f} ms   (whole command/frame {statistics.median(s_walls) * 1e3:.4f} ms)")
        print(f"ratio per frame (median): {os_med / s_med:.0f}x   (run/command: {statistics.median(os_runs) / statistics.median(s_walls):.0f}x)   goal >= 100x")


if __name__ == "__main__":
    main()
