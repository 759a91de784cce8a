"""OpenSim 4.6 forward runs of a constrained model moving out of its plane, for
crates/sinew-simulation/tests/constraint_projection_schemes.rs (constraint projection after
each step of Runge-Kutta-Merson, fixed-step RK4 and ROS2).

bouncing_block_3d: Models/BouncingBlock/bouncing_block.osim (free block with a two-link leg held
to the block's y axis by two PointOnLineConstraints, Hunt-Crossley foot contact, hip bushing),
from the state initSystem assembles with every coordinate speed changed by 0.3 sin(1.7 i)
(i = the coordinate's index in the CoordinateSet), so the leg moves in 3-D and the
constraints can drift (in the shipped planar motion they hold by symmetry). Manager.initialize
projects that state onto the constraints (Simbody's project); row 0 is the projected state.
Manager with Runge-Kutta-Merson at accuracy 1e-9 and 1e-11 (the constraint tolerance is the
accuracy), report times every 0.01 s over 1 s (Manager.integrate per report time). Columns:
time, every state variable by its OpenSim path (17 significant digits), and the largest
constraint position and velocity errors |QErr|, |UErr| at the report time.
Writes crates/sinew-simulation/tests/data/constraint_projection/bouncing_block_3d_<acc>_states.sto.
Run with `pip install opensim==4.6`:  python3 scripts/make_constraint_projection_reference.py
"""
import math
import os
import opensim as osim
from opensim_rkm import rkm_manager, state_names, write_states

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
model_path = os.path.join(repo, "testdata", "opensim-models", "Models", "BouncingBlock", "bouncing_block.osim")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "constraint_projection")
DT = 0.01
T_FINAL = 1.0


def run(accuracy, tag):
    model = osim.Model(model_path)
    s = model.initSystem()
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        c = cs.get(i)
        c.setSpeedValue(s, c.getSpeedValue(s) + 0.3 * math.sin(1.7 * i))
    names = state_names(model)
    manager = rkm_manager(model, s, accuracy)
    rows = []

    def record(st):
        model.realizeAcceleration(st)
        qerr = max(abs(st.getQErr().get(i)) for i in range(st.getNQErr()))
        uerr = max(abs(st.getUErr().get(i)) for i in range(st.getNUErr()))
        rows.append([st.getTime()] + [model.getStateVariableValue(st, n) for n in names] + [qerr, uerr])

    record(manager.getState())
    n = int(round(T_FINAL / DT))
    for k in range(1, n + 1):
        record(manager.integrate(k * DT))
    cols = ["time"] + names + ["max_qerr", "max_uerr"]
    out = os.path.join(out_dir, "bouncing_block_3d_%s_states.sto" % tag)
    write_states(out, "bouncing_block_3d", cols, rows, ["accuracy=%g" % accuracy])
    print("wrote", out, len(rows), "rows; largest |QErr| %.3g, |UErr| %.3g" % (max(r[-2] for r in rows), max(r[-1] for r in rows)))


os.makedirs(out_dir, exist_ok=True)
run(1e-9, "1e-9")
run(1e-11, "1e-11")
