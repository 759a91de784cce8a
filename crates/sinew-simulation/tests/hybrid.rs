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
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use sinew_simulation::run::{simulate, ForwardSpec};
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson};

fn arm26() -> (HybridModel, PreparedMotion) {
    let dir = sinew_model::reference::opensim_reference().join("arm26");
    let model = load_osim(&sinew_model::reference::opensim_models().join("Models/Arm26/arm26.osim")).unwrap();
    let mpath = dir.join("arm26_InverseKinematics.mot");
    let table = sinew_model::io::table::Table::read(&mpath).unwrap();
    let mapped = map_table_with(&model, &table, &mpath, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Zero, &mpath).unwrap();
    (HybridModel::new(model), prepared)
}

fn spec(free: Vec<usize>, t0: f64, t1: f64, method: OdeMethod, report: Option<f64>) -> HybridSpec {
    HybridSpec { free, so: SoSettings::default(), recruitment: Recruitment::OpenSimEffort, method, t_initial_s: t0, t_final_s: t1, report_interval_s: report }
}

#[test]
fn all_prescribed_equals_static_optimization() {
    let (hm, prepared) = arm26();
    let sim = hm.simulator.as_ref().unwrap();
    let model = &sim.model;
    let states = prepared.states(model);
    for range in [(0.25, 0.75), (0.0, 1.0)] {
        let settings = SoSettings { time_range: Some(range), ..Default::default() };
        let so = run_static_optimization(model, &sim.tree, &sim.paths, &states, &settings).unwrap();
        let s = spec(vec![], range.0, range.1, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None);
        let h = run_hybrid(&hm, Some(&prepared), &s, &Device::default(), &sim.zero_controls(), None).unwrap();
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
    let (hm, prepared) = arm26();
    let sim = hm.simulator.as_ref().unwrap();
    let controls = sim.zero_controls();
    let mut data = sim.data();
    let mut y0 = sim.default_state();
    sim.equilibrate_muscles(&mut data, 0.0, &mut y0).unwrap();
    let free: Vec<usize> = (0..sim.nq()).collect();
    let (t0, t1) = (0.0, 0.5);
    // sinew forward's run: one step_to to the final time.
    let fwd = simulate(
        sim,
        &controls,
        &y0,
        &ForwardSpec { t_initial_s: t0, t_final_s: t1, integrator: IntegratorOptions { accuracy: 1e-9, ..Default::default() }, equilibrate: false },
    )
    .unwrap();
    let s = spec(free.clone(), t0, t1, OdeMethod::Merson { accuracy: 1e-9, max_step_s: None }, Some(t1 - t0));
    let h = run_hybrid(&hm, Some(&prepared), &s, &Device::default(), &controls, Some(&y0)).unwrap();
    let last = fwd.states.last().unwrap();
    let nq = sim.nq();
    let yh: Vec<f64> = h.q.last().unwrap().iter().chain(h.u.last().unwrap()).copied().collect();
    let worst = yh.iter().zip(&last[..2 * nq]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("arm26 free, zero controls, to {t1} s: {} steps (forward {}), max |dy| at the end = {worst:.2e}", h.steps, fwd.stats.steps_taken);
    assert!(worst <= 1e-9, "{worst}");
    // Report times every 10 ms: the simulator's integrator stepped to the same times.
    let s = spec(free, t0, t1, OdeMethod::Merson { accuracy: 1e-9, max_step_s: None }, Some(0.01));
    let h = run_hybrid(&hm, Some(&prepared), &s, &Device::default(), &controls, Some(&y0)).unwrap();
    let mut integ = RungeKuttaMerson::new(sim, IntegratorOptions { accuracy: 1e-9, ..Default::default() }).unwrap();
    let (mut t, mut y) = (t0, y0.clone());
    let mut worst = 0.0f64;
    for (k, &tr) in h.time_s.iter().enumerate() {
        integ.step_to(sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}).unwrap();
        for i in 0..nq {
            worst = worst.max((h.q[k][i] - y[i]).abs()).max((h.u[k][i] - y[nq + i]).abs());
        }
    }
    println!("arm26 free, {} report times: max |dy| = {worst:.2e}", h.time_s.len());
    assert_eq!(h.time_s.len(), 51);
    assert!(worst <= 1e-9, "{worst}");
}

/// The gait10dof18musc SO setup of `sinew-analyses/tests/data/gait_so/g10_setup.xml` (GRF,
/// residual and reserve actuators from its force-set file, 6 Hz filter, its time range and
/// step interval): every coordinate prescribed equals static optimization to 1e-9.
#[test]
fn all_prescribed_equals_static_optimization_on_gait_with_grf() {
    use sinew_analyses::analyze_tool::{analyze_external_loads, analyze_model, so_settings};
    use sinew_analyses::setup::{AnalysisSetup, AnalyzeInput, ToolSetup};
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/gait_so/g10_setup.xml");
    let ToolSetup::Analyze(s) = ToolSetup::read(&p).unwrap() else { panic!("not an AnalyzeTool setup") };
    let model = analyze_model(&s, &Default::default()).unwrap();
    let external = analyze_external_loads(&s, &model).unwrap().map(std::sync::Arc::new);
    let an = s.analyses.iter().find(|a| matches!(a, AnalysisSetup::StaticOptimization { .. })).unwrap();
    let settings = so_settings(&s, an, external).unwrap();
    let AnalyzeInput::Coordinates { path, lowpass_hz } = &s.input else { panic!("g10 reads a coordinates file") };
    let table = sinew_model::io::table::Table::read(path).unwrap();
    let mapped = map_table_with(&model, &table, path, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, *lowpass_hz, MissingCoordinate::Zero, path).unwrap();
    let states = prepared.states(&model);
    let hm = HybridModel::new(model);
    let so = run_static_optimization(&hm.model, &hm.tree, &hm.paths, &states, &settings).unwrap();
    let (t0, t1) = settings.time_range.unwrap();
    let hs = HybridSpec { so: settings.clone(), ..spec(vec![], t0, t1, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None) };
    let h = run_hybrid(&hm, Some(&prepared), &hs, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    assert_eq!(h.time_s, so.time);
    assert_eq!(h.actuator_names, so.names);
    let worst = h.activation.iter().zip(&so.activation).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
    assert_eq!(h.status, so.status);
    println!(
        "g10 (GRF, reserves): {} frames x {} actuators, hybrid (all prescribed) vs static optimization: max |da| = {worst:.2e}",
        h.time_s.len(),
        h.actuator_names.len()
    );
    assert!(worst <= 1e-9, "{worst}");
}

/// Seed 003's objective `sum (f/fmax)^2 + w C^T C` on arm26: the residual generalized forces
/// C fall as 1/w (tenfold per tenfold w, within 20 %) and the activations converge
/// (successive changes shrink tenfold), so at large w the prescribed motion is met by the
/// muscles alone.
#[test]
fn residual_objective_converges_as_the_weight_grows() {
    let (hm, prepared) = arm26();
    let mut peaks = Vec::new();
    let mut acts: Vec<Vec<Vec<f64>>> = Vec::new();
    for w in [1e2, 1e3, 1e4] {
        let s = HybridSpec {
            recruitment: Recruitment::ForceRatioWithResidual { weight: w },
            ..spec(vec![], 0.25, 0.75, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None)
        };
        let h = run_hybrid(&hm, Some(&prepared), &s, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
        assert!(h.status.iter().all(|s| *s == FrameStatus::Solved));
        assert_eq!(h.residual_coords.len(), 2);
        let peak = h.residual.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        println!("arm26, w = {w:e}: peak residual {peak:.3e} N m");
        peaks.push(peak);
        acts.push(h.activation);
    }
    for k in 0..2 {
        let ratio = peaks[k] / peaks[k + 1];
        assert!((8.0..12.0).contains(&ratio), "residual ratio {ratio}");
    }
    let diff = |a: &Vec<Vec<f64>>, b: &Vec<Vec<f64>>| a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let (d1, d2) = (diff(&acts[0], &acts[1]), diff(&acts[1], &acts[2]));
    println!("activation changes: {d1:.3e} (1e2 -> 1e3), {d2:.3e} (1e3 -> 1e4)");
    assert!(d2 < 0.2 * d1, "{d1} {d2}");
}

/// Bad settings are typed errors naming what is wrong: reversed times, an unknown free
/// coordinate index, a zero fixed step, prescribed coordinates without a motion, and every
/// coordinate free on a model the forward simulator refuses (gait10's residual PointActuators).
#[test]
fn bad_hybrid_settings_are_errors() {
    let (hm, prepared) = arm26();
    let ok = OdeMethod::Merson { accuracy: 1e-6, max_step_s: None };
    let z = sinew_simulation::Controls::zero(0);
    let err = |s: HybridSpec, motion: Option<&PreparedMotion>| run_hybrid(&hm, motion, &s, &Device::default(), &z, None).unwrap_err().to_string();
    assert!(err(spec(vec![], 0.5, 0.2, ok, None), Some(&prepared)).contains("finite and increasing"));
    assert!(err(spec(vec![99], 0.0, 0.2, ok, None), Some(&prepared)).contains("no such coordinate"));
    assert!(err(spec(vec![0], 0.0, 0.2, OdeMethod::FixedRk4 { step_s: 0.0 }, None), Some(&prepared)).contains("fixed step must be positive"));
    assert!(err(spec(vec![0], 0.0, 0.2, ok, Some(0.01)), None).contains("need a motion"));
    assert!(err(spec(vec![], 0.0, 0.2, ok, Some(-1.0)), Some(&prepared)).contains("report interval"));
    // The gait SO model's residual PointActuators are now integrated by the forward simulator:
    // every coordinate free runs (it was refused before PointActuator joined the forward forces).
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/gait_so/g10_setup.xml");
    let sinew_analyses::setup::ToolSetup::Analyze(s) = sinew_analyses::setup::ToolSetup::read(&p).unwrap() else { panic!() };
    let model = sinew_analyses::analyze_tool::analyze_model(&s, &Default::default()).unwrap();
    let n = model.nq();
    let g = HybridModel::new(model);
    let r = run_hybrid(&g, None, &spec((0..n).collect(), 0.0, 0.1, ok, Some(0.05)), &Device::default(), &z, None).unwrap();
    assert_eq!(r.time_s.len(), 3);
    assert!(r.q.iter().flatten().chain(r.u.iter().flatten()).all(|v| v.is_finite()));
}

/// Issue 14: an assistance controller uses the human torque of the same evaluation, not of the
/// previous report time. arm26 with every coordinate prescribed and `tau_a = 0.3 tau_human` on
/// the elbow itself: at every report time the controller's torque equals 0.3 x the recruited
/// muscles' elbow torque (their forces times moment arms, recomputed here from the paths) to
/// 1e-9 of its peak, and the muscles then carry `tau_required / 1.3`. With a torque limit of half
/// the peak the saturated times hold the limit exactly and the others still equal 0.3 tau_human.
#[test]
fn assistance_uses_the_human_torque_of_the_same_evaluation() {
    use sinew_analyses::so::ActuatorKind;
    use sinew_simulation::hybrid::controller::{ControlLaw, Controller};
    let (hm, prepared) = arm26();
    let (model, tree) = (&hm.model, &hm.tree);
    let elbow = model.coord_id("r_elbow_flex").unwrap().idx();
    let run = |max_torque_nm: f64| {
        let device = Device {
            straps: vec![],
            controllers: vec![Controller {
                name: "elbow_assist".into(),
                actuated_coord: elbow,
                law: ControlLaw::Assistance { coord: elbow, fraction: 0.3 },
                max_torque_nm,
            }],
        };
        let s = spec(vec![], 0.0, 1.0, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None);
        run_hybrid(&hm, Some(&prepared), &s, &device, &hm.simulator.as_ref().unwrap().zero_controls(), None).unwrap()
    };
    let acts = sinew_simulation::hybrid::recruited_actuators(model, &hm.paths, &SoSettings::default(), &[]).unwrap();
    // The muscles' elbow torque at each report time from the run's forces and the paths' moment arms.
    let human_torque = |h: &sinew_simulation::hybrid::HybridResult| -> Vec<f64> {
        let mut kin = sinew_kinematics::KinematicsData::new(tree);
        let mut pdata: Vec<_> = hm.paths.paths.iter().map(|p| sinew_kinematics::path::PathData::new(p, tree.nu)).collect();
        h.q.iter()
            .zip(&h.actuator_force_n)
            .map(|(q, f)| {
                kin.update_positions(tree, q);
                let mut tau = 0.0;
                for (a, fj) in acts.iter().zip(f) {
                    if let ActuatorKind::Muscle { path, .. } = a.kind {
                        let d = &mut pdata[path];
                        d.compute_geometry(model, &hm.paths.paths[path], &kin, q);
                        d.compute_forces(model, tree, &hm.paths.paths[path], &kin, q);
                        tau += fj * d.unit_generalized_force[elbow];
                    }
                }
                tau
            })
            .collect()
    };
    let free_run = run(f64::INFINITY);
    assert!(free_run.status.iter().all(|s| *s == FrameStatus::Solved));
    let tau_h = human_torque(&free_run);
    let peak = free_run.controller_torque_nm.iter().map(|t| t[0].abs()).fold(0.0, f64::max);
    let worst = free_run.controller_torque_nm.iter().zip(&tau_h).map(|(t, h)| (t[0] - 0.3 * h).abs()).fold(0.0, f64::max);
    println!("arm26, 30 % elbow assistance, {} report times: max |tau_a - 0.3 tau_human| = {worst:.2e} N m of peak {peak:.3} N m", tau_h.len());
    assert!(peak > 0.1, "the assistance must act: peak {peak}");
    assert!(worst <= 1e-9 * peak, "{worst}");
    // Without the device the muscles carry the whole required torque; with it, 1/1.3 of it.
    let s = spec(vec![], 0.0, 1.0, OdeMethod::Merson { accuracy: 1e-6, max_step_s: None }, None);
    let plain = run_hybrid(&hm, Some(&prepared), &s, &Device::default(), &hm.simulator.as_ref().unwrap().zero_controls(), None).unwrap();
    let tau_req = human_torque(&plain);
    let share = tau_req.iter().zip(&tau_h).map(|(r, h)| (h - r / 1.3).abs()).fold(0.0, f64::max);
    let req_peak = tau_req.iter().map(|v| v.abs()).fold(0.0, f64::max);
    println!("  muscles' elbow torque vs tau_required / 1.3: max difference {share:.2e} N m of peak {req_peak:.3} N m");
    assert!(share <= 1e-9 * req_peak, "{share}");
    // Limited to half the peak: saturated times hold the limit, the others are 0.3 tau_human.
    let limit = 0.5 * peak;
    let lim = run(limit);
    assert!(lim.status.iter().all(|s| *s == FrameStatus::Solved));
    let tau_h = human_torque(&lim);
    let (mut saturated, mut worst) = (0, 0.0f64);
    for (t, h) in lim.controller_torque_nm.iter().zip(&tau_h) {
        if (t[0].abs() - limit).abs() <= 1e-12 * limit {
            saturated += 1;
            assert!((0.3 * h).abs() >= limit * (1.0 - 1e-9), "held at the limit although 0.3 tau_human = {}", 0.3 * h);
        } else {
            assert!(t[0].abs() < limit);
            worst = worst.max((t[0] - 0.3 * h).abs());
        }
    }
    println!("  limit {limit:.3} N m: {saturated} of {} times saturated, max |tau_a - 0.3 tau_human| elsewhere {worst:.2e}", tau_h.len());
    assert!(saturated > 0 && saturated < tau_h.len());
    assert!(worst <= 1e-9 * peak, "{worst}");
}
