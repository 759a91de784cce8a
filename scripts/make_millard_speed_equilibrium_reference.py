"""OpenSim 4.6 Millard2012EquilibriumMuscle equilibrium with non-zero speeds, for
crates/sinew-simulation/tests/conformance_millard_speed_equilibrium.rs.

For each case the coordinates' values and speeds and every muscle's activation are set, then
- `Model.equilibrateMuscles` (what ForwardTool / Manager users call; it calls each muscle's
  computeInitialFiberEquilibrium) gives `fiber_length` (column v2);
- from the same state, each muscle's `computeFiberEquilibrium(s, True)` (the velocity-dependent
  form: the MTU lengthening speed shared between fibre and tendon by their stiffnesses) gives
  `fiber_length_velocity_form` (column v5), written for the record.

Cases (model: coordinate values and speeds; activation of every muscle), each damped as shipped
(fiber_damping 0.1) and undamped (fiber_damping 0, set through the API before initSystem):
- Tug_of_War_Millard (Models/Tug_of_War/Tug_of_War_Millard.osim, 2 muscles, no pennation): the
  block sliding at +0.4 and -0.8 m/s, and at rest;
- gait10dof18musc (Models/Gait10dof18musc/gait10dof18musc.osim, 18 pennated muscles): a
  swing-like pose with hip, knee and ankle speeds of 2-5 rad/s.

Writes crates/sinew-simulation/tests/data/millard_speed_equilibrium/cases.tsv, one row per
coordinate (case, "coord", name, value, speed) and per muscle (case, "muscle", name, activation,
fiber_length, MTU length, MTU lengthening speed, fiber_length_velocity_form), 15 significant digits.
Run with `pip install opensim==4.6`:  python3 scripts/make_millard_speed_equilibrium_reference.py
"""
import os
import opensim as osim
from make_thelen_speed_equilibrium_reference import set_pose, write_cases

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
models = os.path.join(repo, "testdata", "opensim-models", "Models")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "millard_speed_equilibrium")

GAIT_POSE = {"hip_flexion_r": (0.4, 3.0), "knee_angle_r": (-0.8, -5.0), "ankle_angle_r": (0.1, 2.0),
             "hip_flexion_l": (-0.2, -2.0), "knee_angle_l": (-0.3, 4.0), "ankle_angle_l": (-0.1, -3.0)}
CASES = [
    ("tug_forward", "Tug_of_War/Tug_of_War_Millard.osim", {"block_tz": (0.01, 0.4)}, 0.6),
    ("tug_backward", "Tug_of_War/Tug_of_War_Millard.osim", {"block_tz": (-0.02, -0.8)}, 0.2),
    ("tug_rest", "Tug_of_War/Tug_of_War_Millard.osim", {"block_tz": (0.01, 0.0)}, 0.6),
    ("gait_swing", "Gait10dof18musc/gait10dof18musc.osim", GAIT_POSE, 0.3),
]


def main():
    rows = []
    for damped in (True, False):
        for case, rel, coords, act in CASES:
            name = case + ("_damped" if damped else "_undamped")
            model = osim.Model(os.path.join(models, rel))
            if not damped:
                for i in range(model.getMuscles().getSize()):
                    osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(i)).set_fiber_damping(0.0)
            s = model.initSystem()
            muscles = set_pose(model, s, name, coords, act, rows)
            base = osim.State(s)
            model.equilibrateMuscles(s)
            model.realizeVelocity(s)
            vel = osim.State(base)
            for i in range(muscles.getSize()):
                osim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(i)).computeFiberEquilibrium(vel, True)
            for i in range(muscles.getSize()):
                m = muscles.get(i)
                rows.append([name, "muscle", m.getName()] + ["%.15g" % v for v in
                            (m.getActivation(s), m.getFiberLength(s), m.getLength(s), m.getLengtheningSpeed(s),
                             m.getFiberLength(vel))])
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, "cases.tsv")
    write_cases(out, 5, rows)


if __name__ == "__main__":
    main()
