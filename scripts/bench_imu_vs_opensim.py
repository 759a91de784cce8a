#!/usr/bin/env python3
"""IMU IK speed: OpenSim 4.6's IMUInverseKinematicsTool and `sinew imu-ik` on the same inputs (the
opensim-models OpenSense tutorial, Rajagopal2015_opensense calibrated by 4.6's IMUPlacer, 650 frames),
in one script. Prints the wall time per frame of each (median of --repeats runs, the model load and file
writing included for both) and the ratio.

    cargo build --release -p sinew-cli && python3 scripts/bench_imu_vs_opensim.py [--repeats 3]
"""
import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
import time

import opensim as osim

osim.Logger.setLevelString("error")
repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
tut = os.path.join(repo, "testdata", "opensim-models", "Tutorials", "Inverese_Kinematics_with_IMUs")
model = os.path.join(repo, "testdata", "opensim-models", "Models", "Rajagopal_OpenSense", "Rajagopal2015_opensense.osim")
sinew = os.path.join(repo, "target", "release", "sinew")

ap = argparse.ArgumentParser()
ap.add_argument("--repeats", type=int, default=3)
args = ap.parse_args()

work = tempfile.mkdtemp()
for f in os.listdir(tut):
    shutil.copy(os.path.join(tut, f), work)
os.chdir(work)
placer = osim.IMUPlacer("imuPlacer_Setup.xml")
placer.set_model_file(model)
placer.set_output_model_file("calibrated.osim")
placer.run(False)

frames = None
t_osim, t_sinew = [], []
for _ in range(args.repeats):
    t0 = time.perf_counter()
    ik = osim.IMUInverseKinematicsTool("imuInverseKinematics_Setup.xml")
    ik.set_model_file("calibrated.osim")
    ik.set_results_directory("osim_out")
    ik.run(False)
    t_osim.append(time.perf_counter() - t0)
    frames = osim.TimeSeriesTable("osim_out/walking_motion.sto").getNumRows()
    t0 = time.perf_counter()
    subprocess.run([sinew, "imu-ik", "imuInverseKinematics_Setup.xml", "--model", "calibrated.osim", "--out", "sinew_out"], check=True, capture_output=True)
    t_sinew.append(time.perf_counter() - t0)
a, b = statistics.median(t_osim), statistics.median(t_sinew)
print(f"{frames} frames: OpenSim 4.6 {1e3 * a / frames:.3f} ms/frame, sinew {1e3 * b / frames:.3f} ms/frame (whole run incl. load and output), ratio {a / b:.1f}x")
shutil.rmtree(work)
