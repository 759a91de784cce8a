"""OpenSim 4.6 forward simulations (Manager, Runge-Kutta-Merson at accuracy 1e-9) on opensim-models,
for crates/sinew-simulation/tests/conformance_forward_sim.rs.

Cases (model, initial state, controls, final time):
- double_pendulum: Models/Pendulum/double_pendulum.osim from its default pose (q1 = -45 deg,
  q2 = -60 deg, at rest), actuators at zero control (no controller), 2 s; passive and undamped,
  so its mechanical energy (kinetic + gravitational potential, OpenSim's calcKineticEnergy and
  calcPotentialEnergy) is a column too.
- tug_of_war: Models/Tug_of_War/Tug_of_War.osim (two Thelen2003 muscles on a slider block),
  muscles equilibrated at t = 0 (Model.equilibrateMuscles), constant excitations 0.8 and 0.2
  (a PrescribedController of Constant functions), 0.5 s.
- arm26: Models/Arm26/arm26.osim, equilibrated, constant excitations (below), 0.5 s.
- tug_of_war_millard: Models/Tug_of_War/Tug_of_War_Millard.osim (two Millard2012EquilibriumMuscles,
  compliant tendons, fiber_damping 0.1), equilibrated, constant excitations 0.8 and 0.2, 0.5 s.
- tug_of_war_millard_rigid: the same with ignore_tendon_compliance = true on both muscles
  (set through the API after loading; activation is the only muscle state).
- tug_of_war_millard_undamped: the same with fiber_damping = 0 (OpenSim's classic-Hill branch:
  fibre velocity from the inverse force-velocity curve).
- bouncing_block: Models/BouncingBlock/bouncing_block.osim (free block with a two-link leg held
  to the y axis by two PointOnLineConstraints, Hunt-Crossley foot contact, hip bushing, knee
  limit, a point-to-point spring), from the state initSystem assembles, 1 s.
- toy_landing: Models/ToyLanding/ToyLandingModel.osim as shipped (70 Thelen2003 muscles driven by
  its ToyReflexController, Hunt-Crossley foot contact, locked coordinates), equilibrated, 0.5 s:
  falls and lands at about 0.33 s.
- double_pendulum_body_actuators: double_pendulum with two PointActuators on rod2 (body-fixed
  point and direction; ground-fixed direction) and a TorqueActuator rod2-rod1, constant
  controls 0.7, -0.4, 0.5, 1 s. The model is written to
  crates/sinew-simulation/tests/data/forward_sim/double_pendulum_body_actuators.osim.
- double_pendulum_prescribed: double_pendulum with q1 prescribed by a cubic (PolynomialFunction),
  q2 swinging under gravity, 1 s; model written to tests/data/forward_sim/double_pendulum_prescribed.osim.
- smooth_contact: the bouncing block with its forces replaced by two SmoothSphereHalfSpaceForces
  (scripts/make_smooth_contact_model.py's build()), from the state initSystem assembles, 0.45 s
  (the heel lands at about 0.22 s; the block corner hits at 0.46 s, after which OpenSim's own run at
  accuracy 1e-9 differs from its 1e-12 run by 0.3 of a state's range: the reference stops before);
  model written to tests/data/forward_sim/smooth_contact.osim.
- toy_landing_tight: the same at accuracy 1e-11. At 1e-9 the landing's truncation error (OpenSim's
  and sinew's alike) reaches about 2e-6 of a state's range (the reflex-driven activations); the
  tight run is the converged trajectory both are compared against.

Each case writes crates/sinew-simulation/tests/data/forward_sim/<case>_states.sto: time, then every
state variable by its OpenSim path (values 12 significant digits), at report times every 0.01 s
(Manager.integrate called for each report time: the integrator is not restarted between them).
Run with `pip install opensim==4.6`:  python3 scripts/make_forward_sim_reference.py [case ...]
"""
import os
import sys
import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
models = os.path.join(repo, "testdata", "opensim-models", "Models")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "forward_sim")
ACCURACY = 1e-9
DT = 0.01
# Optional case names on the command line: only those are rerun.
ONLY = set(sys.argv[1:])

ARM26_EXCITATIONS = {"TRIlong": 0.3, "TRIlat": 0.2, "TRImed": 0.1, "BIClong": 0.6, "BICshort": 0.5, "BRA": 0.4}
TUG_EXCITATIONS = {"muscle1": 0.8, "muscle2": 0.2}


def add_constant_controller(model, excitations):
    c = osim.PrescribedController()
    c.setName("constant_excitations")
    for name, value in excitations.items():
        c.addActuator(model.getActuators().get(name))
        c.prescribeControlForActuator(name, osim.Constant(value))
    model.addController(c)


def body_actuator_model(path, out):
    """double_pendulum with a PointActuator on rod2 (body-fixed point and direction), one with a
    ground-fixed direction, and a TorqueActuator on rod2 against rod1 (ground axis z); written to
    `out` (the model sinew loads)."""
    model = osim.Model(path)
    rod1, rod2 = model.getBodySet().get("rod1"), model.getBodySet().get("rod2")
    pa = osim.PointActuator("rod2")
    pa.setName("push_local")
    pa.set_point(osim.Vec3(0.1, -0.5, 0.05))
    pa.set_direction(osim.Vec3(1, 0.2, 0))
    pa.set_optimal_force(3.0)
    model.addForce(pa)
    pg = osim.PointActuator("rod2")
    pg.setName("push_global")
    pg.set_point(osim.Vec3(0, -0.3, 0))
    pg.set_direction(osim.Vec3(0, 0, 1))
    pg.set_force_is_global(True)
    pg.set_optimal_force(2.0)
    model.addForce(pg)
    ta = osim.TorqueActuator()
    ta.setName("twist")
    ta.setBodyA(rod2)
    ta.setBodyB(rod1)
    ta.setAxis(osim.Vec3(0, 0, 1))
    ta.setOptimalForce(1.5)
    model.addForce(ta)
    model.finalizeConnections()
    model.printToXML(out)
    return out


