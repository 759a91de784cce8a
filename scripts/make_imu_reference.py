#!/usr/bin/env python3
"""Reference for sinew's OpenSense (IMU Placer + IMU IK): OpenSim 4.6 run on the opensim-models
tutorial Tutorials/Inverese_Kinematics_with_IMUs with Models/Rajagopal_OpenSense/Rajagopal2015_opensense.osim.

The tutorial's setups are used unmodified except for what they leave to the caller (as the
tutorial's own scripts do): the placer's model_file and output_model_file, and the IK tool's
model_file (the calibrated model), results_directory and report_errors (true, so that the
orientation errors are written too). Writes into crates/sinew-analyses/tests/data/imu/:

- imu_frames.csv: the calibrated `<name>_imu` PhysicalOffsetFrames (parent, rotation matrix row by
  row, translation in m), read back from the calibrated model with the API; imu_frames_<base
  IMU>_<axis>.csv: the same with other heading settings (pelvis_imu z, torso_imu -x, femur_r_imu y,
  none);
- calibrated_model.osim: OpenSim's calibrated model as it printed it;
- walking_motion.sto and walking_motion.sto_orientationErrors.sto: IMUInverseKinematicsTool's
  outputs over the setup's time_range (IK solved at 4.6's fixed accuracy 1e-4; the errors file
  name is 4.6's own);
- walking_motion_tight.sto: the same problem solved to tight convergence (accuracy 1e-8) with
  OpenSim's InverseKinematicsSolver exactly as the tool sets it up (translational coordinates
  locked, orientations trimmed, rotated and converted by OpenSenseUtilities), all coordinates in
  rad or m: 4.6's tool stops early at its fixed 1e-4 (its knee angles differ from this converged
  solution by up to 1.1e-2 rad). Its reproduction at 1e-4 is checked to equal the tool's output.

Read by crates/sinew-analyses/tests/conformance_imu.rs.

    pip install opensim==4.6 && python3 scripts/make_imu_reference.py
"""
import math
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



def write_frames(model_file, csv_name):
    """The calibrated <body>_imu frames of `model_file` (rotation row by row, translation in m)."""
    cal = osim.Model(model_file)
    cal.initSystem()
    with open(os.path.join(out, csv_name), "w") as f:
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


write_frames("calibrated_model.osim", "imu_frames.csv")
# Heading correction from other base IMUs and axes, and none (imu_frames_<label>_<axis>.csv).
for label, axis in [("pelvis_imu", "z"), ("torso_imu", "-x"), ("femur_r_imu", "y"), ("", "")]:
    pl = osim.IMUPlacer("imuPlacer_Setup.xml")
    pl.set_model_file(model)
    pl.set_base_imu_label(label)
    pl.set_base_heading_axis(axis)
    pl.set_output_model_file("variant.osim")
    pl.run(False)
    write_frames("variant.osim", "imu_frames_%s_%s.csv" % (label or "none", axis.replace("-", "minus") or "none"))

ik = osim.IMUInverseKinematicsTool("imuInverseKinematics_Setup.xml")
ik_tool = ik
ik.set_model_file("calibrated_model.osim")
ik.set_results_directory("ikout")
ik.set_report_errors(True)
ik.run(False)
for f in os.listdir("ikout"):
    print("IK wrote", f)
    shutil.copy(os.path.join("ikout", f), os.path.join(out, f))

# 4.6 quirks the test relies on: the tool ignores its accuracy property (fixed 1e-4) and locks the
# translational coordinates (they stay at their defaults).
ik2 = osim.IMUInverseKinematicsTool("imuInverseKinematics_Setup.xml")
ik2.set_model_file("calibrated_model.osim")
ik2.set_results_directory("ikout_accuracy")
ik2.set_accuracy(1e-8)
ik2.run(False)
a = osim.TimeSeriesTable("ikout/walking_motion.sto")
b = osim.TimeSeriesTable("ikout_accuracy/walking_motion.sto")
for n in a.getColumnLabels():
    assert list(a.getDependentColumn(n).to_numpy()) == list(b.getDependentColumn(n).to_numpy()), n
for n, v in [("pelvis_tx", 0.0), ("pelvis_ty", 0.93), ("pelvis_tz", 0.0)]:
    assert all(abs(x - v) < 1e-12 for x in a.getDependentColumn(n).to_numpy()), n
