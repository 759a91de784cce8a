//! The semi-implicit scheme (`SemiImplicitRos2`: ROS2 W-method, implicit in the muscle states)
//! against OpenSim 4.6's Runge-Kutta-Merson at accuracy 1e-9 (`tests/data/forward_sim/`, written
//! by `scripts/make_forward_sim_reference.py`), with constant excitations: prints, per step size,
//! the largest state error relative to the state's range over the run (ranges below 1e-3 count
//! as 1e-3), the derivative evaluations, and the observed order `log2(e(2h) / e(h))`, beside
//! RK4 and sinew's Runge-Kutta-Merson. Asserts the stated order (2: halving the step cuts the
//! error at least 3x in the asymptotic range), the error bounds DEVELOPERS.md states, and the
//! adaptive form needing fewer evaluations than Runge-Kutta-Merson at accuracy 1e-4 (Tug_of_War).

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::controls::ControlSource;
use sinew_simulation::{IntegratorOptions, Scheme, SimError, Simulator, Stepper};
use std::path::Path;

struct Case {
    sim: Simulator,
    controls: sinew_simulation::Controls,
    table: Table,
    y0: Vec<f64>,
}

fn case(name: &str, model: &str, ex: &[(&str, f64)]) -> Case {
    let sim = Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models").join(model)).unwrap()).unwrap();
    let mut controls = sim.zero_controls();
    for (n, v) in ex {
        controls.set(sim.actuator_names(), "test", n, ControlSource::Constant(*v)).unwrap();
    }
    let table = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/forward_sim/{name}_states.sto"))).unwrap();
    let mut data = sim.data();
    let mut y0 = sim.default_state();
    sim.equilibrate_muscles(&mut data, 0.0, &mut y0).unwrap();
    Case { sim, controls, table, y0 }
}

/// (max error / range, evaluations) of a scheme over the reference's report times.
fn run(c: &Case, scheme: Scheme) -> Result<(f64, usize), SimError> {
    let mut data = c.sim.data();
    let mut y = c.y0.clone();
    let mut t = 0.0;
    let mut s = Stepper::new(&c.sim, scheme)?;
    let mut w = 0.0f64;
    for (row, &tr) in c.table.time.iter().enumerate().skip(1) {
        s.step_to(&c.sim, &mut data, &c.controls, &mut t, &mut y, tr, |_, _| {})?;
        for (n, &i) in c.sim.state_names().iter().zip(c.sim.state_name_index()) {
            let col = c.table.column(n).unwrap();
            let (lo, hi) = col.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            let e = (y[i] - col[row]).abs() / (hi - lo).max(1e-3);
            if e > w && std::env::var("ROS2_WORST").is_ok() {
                println!("  worst {n} at t = {tr}: {e:.2e} (sinew {}, OpenSim {})", y[i], col[row]);
            }
            w = w.max(e);
        }
    }
    Ok((w, s.evaluations()))
}

/// Errors of ROS2 at `steps` (each half the previous), printed with the observed orders.
fn study(name: &str, model: &str, ex: &[(&str, f64)], steps: &[f64]) -> Vec<f64> {
    let c = case(name, model, ex);
    for acc in [1e-4, 1e-5, 1e-9] {
        let (e, n) = run(&c, Scheme::RungeKuttaMerson(IntegratorOptions { accuracy: acc, ..Default::default() })).unwrap();
        println!("{name}: Runge-Kutta-Merson accuracy {acc:e}: max error / range {e:.2e}, {n} evaluations");
    }
    for acc in [1e-2, 1e-3, 1e-4, 1e-5] {
        let (e, n) = run(&c, Scheme::AdaptiveRos2(IntegratorOptions { accuracy: acc, ..Default::default() })).unwrap();
        println!("{name}: adaptive ROS2 accuracy {acc:e}: max error / range {e:.2e}, {n} evaluations");
    }
    let mut out: Vec<f64> = Vec::new();
    for &h in steps {
        let (e, n) = run(&c, Scheme::SemiImplicitRos2 { step_s: h }).unwrap_or_else(|err| panic!("{name}: ROS2 at {h} s failed: {err}"));
        let order = out.last().map(|&p| format!(", observed order {:.2}", (p / e).log2())).unwrap_or_default();
        println!("{name}: ROS2 step {h:e} s: max error / range {e:.2e}, {n} evaluations{order}");
        match run(&c, Scheme::FixedStepRk4 { step_s: h }) {
            Ok((e4, n4)) => println!("{name}:   RK4 step {h:e} s: max error / range {e4:.2e}, {n4} evaluations"),
            Err(err) => println!("{name}:   RK4 step {h:e} s: fails ({})", err.to_string().lines().next().unwrap_or("")),
        }
        out.push(e);
    }
    out
}

