//! Hybrid inverse/forward simulation as a study's evaluation mode (`[study] evaluation =
//! "hybrid"`, seed 003): every design point is one `sinew_simulation::hybrid::run_hybrid` on
//! the study's model and motion, with strap stiffness/damping, strap attachment points,
//! controller gains and exo segment masses / mass centres set from the design variables (`"$var"`). Designs run in parallel (rayon, one run per design); results
//! are one row per design (`results.csv`).
//!
//! ```toml
//! [study]
//! name = "thigh_straps"
//! model = "thigh_exo_free.osim"
//! evaluation = "hybrid"
//! [hybrid]
//! motion = "hip_swing.mot"
//! free = ["exo_rx", "exo_ry", "exo_rz", "exo_tx", "exo_ty", "exo_tz"]
//! exo = "exo_straps.toml"          # straps and controllers (sinew_simulation::hybrid::exo)
//! # exo_bodies = "fragment.osim"   # exoskeleton segments merged into the model
//! t_final_s = 0.2
//! fixed_step_s = 5e-4              # or accuracy = 1e-6 (Runge-Kutta-Merson)
//! # residual_weight = 1e-2         # seed 003's sum (f/fmax)^p + w C^T C
//! [[hybrid.strap]]
//! name = "lower"
//! stiffness_n_per_m = ["$k", "$k", 1e6]
//! # strap points (m, body frames) as design variables, each within +-1 m:
//! # human_point_m = ["$dx", -0.35, 0.05]
//! # exo_point_m = ["$dx", -0.35, 0.05]
//! [[hybrid.controller]]
//! name = "exo_interference"
//! gain = "$g"
//! # [[hybrid.exo_body]]           # an exo segment (a strap's exo_body); compiled per design
//! # name = "exo"
//! # mass_kg = "$m"                # 1e-3 .. 500 kg
//! # mass_center_m = [0.03, "$cy", 0.05]
//! [[variable]]
//! name = "k"
//! range = [2e5, 1e6]
//! steps = 3
//! [objective]
//! kind = "peak_strap_force"      # or muscle_effort, metabolic_energy, strap_displacement, controller_torque_peak
//! strap = "lower"
//! axis = 0
//! ```
//!
//! The objective is the raw value (no baseline ratio); only grid search is offered.

use crate::check::Checker;
use crate::search::{grid_points, Variable};
use crate::spec::{Value, VariableSpec};
use crate::study::StudyError;
use rayon::prelude::*;
use serde::Deserialize;
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{FrameStatus, SoSettings};
use sinew_simulation::hybrid::exo::{merge_osim_fragment, read_exo};
use sinew_simulation::hybrid::objectives::Objectives;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A hybrid study file as read.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridStudySpec {
    /// `[study]`: name, model, `evaluation = "hybrid"`.
    pub study: HybridStudySection,
    /// `[hybrid]`.
    pub hybrid: Spanned<HybridSection>,
    /// Design variables.
    #[serde(default)]
    pub variable: Vec<Spanned<VariableSpec>>,
    /// What to minimize.
    pub objective: Spanned<HybridObjectiveSpec>,
}

/// `[study]` of a hybrid study.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridStudySection {
    /// Study name.
    pub name: String,
    /// Model file, relative to the study file.
    pub model: Spanned<String>,
    /// Must be `"hybrid"`.
    pub evaluation: Spanned<String>,
    /// Effort exponent p (default 2).
    pub exponent: Option<Spanned<f64>>,
    /// Reserve actuators on the prescribed coordinates with this optimal force.
    pub reserve_optimal_force: Option<Spanned<f64>>,
}

/// `[hybrid]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridSection {
    /// Motion file (prescribed coordinates), relative to the study file.
    pub motion: Spanned<String>,
    /// Free (integrated) coordinates by name.
    #[serde(default)]
    pub free: Vec<Spanned<String>>,
    /// Exoskeleton TOML (straps, controllers), relative to the study file.
    pub exo: Option<Spanned<String>>,
    /// `.osim` fragment of exoskeleton bodies, joints and actuators merged into the model.
    pub exo_bodies: Option<Spanned<String>>,
    /// Start time, s (default: the motion's first row).
    pub t_initial_s: Option<Spanned<f64>>,
    /// End time, s.
    pub t_final_s: Spanned<f64>,
    /// Fixed RK4 step, s (else Runge-Kutta-Merson at `accuracy`).
    pub fixed_step_s: Option<Spanned<f64>>,
    /// Runge-Kutta-Merson accuracy (default 1e-6).
    pub accuracy: Option<Spanned<f64>>,
    /// Seed 003's residual weight w (1/(N m)^2); absent: OpenSim's SO effort.
    pub residual_weight: Option<Spanned<f64>>,
    /// Strap overrides.
    #[serde(default)]
    pub strap: Vec<Spanned<StrapOverride>>,
    /// Controller gain overrides.
    #[serde(default)]
    pub controller: Vec<Spanned<ControllerOverride>>,
    /// Exoskeleton segment overrides (mass, mass centre).
    #[serde(default)]
    pub exo_body: Vec<Spanned<ExoBodyOverride>>,
    /// OpenSim ExternalLoads XML (e.g. measured GRF), relative to the study file.
    pub external_loads: Option<Spanned<String>>,
    /// OpenSim ForceSet files of actuators appended to the model (residuals, reserves).
    #[serde(default)]
    pub actuators: Vec<Spanned<String>>,
    /// Low-pass cutoff of the motion before splining, Hz (OpenSim's `lowpass_cutoff_frequency`).
    pub lowpass_hz: Option<Spanned<f64>>,
    /// Joints whose reactions (on the child, in ground) go into the time series of
    /// [`HybridStudy::write_series`].
    #[serde(default)]
    pub reactions: Vec<Spanned<String>>,
}

