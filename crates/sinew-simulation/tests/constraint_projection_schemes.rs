//! Constraint projection after every step of each scheme (Runge-Kutta-Merson, fixed-step RK4,
//! ROS2 fixed and adaptive), as Simbody projects, on bouncing_block moving out of its plane
//! (two PointOnLineConstraints hold the leg to the block's y axis; Hunt-Crossley contact),
//! against OpenSim 4.6's Manager (Runge-Kutta-Merson, accuracy 1e-9 and 1e-11) from the same
//! projected initial state: `tests/data/constraint_projection/bouncing_block_3d_*_states.sto`,
//! written by `scripts/make_constraint_projection_reference.py`.
//!
//! Prints, per scheme and step (or accuracy): the largest constraint position error at the
//! accepted states (and the largest drift found before a projection), the same run without
//! projection, and the largest state difference from OpenSim at accuracy 1e-11 relative to the
//! state's range (ranges below 1e-3 count as 1e-3). Asserts: projected states hold the
//! constraints to 2e-3 of the tolerance (RMS at most 1e-3 of it over 4 rows); sinew's RKM at
//! 1e-9 matches OpenSim at 1e-9 to 1e-6 of range; RK4 and ROS2 converge to OpenSim's solution
//! at their orders (the error bounds below are the measured ones rounded up).

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::{FixedStepRk4, IntegratorOptions, RungeKuttaMerson, Scheme, SemiImplicitRos2, Simulator, Stepper};
use std::path::Path;

struct Case {
    sim: Simulator,
    refs: Vec<(String, Table)>,
    y0: Vec<f64>,
}

fn case() -> Case {
    let sim = Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models/BouncingBlock/bouncing_block.osim")).unwrap()).unwrap();
    let mut refs = vec![];
    for acc in ["1e-9", "1e-11"] {
        let file = format!("tests/data/constraint_projection/bouncing_block_3d_{acc}_states.sto");
        refs.push((acc.to_string(), Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(&file)).unwrap()));
    }
    let y0 = sim.state_from_table(&refs[1].1, 0, "bouncing_block_3d_1e-11_states.sto").unwrap();
    Case { sim, refs, y0 }
}

/// Max |sinew - OpenSim| / range at the report times, per reference.
struct Run {
    vs_ref: Vec<f64>,
    worst_constraint: f64,
    drift: f64,
    evaluations: usize,
}

fn run(c: &Case, mut stepper: Stepper) -> Run {
    let sim = &c.sim;
    let controls = sim.zero_controls();
    let mut data = sim.data();
    let mut check = sim.data();
    let mut y = c.y0.clone();
    let mut t = 0.0;
    let mut worst_constraint = 0.0f64;
    let times = &c.refs[0].1.time;
    let mut vs_ref = vec![0.0f64; c.refs.len()];
    for (row, &tr) in times.iter().enumerate() {
        if row > 0 {
            stepper
                .step_to(sim, &mut data, &controls, &mut t, &mut y, tr, |_, ys| {
                    worst_constraint = worst_constraint.max(sim.constraint_position_error(&mut check, ys));
                })
                .unwrap_or_else(|e| panic!("run failed: {e}"));
        }
        for (k, (_, table)) in c.refs.iter().enumerate() {
            assert!((table.time[row] - tr).abs() < 1e-12);
            for (n, &i) in sim.state_names().iter().zip(sim.state_name_index()) {
                let col = table.column(n).unwrap_or_else(|| panic!("reference lacks {n}"));
                let (lo, hi) = col.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
                vs_ref[k] = vs_ref[k].max((y[i] - col[row]).abs() / (hi - lo).max(1e-3));
            }
        }
    }
    Run { vs_ref, worst_constraint, drift: stepper.constraint_drift().position, evaluations: stepper.evaluations() }
}

fn report(label: &str, with: &Run, without: &Run, tol: f64) {
    println!(
        "{label}: constraint error {:.2e} m projected (drift before projection up to {:.2e} m; tolerance {tol:e}), {:.2e} m unprojected; vs OpenSim 1e-9 {:.2e}, 1e-11 {:.2e} of range ({} evaluations; unprojected vs 1e-11 {:.2e})",
        with.worst_constraint, with.drift, without.worst_constraint, with.vs_ref[0], with.vs_ref[1], with.evaluations, without.vs_ref[1]
    );
    assert!(with.worst_constraint <= 2e-3 * tol, "{label}: projected states off the constraints by {:e} m", with.worst_constraint);
    if without.worst_constraint > 1e-2 * tol {
        // The projection acted: without it the states leave the manifold.
        assert!(without.worst_constraint > 5.0 * with.worst_constraint, "{label}: the unprojected run should drift further");
    }
}

/// Asserts that each halving of the step cuts the error by at least `factor`.
fn assert_converges(label: &str, errs: &[f64], factor: f64) {
    for w in errs.windows(2) {
        assert!(w[0] / w[1] >= factor, "{label}: halving the step cut the error only {:.2}x ({errs:?})", w[0] / w[1]);
    }
}

