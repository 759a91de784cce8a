//! Every `.osim` in the OpenSim reference folder loads, with the component counts its inventory lists.

use sinew_model::io::osim::load_osim;
use sinew_model::{ForceKind, JointKind};

fn all_osim(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n != "out") {
                all_osim(&p, out);
            }
        } else if p.extension().is_some_and(|x| x == "osim") {
            out.push(p);
        }
    }
}

#[test]
fn every_reference_model_loads() {
    let dir = sinew_model::reference::opensim_reference();
    let mut files = Vec::new();
    all_osim(&dir, &mut files);
    files.sort();
    assert!(files.len() >= 10, "expected the reference models, found {}", files.len());
    for f in &files {
        // OpenSim 4.6 itself refuses arm26.osim as a real Thelen2003Muscle (minimum_activation 0);
        // its tests load it with the class renamed to Thelen2003Muscle_Deprecated.
        if f.ends_with("arm26/arm26.osim") {
            let e = load_osim(f).unwrap_err().to_string();
            assert!(e.contains("arm26.osim:1122") && e.contains("minimum_activation"), "{e}");
            let opts = sinew_model::io::osim::LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) };
            let m = sinew_model::io::osim::load_osim_with(f, &opts).unwrap();
            assert_eq!(m.muscles().count(), 6);
            continue;
        }
        let m = load_osim(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(!m.bodies.is_empty(), "{}", f.display());
    }
}

#[test]
fn thoracoscapular_counts_match_inventory() {
    let dir = sinew_model::reference::opensim_reference();
    let m = load_osim(&dir.join("thoracoscapular/tsm_thoraxlocked.osim")).unwrap();
    assert_eq!(m.bodies.len(), 8); // ground + 7
    assert_eq!(m.coordinates.len(), 17);
    assert_eq!(m.constraints.len(), 1);
    assert_eq!(m.wrap_objects.len(), 10);
    assert_eq!(m.muscles().count(), 33);
    assert_eq!(m.joints.iter().filter(|j| matches!(j.kind, JointKind::Scapulothoracic { .. })).count(), 1);
    let moving = m
        .forces
        .iter()
        .filter_map(|f| f.kind.path())
        .flat_map(|p| p.points.iter())
        .filter(|p| matches!(p.kind, sinew_model::PathPointKind::Moving { .. }))
        .count();
    assert_eq!(moving, 5);
    let locked: Vec<&str> = m.coordinates.iter().filter(|c| c.locked).map(|c| c.name.as_str()).collect();
    assert!(locked.contains(&"ground_thorax_rot_x"));
}

#[test]
fn old_format_models_convert() {
    let dir = sinew_model::reference::opensim_reference();
    let m = load_osim(&dir.join("arm26/id_tool/arm26.osim")).unwrap();
    assert_eq!(m.document_version, 10901);
    assert_eq!(m.coordinates.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["r_shoulder_elev", "r_elbow_flex"]);
    assert_eq!(m.muscles().count(), 6);
    let walk = load_osim(&dir.join("wrapping/subject_walk_armless_18musc.osim")).unwrap();
    assert_eq!(walk.constraints.len(), 2);
    assert_eq!(walk.forces.iter().filter(|f| matches!(f.kind, ForceKind::CoordinateActuator { .. })).count(), 15);
    let springs = load_osim(&dir.join("wrapping/testGeometryPathWrapping_ShoulderWrappingWithPathSprings.osim")).unwrap();
    assert_eq!(springs.forces.iter().filter(|f| matches!(f.kind, ForceKind::PathSpring { .. })).count(), 103);
}

/// Every `.osim` of the opensim-models snapshot loads, with OpenSim 4.6's counts of bodies,
/// joints, coordinates, enforced constraints, muscles and forces by class (disabled forces
/// included, as OpenSim's ForceSet holds them). Reference: `crates/sinew-model/tests/data/model_counts.json`,
/// written by `scripts/make_model_counts_reference.py`.
#[test]
fn opensim_models_load_with_opensim_counts() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/model_counts.json")).expect("model_counts.json");
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let reference = reference.as_object().unwrap();
    let dir = sinew_model::reference::opensim_models();
    let mut files = Vec::new();
    all_osim(&dir, &mut files);
    files.sort();
    assert_eq!(files.len(), 50, "expected the 50 models of testdata/opensim-models");
    assert_eq!(reference.len(), files.len(), "reference and testdata list different models");
    let mut failures = Vec::new();
    let mut forces_checked = 0;
    for f in &files {
        let rel = f.strip_prefix(&dir).unwrap().to_string_lossy().replace('\\', "/");
        let r = reference.get(&rel).unwrap_or_else(|| panic!("{rel} is missing from model_counts.json"));
        let m = match load_osim(f) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{rel}: does not load: {e}"));
                continue;
            }
        };
        let count = |k: &str| r[k].as_u64().unwrap() as usize;
        let mut mine: std::collections::BTreeMap<String, usize> = Default::default();
        for force in &m.forces {
            *mine.entry(force.type_name.clone()).or_default() += 1;
        }
        let theirs: std::collections::BTreeMap<String, usize> =
            r["forces"].as_object().unwrap().iter().map(|(k, v)| (k.clone(), v.as_u64().unwrap() as usize)).collect();
        forces_checked += theirs.values().sum::<usize>();
        let checks = [
            ("bodies (without ground)", m.bodies.len() - 1, count("bodies")),
            ("joints", m.joints.len(), count("joints")),
            ("coordinates", m.coordinates.len(), count("coordinates")),
            ("enforced constraints", m.constraints.len(), count("constraints_enforced")),
            ("muscles", m.forces.iter().filter(|f| matches!(f.kind, ForceKind::Muscle { .. })).count(), count("muscles")),
            ("forces applying force", m.forces.iter().filter(|f| f.applies_force).count(), count("forces_applying")),
        ];
        for (what, a, b) in checks {
            if a != b {
                failures.push(format!("{rel}: {what}: sinew {a}, OpenSim {b}"));
            }
        }
        if mine != theirs {
            failures.push(format!("{rel}: forces by type: sinew {mine:?}, OpenSim {theirs:?}"));
        }
    }
    println!("{} models, {forces_checked} forces compared by type; {} mismatches", files.len(), failures.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