/// `[[hybrid.strap]]`: stiffness or damping per axis of a strap of the exo file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrapOverride {
    /// Strap name in the exo file.
    pub name: String,
    /// Per-axis stiffness, N/m (numbers or `"$var"`).
    pub stiffness_n_per_m: Option<[Value; 3]>,
    /// Per-axis damping, N s/m.
    pub damping_n_s_per_m: Option<[Value; 3]>,
    /// Strap point on the human segment, m in its body frame (each within +-[`MAX_ATTACHMENT_M`]).
    pub human_point_m: Option<[Value; 3]>,
    /// Strap point on the exoskeleton segment, m in its body frame (each within +-[`MAX_ATTACHMENT_M`]).
    pub exo_point_m: Option<[Value; 3]>,
}

/// `[[hybrid.exo_body]]`: an exoskeleton segment's inertial parameters as design variables. The
/// body must be the exo body of one of the exo file's straps; its inertia about the mass centre is
/// kept. A design that changes them compiles its own model (tree, paths, simulator).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExoBodyOverride {
    /// Body name in the model.
    pub name: String,
    /// Mass, kg (within [`MASS_RANGE_KG`]).
    pub mass_kg: Option<Value>,
    /// Mass centre, m in the body frame (each within +-[`MAX_ATTACHMENT_M`]).
    pub mass_center_m: Option<[Value; 3]>,
}

/// Largest |coordinate| of a strap point or an exo segment's mass centre in its body frame, m.
pub const MAX_ATTACHMENT_M: f64 = 1.0;

/// Accepted exoskeleton segment masses, kg.
pub const MASS_RANGE_KG: (f64, f64) = (1e-3, 500.0);

/// `[[hybrid.controller]]`: a controller's gain (see `Controller::set_gain`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerOverride {
    /// Controller name in the exo file.
    pub name: String,
    /// Gain: interference `gain_m`, assistance fraction, PD `kp`, profile peak torque.
    pub gain: Value,
}

/// `[objective]` of a hybrid study.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridObjectiveSpec {
    /// The metric.
    pub kind: HybridMetric,
    /// Strap (strap metrics).
    pub strap: Option<String>,
    /// Axis 0, 1, 2 of the strap frame (strap metrics).
    pub axis: Option<usize>,
    /// Controller (controller_torque_peak).
    pub controller: Option<String>,
    /// Joint (peak_joint_reaction).
    pub joint: Option<String>,
    /// `child` (default) or `parent` (peak_joint_reaction).
    pub on: Option<String>,
}

/// A score of one hybrid run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HybridMetric {
    /// `∫ Σ a_i^2 dt` over the recruited actuators, s.
    MuscleEffort,
    /// Largest |force| of a strap along one axis, N.
    PeakStrapForce,
    /// Largest |relative displacement| of a strap along one axis, m.
    StrapDisplacement,
    /// Largest |torque| of a controller, N m.
    ControllerTorquePeak,
    /// `∫ metabolic rate dt` over the report times (trapezoid rule), J: the model's first
    /// probe (or Umberger2010 with OpenSim's defaults on every muscle) on the recruited
    /// activations with rigid tendons at the run's (q, u), as the per-frame studies'
    /// `metabolic_energy`.
    MetabolicEnergy,
    /// Largest magnitude of a joint's reaction force over the run (on the child or parent,
    /// sinew's JointReaction analysis on every force the hybrid loop applied), N.
    PeakJointReaction,
}

/// Largest grid accepted (each design is a whole hybrid run).
pub const MAX_DESIGNS: usize = 100_000;

/// A parameter: literal or design-variable index.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Param {
    Fixed(f64),
    Var(usize),
}

impl Param {
    fn at(self, x: &[f64]) -> f64 {
        match self {
            Param::Fixed(v) => v,
            Param::Var(i) => x[i],
        }
    }
}

/// What a design changes in the device.
#[derive(Clone, Debug)]
enum Setting {
    Stiffness(usize, usize, Param),
    Damping(usize, usize, Param),
    Gain(usize, Param),
    HumanPoint(usize, usize, Param),
    ExoPoint(usize, usize, Param),
}

/// What a design changes in the model (compiled per design).
#[derive(Clone, Debug)]
enum BodySetting {
    Mass(usize, Param),
    MassCenter(usize, usize, Param),
}

