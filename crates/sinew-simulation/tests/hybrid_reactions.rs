//! Joint reactions of the hybrid loop (`sinew_simulation::hybrid::reactions`): with every
//! coordinate prescribed they equal sinew's JointReaction analysis (`run_joint_reaction`, what
//! `sinew joint-reaction --forces` runs) on the static-optimization forces of the same input,
//! to 1e-9 relative (per reaction: |difference| / (1 + the reaction's peak force or moment
//! magnitude over the run)). Points are compared to 1e-12 m.
//!
//! Inputs: opensim-models' arm26 with the IK motion of `opensim_reference()/arm26`, and the
//! gait10dof18musc SO setup of `sinew-analyses/tests/data/gait_so/g10_setup.xml` (GRF,
//! residual and reserve actuators). No generated reference: both sides are sinew's own, each
//! already checked against OpenSim 4.6 by its conformance test (SO and JointReaction).

use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs, JointReactionResult};
use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{recorded_rows, run_static_optimization, SoResult, SoSettings};
use sinew_model::io::table::Table;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::reactions::{hybrid_joint_reactions, peak_reaction_force_n};
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};

fn so_forces_table(so: &SoResult) -> Table {
    Table {
        name: "so_force".into(),
        header: vec![],
        in_degrees: false,
        labels: so.names.clone(),
        time: so.time.clone(),
        columns: (0..so.names.len()).map(|j| so.force.iter().map(|r| r[j]).collect()).collect(),
    }
}

/// Largest relative difference over all reactions (forces and moments scaled by the
/// reaction's peak magnitude + 1), and the largest point difference, m.
fn compare(h: &JointReactionResult, r: &JointReactionResult) -> (f64, f64) {
    assert_eq!(h.labels, r.labels);
    assert_eq!(h.time, r.time);
    let n = h.labels.len() / 9;
    let (mut rel, mut pt) = (0.0f64, 0.0f64);
    for k in 0..n {
        for (lo, scale_of) in [(0usize, 0usize), (3, 3)] {
            let peak = r
                .rows
                .iter()
                .map(|row| (row[9 * k + scale_of].powi(2) + row[9 * k + scale_of + 1].powi(2) + row[9 * k + scale_of + 2].powi(2)).sqrt())
                .fold(0.0, f64::max);
            for (a, b) in h.rows.iter().zip(&r.rows) {
                for c in 9 * k + lo..9 * k + lo + 3 {
                    rel = rel.max((a[c] - b[c]).abs() / (1.0 + peak));
                }
            }
        }
        for (a, b) in h.rows.iter().zip(&r.rows) {
            for c in 9 * k + 6..9 * k + 9 {
                pt = pt.max((a[c] - b[c]).abs());
            }
        }
    }
    (rel, pt)
}

fn check(name: &str, hm: &HybridModel, prepared: &PreparedMotion, settings: &SoSettings, range: (f64, f64), on: &str, frames: &str) -> f64 {
    let model = &hm.model;
    let states = prepared.states(model);
    let so = run_static_optimization(model, &hm.tree, &hm.paths, &states, settings).unwrap();
    let spec = HybridSpec {
        free: vec![],
        so: settings.clone(),
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-6, max_step_s: None },
        t_initial_s: range.0,
        t_final_s: range.1,
        report_interval_s: None,
    };
    let h = run_hybrid(hm, Some(prepared), &spec, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    assert_eq!(h.time_s, so.time);
    let requests = reaction_requests(model, &["ALL".into()], &[on.into()], &[frames.into()]).unwrap();
    let hr = hybrid_joint_reactions(hm, &spec, &Device::default(), &h, &requests).unwrap();
    let table = so_forces_table(&so);
    let af = ActuatorForces::from_table(model, &table, std::path::Path::new("so_force.sto")).unwrap();
    let rows = recorded_rows(&states.time, settings.time_range, settings.step_interval.max(1));
    let jr = run_joint_reaction(
        model,
        &hm.tree,
        &hm.paths,
        &states,
        rows.into_iter(),
        &requests,
        JointReactionInputs { actuator_forces: Some(&af), external_loads: settings.external_loads.as_deref() },
    );
    let (rel, pt) = compare(&hr, &jr);
    let peaks = peak_reaction_force_n(&hr);
    let (kmax, pmax) = peaks.iter().enumerate().fold((0, 0.0), |m, (k, p)| if *p > m.1 { (k, *p) } else { m });
    println!(
        "{name} (on {on}, in {frames}): {} frames x {} joints, hybrid (all prescribed) vs joint-reaction on SO forces: max rel diff = {rel:.2e}, max point diff = {pt:.2e} m; largest peak |F| = {pmax:.3} N ({})",
        hr.time.len(),
        requests.len(),
        requests[kmax].label
    );
    assert!(rel <= 1e-9, "{name}: {rel}");
    assert!(pt <= 1e-12, "{name}: {pt}");
    assert!(pmax > 1.0, "{name}: reactions are not trivially zero");
    rel
}

#[test]
fn all_prescribed_reactions_equal_joint_reaction_on_so_arm26() {
    let dir = sinew_model::reference::opensim_reference().join("arm26");
    let model = sinew_model::io::osim::load_osim(&sinew_model::reference::opensim_models().join("Models/Arm26/arm26.osim")).unwrap();
    let mpath = dir.join("arm26_InverseKinematics.mot");
    let table = Table::read(&mpath).unwrap();
    let mapped = map_table_with(&model, &table, &mpath, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Zero, &mpath).unwrap();
    let hm = HybridModel::new(model);
    let range = (0.25, 0.75);
    let settings = SoSettings { time_range: Some(range), ..Default::default() };
    check("arm26", &hm, &prepared, &settings, range, "child", "ground");
    check("arm26", &hm, &prepared, &settings, range, "parent", "child");
}

#[test]
fn all_prescribed_reactions_equal_joint_reaction_on_so_gait_with_grf() {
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
    let table = Table::read(path).unwrap();
    let mapped = map_table_with(&model, &table, path, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, *lowpass_hz, MissingCoordinate::Zero, path).unwrap();
    let hm = HybridModel::new(model);
    let range = settings.time_range.unwrap();
    check("gait10dof18musc + GRF", &hm, &prepared, &settings, range, "child", "ground");
    check("gait10dof18musc + GRF", &hm, &prepared, &settings, range, "parent", "child");
}

/// A forward-mode run (every coordinate free) has no recruited forces: a typed error.
#[test]
fn reactions_of_a_forward_run_are_refused() {
    let model = sinew_model::io::osim::load_osim(&sinew_model::reference::opensim_models().join("Models/Arm26/arm26.osim")).unwrap();
    let hm = HybridModel::new(model);
    let sim = hm.simulator.as_ref().unwrap();
    let spec = HybridSpec {
        free: (0..sim.nq()).collect(),
        so: SoSettings::default(),
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::FixedRk4 { step_s: 1e-3 },
        t_initial_s: 0.0,
        t_final_s: 0.01,
        report_interval_s: Some(0.01),
    };
    let h = run_hybrid(&hm, None, &spec, &Device::default(), &sim.zero_controls(), None).unwrap();
    let requests = reaction_requests(&hm.model, &["ALL".into()], &[], &[]).unwrap();
    let e = hybrid_joint_reactions(&hm, &spec, &Device::default(), &h, &requests).unwrap_err().to_string();
    println!("forward run: {e}");
    assert!(e.contains("prescribed"), "{e}");
}
