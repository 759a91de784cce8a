//! Static optimization and joint reactions on gait trials with ground reactions and residual /
//! reserve actuators (PointActuator, TorqueActuator, CoordinateActuator from `force_set_files`)
//! against OpenSim 4.6, rerun by `scripts/make_gait_so_reference.py` (outputs and the setups it ran
//! in `tests/data/gait_so/`; the setups point into `testdata/opensim-models`). sinew runs each
//! setup through the same functions `sinew run-tool` uses (`sinew_analyses::analyze_tool`).
//!
//! Per frame, OpenSim's log says whether IPOPT solved it (`<case>_opensim_frames.sto`); see
//! [`check_against`] for what is compared where.
//!
//! Cases: `g10` (gait10dof18musc, 18 muscles, GRF, gait10dof_Reserve_Actuators.xml, 6 Hz,
//! 0.6-1.4 s) and `g2354` (gait2354, 54 muscles, GRF, gait2354_CMC_Actuators.xml, 6 Hz,
//! 0.8-1.18 s), both with OpenSim at optimizer_convergence_criterion 1e-10 (where IPOPT fails
//! every frame) and at its default 1e-4 (`_tol4`; `g10_nophys` with `use_muscle_physiology =
//! false`); `jrl`
//! (Estimating_Joint_Reaction_Loads: 92 muscles, GRF, weak pelvis residuals, 1 kHz, step_interval
//! 10, 0.5-0.8 s) with OpenSim at its default 1e-4, since at 1e-10 OpenSim fails every frame.

use sinew_analyses::analyze_tool::{analyze_external_loads, analyze_model, analyze_states, so_settings};
use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::setup::{AnalysisSetup, AnalyzeSetup, ToolSetup};
use sinew_analyses::so::solver::Solver;
use sinew_analyses::so::{recorded_rows, run_static_optimization, solve_frame, FrameStatus, SoResult};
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

/// OpenSim's per-frame log of a run (`<case>_opensim_frames.sto`): whether IPOPT failed there.
fn opensim_failed(case: &str, times: &[f64]) -> Vec<bool> {
    let t = Table::read(&data().join(format!("{case}_opensim_frames.sto"))).unwrap();
    assert_eq!(t.time.len(), times.len(), "{case}: logged frames");
    let col = t.column("failed").unwrap();
    t.time
        .iter()
        .zip(times)
        .zip(col)
        .map(|((a, b), f)| {
            assert!((a - b).abs() < 1e-7, "{case}: logged frame {a} vs {b}");
            *f != 0.0
        })
        .collect()
}

/// Largest |A x - b| (rad/s^2 or m/s^2) of frame `f`'s problem.
fn residual(r: &Run, f: usize, x: &[f64]) -> f64 {
    let m = r.res.free_coords.len();
    let (a, b) = &r.res.problems[f];
    (0..m).map(|i| (x.iter().enumerate().map(|(j, xj)| a[j * m + i] * xj).sum::<f64>() - b[i]).abs()).fold(0.0, f64::max)
}

/// sinew's optimum of frame `f` with the targets replaced by the accelerations OpenSim's
/// controls `xo` achieve (`b' = A xo`): OpenSim's point is feasible there, so an exact solver's
/// objective cannot exceed OpenSim's.
fn optimum_at_opensim_accelerations(r: &Run, f: usize, xo: &[f64]) -> f64 {
    let m = r.res.free_coords.len();
    let n = xo.len();
    let (a, _) = &r.res.problems[f];
    let b2: Vec<f64> = (0..m).map(|i| (0..n).map(|j| a[j * m + i] * xo[j]).sum()).collect();
    let lower: Vec<f64> = r.res.bounds.iter().map(|b| b[0]).collect();
    let upper: Vec<f64> = r.res.bounds.iter().map(|b| b[1]).collect();
    let mut solver = Solver::new(n, m);
    let mut x = vec![0.0; n];
    let st = solve_frame(&mut solver, a, &b2, m, &lower, &upper, 2.0, &r.res.free_coords, &r.model, true, &mut x);
    assert_eq!(st, FrameStatus::Solved, "frame {f}: re-solve at OpenSim's accelerations");
    x.iter().map(|v| v * v).sum()
}

