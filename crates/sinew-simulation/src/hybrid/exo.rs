//! The exoskeleton file (TOML) of `sinew hybrid --exo`: straps and controllers between the
//! model's bodies and coordinates (the exoskeleton's segments and joints are bodies and joints
//! of the `.osim` model). Example:
//!
//! ```toml
//! [[strap]]
//! name = "thigh_strap"
//! human_body = "femur_r"          # strap frame
//! human_point_m = [0.0, -0.2, 0.06]
//! exo_body = "exo_thigh"
//! exo_point_m = [0.0, -0.2, 0.06]
//! stiffness_n_per_m = [1e4, 5e4, 1e4]   # along the human body's x, y, z (seed 003 Table 1)
//! damping_n_s_per_m = [100, 100, 100]
//!
//! [[controller]]
//! name = "hip_assist"
//! actuated_coordinate = "exo_hip"
//! max_torque_nm = 50
//! law = { kind = "assistance", coordinate = "hip_flexion_r", fraction = 0.3 }
//! # or { kind = "interference", strap = "thigh_strap", axis = 0, gain_m = 0.05 }
//! # or { kind = "pd", coordinate = "exo_hip", reference = 0.0, kp = 50, kd = 2 }
//! # or { kind = "profile", coordinate = "shoulder_elv", at = [-0.698, 0.0, 0.698], torque_nm = [0, 10, 0] }
//! ```

use super::controller::{ControlLaw, Controller};
use super::strap::Strap;
use super::Device;
use sinew_kinematics::Tree;
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use std::path::Path;

/// A bad exoskeleton file: the file and what is wrong (element named).
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct ExoError {
    /// File.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ExoFile {
    #[serde(default)]
    strap: Vec<StrapSpec>,
    #[serde(default)]
    controller: Vec<ControllerSpec>,
    // Ground contact (read by `contact::add_ground`).
    #[serde(default)]
    #[allow(dead_code)]
    ground: Option<toml::Value>,
    #[serde(default)]
    #[allow(dead_code)]
    contact: Option<toml::Value>,
    #[serde(default)]
    #[allow(dead_code)]
    contact_sphere: Vec<toml::Value>,
    #[serde(default)]
    #[allow(dead_code)]
    equivalent_force: Option<toml::Value>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct StrapSpec {
    name: String,
    human_body: String,
    human_point_m: [f64; 3],
    exo_body: String,
    exo_point_m: [f64; 3],
    stiffness_n_per_m: [f64; 3],
    damping_n_s_per_m: [f64; 3],
    #[serde(default)]
    rest_m: Option<[f64; 3]>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerSpec {
    name: String,
    actuated_coordinate: String,
    #[serde(default = "inf")]
    max_torque_nm: f64,
    law: LawSpec,
}

fn inf() -> f64 {
    f64::INFINITY
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "lowercase")]
enum LawSpec {
    Interference { strap: String, axis: usize, gain_m: f64 },
    Assistance { coordinate: String, fraction: f64 },
    Pd { coordinate: String, reference: f64, kp: f64, kd: f64 },
    Profile { coordinate: String, at: Vec<f64>, torque_nm: Vec<f64> },
}

/// Reads an exoskeleton file against the model.
pub fn read_exo(path: &Path, model: &Model, tree: &Tree) -> Result<Device, ExoError> {
    let err = |message: String| ExoError { file: path.display().to_string(), message };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let spec: ExoFile = toml::from_str(&text).map_err(|e| err(e.to_string()))?;
    let body = |what: &str, name: &str| model.body_id(name).map(|b| tree.node_of(b)).ok_or_else(|| err(format!("{what}: no body '{name}' in the model")));
    let coord = |what: &str, name: &str| model.coord_id(name).map(|c| c.idx()).ok_or_else(|| err(format!("{what}: no coordinate '{name}' in the model")));
    let finite = |what: &str, v: &[f64]| {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(err(format!("{what}: values must be finite")))
        }
    };
    let mut straps = Vec::new();
    for s in &spec.strap {
        let what = format!("strap '{}'", s.name);
        finite(&what, &s.human_point_m)?;
        finite(&what, &s.exo_point_m)?;
        finite(&what, &s.stiffness_n_per_m)?;
        finite(&what, &s.damping_n_s_per_m)?;
        if s.stiffness_n_per_m.iter().chain(&s.damping_n_s_per_m).any(|v| *v < 0.0) {
            return Err(err(format!("{what}: stiffness and damping must be >= 0")));
        }
        let v = |a: [f64; 3]| Vec3::new(a[0], a[1], a[2]);
        straps.push(Strap {
            name: s.name.clone(),
            node_a: body(&what, &s.human_body)?,
            point_in_a_m: v(s.human_point_m),
            node_b: body(&what, &s.exo_body)?,
            point_in_b_m: v(s.exo_point_m),
            stiffness_n_per_m: s.stiffness_n_per_m,
            damping_n_s_per_m: s.damping_n_s_per_m,
            rest_m: v(s.rest_m.unwrap_or([0.0; 3])),
        });
    }
    let mut controllers = Vec::new();
    for c in &spec.controller {
        let what = format!("controller '{}'", c.name);
        let law = match &c.law {
            LawSpec::Interference { strap, axis, gain_m } => {
                let Some(k) = spec.strap.iter().position(|s| &s.name == strap) else { return Err(err(format!("{what}: no strap '{strap}'"))) };
                if *axis > 2 {
                    return Err(err(format!("{what}: axis must be 0, 1 or 2, not {axis}")));
                }
                finite(&what, &[*gain_m])?;
                ControlLaw::InterferenceReduction { strap: k, axis: *axis, gain_m: *gain_m }
            }
            LawSpec::Assistance { coordinate, fraction } => {
                finite(&what, &[*fraction])?;
                ControlLaw::Assistance { coord: coord(&what, coordinate)?, fraction: *fraction }
            }
            LawSpec::Pd { coordinate, reference, kp, kd } => {
                finite(&what, &[*reference, *kp, *kd])?;
                ControlLaw::Pd { coord: coord(&what, coordinate)?, reference: *reference, kp: *kp, kd: *kd }
            }
            LawSpec::Profile { coordinate, at, torque_nm } => {
                finite(&what, at)?;
                finite(&what, torque_nm)?;
                if at.is_empty() || at.len() != torque_nm.len() || at.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(err(format!("{what}: 'at' must be increasing and as long as 'torque_nm' (got {} and {})", at.len(), torque_nm.len())));
                }
                ControlLaw::Profile { coord: coord(&what, coordinate)?, at: at.clone(), torque_nm: torque_nm.clone() }
            }
        };
        if c.max_torque_nm.is_nan() || c.max_torque_nm < 0.0 {
            return Err(err(format!("{what}: max_torque_nm must be >= 0")));
        }
        controllers.push(Controller { name: c.name.clone(), actuated_coord: coord(&what, &c.actuated_coordinate)?, law, max_torque_nm: c.max_torque_nm });
    }
    Ok(Device { straps, controllers })
}

