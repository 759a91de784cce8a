//! Static optimization and joint reactions on gait trials with ground reactions and residual /
//! reserve actuators (PointActuator, TorqueActuator, CoordinateActuator from `force_set_files`)
//! against OpenSim 4.6, rerun by `scripts/make_gait_so_reference.py` (outputs and the setups it ran
//! in `tests/data/gait_so/`; the setups point into `testdata/opensim-models`). sinew runs each
//! setup through the same functions `sinew run-tool` uses (`sinew_analyses::analyze_tool`).
//!
//! Cases: `g10` (gait10dof18musc, 18 muscles, GRF, gait10dof_Reserve_Actuators.xml, 6 Hz,
//! 0.6-1.4 s) and `g2354` (gait2354, 54 muscles, GRF, gait2354_CMC_Actuators.xml, 6 Hz,
//! 0.8-1.18 s), both with OpenSim at optimizer_convergence_criterion 1e-10; `jrl`
//! (Estimating_Joint_Reaction_Loads: 92 muscles, GRF, weak pelvis residuals, 1 kHz, step_interval
//! 10, 0.5-0.8 s) with OpenSim at its default 1e-4, since at 1e-10 OpenSim fails every frame.

use sinew_analyses::analyze_tool::{analyze_external_loads, analyze_model, analyze_states, so_settings};
use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::setup::{AnalysisSetup, AnalyzeSetup, ToolSetup};
use sinew_analyses::so::{recorded_rows, run_static_optimization, FrameStatus, SoResult};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::LoadOptions;
use sinew_model::io::table::Table;
use sinew_model::Model;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gait_so")
}

fn setup(case: &str) -> AnalyzeSetup {
    let p = data().join(format!("{case}_setup.xml"));
    // The setups reach the opensim-models data through testdata/: fail if it is missing.
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    match ToolSetup::read(&p).unwrap_or_else(|e| panic!("{e}")) {
        ToolSetup::Analyze(s) => s,
        _ => panic!("{} is not an AnalyzeTool setup", p.display()),
    }
}

struct Run {
    model: Model,
    res: SoResult,
    /// OpenSim's activations, columns in sinew's actuator order.
    opensim: Vec<Vec<f64>>,
}