print("checked: accuracy 1e-8 in the setup gives the identical motion; translations stay at their defaults")


def write_table(name, title, labels, times, rows):
    """A version-1 .sto in rad/m with 12 significant digits."""
    with open(os.path.join(out, name), "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\n" % (title, len(times), len(labels) + 1))
        f.write("\t".join(["time"] + list(labels)) + "\n")
        for t, r in zip(times, rows):
            f.write("\t".join("%.12g" % v for v in [t] + list(r)) + "\n")


def solve(accuracy, tool=None):
    """The tool's problem with InverseKinematicsSolver at `accuracy`: (names, motion types, times,
    rows in rad/m, sensor names, orientation errors in rad)."""
    ik = tool if tool is not None else ik_tool
    m = osim.Model("calibrated_model.osim")
    cs = m.getCoordinateSet()
    for i in range(cs.getSize()):
        if cs.get(i).getMotionType() == 2:  # Translational: the tool locks them
            cs.get(i).setDefaultLocked(True)
    q = osim.TimeSeriesTableQuaternion(ik.get_orientations_file())
    q.trim(ik.get_time_range(0), ik.get_time_range(1))
    r = ik.get_sensor_to_opensim_rotations()
    R = osim.Rotation(osim.SpaceRotationSequence, r.get(0), osim.CoordinateAxis(0), r.get(1), osim.CoordinateAxis(1), r.get(2), osim.CoordinateAxis(2))
    osim.OpenSenseUtilities.rotateOrientationTable(q, R)
    oref = osim.OrientationsReference(osim.OpenSenseUtilities.convertQuaternionsToRotations(q), ik.get_orientation_weights())
    s = m.initSystem()
    solver = osim.InverseKinematicsSolver(m, osim.MarkersReference(), oref, osim.SimTKArrayCoordinateReference())
    solver.setAccuracy(accuracy)
    times = list(oref.getTimes())
    s.setTime(times[0])
    solver.assemble(s)
    names = [c.getName() for c in m.getComponentsList() if c.getConcreteClassName() == "Coordinate"]
    types = {n: cs.get(n).getMotionType() for n in names}
    rows, errors = [], []
    for t in times:
        s.setTime(t)
        solver.track(s)
        rows.append([cs.get(n).getValue(s) for n in names])
        e = osim.SimTKArrayDouble()
        solver.computeCurrentOrientationErrors(e)
        errors.append([e.getElt(i) for i in range(e.size())])
    sensors = [solver.getOrientationSensorNameForIndex(i) for i in range(solver.getNumOrientationSensorsInUse())]
    return names, types, times, rows, sensors, errors


def check_reproduction(tool_output, tool=None):
    """The reproduction at 1e-4 must equal the tool's output (so the tight run solves the same problem)."""
    names, types, times, rows, _, _ = solve(1e-4, tool)
    table = osim.TimeSeriesTable(tool_output)
    worst = 0.0
    for j, n in enumerate(names):
        col = table.getDependentColumn(n).to_numpy()
        f = 180 / math.pi if types[n] == 1 else 1.0  # Rotational in degrees
        worst = max(worst, max(abs(col[i] - rows[i][j] * f) for i in range(len(times))))
    assert worst < 1e-9, worst


check_reproduction("ikout/walking_motion.sto")
names, types, times, rows, sensors, errors = solve(1e-8)
write_table("walking_motion_tight.sto", "walking_motion_tight", names, times, rows)
write_table("walking_motion_tight_orientationErrors.sto", "OrientationErrors", sensors, times, errors)

# Orientation weights: weighted_Setup.xml (kept with the references, run from the tutorial folder).
shutil.copy(os.path.join(out, "weighted_Setup.xml"), "weighted_Setup.xml")
ikw = osim.IMUInverseKinematicsTool("weighted_Setup.xml")
ikw.set_model_file("calibrated_model.osim")
ikw.run(False)
for f in os.listdir("weighted"):
    print("weighted IK wrote", f)
    shutil.copy(os.path.join("weighted", f), os.path.join(out, f))
check_reproduction("weighted/weighted_motion.mot", ikw)
names, types, times, rows, sensors, errors = solve(1e-8, ikw)
write_table("weighted_motion_tight.sto", "weighted_motion_tight", names, times, rows)
write_table("weighted_motion_tight_orientationErrors.sto", "OrientationErrors", sensors, times, errors)
shutil.rmtree(work)
print(f"wrote {out}")
