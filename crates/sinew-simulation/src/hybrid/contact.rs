//! Ground contact for hybrid runs without measured ground reactions (seed 003, issue 14 item 4),
//! declared in the exoskeleton TOML that `sinew hybrid --exo` reads:
//!
//! ```toml
//! ground = "spheres"                 # or "equivalent_force" (see `equivalent_force`)
//!
//! [contact]                          # the ground half-space and the force law
//! law = "smooth_sphere_half_space"   # or "hunt_crossley"
//! ground_height_m = 0.0              # plane y = h of ground, solid below
//! stiffness_pa = 1e6                 # defaults of every sphere (each may override)
//! dissipation_s_per_m = 2.0
//!
//! [[contact_sphere]]
//! name = "heel_r"
//! body = "calcn_r"
//! centre_m = [0.031, 0.01, -0.005]   # in the body frame
//! radius_m = 0.032
//! ```
//!
//! Each sphere becomes one force element of the model (a `HuntCrossleyForce` with the ground
//! half-space and the sphere, or a `SmoothSphereHalfSpaceForce`), added before the model is
//! compiled, so the existing force laws (`sinew_dynamics::force::hunt_crossley`,
//! `smooth_sphere_half_space`) act in the hybrid loop as every state force does: in the known
//! generalized forces of the prescribed coordinates' requirement and in the free coordinates'
//! dynamics (and in `Simulator::derivatives` when every coordinate is free). Contact elements
//! already in the `.osim` (ContactSphere, HuntCrossleyForce, SmoothSphereHalfSpaceForce) act the
//! same way without any TOML.

use super::equivalent_force::{self, EquivalentForceSpec};
use serde::Deserialize;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_model::math::spatial::{Mat3, Transform, Vec3};
use sinew_model::{BodyId, ContactForceParams, ContactShape, ContactSurface, Force, ForceKind, Model, SmoothSphereHalfSpaceParams};
use std::path::Path;
use toml::Spanned;

/// A bad ground/contact declaration: file, 1-based line, the element and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{file}:{line}: {element}: {message}")]
pub struct ContactError {
    /// File.
    pub file: String,
    /// Line of the element (1-based; 0 when the whole file is meant).
    pub line: usize,
    /// The element (`contact_sphere 'heel_r'`, `[contact]`, `ground`, ...).
    pub element: String,
    /// What is wrong.
    pub message: String,
}

/// The ground model of a hybrid run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroundKind {
    /// Contact spheres against a ground half-space.
    Spheres,
    /// Seed 003's equivalent force on the stance foot (single support).
    EquivalentForce,
}

/// The contact force law of the spheres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    /// Simbody's `HuntCrossleyForce` (one force per sphere, with the ground half-space).
    HuntCrossley,
    /// OpenSim's `SmoothSphereHalfSpaceForce` (Falisse et al. 2019).
    SmoothSphereHalfSpace,
}

fn default_law() -> ContactLaw {
    ContactLaw::SmoothSphereHalfSpace
}
fn default_stiffness() -> f64 {
    1e6
}
fn default_dissipation() -> f64 {
    2.0
}
fn default_friction() -> f64 {
    0.8
}
fn default_viscous() -> f64 {
    0.5
}
fn default_transition() -> f64 {
    0.2
}
fn default_ccf() -> f64 {
    1e-5
}
fn default_hertz() -> f64 {
    300.0
}
fn default_hc() -> f64 {
    50.0
}

