"""OpenSim 4.6 muscle lengths and moment arms of sinew's own example models (examples/elbow/elbow.osim
and examples/arm/arm.osim) over a deterministic grid of poses: elbow_flexion 0..150 deg in 10 deg
steps and, for the arm, wrist_flexion -60..60 deg in 30 deg steps at each elbow angle.

Writes crates/sinew-analyses/tests/data/<model>_muscle_reference.sto: time (the pose index x 0.01),
the coordinates (rad), `<muscle>|length` (m) and `<muscle>|moment_arm_<coordinate>` (m, OpenSim's
computeMomentArm). Run with `pip install opensim==4.6`:  python3 scripts/make_example_model_reference.py
"""
import math
import os

import opensim as osim

osim.Logger.setLevelString("error")
osim.Logger.removeFileSink()
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)


def sweep(model_file, out_name):
    model = osim.Model(os.path.join(repo, model_file))
    s = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    names = [c.getName() for c in coords]
    grids = {"elbow_flexion": [float(d) for d in range(0, 151, 10)], "wrist_flexion": [-60.0, -30.0, 0.0, 30.0, 60.0]}
    poses = [[]]
    for n in names:
        poses = [p + [v] for p in poses for v in grids[n]]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    labels = list(names)
    for m in muscles:
        labels.append("%s|length" % m.getName())
        labels += ["%s|moment_arm_%s" % (m.getName(), n) for n in names]
    rows = []
    for k, pose in enumerate(poses):
        for c, v in zip(coords, pose):
            c.setValue(s, math.radians(v), False)
        model.realizePosition(s)
        row = [k * 0.01] + [c.getValue(s) for c in coords]
        for m in muscles:
            row.append(m.getLength(s))
            row += [m.computeMomentArm(s, c) for c in coords]
        rows.append(row)
    out = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", out_name)
    with open(out, "w") as f:
        f.write("%s muscle lengths and moment arms (OpenSim 4.6)\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\n" % (model_file, len(rows), len(labels) + 1))
        f.write("time\t" + "\t".join(labels) + "\n")
        for r in rows:
            f.write("%.4g\t" % r[0] + "\t".join("%.15g" % x for x in r[1:]) + "\n")
    print("wrote", out, len(rows), "poses")


sweep("examples/elbow/elbow.osim", "elbow_muscle_reference.sto")
sweep("examples/arm/arm.osim", "arm_muscle_reference.sto")
