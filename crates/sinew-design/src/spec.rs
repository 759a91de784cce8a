//! The study file (TOML): what is read, before validation. Numbers that a design variable
//! controls are written as the string `"$name"`; every name and number keeps its location in
//! the file so that all problems can be reported at once with their line.

use serde::Deserialize;
use toml::Spanned;

/// A number, or a reference `"$var"` to a design variable.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// A literal.
    Number(f64),
    /// `"$name"`.
    Var(String),
}

/// A 3-vector of [`Value`]s.
pub type Vec3Spec = [Value; 3];

/// The whole study file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Study settings.
    pub study: StudySection,
    /// Motions to evaluate every design on.
    #[serde(default)]
    pub motion: Vec<Spanned<MotionSpec>>,
    /// Devices attached to the model.
    #[serde(default)]
    pub device: Vec<Spanned<DeviceSpec>>,
    /// Masses welded to bodies (hand-held loads), part of the model for every design and the baseline.
    #[serde(default)]
    pub load: Vec<Spanned<LoadSpec>>,
    /// Wrap surfaces added to the model for device paths.
    #[serde(default)]
    pub wrap: Vec<Spanned<WrapSpec>>,
    /// Design variables.
    #[serde(default)]
    pub variable: Vec<Spanned<VariableSpec>>,
    /// What to minimize.
    pub objective: Spanned<ObjectiveSpec>,
    /// How to search.
    #[serde(default)]
    pub search: SearchSpec,
}

/// `[study]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// Study name.
    pub name: String,
    /// Model file, relative to the study file.
    pub model: Spanned<String>,
    /// Lock these coordinates (e.g. free thorax rotations no muscle can drive).
    #[serde(default)]
    pub lock: Vec<Spanned<String>>,
    /// Effort exponent p.
    #[serde(default = "two")]
    pub exponent: f64,
    /// Reserve actuators on every free coordinate with this optimal force (none if absent).
    pub reserve_optimal_force: Option<f64>,
    /// Low-pass cutoff for motion files, Hz.
    pub lowpass_hz: Option<f64>,
}

fn two() -> f64 {
    2.0
}

/// `[[motion]]`: a file, or a generated motion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Name (column in results).
    pub name: String,
    /// Coordinates or states file, relative to the study file.
    pub file: Option<String>,
    /// Time window of a file motion, s.
    pub time_range: Option<[f64; 2]>,
    /// Generated motion: duration, s.
    pub duration_s: Option<f64>,
    /// Generated motion: sample rate, Hz (default 100).
    pub rate_hz: Option<f64>,
    /// Generated motion: per-coordinate trajectories.
    #[serde(default)]
    pub coordinate: Vec<Spanned<CoordinateTrajectory>>,
}

/// A generated coordinate trajectory (angles in degrees for rotational coordinates).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinateTrajectory {
    /// Coordinate name.
    pub name: Spanned<String>,
    /// Hold this value.
    pub constant: Option<f64>,
    /// Minimum-jerk segments through these values (equally spaced in time).
    pub min_jerk: Option<Vec<f64>>,
    /// Cosine between `[from, to]`: from -> to -> from over the duration.
    pub cosine: Option<[f64; 2]>,
}

/// `[[device]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceSpec {
    /// Name.
    pub name: String,
    /// `exotendon`, `cable`, `joint_assist`, `body_force`.
    pub kind: String,
    /// Path points (exotendon, cable).
    #[serde(default)]
    pub point: Vec<Spanned<PointSpec>>,
    /// Wrap surfaces the path uses (model or study wraps): a name, or
    /// `{ name = "...", range = [first, last] }` with OpenSim's 1-based PathWrap point range
    /// (the wrap is tried only on segments between those points; -1 = first/last point).
    #[serde(default)]
    pub wraps: Vec<Spanned<WrapUse>>,
    /// Exotendon stiffness, N/m.
    pub stiffness_npm: Option<Value>,
    /// Exotendon rest length, m.
    pub rest_length_m: Option<Value>,
    /// Exotendon dissipation, s/m (default 0).
    pub dissipation_spm: Option<Value>,
    /// Cable optimal force, N (SO actuator), or joint assistance peak.
    pub optimal_force_n: Option<Value>,
    /// Cable tension profile instead of SO control: `[[t, N], ...]`.
    pub tension_profile: Option<Vec<[f64; 2]>>,
    /// Joint assistance: the coordinate.
    pub coordinate: Option<Spanned<String>>,
    /// Joint assistance profile: `angle` | `id_fraction` | `time` | `gravity_compensation`.
    pub profile: Option<String>,
    /// Table `[[x, y], ...]`: angle (deg) -> moment (N m) or time (s) -> moment.
    pub table: Option<Vec<[f64; 2]>>,
    /// Fraction of the biological ID torque, gravity-compensation gain K, or for `angle` and
    /// `time` profiles a factor on the table's moments (default 1).
    pub gain: Option<Value>,
    /// Body force: body, point in body (m), direction in body.
    pub body: Option<Spanned<String>>,
    /// Body force application point in the body, m.
    pub location_m: Option<Vec3Spec>,
    /// Body force direction in the body frame.
    pub direction: Option<Vec3Spec>,
    /// Body force magnitude, N (or a time table via `table`).
    pub force_n: Option<Value>,
}