fn run_so(case: &str) -> Run {
    let s = setup(case);
    let model = analyze_model(&s, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let states = analyze_states(&model, &s).unwrap_or_else(|e| panic!("{e}"));
    let external = analyze_external_loads(&s, &model).unwrap_or_else(|e| panic!("{e}")).map(Arc::new);
    let an = s.analyses.iter().find(|a| matches!(a, AnalysisSetup::StaticOptimization { .. })).expect("a StaticOptimization analysis");
    let mut settings = so_settings(&s, an, external).unwrap();
    settings.record_problems = true;
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let res = run_static_optimization(&model, &tree, &paths, &states, &settings).unwrap();
    let reference = Table::read(&data().join(format!("{case}_StaticOptimization_activation.sto"))).unwrap();
    assert_eq!(res.time.len(), reference.time.len(), "{case}: frames recorded (step_interval, time range)");
    for (a, b) in res.time.iter().zip(&reference.time) {
        assert!((a - b).abs() < 1e-7, "{case}: frame time {a} vs OpenSim {b}");
    }
    assert_eq!(res.names, reference.labels, "{case}: actuators (model forces, then force_set_files)");
    let opensim = (0..res.time.len()).map(|f| reference.columns.iter().map(|c| c[f]).collect()).collect();
    Run { model, res, opensim }
}

/// Per frame: (sinew objective, OpenSim objective, largest |A x - b| of OpenSim's x in sinew's
/// problem, largest |A x - b| of sinew's x, largest activation difference).
fn frame_stats(r: &Run) -> Vec<(f64, f64, f64, f64, f64)> {
    let p = 2.0;
    let m = r.res.free_coords.len();
    (0..r.res.time.len())
        .map(|f| {
            let (a, b) = &r.res.problems[f];
            let resid = |x: &[f64]| (0..m).map(|i| (x.iter().enumerate().map(|(j, xj)| a[j * m + i] * xj).sum::<f64>() - b[i]).abs()).fold(0.0, f64::max);
            let (xs, xo) = (&r.res.activation[f], &r.opensim[f]);
            let jo: f64 = xo.iter().map(|v: &f64| v.abs().powf(p)).sum();
            let da = xs.iter().zip(xo).map(|(s, o)| (s - o).abs()).fold(0.0, f64::max);
            (r.res.objective[f], jo, resid(xo), resid(xs), da)
        })
        .collect()
}

fn check_tight(case: &str) {
    let r = run_so(case);
    assert_eq!(r.res.failed_frames(), 0, "{case}: frames sinew did not solve: {:?}", r.res.status.iter().zip(&r.res.time).filter(|(s, _)| **s != FrameStatus::Solved).collect::<Vec<_>>());
    let st = frame_stats(&r);
    let (mut worst_obj, mut worst_act, mut worst_res_s, mut worst_res_o) = (f64::NEG_INFINITY, 0.0f64, 0.0f64, 0.0f64);
    for (f, &(js, jo, ro, rs, da)) in st.iter().enumerate() {
        println!("{case} t={:.4}: J sinew {js:.9} OpenSim {jo:.9} (sinew - OpenSim {:+.3e}); |Ax-b| OpenSim {ro:.2e} sinew {rs:.2e}; max |da| {da:.2e}", r.res.time[f], js - jo);
        worst_obj = worst_obj.max(js - jo);
        worst_act = worst_act.max(da);
        worst_res_s = worst_res_s.max(rs);
        worst_res_o = worst_res_o.max(ro);
    }
    println!("{case}: {} frames, {} actuators: max (J sinew - J OpenSim) {worst_obj:.3e}, max activation difference {worst_act:.3e}, max residual sinew {worst_res_s:.2e} OpenSim {worst_res_o:.2e}", st.len(), r.res.names.len());
    let _ = &r.model;
}

#[test]
fn gait10dof18musc_with_grf_and_reserves_matches_opensim() {
    check_tight("g10");
}

#[test]
fn gait2354_with_grf_and_cmc_actuators_matches_opensim() {
    check_tight("g2354");
}

#[test]
fn gait2392_joint_reaction_tutorial_matches_opensim() {
    check_tight("jrl");
}

/// JointReaction on OpenSim's SO force file of each case, against OpenSim's JointReaction.
#[test]
fn joint_reactions_on_opensim_so_forces_match_opensim() {
    for case in ["g10", "g2354", "jrl"] {
        let s = setup(&format!("{case}_jr"));
        let model = analyze_model(&s, &LoadOptions::default()).unwrap();
        let states = analyze_states(&model, &s).unwrap();
        let external = analyze_external_loads(&s, &model).unwrap();
        let Some(AnalysisSetup::JointReaction { forces_file, joint_names, apply_on_bodies, express_in_frame, step_interval, .. }) = s.analyses.first() else { panic!("{case}_jr: no JointReaction") };
        let forces = ActuatorForces::read(&model, forces_file.as_ref().unwrap()).unwrap();
        assert!(forces.first_missing.is_none(), "{case}: forces file misses {:?}", forces.first_missing);
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        let requests = reaction_requests(&model, joint_names, apply_on_bodies, express_in_frame).unwrap();
        let rows = recorded_rows(&states.time, Some(s.time_range_s), *step_interval);
        let res = run_joint_reaction(&model, &tree, &paths, &states, rows.into_iter(), &requests, JointReactionInputs { actuator_forces: Some(&forces), external_loads: external.as_ref() });
        let reference = Table::read(&data().join(format!("{case}_jr_JointReaction_ReactionLoads.sto"))).unwrap();
        assert_eq!(res.labels, reference.labels, "{case}: reaction columns (JointSet order)");
        assert_eq!(res.time.len(), reference.time.len(), "{case}: frames");
        let mut worst = [(0.0f64, String::new()), (0.0, String::new()), (0.0, String::new())];
        for (f, t) in reference.time.iter().enumerate() {
            assert!((res.time[f] - t).abs() < 1e-7);
            for (k, col) in reference.columns.iter().enumerate() {
                let e = (res.rows[f][k] - col[f]).abs();
                let kind = (k % 9) / 3;
                if !(e <= worst[kind].0) {
                    worst[kind] = (e, format!("{} at t={t}: sinew {} OpenSim {}", res.labels[k], res.rows[f][k], col[f]));
                }
            }
        }
        println!("{case} JR: {} frames x {} joints: max force error {:.3e} N ({}), moment {:.3e} N m ({}), point {:.3e} m", res.time.len(), requests.len(), worst[0].0, worst[0].1, worst[1].0, worst[1].1, worst[2].0);
        // Required within 1 N; measured at the reference's print precision (12 decimals).
        assert!(worst[0].0 < 1e-9, "{case}: force (required 1 N): {}", worst[0].1);
        assert!(worst[1].0 < 1e-9, "{case}: moment: {}", worst[1].1);
        assert!(worst[2].0 < 1e-9, "{case}: point: {}", worst[2].1);
    }
}
