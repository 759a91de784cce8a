//! `sinew inspect` and `sinew muscle-analysis` run on every `.osim` of the OpenSim reference
//! folder (arm26.osim as Thelen2003Muscle_Deprecated, as OpenSim 4.6's own tests load it).

use std::path::{Path, PathBuf};
use std::process::Command;

fn models(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            models(&p, out);
        } else if p.extension().is_some_and(|x| x == "osim") {
            out.push(p);
        }
    }
}

#[test]
fn inspect_and_muscle_analysis_on_every_reference_model() {
    let r = sinew_model::reference::opensim_reference();
    let mut files = Vec::new();
    models(&r, &mut files);
    files.sort();
    let exe = env!("CARGO_BIN_EXE_sinew");
    let tmp = std::env::temp_dir().join(format!("sinew_all_models_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for f in &files {
        let mut extra: Vec<&str> = Vec::new();
        if f.ends_with("arm26/arm26.osim") || f.ends_with("arm26_bounds.osim") {
            extra = vec!["--muscle-type", "Thelen2003Muscle_Deprecated"];
        }
        let o = Command::new(exe).arg("inspect").arg(f).args(&extra).output().unwrap();
        assert!(o.status.success(), "inspect {}: {}", f.display(), String::from_utf8_lossy(&o.stderr));
        // An 8-frame motion at the model's default pose.
        let model = sinew_model::io::osim::load_osim_with(f, &sinew_model::io::osim::LoadOptions { muscle_type: extra.get(1).map(|s| s.to_string()) }).unwrap();
        let mut text = format!("pose\nversion=1\nnRows=8\nnColumns={}\ninDegrees=no\nendheader\ntime", model.nq() + 1);
        for c in &model.coordinates {
            text += &format!("\t{}", c.name);
        }
        text.push('\n');
        for i in 0..8 {
            text += &format!("{}", i as f64 * 0.01);
            for c in &model.coordinates {
                text += &format!("\t{}", c.default_value);
            }
            text.push('\n');
        }
        let motion = tmp.join(format!("{}.mot", model.name));
        std::fs::write(&motion, text).unwrap();
        let o = Command::new(exe)
            .arg("muscle-analysis")
            .arg("--model")
            .arg(f)
            .args(&extra)
            .arg("--motion")
            .arg(&motion)
            .arg("--out")
            .arg(tmp.join(&model.name))
            .output()
            .unwrap();
        assert!(o.status.success(), "muscle-analysis {}: {}", f.display(), String::from_utf8_lossy(&o.stderr));
        assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
    }
    println!("inspect and muscle-analysis ran on {} reference models", files.len());
    let _ = std::fs::remove_dir_all(&tmp);
}
