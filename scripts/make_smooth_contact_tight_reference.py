"""OpenSim 4.6 runs of the smooth-contact bouncing block over its whole fall at tight accuracies,
for crates/sinew-simulation/tests/conformance_smooth_contact_tight.rs.

Model: crates/sinew-simulation/tests/data/forward_sim/smooth_contact.osim (written by
scripts/make_forward_sim_reference.py with scripts/make_smooth_contact_model.py's build(): the
bouncing block with two SmoothSphereHalfSpaceForces, heel and a block corner against the
platform). From the state initSystem assembles, Manager with Runge-Kutta-Merson at accuracies
1e-9, 1e-10, 1e-11 and 1e-12, report times every 0.01 s to 1 s (Manager.integrate per report
time). The heel lands at about 0.22 s and the corner at about 0.46 s; after that the runs at
different accuracies part (the test measures where and by how much). A run whose integrator
fails (Simbody's step-size underflow) keeps the rows it reached and records `failed_at_s`.

Writes crates/sinew-simulation/tests/data/smooth_contact_tight/smooth_contact_<acc>_states.sto:
time, every state variable by its OpenSim path, 17 significant digits; the header records the
wall time of the integration.
Run with `pip install opensim==4.6`:  python3 scripts/make_smooth_contact_tight_reference.py [acc ...]
"""
import os
import sys
import time
import opensim as osim
from opensim_rkm import rkm_manager, state_names, write_states

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
model_path = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "forward_sim", "smooth_contact.osim")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "smooth_contact_tight")
DT = 0.01
T_FINAL = 1.0


def run(accuracy):
    model = osim.Model(model_path)
    s = model.initSystem()
    names = state_names(model)
    manager = rkm_manager(model, s, accuracy)
    rows = [[s.getTime()] + [model.getStateVariableValue(s, n) for n in names]]
    t0 = time.time()
    n = int(round(T_FINAL / DT))
    failure = None
    for k in range(1, n + 1):
        try:
            st = manager.integrate(k * DT)
        except RuntimeError as e:
            # Simbody's step-size underflow: the rows reached so far are kept and the failure
            # time goes into the header.
            msg = str(e)
            at = msg.split("Integrator step failed at time ")[1].split()[0] if "failed at time" in msg else "?"
            failure = "failed_at_s=%s" % at
            print("accuracy %g: integration failed at t = %s s" % (accuracy, at))
            break
        rows.append([st.getTime()] + [model.getStateVariableValue(st, n) for n in names])
    wall = time.time() - t0
    cols = ["time"] + names
    out = os.path.join(out_dir, "smooth_contact_%g_states.sto" % accuracy)
    write_states(out, "smooth_contact", cols, rows, ["accuracy=%g" % accuracy, "wall_s=%.2f" % wall] + ([failure] if failure else []))
    print("wrote", out, len(rows), "rows in %.1f s" % wall)


os.makedirs(out_dir, exist_ok=True)
for acc in ([float(a) for a in sys.argv[1:]] or [1e-9, 1e-10, 1e-11, 1e-12]):
    run(acc)
