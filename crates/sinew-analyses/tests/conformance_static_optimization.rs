//! Static optimization against OpenSim 4.6 on arm26 (three muscle classes, three runs each)
//! and the thorax-locked thoracoscapular model, against the shipped references (IPOPT stopped at
//! tol 1e-4) and against the same setups rerun by OpenSim at tol 1e-10
//! (`tests/data/so_tight/`, made by `scripts/make_tight_so_reference.py`).

use sinew_analyses::motion::{map_table, MissingCoordinate, States};
use sinew_analyses::so::{run_static_optimization, FrameStatus, SoResult, SoSettings};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use std::path::Path;

fn states_of(model: &sinew_model::Model, file: &Path) -> States {
    let t = Table::read(file).unwrap();
    map_table(model, &t, file).unwrap().states(model, MissingCoordinate::Zero, file).unwrap()
}

struct Cmp {
    /// Max over compared frames of |A x_opensim - b| / max|b| (sinew's equality system with
    /// OpenSim's activations): small means both solved the same problem.
    opensim_residual: f64,
    /// Frames skipped because OpenSim's activations miss sinew's equalities by more than 1e-3
    /// relative (OpenSim's IPOPT accepts constraint violations up to 1e-4 absolute).
    off_constraint_frames: usize,
    /// Max activation difference over muscles strictly inside their bounds in sinew's optimum.
    act: f64,
    /// Max activation difference over muscles at a bound in sinew's optimum (IPOPT's barrier
    /// keeps OpenSim's value interior there).
    act_at_bound: f64,
    force: f64,
    objective_excess: f64,
    frames: usize,
    /// Per compared frame: time, J_sinew - J_opensim, max |da|.
    per_frame: Vec<(f64, f64, f64)>,
}

fn compare(res: &SoResult, act_ref: &Table, force_ref: &Table, skip_times: &[f64]) -> Cmp {
    let mut c = Cmp {
        opensim_residual: 0.0,
        off_constraint_frames: 0,
        act: 0.0,
        act_at_bound: 0.0,
        force: 0.0,
        objective_excess: f64::NEG_INFINITY,
        frames: 0,
        per_frame: Vec::new(),
    };
    for (ri, &t) in act_ref.time.iter().enumerate() {
        if skip_times.iter().any(|s| (s - t).abs() < 1e-9) {
            continue;
        }
        let f = res.time.iter().position(|x| (x - t).abs() < 1e-9).unwrap_or_else(|| panic!("no frame at t={t}"));
        assert_eq!(res.status[f], FrameStatus::Solved, "frame t={t}");
        let theirs: Vec<f64> = res.names.iter().map(|n| act_ref.column(n).unwrap()[ri]).collect();
        let (a, b) = &res.problems[f];
        let m = b.len();
        let bmax = b.iter().fold(0.0f64, |x, v| x.max(v.abs())).max(1e-12);
        let resid = (0..m).map(|r| (theirs.iter().enumerate().map(|(k, x)| a[k * m + r] * x).sum::<f64>() - b[r]).abs() / bmax).fold(0.0, f64::max);
        if resid > 1e-3 {
            c.off_constraint_frames += 1;
            continue;
        }
        c.opensim_residual = c.opensim_residual.max(resid);
        c.frames += 1;
        for (k, n) in res.names.iter().enumerate() {
            let d = (res.activation[f][k] - theirs[k]).abs();
            let df = (res.force[f][k] - force_ref.column(n).unwrap()[ri]).abs();
            if res.at_bound(f, k) {
                c.act_at_bound = c.act_at_bound.max(d);
            } else {
                c.act = c.act.max(d);
                c.force = c.force.max(df);
            }
        }
        c.objective_excess = c.objective_excess.max(res.objective[f] - theirs.iter().map(|x| x * x).sum::<f64>());
        let da = res.names.iter().enumerate().map(|(k, _)| (res.activation[f][k] - theirs[k]).abs()).fold(0.0, f64::max);
        c.per_frame.push((t, res.objective[f] - theirs.iter().map(|x| x * x).sum::<f64>(), da));
    }
    c
}

