"""OpenSim 4.6 forward simulation of a ClutchedPathSpring, for
crates/sinew-simulation/tests/conformance_clutched_path_spring.rs.

The model (built here with the OpenSim 4.6 API, written to
crates/sinew-simulation/tests/data/clutched_path_spring/clutched_block.osim):
- a 2 kg block on a PlanarJoint (rz, tx, ty) to ground, starting at (0.05, -0.5) m, at rest,
  gravity -9.81 m/s^2 in y;
- a ClutchedPathSpring "clutch" from ground (0, 0, 0) to the block point (0.05, 0.05, 0) (off the
  mass centre, so the block also swings and turns): stiffness 400 N/m, dissipation 0.5 s/m,
  relaxation_time_constant 0.05 s, initial_stretch 0.02 m;
- a PrescribedController with a PiecewiseLinearFunction clutch profile: 0 until 0.2 s (the
  stretch relaxes from its initial 0.02 m while the block falls), ramp to 1.2 at 0.25 s (above
  the clutch's [0, 1]: the tension uses the clamped control), hold to 0.7 s, ramp to 0 at 0.75 s
  (disengaged: the stretch relaxes again), 0 to the end at 1.0 s.

Manager, Runge-Kutta-Merson at accuracy 1e-9, report times every 0.01 s (Manager.integrate per
report time, not restarted). Writes clutched_block_states.sto: time, then every state variable by
its OpenSim path (12 significant digits), and the spring's tension (`clutch_tension`, N, the
actuation) as an extra column. Run: python3 scripts/make_clutched_path_spring_reference.py
"""
import os
import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "clutched_path_spring")
ACCURACY = 1e-9
DT = 0.01
T_FINAL = 1.0
PROFILE_T = [0.0, 0.2, 0.25, 0.7, 0.75, 1.0]
PROFILE_C = [0.0, 0.0, 1.2, 1.2, 0.0, 0.0]


def build():
    model = osim.Model()
    model.setName("clutched_block")
    model.setGravity(osim.Vec3(0, -9.81, 0))
    block = osim.Body("block", 2.0, osim.Vec3(0), osim.Inertia(0.02, 0.02, 0.02))
    model.addBody(block)
    joint = osim.PlanarJoint("planar", model.getGround(), block)
    model.addJoint(joint)
    joint.getCoordinate(osim.PlanarJoint.Coord_TranslationX).setDefaultValue(0.05)
    joint.getCoordinate(osim.PlanarJoint.Coord_TranslationY).setDefaultValue(-0.5)
    spring = osim.ClutchedPathSpring("clutch", 400.0, 0.5, 0.05, 0.02)
    spring.addNewPathPoint("anchor", model.getGround(), osim.Vec3(0, 0, 0))
    spring.addNewPathPoint("attach", block, osim.Vec3(0.05, 0.05, 0))
    model.addForce(spring)
    ctrl = osim.PrescribedController()
    ctrl.setName("clutch_profile")
    ctrl.addActuator(spring)
    f = osim.PiecewiseLinearFunction()
    for t, c in zip(PROFILE_T, PROFILE_C):
        f.addPoint(t, c)
    ctrl.prescribeControlForActuator("clutch", f)
    model.addController(ctrl)
    model.finalizeConnections()
    return model


def main():
    os.makedirs(out_dir, exist_ok=True)
    model_path = os.path.join(out_dir, "clutched_block.osim")
    build().printToXML(model_path)
    model = osim.Model(model_path)
    s = model.initSystem()
    spring = osim.ClutchedPathSpring.safeDownCast(model.getForceSet().get("clutch"))
    names = list(model.getStateVariableNames().getitem(i) for i in range(model.getNumStateVariables()))
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(ACCURACY)
    s.setTime(0.0)
    manager.initialize(s)
    rows = []

    def record(st):
        model.realizeDynamics(st)
        rows.append([st.getTime()] + [model.getStateVariableValue(st, n) for n in names] + [spring.getTension(st)])

    record(s)
    for k in range(1, int(round(T_FINAL / DT)) + 1):
        s = manager.integrate(k * DT)
        record(s)
    cols = ["time"] + names + ["clutch_tension"]
    out = os.path.join(out_dir, "clutched_block_states.sto")
    with open(out, "w") as fh:
        fh.write("clutched_block\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\naccuracy=%g\nendheader\n" % (len(rows), len(cols), ACCURACY))
        fh.write("\t".join(cols) + "\n")
        for row in rows:
            fh.write("\t".join("%.12g" % v for v in row) + "\n")
    tension = [r[-1] for r in rows]
    print("wrote", out, len(rows), "rows; tension min %.6g max %.6g N" % (min(tension), max(tension)))


if __name__ == "__main__":
    main()
