#!/usr/bin/env python3
"""Reference for sinew's OpenSense (IMU Placer + IMU IK): OpenSim 4.6 run on the opensim-models
tutorial Tutorials/Inverese_Kinematics_with_IMUs with Models/Rajagopal_OpenSense/Rajagopal2015_opensense.osim.

The tutorial's setups are used unmodified except for what they leave to the caller (as the
tutorial's own scripts do): the placer's model_file and output_model_file, and the IK tool's
model_file (the calibrated model), results_directory and report_errors (true, so that the
orientation errors are written too). Writes into crates/sinew-analyses/tests/data/imu/:

- imu_frames.csv: the calibrated `<name>_imu` PhysicalOffsetFrames (parent, rotation matrix row by
  row, translation in m), read back from the calibrated model with the API;
- calibrated_model.osim: OpenSim's calibrated model as it printed it;
- walking_motion.sto and walking_motion_orientationErrors.sto: IMUInverseKinematicsTool's outputs
  over the setup's time_range (IK solved at 4.6's fixed accuracy 1e-4).

Read by crates/sinew-analyses/tests/conformance_imu.rs.

    pip install opensim==4.6 && python3 scripts/make_imu_reference.py
"""
import os
import shutil
import tempfile

import opensim as osim

osim.Logger.setLevelString("error")
repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
tut = os.path.join(repo, "testdata", "opensim-models", "Tutorials", "Inverese_Kinematics_with_IMUs")
model = os.path.join(repo, "testdata", "opensim-models", "Models", "Rajagopal_OpenSense", "Rajagopal2015_opensense.osim")
out = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "imu")
os.makedirs(out, exist_ok=True)

work = tempfile.mkdtemp()
for f in os.listdir(tut):
    shutil.copy(os.path.join(tut, f), work)
os.chdir(work)

placer = osim.IMUPlacer("imuPlacer_Setup.xml")
placer.set_model_file(model)
placer.set_output_model_file("calibrated_model.osim")
placer.run(False)
shutil.copy("calibrated_model.osim", os.path.join(out, "calibrated_model.osim"))

cal = osim.Model("calibrated_model.osim")
cal.initSystem()
with open(os.path.join(out, "imu_frames.csv"), "w") as f:
    f.write("name,parent,R00,R01,R02,R10,R11,R12,R20,R21,R22,px_m,py_m,pz_m\n")
    for fr in cal.getComponentsList():
        if fr.getConcreteClassName() != "PhysicalOffsetFrame" or not fr.getName().endswith("_imu"):
            continue
        pof = osim.PhysicalOffsetFrame.safeDownCast(fr)
        X = pof.getOffsetTransform()
        R = X.R()
        p = X.p()
        vals = [R.get(i, j) for i in range(3) for j in range(3)] + [p.get(i) for i in range(3)]
        f.write(",".join([pof.getName(), pof.getParentFrame().getName()] + [repr(v) for v in vals]) + "\n")

ik = osim.IMUInverseKinematicsTool("imuInverseKinematics_Setup.xml")
ik.set_model_file("calibrated_model.osim")
ik.set_results_directory("ikout")
ik.set_report_errors(True)
ik.run(False)
for f in os.listdir("ikout"):
    print("IK wrote", f)
    shutil.copy(os.path.join("ikout", f), os.path.join(out, f))
shutil.rmtree(work)
print(f"wrote {out}")
