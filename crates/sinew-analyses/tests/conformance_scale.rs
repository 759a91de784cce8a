//! ScaleTool against OpenSim 4.6 on the opensim-models Scale setups (gait2354, gait2392, Hamner,
//! Rajagopal). References: `scripts/make_scale_reference.py` (cases in
//! `tests/data/scale/cases.tsv`: gait2392's setup names a model opensim-models does not ship,
//! `gait2392_thelen2003muscle.osim` is used; Hamner's model is Unassigned, the pipeline's model is
//! used; Rajagopal's `generic_unscaled.osim` is `Rajagopal2016.osim`; gait2354_volume is the gait2354
//! setup with preserve_mass_distribution false and non-uniform manual factors).
//!
//! Tolerances: measurement scale factors 1e-12 (relative); the scale set as printed (6 digits)
//! 5e-6 relative; body masses and inertias 1e-9 (relative to max(1, |value|)); optimal fiber and
//! tendon slack lengths 1e-9 m; geometry (mass centres, joint frames, path points, wrap objects,
//! markers after scaling) 1e-9 m. MarkerPlacer: marker locations after placement 1e-6 m given
//! OpenSim's static pose (its placer's steps through the API with the IK at accuracy 1e-10;
//! 4.6's own placer stops at 1e-4, up to 6e-3 rad from the optimum); the static pose's IK
//! objective not above OpenSim's (relative 1e-9), for every case. The written model, read again,
//! equals the in-memory scaled model exactly.
//!
//! Rajagopal: sinew's placer IK ends at objective 3.249024e-4, below the reference pose's 3.261577e-4
//! (which is not stationary: sinew's IK started from it descends to the same pose, objective equal
//! to 1e-15). The reference stops on a nearly flat valley of the right forearm (pro_sup_r 0.526 rad
//! there, 0 at the bound in the minimum; arm_rot_r 0.048 rad apart), so sinew's own placement is
//! 6.4e-3 m from OpenSim's tight one; the must-show 1e-6 m is checked at OpenSim's pose, and sinew's
//! own placement against the placement at the minimum sinew's IK reaches when started from
//! OpenSim's pose (every case: the same pose within 1e-6, markers within 1e-6 m).

use sinew_analyses::scale::{run_scale_tool, ScaleRunOptions, ScaleSetup};
use sinew_analyses::setup::ToolSetup;
use sinew_model::model::*;
use sinew_model::reference::opensim_models;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scale")
}

struct Case {
    name: String,
    setup: PathBuf,
    model: PathBuf,
}

/// The cases, each staged as the script stages it: the setup (with the case's edits) and the
/// files it reads copied into a temporary folder in the setup's own layout.
fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(data_dir().join("cases.tsv")).expect("cases.tsv");
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let src = opensim_models().join(f[1]);
            let stage = std::env::temp_dir().join(format!("sinew_scale_conf_{}_{}", f[0], std::process::id())).join("a/b");
            let _ = std::fs::remove_dir_all(stage.parent().unwrap());
            std::fs::create_dir_all(&stage).unwrap();
            let mut setup = std::fs::read_to_string(&src).unwrap();
            for e in f.get(4).map(|e| e.split(';').collect::<Vec<_>>()).unwrap_or_default() {
                let (old, new) = e.split_once("=>").expect("OLD=>NEW");
                assert!(setup.contains(old), "{}: edit target not in the setup: {old}", f[0]);
                setup = setup.replacen(old, new, 1);
            }
            let staged = stage.join(src.file_name().unwrap());
            std::fs::write(&staged, setup).unwrap();
            for file in f[3].split(',').filter(|s| !s.is_empty()) {
                let to = stage.join(file);
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                std::fs::copy(src.parent().unwrap().join(file), &to).unwrap_or_else(|e| panic!("{file}: {e}"));
            }
            Case { name: f[0].into(), setup: staged, model: opensim_models().join(f[2]) }
        })
        .collect()
}

/// A reference row: key, numbers, extra text fields.
type Row = (String, Vec<f64>, Vec<String>);

/// Reference rows by kind.
fn reference(case: &str) -> HashMap<String, Vec<Row>> {
    let text = std::fs::read_to_string(data_dir().join(format!("{case}.tsv"))).unwrap_or_else(|e| panic!("{case}.tsv: {e}"));
    let mut out: HashMap<String, Vec<_>> = HashMap::new();
    for l in text.lines() {
        let f: Vec<&str> = l.split('\t').collect();
        let (nums, words): (Vec<&str>, Vec<&str>) = f[2..].iter().partition(|s| s.parse::<f64>().is_ok());
        out.entry(f[0].to_string()).or_default().push((
            f[1].to_string(),
            nums.iter().map(|s| s.parse().unwrap()).collect(),
            words.iter().map(|s| s.to_string()).collect(),
        ));
    }
    out
}

