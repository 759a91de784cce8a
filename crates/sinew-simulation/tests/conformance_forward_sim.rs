//! Forward simulations against OpenSim 4.6 (`Manager`, Runge-Kutta-Merson at accuracy 1e-9):
//! the passive double pendulum (with its energy balance), Tug_of_War and arm26 with constant
//! excitations (Thelen2003 muscles: activation and fibre-length states, equilibrated at t = 0),
//! Tug_of_War_Millard (Millard2012EquilibriumMuscle with damped and undamped compliant tendons,
//! and with `ignore_tendon_compliance`), the bouncing block (contact, bushing, constraints) and ToyLanding
//! (70 Thelen2003 muscles under its ToyReflexController, Hunt-Crossley foot contact), and the
//! bouncing block on two SmoothSphereHalfSpaceForces (`smooth_contact`).
//! References: `tests/data/forward_sim/<case>_states.sto`, written by
//! `scripts/make_forward_sim_reference.py`. Every state (coordinates, speeds, activations,
//! fibre lengths) must stay within 1e-6 of its range over the run (ranges below 1e-3 count
//! as 1e-3: a state OpenSim keeps at rest must stay within 1e-9 of it). The bushing's
//! `dissipated_energy` states (bouncing_block, ToyLanding) are integrated and compared too.

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::controls::ControlSource;
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson, Simulator};
use std::path::Path;

struct Outcome {
    worst_rel: f64,
    worst_state: String,
    initial_rel: f64,
    energy_drift: f64,
    energy_vs_opensim: f64,
    steps: usize,
}

/// Smallest range a state is compared against (units of the state).
const RANGE_FLOOR: f64 = 1e-3;

fn run_case(case: &str, model_rel: &str, excitations: &[(&str, f64)], equilibrate: bool) -> Outcome {
    run_case_from(case, model_rel, excitations, equilibrate, false, &|_| {})
}

/// Last reference time compared (all rows unless set).
static T_MAX: std::sync::Mutex<Option<(String, f64)>> = std::sync::Mutex::new(None);

fn run_case_from(
    case: &str,
    model_rel: &str,
    excitations: &[(&str, f64)],
    equilibrate: bool,
    initial_from_reference: bool,
    edit: &dyn Fn(&mut sinew_model::Model),
) -> Outcome {
    run_case_at(case, model_rel, excitations, equilibrate, initial_from_reference, edit, 1e-9)
}