/// Compares sinew with one OpenSim run of `case`. On frames OpenSim solved: objective within
/// OpenSim's + 1e-6 and, if `activation_tol` is given, activations within it. On frames where
/// IPOPT failed (OpenSim writes its last iterate, which misses the targets by up to ~1e-3):
/// sinew's optimum at the accelerations OpenSim's iterate achieves is within its objective + 1e-6.
/// Everywhere sinew's own constraint residual stays below 1e-6. Returns the largest activation
/// difference on solved frames.
fn check_against(case: &str, activation_tol: Option<f64>) -> f64 {
    let r = run_so(case);
    assert_eq!(
        r.res.failed_frames(),
        0,
        "{case}: frames sinew did not solve: {:?}",
        r.res.status.iter().zip(&r.res.time).filter(|(s, _)| **s != FrameStatus::Solved).collect::<Vec<_>>()
    );
    let failed = opensim_failed(case, &r.res.time);
    let (mut obj_ok, mut obj_failed, mut act, mut res_s, mut res_o) = (f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64, 0.0f64);
    for (f, &opensim_failed_here) in failed.iter().enumerate() {
        let (xs, xo) = (&r.res.activation[f], &r.opensim[f]);
        let (js, jo) = (r.res.objective[f], xo.iter().map(|v| v * v).sum::<f64>());
        let (rs, ro) = (residual(&r, f, xs), residual(&r, f, xo));
        let da = xs.iter().zip(xo).map(|(s, o)| (s - o).abs()).fold(0.0, f64::max);
        res_s = res_s.max(rs);
        res_o = res_o.max(ro);
        let t = r.res.time[f];
        if opensim_failed_here {
            let jb = optimum_at_opensim_accelerations(&r, f, xo);
            println!("{case} t={t:.4} (OpenSim failed): J sinew {js:.9} OpenSim {jo:.9} ({:+.2e}); sinew at OpenSim's accelerations {:+.2e}; |Ax-b| sinew {rs:.1e} OpenSim {ro:.1e}; max |da| {da:.1e}", js - jo, jb - jo);
            obj_failed = obj_failed.max(jb - jo);
            assert!(jb <= jo + 1e-6, "{case} t={t}: sinew's optimum at OpenSim's accelerations {jb} exceeds OpenSim's objective {jo}");
        } else {
            println!("{case} t={t:.4}: J sinew {js:.9} OpenSim {jo:.9} ({:+.2e}); |Ax-b| sinew {rs:.1e} OpenSim {ro:.1e}; max |da| {da:.1e}", js - jo);
            obj_ok = obj_ok.max(js - jo);
            act = act.max(da);
            assert!(js <= jo + 1e-6, "{case} t={t}: objective {js} exceeds OpenSim's {jo} + 1e-6");
            if let Some(tol) = activation_tol {
                assert!(da <= tol, "{case} t={t}: activation difference {da} (tolerance {tol})");
            }
        }
        assert!(rs < 1e-6, "{case} t={t}: sinew's constraint residual {rs}");
    }
    let nf = failed.iter().filter(|f| **f).count();
    println!(
        "{case}: {} frames x {} actuators, OpenSim failed on {nf}: max (J sinew - J OpenSim) on solved frames {obj_ok:.2e}, on failed frames (at OpenSim's accelerations) {obj_failed:.2e}; max activation difference on solved frames {act:.2e}; max |Ax-b| sinew {res_s:.1e}, OpenSim {res_o:.1e}",
        r.res.time.len(),
        r.res.names.len()
    );
    act
}

