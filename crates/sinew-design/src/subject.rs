//! `[[subject]]`: the study's model scaled in memory to a subject, as OpenSim's ModelScaler
//! scales it (`sinew_analyses::scale::scale_model`: frames, paths, wraps, markers, masses and
//! inertias, the muscles' optimal fiber and tendon slack lengths), from manual per-body factors
//! (`[subject.scale]`) and measured segment lengths (`[[subject.segment]]`: the uniform factor
//! `length_m / model length` of the listed bodies, the model length being the distance between
//! two joint centres or markers in the default pose). Segments are applied after the manual
//! factors (as `scaling_order = manualScale measurements`).
//!
//! A study with subjects runs once per subject ([`crate::study::Study::load_subjects_with`]).

use serde::Deserialize;
use sinew_analyses::scale::{scale_model, ScaleFactors};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use std::collections::BTreeMap;
use toml::Spanned;

/// `[[subject]]` as read.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectSpec {
    /// Subject name (its output folder).
    pub name: Spanned<String>,
    /// Total mass of the scaled model, kg (every mass and inertia rescaled to it); absent: the
    /// masses scale with the bodies (or stay, with `preserve_mass_distribution`).
    pub mass_kg: Option<Spanned<f64>>,
    /// OpenSim's `preserve_mass_distribution` (default true: masses are not scaled by volume).
    #[serde(default = "yes")]
    pub preserve_mass_distribution: bool,
    /// Manual factors per body: `body = [sx, sy, sz]`.
    #[serde(default)]
    pub scale: BTreeMap<String, Spanned<[f64; 3]>>,
    /// Measured segment lengths.
    #[serde(default)]
    pub segment: Vec<Spanned<SegmentSpec>>,
}

fn yes() -> bool {
    true
}

/// `[[subject.segment]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Bodies scaled (uniformly) by this segment's factor.
    pub bodies: Vec<String>,
    /// Measured length, m.
    pub length_m: f64,
    /// Two joints (their centres) or markers whose distance in the default pose is the model's length.
    pub between: [String; 2],
}

/// A landmark's ground position in the default pose: a joint centre or a marker.
fn landmark(model: &Model, tree: &Tree, kin: &KinematicsData, name: &str) -> Option<Vec3> {
    if let Some(j) = model.joint_id(name) {
        let j = &model.joints[j.idx()];
        return Some(kin.station_in_ground(tree.node_of(j.child), &j.child_frame.translation_m));
    }
    model.markers.iter().find(|m| m.name == name).map(|m| kin.station_in_ground(tree.node_of(m.body), &m.location_m))
}

/// Scales `model` to `subject`; each problem is `(span, message)` for the checker.
pub fn apply_subject(model: &mut Model, subject: &SubjectSpec) -> Result<ScaleFactors, Vec<(std::ops::Range<usize>, String)>> {
    let mut problems = Vec::new();
    let name = subject.name.get_ref();
    let mut per_body = vec![Vec3::repeat(1.0); model.bodies.len()];
    for (body, f) in &subject.scale {
        let v = f.get_ref();
        match model.body_id(body) {
            _ if !v.iter().all(|x| x.is_finite() && *x > 0.0) => {
                problems.push((f.span(), format!("subject '{name}': scale factors of '{body}' must be finite and > 0")))
            }
            Some(b) if b.0 > 0 => per_body[b.idx()] = Vec3::new(v[0], v[1], v[2]),
            _ => problems.push((f.span(), format!("subject '{name}': the model has no body '{body}'"))),
        }
    }
    let tree = Tree::new(model);
    let mut kin = KinematicsData::new(&tree);
    kin.update_positions(&tree, &model.default_q());
    for s in &subject.segment {
        let seg = s.get_ref();
        let ends: Vec<Option<Vec3>> = seg.between.iter().map(|n| landmark(model, &tree, &kin, n)).collect();
        let (Some(a), Some(b)) = (ends[0], ends[1]) else {
            let missing: Vec<&str> = seg.between.iter().zip(&ends).filter(|(_, e)| e.is_none()).map(|(n, _)| n.as_str()).collect();
            problems.push((
                s.span(),
                format!("subject '{name}': segment between '{}': no joint or marker named {}", seg.between.join("' and '"), missing.join(", ")),
            ));
            continue;
        };
        let model_m = (a - b).norm();
        if !(seg.length_m.is_finite() && seg.length_m > 0.0 && model_m > 0.0) {
            problems.push((s.span(), format!("subject '{name}': segment length_m must be > 0 and its landmarks distinct (model length {model_m} m)")));
            continue;
        }
        for body in &seg.bodies {
            match model.body_id(body) {
                Some(b) if b.0 > 0 => per_body[b.idx()] = Vec3::repeat(seg.length_m / model_m),
                _ => problems.push((s.span(), format!("subject '{name}': the model has no body '{body}'"))),
            }
        }
    }
    if let Some(m) = &subject.mass_kg {
        if !(m.get_ref().is_finite() && *m.get_ref() > 0.0) {
            problems.push((m.span(), format!("subject '{name}': mass_kg must be > 0")));
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let factors = ScaleFactors { per_body, measurements: Vec::new() };
    let mass = subject.mass_kg.as_ref().map(|m| *m.get_ref()).unwrap_or(-1.0);
    scale_model(model, &factors, subject.preserve_mass_distribution, mass).map_err(|e| vec![(subject.name.span(), format!("subject '{name}': {e}"))])?;
    Ok(factors)
}

/// One subject's evaluated designs: `(design id, score, failed frames)`.
pub type SubjectScores = (String, Vec<(usize, f64, usize)>);

/// The design that is best in the worst case over the subjects: among the design ids evaluated
/// on every subject with no failed frame and a finite score, the lowest maximum score; returns
/// `(id, worst score, the subject where it is worst)`. (Ids are comparable across subjects for
/// grid searches and fixed designs; a genetic or CMA-ES search samples each subject anew.)
pub fn robust_design(scores: &[SubjectScores]) -> Option<(usize, f64, String)> {
    let first = scores.first()?;
    let mut best: Option<(usize, f64, String)> = None;
    for &(id, _, _) in &first.1 {
        let mut worst = (f64::NEG_INFINITY, String::new());
        let mut ok = true;
        for (name, rows) in scores {
            match rows.iter().find(|r| r.0 == id) {
                Some(&(_, s, 0)) if s.is_finite() => {
                    if s > worst.0 {
                        worst = (s, name.clone());
                    }
                }
                _ => ok = false,
            }
        }
        if ok && best.as_ref().is_none_or(|b| worst.0 < b.1) {
            best = Some((id, worst.0, worst.1));
        }
    }
    best
}