fn setup_of(path: &Path) -> ScaleSetup {
    match ToolSetup::read(path).unwrap_or_else(|e| panic!("{e}")) {
        ToolSetup::Scale(s) => s,
        _ => panic!("not a ScaleTool setup"),
    }
}

#[derive(Default)]
struct Max(HashMap<&'static str, f64>);
impl Max {
    fn put(&mut self, k: &'static str, v: f64) {
        let e = self.0.entry(k).or_insert(0.0);
        assert!(!v.is_nan(), "{k}: NaN");
        *e = e.max(v);
    }
}

fn inertia6(b: &Body) -> [f64; 6] {
    let i = &b.inertia_com_kgm2;
    [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]]
}

fn path_of<'a>(m: &'a Model, force: &str) -> &'a GeometryPath {
    m.forces[m.force_id(force).unwrap_or_else(|| panic!("no force {force}")).idx()].kind.path().unwrap()
}

#[test]
fn scale_tool_matches_opensim_4_6() {
    let mut all = Max::default();
    for case in cases() {
        let setup = setup_of(&case.setup);
        let out = run_scale_tool(&setup, &ScaleRunOptions { model_file: Some(case.model.clone()), ..Default::default() })
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        let r = reference(&case.name);
        let m = &out.scaled;
        let f = out.factors.as_ref().expect("factors");
        let mut mx = Max::default();
        // Measurement factors (log precision) and the scale set (file precision).
        let refs = &r["measurement"];
        assert_eq!(refs.len(), f.measurements.len(), "{}: number of measurements", case.name);
        for ((name, v, _), got) in refs.iter().zip(&f.measurements) {
            assert_eq!(name, &got.name);
            mx.put("scale factor (rel)", ((got.factor - v[0]) / v[0]).abs());
        }
        for (seg, v, _) in &r["scale"] {
            if let Some(b) = m.body_id(seg) {
                for k in 0..3 {
                    let d = ((f.per_body[b.idx()][k] - v[k]) / v[k]).abs();
                    assert!(d < 5e-6, "{}: scale set {seg}[{k}]: sinew {} OpenSim file {}", case.name, f.per_body[b.idx()][k], v[k]);
                }
            }
        }
        for (body, v, _) in &r["body"] {
            let b = &m.bodies[m.body_id(body).unwrap().idx()];
            mx.put("mass (rel)", (b.mass_kg - v[0]).abs() / v[0].abs().max(1.0));
            for k in 0..3 {
                mx.put("mass centre m", (b.mass_center_m[k] - v[1 + k]).abs());
            }
            for (k, x) in inertia6(b).iter().enumerate() {
                mx.put("inertia (rel)", (x - v[4 + k]).abs() / v[4 + k].abs().max(1.0));
            }
        }
        for (key, v, _) in &r["frame"] {
            let (joint, which) = key.split_once('/').unwrap();
            let j = &m.joints[m.joint_id(joint).unwrap().idx()];
            let t = if which == "parent" { j.parent_frame.translation_m } else { j.child_frame.translation_m };
            for k in 0..3 {
                mx.put("joint frame m", (t[k] - v[k]).abs());
            }
        }
        for (key, v, _) in r.get("point").into_iter().flatten() {
            let (force, point) = key.split_once('/').unwrap();
            let p = path_of(m, force).points.iter().find(|p| p.name == point).unwrap();
            let (PathPointKind::Fixed { location_m } | PathPointKind::Conditional { location_m, .. }) = &p.kind else { panic!("{key} is moving") };
            for k in 0..3 {
                mx.put("path point m", (location_m[k] - v[k]).abs());
            }
        }
        for (key, v, _) in r.get("wrap").into_iter().flatten() {
            let (body, name) = key.split_once('/').unwrap();
            let b = m.body_id(body).unwrap();
            let w = m.wrap_objects.iter().find(|w| w.body == b && w.name == name).unwrap();
            for k in 0..3 {
                mx.put("wrap translation m", (w.frame_in_body.translation_m[k] - v[k]).abs());
            }
            let dims: Vec<f64> = match w.shape {
                WrapShape::Cylinder { radius_m, length_m } => vec![radius_m, length_m],
                WrapShape::Ellipsoid { dimensions_m } => dimensions_m.iter().copied().collect(),
                WrapShape::Sphere { radius_m } => vec![radius_m],
                WrapShape::Torus { inner_radius_m, outer_radius_m } => vec![inner_radius_m, outer_radius_m],
            };
            assert_eq!(dims.len(), v.len() - 3, "{key}");
            for (d, x) in dims.iter().zip(&v[3..]) {
                mx.put("wrap size m", (d - x).abs());
            }
        }
        for (name, v, _) in &r["muscle"] {
            let ForceKind::Muscle { params, .. } = &m.forces[m.force_id(name).unwrap().idx()].kind else { panic!() };
            mx.put("optimal fiber length m", (params.optimal_fiber_length_m - v[0]).abs());
            mx.put("tendon slack length m", (params.tendon_slack_length_m - v[1]).abs());
        }
        let scaled_markers = &r["marker_scaled"];
        assert_eq!(scaled_markers.len(), m.markers.len(), "{}: marker count after scaling", case.name);
        for ((name, v, w), mk) in scaled_markers.iter().zip(&m.markers) {
            assert_eq!(name, &mk.name, "{}: marker order", case.name);
            assert_eq!(w[0], m.bodies[mk.body.idx()].name, "{}: body of marker {name}", case.name);
            for k in 0..3 {
                mx.put("marker (scaled) m", (mk.location_m[k] - v[k]).abs());
            }
        }
        // The written document, read again, is the in-memory model.
        let again = sinew_model::io::osim::parse_osim(&out.scaled_text, &case.model).unwrap_or_else(|e| panic!("{}: re-read: {e}", case.name));
        assert_models_equal(m, &again, &case.name);
        // MarkerPlacer. (1) Its marker moves, given OpenSim's static pose (its placer's steps with the
        // IK at accuracy 1e-10): the must-show 1e-6 m. (2) Its IK: the objective at sinew's pose is
        // not above the objective at OpenSim's pose. (3) Reported: sinew's own placement against
        // OpenSim's tight one and against 4.6's own placer output (IK at accuracy 1e-4).
        let (pm, ptext, placement) = out.placed.as_ref().expect("placer");
        let pl = setup.placer.as_ref().unwrap();
        let trial = sinew_model::io::trc::MarkerTrajectories::read(pl.marker_file.as_ref().unwrap()).unwrap();
        let mut at_os = out.scaled.clone();
        let mut q_os = vec![f64::NAN; at_os.nq()];
        for (name, v, _) in &r["coord_tight"] {
            q_os[at_os.coord_id(name).unwrap().idx()] = v[0];
        }
        let cost_os = sinew_analyses::scale::place_markers_at_pose(&mut at_os, &out.generic.marker_fixed, pl, &setup.file, &trial, &q_os).unwrap();
        let tight = &r["marker_tight"];
        assert_eq!(tight.len(), at_os.markers.len(), "{}: markers after placement", case.name);
        for ((name, v, w), mk) in tight.iter().zip(&at_os.markers) {
            assert_eq!(name, &mk.name, "{}: marker order after placement", case.name);
            assert_eq!(w[0], at_os.bodies[mk.body.idx()].name, "{}: body of {name}", case.name);
            for k in 0..3 {
                mx.put("marker placed at OpenSim's pose m", (mk.location_m[k] - v[k]).abs());
            }
        }
        let (mut own_vs_tight, mut q_vs_tight, mut own_vs_default) = (0.0f64, 0.0f64, 0.0f64);
        for (((name, v, _), mk), (_, d, _)) in tight.iter().zip(&pm.markers).zip(&r["marker"]) {
            assert_eq!(name, &mk.name);
            for k in 0..3 {
                own_vs_tight = own_vs_tight.max((mk.location_m[k] - v[k]).abs());
                own_vs_default = own_vs_default.max((mk.location_m[k] - d[k]).abs());
            }
        }
        for (name, v, _) in &r["coord_tight"] {
            q_vs_tight = q_vs_tight.max((placement.q[pm.coord_id(name).unwrap().idx()] - v[0]).abs());
        }
        println!(
            "  placer IK objective: sinew {:.12e}, at OpenSim's pose {cost_os:.12e} ({} iterations, converged {}); sinew's placement vs OpenSim tight: markers {own_vs_tight:.3e} m, pose {q_vs_tight:.3e}; vs 4.6's placer output (accuracy 1e-4): markers {own_vs_default:.3e} m",
            placement.cost, placement.iterations, placement.converged
        );
        assert!(placement.cost <= cost_os * (1.0 + 1e-9), "{}: sinew's static pose objective {} above OpenSim's {cost_os}", case.name, placement.cost);
        // (4) sinew's IK started from OpenSim's pose: whether that pose is a minimum, and whether
        // the minimum below it is the one sinew reaches from the default pose.
        let mut from_os_model = out.scaled.clone();
        let from_os = sinew_analyses::scale::place_markers_from(
            &mut from_os_model,
            &out.generic.marker_fixed,
            pl,
            &setup.file,
            &trial,
            &sinew_analyses::scale::PlacerOptions::default(),
            &q_os,
        )
        .unwrap();
        let dq = from_os.q.iter().zip(&placement.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let moved = from_os.q.iter().zip(&q_os).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!(
            "  started from OpenSim's pose: objective {:.12e} ({} iterations), moved {moved:.3e} from it; vs sinew from the default pose: objective {:+.3e} relative, pose {dq:.3e}",
            from_os.cost,
            from_os.iterations,
            (from_os.cost - placement.cost) / placement.cost
        );
        assert!(from_os.cost <= cost_os * (1.0 + 1e-12), "{}: the IK rose from OpenSim's pose", case.name);
        assert!(placement.cost <= from_os.cost * (1.0 + 1e-9), "{}: from the default pose sinew stops above the minimum below OpenSim's pose", case.name);
        assert!(dq < 1e-6, "{}: the minimum below OpenSim's pose is {dq} from sinew's", case.name);
        for (a, b) in from_os_model.markers.iter().zip(&pm.markers) {
            for k in 0..3 {
                mx.put("marker placed, minimum below OpenSim's pose m", (a.location_m[k] - b.location_m[k]).abs());
            }
        }
        let again = sinew_model::io::osim::parse_osim(ptext, &case.model).unwrap_or_else(|e| panic!("{}: re-read placed: {e}", case.name));
        assert_models_equal(pm, &again, &case.name);
        println!("{}:", case.name);
        let mut keys: Vec<_> = mx.0.iter().collect();
        keys.sort_by(|a, b| a.0.cmp(b.0));
        for (k, v) in keys {
            println!("  {k:28} max {v:.3e}");
            all.put(k, *v);
        }
    }
    let tol: &[(&str, f64)] = &[
        ("scale factor (rel)", 1e-12),
        ("mass (rel)", 1e-9),
        ("inertia (rel)", 1e-9),
        ("optimal fiber length m", 1e-9),
        ("tendon slack length m", 1e-9),
        ("mass centre m", 1e-9),
        ("joint frame m", 1e-9),
        ("path point m", 1e-9),
        ("wrap translation m", 1e-9),
        ("wrap size m", 1e-9),
        ("marker (scaled) m", 1e-9),
        ("marker placed at OpenSim's pose m", 1e-6),
        ("marker placed, minimum below OpenSim's pose m", 1e-6),
    ];
    for (k, t) in tol {
        let v = all.0.get(k).copied().unwrap_or_else(|| panic!("{k} never measured"));
        assert!(v <= *t, "{k}: max {v:e} > {t:e}");
    }
}

/// Every number the scaler changes, compared exactly.
fn assert_models_equal(a: &Model, b: &Model, case: &str) {
    for (x, y) in a.bodies.iter().zip(&b.bodies) {
        assert_eq!((x.mass_kg, x.mass_center_m, inertia6(x)), (y.mass_kg, y.mass_center_m, inertia6(y)), "{case}: body {}", x.name);
    }
    for (x, y) in a.joints.iter().zip(&b.joints) {
        assert_eq!(x.parent_frame.translation_m, y.parent_frame.translation_m, "{case}: joint {}", x.name);
        assert_eq!(x.child_frame.translation_m, y.child_frame.translation_m, "{case}: joint {}", x.name);
        if let (JointKind::Custom(p), JointKind::Custom(q)) = (&x.kind, &y.kind) {
            for (u, v) in p.axes.iter().zip(&q.axes) {
                assert_eq!(format!("{:?}", u.function), format!("{:?}", v.function), "{case}: joint {}", x.name);
            }
        }
    }
    for (x, y) in a.constraints.iter().zip(&b.constraints) {
        assert_eq!(format!("{x:?}"), format!("{y:?}"), "{case}: constraint");
    }
    for (x, y) in a.wrap_objects.iter().zip(&b.wrap_objects) {
        assert_eq!((x.frame_in_body.translation_m, x.shape), (y.frame_in_body.translation_m, y.shape), "{case}: wrap {}", x.name);
    }
    for (x, y) in a.forces.iter().zip(&b.forces) {
        assert_eq!(format!("{:?}", x.kind), format!("{:?}", y.kind), "{case}: force {}", x.name);
    }
    assert_eq!(a.markers.len(), b.markers.len(), "{case}: markers");
    for (x, y) in a.markers.iter().zip(&b.markers) {
        assert_eq!((&x.name, x.body, x.location_m), (&y.name, y.body, y.location_m), "{case}: marker");
    }
}