/// Merges an `.osim` fragment (an OpenSim document whose `Model` holds a `BodySet`, a
/// `JointSet` and optionally a `ForceSet`, e.g. the exoskeleton's segments, its joints to
/// ground or to human bodies, and its actuators) into a model document's sets: the fragment's
/// objects are inserted as text at the end of the model's matching `<objects>`. The result is
/// parsed as one model, so names and sockets are checked by the model reader.
pub fn merge_osim_fragment(model_text: &str, model_file: &Path, fragment_text: &str, fragment_file: &Path) -> Result<String, ExoError> {
    let ferr = |m: String| ExoError { file: fragment_file.display().to_string(), message: m };
    let merr = |m: String| ExoError { file: model_file.display().to_string(), message: m };
    let frag = roxmltree::Document::parse(fragment_text).map_err(|e| ferr(e.to_string()))?;
    let model = roxmltree::Document::parse(model_text).map_err(|e| merr(e.to_string()))?;
    fn model_el<'a, 'i>(d: &'a roxmltree::Document<'i>) -> Option<roxmltree::Node<'a, 'i>> {
        d.root_element().children().find(|n| n.has_tag_name("Model"))
    }
    let Some(fm) = model_el(&frag) else { return Err(ferr("no <Model> element".into())) };
    let Some(mm) = model_el(&model) else { return Err(merr("no <Model> element".into())) };
    // Replacements (start, end, text) in the model text.
    let mut ops: Vec<(usize, usize, String)> = Vec::new();
    let mut found = 0;
    for set in ["BodySet", "JointSet", "ForceSet"] {
        let Some(fs) = fm.children().find(|n| n.has_tag_name(set)) else { continue };
        let Some(fo) = fs.children().find(|n| n.has_tag_name("objects")) else {
            return Err(ferr(format!("line {}: <{set}> has no <objects>", frag.text_pos_at(fs.range().start).row)));
        };
        let items: Vec<roxmltree::Node> = fo.children().filter(|n| n.is_element()).collect();
        if items.is_empty() {
            continue;
        }
        found += items.len();
        let text: String = items.iter().map(|n| format!("\n{}", &fragment_text[n.range()])).collect();
        let Some(ms) = mm.children().find(|n| n.has_tag_name(set)) else { return Err(merr(format!("the model has no <{set}> to add the fragment's to"))) };
        let Some(mo) = ms.children().find(|n| n.has_tag_name("objects")) else { return Err(merr(format!("<{set}> has no <objects>"))) };
        let r = mo.range();
        let inner = &model_text[r.clone()];
        match inner.rfind("</objects>") {
            Some(k) => ops.push((r.start + k, r.start + k, text)),
            // <objects /> : replaced by an open/close pair.
            None => ops.push((r.start, r.end, format!("<objects>{text}\n</objects>"))),
        }
    }
    if found == 0 {
        return Err(ferr("no bodies, joints or forces to add".into()));
    }
    let mut out = model_text.to_string();
    ops.sort_by_key(|o| std::cmp::Reverse(o.0));
    for (a, b, t) in ops {
        out.replace_range(a..b, &t);
    }
    Ok(out)
}