#[test]
fn ros2_converges_at_second_order_to_the_tight_merson_solution() {
    let steps = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4];
    let tug = [("muscle1", 0.8), ("muscle2", 0.2)];
    let e = study("tug_of_war", "Tug_of_War/Tug_of_War.osim", &tug, &steps);
    // Order 2: each halving from 2e-3 s cuts the error about 4x (measured 3.9-4.3x).
    for k in 2..e.len() {
        assert!(e[k] * 3.0 < e[k - 1], "Tug_of_War: halving the step to {:e} s cut the error {:.2e} only to {:.2e}", steps[k], e[k - 1], e[k]);
    }
    assert!(e[2] < 2e-3 && e[4] < 1.2e-4, "Tug_of_War: ROS2 at 1e-3 / 2.5e-4 s is off by {:.2e} / {:.2e} of a range", e[2], e[4]);
    let c = case("tug_of_war", "Tug_of_War/Tug_of_War.osim", &tug);
    let (ea, na) = run(&c, Scheme::AdaptiveRos2(IntegratorOptions { accuracy: 1e-4, ..Default::default() })).unwrap();
    let (em, nm) = run(&c, Scheme::RungeKuttaMerson(IntegratorOptions { accuracy: 1e-4, ..Default::default() })).unwrap();
    assert!(ea < 2e-3 && na < nm, "Tug_of_War at accuracy 1e-4: adaptive ROS2 {ea:.2e} in {na} evaluations, Merson {em:.2e} in {nm}");
    let e = study("tug_of_war_millard", "Tug_of_War/Tug_of_War_Millard.osim", &[("LeftMuscle", 0.8), ("RightMuscle", 0.2)], &steps);
    for k in 2..e.len() {
        assert!(e[k] * 3.0 < e[k - 1], "Tug_of_War_Millard: halving the step to {:e} s cut the error {:.2e} only to {:.2e}", steps[k], e[k - 1], e[k]);
    }
    // arm26: TRIlong's fibre length jumps near t = 0.2 s (its path reaches a wrap event);
    // ROS2 converges there only below ~5e-4 s (fixed) and its adaptive form misses the
    // transient (0.17 of the elbow speed's range at every accuracy; DEVELOPERS.md).
    let arm = [("TRIlong", 0.3), ("TRIlat", 0.2), ("TRImed", 0.1), ("BIClong", 0.6), ("BICshort", 0.5), ("BRA", 0.4)];
    let e = study("arm26", "Arm26/arm26.osim", &arm, &steps);
    assert!(e[4] < 2e-2, "arm26: ROS2 at 2.5e-4 s is off by {:.2e} of a range", e[4]);
}

#[test]
fn ros2_bad_settings_are_typed_errors() {
    let tug = [("muscle1", 0.8), ("muscle2", 0.2)];
    let c = case("tug_of_war", "Tug_of_War/Tug_of_War.osim", &tug);
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(Stepper::new(&c.sim, Scheme::SemiImplicitRos2 { step_s: h }), Err(SimError::Settings(_))), "step {h} accepted");
    }
}
