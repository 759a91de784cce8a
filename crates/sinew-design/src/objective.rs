//! Design objectives, each computed per motion from the per-frame solution and reported
//! as a ratio to the no-device baseline on the same motion.

use crate::spec::{Metric, ObjectiveKind};

/// Every metric of one design on one motion.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Metrics {
    /// `∫ Σ_all actuators |x|^p dt` (OpenSim SO objective integrated).
    pub effort: f64,
    /// `∫ Σ_muscles |a|^p dt`.
    pub muscle_effort: f64,
    /// `∫ Σ_devices F^2 dt` (N^2 s), device tensions/forces.
    pub device_force_squared: f64,
    /// Mean over frames of the largest muscle activation.
    pub max_activation_mean: f64,
    /// Largest muscle activation over the motion.
    pub max_activation_peak: f64,
    /// Muscle mechanical energy `∫ Σ |F_T L-dot| dt` (J) (= `∫ Σ |f_CE v_CE| dt` with a rigid tendon).
    pub muscle_energy: f64,
    /// Device energy `∫ Σ |P| dt` (J).
    pub device_energy: f64,
    /// Largest device power magnitude (W).
    pub device_peak_power: f64,
    /// Peak magnitude of the joint reaction force (N).
    pub joint_reaction_peak: f64,
    /// Root-sum-square over time of the reaction force magnitude, `sqrt(∫ |F|^2 dt)` (N s^0.5).
    pub joint_reaction_rss: f64,
    /// Largest force a path device applies at one of its attachments, via points or wrap
    /// surfaces (N; 0 without path devices): the load on the worst cuff, strap or bracket.
    pub device_interface_peak: f64,
    /// Largest interface pressure (kPa) over the device points that give a `contact_area_m2`
    /// (force / area; 0 if none does).
    pub device_interface_pressure_peak: f64,
    /// Muscle metabolic energy `∫ Ė dt` (J): the study's Umberger2010 probe on each frame's SO
    /// activations (= excitations) with rigid tendons (fibre velocity from the path).
    pub metabolic_energy: f64,
    /// Largest contact-node pressure (kPa) of the contact cuffs (0 without).
    pub contact_pressure_peak: f64,
    /// Largest fraction of the frames a contact cuff has a node above its PPT.
    pub contact_above_ppt_fraction: f64,
    /// Largest shear / normal ratio of a loaded contact node.
    pub contact_shear_normal_peak: f64,
    /// Joint reaction peak minus the same design's with zero misalignment, N.
    pub contact_reaction_change: f64,
}

impl Metrics {
    /// The value of metric `m`.
    pub fn get(&self, m: Metric) -> f64 {
        match m {
            Metric::Effort => self.effort,
            Metric::MuscleEffort => self.muscle_effort,
            Metric::DeviceForceSquared => self.device_force_squared,
            Metric::MaxActivationMean => self.max_activation_mean,
            Metric::MaxActivationPeak => self.max_activation_peak,
            Metric::MuscleEnergy => self.muscle_energy,
            Metric::DeviceEnergy => self.device_energy,
            Metric::DevicePeakPower => self.device_peak_power,
            Metric::JointReactionPeak => self.joint_reaction_peak,
            Metric::JointReactionRss => self.joint_reaction_rss,
            Metric::DeviceInterfacePeak => self.device_interface_peak,
            Metric::DeviceInterfacePressurePeak => self.device_interface_pressure_peak,
            Metric::MetabolicEnergy => self.metabolic_energy,
            Metric::ContactPressurePeak => self.contact_pressure_peak,
            Metric::ContactAbovePptFraction => self.contact_above_ppt_fraction,
            Metric::ContactShearNormalPeak => self.contact_shear_normal_peak,
            Metric::ContactReactionChange => self.contact_reaction_change,
        }
    }
}

/// A compiled objective: what to minimize per motion.
#[derive(Clone, Debug)]
pub struct Objective {
    /// The kind as written (results.csv column names).
    pub kind: ObjectiveKind,
    /// Weighted terms (metric, weight); one term of weight 1 for a single metric.
    pub terms: Vec<(Metric, f64)>,
    /// Minimize the ratio to the no-device baseline (true) or the raw value.
    pub ratio: bool,
    /// Joint reaction to compute, if a term needs one: joint and the frame it is expressed in.
    pub joint: Option<(sinew_model::JointId, String)>,
}

impl Objective {
    /// The objective of a design's metrics `e` against the baseline's `base` on one motion: the
    /// metric (as a ratio to the baseline unless `ratio = false`), or the weighted sum of ratios.
    pub fn score(&self, e: &Metrics, base: &Metrics) -> f64 {
        let one = |m: Metric| if self.ratio { ratio(e.get(m), base.get(m)) } else { e.get(m) };
        match self.kind {
            ObjectiveKind::Weighted => self.terms.iter().map(|(m, w)| w * one(*m)).sum(),
            ObjectiveKind::Metric(m) => one(m),
        }
    }
}

/// Ratio `value / baseline`, exactly 1 when both are equal (slack devices), NaN-free:
/// a zero baseline gives the raw value.
pub fn ratio(value: f64, baseline: f64) -> f64 {
    if value == baseline {
        1.0
    } else if baseline.abs() > 0.0 {
        value / baseline
    } else {
        value
    }
}

/// Trapezoid integral of `y` over `t`.
pub fn integrate(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2).zip(y.windows(2)).map(|(t, y)| 0.5 * (t[1] - t[0]) * (y[0] + y[1])).sum()
}
