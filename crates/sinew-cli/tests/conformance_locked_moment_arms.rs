//! MuscleAnalysis moment arms about locked coordinates, as OpenSim 4.6 writes them (for a
//! locked coordinate its own lock is removed and its unit speed projected onto the remaining
//! constraints and locks): `sinew run-tool` on the setups of `tests/data/locked_ma/` (Hamner
//! full-body model, subtalar/mtp/wrist locked, 7 frames of its running motion; thoracoscapular
//! model with thorax, elbow and forearm locked and a scapula point constraint, 6 frames), against
//! OpenSim 4.6's AnalyzeTool on the same setups (`scripts/make_locked_moment_arm_reference.py`
//! writes `tests/data/locked_ma/opensim/`), and `sinew muscle-analysis` on the Hamner motion,
//! which writes a file for every coordinate, locked ones included. A third setup locks
//! Rajagopal2016's right knee, to which the patella coordinate is coupled: OpenSim's solver drops
//! a lock the first time it computes about that coordinate and never restores it, so the patella
//! coordinate (listed first) has no motion, NaN, in the first frame and a moment arm afterwards;
//! the model (a text edit of the testdata model, the same as the script's) and the motion are
//! staged beside the setup in a temporary folder.
//! Tolerance: 1e-9 m, the references' print precision (10 decimals in the Hamner setup, 8 in
//! the thoracoscapular one: 1e-8 m there).

use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/locked_ma")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_locked_ma_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sinew(args: &[&std::ffi::OsStr]) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !stderr.contains("panicked"), "sinew {args:?} failed: {stderr}");
}

/// Max |ours - reference| over the reference's rows (matched by time in `ours`) and columns,
/// and the largest |reference| value.
fn compare(ours: &Path, reference: &Path) -> (f64, String, f64) {
    let a = Table::read_allowing_nan(ours).unwrap_or_else(|e| panic!("{e}"));
    let b = Table::read_allowing_nan(reference).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(a.labels, b.labels, "{}: columns", ours.display());
    let (mut worst, mut at, mut size) = (0.0f64, "every value".to_string(), 0.0f64);
    for (r, t) in b.time.iter().enumerate() {
        let ra = a.time.iter().position(|ta| (ta - t).abs() < 1e-9).unwrap_or_else(|| panic!("{}: no row at t = {t}", ours.display()));
        for (j, l) in b.labels.iter().enumerate() {
            let (x, y) = (a.columns[j][ra], b.columns[j][r]);
            // NaN (no motion left to the coordinate) must be NaN on both sides.
            let e = if x.is_nan() && y.is_nan() { 0.0 } else { (x - y).abs() };
            if !y.is_nan() {
                size = size.max(y.abs());
            }
            if e > worst || e.is_nan() {
                (worst, at) = (e, format!("{l} at t = {t}"));
            }
        }
    }
    (worst, at, size)
}

/// Reference files of one setup (tool-name prefix): (coordinate, path).
fn references(prefix: &str) -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(data().join("opensim"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            let c = n.strip_prefix(&format!("{prefix}_MuscleAnalysis_MomentArm_"))?.strip_suffix(".sto")?.to_string();
            Some((c, p))
        })
        .collect();
    v.sort();
    v
}

const HAMNER_LOCKED: [&str; 8] =
    ["subtalar_angle_r", "mtp_angle_r", "subtalar_angle_l", "mtp_angle_l", "wrist_flex_r", "wrist_dev_r", "wrist_flex_l", "wrist_dev_l"];
const TSM_LOCKED: [&str; 8] = [
    "ground_thorax_rot_x",
    "ground_thorax_rot_y",
    "ground_thorax_rot_z",
    "ground_thorax_tx",
    "ground_thorax_ty",
    "ground_thorax_tz",
    "elbow_flexion",
    "pro_sup",
];

