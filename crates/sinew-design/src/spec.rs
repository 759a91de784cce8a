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
    pub device: Vec<Spanned<crate::device::DeviceSpec>>,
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
    /// The design a `best.toml` describes (its id and scores; not read by the study).
    pub best: Option<toml::Table>,
    /// Subjects: the study runs once per subject on the model scaled to it (see `subject.rs`).
    #[serde(default)]
    pub subject: Vec<Spanned<crate::subject::SubjectSpec>>,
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
    /// Effort exponent p (1 to 20).
    #[serde(default = "two")]
    pub exponent: Spanned<f64>,
    /// Reserve actuators on every free coordinate with this optimal force (none if absent).
    pub reserve_optimal_force: Option<Spanned<f64>>,
    /// Low-pass cutoff for motion files, Hz.
    pub lowpass_hz: Option<Spanned<f64>>,
    /// Largest study size accepted, in design-frames (designs x frames of all motions); default
    /// [`crate::study::Limits::default`].
    pub max_design_frames: Option<u64>,
    /// Largest generated motion accepted, in frames; default [`crate::study::Limits::default`].
    pub max_motion_frames: Option<u64>,
}

fn two() -> Spanned<f64> {
    Spanned::new(0..0, 2.0)
}

/// `[[motion]]`: a file, or a generated motion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Name (column in results).
    pub name: String,
    /// Coordinates or states file, relative to the study file.
    pub file: Option<String>,
    /// Marker trial (`.trc`), relative to the study file: the motion is its marker IK on the
    /// study's (or subject's) model (see `trial.rs`).
    pub markers: Option<Spanned<String>>,
    /// `<InverseKinematicsTool>` setup for `markers` (IKTaskSet weights and coordinate tasks,
    /// accuracy, coordinate_file); without it every model marker of the trial weighs 1.
    pub ik_setup: Option<Spanned<String>>,
    /// OpenSense orientations (`.sto` of quaternions), relative to the study file: the motion is
    /// its IMU IK on the study's model, which must carry the IMU frames (see `trial.rs`).
    pub orientations: Option<Spanned<String>>,
    /// `<IMUInverseKinematicsTool>` setup for `orientations` (sensor_to_opensim_rotations,
    /// orientation_weights).
    pub imu_ik_setup: Option<Spanned<String>>,
    /// Time window of a file motion, s.
    pub time_range: Option<[f64; 2]>,
    /// Generated motion: duration, s.
    pub duration_s: Option<f64>,
    /// Generated motion: sample rate, Hz (default 100).
    pub rate_hz: Option<f64>,
    /// Generated motion: per-coordinate trajectories.
    #[serde(default)]
    pub coordinate: Vec<Spanned<CoordinateTrajectory>>,
    /// OpenSim external loads file (ground reactions), relative to the study file: applied in
    /// the motion's SO problems, inverse dynamics and joint reactions.
    pub external_loads: Option<String>,
    /// EMG of the trial (`.anc`, `.csv`, `.sto`/`.mot` or `.c3d` analog channels), relative to the
    /// study file; needs `emg_map`. The output writer resamples its envelopes to the motion's
    /// frames into `emg_<motion>.csv` (see `emg.rs`).
    pub emg: Option<Spanned<String>>,
    /// Channel → muscles map of `emg` (`channel,muscle[;muscle...]` lines), relative to the study file.
    pub emg_map: Option<Spanned<String>>,
    /// EMG processing recipe: `seed001` (default) or `rajagopal`.
    pub emg_recipe: Option<Spanned<String>>,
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
    /// Grid points (a whole number >= 2) for grid search (read as any number, checked in `study.rs`).
    pub steps: Option<Spanned<toml::Value>>,
}

/// `[objective]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// `effort`, `device_force_squared`, `joint_reaction_peak`, `joint_reaction_rss`,
    /// `max_activation_mean`, `max_activation_peak`, `muscle_energy`, `device_energy`,
    /// `device_peak_power`, `device_interface_peak` (largest force at a device attachment, via
    /// point or wrap surface, N; use with `ratio = false`), `metabolic_energy` (the model's
    /// Umberger2010 probe, or OpenSim's defaults on every muscle, on the SO activations with
    /// rigid tendons, J), or `weighted` (with `terms`).
    pub kind: ObjectiveKind,
    /// Joint (reaction objectives).
    pub joint: Option<Spanned<String>>,
    /// Frame the reaction is expressed in (`ground`, `child`, `parent`, a body).
    pub frame: Option<String>,
    /// Weighted-sum terms `[[kind, weight], ...]` of ratio-to-baseline objectives.
    pub terms: Option<Vec<(Metric, f64)>>,
    /// Minimize the ratio to the no-device baseline (default true) or the raw value.
    pub ratio: Option<bool>,
}

/// `[search]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpec {
    /// `grid` (default), `ga`, `cmaes`.
    #[serde(default)]
    pub kind: SearchKind,
    /// Random seed (a whole number >= 0; numbers are checked in `study.rs`).
    pub seed: Option<Spanned<toml::Value>>,
    /// Evaluation budget (CMA-ES, >= 1).
    pub budget: Option<Spanned<toml::Value>>,
    /// GA population (>= 1).
    pub population: Option<Spanned<toml::Value>>,
    /// GA generations (>= 1).
    pub generations: Option<Spanned<toml::Value>>,
    /// Excluded boxes of the design space: each maps variable names to `[lo, hi]`.
    #[serde(default)]
    pub exclude: Vec<std::collections::BTreeMap<String, [f64; 2]>>,
}

