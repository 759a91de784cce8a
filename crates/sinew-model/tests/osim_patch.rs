//! The `.osim` patch writer on every model of opensim-models: an unchanged model is written back
//! byte for byte (4.x documents; older ones are refused with an error naming the document), and
//! an edited model's document re-reads as the edited model.

use sinew_model::io::osim::parse_osim;
use sinew_model::io::osim::patch::patch_osim;
use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};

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
fn unchanged_models_are_written_back_byte_for_byte() {
    let mut files = Vec::new();
    models(&opensim_models(), &mut files);
    files.sort();
    let (mut same, mut refused, mut unreadable) = (0, 0, 0);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let Ok(model) = parse_osim(&text, f) else {
            unreadable += 1;
            continue;
        };
        match patch_osim(&text, f, &model) {
            Ok(out) => {
                assert!(out == text, "{}: an unchanged model was not written back identically", f.display());
                same += 1;
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(model.document_version < 40000 && msg.contains("4.x documents"), "{}: {msg}", f.display());
                refused += 1;
            }
        }
    }
    println!("{} models: {same} written back identically, {refused} pre-4.0 documents refused, {unreadable} not readable by sinew", files.len());
    assert!(same >= 20, "only {same} models checked");
}

#[test]
fn edited_model_rereads_as_edited() {
    let f = opensim_models().join("Models/Arm26/arm26.osim");
    let text = std::fs::read_to_string(&f).unwrap();
    let mut m = parse_osim(&text, &f).unwrap();
    m.bodies[2].mass_kg *= 1.1;
    m.bodies[3].mass_center_m[1] = 1.0 / 3.0;
    m.markers[0].location_m[0] += 0.01;
    let mu = m.muscles().next().expect("a muscle").idx();
    let sinew_model::ForceKind::Muscle { params, .. } = &mut m.forces[mu].kind else { unreachable!() };
    params.optimal_fiber_length_m *= 0.9;
    let out = patch_osim(&text, &f, &m).unwrap();
    let again = parse_osim(&out, &f).unwrap();
    assert_eq!(again.bodies[2].mass_kg, m.bodies[2].mass_kg);
    assert_eq!(again.bodies[3].mass_center_m, m.bodies[3].mass_center_m);
    assert_eq!(again.markers[0].location_m, m.markers[0].location_m);
    assert_eq!(format!("{:?}", again.forces[mu].kind), format!("{:?}", m.forces[mu].kind));
    // Only the four edited elements changed: the rest of the text is the original's.
    let changed = text.lines().zip(out.lines()).filter(|(a, b)| a != b).count();
    assert_eq!(text.lines().count(), out.lines().count());
    assert_eq!(changed, 4, "lines changed");
}