#[test]
fn run_tool_moment_arms_about_locked_coordinates_match_opensim() {
    for (setup, prefix, locked, tol) in
        [("hamner_Setup_MuscleAnalysis.xml", "hamner_running", &HAMNER_LOCKED, 1e-9), ("tsm_Setup_MuscleAnalysis.xml", "tsm_locked", &TSM_LOCKED, 1e-8)]
    {
        let out = temp_dir(prefix);
        sinew(&["run-tool".as_ref(), data().join(setup).as_os_str(), "--out".as_ref(), out.as_os_str()]);
        let refs = references(prefix);
        assert_eq!(refs.len(), 11, "{prefix}: reference files");
        let (mut worst_locked, mut worst_free) = ((0.0f64, "every value".to_string()), (0.0f64, "every value".to_string()));
        for (c, p) in &refs {
            let name = p.file_name().unwrap();
            let (e, at, size) = compare(&out.join(name), p);
            let is_locked = locked.contains(&c.as_str());
            println!(
                "{prefix} MomentArm_{c}{}: max |sinew - OpenSim 4.6| {e:.2e} m ({at}), largest |r| {size:.3e} m",
                if is_locked { " (locked)" } else { "" }
            );
            let w = if is_locked { &mut worst_locked } else { &mut worst_free };
            if e > w.0 || e.is_nan() {
                *w = (e, format!("{c}: {at}"));
            }
        }
        println!("{prefix}: locked coordinates max {:.2e} m ({}), unlocked max {:.2e} m ({})", worst_locked.0, worst_locked.1, worst_free.0, worst_free.1);
        assert!(worst_locked.0 <= tol, "{prefix}: locked {} at {}", worst_locked.0, worst_locked.1);
        assert!(worst_free.0 <= tol, "{prefix}: unlocked {} at {}", worst_free.0, worst_free.1);
        let len = format!("{prefix}_MuscleAnalysis_Length.sto");
        let (e, at, _) = compare(&out.join(&len), &data().join("opensim").join(&len));
        println!("{prefix} Length: max {e:.2e} m ({at})");
        assert!(e <= tol, "{prefix}: length {e} at {at}");
        // output_precision (10 and 8) decides the decimals written, as in OpenSim's files.
        let text = std::fs::read_to_string(out.join(&len)).unwrap();
        let row = text.lines().skip_while(|l| l.trim() != "endheader").nth(2).unwrap();
        let decimals: Vec<usize> = row.split_whitespace().map(|v| v.split('.').nth(1).map_or(0, str::len)).collect();
        let want = if prefix == "hamner_running" { 10 } else { 8 };
        assert!(decimals.iter().all(|&d| d == want), "{prefix}: decimals {decimals:?}, output_precision {want}");
        let _ = std::fs::remove_dir_all(&out);
    }
    // The locked knee: staged, then the same comparison; the first frame's NaN is compared too.
    let stage = temp_dir("raj_stage");
    std::fs::create_dir_all(&stage).unwrap();
    let raj = std::fs::read_to_string(sinew_model::reference::opensim_models().join("Models/Rajagopal/Rajagopal2016.osim")).unwrap();
    std::fs::write(stage.join("raj_kneelocked.osim"), locked_knee_model(&raj)).unwrap();
    for f in ["raj_kneelocked_motion.mot", "raj_kneelocked_Setup_MuscleAnalysis.xml"] {
        std::fs::copy(data().join(f), stage.join(f)).unwrap();
    }
    let out = stage.join("out");
    sinew(&["run-tool".as_ref(), stage.join("raj_kneelocked_Setup_MuscleAnalysis.xml").as_os_str(), "--out".as_ref(), out.as_os_str()]);
    let refs = references("raj_kneelocked");
    assert_eq!(refs.len(), 4, "raj_kneelocked: reference files");
    for (c, p) in &refs {
        let (e, at, size) = compare(&out.join(p.file_name().unwrap()), p);
        println!("raj_kneelocked MomentArm_{c}: max |sinew - OpenSim 4.6| {e:.2e} m ({at}), largest |r| {size:.3e} m");
        assert!(e <= 1e-9, "raj_kneelocked {c}: {e} at {at}");
    }
    let beta = Table::read_allowing_nan(&refs.iter().find(|r| r.0 == "knee_angle_r_beta").unwrap().1).unwrap();
    assert!(beta.columns.iter().all(|col| col[0].is_nan() && col[1..].iter().all(|v| v.is_finite())), "the reference shows the first-frame NaN");
    let _ = std::fs::remove_dir_all(&stage);
    // The subtalar moment arms are not trivially zero: the test sees them.
    let (_, p) = references("hamner_running").into_iter().find(|(c, _)| c == "subtalar_angle_r").unwrap();
    let t = Table::read(&p).unwrap();
    let size = t.columns.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(size > 1e-2, "subtalar_angle_r moment arms are all below {size}");
}

#[test]
fn muscle_analysis_command_writes_locked_coordinates_too() {
    let models = sinew_model::reference::opensim_models();
    let out = temp_dir("cli");
    let model = models.join("Models/Hamner/FullBodyModel_Hamner2010_v2_0.osim");
    let motion = models.join("Pipelines/Hamner/outputReference/ResultsIK/subject02_running_ik.mot");
    sinew(&[
        "muscle-analysis".as_ref(),
        "--model".as_ref(),
        model.as_os_str(),
        "--motion".as_ref(),
        motion.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--precision".as_ref(),
        "10".as_ref(),
    ]);
    let mut worst = (0.0f64, "every value".to_string());
    for (c, p) in references("hamner_running") {
        let ours = out.join(format!("3DGaitModelwithSimpleArms_MuscleAnalysis_MomentArm_{c}.sto"));
        assert!(ours.is_file(), "no file for {c}");
        let (e, at, _) = compare(&ours, &p);
        if e > worst.0 || e.is_nan() {
            worst = (e, format!("{c}: {at}"));
        }
    }
    println!("sinew muscle-analysis, Hamner running, every reference coordinate (8 locked): max {:.2e} m ({})", worst.0, worst.1);
    assert!(worst.0 <= 1e-9, "{} at {}", worst.0, worst.1);
    let _ = std::fs::remove_dir_all(&out);
}

/// Rajagopal2016 with knee_angle_r locked at a default of 0.5 rad (the script's `locked_knee_model`).
fn locked_knee_model(text: &str) -> String {
    let i = text.find("<Coordinate name=\"knee_angle_r\">").expect("knee_angle_r");
    let j = i + text[i..].find("</Coordinate>").unwrap();
    let block = text[i..j].replacen("<default_value>0</default_value>", "<default_value>0.5</default_value>", 1).replacen(
        "<locked>false</locked>",
        "<locked>true</locked>",
        1,
    );
    assert_ne!(block, text[i..j]);
    format!("{}{block}{}", &text[..i], &text[j..])
}