/// `[contact]`: the half-space and the defaults of every sphere.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLawSpec {
    /// Force law.
    #[serde(default = "default_law")]
    pub law: ContactLaw,
    /// Height of the ground plane (ground y), m; the solid is below.
    #[serde(default)]
    pub ground_height_m: f64,
    /// Stiffness, Pa (Hertz modulus; both surfaces get it, so the pair's is half^(2/3)).
    #[serde(default = "default_stiffness")]
    pub stiffness_pa: f64,
    /// Hunt-Crossley dissipation, s/m.
    #[serde(default = "default_dissipation")]
    pub dissipation_s_per_m: f64,
    /// Static friction coefficient.
    #[serde(default = "default_friction")]
    pub static_friction: f64,
    /// Dynamic friction coefficient.
    #[serde(default = "default_friction")]
    pub dynamic_friction: f64,
    /// Viscous friction, s/m.
    #[serde(default = "default_viscous")]
    pub viscous_friction: f64,
    /// Stribeck transition velocity, m/s.
    #[serde(default = "default_transition")]
    pub transition_velocity_mps: f64,
    /// Smooth law: constant contact force (m^2 and m^2/s^2 under the square roots).
    #[serde(default = "default_ccf")]
    pub constant_contact_force: f64,
    /// Smooth law: Hertz smoothing, 1/m.
    #[serde(default = "default_hertz")]
    pub hertz_smoothing: f64,
    /// Smooth law: Hunt-Crossley smoothing, s/m.
    #[serde(default = "default_hc")]
    pub hunt_crossley_smoothing: f64,
}

impl Default for ContactLawSpec {
    fn default() -> Self {
        toml::from_str("").expect("all fields have defaults")
    }
}

/// `[[contact_sphere]]`: a sphere fixed in a body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Name (the force element's).
    pub name: String,
    /// Body carrying it.
    pub body: String,
    /// Centre in the body frame, m.
    pub centre_m: [f64; 3],
    /// Radius, m.
    pub radius_m: f64,
    /// Overrides `[contact]`'s stiffness, Pa.
    #[serde(default)]
    pub stiffness_pa: Option<f64>,
    /// Overrides `[contact]`'s dissipation, s/m.
    #[serde(default)]
    pub dissipation_s_per_m: Option<f64>,
}

/// The ground-related part of the exoskeleton TOML (other keys are the exoskeleton's).
#[derive(Deserialize)]
struct GroundFile {
    #[serde(default)]
    ground: Option<Spanned<String>>,
    #[serde(default)]
    contact: Option<Spanned<ContactLawSpec>>,
    #[serde(default)]
    contact_sphere: Vec<Spanned<SphereSpec>>,
    #[serde(default)]
    equivalent_force: Option<Spanned<EquivalentForceSpec>>,
}

/// 1-based line of byte offset `at` in `text`.
pub(crate) fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].bytes().filter(|b| *b == b'\n').count() + 1
}

/// Line of a TOML parse error (0 if unknown).
fn toml_line(text: &str, e: &toml::de::Error) -> usize {
    e.span().map_or(0, |s| line_of(text, s.start))
}

/// The ground model declared in a file, checked against the model.
#[derive(Clone, Debug)]
pub enum Ground {
    /// Contact spheres (the force elements to add).
    Spheres(Vec<Force>),
    /// The equivalent-force settings.
    EquivalentForce(equivalent_force::EquivalentForceSettings),
}