/// A search strategy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchKind {
    /// Full-factorial grid (every variable needs `steps`).
    #[default]
    Grid,
    /// Real-coded genetic algorithm (`population`, `generations`, `seed`).
    Ga,
    /// CMA-ES (`budget`, `seed`).
    Cmaes,
}

/// A metric of one design on one motion (see [`crate::objective::Metrics`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// `∫ Σ_all actuators |x|^p dt`.
    Effort,
    /// `∫ Σ_muscles |a|^p dt`.
    MuscleEffort,
    /// `∫ Σ_devices F^2 dt`.
    DeviceForceSquared,
    /// Peak joint reaction force.
    JointReactionPeak,
    /// Root-sum-square joint reaction force.
    JointReactionRss,
    /// Mean largest activation.
    MaxActivationMean,
    /// Peak activation.
    MaxActivationPeak,
    /// Muscle mechanical energy.
    MuscleEnergy,
    /// Device energy.
    DeviceEnergy,
    /// Device peak power.
    DevicePeakPower,
    /// Largest force at a device attachment.
    DeviceInterfacePeak,
    /// Largest interface pressure.
    DeviceInterfacePressurePeak,
    /// Muscle metabolic energy (Umberger2010 probe, rigid tendons, SO activations), J.
    MetabolicEnergy,
    /// Largest contact-node pressure of any contact cuff, kPa.
    ContactPressurePeak,
    /// Largest fraction of the motion a contact cuff spends above its pressure pain threshold.
    ContactAbovePptFraction,
    /// Largest shear / normal force ratio of a loaded contact node.
    ContactShearNormalPeak,
    /// Joint reaction peak minus that of the same design with its cuffs' misalignment set to 0, N.
    ContactReactionChange,
}

impl Metric {
    /// The name in study files and results.csv headers.
    pub fn name(&self) -> &'static str {
        match self {
            Metric::Effort => "effort",
            Metric::MuscleEffort => "muscle_effort",
            Metric::DeviceForceSquared => "device_force_squared",
            Metric::JointReactionPeak => "joint_reaction_peak",
            Metric::JointReactionRss => "joint_reaction_rss",
            Metric::MaxActivationMean => "max_activation_mean",
            Metric::MaxActivationPeak => "max_activation_peak",
            Metric::MuscleEnergy => "muscle_energy",
            Metric::DeviceEnergy => "device_energy",
            Metric::DevicePeakPower => "device_peak_power",
            Metric::DeviceInterfacePeak => "device_interface_peak",
            Metric::DeviceInterfacePressurePeak => "device_interface_pressure_peak",
            Metric::MetabolicEnergy => "metabolic_energy",
            Metric::ContactPressurePeak => "contact_pressure_peak",
            Metric::ContactAbovePptFraction => "contact_above_ppt_fraction",
            Metric::ContactShearNormalPeak => "contact_shear_normal_peak",
            Metric::ContactReactionChange => "contact_reaction_change",
        }
    }

    /// True for the joint reaction metrics (they need `joint`).
    pub fn needs_joint(&self) -> bool {
        matches!(self, Metric::JointReactionPeak | Metric::JointReactionRss | Metric::ContactReactionChange)
    }
}

/// `[objective] kind`: one metric, or `weighted` (a sum of metric ratios, `terms`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub enum ObjectiveKind {
    /// One metric.
    Metric(Metric),
    /// `weighted`.
    Weighted,
}

impl Metric {
    /// Every metric.
    pub const ALL: [Metric; 17] = [
        Metric::Effort,
        Metric::MuscleEffort,
        Metric::DeviceForceSquared,
        Metric::JointReactionPeak,
        Metric::JointReactionRss,
        Metric::MaxActivationMean,
        Metric::MaxActivationPeak,
        Metric::MuscleEnergy,
        Metric::DeviceEnergy,
        Metric::DevicePeakPower,
        Metric::DeviceInterfacePeak,
        Metric::DeviceInterfacePressurePeak,
        Metric::MetabolicEnergy,
        Metric::ContactPressurePeak,
        Metric::ContactAbovePptFraction,
        Metric::ContactShearNormalPeak,
        Metric::ContactReactionChange,
    ];
}

/// An objective `kind` that names no metric and is not `weighted`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("objective kind '{kind}' is not one of {}, weighted", Metric::ALL.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "))]
pub struct UnknownObjectiveKind {
    /// The kind as written.
    pub kind: String,
}

impl TryFrom<String> for ObjectiveKind {
    type Error = UnknownObjectiveKind;
    fn try_from(s: String) -> Result<Self, UnknownObjectiveKind> {
        if s == "weighted" {
            return Ok(ObjectiveKind::Weighted);
        }
        Metric::ALL.into_iter().find(|m| m.name() == s).map(ObjectiveKind::Metric).ok_or(UnknownObjectiveKind { kind: s })
    }
}

impl ObjectiveKind {
    /// The name in study files and results.csv headers.
    pub fn name(&self) -> &'static str {
        match self {
            ObjectiveKind::Metric(m) => m.name(),
            ObjectiveKind::Weighted => "weighted",
        }
    }
}
