//! The end-to-end example `examples/lab_to_study/` (static trial -> `sinew scale` -> a study whose
//! motion is the walking trial's IK inside the study, with ground reactions, scoring a hip
//! exotendon grid against no device): its `run.sh` runs unchanged in a copy of the example next
//! to the repository's testdata, writes the scaled model and the study outputs, and the
//! no-device baseline and every design's score are finite with no failed frame.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

#[test]
fn lab_to_study_example_runs() {
    let root = std::env::temp_dir().join(format!("sinew_lab_to_study_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let ex = root.join("examples/lab_to_study");
    std::fs::create_dir_all(&ex).unwrap();
    std::os::unix::fs::symlink(repo().join("testdata"), root.join("testdata")).unwrap();
    for f in ["run.sh", "lab_to_study.toml", "README.md"] {
        std::fs::copy(repo().join("examples/lab_to_study").join(f), ex.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    let readme = std::fs::read_to_string(ex.join("README.md")).unwrap();
    assert!(readme.contains("examples/lab_to_study/run.sh"), "the README gives the one command");
    let o = Command::new("sh").arg(ex.join("run.sh")).env("SINEW", env!("CARGO_BIN_EXE_sinew")).output().unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    println!("{out}\n{err}");
    assert!(o.status.success(), "run.sh failed");
    for f in
        ["out/scale/subject01_simbody.osim", "out/scale/subject01_static_output.mot", "out/study/results.csv", "out/study/best.toml", "out/study/report.html"]
    {
        assert!(ex.join(f).is_file(), "{f} not written");
    }
    let csv = std::fs::read_to_string(ex.join("out/study/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    let (base, score, failed) = (col("walk_effort_baseline"), col("score"), col("walk_failed_frames"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 9, "the 3 x 3 grid");
    let baseline: f64 = rows[0][base].parse().unwrap();
    println!("no-device effort {baseline}");
    assert!(baseline.is_finite() && baseline > 0.0, "baseline {baseline}");
    for r in &rows {
        let s: f64 = r[score].parse().unwrap();
        assert!(s.is_finite() && s > 0.0, "score {s}");
        assert_eq!(r[failed], "0", "failed frames");
        assert_eq!(r[base].parse::<f64>().unwrap(), baseline);
    }
    // The walking motion was solved inside the study on the scaled model (not a motion file).
    let toml = std::fs::read_to_string(ex.join("lab_to_study.toml")).unwrap();
    assert!(toml.contains("markers = ") && toml.contains("model = \"out/scale/subject01_simbody.osim\"") && !toml.contains("\nfile = "));
    let _ = std::fs::remove_dir_all(&root);
}