/// A compiled hybrid study.
pub struct HybridStudy {
    /// Study name.
    pub name: String,
    /// The compiled model (with the fragment merged).
    pub model: HybridModel,
    /// The motion.
    pub motion: PreparedMotion,
    /// Simulation settings (free coordinates, integrator, recruitment, times).
    pub spec: HybridSpec,
    /// The device as read (before the design's settings).
    pub device: Device,
    /// Design variables.
    pub variables: Vec<Variable>,
    /// Metric minimized.
    pub metric: HybridMetric,
    /// Strap or controller index of the metric, and the axis.
    target: (usize, usize),
    settings: Vec<Setting>,
    body_settings: Vec<BodySetting>,
    /// Metabolic probes and the SO actuators (with each one's model-muscle index), when the
    /// objective is `metabolic_energy`.
    metabolics: Option<Metabolics>,
    /// The objective's reaction (peak_joint_reaction).
    reaction: Option<sinew_analyses::joint_reaction::ReactionRequest>,
    /// Reactions written in the time series (`[hybrid] reactions`).
    pub series_reactions: Vec<sinew_analyses::joint_reaction::ReactionRequest>,
    /// The human alone (the model without `exo_bodies`), its motion and settings: the
    /// no-device run of [`HybridStudy::write_series`]; None without a fragment.
    pub no_device: Option<(HybridModel, PreparedMotion, HybridSpec)>,
}

struct Metabolics {
    probes: sinew_simulation::metabolics::ProbeSet,
    actuators: Vec<sinew_analyses::so::Actuator>,
    muscle_of: Vec<Option<usize>>,
}

/// One design's outcome.
#[derive(Clone, Debug)]
pub struct HybridDesign {
    /// Design id (grid order).
    pub id: usize,
    /// Variable values.
    pub x: Vec<f64>,
    /// The run's scores, or why it failed.
    pub objectives: Result<Objectives, String>,
    /// The objective (infinite if the run failed).
    pub score: f64,
    /// Report times whose recruitment was not solved (SO's status), 0 if the run failed.
    pub failed_frames: usize,
    /// Metabolic energy over the run, J (objective `metabolic_energy` only).
    pub metabolic_energy_j: Option<f64>,
    /// Peak reaction force of the objective's joint, N (objective `peak_joint_reaction` only).
    pub peak_joint_reaction_n: Option<f64>,
}

impl HybridStudy {
    /// Reads and compiles a hybrid study file; every problem is reported with its line.
    pub fn load(file: &Path) -> Result<HybridStudy, StudyError> {
        let text = std::fs::read_to_string(file).map_err(|e| StudyError { problems: vec![format!("{}: {e}", file.display())] })?;
        HybridStudy::from_toml_str(&text, file)
    }