/// Reads the ground declaration of `text` (file `file`, for messages) against `model`; `None`
/// when the file declares no ground.
pub fn parse_ground(text: &str, file: &Path, model: &Model) -> Result<Option<Ground>, ContactError> {
    let fname = file.display().to_string();
    let err = |line: usize, element: &str, message: String| ContactError { file: fname.clone(), line, element: element.to_string(), message };
    let spec: GroundFile = toml::from_str(text).map_err(|e| err(toml_line(text, &e), "ground declaration", e.message().to_string()))?;
    let kind = match &spec.ground {
        None if spec.contact_sphere.is_empty() && spec.equivalent_force.is_none() => return Ok(None),
        None if !spec.contact_sphere.is_empty() => GroundKind::Spheres,
        None => GroundKind::EquivalentForce,
        Some(g) => match g.get_ref().as_str() {
            "spheres" => GroundKind::Spheres,
            "equivalent_force" => GroundKind::EquivalentForce,
            other => return Err(err(line_of(text, g.span().start), "ground", format!("must be \"spheres\" or \"equivalent_force\", not \"{other}\""))),
        },
    };
    match kind {
        GroundKind::Spheres => {
            if spec.contact_sphere.is_empty() {
                return Err(err(
                    spec.ground.as_ref().map_or(0, |g| line_of(text, g.span().start)),
                    "ground",
                    "\"spheres\" needs [[contact_sphere]] entries".into(),
                ));
            }
            let (law_line, law) = match &spec.contact {
                Some(c) => (line_of(text, c.span().start), c.get_ref().clone()),
                None => (0, ContactLawSpec::default()),
            };
            check_law(&law).map_err(|m| err(law_line, "[contact]", m))?;
            let mut forces = Vec::with_capacity(spec.contact_sphere.len());
            for s in &spec.contact_sphere {
                let line = line_of(text, s.span().start);
                let sp = s.get_ref();
                let what = format!("contact_sphere '{}'", sp.name);
                let f = sphere_force(model, &law, sp).map_err(|m| err(line, &what, m))?;
                if model.forces.iter().chain(&forces).any(|g: &Force| g.name == f.name) {
                    return Err(err(line, &what, "a force of that name is already in the model or the file".into()));
                }
                forces.push(f);
            }
            Ok(Some(Ground::Spheres(forces)))
        }
        GroundKind::EquivalentForce => {
            let Some(e) = &spec.equivalent_force else {
                return Err(err(
                    spec.ground.as_ref().map_or(0, |g| line_of(text, g.span().start)),
                    "ground",
                    "\"equivalent_force\" needs an [equivalent_force] table".into(),
                ));
            };
            let line = line_of(text, e.span().start);
            let s = equivalent_force::EquivalentForceSettings::from_spec(e.get_ref(), model).map_err(|m| err(line, "[equivalent_force]", m))?;
            Ok(Some(Ground::EquivalentForce(s)))
        }
    }
}

fn check_law(l: &ContactLawSpec) -> Result<(), String> {
    let vals = [
        ("ground_height_m", l.ground_height_m),
        ("stiffness_pa", l.stiffness_pa),
        ("dissipation_s_per_m", l.dissipation_s_per_m),
        ("static_friction", l.static_friction),
        ("dynamic_friction", l.dynamic_friction),
        ("viscous_friction", l.viscous_friction),
        ("transition_velocity_mps", l.transition_velocity_mps),
        ("constant_contact_force", l.constant_contact_force),
        ("hertz_smoothing", l.hertz_smoothing),
        ("hunt_crossley_smoothing", l.hunt_crossley_smoothing),
    ];
    for (n, v) in vals {
        if !v.is_finite() {
            return Err(format!("{n} must be finite, is {v}"));
        }
        if n != "ground_height_m" && v < 0.0 {
            return Err(format!("{n} must be >= 0, is {v}"));
        }
    }
    if l.stiffness_pa <= 0.0 {
        return Err(format!("stiffness_pa must be > 0, is {}", l.stiffness_pa));
    }
    if l.transition_velocity_mps <= 0.0 {
        return Err(format!("transition_velocity_mps must be > 0, is {}", l.transition_velocity_mps));
    }
    Ok(())
}

/// The ground half-space frame in ground: origin on the plane y = h, x axis down (solid x > 0):
/// a ContactHalfSpace with `orientation = 0 0 -pi/2` (body-fixed XYZ, as OpenSim builds it, so
/// the matrix is bit-identical to a model's).
pub fn ground_half_space(height_m: f64) -> Transform {
    Transform::from_xyz_euler(Vec3::new(0.0, 0.0, -std::f64::consts::FRAC_PI_2), Vec3::new(0.0, height_m, 0.0))
}

