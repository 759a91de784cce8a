//! ScaleTool bad inputs: each error names the file, the line or row, and the element.
//! Built from the gait2354 Scale setup (testdata/opensim-models) staged with one edit each.

use sinew_analyses::scale::{run_scale_tool, ScaleRunOptions, ScaleSetup};
use sinew_analyses::setup::ToolSetup;
use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};

struct Stage {
    dir: PathBuf,
}

impl Stage {
    fn new(tag: &str) -> Stage {
        let dir = std::env::temp_dir().join(format!("sinew_scale_bad_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let src = opensim_models().join("Pipelines/Gait2354_Simbody");
        for f in ["subject01_Setup_Scale.xml", "gait2354_Scale_MarkerSet.xml", "subject01_static.trc"] {
            std::fs::copy(src.join(f), dir.join(f)).unwrap();
        }
        Stage { dir }
    }
    fn edit(&self, file: &str, f: impl FnOnce(String) -> String) {
        let p = self.dir.join(file);
        let t = std::fs::read_to_string(&p).unwrap();
        let n = f(t.clone());
        assert_ne!(t, n, "edit of {file} changed nothing");
        std::fs::write(p, n).unwrap();
    }
    fn setup(&self) -> PathBuf {
        self.dir.join("subject01_Setup_Scale.xml")
    }
    fn run(&self, strict: bool) -> Result<sinew_analyses::scale::ScaleOutcome, String> {
        let s: ScaleSetup = match ToolSetup::read(&self.setup()).map_err(|e| e.to_string())? {
            ToolSetup::Scale(s) => s,
            _ => unreachable!(),
        };
        let model = opensim_models().join("Models/Gait2354_Simbody/gait2354_simbody.osim");
        run_scale_tool(&s, &ScaleRunOptions { model_file: Some(model), strict, ..Default::default() }).map_err(|e| e.to_string())
    }
}

impl Drop for Stage {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn line_of(path: &Path, needle: &str) -> usize {
    std::fs::read_to_string(path).unwrap().lines().position(|l| l.contains(needle)).expect("needle") + 1
}

#[test]
fn measurement_marker_missing_from_model() {
    let s = Stage::new("model_marker");
    s.edit("subject01_Setup_Scale.xml", |t| t.replacen("<markers> R.ASIS L.ASIS </markers>", "<markers> R.ASIS NoSuchMarker </markers>", 1));
    let e = s.run(false).unwrap_err();
    let line = line_of(&s.setup(), "NoSuchMarker");
    assert!(e.contains(&format!("subject01_Setup_Scale.xml:{line}:")), "{e}");
    assert!(e.contains("<Measurement name=\"pelvis\">") && e.contains("'NoSuchMarker'") && e.contains("not a marker of model"), "{e}");
}

#[test]
fn measurement_marker_missing_from_trial() {
    let s = Stage::new("trial_marker");
    // Rename the marker in the trial only: the model (marker set) still has it.
    s.edit("subject01_static.trc", |t| t.replacen("\tL.ASIS\t", "\tL.ASIS_renamed\t", 1));
    let e = s.run(false).unwrap_err();
    let line = line_of(&s.setup(), "<markers> R.ASIS L.ASIS </markers>");
    assert!(e.contains(&format!("subject01_Setup_Scale.xml:{line}:")), "{e}");
    assert!(e.contains("'L.ASIS'") && e.contains("not in the static trial") && e.contains("subject01_static.trc"), "{e}");
}

#[test]
fn empty_static_trial() {
    let s = Stage::new("empty");
    s.edit("subject01_static.trc", |t| t.lines().take(5).map(|l| format!("{l}\n")).collect());
    let e = s.run(false).unwrap_err();
    assert!(e.contains("subject01_static.trc") && e.contains("no data rows"), "{e}");
}

#[test]
fn nan_row_in_static_trial() {
    let s = Stage::new("nan");
    // Blank R.ASIS in the row at t = 1.5 s (inside the averaged 1..2 s).
    s.edit("subject01_static.trc", |t| {
        let lines: Vec<&str> = t.lines().collect();
        let names: Vec<&str> = lines[3].split('\t').collect();
        let col = names.iter().position(|n| n.trim() == "R.ASIS").unwrap();
        let mut out = String::new();
        for l in &lines {
            let f: Vec<&str> = l.split('\t').collect();
            if f.len() > 2 && f[1].trim().parse::<f64>().is_ok_and(|x| (x - 1.5).abs() < 1e-9) {
                let mut g: Vec<String> = f.iter().map(|s| s.to_string()).collect();
                for k in col..col + 3 {
                    g[k] = String::new();
                }
                out.push_str(&g.join("\t"));
            } else {
                out.push_str(l);
            }
            out.push('\n');
        }
        out
    });
    let e = s.run(false).unwrap_err();
    assert!(e.contains("subject01_static.trc") && e.contains("data row") && e.contains("t = 1.5 s") && e.contains("'R.ASIS'") && e.contains("NaN"), "{e}");
    assert!(e.contains("<Measurement name=\""), "{e}");
}

#[test]
fn body_scale_naming_unknown_body() {
    let s = Stage::new("body");
    s.edit("subject01_Setup_Scale.xml", |t| t.replacen("<BodyScale name=\"torso\">", "<BodyScale name=\"no_such_body\">", 1));
    let line = line_of(&s.setup(), "no_such_body");
    let e = s.run(true).unwrap_err();
    assert!(
        e.contains(&format!("subject01_Setup_Scale.xml:{line}:"))
            && e.contains("<BodyScale name=\"no_such_body\">")
            && e.contains("has no body 'no_such_body'"),
        "{e}"
    );
    // Without --strict: OpenSim 4.6 ignores it; sinew says where.
    let out = s.run(false).unwrap();
    assert!(out.notes.iter().any(|n| n.contains(&format!(":{line}:")) && n.contains("no_such_body") && n.contains("ignored")), "{:?}", out.notes);
}

#[test]
fn manual_scale_naming_unknown_body() {
    let s = Stage::new("manual");
    s.edit("subject01_Setup_Scale.xml", |t| t.replacen("<segment> femur_r </segment>", "<segment> femur_x </segment>", 1));
    let line = line_of(&s.setup(), "femur_x") - 2; // the <Scale> element, two lines above <segment>
    let out = s.run(false).unwrap();
    assert!(
        out.notes.iter().any(|n| n.contains(&format!("subject01_Setup_Scale.xml:{line}: <Scale>")) && n.contains("has no body 'femur_x'")),
        "{:?}",
        out.notes
    );
    // --strict: an error (the shipped setup's own patella_r body scale comes first there).
    let e = s.run(true).unwrap_err();
    assert!(e.contains("subject01_Setup_Scale.xml:") && e.contains("has no body"), "{e}");
}

#[test]
fn unknown_setup_element() {
    let s = Stage::new("element");
    s.edit("subject01_Setup_Scale.xml", |t| {
        t.replacen("<preserve_mass_distribution>", "<preserve_mass_distributon>true</preserve_mass_distributon><preserve_mass_distribution>", 1)
    });
    let e = s.run(false).unwrap_err();
    assert!(e.contains("subject01_Setup_Scale.xml:") && e.contains("<preserve_mass_distributon>") && e.contains("ModelScaler"), "{e}");
}
