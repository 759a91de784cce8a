//! Conformance of the muscle force laws with OpenSim 4.6.
//!
//! `tests/data/muscle_reference.json` is written by `scripts/make_muscle_reference.py`
//! (`pip install opensim==4.6`): for every case, one muscle element as XML (synthetic
//! muscles on a slider model, and muscles of arm26 / subject_walk_armless with the class
//! renames of the OpenSim tests) and OpenSim's `calcInextensibleTendonActiveFiberForce(s, a)`
//! over a grid of (L, L-dot); for rigid-tendon Millard and RigidTendonMuscle cases also the
//! MuscleAnalysis-style fibre state. Here each element is parsed with
//! `sinew_model::parse_muscle`, compiled, and evaluated at the recorded L and L-dot.

use serde_json::Value;
use sinew_dynamics::muscle::CompiledMuscle;
use sinew_model::parse_muscle;

fn reference() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/muscle_reference.json");
    let text = std::fs::read_to_string(path).expect("muscle_reference.json (run scripts/make_muscle_reference.py)");
    serde_json::from_str(&text).expect("valid JSON")
}

fn compile(case: &Value) -> CompiledMuscle {
    let version = case["document_version"].as_u64().unwrap() as u32;
    let type_name = case["type"].as_str().unwrap();
    let defaults = case["defaults_xml"].as_str().map(|d| format!("<defaults>{d}</defaults>")).unwrap_or_default();
    let xml = format!(
        "<OpenSimDocument Version=\"{version}\"><Model name=\"ref\">{defaults}<ForceSet><objects>{}</objects></ForceSet></Model></OpenSimDocument>",
        case["muscle_xml"].as_str().unwrap()
    );
    let doc = roxmltree::Document::parse(&xml).expect("case XML");
    let node = doc.descendants().find(|n| n.is_element() && n.parent().is_some_and(|p| p.tag_name().name() == "objects")).unwrap();
    let params = parse_muscle(node, type_name, version).unwrap_or_else(|e| panic!("{}: {} {}", case["name"], e.element, e.message));
    let m = CompiledMuscle::new(&params);
    assert_eq!(m.type_name(), type_name);
    m
}

