"""OpenSim 4.6 muscle equilibrium with non-zero speeds (Model.equilibrateMuscles after setting the
coordinates' values and speeds and the muscles' activations), for
crates/sinew-simulation/tests/conformance_thelen_speed_equilibrium.rs.

Cases (model: coordinate values and speeds; activation of every muscle):
- arm26 (Models/Arm26/arm26.osim, 6 Thelen2003 muscles with wrapping): elbow flexing at 2 rad/s,
  extending at 3 rad/s with the shoulder moving, a fast flexion at 6 rad/s, and at rest (control);
- Tug_of_War (Models/Tug_of_War/Tug_of_War.osim, 2 Thelen2003 muscles): the block sliding at
  +0.4 and -0.8 m/s.

Writes crates/sinew-simulation/tests/data/thelen_speed_equilibrium/cases.tsv, one row per
coordinate (case, "coord", name, value, speed) and per muscle (case, "muscle", name, activation,
fiber_length, MTU length, MTU lengthening speed), 15 significant digits.
Run with `pip install opensim==4.6`:  python3 scripts/make_thelen_speed_equilibrium_reference.py
"""
import os
import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
models = os.path.join(repo, "testdata", "opensim-models", "Models")
out = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "thelen_speed_equilibrium", "cases.tsv")

CASES = [
    ("arm26_flexing", "Arm26/arm26.osim", {"r_shoulder_elev": (0.0, 0.0), "r_elbow_flex": (0.5, 2.0)}, 0.3),
    ("arm26_extending", "Arm26/arm26.osim", {"r_shoulder_elev": (0.3, -1.0), "r_elbow_flex": (1.2, -3.0)}, 0.5),
    ("arm26_fast", "Arm26/arm26.osim", {"r_shoulder_elev": (-0.2, 0.5), "r_elbow_flex": (0.9, 6.0)}, 0.8),
    ("arm26_rest", "Arm26/arm26.osim", {"r_shoulder_elev": (0.1, 0.0), "r_elbow_flex": (1.0, 0.0)}, 0.4),
    ("tug_forward", "Tug_of_War/Tug_of_War.osim", {"block_tz": (0.01, 0.4)}, 0.6),
    ("tug_backward", "Tug_of_War/Tug_of_War.osim", {"block_tz": (-0.02, -0.8)}, 0.2),
]


def set_pose(model, s, case, coords, act, rows):
    """Sets the coordinates' values and speeds (one "coord" row each in `rows`) and every
    muscle's activation in state `s`; returns the model's muscles."""
    for name, (q, u) in coords.items():
        c = model.getCoordinateSet().get(name)
        c.setValue(s, q, False)
        c.setSpeedValue(s, u)
        rows.append([case, "coord", name, repr(q), repr(u)])
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        muscles.get(i).setActivation(s, act)
    return muscles


def write_cases(out, nvalues, rows):
    """Writes the rows as a tab-separated table: case, kind, name, v1 ... v<nvalues>."""
    with open(out, "w") as f:
        f.write("\t".join(["case", "kind", "name"] + ["v%d" % (i + 1) for i in range(nvalues)]) + "\n")
        for r in rows:
            f.write("\t".join(r) + "\n")
    print("wrote", out, len(rows), "rows")


def main():
    rows = []
    for case, rel, coords, act in CASES:
        model = osim.Model(os.path.join(models, rel))
        s = model.initSystem()
        muscles = set_pose(model, s, case, coords, act, rows)
        model.equilibrateMuscles(s)
        model.realizeVelocity(s)
        for i in range(muscles.getSize()):
            m = muscles.get(i)
            rows.append([case, "muscle", m.getName()] + ["%.15g" % v for v in
                        (m.getActivation(s), m.getFiberLength(s), m.getLength(s), m.getLengtheningSpeed(s))])
    write_cases(out, 4, rows)


if __name__ == "__main__":
    main()
