//! `sinew run-tool` on an unmodified InverseKinematicsTool setup (leg39 swing, staged with its
//! model beside it) and `sinew inverse-kinematics` with --setup: the files OpenSim 4.6 writes,
//! under its names, with its headers, and the same numbers as OpenSim 4.6 run to convergence
//! (`crates/sinew-analyses/tests/data/ik/leg39_converged*`, from `scripts/make_ik_reference.py`).

use sinew_model::io::table::Table;
use sinew_model::reference::{opensim_models, repo_root};
use std::path::{Path, PathBuf};
use std::process::Command;

fn stage(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_ik_cli_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let p = opensim_models().join("Pipelines/Leg39");
    std::fs::copy(p.join("leg39_swing_IK_Setup.xml"), d.join("setup.xml")).unwrap();
    std::fs::copy(p.join("leg39_swing.trc"), d.join("leg39_swing.trc")).unwrap();
    std::fs::copy(opensim_models().join("Models/Leg39/leg39.osim"), d.join("leg39.osim")).unwrap();
    d
}

fn sinew(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "sinew {args:?} failed:\n{err}");
    err
}

fn max_diff(ours: &Path, reference: &str, column: &str) -> f64 {
    let a = Table::read(ours).unwrap();
    let b = Table::read(&repo_root().join("crates/sinew-analyses/tests/data/ik").join(reference)).unwrap();
    assert_eq!(a.time.len(), b.time.len());
    let (x, y) = (a.column(column).unwrap(), b.column(column).unwrap());
    x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

#[test]
fn run_tool_writes_opensims_ik_files() {
    let d = stage("run_tool");
    let err = sinew(&["run-tool", d.join("setup.xml").to_str().unwrap()]);
    // Only the task set's markers are tracked (all in the model): nothing to warn about.
    assert!(!err.contains("warning:"), "{err}");
    // leg39's setup: empty results_directory (the setup's folder), output_motion_file leg39_swing_ik.sto.
    let motion = d.join("leg39_swing_ik.sto");
    let text = std::fs::read_to_string(&motion).unwrap();
    assert!(text.starts_with("Coordinates\nversion=1\nnRows=28\nnColumns=15\ninDegrees=yes\n"), "{}", &text[..120]);
    let errors = d.join("leg39_IKTool_ik_marker_errors.sto");
    assert!(std::fs::read_to_string(&errors).unwrap().contains("time\ttotal_squared_error\tmarker_error_RMS\tmarker_error_max"));
    // At the setup's own accuracy (1e-5) sinew is at OpenSim's converged answer (8 decimals written).
    let dk = max_diff(&motion, "leg39_converged.mot", "knee_angle_r");
    let de = max_diff(&errors, "leg39_converged_ik_marker_errors.sto", "marker_error_RMS");
    println!("run-tool leg39: knee_angle_r within {dk:.2e} deg, marker RMS within {de:.2e} m of OpenSim 1e-12");
    assert!(dk < 1e-3 && de < 1e-7);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn inverse_kinematics_command_with_setup_and_marker_locations() {
    let d = stage("command");
    let out = d.join("results");
    let err = sinew(&[
        "inverse-kinematics",
        "--setup",
        d.join("setup.xml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--accuracy",
        "1e-10",
        "--report-marker-locations",
    ]);
    assert!(err.contains("solved 28 frames"), "{err}");
    let loc = out.join("leg39_IKTool_ik_model_marker_locations.sto");
    let dl = max_diff(&loc, "leg39_converged_ik_model_marker_locations.sto", "R.Toe.Tip_tx");
    println!("inverse-kinematics leg39: R.Toe.Tip x within {dl:.2e} m of OpenSim 1e-12");
    assert!(dl < 1e-7);
    // Without a setup: every trial marker the model has, weight 1.
    let out2 = d.join("plain");
    sinew(&[
        "inverse-kinematics",
        "--model",
        d.join("leg39.osim").to_str().unwrap(),
        "--markers",
        d.join("leg39_swing.trc").to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(out2.join("leg39_swing_ik.mot").exists() && out2.join("leg39_swing_ik_marker_errors.sto").exists());
    let _ = std::fs::remove_dir_all(&d);
}