/// A wrap surface used by a device path.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum WrapUse {
    /// By name, on the whole path.
    Name(String),
    /// By name, on a point range, with an optional ellipsoid method (`hybrid`, `midpoint`, `axial`).
    Ranged {
        /// Wrap object name.
        name: String,
        /// 1-based `[first, last]` path points (-1 = first/last).
        #[serde(default = "full_range")]
        range: [i32; 2],
        /// Ellipsoid method.
        method: Option<String>,
    },
}

fn full_range() -> [i32; 2] {
    [-1, -1]
}

impl WrapUse {
    /// The wrap object's name.
    pub fn name(&self) -> &str {
        match self {
            WrapUse::Name(n) | WrapUse::Ranged { name: n, .. } => n,
        }
    }
}

/// A path point.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Body name.
    pub body: Spanned<String>,
    /// Location in the body frame, m.
    pub location_m: Vec3Spec,
    /// Skin contact area of the strap, cuff or pad at this point, m^2: its interface pressure
    /// (force / area) is then reported.
    pub contact_area_m2: Option<f64>,
}

/// `[[wrap]]`: a wrap surface added to the model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrapSpec {
    /// Name.
    pub name: String,
    /// Body.
    pub body: Spanned<String>,
    /// `cylinder`, `sphere`, `ellipsoid`.
    pub shape: String,
    /// Radius (cylinder, sphere), m.
    pub radius_m: Option<f64>,
    /// Length (cylinder), m.
    pub length_m: Option<f64>,
    /// Semi-axes (ellipsoid), m.
    pub dimensions_m: Option<[f64; 3]>,
    /// Position in the body, m.
    #[serde(default)]
    pub translation_m: [f64; 3],
    /// Body-fixed XYZ rotation, rad.
    #[serde(default)]
    pub xyz_rotation_rad: [f64; 3],
    /// Quadrant (`all`, `+x`, `-y`, ...).
    pub quadrant: Option<String>,
}

/// `[[load]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Body the mass is welded to.
    pub body: Spanned<String>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mass centre in the body, m.
    pub location_m: [f64; 3],
    /// Principal moments of inertia about its mass centre, body axes, kg m^2.
    #[serde(default)]
    pub inertia_kgm2: [f64; 3],
}

/// `[[variable]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    /// Name (used as `$name`).
    pub name: String,
    /// `[lower, upper]`.
    pub range: [f64; 2],
    /// Grid points (>= 2) for grid search.
    pub steps: Option<usize>,
}

/// `[objective]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// `effort`, `device_force_squared`, `joint_reaction_peak`, `joint_reaction_rss`,
    /// `max_activation_mean`, `max_activation_peak`, `muscle_energy`, `device_energy`,
    /// `device_peak_power`, `device_interface_peak` (largest force at a device attachment, via
    /// point or wrap surface, N; use with `ratio = false`), or `weighted` (with `terms`).
    pub kind: String,
    /// Joint (reaction objectives).
    pub joint: Option<Spanned<String>>,
    /// Frame the reaction is expressed in (`ground`, `child`, `parent`, a body).
    pub frame: Option<String>,
    /// Weighted-sum terms `[[kind, weight], ...]` of ratio-to-baseline objectives.
    pub terms: Option<Vec<(String, f64)>>,
    /// Minimize the ratio to the no-device baseline (default true) or the raw value.
    pub ratio: Option<bool>,
}

/// `[search]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpec {
    /// `grid` (default), `ga`, `cmaes`.
    pub kind: Option<String>,
    /// Random seed.
    pub seed: Option<u64>,
    /// Evaluation budget (CMA-ES) .
    pub budget: Option<usize>,
    /// GA population.
    pub population: Option<usize>,
    /// GA generations.
    pub generations: Option<usize>,
    /// Excluded boxes of the design space: each maps variable names to `[lo, hi]`.
    #[serde(default)]
    pub exclude: Vec<std::collections::BTreeMap<String, [f64; 2]>>,
}