fn nums(row: &Value) -> Vec<f64> {
    row.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

/// Per-class maxima of |Δ| (N) and of |Δ| / max(|F|, 1 N).
#[derive(Default, Debug)]
struct Stats {
    n: usize,
    max_abs: f64,
    max_rel: f64,
    worst: String,
}

impl Stats {
    fn add(&mut self, ours: f64, theirs: f64, what: impl FnOnce() -> String) {
        let d = (ours - theirs).abs();
        let rel = d / theirs.abs().max(1.0);
        self.n += 1;
        if d > self.max_abs {
            self.max_abs = d;
        }
        if rel > self.max_rel {
            self.max_rel = rel;
            self.worst = what();
        }
    }
}

#[test]
fn force_per_activation_matches_opensim() {
    let r = reference();
    let mut by_class: std::collections::BTreeMap<String, Stats> = Default::default();
    for case in r["cases"].as_array().unwrap() {
        let m = compile(case);
        let name = case["name"].as_str().unwrap();
        let acts = nums(&case["activations"]);
        let stats = by_class.entry(case["type"].as_str().unwrap().to_string()).or_default();
        for row in case["points"].as_array().unwrap() {
            let row = nums(row);
            let (l, v) = (row[0], row[1]);
            for (k, &a) in acts.iter().enumerate() {
                let theirs = row[2 + k];
                let ours = m.active_fiber_force_along_tendon(l, v, a);
                stats.add(ours, theirs, || format!("{name}: L={l} Ldot={v} a={a}: ours {ours} OpenSim {theirs}"));
            }
        }
    }
    eprintln!("calcInextensibleTendonActiveFiberForce vs OpenSim 4.6:");
    for (class, s) in &by_class {
        eprintln!("  {class:32} {:5} values  max |Δ| {:.3e} N  max |Δ|/max(|F|,1N) {:.3e}  ({})", s.n, s.max_abs, s.max_rel, s.worst);
    }
    for (class, s) in &by_class {
        // Targets: 1e-9 relative for all classes (Thelen reproduces OpenSim's Newton steps;
        // the brief's looser Thelen target was 3e-3 N).
        assert!(s.max_rel <= 1e-9, "{class}: {}", s.worst);
        if class.starts_with("Thelen2003Muscle") {
            assert!(s.max_abs <= 3e-3, "{class}: {}", s.worst);
        }
    }
}

/// The exact closed-form Thelen f-v inverse differs from OpenSim's Newton result by at most
/// the Newton tolerance (primer: ≤ 3e-3 N).
#[test]
fn thelen_closed_form_is_within_newton_tolerance() {
    use sinew_dynamics::muscle::{MuscleOptions, ThelenForceVelocity};
    let r = reference();
    let mut s = Stats::default();
    for case in r["cases"].as_array().unwrap() {
        if case["type"] != "Thelen2003Muscle" {
            continue;
        }
        let version = case["document_version"].as_u64().unwrap() as u32;
        let xml = format!(
            "<OpenSimDocument Version=\"{version}\"><Model><ForceSet><objects>{}</objects></ForceSet></Model></OpenSimDocument>",
            case["muscle_xml"].as_str().unwrap()
        );
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let node = doc.descendants().find(|n| n.is_element() && n.parent().is_some_and(|p| p.tag_name().name() == "objects")).unwrap();
        let params = parse_muscle(node, "Thelen2003Muscle", version).unwrap();
        let opts = MuscleOptions { thelen_force_velocity: ThelenForceVelocity::ClosedForm, ..Default::default() };
        let m = CompiledMuscle::with_options(&params, opts);
        let acts = nums(&case["activations"]);
        for row in case["points"].as_array().unwrap() {
            let row = nums(row);
            for (k, &a) in acts.iter().enumerate() {
                let ours = m.active_fiber_force_along_tendon(row[0], row[1], a);
                s.add(ours, row[2 + k], || format!("{}: L={} Ldot={} a={a}", case["name"], row[0], row[1]));
            }
        }
    }
    eprintln!("Thelen closed-form f-v vs OpenSim Newton: {} values, max |Δ| {:.3e} N, max rel {:.3e} ({})", s.n, s.max_abs, s.max_rel, s.worst);
    assert!(s.n > 0 && s.max_abs <= 3e-3, "{}", s.worst);
}

#[test]
fn rigid_tendon_state_matches_opensim() {
    let r = reference();
    let columns =
        ["fiber_length", "pennation_angle", "tendon_length", "fiber_velocity", "active_fiber_force", "passive_fiber_force", "fiber_force", "tendon_force"];
    let mut stats: Vec<Stats> = columns.iter().map(|_| Stats::default()).collect();
    let mut rows = 0;
    for case in r["cases"].as_array().unwrap() {
        let Some(states) = case["states"].as_array() else { continue };
        let m = compile(case);
        let name = case["name"].as_str().unwrap();
        for row in states {
            let x = nums(row);
            let s = m.rigid_tendon_state(x[0], x[1], x[2]);
            let ours = [
                s.fiber_length_m,
                s.pennation_angle_rad,
                s.tendon_length_m,
                s.fiber_velocity_mps,
                s.active_fiber_force_n,
                s.passive_fiber_force_n,
                s.fiber_force_n,
                s.tendon_force_n,
            ];
            for (k, st) in stats.iter_mut().enumerate() {
                st.add(ours[k], x[3 + k], || format!("{name}: L={} Ldot={} a={}: {} ours {} OpenSim {}", x[0], x[1], x[2], columns[k], ours[k], x[3 + k]));
            }
            rows += 1;
        }
    }
    assert!(rows > 0);
    eprintln!("rigid_tendon_state vs OpenSim 4.6 ({rows} states, Millard rigid tendon and RigidTendonMuscle):");
    for (c, s) in columns.iter().zip(&stats) {
        eprintln!("  {c:22} max |Δ| {:.3e}  max rel {:.3e}", s.max_abs, s.max_rel);
    }
    for s in &stats {
        assert!(s.max_rel <= 1e-9, "{}", s.worst);
    }
}
