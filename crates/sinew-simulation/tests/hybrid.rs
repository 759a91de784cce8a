//! Hybrid ID/FD simulation (`sinew_simulation::hybrid`) against its two limits:
//! - every coordinate prescribed equals `sinew static-optimization` (`run_static_optimization`
//!   on the same motion, prepared the same way) to 1e-9 per activation;
//! - every coordinate free with zero controls equals `sinew forward` (`run::simulate`, and the
//!   Runge-Kutta-Merson stepped to the same report times) to 1e-9 per state.
//!
//! Inputs: opensim-models' arm26 and the IK motion of `opensim_reference()/arm26` (no generated reference:
//! both sides are sinew's own, already checked against OpenSim 4.6 by their conformance tests).

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{run_static_optimization, FrameStatus, SoSettings};
use sinew_model::io::osim::load_osim;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridSpec, Recruitment};
use sinew_simulation::run::{simulate, ForwardSpec};
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson, Simulator};

fn arm26() -> (Simulator, PreparedMotion) {
    let dir = sinew_model::reference::opensim_reference().join("arm26");
    let model = load_osim(&sinew_model::reference::opensim_models().join("Models/Arm26/arm26.osim")).unwrap();
    let mpath = dir.join("arm26_InverseKinematics.mot");
    let table = sinew_model::io::table::Table::read(&mpath).unwrap();
    let mapped = map_table_with(&model, &table, &mpath, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Zero, &mpath).unwrap();
    (Simulator::new(model).unwrap(), prepared)
}

fn spec(free: Vec<usize>, t0: f64, t1: f64, method: OdeMethod, report: Option<f64>) -> HybridSpec {
    HybridSpec { free, so: SoSettings::default(), recruitment: Recruitment::OpenSimEffort, method, t_initial_s: t0, t_final_s: t1, report_interval_s: report }
}

#[test]
fn all_prescribed_equals_static_optimization() {
    let (sim, prepared) = arm26();
    let model = &sim.model;
    let states = prepared.states(model);
    for range in [(0.25, 0.75), (0.0, 1.0)] {
        let settings = SoSettings { time_range: Some(range), ..Default::default() };
        let so = run_static_optimization(model, &sim.tree, &sim.paths, &states, &settings).unwrap();
        let s = spec(vec![], range.0, range.1, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None);
        let h = run_hybrid(&sim, Some(&prepared), &s, &Device::default(), &sim.zero_controls(), None).unwrap();
        assert_eq!(h.time_s, so.time, "frame times");
        assert_eq!(h.actuator_names, so.names);
        let mut worst = 0.0f64;
        for (a, b) in h.activation.iter().zip(&so.activation) {
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(h.status.iter().all(|s| *s == FrameStatus::Solved));
        println!(
            "arm26 {range:?}: {} frames x {} actuators, hybrid (all prescribed) vs static optimization: max |da| = {worst:.2e}",
            h.time_s.len(),
            h.actuator_names.len()
        );
        assert!(worst <= 1e-9, "{worst}");
    }
}

#[test]
fn all_free_zero_controls_equals_forward() {
    let (sim, prepared) = arm26();
    let controls = sim.zero_controls();
    let mut data = sim.data();
    let mut y0 = sim.default_state();
    sim.equilibrate_muscles(&mut data, 0.0, &mut y0).unwrap();
    let free: Vec<usize> = (0..sim.nq()).collect();
    let (t0, t1) = (0.0, 0.5);
    // sinew forward's run: one step_to to the final time.
    let fwd = simulate(
        &sim,
        &controls,
        &y0,
        &ForwardSpec { t_initial_s: t0, t_final_s: t1, integrator: IntegratorOptions { accuracy: 1e-9, ..Default::default() }, equilibrate: false },
    )
    .unwrap();
    let s = spec(free.clone(), t0, t1, OdeMethod::Merson { accuracy: 1e-9, max_step_s: None }, Some(t1 - t0));
    let h = run_hybrid(&sim, Some(&prepared), &s, &Device::default(), &controls, Some(&y0)).unwrap();
    let last = fwd.states.last().unwrap();
    let nq = sim.nq();
    let yh: Vec<f64> = h.q.last().unwrap().iter().chain(h.u.last().unwrap()).copied().collect();
    let worst = yh.iter().zip(&last[..2 * nq]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("arm26 free, zero controls, to {t1} s: {} steps (forward {}), max |dy| at the end = {worst:.2e}", h.steps, fwd.stats.steps_taken);
    assert!(worst <= 1e-9, "{worst}");
    // Report times every 10 ms: the simulator's integrator stepped to the same times.
    let s = spec(free, t0, t1, OdeMethod::Merson { accuracy: 1e-9, max_step_s: None }, Some(0.01));
    let h = run_hybrid(&sim, Some(&prepared), &s, &Device::default(), &controls, Some(&y0)).unwrap();
    let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy: 1e-9, ..Default::default() }).unwrap();
    let (mut t, mut y) = (t0, y0.clone());
    let mut worst = 0.0f64;
    for (k, &tr) in h.time_s.iter().enumerate() {
        integ.step_to(&sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}).unwrap();
        for i in 0..nq {
            worst = worst.max((h.q[k][i] - y[i]).abs()).max((h.u[k][i] - y[nq + i]).abs());
        }
    }
    println!("arm26 free, {} report times: max |dy| = {worst:.2e}", h.time_s.len());
    assert_eq!(h.time_s.len(), 51);
    assert!(worst <= 1e-9, "{worst}");
}