    /// Compiles a hybrid study from text; `origin` names it and anchors relative paths.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<HybridStudy, StudyError> {
        let spec: HybridStudySpec = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1).unwrap_or(0);
            StudyError { problems: vec![format!("{}:{}: {}", origin.display(), line, e.message())] }
        })?;
        let mut cx = Checker { origin, text, problems: Vec::new() };
        let fail = |cx: Checker| Err(StudyError { problems: cx.problems });
        if spec.study.evaluation.get_ref() != "hybrid" {
            cx.at(&spec.study.evaluation, format!("[study] evaluation must be \"hybrid\" here, got \"{}\"", spec.study.evaluation.get_ref()));
        }
        let dir = origin.parent().unwrap_or(Path::new("."));
        let h = spec.hybrid.get_ref();
        let model_path = dir.join(spec.study.model.get_ref());
        let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
        let model = match &h.exo_bodies {
            None => sinew_model::io::osim::load_osim(&model_path).map_err(|e| (spec.study.model.span(), format!("model: {e}"))),
            Some(frag) => {
                let fp = dir.join(frag.get_ref());
                match (read(&model_path), read(&fp)) {
                    (Err(e), _) => Err((spec.study.model.span(), format!("model: {e}"))),
                    (_, Err(e)) => Err((frag.span(), format!("exo_bodies: {e}"))),
                    (Ok(mt), Ok(ft)) => merge_osim_fragment(&mt, &model_path, &ft, &fp)
                        .map_err(|e| (frag.span(), format!("exo_bodies: {e}")))
                        .and_then(|t| sinew_model::io::osim::parse_osim(&t, &model_path).map_err(|e| (frag.span(), format!("model with exo_bodies: {e}")))),
                }
            }
        };
        let mut model = match model {
            Ok(m) => m,
            Err((span, m)) => {
                cx.at_span(span, m);
                return fail(cx);
            }
        };
        let actuator_files: Vec<PathBuf> = h.actuators.iter().map(|a| dir.join(a.get_ref())).collect();
        if let Err(e) = sinew_model::io::osim::update_model_forces(&mut model, false, &actuator_files) {
            cx.at(h.actuators.first().expect("an error needs a file"), format!("actuators: {e}"));
            return fail(cx);
        }
        let lowpass = h.lowpass_hz.as_ref().map(|l| *l.get_ref());
        if let (Some(l), Some(v)) = (&h.lowpass_hz, lowpass) {
            if !(v.is_finite() && v > 0.0) {
                cx.at(l, format!("[hybrid] lowpass_hz must be positive and finite, got {v}"));
            }
        }
        let motion_path = dir.join(h.motion.get_ref());
        let motion = sinew_model::io::table::Table::read(&motion_path)
            .map_err(|e| e.to_string())
            .and_then(|t| sinew_analyses::motion::map_table_with(&model, &t, &motion_path, true).map_err(|e| e.to_string()))
            .and_then(|m| PreparedMotion::new(&model, &m, lowpass, MissingCoordinate::Zero, &motion_path).map_err(|e| e.to_string()));
        let external = match &h.external_loads {
            None => None,
            Some(p) => match sinew_analyses::external_loads::ExternalLoads::load(&dir.join(p.get_ref()), &model, dir) {
                Ok(e) => Some(std::sync::Arc::new(e)),
                Err(e) => {
                    cx.at(p, format!("external_loads: {e}"));
                    None
                }
            },
        };
        let motion = match motion {
            Ok(m) => Some(m),
            Err(e) => {
                cx.at(&h.motion, format!("motion: {e}"));
                None
            }
        };
        let mut free = Vec::new();
        for f in &h.free {
            match model.coord_id(f.get_ref()) {
                Some(c) => free.push(c.idx()),
                None => cx.at(f, format!("free: the model has no coordinate '{}'", f.get_ref())),
            }
        }
        if let Some(p) = &h.exo {
            // The exo file's ground contact (spheres or the equivalent force), added before compiling.
            if let Err(e) = sinew_simulation::hybrid::contact::add_ground(&mut model, Some(&dir.join(p.get_ref())), motion.as_ref()) {
                cx.at(p, format!("exo: {e}"));
            }
        }
        let hm = HybridModel::new(model);
        let device = match &h.exo {
            Some(p) => match read_exo(&dir.join(p.get_ref()), &hm.model, &hm.tree) {
                Ok(d) => d,
                Err(e) => {
                    cx.at(p, format!("exo: {e}"));
                    Device::default()
                }
            },
            None => Device::default(),
        };
        let variables = read_variables(&mut cx, &spec.variable);
        let designs = variables.iter().map(|v| v.steps.unwrap_or(1) as u128).product::<u128>();
        if designs > MAX_DESIGNS as u128 {
            cx.file(format!("the grid has {designs} designs (one hybrid run each); at most {MAX_DESIGNS} are accepted"));
        }
        // Strap stiffness and damping must be >= 0; a controller gain may have either sign.
        let param = |cx: &mut Checker, at: &Spanned<_>, what: &str, v: &Value, nonneg: bool| -> Param {
            match v {
                Value::Number(x) if x.is_finite() && (*x >= 0.0 || !nonneg) => Param::Fixed(*x),
                Value::Number(x) => {
                    cx.at::<()>(at, format!("{what}: {x} must be a finite number{}", if nonneg { " >= 0" } else { "" }));
                    Param::Fixed(0.0)
                }
                Value::Var(s) => match s.strip_prefix('$').and_then(|n| variables.iter().position(|w| w.name == n)) {
                    Some(i) => {
                        if nonneg && variables[i].lower < 0.0 {
                            cx.at::<()>(at, format!("{what}: variable '{s}' may be negative (range starts at {})", variables[i].lower));
                        }
                        Param::Var(i)
                    }
                    None => {
                        cx.at::<()>(at, format!("{what}: '{s}' is not a number or \"$variable\" of this study"));
                        Param::Fixed(0.0)
                    }
                },
            }
        };
        // Geometry and mass: a literal, or every value of the variable's range, within [lo, hi].
        let param_in = |cx: &mut Checker, at: &Spanned<()>, what: &str, v: &Value, lo: f64, hi: f64| -> Param {
            match v {
                Value::Number(x) if x.is_finite() && (lo..=hi).contains(x) => Param::Fixed(*x),
                Value::Number(x) => {
                    cx.at(at, format!("{what}: {x} is out of range [{lo}, {hi}]"));
                    Param::Fixed(lo)
                }
                Value::Var(s) => match s.strip_prefix('$').and_then(|n| variables.iter().position(|w| w.name == n)) {
                    Some(i) => {
                        let (a, b) = (variables[i].lower, variables[i].upper);
                        if !(lo..=hi).contains(&a) || !(lo..=hi).contains(&b) {
                            cx.at(at, format!("{what}: variable '{s}' range [{a}, {b}] leaves [{lo}, {hi}]"));
                        }
                        Param::Var(i)
                    }
                    None => {
                        cx.at(at, format!("{what}: '{s}' is not a number or \"$variable\" of this study"));
                        Param::Fixed(lo)
                    }
                },
            }
        };
        let mut settings = Vec::new();
        for s in &h.strap {
            let so = s.get_ref();
            let unit = Spanned::new(s.span(), ());
            let Some(k) = device.straps.iter().position(|t| t.name == so.name) else {
                cx.at(s, format!("[[hybrid.strap]]: no strap '{}' in the exo file", so.name));
                continue;
            };
            for (a, v) in so.stiffness_n_per_m.iter().flatten().enumerate() {
                let p = param(&mut cx, &unit, &format!("strap '{}' stiffness_n_per_m[{a}]", so.name), v, true);
                settings.push(Setting::Stiffness(k, a, p));
            }
            for (a, v) in so.damping_n_s_per_m.iter().flatten().enumerate() {
                let p = param(&mut cx, &unit, &format!("strap '{}' damping_n_s_per_m[{a}]", so.name), v, true);
                settings.push(Setting::Damping(k, a, p));
            }
            for (a, v) in so.human_point_m.iter().flatten().enumerate() {
                let p = param_in(&mut cx, &unit, &format!("strap '{}' human_point_m[{a}]", so.name), v, -MAX_ATTACHMENT_M, MAX_ATTACHMENT_M);
                settings.push(Setting::HumanPoint(k, a, p));
            }
            for (a, v) in so.exo_point_m.iter().flatten().enumerate() {
                let p = param_in(&mut cx, &unit, &format!("strap '{}' exo_point_m[{a}]", so.name), v, -MAX_ATTACHMENT_M, MAX_ATTACHMENT_M);
                settings.push(Setting::ExoPoint(k, a, p));
            }
        }
        let mut body_settings = Vec::new();
        for b in &h.exo_body {
            let bo = b.get_ref();
            let unit = Spanned::new(b.span(), ());
            let Some(id) = hm.model.body_id(&bo.name) else {
                cx.at(b, format!("[[hybrid.exo_body]]: no body '{}' in the model", bo.name));
                continue;
            };
            let node = hm.tree.node_of(id);
            if !device.straps.iter().any(|s| s.node_b == node) {
                cx.at(b, format!("[[hybrid.exo_body]]: body '{}' is no strap's exo_body in the exo file", bo.name));
                continue;
            }
            if let Some(v) = &bo.mass_kg {
                let p = param_in(&mut cx, &unit, &format!("exo body '{}' mass_kg", bo.name), v, MASS_RANGE_KG.0, MASS_RANGE_KG.1);
                body_settings.push(BodySetting::Mass(id.idx(), p));
            }
            for (a, v) in bo.mass_center_m.iter().flatten().enumerate() {
                let p = param_in(&mut cx, &unit, &format!("exo body '{}' mass_center_m[{a}]", bo.name), v, -MAX_ATTACHMENT_M, MAX_ATTACHMENT_M);
                body_settings.push(BodySetting::MassCenter(id.idx(), a, p));
            }
        }
        for c in &h.controller {
            let co = c.get_ref();
            let unit = Spanned::new(c.span(), ());
            let Some(k) = device.controllers.iter().position(|t| t.name == co.name) else {
                cx.at(c, format!("[[hybrid.controller]]: no controller '{}' in the exo file", co.name));
                continue;
            };
            let p = param(&mut cx, &unit, &format!("controller '{}' gain", co.name), &co.gain, false);
            settings.push(Setting::Gain(k, p));
        }
        let st = &spec.study;
        let exponent = st.exponent.as_ref().map_or(2.0, |e| *e.get_ref());
        if let Some(e) = &st.exponent {
            if !(1.0..=20.0).contains(&exponent) {
                cx.at(e, format!("[study] exponent must be a number from 1 to 20, got {exponent}"));
            }
        }
        let reserve = st.reserve_optimal_force.as_ref().map(|r| *r.get_ref());
        if let (Some(r), Some(v)) = (&st.reserve_optimal_force, reserve) {
            if !(v.is_finite() && v > 0.0) {
                cx.at(r, format!("reserve_optimal_force must be positive and finite, got {v}"));
            }
        }
        let positive = |cx: &mut Checker, v: &Option<Spanned<f64>>, what: &str| {
            if let Some(x) = v {
                if !(x.get_ref().is_finite() && *x.get_ref() > 0.0) {
                    cx.at(x, format!("[hybrid] {what} must be positive and finite, got {}", x.get_ref()));
                }
            }
        };
        positive(&mut cx, &h.fixed_step_s, "fixed_step_s");
        positive(&mut cx, &h.accuracy, "accuracy");
        positive(&mut cx, &h.residual_weight, "residual_weight");
        if h.fixed_step_s.is_some() && h.accuracy.is_some() {
            cx.at(&spec.hybrid, "[hybrid]: give fixed_step_s or accuracy, not both");
        }
        let t0 = h.t_initial_s.as_ref().map(|t| *t.get_ref()).or_else(|| motion.as_ref().and_then(|m| m.time.first().copied())).unwrap_or(0.0);
        let t1 = *h.t_final_s.get_ref();
        if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
            cx.at(&h.t_final_s, format!("[hybrid] t_final_s = {t1} must be finite and after the start {t0} s"));
        }
        if let Some(m) = &motion {
            if let (Some(a), Some(b)) = (m.time.first(), m.time.last()) {
                if t0 < *a || t1 > *b {
                    cx.at(&h.t_final_s, format!("[hybrid] times {t0} .. {t1} s leave the motion's {a} .. {b} s"));
                }
            }
        }
        let o = spec.objective.get_ref();
        let strap_of = |cx: &mut Checker| -> usize {
            match &o.strap {
                Some(n) => device.straps.iter().position(|s| &s.name == n).unwrap_or_else(|| {
                    cx.at(&spec.objective, format!("objective: no strap '{n}' in the exo file"));
                    0
                }),
                None => {
                    cx.at(&spec.objective, "objective: strap metrics need `strap` and `axis`");
                    0
                }
            }
        };
        let target = match o.kind {
            HybridMetric::MuscleEffort | HybridMetric::MetabolicEnergy | HybridMetric::PeakJointReaction => (0, 0),
            HybridMetric::PeakStrapForce | HybridMetric::StrapDisplacement => {
                let k = strap_of(&mut cx);
                let a = o.axis.unwrap_or(3);
                if a > 2 {
                    cx.at(&spec.objective, "objective: `axis` must be 0, 1 or 2");
                }
                (k, a.min(2))
            }
            HybridMetric::ControllerTorquePeak => match &o.controller {
                Some(n) => match device.controllers.iter().position(|c| &c.name == n) {
                    Some(k) => (k, 0),
                    None => {
                        cx.at(&spec.objective, format!("objective: no controller '{n}' in the exo file"));
                        (0, 0)
                    }
                },
                None => {
                    cx.at(&spec.objective, "objective: controller_torque_peak needs `controller`");
                    (0, 0)
                }
            },
        };
        let reaction = if o.kind == HybridMetric::PeakJointReaction {
            match &o.joint {
                None => {
                    cx.at(&spec.objective, "objective: peak_joint_reaction needs `joint`");
                    None
                }
                Some(j) => match sinew_analyses::joint_reaction_analysis::reaction_requests(
                    &hm.model,
                    std::slice::from_ref(j),
                    &[o.on.clone().unwrap_or_else(|| "child".into())],
                    &["ground".into()],
                ) {
                    Ok(mut r) => r.pop(),
                    Err(e) => {
                        cx.at(&spec.objective, format!("objective: {e}"));
                        None
                    }
                },
            }
        } else {
            None
        };
        let mut series_reactions = Vec::new();
        for j in &h.reactions {
            match sinew_analyses::joint_reaction_analysis::reaction_requests(&hm.model, std::slice::from_ref(j.get_ref()), &[], &[]) {
                Ok(r) => series_reactions.extend(r),
                Err(e) => cx.at(j, format!("reactions: {e}")),
            }
        }
        if !cx.problems.is_empty() {
            return fail(cx);
        }
        let method = match &h.fixed_step_s {
            Some(s) => OdeMethod::FixedRk4 { step_s: *s.get_ref() },
            None => OdeMethod::Merson { accuracy: h.accuracy.as_ref().map_or(1e-6, |a| *a.get_ref()), max_step_s: None },
        };
        let recruitment = match &h.residual_weight {
            Some(w) => Recruitment::ForceRatioWithResidual { weight: *w.get_ref() },
            None => Recruitment::OpenSimEffort,
        };
        let spec_h = HybridSpec {
            free,
            so: SoSettings { exponent, reserve_optimal_force: reserve, external_loads: external, ..Default::default() },
            recruitment,
            method,
            t_initial_s: t0,
            t_final_s: t1,
            report_interval_s: None,
        };
        let motion = motion.expect("checked above");
        let metabolics = if o.kind == HybridMetric::MetabolicEnergy {
            let text = match &h.exo_bodies {
                None => read(&model_path),
                Some(frag) => read(&model_path).and_then(|mt| {
                    let fp = dir.join(frag.get_ref());
                    read(&fp).and_then(|ft| merge_osim_fragment(&mt, &model_path, &ft, &fp).map_err(|e| e.to_string()))
                }),
            };
            let probes = text.and_then(|t| {
                sinew_simulation::metabolics::ProbeSet::from_osim_or_default(&t, &model_path.display().to_string(), &hm.model).map_err(|e| e.to_string())
            });
            let acts = sinew_analyses::so::actuators(&hm.model, &hm.paths, &spec_h.so).map_err(|e| e.to_string());
            match (probes, acts) {
                (Ok(probes), Ok(actuators)) => {
                    let muscle_of = actuators
                        .iter()
                        .map(|a| match a.kind {
                            sinew_analyses::so::ActuatorKind::Muscle { .. } => probes.muscles.iter().position(|m| *m == a.name),
                            _ => None,
                        })
                        .collect();
                    Some(Metabolics { probes, actuators, muscle_of })
                }
                (Err(e), _) | (_, Err(e)) => {
                    cx.at(&spec.objective, format!("objective metabolic_energy: {e}"));
                    return fail(cx);
                }
            }
        } else {
            None
        };
        let no_device = match &h.exo_bodies {
            None => None,
            Some(_) => match crate::hybrid_series::no_device_run(
                &model_path,
                &actuator_files,
                &motion_path,
                lowpass,
                h.external_loads.as_ref().map(|p| dir.join(p.get_ref())).as_deref(),
                &hm,
                &spec_h,
            ) {
                Ok(n) => Some(n),
                Err(e) => {
                    cx.file(format!("the model without exo_bodies (the no-device run): {e}"));
                    return fail(cx);
                }
            },
        };
        Ok(HybridStudy {
            name: st.name.clone(),
            model: hm,
            motion,
            spec: spec_h,
            device,
            variables,
            metric: o.kind,
            target,
            settings,
            body_settings,
            metabolics,
            reaction,
            series_reactions,
            no_device,
        })
    }

    /// The device of design `x` (the exo file's, with the study's settings applied).
    pub fn device_at(&self, x: &[f64]) -> Device {
        let mut d = self.device.clone();
        for s in &self.settings {
            match *s {
                Setting::Stiffness(k, a, p) => d.straps[k].stiffness_n_per_m[a] = p.at(x),
                Setting::Damping(k, a, p) => d.straps[k].damping_n_s_per_m[a] = p.at(x),
                Setting::Gain(k, p) => d.controllers[k].set_gain(p.at(x)),
                Setting::HumanPoint(k, a, p) => d.straps[k].point_in_a_m[a] = p.at(x),
                Setting::ExoPoint(k, a, p) => d.straps[k].point_in_b_m[a] = p.at(x),
            }
        }
        d
    }

    /// The model of design `x`, when it differs from [`HybridStudy::model`]: None without
    /// `[[hybrid.exo_body]]`, else the model with the design's exo segment masses and mass
    /// centres, compiled for this design (same bodies, joints and coordinates, so the device's
    /// node ids stay valid). Use `own.as_ref().unwrap_or(&study.model)`.
    pub fn design_model(&self, x: &[f64]) -> Option<HybridModel> {
        if self.body_settings.is_empty() {
            return None;
        }
        let mut m = self.model.model.clone();
        for s in &self.body_settings {
            match *s {
                BodySetting::Mass(b, p) => m.bodies[b].mass_kg = p.at(x),
                BodySetting::MassCenter(b, a, p) => m.bodies[b].mass_center_m[a] = p.at(x),
            }
        }
        Some(HybridModel::new(m))
    }

    /// Metabolic energy (J) of a run: each recruited muscle sampled with a rigid tendon at its
    /// path length and lengthening speed at the run's (q, u) and its activation.
    fn metabolic_energy_j(&self, hm: &HybridModel, m: &Metabolics, r: &sinew_simulation::hybrid::HybridResult) -> f64 {
        use sinew_analyses::so::ActuatorKind;
        let (model, tree, paths) = (&hm.model, &hm.tree, &hm.paths);
        let col: Vec<Option<usize>> = m.actuators.iter().map(|a| r.actuator_names.iter().position(|n| *n == a.name)).collect();
        let mut kin = sinew_kinematics::KinematicsData::new(tree);
        let mut pdata: Vec<sinew_kinematics::path::PathData> = paths.paths.iter().map(|p| sinew_kinematics::path::PathData::new(p, tree.nu)).collect();
        let mut samples = vec![sinew_simulation::metabolics::MuscleSample::default(); m.probes.muscles.len()];
        let mut rates = vec![0.0; m.probes.muscles.len()];
        let mut rate_w = Vec::with_capacity(r.time_s.len());
        for (i, (q, u)) in r.q.iter().zip(&r.u).enumerate() {
            kin.update_positions(tree, q);
            kin.update_velocities(tree, u);
            samples.iter_mut().for_each(|s| *s = Default::default());
            for (j, a) in m.actuators.iter().enumerate() {
                if let (ActuatorKind::Muscle { path, law, .. }, Some(k), Some(c)) = (&a.kind, m.muscle_of[j], col[j]) {
                    let d = &mut pdata[*path];
                    d.compute_geometry(model, &paths.paths[*path], &kin, q);
                    d.compute_speed(model, &paths.paths[*path], &kin, q, u);
                    samples[k] = sinew_simulation::metabolics::rigid_tendon_sample(law, d.length_m, d.lengthening_speed_mps, r.activation[i][c]);
                }
            }
            rate_w.push(m.probes.rates_by_muscle(&samples, &mut rates));
        }
        r.time_s.windows(2).zip(rate_w.windows(2)).map(|(t, e)| 0.5 * (t[1] - t[0]) * (e[0] + e[1])).sum()
    }

    /// The objective of a run's scores (`metabolic_energy_j` for that metric).
    pub fn score(&self, o: &Objectives, metabolic_energy_j: Option<f64>) -> f64 {
        let (k, a) = self.target;
        match self.metric {
            HybridMetric::MetabolicEnergy => metabolic_energy_j.unwrap_or(f64::INFINITY),
            HybridMetric::MuscleEffort => o.effort_integral,
            HybridMetric::PeakStrapForce => o.peak_strap_force_n[k][a],
            HybridMetric::StrapDisplacement => o.peak_displacement_m[k][a],
            HybridMetric::ControllerTorquePeak => o.peak_controller_torque_nm[k],
            HybridMetric::PeakJointReaction => f64::INFINITY,
        }
    }

    /// Runs design `x`.
    pub fn evaluate(&self, id: usize, x: &[f64]) -> HybridDesign {
        let d = self.device_at(x);
        let own = self.design_model(x);
        let hm = own.as_ref().unwrap_or(&self.model);
        let run = run_hybrid(hm, Some(&self.motion), &self.spec, &d, &sinew_simulation::Controls::zero(0), None).map_err(|e| e.to_string());
        let failed_frames = run.as_ref().map_or(0, |r| r.status.iter().filter(|s| **s != FrameStatus::Solved).count());
        let metabolic_energy_j = match (&run, &self.metabolics) {
            (Ok(r), Some(m)) => Some(self.metabolic_energy_j(hm, m, r)),
            _ => None,
        };
        let peak_joint_reaction_n = match (&run, &self.reaction) {
            (Ok(r), Some(req)) => sinew_simulation::hybrid::reactions::hybrid_joint_reactions(hm, &self.spec, &d, r, std::slice::from_ref(req))
                .ok()
                .map(|jr| sinew_simulation::hybrid::reactions::peak_reaction_force_n(&jr)[0]),
            _ => None,
        };
        let objectives = run.map(|r| Objectives::of(&r));
        let mut score = objectives.as_ref().map_or(f64::INFINITY, |o| self.score(o, metabolic_energy_j));
        if self.metric == HybridMetric::PeakJointReaction {
            score = if objectives.is_ok() { peak_joint_reaction_n.unwrap_or(f64::INFINITY) } else { f64::INFINITY };
        }
        HybridDesign { id, x: x.to_vec(), objectives, score, failed_frames, metabolic_energy_j, peak_joint_reaction_n }
    }

    /// Every grid point (variables need `steps`), evaluated in parallel, in id order.
    pub fn run_grid(&self) -> Vec<HybridDesign> {
        let xs = grid_points(&self.variables);
        xs.par_iter().enumerate().map(|(i, x)| self.evaluate(i, x)).collect()
    }

    /// Writes `results.csv`: id, variables, score, effort, per strap the peak force and
    /// displacement per axis, per controller the peak torque, and the run's status (`ok`,
    /// `N frames not solved`, or `failed: why`).
    pub fn write_results(&self, designs: &[HybridDesign], w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut head: Vec<String> = vec!["id".into()];
        head.extend(self.variables.iter().map(|v| v.name.clone()));
        head.extend(["score".into(), "muscle_effort".into(), "metabolic_energy_j".into()]);
        if let Some(r) = &self.reaction {
            head.push(format!("{}_peak_force_n", r.label));
        }
        for s in &self.device.straps {
            head.extend(["x", "y", "z"].map(|k| format!("{}_peak_force_{k}_n", s.name)));
            head.extend(["x", "y", "z"].map(|k| format!("{}_displacement_{k}_m", s.name)));
        }
        head.extend(self.device.controllers.iter().map(|c| format!("{}_peak_torque_nm", c.name)));
        head.push("status".into());
        writeln!(w, "{}", head.join(","))?;
        for d in designs {
            let mut row = vec![d.id.to_string()];
            row.extend(d.x.iter().map(|v| format!("{v}")));
            match &d.objectives {
                Ok(o) => {
                    row.push(format!("{:.10e}", d.score));
                    row.push(format!("{:.10e}", o.effort_integral));
                    row.push(d.metabolic_energy_j.map_or(String::new(), |e| format!("{e:.10e}")));
                    if self.reaction.is_some() {
                        row.push(d.peak_joint_reaction_n.map_or(String::new(), |e| format!("{e:.10e}")));
                    }
                    for (f, x) in o.peak_strap_force_n.iter().zip(&o.peak_displacement_m) {
                        row.extend(f.iter().chain(x).map(|v| format!("{v:.10e}")));
                    }
                    row.extend(o.peak_controller_torque_nm.iter().map(|v| format!("{v:.10e}")));
                    row.push(if d.failed_frames == 0 { "ok".into() } else { format!("{} frames not solved", d.failed_frames) });
                }
                Err(e) => {
                    row.extend(std::iter::repeat_n(String::new(), head.len() - row.len() - 1));
                    row.push(format!("\"failed: {}\"", e.replace('"', "'")));
                }
            }
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    }

    /// Runs the grid and writes `<dir>/results.csv`.
    pub fn run_to(&self, dir: &Path) -> std::io::Result<(Vec<HybridDesign>, PathBuf)> {
        let designs = self.run_grid();
        std::fs::create_dir_all(dir)?;
        let p = dir.join("results.csv");
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p)?);
        self.write_results(&designs, &mut f)?;
        std::io::Write::flush(&mut f)?;
        self.write_series(&designs, dir)?;
        Ok((designs, p))
    }
}