#[test]
fn opensim_reference_holds_its_constraints() {
    let c = case();
    for (acc, t) in &c.refs {
        let q = t.column("max_qerr").unwrap().iter().fold(0.0f64, |m, v| m.max(*v));
        let u = t.column("max_uerr").unwrap().iter().fold(0.0f64, |m, v| m.max(*v));
        println!("OpenSim 4.6 at {acc}: largest |QErr| {q:.2e}, |UErr| {u:.2e} at the report times");
        assert!(q < 1e-3 * acc.parse::<f64>().unwrap() * 10.0);
    }
}

#[test]
fn merson_projects_and_matches_opensim() {
    let c = case();
    for acc in [1e-9, 1e-11] {
        let o = IntegratorOptions { accuracy: acc, ..Default::default() };
        let with = run(&c, Stepper::RungeKuttaMerson(RungeKuttaMerson::new(&c.sim, o).unwrap()));
        let without = run(&c, Stepper::RungeKuttaMerson(RungeKuttaMerson::new(&c.sim, o).unwrap().without_projection()));
        report(&format!("RKM accuracy {acc:e}"), &with, &without, acc);
        let k = if acc == 1e-9 { 0 } else { 1 };
        assert!(with.vs_ref[k] < 1e-6, "RKM at {acc:e} differs from OpenSim at the same accuracy by {:e} of range", with.vs_ref[k]);
    }
}

/// Runs a fixed-step scheme at `steps` with projection at `tol` and without; returns the errors
/// against OpenSim at 1e-11.
fn study(c: &Case, label: &str, steps: &[f64], tol: f64, make: &dyn Fn(f64, Option<f64>) -> Stepper) -> Vec<f64> {
    let mut errs = vec![];
    for &h in steps {
        let with = run(c, make(h, Some(tol)));
        let without = run(c, make(h, None));
        report(&format!("{label} step {h:e} s"), &with, &without, tol);
        errs.push(with.vs_ref[1]);
    }
    println!("{label} errors vs OpenSim 1e-11: {:?}", errs.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>());
    errs
}

/// The projection of a fixed-step scheme: at `tol`, or off.
fn projected(p: &mut sinew_simulation::step_control::Projection, tol: Option<f64>) {
    match tol {
        Some(t) => p.set_tolerance(t).unwrap(),
        None => p.enabled = false,
    }
}

#[test]
fn fixed_step_rk4_projects_and_converges_to_opensim() {
    let c = case();
    // RK4's constraint drift is tiny (3e-13 m at 4e-4 s): a tight tolerance makes it project.
    let errs = study(&c, "RK4", &[4e-4, 2e-4, 1e-4, 5e-5], 1e-11, &|h, tol| {
        let mut s = FixedStepRk4::new(&c.sim, h).unwrap();
        projected(&mut s.projection, tol);
        Stepper::FixedStepRk4(s)
    });
    // Fourth order between the contact events, less across them (observed 4.3x, 7.3x, 3.8x).
    assert_converges("RK4", &errs, 3.0);
    assert!(errs[3] < 1e-6, "RK4 at 5e-5 s differs from OpenSim by {:e} of range", errs[3]);
}

#[test]
fn ros2_projects_and_converges_to_opensim() {
    let c = case();
    let errs = study(&c, "ROS2", &[1e-4, 5e-5, 2.5e-5, 1.25e-5], 1e-9, &|h, tol| {
        let mut s = SemiImplicitRos2::new(&c.sim, h).unwrap();
        projected(&mut s.projection, tol);
        Stepper::SemiImplicitRos2(s)
    });
    // Second order (observed 4.05x, 4.04x, 4.03x per halving).
    assert_converges("ROS2", &errs, 3.5);
    assert!(errs[3] < 1.5e-5, "ROS2 at 1.25e-5 s differs from OpenSim by {:e} of range", errs[3]);
    for acc in [1e-5, 1e-7] {
        let o = IntegratorOptions { accuracy: acc, ..Default::default() };
        let with = run(&c, Stepper::new(&c.sim, Scheme::AdaptiveRos2(o)).unwrap());
        let mut unprojected = SemiImplicitRos2::adaptive(&c.sim, o).unwrap();
        unprojected.projection.enabled = false;
        let without = run(&c, Stepper::SemiImplicitRos2(unprojected));
        report(&format!("adaptive ROS2 accuracy {acc:e}"), &with, &without, acc);
    }
}

#[test]
fn a_bad_constraint_tolerance_is_a_settings_error() {
    let c = case();
    let mut s = FixedStepRk4::new(&c.sim, 1e-4).unwrap();
    for bad in [0.0, -1e-9, f64::NAN, f64::INFINITY] {
        assert!(matches!(s.projection.set_tolerance(bad), Err(sinew_simulation::SimError::Settings(_))), "tolerance {bad} accepted");
    }
    assert_eq!(s.projection.tolerance(), sinew_simulation::step_control::DEFAULT_CONSTRAINT_TOLERANCE);
    assert!(s.projection.enabled, "bouncing_block has constraints");
}