/// The force element of one sphere.
fn sphere_force(model: &Model, law: &ContactLawSpec, s: &SphereSpec) -> Result<Force, String> {
    let Some(body) = model.body_id(&s.body) else { return Err(format!("no body '{}' in the model", s.body)) };
    if body == BodyId(0) {
        return Err("a contact sphere on ground touches nothing".into());
    }
    if !s.centre_m.iter().all(|v| v.is_finite()) {
        return Err("centre_m must be finite".into());
    }
    if !(s.radius_m.is_finite() && s.radius_m > 0.0) {
        return Err(format!("radius_m must be positive and finite, is {}", s.radius_m));
    }
    let stiffness = s.stiffness_pa.unwrap_or(law.stiffness_pa);
    if !(stiffness.is_finite() && stiffness > 0.0) {
        return Err(format!("stiffness_pa must be positive and finite, is {stiffness}"));
    }
    let dissipation = s.dissipation_s_per_m.unwrap_or(law.dissipation_s_per_m);
    if !(dissipation.is_finite() && dissipation >= 0.0) {
        return Err(format!("dissipation_s_per_m must be >= 0 and finite, is {dissipation}"));
    }
    let centre = Vec3::new(s.centre_m[0], s.centre_m[1], s.centre_m[2]);
    let half_space = ground_half_space(law.ground_height_m);
    let kind = match law.law {
        ContactLaw::HuntCrossley => {
            let surface = |name: String, body: BodyId, frame_in_body: Transform, shape: ContactShape| ContactSurface {
                name,
                body,
                frame_in_body,
                shape,
                stiffness,
                dissipation,
                static_friction: law.static_friction,
                dynamic_friction: law.dynamic_friction,
                viscous_friction: law.viscous_friction,
            };
            ForceKind::HuntCrossley(Box::new(ContactForceParams {
                surfaces: vec![
                    surface("ground_half_space".into(), BodyId(0), half_space, ContactShape::HalfSpace),
                    surface(s.name.clone(), body, Transform::new(Mat3::identity(), centre), ContactShape::Sphere { radius_m: s.radius_m }),
                ],
                transition_velocity_mps: law.transition_velocity_mps,
            }))
        }
        ContactLaw::SmoothSphereHalfSpace => ForceKind::SmoothSphereHalfSpace(Box::new(SmoothSphereHalfSpaceParams {
            sphere_body: body,
            sphere_centre_m: centre,
            radius_m: s.radius_m,
            half_space_body: BodyId(0),
            half_space_in_body: half_space,
            stiffness,
            dissipation,
            static_friction: law.static_friction,
            dynamic_friction: law.dynamic_friction,
            viscous_friction: law.viscous_friction,
            transition_velocity_mps: law.transition_velocity_mps,
            constant_contact_force: law.constant_contact_force,
            hertz_smoothing: law.hertz_smoothing,
            hunt_crossley_smoothing: law.hunt_crossley_smoothing,
        })),
    };
    let type_name = match law.law {
        ContactLaw::HuntCrossley => "HuntCrossleyForce",
        ContactLaw::SmoothSphereHalfSpace => "SmoothSphereHalfSpaceForce",
    };
    Ok(Force { name: s.name.clone(), type_name: type_name.into(), applies_force: true, kind })
}

/// Adds the ground declared in the file at `path` (if any) to `model` before it is compiled:
/// the contact spheres' force elements, or the equivalent ground force on the stance foot
/// computed from `motion` (prescribed forces of time). A file without a ground changes nothing.
pub fn add_ground(model: &mut Model, path: Option<&Path>, motion: Option<&PreparedMotion>) -> Result<(), ContactError> {
    let Some(path) = path else { return Ok(()) };
    let text = std::fs::read_to_string(path).map_err(|e| ContactError {
        file: path.display().to_string(),
        line: 0,
        element: "file".into(),
        message: e.to_string(),
    })?;
    add_ground_from_str(model, &text, path, motion)
}

/// [`add_ground`] on the file's text.
pub fn add_ground_from_str(model: &mut Model, text: &str, path: &Path, motion: Option<&PreparedMotion>) -> Result<(), ContactError> {
    match parse_ground(text, path, model)? {
        None => Ok(()),
        Some(Ground::Spheres(forces)) => {
            model.forces.extend(forces);
            Ok(())
        }
        Some(Ground::EquivalentForce(s)) => {
            let Some(motion) = motion else {
                return Err(ContactError {
                    file: path.display().to_string(),
                    line: 0,
                    element: "[equivalent_force]".into(),
                    message: "the equivalent force needs the motion".into(),
                });
            };
            let g = equivalent_force::equivalent_ground_force(model, motion, &s).map_err(|m| ContactError {
                file: path.display().to_string(),
                line: 0,
                element: "[equivalent_force]".into(),
                message: m,
            })?;
            g.add_to_model(model).map_err(|m| ContactError { file: path.display().to_string(), line: 0, element: "[equivalent_force]".into(), message: m })?;
            Ok(())
        }
    }
}
