//! The gait pipelines' own InverseDynamicsTool setups, unmodified, through `sinew run-tool`,
//! against OpenSim 4.6 run on the same setups (`scripts/make_gait_id_reference.py` writes
//! `tests/data/gait_id/<case>.sto`; not the OutputReference files, which older OpenSim versions
//! made and which differ from 4.6 by up to 19.6 N).
//!
//! The cases and the files they stage are listed in `tests/data/gait_id/cases.tsv` (shared with
//! the script). Each setup reads the outputs of the pipeline steps before it (the scaled model, the IK motion)
//! from beside it: the test stages them from the pipeline's OutputReference files into a
//! temporary folder in the layout the setup expects, exactly as the script does, and runs
//! `sinew run-tool` without `--out`, so the setup's own `results_directory` is used.
//! Tolerance: 1e-6 N m (the reference prints 8 decimals).
//!
//! Not here: `Tutorials/Design_to_Reduce_Metabolic_Cost/ID/walk_Setup_ID.xml` names no model
//! (`<model_file />`, filled by the GUI's current model) and an external-loads file that is not
//! beside it; OpenSim 4.6 cannot run it unmodified either, and sinew refuses it naming the line
//! (tested below).

use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A case of `tests/data/gait_id/cases.tsv`: name, setup and result inside the stage, and the
/// files to stage (in testdata/opensim-models, inside the stage).
struct Case {
    name: String,
    setup: String,
    result: String,
    files: Vec<(String, String)>,
}

fn cases() -> Vec<Case> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gait_id/cases.tsv");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut cases: Vec<Case> = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')) {
        let f: Vec<&str> = line.split('\t').collect();
        assert_eq!(f.len(), 4, "{}: bad line {line}", p.display());
        match f[0] {
            "case" => cases.push(Case { name: f[1].into(), setup: f[2].into(), result: f[3].into(), files: Vec::new() }),
            _ => cases.iter_mut().find(|c| c.name == f[1]).expect("file before its case").files.push((f[2].into(), f[3].into())),
        }
    }
    assert_eq!(cases.len(), 3, "gait2354, gait2392, gait10dof18musc");
    cases
}

fn stage(tag: &str, files: &[(String, String)]) -> PathBuf {
    let models = sinew_model::reference::opensim_models();
    let d = std::env::temp_dir().join(format!("sinew_gait_id_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for (src, dst) in files {
        let to = d.join(dst);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(models.join(src), &to).unwrap_or_else(|e| panic!("{}: {e}", models.join(src).display()));
    }
    d
}

fn run_tool(setup: &Path) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("run-tool").arg(setup).output().unwrap();
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn gait_id_setups_unmodified_match_opensim_4_6() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gait_id");
    for Case { name: case, setup, result, files } in cases() {
        let dir = stage(&case, &files);
        let o = run_tool(&dir.join(&setup));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{case}: run-tool failed: {stderr}");
        let ours = Table::read(&dir.join(&result)).unwrap_or_else(|e| panic!("{case}: {e}"));
        let reference = Table::read(&data.join(format!("{case}.sto"))).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(ours.labels, reference.labels, "{case}: columns");
        assert_eq!(ours.time.len(), reference.time.len(), "{case}: rows");
        let dt = ours.time.iter().zip(&reference.time).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(dt < 1e-12, "{case}: times differ by {dt}");
        let (mut worst, mut at) = (0.0f64, "every column".to_string());
        for (j, label) in ours.labels.iter().enumerate() {
            let e = ours.columns[j]
                .iter()
                .zip(&reference.columns[j])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, |m: f64, x| if x.is_nan() { f64::NAN } else { m.max(x) });
            if e.is_nan() || e > worst {
                (worst, at) = (e, label.clone());
            }
        }
        println!("{case}: {} frames x {} generalized forces, max |sinew - OpenSim 4.6| = {worst:.2e} ({at})", ours.time.len(), ours.labels.len());
        assert!(worst <= 1e-6, "{case}: {worst} at {at}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn gait_id_setups_that_cannot_run_unmodified_say_why() {
    // The tutorial setup names no model: the error names the file, the line and <model_file>.
    let dir = stage("design", &[("Tutorials/Design_to_Reduce_Metabolic_Cost/ID/walk_Setup_ID.xml".into(), "ID/walk_Setup_ID.xml".into())]);
    let o = run_tool(&dir.join("ID/walk_Setup_ID.xml"));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(e.contains("walk_Setup_ID.xml:9:") && e.contains("<model_file>") && e.contains("no model_file"), "{e}");
    // The pipeline setup without the Scale step's model beside it: the missing file is named.
    let c = cases().into_iter().find(|c| c.name == "gait10dof18musc").unwrap();
    let dir2 = stage("noscale", &c.files[..4]);
    let o = run_tool(&dir2.join(&c.setup));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(e.contains("subject01.osim"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}