/// OpenSim's activations at its default criterion 1e-4 stop a few 1e-3 short of the optimum
/// (primer part 1 §4.3; measured here up to 3.9e-3 on g10, 5.9e-3 on g2354, 6.4e-3 on the
/// tutorial, with sinew's objective lower on every frame). OpenSim cannot be run tighter on these
/// models: at 1e-6, 1e-8 and 1e-10 IPOPT fails ("Restoration failed") on every frame of g10 and
/// g2354 (and on the tutorial at 1e-10) and writes its last iterates instead.
const ACTIVATION_TOL_AT_1E4: f64 = 1e-2;

/// gait10dof18musc at OpenSim's criterion 1e-10 (IPOPT fails on every frame) and 1e-4.
#[test]
fn gait10dof18musc_with_grf_and_reserves_matches_opensim() {
    check_against("g10", None);
    check_against("g10_tol4", Some(ACTIVATION_TOL_AT_1E4));
}

/// gait10dof18musc with `use_muscle_physiology = false` (OpenSim 1e-4): muscles are ideal force
/// generators, force = activation * max isometric force, in both engines.
#[test]
fn gait10dof18musc_without_muscle_physiology_matches_opensim() {
    check_against("g10_nophys", Some(ACTIVATION_TOL_AT_1E4));
    let r = run_so("g10_nophys");
    let forces = Table::read(&data().join("g10_nophys_StaticOptimization_force.sto")).unwrap();
    let mut worst = 0.0f64;
    for (k, name) in r.res.names.iter().enumerate() {
        let col = forces.column(name).unwrap_or_else(|| panic!("OpenSim force file has no {name}"));
        for f in 0..r.res.time.len() {
            // Force per unit activation, sinew against OpenSim.
            let (ps, po) = (r.res.force[f][k] / r.res.activation[f][k], col[f] / r.opensim[f][k]);
            if r.opensim[f][k].abs() > 1e-3 {
                worst = worst.max((ps - po).abs() / po.abs());
            }
        }
    }
    println!("g10_nophys: force per activation (max isometric force for muscles, optimal force otherwise) within {worst:.1e} relative of OpenSim's");
    assert!(worst < 1e-6, "{worst}");
}

/// gait2354 at OpenSim's criterion 1e-10 (IPOPT fails on every frame) and 1e-4.
#[test]
fn gait2354_with_grf_and_cmc_actuators_matches_opensim() {
    check_against("g2354", None);
    check_against("g2354_tol4", Some(ACTIVATION_TOL_AT_1E4));
}

/// The 92-muscle tutorial at OpenSim's 1e-4 (where OpenSim converges on every frame; at 1e-10
/// it fails them all, after ~460 s).
#[test]
fn gait2392_joint_reaction_tutorial_matches_opensim() {
    check_against("jrl", Some(ACTIVATION_TOL_AT_1E4));
}