/// Whether a study text asks for `[study] evaluation = "hybrid"` (read with [`HybridStudy`]).
pub fn is_hybrid_study(text: &str) -> bool {
    let Ok(t) = text.parse::<toml::Table>() else { return false };
    t.get("study").and_then(|s| s.get("evaluation")).and_then(|e| e.as_str()) == Some("hybrid")
}

fn read_variables(cx: &mut Checker, specs: &[Spanned<VariableSpec>]) -> Vec<Variable> {
    let mut vars: Vec<Variable> = Vec::new();
    for v in specs {
        let vs = v.get_ref();
        if vars.iter().any(|w| w.name == vs.name) {
            cx.at(v, format!("variable '{}' is defined twice", vs.name));
            continue;
        }
        if !vs.range.iter().all(|x| x.is_finite()) || vs.range[0] > vs.range[1] {
            cx.at(v, format!("variable '{}': range [{}, {}] is not an ascending pair of finite numbers", vs.name, vs.range[0], vs.range[1]));
        }
        let steps = match vs.steps.as_ref().map(|s| (s, s.get_ref())) {
            Some((_, toml::Value::Integer(i))) if (2..=10_000).contains(i) => Some(*i as usize),
            Some((s, other)) => {
                cx.at(s, format!("variable '{}': steps must be a whole number from 2 to 10000, got {other}", vs.name));
                None
            }
            None => {
                cx.at(v, format!("variable '{}': a hybrid study is a grid; give `steps`", vs.name));
                None
            }
        };
        vars.push(Variable { name: vs.name.clone(), lower: vs.range[0], upper: vs.range[1], steps });
    }
    vars
}