/// As [`run_case_from`], sinew at accuracy `accuracy` (the reference's own accuracy).
fn run_case_at(
    case: &str,
    model_rel: &str,
    excitations: &[(&str, f64)],
    equilibrate: bool,
    initial_from_reference: bool,
    edit: &dyn Fn(&mut sinew_model::Model),
    accuracy: f64,
) -> Outcome {
    let path = sinew_model::reference::opensim_models().join("Models").join(model_rel);
    let mut model = load_osim(&path).unwrap();
    edit(&mut model);
    let sim = Simulator::new(model).unwrap();
    let table = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/forward_sim/{case}_states.sto"))).unwrap();
    let mut controls = sim.zero_controls();
    // The model's own controllers (PrescribedController, ToyReflexController), as OpenSim runs them.
    controls.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), &path).unwrap();
    for (name, v) in excitations {
        controls.set(sim.actuator_names(), "test", name, ControlSource::Constant(*v)).unwrap();
    }
    let mut data = sim.data();
    let mut y = if initial_from_reference { sim.state_from_table(&table, 0, case).unwrap() } else { sim.default_state() };
    if equilibrate {
        sim.equilibrate_muscles(&mut data, 0.0, &mut y).unwrap();
    }
    let cols: Vec<(usize, &[f64], f64)> = sim
        .state_names()
        .iter()
        .zip(sim.state_name_index())
        .map(|(n, &i)| {
            let c = table.column(n).unwrap_or_else(|| panic!("reference lacks {n}"));
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            // A state that stays at rest (OpenSim's range at rounding level, e.g. the block's
            // out-of-plane coordinates held by its constraints) is compared against a range
            // of 1e-3 (rad, m, rad/s, m/s): an absolute 1e-9.
            let range = (hi - lo).max(RANGE_FLOOR);
            (i, c, range)
        })
        .collect();
    assert_eq!(cols.len(), table.labels.iter().filter(|l| *l != "energy").count(), "state count differs from OpenSim's");
    let energy = table.column("energy");
    let e0 = sim.mechanical_energy(&mut data, &y);
    let mut out = Outcome { worst_rel: 0.0, worst_state: String::new(), initial_rel: 0.0, energy_drift: 0.0, energy_vs_opensim: 0.0, steps: 0 };
    let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy, ..Default::default() }).unwrap();
    let mut t = 0.0;
    let t_max = T_MAX.lock().unwrap().as_ref().filter(|(c, _)| c == case).map(|(_, t)| *t).unwrap_or(f64::INFINITY);
    for (row, &tr) in table.time.iter().enumerate() {
        if tr > t_max + 1e-12 {
            break;
        }
        if row > 0 {
            integ.step_to(&sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}).unwrap();
        }
        for (k, (i, c, range)) in cols.iter().enumerate() {
            let rel = (y[*i] - c[row]).abs() / range;
            if row == 0 {
                out.initial_rel = out.initial_rel.max(rel);
            }
            if rel > out.worst_rel {
                out.worst_rel = rel;
                out.worst_state = format!("{} at t = {tr}", sim.state_names()[k]);
            }
        }
        if let Some(e) = energy {
            let en = sim.mechanical_energy(&mut data, &y);
            out.energy_drift = out.energy_drift.max((en - e0).abs() / e0.abs());
            out.energy_vs_opensim = out.energy_vs_opensim.max((en - e[row]).abs() / e[row].abs());
        }
    }
    out.steps = integ.stats.steps_taken;
    if std::env::var("SINEW_SIM_DEBUG").is_ok() {
        for (k, (i, c, range)) in cols.iter().enumerate() {
            println!("  {} final sinew {:.12e} OpenSim {:.12e} range {:.3e}", sim.state_names()[k], y[*i], c[c.len() - 1], range);
        }
    }
    println!(
        "{case}: {} states over {} report times, {} steps: max |sinew - OpenSim| / range = {:.2e} ({}), at t = 0 {:.2e}",
        cols.len(),
        table.time.iter().filter(|&&t| t <= t_max + 1e-12).count(),
        out.steps,
        out.worst_rel,
        out.worst_state,
        out.initial_rel
    );
    out
}

#[test]
fn double_pendulum_passive_matches_opensim_and_conserves_energy() {
    let o = run_case("double_pendulum", "Pendulum/double_pendulum.osim", &[], false);
    println!("double_pendulum: energy drift {:.2e} of the initial energy; energy vs OpenSim's {:.2e} relative", o.energy_drift, o.energy_vs_opensim);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
    assert!(o.energy_drift < 1e-8, "energy drift {:.3e}", o.energy_drift);
    assert!(o.energy_vs_opensim < 1e-8, "energy differs from OpenSim's by {:.3e}", o.energy_vs_opensim);
}