def prescribed_model(path, out):
    """double_pendulum with q1 prescribed, q1(t) = -pi/4 + 0.6 t - 0.9 t^2 + 0.4 t^3 rad
    (PolynomialFunction), q2 free; written to `out`."""
    model = osim.Model(path)
    c = model.getCoordinateSet().get("q1")
    c.setPrescribedFunction(osim.PolynomialFunction(osim.Vector([0.4, -0.9, 0.6, -0.7853981633974483])))
    c.setDefaultIsPrescribed(True)
    model.finalizeConnections()
    model.printToXML(out)
    return out


def run(case, path, t_final, excitations=None, equilibrate=False, energy=False, rigid_tendons=False, undamped=False, accuracy=ACCURACY):
    if ONLY and case not in ONLY:
        return
    model = osim.Model(path)
    if undamped:
        for i in range(model.getMuscles().getSize()):
            osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(i)).set_fiber_damping(0.0)
    if rigid_tendons:
        for i in range(model.getMuscles().getSize()):
            model.getMuscles().get(i).set_ignore_tendon_compliance(True)
    if excitations:
        add_constant_controller(model, excitations)
    s = model.initSystem()
    if equilibrate:
        model.equilibrateMuscles(s)
    names = list(model.getStateVariableNames().getitem(i) for i in range(model.getNumStateVariables()))
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    s.setTime(0.0)
    manager.initialize(s)
    rows = []

    def record(st):
        model.realizeDynamics(st)
        row = [st.getTime()] + [model.getStateVariableValue(st, n) for n in names]
        if energy:
            row.append(model.calcKineticEnergy(st) + model.calcPotentialEnergy(st))
        rows.append(row)

    record(s)
    n = int(round(t_final / DT))
    for k in range(1, n + 1):
        s = manager.integrate(k * DT)
        record(s)
    cols = ["time"] + names + (["energy"] if energy else [])
    out = os.path.join(out_dir, "%s_states.sto" % case)
    with open(out, "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\naccuracy=%g\nendheader\n" % (case, len(rows), len(cols), accuracy))
        f.write("\t".join(cols) + "\n")
        for row in rows:
            f.write("\t".join("%.12g" % v for v in row) + "\n")
    print("wrote", out, len(rows), "rows")


os.makedirs(out_dir, exist_ok=True)
run("double_pendulum", os.path.join(models, "Pendulum", "double_pendulum.osim"), 2.0, energy=True)
run("tug_of_war", os.path.join(models, "Tug_of_War", "Tug_of_War.osim"), 0.5, TUG_EXCITATIONS, equilibrate=True)
run("arm26", os.path.join(models, "Arm26", "arm26.osim"), 0.5, ARM26_EXCITATIONS, equilibrate=True)
MILLARD_EXCITATIONS = {"LeftMuscle": 0.8, "RightMuscle": 0.2}
run("tug_of_war_millard", os.path.join(models, "Tug_of_War", "Tug_of_War_Millard.osim"), 0.5, MILLARD_EXCITATIONS, equilibrate=True)
run("tug_of_war_millard_rigid", os.path.join(models, "Tug_of_War", "Tug_of_War_Millard.osim"), 0.5, MILLARD_EXCITATIONS, equilibrate=True,
    rigid_tendons=True)
run("tug_of_war_millard_undamped", os.path.join(models, "Tug_of_War", "Tug_of_War_Millard.osim"), 0.5, MILLARD_EXCITATIONS,
    equilibrate=True, undamped=True)
run("bouncing_block", os.path.join(models, "BouncingBlock", "bouncing_block.osim"), 1.0)
run("toy_landing", os.path.join(models, "ToyLanding", "ToyLandingModel.osim"), 0.5, equilibrate=True)
run("toy_landing_tight", os.path.join(models, "ToyLanding", "ToyLandingModel.osim"), 0.5, equilibrate=True, accuracy=1e-11)
BODY_ACTUATOR_MODEL = os.path.join(out_dir, "double_pendulum_body_actuators.osim")
if not ONLY or "double_pendulum_body_actuators" in ONLY:
    body_actuator_model(os.path.join(models, "Pendulum", "double_pendulum.osim"), BODY_ACTUATOR_MODEL)
run("double_pendulum_body_actuators", BODY_ACTUATOR_MODEL, 1.0, {"push_local": 0.7, "push_global": -0.4, "twist": 0.5})
PRESCRIBED_MODEL = os.path.join(out_dir, "double_pendulum_prescribed.osim")
if not ONLY or "double_pendulum_prescribed" in ONLY:
    prescribed_model(os.path.join(models, "Pendulum", "double_pendulum.osim"), PRESCRIBED_MODEL)
run("double_pendulum_prescribed", PRESCRIBED_MODEL, 1.0)
SMOOTH_MODEL = os.path.join(out_dir, "smooth_contact.osim")
if not ONLY or "smooth_contact" in ONLY:
    sys.path.insert(0, here)
    from make_smooth_contact_model import build as build_smooth_contact

    build_smooth_contact().printToXML(SMOOTH_MODEL)
run("smooth_contact", SMOOTH_MODEL, 0.45)