#[test]
fn arm26_all_variants_and_runs() {
    let r = sinew_model::reference::opensim_reference();
    let a = r.join("arm26");
    for (variant, rename, model_setup, model_bounds) in [
        ("deprecated", Some("Thelen2003Muscle_Deprecated"), "arm26.osim", "arm26_bounds.osim"),
        ("thelen2003", None, "models/arm26_Thelen2003Muscle_minact0p01.osim", "models/arm26_bounds_Thelen2003Muscle_minact0p01.osim"),
        ("millard", Some("Millard2012EquilibriumMuscle"), "arm26.osim", "arm26_bounds.osim"),
    ] {
        for (run, model_file, range, prefix) in
            [("setup", model_setup, (0.25, 0.75), "arm26"), ("full", model_setup, (0.0, 1.0), "arm26"), ("bounds", model_bounds, (0.4, 0.9), "arm26_bounds")]
        {
            let opts = LoadOptions { muscle_type: rename.map(String::from) };
            let model = load_osim_with(&a.join(model_file), &opts).unwrap();
            let dir = a.join(format!("results/so_{run}_{variant}"));
            let states = states_of(&model, &dir.join(format!("{prefix}_states_used.sto")));
            let tree = Tree::new(&model);
            let paths = PathSet::new(&model, &tree);
            let settings = SoSettings { time_range: Some(range), record_problems: true, ..Default::default() };
            let res = run_static_optimization(&model, &tree, &paths, &states, &settings).unwrap();
            let act = Table::read(&dir.join(format!("{prefix}_StaticOptimization_activation.sto"))).unwrap();
            let force = Table::read(&dir.join(format!("{prefix}_StaticOptimization_force.sto"))).unwrap();
            let c = compare(&res, &act, &force, &[]);
            println!(
                "arm26 {variant:<10} {run:<6}: {} frames ({} off-constraint), OpenSim's x in sinew's constraints: rel. residual {:.1e}; interior muscles max |da| {:.2e} max |dF| {:.3} N; bound-active max |da| {:.2e}; max (J_sinew - J_opensim) {:.2e}",
                c.frames, c.off_constraint_frames, c.opensim_residual, c.act, c.force, c.act_at_bound, c.objective_excess
            );
            assert!(c.frames >= 60 && c.off_constraint_frames == 0);
            // Against the shipped reference (IPOPT at tol 1e-4) activations differ by 3.8e-3..5.9e-3:
            // where a muscle (BRA) is at its lower bound in the exact optimum IPOPT stops above it
            // and the others compensate. sinew's objective is lower on every frame (asserted below),
            // and the rerun at tol 1e-10 further down agrees to 4e-7: the gap is IPOPT's stopping point.
            assert!(c.opensim_residual < 1e-6, "{variant} {run}: OpenSim's solution violates sinew's constraints by {}", c.opensim_residual);
            assert!(c.act.max(c.act_at_bound) < 1e-2, "{variant} {run}: activation {} / {}", c.act, c.act_at_bound);
            // Forces are x * fOpt with fOpt matching OpenSim to 5e-8 N, so they differ by |da| * fOpt.
            assert!(c.force < 6.0, "{variant} {run}: force {}", c.force);
            assert!(c.objective_excess <= 1e-6, "{variant} {run}: objective excess {}", c.objective_excess);
            // The same setup rerun by OpenSim 4.6 with its convergence criterion at 1e-10
            // (scripts/make_tight_so_reference.py): here the 2e-3 / 1 N hold by far.
            let tight = |kind: &str| {
                let f = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/so_tight/arm26_{variant}_{run}_{kind}.sto"));
                Table::read(&f).unwrap()
            };
            let t = compare(&res, &tight("activation"), &tight("force"), &[]);
            println!(
                "arm26 {variant:<10} {run:<6} vs OpenSim at tol 1e-10: {} frames, max |da| {:.2e} (interior) {:.2e} (at a bound), max |dF| {:.2e} N, max (J_sinew - J_opensim) {:.1e}",
                t.frames, t.act, t.act_at_bound, t.force, t.objective_excess
            );
            assert!(t.frames >= 60 && t.off_constraint_frames == 0);
            assert!(t.act.max(t.act_at_bound) < 2e-3, "{variant} {run}: activation vs tight OpenSim {} / {}", t.act, t.act_at_bound);
            assert!(t.force < 1.0, "{variant} {run}: force vs tight OpenSim {}", t.force);
            // Regression bounds at the measured level (3.6e-7, 1.5e-4 N; the files print 20 digits).
            assert!(t.act.max(t.act_at_bound) < 1e-5 && t.force < 1e-2, "{variant} {run}: {} / {} / {}", t.act, t.act_at_bound, t.force);
            assert!(t.objective_excess <= 1e-7, "{variant} {run}: objective excess vs tight OpenSim {}", t.objective_excess);
        }
    }
}

