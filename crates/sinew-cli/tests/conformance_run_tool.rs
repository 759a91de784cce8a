//! `sinew run-tool` on OpenSim setup files of the reference folder, written into a temporary
//! folder and compared file by file with OpenSim 4.6's results: the arm26 static optimization
//! (AnalyzeTool) and inverse dynamics (InverseDynamicsTool) setups, the SinglePin and
//! DoublePendulum3D JointReaction setups, and the thoracoscapular MuscleAnalysis and ID setups.

use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_run_tool_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_tool(setup: &Path, out: &Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run-tool").arg(setup).arg("--out").arg(out).args(extra).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "run-tool {} failed: {stderr}", setup.display());
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Max |ours - OpenSim| over all common columns; rows must match one to one in time.
fn max_diff(ours: &Path, reference: &Path, skip: &dyn Fn(&str) -> bool) -> (f64, String) {
    let a = Table::read(ours).unwrap_or_else(|e| panic!("{e}"));
    let b = Table::read(reference).unwrap();
    assert_eq!(a.time.len(), b.time.len(), "{}: row count", ours.display());
    assert_eq!(a.labels, b.labels, "{}: columns", ours.display());
    let mut worst = (0.0f64, String::new());
    for (r, (ta, tb)) in a.time.iter().zip(&b.time).enumerate() {
        assert!((ta - tb).abs() < 1e-12, "{}: time {ta} vs {tb}", ours.display());
        for (j, l) in a.labels.iter().enumerate() {
            if skip(l) {
                continue;
            }
            let e = (a.columns[j][r] - b.columns[j][r]).abs();
            if e > worst.0 || e.is_nan() {
                worst = (e, format!("{l} at t={ta}"));
            }
        }
    }
    worst
}

#[test]
fn arm26_static_optimization_and_inverse_dynamics_setups() {
    let r = sinew_model::reference::opensim_reference();
    let a = r.join("arm26");
    let out = temp_dir("arm26");
    run_tool(&a.join("arm26_Setup_StaticOptimization.xml"), &out.join("so"), &["--muscle-type", "Thelen2003Muscle_Deprecated"]);
    let (e, at) = max_diff(
        &out.join("so/arm26_StaticOptimization_activation.sto"),
        &a.join("results/so_setup_deprecated/arm26_StaticOptimization_activation.sto"),
        &|_| false,
    );
    println!("run-tool arm26 SO setup: activations max {e:.3e} ({at}) vs OpenSim 4.6");
    assert!(e < 1e-2, "{e} at {at}");
    let (e, at) =
        max_diff(&out.join("so/arm26_StaticOptimization_force.sto"), &a.join("results/so_setup_deprecated/arm26_StaticOptimization_force.sto"), &|_| false);
    println!("run-tool arm26 SO setup: forces max {e:.3e} N ({at})");
    run_tool(&a.join("id_tool/arm26_Setup_InverseDynamics.xml"), &out.join("id"), &[]);
    let (e, at) = max_diff(&out.join("id/arm26_InverseDynamics.sto"), &a.join("results/id_tool/arm26_InverseDynamics.sto"), &|_| false);
    println!("run-tool arm26 ID setup: max {e:.3e} N m ({at}) vs OpenSim 4.6 (8 decimals)");
    assert!(e < 1e-5, "{e} at {at}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn joint_reaction_setups() {
    let r = sinew_model::reference::opensim_reference();
    let d = r.join("jointreaction");
    let out = temp_dir("jr");
    for (setup, file, run) in [
        ("SinglePin_Setup_JointReaction.xml", "SinglePin_JointReaction_ReactionLoads.sto", "SinglePin"),
        ("SinglePin_Setup_JointReaction_FrameKeyword.xml", "SinglePin_FrameKeyword_JointReaction_ReactionLoads.sto", "SinglePin_FrameKeyword"),
        ("DoublePendulum3D_Setup_JointReaction.xml", "DoublePendulum3D_JointReaction_ReactionLoads.sto", "DoublePendulum3D"),
        (
            "DoublePendulum3D_Setup_JointReaction_FrameKeyword.xml",
            "DoublePendulum3D_FrameKeyword_JointReaction_ReactionLoads.sto",
            "DoublePendulum3D_FrameKeyword_setup",
        ),
    ] {
        run_tool(&d.join(setup), &out.join(run), &[]);
        let (e, at) = max_diff(&out.join(run).join(file), &d.join("results").join(run).join(file), &|_| false);
        println!("run-tool {setup}: max {e:.3e} ({at}) vs OpenSim 4.6");
        assert!(e < 1e-9, "{setup}: {e} at {at}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn thoracoscapular_muscle_analysis_and_id_setups() {
    let r = sinew_model::reference::opensim_reference();
    let t = r.join("thoracoscapular");
    let out = temp_dir("tsm");
    run_tool(&t.join("setups/tsm_muscle_analysis_Setup_MA.xml"), &out.join("ma"), &[]);
    let refdir = t.join("results/tsm_muscle_analysis");
    let mut files = 0;
    for entry in std::fs::read_dir(&refdir).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let (e, at) = max_diff(&out.join("ma").join(&name), &p, &|_| false);
        println!("run-tool thoracoscapular MA {name}: max {e:.3e} m ({at}) vs OpenSim 4.6 (8 decimals)");
        assert!(e < 2e-8, "{name}: {e} at {at}");
        files += 1;
    }
    assert_eq!(files, 10);
    run_tool(&t.join("ThorascapularShoulderModel_ID_static.xml"), &out.join("id"), &[]);
    let f = "ThorascapularShoulderModel_ID_output.sto";
    let (e, at) = max_diff(&out.join("id").join(f), &t.join("results/id_static_test").join(f), &|_| false);
    println!("run-tool thoracoscapular static ID: max {e:.3e} N m ({at})");
    assert!(e < 1e-6, "{e} at {at}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The gait setups of `scripts/make_gait_so_reference.py` (ground reactions, residual and reserve
/// actuators from `force_set_files`, `step_interval`) through the binary: the activation files
/// have OpenSim's frames and columns, the objective is below OpenSim's (IPOPT 1e-4) on every
/// frame, and JointReaction on OpenSim's SO forces writes OpenSim's reactions.
#[test]
fn gait_setups_with_grf_and_residuals() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/gait_so");
    for case in ["jrl", "g10_tol4"] {
        let out = temp_dir(case);
        run_tool(&data.join(format!("{case}_setup.xml")), &out, &[]);
        let name = format!("{case}_StaticOptimization_activation.sto");
        let (a, b) = (Table::read(&out.join(&name)).unwrap(), Table::read(&data.join(&name)).unwrap());
        assert_eq!((a.time.len(), &a.labels), (b.time.len(), &b.labels), "{case}: frames and columns");
        let mut worst = f64::NEG_INFINITY;
        for r in 0..a.time.len() {
            assert!((a.time[r] - b.time[r]).abs() < 1e-9, "{case}: time {} vs {}", a.time[r], b.time[r]);
            let j = |t: &Table| t.columns.iter().map(|c| c[r] * c[r]).sum::<f64>();
            worst = worst.max(j(&a) - j(&b));
        }
        println!("run-tool {case}: {} frames x {} actuators, max (J sinew - J OpenSim) {worst:.2e}", a.time.len(), a.labels.len());
        // The force file: actuator forces, then each ExternalForce's record (its data), as OpenSim.
        let name = format!("{case}_StaticOptimization_force.sto");
        let (f, g) = (Table::read(&out.join(&name)).unwrap(), Table::read(&data.join(&name)).unwrap());
        assert_eq!(f.labels, g.labels, "{case}: force file columns");
        let mut ext = 0.0f64;
        for (j, l) in f.labels.iter().enumerate().skip(a.labels.len()) {
            for r in 0..f.time.len() {
                let e = (f.columns[j][r] - g.columns[j][r]).abs();
                assert!(e < 1e-9, "{case}: {l} at t={}: sinew {} OpenSim {}", f.time[r], f.columns[j][r], g.columns[j][r]);
                ext = ext.max(e);
            }
        }
        println!("run-tool {case}: external-force records within {ext:.1e} of OpenSim's");
        // The files hold 12 decimals: the objective of the printed values is within ~1e-9 of sinew's.
        assert!(worst < 1e-6, "{case}: objective above OpenSim's by {worst}");
        let _ = std::fs::remove_dir_all(&out);
    }
    let out = temp_dir("jrl_jr");
    run_tool(&data.join("jrl_jr_setup.xml"), &out, &[]);
    let name = "jrl_jr_JointReaction_ReactionLoads.sto";
    let (e, at) = max_diff(&out.join(name), &data.join(name), &|_| false);
    println!("run-tool jrl_jr: max reaction difference {e:.2e} ({at})");
    assert!(e < 1e-9, "reaction {e} at {at} (required within 1 N)");
    let _ = std::fs::remove_dir_all(&out);
}