/// JointReaction on OpenSim's SO force file of each case, against OpenSim's JointReaction.
#[test]
fn joint_reactions_on_opensim_so_forces_match_opensim() {
    for case in ["g10", "g2354", "jrl"] {
        let s = setup(&format!("{case}_jr"));
        let model = analyze_model(&s, &LoadOptions::default()).unwrap();
        let states = analyze_states(&model, &s).unwrap();
        let external = analyze_external_loads(&s, &model).unwrap();
        let Some(AnalysisSetup::JointReaction { forces_file, joint_names, apply_on_bodies, express_in_frame, step_interval, .. }) = s.analyses.first() else {
            panic!("{case}_jr: no JointReaction")
        };
        let forces = ActuatorForces::read(&model, forces_file.as_ref().unwrap()).unwrap();
        assert!(forces.first_missing.is_none(), "{case}: forces file misses {:?}", forces.first_missing);
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        let requests = reaction_requests(&model, joint_names, apply_on_bodies, express_in_frame).unwrap();
        let rows = recorded_rows(&states.time, Some(s.time_range_s), *step_interval);
        let res = run_joint_reaction(
            &model,
            &tree,
            &paths,
            &states,
            rows.into_iter(),
            &requests,
            JointReactionInputs { actuator_forces: Some(&forces), external_loads: external.as_ref() },
        );
        let reference = Table::read(&data().join(format!("{case}_jr_JointReaction_ReactionLoads.sto"))).unwrap();
        assert_eq!(res.labels, reference.labels, "{case}: reaction columns (JointSet order)");
        assert_eq!(res.time.len(), reference.time.len(), "{case}: frames");
        let mut worst = [(0.0f64, String::new()), (0.0, String::new()), (0.0, String::new())];
        for (f, t) in reference.time.iter().enumerate() {
            assert!((res.time[f] - t).abs() < 1e-7);
            for (k, col) in reference.columns.iter().enumerate() {
                let e = (res.rows[f][k] - col[f]).abs();
                let kind = (k % 9) / 3;
                if e > worst[kind].0 || e.is_nan() {
                    worst[kind] = (e, format!("{} at t={t}: sinew {} OpenSim {}", res.labels[k], res.rows[f][k], col[f]));
                }
            }
        }
        println!(
            "{case} JR: {} frames x {} joints: max force error {:.3e} N ({}), moment {:.3e} N m ({}), point {:.3e} m",
            res.time.len(),
            requests.len(),
            worst[0].0,
            worst[0].1,
            worst[1].0,
            worst[1].1,
            worst[2].0
        );
        // Required within 1 N; measured at the reference's print precision (12 decimals).
        assert!(worst[0].0 < 1e-9, "{case}: force (required 1 N): {}", worst[0].1);
        assert!(worst[1].0 < 1e-9, "{case}: moment: {}", worst[1].1);
        assert!(worst[2].0 < 1e-9, "{case}: point: {}", worst[2].1);
    }
}

/// An opensim-models setup as shipped, parsed from its own folder (so every relative path
/// resolves as OpenSim resolves it) with the one edit the shipped files need before any tool can
/// run them: `model_file` names a model the folder does not contain (OpenSim 4.6 stops with
/// "Cannot open file"), so it is pointed at `model`. The GUI's `<defaults>` block is kept; the
/// check that its templates change nothing in the model and the force-set files must pass.
fn shipped_setup(folder: &str, file: &str, model: &str) -> AnalyzeSetup {
    let dir = sinew_model::reference::opensim_models().join(folder);
    let path = dir.join(file);
    let mut text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (a, b) = (text.find("<model_file>").unwrap(), text.find("</model_file>").unwrap());
    text.replace_range(a..b + "</model_file>".len(), &format!("<model_file>{model}</model_file>"));
    match ToolSetup::parse(&text, &path).unwrap_or_else(|e| panic!("{e}")) {
        ToolSetup::Analyze(s) => {
            assert!(s.defaults.line > 0, "{file}: the shipped setup has a <defaults> block");
            for f in std::iter::once(&s.model_file).chain(&s.force_set_files) {
                s.defaults.check_file(f).unwrap_or_else(|e| panic!("{e}"));
            }
            s
        }
        _ => panic!("not an AnalyzeTool setup"),
    }
}