#[test]
fn thoracoscapular_thorax_locked_no_failed_frames() {
    let r = sinew_model::reference::opensim_reference();
    let t = r.join("thoracoscapular");
    let model = load_osim_with(&t.join("tsm_thoraxlocked.osim"), &LoadOptions::default()).unwrap();
    let dir = t.join("results/so_nodevice");
    let states = states_of(&model, &dir.join("so_nodevice_states_used.sto"));
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let res =
        run_static_optimization(&model, &tree, &paths, &states, &SoSettings { time_range: Some((0.0, 4.0)), record_problems: true, ..Default::default() })
            .unwrap();
    assert_eq!(res.time.len(), 401);
    let act = Table::read(&dir.join("so_nodevice_StaticOptimization_activation.sto")).unwrap();
    let force = Table::read(&dir.join("so_nodevice_StaticOptimization_force.sto")).unwrap();
    // OpenSim's IPOPT failed at these frames (its run log in the opensim-reference snapshot,
    // thoracoscapular/results/so_nodevice; the log itself is not test data).
    let failed = [1.02, 1.08, 1.28];
    let c = compare(&res, &act, &force, &failed);
    let ours = res.effort_integral();
    // OpenSim's effort from its own activation file, with its three failed frames (whose rows hold
    // the last iterate, not a solution) replaced by the mean of their neighbours, as in
    // that snapshot's summary (0.32971 without the failed frames).
    let theirs_per_frame: Vec<f64> = (0..act.time.len()).map(|r| res.names.iter().map(|n| act.column(n).unwrap()[r].powi(2)).sum()).collect();
    let mut theirs_fixed = theirs_per_frame.clone();
    for (r, t) in act.time.iter().enumerate() {
        if failed.iter().any(|f| (f - t).abs() < 1e-9) {
            theirs_fixed[r] = 0.5 * (theirs_per_frame[r - 1] + theirs_per_frame[r + 1]);
        }
    }
    let integral = |y: &[f64]| act.time.windows(2).zip(y.windows(2)).map(|(t, o)| 0.5 * (t[1] - t[0]) * (o[0] + o[1])).sum::<f64>();
    let (theirs_raw, theirs) = (integral(&theirs_per_frame), integral(&theirs_fixed));
    let removed = res.target_inconsistency.iter().fold(0.0f64, |a, b| a.max(*b));
    println!(
        "thoracoscapular SO: {} failed frames; {} frames compared where OpenSim's x meets sinew's equalities (rel. residual <= {:.1e}), {} where it misses them by > 1e-3; interior max |da| {:.2e} max |dF| {:.3} N, bound-active max |da| {:.2e}; effort {ours:.5} vs OpenSim {theirs:.5} without its failed frames ({:+.3}%; {theirs_raw:.5} with them); largest unreachable target part removed {removed:.2e} rad/s^2",
        res.failed_frames(), c.frames, c.opensim_residual, c.off_constraint_frames, c.act, c.force, c.act_at_bound, 100.0 * (ours - theirs) / theirs
    );
    assert_eq!(res.failed_frames(), 0);
    assert!(c.frames >= 398 && c.off_constraint_frames == 0, "comparable frames: {} ({} off)", c.frames, c.off_constraint_frames);
    // The targets: activations within 0.01 on every frame OpenSim solved (measured 9.2e-3,
    // against IPOPT stopped at tol 1e-4), effort within 1 %.
    assert!(c.act.max(c.act_at_bound) < 0.01, "activation {} / {}", c.act, c.act_at_bound);
    assert!(((ours - theirs) / theirs).abs() < 0.01, "effort {ours} vs {theirs}");
    assert!(removed < 1e-6, "target part removed as unreachable: {removed}");
    // The same setup rerun by OpenSim 4.6 at convergence criterion 1e-10
    // (scripts/make_tight_so_reference.py): the optimum itself.
    let tight = |kind: &str| Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/so_tight/tsm_nodevice_{kind}.sto"))).unwrap();
    let (ta, tf) = (tight("activation"), tight("force"));
    let t = compare(&res, &ta, &tf, &[]);
    let theirs_tight = integral(&(0..ta.time.len()).map(|r| res.names.iter().map(|n| ta.column(n).unwrap()[r].powi(2)).sum()).collect::<Vec<f64>>());
    // Frames where both objectives agree to 1e-7 (both at the optimum): their activations.
    let agree: Vec<&(f64, f64, f64)> = t.per_frame.iter().filter(|p| p.1.abs() <= 1e-7).collect();
    let agree_da = agree.iter().fold(0.0f64, |a, p| a.max(p.2));
    let lower: Vec<&(f64, f64, f64)> = t.per_frame.iter().filter(|p| p.1 < -1e-7).collect();
    println!(
        "thoracoscapular SO vs OpenSim at tol 1e-10: {} frames ({} off its constraints); on the {} frames where the objectives agree to 1e-7, max |da| {agree_da:.2e}; sinew lower by > 1e-7 on {} frames (by up to {:.1e}: OpenSim unconverged), higher by at most {:.1e}; max |da| overall {:.2e}; effort {ours:.6} vs {theirs_tight:.6} ({:+.4}%)",
        t.frames, t.off_constraint_frames, agree.len(), lower.len(), lower.iter().fold(0.0f64, |a, p| a.max(-p.1)), t.objective_excess, t.act.max(t.act_at_bound), 100.0 * (ours - theirs_tight) / theirs_tight
    );
    assert!(agree.len() >= 360, "frames at a common optimum: {}", agree.len());
    assert!(agree_da < 1e-3, "activations at a common optimum differ by {agree_da}");
    // OpenSim's tight solutions miss sinew's equalities by up to 1e-5 relative, mostly along the
    // weak scapula direction (singular value down to 6.5e-7 of the largest), which buys an objective
    // up to 2.2e-5 lower than the exact optimum of the equalities.
    assert!(t.objective_excess < 5e-5, "objective above OpenSim's tight solution by {}", t.objective_excess);
    assert!(((ours - theirs_tight) / theirs_tight).abs() < 0.005, "effort {ours} vs tight {theirs_tight}");
}