#[test]
fn tug_of_war_thelen_matches_opensim() {
    let o = run_case("tug_of_war", "Tug_of_War/Tug_of_War.osim", &[("muscle1", 0.8), ("muscle2", 0.2)], true);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn arm26_constant_excitations_match_opensim() {
    let ex = [("TRIlong", 0.3), ("TRIlat", 0.2), ("TRImed", 0.1), ("BIClong", 0.6), ("BICshort", 0.5), ("BRA", 0.4)];
    let o = run_case("arm26", "Arm26/arm26.osim", &ex, true);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn bouncing_block_contact_matches_opensim() {
    // From the state OpenSim's initSystem assembled (the PointOnLine constraints hold there).
    let o = run_case_from("bouncing_block", "BouncingBlock/bouncing_block.osim", &[], false, true, &|_| {});
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn tug_of_war_millard_damped_compliant_tendon_matches_opensim() {
    let o = run_case("tug_of_war_millard", "Tug_of_War/Tug_of_War_Millard.osim", &[("LeftMuscle", 0.8), ("RightMuscle", 0.2)], true);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn tug_of_war_millard_rigid_tendon_matches_opensim() {
    let rigid = |m: &mut sinew_model::Model| {
        for f in &mut m.forces {
            if let sinew_model::ForceKind::Muscle { params, .. } = &mut f.kind {
                params.ignore_tendon_compliance = true;
            }
        }
    };
    let o = run_case_from("tug_of_war_millard_rigid", "Tug_of_War/Tug_of_War_Millard.osim", &[("LeftMuscle", 0.8), ("RightMuscle", 0.2)], true, false, &rigid);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn toy_landing_reflexes_and_contact_match_opensim() {
    // sinew's own equilibration of the 70 muscles vs OpenSim's (Newton stopped at 1e-8 F_max):
    let e = run_case("toy_landing", "ToyLanding/ToyLandingModel.osim", &[], true);
    assert!(e.initial_rel < 1e-6, "equilibrated fibre lengths differ by {:.3e} of their range", e.initial_rel);
    // The dynamics from OpenSim's equilibrated state, both at accuracy 1e-9, through the fall
    // and the first 20 ms of foot contact (landing at about 0.33 s). Later in the landing both
    // integrators' truncation errors at 1e-9 reach about 2e-6 of a range (the reflex-driven
    // activations; sinew at 1e-11 stays within 1.1e-6 of OpenSim at 1e-9 there): the whole run
    // is compared at accuracy 1e-11 below.
    *T_MAX.lock().unwrap() = Some(("toy_landing".into(), 0.35));
    let o = run_case_from("toy_landing", "ToyLanding/ToyLandingModel.osim", &[], false, true, &|_| {});
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn toy_landing_whole_run_matches_opensim_at_tight_accuracy() {
    // All 0.5 s, both at accuracy 1e-11: the landing, the heel leaving the platform while the
    // toes stay on (contacts visited in Simbody's order, so a separating heel does not drop
    // the toes' forces), the reflex responses.
    let o = run_case_at("toy_landing_tight", "ToyLanding/ToyLandingModel.osim", &[], false, true, &|_| {}, 1e-11);
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

#[test]
fn tug_of_war_millard_undamped_compliant_tendon_matches_opensim() {
    let undamped = |m: &mut sinew_model::Model| {
        for f in &mut m.forces {
            if let sinew_model::ForceKind::Muscle { params, .. } = &mut f.kind {
                if let sinew_model::MuscleLaw::Millard2012(p) = &mut params.law {
                    p.fiber_damping = 0.0;
                }
            }
        }
    };
    let o = run_case_from(
        "tug_of_war_millard_undamped",
        "Tug_of_War/Tug_of_War_Millard.osim",
        &[("LeftMuscle", 0.8), ("RightMuscle", 0.2)],
        true,
        false,
        &undamped,
    );
    assert!(o.worst_rel < 1e-6, "states differ by {:.3e} of their range ({})", o.worst_rel, o.worst_state);
}

/// A case whose model the reference script wrote next to its states, with constant controls,
/// from the reference's first row at accuracy 1e-9: the largest |sinew - OpenSim| / range.
fn run_written_model(case: &str, constant_controls: &[(&str, f64)]) -> (f64, String) {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/forward_sim/{case}.osim"));
    let sim = Simulator::new(load_osim(&model).unwrap()).unwrap();
    let table = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/forward_sim/{case}_states.sto"))).unwrap();
    let mut controls = sim.zero_controls();
    for (name, v) in constant_controls {
        controls.set(sim.actuator_names(), "test", name, ControlSource::Constant(*v)).unwrap();
    }
    let mut data = sim.data();
    let mut y = sim.state_from_table(&table, 0, "reference").unwrap();
    let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy: 1e-9, ..Default::default() }).unwrap();
    let mut t = 0.0;
    let mut worst = (0.0f64, String::new());
    for (row, &tr) in table.time.iter().enumerate().skip(1) {
        integ.step_to(&sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}).unwrap();
        for (n, &i) in sim.state_names().iter().zip(sim.state_name_index()) {
            let c = table.column(n).unwrap();
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            let rel = (y[i] - c[row]).abs() / (hi - lo).max(RANGE_FLOOR);
            if rel > worst.0 {
                worst = (rel, format!("{n} at t = {tr}"));
            }
        }
    }
    println!("{case}: max |sinew - OpenSim| / range = {:.2e} ({})", worst.0, worst.1);
    worst
}

#[test]
fn body_actuators_match_opensim() {
    // PointActuators (body-fixed point and direction; ground-fixed direction) and a
    // TorqueActuator between the two links of double_pendulum, constant controls.
    let worst = run_written_model("double_pendulum_body_actuators", &[("push_local", 0.7), ("push_global", -0.4), ("twist", 0.5)]);
    assert!(worst.0 < 1e-6, "states differ by {:.3e} of their range ({})", worst.0, worst.1);
}

#[test]
fn prescribed_coordinate_matches_opensim() {
    // q1 follows a cubic of time (value and speed exactly), q2 swings under the motion.
    let worst = run_written_model("double_pendulum_prescribed", &[]);
    assert!(worst.0 < 1e-6, "states differ by {:.3e} of their range ({})", worst.0, worst.1);
}

/// A constant ground-frame force at a point of one body, as an external load.
#[derive(Debug)]
struct GroundForceOnBody {
    body: sinew_model::BodyId,
    point_in_body_m: sinew_model::math::spatial::Vec3,
    force_n: sinew_model::math::spatial::Vec3,
}

impl sinew_simulation::controls::ExternalLoad for GroundForceOnBody {
    fn apply(&self, _t: f64, tree: &sinew_kinematics::Tree, kin: &sinew_kinematics::KinematicsData, loads: &mut sinew_dynamics::inverse::AppliedLoads) {
        let node = tree.node_of(self.body);
        let p = kin.node_pose[node.idx()].apply(&self.point_in_body_m);
        loads.add_point_force(node, &p, &self.force_n);
    }
}

#[test]
fn external_loads_act_as_the_equivalent_point_actuator() {
    // The body-actuator model's `push_local` PointActuator at a fixed pose direction is not a
    // constant ground force, so compare with a ground-fixed one instead: a PointActuator with
    // `force_is_global` (control 1) against the same force given as an external load.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/forward_sim/double_pendulum_body_actuators.osim");
    let mut model = load_osim(&path).unwrap();
    let k = model.forces.iter().position(|f| f.name == "push_local").unwrap();
    let (body, point) = match &mut model.forces[k].kind {
        sinew_model::ForceKind::PointActuator(p) => {
            p.force_is_global = true;
            p.direction = sinew_model::math::spatial::Vec3::new(0.6, 0.8, 0.0);
            (p.body, p.point_m)
        }
        _ => unreachable!(),
    };
    let sim = Simulator::new(model).unwrap();
    let run = |controls: &sinew_simulation::Controls| {
        let mut data = sim.data();
        let mut y = sim.default_state();
        let mut t = 0.0;
        let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy: 1e-10, ..Default::default() }).unwrap();
        integ.step_to(&sim, &mut data, controls, &mut t, &mut y, 0.5, |_| {}).unwrap();
        y
    };
    let mut with_actuator = sim.zero_controls();
    with_actuator.set(sim.actuator_names(), "test", "push_local", ControlSource::Constant(1.0)).unwrap();
    let mut with_load = sim.zero_controls();
    let force_n = sinew_model::math::spatial::Vec3::new(0.6, 0.8, 0.0) * 3.0;
    with_load.external.push(std::sync::Arc::new(GroundForceOnBody { body, point_in_body_m: point, force_n }));
    let (a, b, passive) = (run(&with_actuator), run(&with_load), run(&sim.zero_controls()));
    let diff = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let effect = a.iter().zip(&passive).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    println!("external load vs point actuator: max state difference {diff:.2e} (effect of the force {effect:.2e})");
    assert!(effect > 1e-2, "the force should change the motion");
    assert!(diff < 1e-12, "external load and actuator differ by {diff:.3e}");
}

#[test]
fn smooth_sphere_half_space_contact_matches_opensim() {
    // The bouncing block with two SmoothSphereHalfSpaceForces (heel and a block corner against
    // the platform), falling from its assembled state: the heel lands at about 0.22 s; the run
    // stops at 0.45 s, before the corner's impact (where OpenSim's 1e-9 run is not converged).
    let worst = run_written_model("smooth_contact", &[]);
    assert!(worst.0 < 1e-6, "states differ by {:.3e} of their range ({})", worst.0, worst.1);
}