fn run_setup(s: &AnalyzeSetup) -> (Model, SoResult) {
    let model = analyze_model(s, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let states = analyze_states(&model, s).unwrap_or_else(|e| panic!("{e}"));
    let external = analyze_external_loads(s, &model).unwrap_or_else(|e| panic!("{e}")).map(Arc::new);
    let settings = so_settings(s, &s.analyses[0], external).expect("StaticOptimization first");
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let res = run_static_optimization(&model, &tree, &paths, &states, &settings).unwrap();
    (model, res)
}

/// The tutorial's SO setup over its whole range (0.5-1.999 s, step_interval 10): every frame
/// solves, and the frames the shortened reference setup (`jrl`) holds are the same frames with
/// the same solution.
#[test]
fn joint_reaction_tutorial_setup_runs_whole() {
    let s = shipped_setup("Tutorials/Estimating_Joint_Reaction_Loads", "setup_static_optimization.xml", "subject01_simbody_adjusted_StaticOp.osim");
    assert_eq!(s.force_set_files.len(), 1);
    let clock = std::time::Instant::now();
    let (_, res) = run_setup(&s);
    let dt = clock.elapsed().as_secs_f64();
    let short = run_so("jrl");
    println!(
        "tutorial SO: {} frames x {} actuators in {dt:.2} s ({:.2} ms/frame, whole run incl. loading), {} failed",
        res.time.len(),
        res.names.len(),
        1e3 * dt / res.time.len() as f64,
        res.failed_frames()
    );
    assert_eq!(res.failed_frames(), 0);
    // Rows 500, 510, ..., 1990 of the 1 kHz states, then the last row (1.999 s).
    assert_eq!(res.time.len(), 151);
    assert!((res.time[1] - 0.51).abs() < 1e-9 && (res.time[150] - 1.999).abs() < 1e-9, "{:?}", &res.time[..3]);
    let mut worst = 0.0f64;
    for (f, t) in short.res.time.iter().enumerate() {
        let g = res.time.iter().position(|x| (x - t).abs() < 1e-9).unwrap_or_else(|| panic!("frame {t} missing from the whole run"));
        for (a, b) in res.activation[g].iter().zip(&short.res.activation[f]) {
            worst = worst.max((a - b).abs());
        }
    }
    println!("tutorial SO: the {} frames of the shortened setup agree to {worst:.1e}", short.res.time.len());
    assert!(worst < 1e-9);
}

/// Pipelines/Gait2392_Simbody's SO setup (on its OutputReference model, which the setup names).
/// Its `foot_floor_loads.xml` holds OpenSim 2.x `PrescribedForce` objects, which OpenSim 4.6
/// refuses ("Attempting to append invalid object of type PrescribedForce") and so does sinew,
/// naming the file and line. With the folder's ExternalForce file of the same trial
/// (`subject01_walk1_grf.xml`) sinew runs every frame and reports each frame it cannot solve
/// with the acceleration it misses per coordinate.
#[test]
fn gait2392_pipeline_setup_runs_and_reports_infeasible_frames() {
    let mut s = shipped_setup("Pipelines/Gait2392_Simbody", "setup_static_optimization.xml", "OutputReference/subject01_simbody_adjusted.osim");
    let model = analyze_model(&s, &LoadOptions::default()).unwrap();
    let e = analyze_external_loads(&s, &model).unwrap_err().to_string();
    println!("gait2392 pipeline, shipped loads: {e}");
    assert!(e.contains("foot_floor_loads.xml:256:") && e.contains("PrescribedForce"), "{e}");
    s.external_loads_file = Some(sinew_model::reference::opensim_models().join("Pipelines/Gait2392_Simbody/subject01_walk1_grf.xml"));
    let (_, res) = run_setup(&s);
    let mut infeasible = 0;
    for (t, st) in res.time.iter().zip(&res.status) {
        match st {
            FrameStatus::Solved => {}
            FrameStatus::Infeasible(miss) => {
                infeasible += 1;
                let worst = miss.iter().fold(("", 0.0f64), |w, (c, v)| if v.abs() > w.1.abs() { (c.as_str(), *v) } else { w });
                println!("gait2392 pipeline t={t:.3}: infeasible, largest missed acceleration {} {:.3e}", worst.0, worst.1);
                assert_eq!(miss.len(), res.free_coords.len());
                assert!(worst.1.abs() > 0.0 && worst.1.is_finite());
            }
            other => panic!("gait2392 pipeline t={t}: {other:?}"),
        }
    }
    println!("gait2392 pipeline SO: {} frames x {} actuators, {infeasible} infeasible", res.time.len(), res.names.len());
    assert!(!res.time.is_empty());
}
