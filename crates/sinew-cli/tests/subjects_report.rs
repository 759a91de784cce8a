//! Seed 001's three sizes as a study over subjects (`examples/studies/elbow_wrist_subjects_seed001.toml`):
//! `sinew study` writes one folder per subject with its own report, `subjects.csv`, and a
//! top-level `report.html` that shows every subject's result (the robust design's score per
//! subject, as in `subjects.csv`) and links the subjects' reports.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn seed001_sizes_report_shows_each_subject() {
    let out = std::env::temp_dir().join(format!("sinew_subjects_report_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["study", repo().join("examples/studies/elbow_wrist_subjects_seed001.toml").to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    println!("{}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success());
    let csv = std::fs::read_to_string(out.join("subjects.csv")).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let text = sinew_report::subjects::SubjectsTable::parse(&csv, &out.join("subjects.csv")).unwrap();
    assert_eq!(text.subjects.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["S", "M", "L"]);
    for s in &text.subjects {
        assert!(out.join(&s.name).join("report.html").is_file(), "{}'s own report", s.name);
        assert!(html.contains(&format!("href=\"{}/report.html\"", s.name)), "link to {}", s.name);
        let score = s.robust_score.expect("one design on every subject is the robust one");
        assert!(score.is_finite() && score > 0.0);
        assert!(html.contains(&sinew_report::figure::fmt_num(score)), "{}'s score {score} in the report", s.name);
    }
    // Larger arms need more tendon force for the same lift.
    let sc: Vec<f64> = text.subjects.iter().map(|s| s.robust_score.unwrap()).collect();
    assert!(sc[0] < sc[1] && sc[1] < sc[2], "{sc:?}");
    let (id, worst, on) = text.robust.clone().unwrap();
    assert_eq!((id, on.as_str()), (0, "L"));
    assert_eq!(worst, sc[2]);
    // A malformed subjects.csv is an error naming the file and line.
    let e = sinew_report::subjects::SubjectsTable::parse("subject,design_id,score,failed_frames\nS,x,1,0\n", Path::new("s.csv")).unwrap_err().to_string();
    assert!(e.contains("s.csv") && e.contains("line 2"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}
