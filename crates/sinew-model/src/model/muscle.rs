//! Muscle parameters as read from `.osim` files (the force laws live in `sinew-dynamics`).
//!
//! [`parse_muscle`] reads the scalar and curve properties of one muscle element the way
//! OpenSim 4.6 does: it applies the XML upgrades of old documents (`pennation_angle`
//! up to 20301, the 30513 `min_control`/`max_control` rule, `isDisabled` before 30509),
//! takes unset properties from the model's `<defaults>` block and then from the class
//! defaults, applies the Millard load-time curve adjustments, and reports the
//! property checks OpenSim performs when the model is finalized as errors.
//! The muscle's path is not read here.

// The checks are written `!(x > bound)` on purpose: a NaN parameter must fail them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::io::osim::functions::function_prop;
use crate::io::osim::xml::{child, elements, err, numbers, XResult, XmlErr};
use crate::math::function::Function;
use roxmltree::Node;

/// SimTK `SignificantReal` = eps^(7/8).
const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
/// SimTK `SqrtEps`.
const SQRT_EPS: f64 = 1.4901161193847656e-8;
/// Millard fibre damping below this value is switched off (set to 0).
pub const MILLARD_MIN_NONZERO_DAMPING: f64 = 0.001;

/// Parameters common to all muscles, plus the law-specific ones.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleParams {
    /// `max_isometric_force`, N.
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length`, m.
    pub optimal_fiber_length_m: f64,
    /// `tendon_slack_length`, m.
    pub tendon_slack_length_m: f64,
    /// `pennation_angle_at_optimal`, rad.
    pub pennation_angle_at_optimal_rad: f64,
    /// `max_contraction_velocity`, optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
    /// `[min_control, max_control]` after OpenSim's defaults and upgrades
    /// (Thelen2003Muscle and Millard2012EquilibriumMuscle default `min_control` = 0.01).
    pub control_range: [f64; 2],
    /// `ignore_tendon_compliance`.
    pub ignore_tendon_compliance: bool,
    /// `ignore_activation_dynamics`.
    pub ignore_activation_dynamics: bool,
    /// `appliesForce` (old files: the negation of `isDisabled`), default true.
    pub applies_force: bool,
    /// `optimal_force` (PathActuator property; only enters OpenSim's stress output), N.
    pub optimal_force_n: f64,
    /// The force law.
    pub law: MuscleLaw,
}

/// Which muscle class, and its class-specific parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum MuscleLaw {
    /// `Thelen2003Muscle`.
    Thelen2003(Thelen2003Params),
    /// `Thelen2003Muscle_Deprecated`.
    Thelen2003Deprecated(Thelen2003DeprecatedParams),
    /// `Millard2012EquilibriumMuscle` (curve parameters after the load-time adjustments).
    Millard2012(Millard2012Params),
    /// `RigidTendonMuscle`.
    RigidTendon(RigidTendonParams),
    /// `Schutte1993Muscle_Deprecated` (parameters only: sinew has no force law for it, so an
    /// analysis that needs its force reports the muscle by name).
    Schutte1993Deprecated(Schutte1993DeprecatedParams),
    /// `Delp1990Muscle_Deprecated` (parameters only, as for Schutte1993).
    Delp1990Deprecated(Delp1990DeprecatedParams),
}

/// `Delp1990Muscle_Deprecated` parameters as written in the file (`None` where absent: sinew
/// has no force law for this class, so OpenSim's class defaults are not reproduced).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Delp1990DeprecatedParams {
    /// `time_scale`, s.
    pub time_scale_s: Option<f64>,
    /// `activation1`.
    pub activation1: Option<f64>,
    /// `activation2`.
    pub activation2: Option<f64>,
    /// `mass`: normalized fibre mass.
    pub mass: Option<f64>,
    /// `tendon_force_length_curve`.
    pub tendon_force_length_curve: Option<Function>,
    /// `active_force_length_curve`.
    pub active_force_length_curve: Option<Function>,
    /// `passive_force_length_curve`.
    pub passive_force_length_curve: Option<Function>,
    /// `force_velocity_curve`.
    pub force_velocity_curve: Option<Function>,
}

/// `Schutte1993Muscle_Deprecated` parameters (OpenSim defaults in [`Default`], curves as read).
#[derive(Clone, Debug, PartialEq)]
pub struct Schutte1993DeprecatedParams {
    /// `time_scale`: scale of the activation/fibre dynamics, s (default 0.1).
    pub time_scale_s: f64,
    /// `activation1`: activation rate parameter (default 7.667).
    pub activation1: f64,
    /// `activation2`: activation rate parameter (default 1.459).
    pub activation2: f64,
    /// `damping`: normalized fibre damping (default 0.1).
    pub damping: f64,
    /// `tendon_force_length_curve`: normalized tendon force of tendon strain (if given).
    pub tendon_force_length_curve: Option<Function>,
    /// `active_force_length_curve`: of normalized fibre length (if given).
    pub active_force_length_curve: Option<Function>,
    /// `passive_force_length_curve`: of normalized fibre length (if given).
    pub passive_force_length_curve: Option<Function>,
}

impl Default for Schutte1993DeprecatedParams {
    fn default() -> Self {
        Schutte1993DeprecatedParams {
            time_scale_s: 0.1,
            activation1: 7.667,
            activation2: 1.459,
            damping: 0.1,
            tendon_force_length_curve: None,
            active_force_length_curve: None,
            passive_force_length_curve: None,
        }
    }
}

/// `Thelen2003Muscle` parameters (OpenSim defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Thelen2003Params {
    /// `FmaxTendonStrain`: tendon strain at maximum isometric force (default 0.04).
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain`: passive fibre strain at maximum isometric force (default 0.6).
    pub fmax_muscle_strain: f64,
    /// `KshapeActive`: shape factor of the Gaussian active force-length curve (default 0.45).
    pub kshape_active: f64,
    /// `KshapePassive`: exponential shape factor of the passive curve (default 5).
    pub kshape_passive: f64,
    /// `Af`: force-velocity shape factor (default 0.25).
    pub af: f64,
    /// `Flen`: maximum normalized lengthening force (default 1.4).
    pub flen: f64,
    /// `fv_linear_extrap_threshold`: fraction of `Flen` where the f-v curve becomes linear (default 0.95).
    pub fv_linear_extrap_threshold: f64,
    /// `maximum_pennation_angle`, rad (default acos(0.1)).
    pub maximum_pennation_angle_rad: f64,
    /// `activation_time_constant`, s (default 0.015).
    pub activation_time_constant_s: f64,
    /// `deactivation_time_constant`, s (default 0.050).
    pub deactivation_time_constant_s: f64,
    /// `minimum_activation` (default 0.01; at least 0.01 in 4.6).
    pub minimum_activation: f64,
    /// `default_activation`: the activation state a simulation starts from (default 0.05).
    pub default_activation: f64,
    /// `default_fiber_length`, m: the fibre-length state a simulation starts from before
    /// equilibration (`None` = the optimal fibre length).
    pub default_fiber_length_m: Option<f64>,
}

impl Default for Thelen2003Params {
    fn default() -> Self {
        Thelen2003Params {
            fmax_tendon_strain: 0.04,
            fmax_muscle_strain: 0.6,
            kshape_active: 0.45,
            kshape_passive: 5.0,
            af: 0.25,
            flen: 1.4,
            fv_linear_extrap_threshold: 0.95,
            maximum_pennation_angle_rad: 0.1f64.acos(),
            activation_time_constant_s: 0.015,
            deactivation_time_constant_s: 0.050,
            minimum_activation: 0.01,
            default_activation: 0.05,
            default_fiber_length_m: None,
        }
    }
}

/// `Thelen2003Muscle_Deprecated` parameters (OpenSim defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Thelen2003DeprecatedParams {
    /// `activation_time_constant`, s (default 0.01).
    pub activation_time_constant_s: f64,
    /// `deactivation_time_constant`, s (default 0.04).
    pub deactivation_time_constant_s: f64,
    /// `Vmax`: maximum contraction velocity at full activation, optimal lengths/s (default 10).
    /// Used only by the deprecated forward dynamics, not by the force per activation.
    pub vmax: f64,
    /// `Vmax0`: maximum contraction velocity at low activation, optimal lengths/s (default 5).
    pub vmax0: f64,
    /// `FmaxTendonStrain` (default 0.033).
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` (default 0.6).
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` (default 0.5).
    pub kshape_active: f64,
    /// `KshapePassive` (default 4).
    pub kshape_passive: f64,
    /// `damping`: normalized passive damping of the contractile element (default 0.05).
    pub damping: f64,
    /// `Af` (default 0.3).
    pub af: f64,
    /// `Flen` (default 1.8).
    pub flen: f64,
}

impl Default for Thelen2003DeprecatedParams {
    fn default() -> Self {
        Thelen2003DeprecatedParams {
            activation_time_constant_s: 0.01,
            deactivation_time_constant_s: 0.04,
            vmax: 10.0,
            vmax0: 5.0,
            fmax_tendon_strain: 0.033,
            fmax_muscle_strain: 0.6,
            kshape_active: 0.5,
            kshape_passive: 4.0,
            damping: 0.05,
            af: 0.3,
            flen: 1.8,
        }
    }
}

/// `Millard2012EquilibriumMuscle` parameters (OpenSim defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Millard2012Params {
    /// `fiber_damping` β, normalized (default 0.1; values below 0.001 become 0).
    pub fiber_damping: f64,
    /// `default_activation` (default 0.05).
    pub default_activation: f64,
    /// `default_fiber_length`, m (`None` = the optimal fibre length).
    pub default_fiber_length_m: Option<f64>,
    /// `activation_time_constant`, s (default 0.010).
    pub activation_time_constant_s: f64,
    /// `deactivation_time_constant`, s (default 0.040).
    pub deactivation_time_constant_s: f64,
    /// `minimum_activation` (default 0.01).
    pub minimum_activation: f64,
    /// `maximum_pennation_angle`, rad (default acos(0.1)).
    pub maximum_pennation_angle_rad: f64,
    /// `ActiveForceLengthCurve`.
    pub active_force_length: ActiveForceLengthCurveParams,
    /// `ForceVelocityCurve`.
    pub force_velocity: ForceVelocityCurveParams,
    /// `FiberForceLengthCurve`.
    pub fiber_force_length: FiberForceLengthCurveParams,
    /// `TendonForceLengthCurve`.
    pub tendon_force_length: TendonForceLengthCurveParams,
}

impl Default for Millard2012Params {
    fn default() -> Self {
        Millard2012Params {
            fiber_damping: 0.1,
            default_activation: 0.05,
            default_fiber_length_m: None,
            activation_time_constant_s: 0.010,
            deactivation_time_constant_s: 0.040,
            minimum_activation: 0.01,
            maximum_pennation_angle_rad: 0.1f64.acos(),
            active_force_length: ActiveForceLengthCurveParams::default(),
            force_velocity: ForceVelocityCurveParams::default(),
            fiber_force_length: FiberForceLengthCurveParams::default(),
            tendon_force_length: TendonForceLengthCurveParams::default(),
        }
    }
}

impl Millard2012Params {
    /// True if the fibre damping is in use (β ≥ 0.001).
    pub fn uses_fiber_damping(&self) -> bool {
        self.fiber_damping >= MILLARD_MIN_NONZERO_DAMPING
    }

    /// OpenSim's load-time adjustments (`extendFinalizeFromProperties`), idempotent:
    /// β < 0.001 becomes 0; for a compliant tendon without damping ("classic Hill") the
    /// active force-length minimum is raised to ≥ 0.1 and both `*_slope_at_vmax` to
    /// ≥ half the `*_slope_near_vmax`; otherwise (damped, or rigid tendon) the active
    /// force-length minimum and both `*_slope_at_vmax` are set to 0 and
    /// `minimum_activation` is clamped to ≤ 1.
    pub fn apply_load_time_adjustments(&mut self, ignore_tendon_compliance: bool) {
        if self.fiber_damping < MILLARD_MIN_NONZERO_DAMPING {
            self.fiber_damping = 0.0;
        }
        let classic_hill = !ignore_tendon_compliance && !self.uses_fiber_damping();
        let fv = &mut self.force_velocity;
        if classic_hill {
            if self.active_force_length.minimum_value < 0.1 {
                self.active_force_length.minimum_value = 0.1;
            }
            if fv.concentric_slope_at_vmax < 0.5 * fv.concentric_slope_near_vmax {
                fv.concentric_slope_at_vmax = 0.5 * fv.concentric_slope_near_vmax;
            }
            if fv.eccentric_slope_at_vmax < 0.5 * fv.eccentric_slope_near_vmax {
                fv.eccentric_slope_at_vmax = 0.5 * fv.eccentric_slope_near_vmax;
            }
        } else {
            let a = self.minimum_activation;
            if a > 1.0 {
                self.minimum_activation = 1.0;
            }
            if self.active_force_length.minimum_value > 0.0 {
                self.active_force_length.minimum_value = 0.0;
            }
            if fv.concentric_slope_at_vmax > 0.0 {
                fv.concentric_slope_at_vmax = 0.0;
            }
            if fv.eccentric_slope_at_vmax > 0.0 {
                fv.eccentric_slope_at_vmax = 0.0;
            }
        }
    }
}

/// `ActiveForceLengthCurve` properties (normalized fibre lengths; defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveForceLengthCurveParams {
    /// `min_norm_active_fiber_length` (default 0.47 − 0.0259 = 0.4441).
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length` (default 0.73).
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length` (default 1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope` (default 0.8616).
    pub shallow_ascending_slope: f64,
    /// `minimum_value` (default 0.1; see [`Millard2012Params::apply_load_time_adjustments`]).
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthCurveParams {
    fn default() -> Self {
        ActiveForceLengthCurveParams {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

/// `ForceVelocityCurve` properties (velocity normalized by `l_o v_max`, lengthening positive).
#[derive(Clone, Debug, PartialEq)]
pub struct ForceVelocityCurveParams {
    /// `concentric_slope_at_vmax` (default 0).
    pub concentric_slope_at_vmax: f64,
    /// `concentric_slope_near_vmax` (default 0.25).
    pub concentric_slope_near_vmax: f64,
    /// `isometric_slope` (default 5).
    pub isometric_slope: f64,
    /// `eccentric_slope_at_vmax` (default 0).
    pub eccentric_slope_at_vmax: f64,
    /// `eccentric_slope_near_vmax` (default 0.15).
    pub eccentric_slope_near_vmax: f64,
    /// `max_eccentric_velocity_force_multiplier` (default 1.4).
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `concentric_curviness` in [0, 1] (default 0.6).
    pub concentric_curviness: f64,
    /// `eccentric_curviness` in [0, 1] (default 0.9).
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityCurveParams {
    fn default() -> Self {
        ForceVelocityCurveParams {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// `FiberForceLengthCurve` properties. The three optional ones must be all set or all absent.
#[derive(Clone, Debug, PartialEq)]
pub struct FiberForceLengthCurveParams {
    /// `strain_at_zero_force` (default 0).
    pub strain_at_zero_force: f64,
    /// `strain_at_one_norm_force` (default 0.7).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_low_force` (absent: 0.2).
    pub stiffness_at_low_force: Option<f64>,
    /// `stiffness_at_one_norm_force` (absent: 2/(e1 − e0)).
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `curviness` (absent: 0.75).
    pub curviness: Option<f64>,
}

impl Default for FiberForceLengthCurveParams {
    fn default() -> Self {
        FiberForceLengthCurveParams {
            strain_at_zero_force: 0.0,
            strain_at_one_norm_force: 0.7,
            stiffness_at_low_force: None,
            stiffness_at_one_norm_force: None,
            curviness: None,
        }
    }
}

impl FiberForceLengthCurveParams {
    /// `(stiffness_at_low_force, stiffness_at_one_norm_force, curviness)` in use; `None` if
    /// only some of the optional properties are set (an OpenSim error).
    pub fn resolved(&self) -> Option<(f64, f64, f64)> {
        match (self.stiffness_at_low_force, self.stiffness_at_one_norm_force, self.curviness) {
            (Some(kl), Some(ki), Some(c)) => Some((kl, ki, c)),
            (None, None, None) => Some((0.2, 2.0 / (self.strain_at_one_norm_force - self.strain_at_zero_force), 0.75)),
            _ => None,
        }
    }
}

/// `TendonForceLengthCurve` properties. The three optional ones must be all set or all absent.
#[derive(Clone, Debug, PartialEq)]
pub struct TendonForceLengthCurveParams {
    /// `strain_at_one_norm_force` (default 0.049).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_one_norm_force` (absent: 1.375/e).
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `norm_force_at_toe_end` (absent: 2/3).
    pub norm_force_at_toe_end: Option<f64>,
    /// `curviness` (absent: 0.5).
    pub curviness: Option<f64>,
}

impl Default for TendonForceLengthCurveParams {
    fn default() -> Self {
        TendonForceLengthCurveParams { strain_at_one_norm_force: 0.049, stiffness_at_one_norm_force: None, norm_force_at_toe_end: None, curviness: None }
    }
}

impl TendonForceLengthCurveParams {
    /// `(stiffness_at_one_norm_force, norm_force_at_toe_end, curviness)` in use; `None` if
    /// only some of the optional properties are set (an OpenSim error).
    pub fn resolved(&self) -> Option<(f64, f64, f64)> {
        match (self.stiffness_at_one_norm_force, self.norm_force_at_toe_end, self.curviness) {
            (Some(k), Some(f), Some(c)) => Some((k, f, c)),
            (None, None, None) => Some((1.375 / self.strain_at_one_norm_force, 2.0 / 3.0, 0.5)),
            _ => None,
        }
    }
}

/// `RigidTendonMuscle` parameters: three functions of normalized fibre length / velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidTendonParams {
    /// `active_force_length_curve` (default: OpenSim's 21-knot `SimmSpline`).
    pub active_force_length_curve: Function,
    /// `passive_force_length_curve` (default: 13-knot `SimmSpline`; values clamped to [0, 10]).
    pub passive_force_length_curve: Function,
    /// `force_velocity_curve` (default: 42-knot `SimmSpline` over normalized velocity).
    pub force_velocity_curve: Function,
}

impl Default for RigidTendonParams {
    fn default() -> Self {
        let spline = |x: &[f64], y: &[f64]| Function::simm_spline(x.to_vec(), y.to_vec()).expect("valid default knots");
        RigidTendonParams {
            active_force_length_curve: spline(&RIGID_AFL_X, &RIGID_AFL_Y),
            passive_force_length_curve: spline(&RIGID_PFL_X, &RIGID_PFL_Y),
            force_velocity_curve: spline(&RIGID_FV_X, &RIGID_FV_Y),
        }
    }
}

// Default knots of RigidTendonMuscle (RigidTendonMuscle.cpp, constructProperties).
const RIGID_AFL_X: [f64; 21] = [
    -5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.5, 1.615385, 2.0,
    2.961538, 3.692308, 5.461538, 9.901902,
];
const RIGID_AFL_Y: [f64; 21] = [
    0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0.193821, 0.133252,
    0.072683, 0.044417, 0.036341, 0.021899, 0.007332,
];
const RIGID_PFL_X: [f64; 13] = [-5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0];
const RIGID_PFL_Y: [f64; 13] = [0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0];
const RIGID_FV_X: [f64; 42] = [
    -1.001, -1.0, -0.95, -0.9, -0.85, -0.8, -0.75, -0.7, -0.65, -0.6, -0.55, -0.5, -0.45, -0.4, -0.35, -0.3, -0.25, -0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1,
    0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0,
];
const RIGID_FV_Y: [f64; 42] = [
    0.0, 0.0, 0.010417, 0.021739, 0.034091, 0.047619, 0.0625, 0.078947, 0.097222, 0.117647, 0.140625, 0.166667, 0.196429, 0.230769, 0.270833, 0.318182, 0.375,
    0.444444, 0.53125, 0.642857, 0.791667, 1.0, 1.482014, 1.601571, 1.655791, 1.686739, 1.706751, 1.720753, 1.731099, 1.739055, 1.745365, 1.75049, 1.754736,
    1.758312, 1.761364, 1.763999, 1.766298, 1.768321, 1.770115, 1.771717, 1.773155, 1.774455,
];

impl MuscleLaw {
    /// The class defaults for an OpenSim muscle type name, or `None` if unsupported.
    pub fn default_for(type_name: &str) -> Option<MuscleLaw> {
        Some(match type_name {
            "Thelen2003Muscle" => MuscleLaw::Thelen2003(Thelen2003Params::default()),
            "Thelen2003Muscle_Deprecated" => MuscleLaw::Thelen2003Deprecated(Thelen2003DeprecatedParams::default()),
            "Millard2012EquilibriumMuscle" => MuscleLaw::Millard2012(Millard2012Params::default()),
            "RigidTendonMuscle" => MuscleLaw::RigidTendon(RigidTendonParams::default()),
            "Schutte1993Muscle_Deprecated" => MuscleLaw::Schutte1993Deprecated(Schutte1993DeprecatedParams::default()),
            "Delp1990Muscle_Deprecated" => MuscleLaw::Delp1990Deprecated(Delp1990DeprecatedParams::default()),
            _ => return None,
        })
    }

    /// OpenSim class name of the law.
    pub fn type_name(&self) -> &'static str {
        match self {
            MuscleLaw::Thelen2003(_) => "Thelen2003Muscle",
            MuscleLaw::Thelen2003Deprecated(_) => "Thelen2003Muscle_Deprecated",
            MuscleLaw::Millard2012(_) => "Millard2012EquilibriumMuscle",
            MuscleLaw::RigidTendon(_) => "RigidTendonMuscle",
            MuscleLaw::Schutte1993Deprecated(_) => "Schutte1993Muscle_Deprecated",
            MuscleLaw::Delp1990Deprecated(_) => "Delp1990Muscle_Deprecated",
        }
    }

    /// The default `min_control` of the class (Thelen/Millard: `minimum_activation`'s default 0.01, others 0).
    pub fn default_min_control(&self) -> f64 {
        match self {
            MuscleLaw::Thelen2003(_) | MuscleLaw::Millard2012(_) => 0.01,
            MuscleLaw::Thelen2003Deprecated(_) | MuscleLaw::RigidTendon(_) | MuscleLaw::Schutte1993Deprecated(_) | MuscleLaw::Delp1990Deprecated(_) => 0.0,
        }
    }
}

/// A parameter that OpenSim rejects when the model is finalized.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("property '{property}': {message}")]
pub struct MuscleParamError {
    /// The offending property, e.g. `minimum_activation` or `ForceVelocityCurve/isometric_slope`.
    pub property: String,
    /// What is wrong.
    pub message: String,
}

fn perr(property: &str, message: impl Into<String>) -> MuscleParamError {
    MuscleParamError { property: property.to_string(), message: message.into() }
}

impl MuscleParams {
    /// A muscle of the given law with OpenSim's base-class defaults (F_max 1000 N,
    /// l_o 0.1 m, l_ts 0.2 m, φ_o 0, v_max 10, controls `[class default, 1]`).
    pub fn new(law: MuscleLaw) -> MuscleParams {
        MuscleParams {
            max_isometric_force_n: 1000.0,
            optimal_fiber_length_m: 0.1,
            tendon_slack_length_m: 0.2,
            pennation_angle_at_optimal_rad: 0.0,
            max_contraction_velocity: 10.0,
            control_range: [law.default_min_control(), 1.0],
            ignore_tendon_compliance: false,
            ignore_activation_dynamics: false,
            applies_force: true,
            optimal_force_n: 1.0,
            law,
        }
    }

    /// OpenSim's checks at model finalization (`extendFinalizeFromProperties` of the muscle,
    /// its pennation and activation models and its curves). Parameters must already carry
    /// the Millard load-time adjustments (as [`parse_muscle`] returns them).
    /// Non-finite common scalars are also rejected (OpenSim would produce NaN forces).
    pub fn validate(&self) -> Result<(), MuscleParamError> {
        for (name, v) in [
            ("max_isometric_force", self.max_isometric_force_n),
            ("optimal_fiber_length", self.optimal_fiber_length_m),
            ("tendon_slack_length", self.tendon_slack_length_m),
            ("pennation_angle_at_optimal", self.pennation_angle_at_optimal_rad),
            ("max_contraction_velocity", self.max_contraction_velocity),
        ] {
            if !v.is_finite() {
                return Err(perr(name, format!("must be finite, is {v}")));
            }
        }
        if self.control_range[0].is_nan() || self.control_range[1].is_nan() {
            return Err(perr("min_control", "control bounds must not be NaN"));
        }
        if matches!(self.law, MuscleLaw::Thelen2003(_) | MuscleLaw::Thelen2003Deprecated(_)) {
            // ActivationFiberLengthMuscle(_Deprecated)::extendAddToSystem rejects both flags.
            for (name, on) in [("ignore_activation_dynamics", self.ignore_activation_dynamics), ("ignore_tendon_compliance", self.ignore_tendon_compliance)] {
                if on {
                    return Err(perr(name, format!("{}::{name} flag is not currently implemented", self.law.type_name())));
                }
            }
        }
        match &self.law {
            MuscleLaw::Thelen2003(p) => {
                let pos = [
                    ("FmaxTendonStrain", p.fmax_tendon_strain),
                    ("FmaxMuscleStrain", p.fmax_muscle_strain),
                    ("KshapeActive", p.kshape_active),
                    ("KshapePassive", p.kshape_passive),
                    ("Af", p.af),
                ];
                for (name, v) in pos {
                    if !(v > 0.0) {
                        return Err(perr(name, format!("{name} must be greater than zero (is {v})")));
                    }
                }
                if !(p.flen > 1.0) {
                    return Err(perr("Flen", format!("Flen must be greater than 1.0 (is {})", p.flen)));
                }
                if !(p.fv_linear_extrap_threshold > 1.0 / p.flen) {
                    return Err(perr("fv_linear_extrap_threshold", "F-v extrapolation threshold must be greater than 1.0/Flen"));
                }
                if !(p.minimum_activation >= 0.01) {
                    return Err(perr("minimum_activation", format!("Minimum activation cannot be less than 0.01 (is {})", p.minimum_activation)));
                }
                if !(self.control_range[0] >= p.minimum_activation) {
                    return Err(perr(
                        "min_control",
                        format!("Minimum control ({}) cannot be less than minimum activation ({})", self.control_range[0], p.minimum_activation),
                    ));
                }
                self.validate_pennation(p.maximum_pennation_angle_rad)?;
                validate_activation_model(p.activation_time_constant_s, p.deactivation_time_constant_s, p.minimum_activation)?;
            }
            MuscleLaw::Millard2012(p) => {
                let fv = &p.force_velocity;
                if !(fv.concentric_slope_near_vmax >= SQRT_EPS) {
                    return Err(perr(
                        "ForceVelocityCurve/concentric_slope_near_vmax",
                        "Slope near concentric vmax cannot be less than SimTK::SqrtEps (1.49e-8)",
                    ));
                }
                if !(fv.eccentric_slope_near_vmax >= SQRT_EPS) {
                    return Err(perr("ForceVelocityCurve/eccentric_slope_near_vmax", "Slope near eccentric vmax cannot be less than SimTK::SqrtEps (1.49e-8)"));
                }
                if !self.ignore_tendon_compliance && !p.uses_fiber_damping() {
                    if !(p.minimum_activation >= 0.01) {
                        return Err(perr(
                            "minimum_activation",
                            "Minimum activation cannot be less than 0.01 when using the classic Hill model with an elastic tendon",
                        ));
                    }
                } else if !(p.minimum_activation >= 0.0) {
                    return Err(perr("minimum_activation", "Minimum activation cannot be less than zero"));
                }
                if !(self.control_range[0] >= p.minimum_activation) {
                    return Err(perr(
                        "min_control",
                        format!("Minimum control ({}) cannot be less than minimum activation ({})", self.control_range[0], p.minimum_activation),
                    ));
                }
                validate_active_force_length(&p.active_force_length)?;
                validate_force_velocity(fv)?;
                validate_fiber_force_length(&p.fiber_force_length)?;
                validate_tendon_force_length(&p.tendon_force_length)?;
                self.validate_pennation(p.maximum_pennation_angle_rad)?;
                if !self.ignore_activation_dynamics {
                    validate_activation_model(p.activation_time_constant_s, p.deactivation_time_constant_s, p.minimum_activation)?;
                }
            }
            MuscleLaw::Thelen2003Deprecated(_) | MuscleLaw::RigidTendon(_) | MuscleLaw::Schutte1993Deprecated(_) | MuscleLaw::Delp1990Deprecated(_) => {}
        }
        Ok(())
    }

    fn validate_pennation(&self, max_pennation: f64) -> Result<(), MuscleParamError> {
        if !(self.optimal_fiber_length_m > 0.0) {
            return Err(perr("optimal_fiber_length", "Optimal fiber length must be greater than zero"));
        }
        let po = self.pennation_angle_at_optimal_rad;
        if !(0.0..=std::f64::consts::FRAC_PI_2 - SIGNIFICANT_REAL).contains(&po) {
            return Err(perr("pennation_angle_at_optimal", "Pennation angle at optimal fiber length must be in the range [0, Pi/2)"));
        }
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&max_pennation) {
            return Err(perr("maximum_pennation_angle", "Maximum pennation angle must be in the range [0, Pi/2]"));
        }
        Ok(())
    }
}

fn validate_activation_model(tact: f64, tdeact: f64, amin: f64) -> Result<(), MuscleParamError> {
    if !(tact >= SIGNIFICANT_REAL) {
        return Err(perr("activation_time_constant", "Activation time constant must be greater than zero"));
    }
    if !(tdeact >= SIGNIFICANT_REAL) {
        return Err(perr("deactivation_time_constant", "Deactivation time constant must be greater than zero"));
    }
    if !(0.0..=1.0 - SIGNIFICANT_REAL).contains(&amin) {
        return Err(perr("minimum_activation", "Minimum activation must be in the range [0, 1)"));
    }
    Ok(())
}

fn validate_active_force_length(c: &ActiveForceLengthCurveParams) -> Result<(), MuscleParamError> {
    let p = "ActiveForceLengthCurve";
    let (x0, x1, x2, x3) = (c.min_norm_active_fiber_length, c.transition_norm_fiber_length, 1.0, c.max_norm_active_fiber_length);
    if !(x0 >= 0.0 && x1 > x0 + SQRT_EPS && x2 > x1 + SQRT_EPS && x3 > x2 + SQRT_EPS) {
        return Err(perr(p, "this must be true: 0 <= min_norm_active_fiber_length < transition_norm_fiber_length < 1 < max_norm_active_fiber_length"));
    }
    if !(c.minimum_value >= 0.0) {
        return Err(perr(&format!("{p}/minimum_value"), "minimum_value must be greater than or equal to 0"));
    }
    let upper = (1.0 - c.minimum_value) / (x2 - x1);
    if !(c.shallow_ascending_slope >= 0.0 && c.shallow_ascending_slope < upper) {
        return Err(perr(&format!("{p}/shallow_ascending_slope"), format!("shallow_ascending_slope must be >= 0 and less than {upper}")));
    }
    Ok(())
}

fn validate_force_velocity(c: &ForceVelocityCurveParams) -> Result<(), MuscleParamError> {
    let p = |s: &str| format!("ForceVelocityCurve/{s}");
    let fe = c.max_eccentric_velocity_force_multiplier;
    if !(fe > 1.0) {
        return Err(perr(&p("max_eccentric_velocity_force_multiplier"), "must be greater than 1"));
    }
    if !(c.concentric_slope_at_vmax >= 0.0 && c.concentric_slope_at_vmax < 1.0) {
        return Err(perr(&p("concentric_slope_at_vmax"), "must be >= 0 and < 1"));
    }
    if !(c.concentric_slope_near_vmax > c.concentric_slope_at_vmax && c.concentric_slope_near_vmax <= 1.0) {
        return Err(perr(&p("concentric_slope_near_vmax"), "must be greater than concentric_slope_at_vmax and <= 1"));
    }
    if !(c.isometric_slope > 1.0) {
        return Err(perr(&p("isometric_slope"), "must be greater than 1"));
    }
    if !(c.eccentric_slope_at_vmax >= 0.0 && c.eccentric_slope_at_vmax < fe - 1.0) {
        return Err(perr(&p("eccentric_slope_at_vmax"), format!("must be >= 0 and < max_eccentric_velocity_force_multiplier - 1 ({})", fe - 1.0)));
    }
    if !(c.eccentric_slope_near_vmax >= c.eccentric_slope_at_vmax && c.eccentric_slope_near_vmax < fe - 1.0) {
        return Err(perr(&p("eccentric_slope_near_vmax"), format!("must be >= eccentric_slope_at_vmax and < {}", fe - 1.0)));
    }
    for (name, v) in [("concentric_curviness", c.concentric_curviness), ("eccentric_curviness", c.eccentric_curviness)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(perr(&p(name), "must be between 0 and 1"));
        }
    }
    Ok(())
}

fn validate_fiber_force_length(c: &FiberForceLengthCurveParams) -> Result<(), MuscleParamError> {
    let p = |s: &str| format!("FiberForceLengthCurve/{s}");
    let Some((k_low, k_iso, curv)) = c.resolved() else {
        return Err(perr(
            "FiberForceLengthCurve",
            "optional parameters stiffness_at_low_force, stiffness_at_one_norm_force and curviness must either all be set or all be empty",
        ));
    };
    let (e0, e1) = (c.strain_at_zero_force, c.strain_at_one_norm_force);
    if !(e1 > e0) {
        return Err(perr(&p("strain_at_one_norm_force"), "must be greater than strain_at_zero_force"));
    }
    if !(k_iso > 1.0 / (e1 - e0)) {
        return Err(perr(&p("stiffness_at_one_norm_force"), format!("must be greater than 1/(e1 - e0) ({})", 1.0 / (e1 - e0))));
    }
    if !(k_low > 0.0 && k_low < 1.0 / (e1 - e0)) {
        return Err(perr(&p("stiffness_at_low_force"), format!("must be > 0 and < 1/(e1 - e0) ({})", 1.0 / (e1 - e0))));
    }
    if !(0.0..=1.0).contains(&curv) {
        return Err(perr(&p("curviness"), "must be between 0 and 1"));
    }
    Ok(())
}

fn validate_tendon_force_length(c: &TendonForceLengthCurveParams) -> Result<(), MuscleParamError> {
    let p = |s: &str| format!("TendonForceLengthCurve/{s}");
    let Some((k, f_toe, curv)) = c.resolved() else {
        return Err(perr(
            "TendonForceLengthCurve",
            "optional parameters stiffness_at_one_norm_force, norm_force_at_toe_end and curviness must either all be set or all be empty",
        ));
    };
    let e = c.strain_at_one_norm_force;
    if !(e > 0.0) {
        return Err(perr(&p("strain_at_one_norm_force"), "must be greater than 0"));
    }
    if !(f_toe > 0.0 && f_toe < 1.0) {
        return Err(perr(&p("norm_force_at_toe_end"), "must be greater than 0 and less than 1"));
    }
    if !(k > 1.0 / e) {
        return Err(perr(&p("stiffness_at_one_norm_force"), format!("must be greater than 1/strain_at_one_norm_force ({})", 1.0 / e)));
    }
    if !(0.0..=1.0).contains(&curv) {
        return Err(perr(&p("curviness"), "must be between 0 and 1"));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------------------------

/// The element(s) a property is looked up in: the muscle itself, then the model's
/// `<defaults>` object of the same type (OpenSim registers it as the prototype of that type).
struct Layers<'a, 'i> {
    nodes: Vec<Node<'a, 'i>>,
    version: u32,
}

impl<'a, 'i> Layers<'a, 'i> {
    /// First layer holding `tag`, with the document upgrades applied per layer.
    fn find(&self, tag: &str) -> Option<Node<'a, 'i>> {
        self.nodes.iter().find_map(|&n| self.find_in(n, tag))
    }

    fn find_in(&self, n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        let v = self.version;
        let found = match tag {
            // <= 20301: `pennation_angle` is renamed (the first of either spelling is read).
            "pennation_angle_at_optimal" if v <= 20301 => elements(n).find(|c| matches!(c.tag_name().name(), "pennation_angle" | "pennation_angle_at_optimal")),
            // < 30513: min_control == 0 and max_control == 1 are deleted (muscle default applies).
            "min_control" | "max_control" if v < 30513 => {
                let c = child(n, tag)?;
                let target = if tag == "min_control" { 0.0 } else { 1.0 };
                match single_number(c) {
                    Some(x) if numerically_equal(x, target) => None,
                    _ => Some(c),
                }
            }
            _ => child(n, tag),
        };
        // An empty element keeps the default (OpenSim: the property is left unset).
        found.filter(|c| !crate::io::osim::xml::is_empty_element(*c))
    }

    fn f64(&self, tag: &str) -> XResult<Option<f64>> {
        match self.find(tag) {
            None => Ok(None),
            Some(c) => {
                let v = numbers(c)?;
                if v.len() != 1 {
                    return Err(err(c, format!("expected one number, found {}", v.len())));
                }
                Ok(Some(v[0]))
            }
        }
    }

    /// A function property from the first layer that has it.
    fn function(&self, prop: &str) -> XResult<Option<Function>> {
        for &n in &self.nodes {
            if let Some(f) = function_prop(n, prop)? {
                return Ok(Some(f));
            }
        }
        Ok(None)
    }

    fn f64_or(&self, tag: &str, default: f64) -> XResult<f64> {
        Ok(self.f64(tag)?.unwrap_or(default))
    }

    fn bool_or(&self, tag: &str, default: bool) -> XResult<bool> {
        match self.find(tag) {
            None => Ok(default),
            Some(c) => parse_bool(c).ok_or_else(|| err(c, format!("'{}' is not true or false", c.text().unwrap_or("").trim()))),
        }
    }

    /// `appliesForce`, or (before 30509) the negation of `isDisabled`.
    fn applies_force(&self) -> XResult<bool> {
        for &n in &self.nodes {
            if self.version < 30509 {
                if let Some(c) = child(n, "isDisabled") {
                    // OpenSim's tryConvertToBool leaves `false` on unparsable text.
                    return Ok(!parse_bool(c).unwrap_or(false));
                }
            }
            if let Some(c) = child(n, "appliesForce") {
                return parse_bool(c).ok_or_else(|| err(c, "appliesForce is not true or false"));
            }
        }
        Ok(true)
    }

    /// An unnamed object property whose element tag is the type name (`<ActiveForceLengthCurve>`),
    /// possibly wrapped in an element of the same name.
    fn curve_object(&self, tag: &str) -> Option<Node<'a, 'i>> {
        let outer = self.nodes.iter().find_map(|&n| child(n, tag))?;
        Some(child(outer, tag).unwrap_or(outer))
    }
}

fn single_number(c: Node) -> Option<f64> {
    let v = numbers(c).ok()?;
    (v.len() == 1).then(|| v[0])
}

/// SimTK `isNumericallyEqual(a, b)` with the default tolerance (SignificantReal), scale ≥ 1.
fn numerically_equal(a: f64, b: f64) -> bool {
    let scale = a.abs().max(b.abs()).max(1.0);
    (a - b).abs() <= scale * SIGNIFICANT_REAL
}

fn parse_bool(c: Node) -> Option<bool> {
    match c.text().unwrap_or("").trim().to_ascii_lowercase().as_str() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// The `<defaults>` object of `type_name` for the document containing `node`, if any
/// (the block sits in `<Model>`; very old files may have it under the root).
fn defaults_object<'a, 'i>(node: Node<'a, 'i>, type_name: &str) -> Option<Node<'a, 'i>> {
    let model = node.ancestors().find(|a| a.is_element() && a.tag_name().name() == "Model");
    let root = node.document().root_element();
    for holder in model.into_iter().chain(std::iter::once(root)) {
        if let Some(defaults) = child(holder, "defaults") {
            if let Some(obj) = child(defaults, type_name) {
                if obj != node {
                    return Some(obj);
                }
            }
        }
    }
    None
}

fn read_f64(obj: Node, tag: &str, default: f64) -> XResult<f64> {
    Ok(crate::io::osim::xml::prop_f64(obj, tag)?.unwrap_or(default))
}

fn read_active_force_length(obj: Option<Node>) -> XResult<ActiveForceLengthCurveParams> {
    let d = ActiveForceLengthCurveParams::default();
    let Some(o) = obj else { return Ok(d) };
    Ok(ActiveForceLengthCurveParams {
        min_norm_active_fiber_length: read_f64(o, "min_norm_active_fiber_length", d.min_norm_active_fiber_length)?,
        transition_norm_fiber_length: read_f64(o, "transition_norm_fiber_length", d.transition_norm_fiber_length)?,
        max_norm_active_fiber_length: read_f64(o, "max_norm_active_fiber_length", d.max_norm_active_fiber_length)?,
        shallow_ascending_slope: read_f64(o, "shallow_ascending_slope", d.shallow_ascending_slope)?,
        minimum_value: read_f64(o, "minimum_value", d.minimum_value)?,
    })
}

fn read_force_velocity(obj: Option<Node>) -> XResult<ForceVelocityCurveParams> {
    let d = ForceVelocityCurveParams::default();
    let Some(o) = obj else { return Ok(d) };
    Ok(ForceVelocityCurveParams {
        concentric_slope_at_vmax: read_f64(o, "concentric_slope_at_vmax", d.concentric_slope_at_vmax)?,
        concentric_slope_near_vmax: read_f64(o, "concentric_slope_near_vmax", d.concentric_slope_near_vmax)?,
        isometric_slope: read_f64(o, "isometric_slope", d.isometric_slope)?,
        eccentric_slope_at_vmax: read_f64(o, "eccentric_slope_at_vmax", d.eccentric_slope_at_vmax)?,
        eccentric_slope_near_vmax: read_f64(o, "eccentric_slope_near_vmax", d.eccentric_slope_near_vmax)?,
        max_eccentric_velocity_force_multiplier: read_f64(o, "max_eccentric_velocity_force_multiplier", d.max_eccentric_velocity_force_multiplier)?,
        concentric_curviness: read_f64(o, "concentric_curviness", d.concentric_curviness)?,
        eccentric_curviness: read_f64(o, "eccentric_curviness", d.eccentric_curviness)?,
    })
}

fn read_fiber_force_length(obj: Option<Node>) -> XResult<FiberForceLengthCurveParams> {
    let d = FiberForceLengthCurveParams::default();
    let Some(o) = obj else { return Ok(d) };
    use crate::io::osim::xml::prop_f64;
    Ok(FiberForceLengthCurveParams {
        strain_at_zero_force: read_f64(o, "strain_at_zero_force", d.strain_at_zero_force)?,
        strain_at_one_norm_force: read_f64(o, "strain_at_one_norm_force", d.strain_at_one_norm_force)?,
        stiffness_at_low_force: prop_f64(o, "stiffness_at_low_force")?,
        stiffness_at_one_norm_force: prop_f64(o, "stiffness_at_one_norm_force")?,
        curviness: prop_f64(o, "curviness")?,
    })
}

fn read_tendon_force_length(obj: Option<Node>) -> XResult<TendonForceLengthCurveParams> {
    let d = TendonForceLengthCurveParams::default();
    let Some(o) = obj else { return Ok(d) };
    use crate::io::osim::xml::prop_f64;
    Ok(TendonForceLengthCurveParams {
        strain_at_one_norm_force: read_f64(o, "strain_at_one_norm_force", d.strain_at_one_norm_force)?,
        stiffness_at_one_norm_force: prop_f64(o, "stiffness_at_one_norm_force")?,
        norm_force_at_toe_end: prop_f64(o, "norm_force_at_toe_end")?,
        curviness: prop_f64(o, "curviness")?,
    })
}

/// Parses one muscle element (`<Thelen2003Muscle name="...">` etc.) of an `.osim`
/// document with the given `Version`. `type_name` selects the class (pass a different
/// name than the element's tag to emulate OpenSim's `Object::renameType`).
///
/// Returns the parameters as OpenSim 4.6 holds them after loading: document upgrades
/// applied, unset properties from the model's `<defaults>` object of that type or the class
/// defaults, Millard curve adjustments applied. OpenSim's load-time property checks
/// (e.g. Thelen `minimum_activation < 0.01`, `min_control < minimum_activation`) are
/// returned as an [`XmlErr`] located at the offending property (or the muscle element)
/// whose message starts with `property '<name>':`.
pub fn parse_muscle(node: Node, type_name: &str, document_version: u32) -> Result<MuscleParams, XmlErr> {
    let mut law = MuscleLaw::default_for(type_name).ok_or_else(|| {
        err(
            node,
            format!(
                "muscle type '{type_name}' is not supported (supported: Thelen2003Muscle, Thelen2003Muscle_Deprecated, Millard2012EquilibriumMuscle, RigidTendonMuscle, Schutte1993Muscle_Deprecated, Delp1990Muscle_Deprecated)"
            ),
        )
    })?;
    let mut nodes = vec![node];
    if let Some(d) = defaults_object(node, type_name) {
        nodes.push(d);
    }
    let l = Layers { nodes, version: document_version };

    let mut p = MuscleParams::new(MuscleLaw::RigidTendon(RigidTendonParams::default()));
    p.max_isometric_force_n = l.f64_or("max_isometric_force", 1000.0)?;
    p.optimal_fiber_length_m = l.f64_or("optimal_fiber_length", 0.1)?;
    p.tendon_slack_length_m = l.f64_or("tendon_slack_length", 0.2)?;
    p.pennation_angle_at_optimal_rad = l.f64_or("pennation_angle_at_optimal", 0.0)?;
    p.max_contraction_velocity = l.f64_or("max_contraction_velocity", 10.0)?;
    p.ignore_tendon_compliance = l.bool_or("ignore_tendon_compliance", false)?;
    p.ignore_activation_dynamics = l.bool_or("ignore_activation_dynamics", false)?;
    p.applies_force = l.applies_force()?;
    p.optimal_force_n = l.f64_or("optimal_force", 1.0)?;
    p.control_range = [l.f64_or("min_control", law.default_min_control())?, l.f64_or("max_control", 1.0)?];

    match &mut law {
        MuscleLaw::Thelen2003(t) => {
            let d = Thelen2003Params::default();
            *t = Thelen2003Params {
                fmax_tendon_strain: l.f64_or("FmaxTendonStrain", d.fmax_tendon_strain)?,
                fmax_muscle_strain: l.f64_or("FmaxMuscleStrain", d.fmax_muscle_strain)?,
                kshape_active: l.f64_or("KshapeActive", d.kshape_active)?,
                kshape_passive: l.f64_or("KshapePassive", d.kshape_passive)?,
                af: l.f64_or("Af", d.af)?,
                flen: l.f64_or("Flen", d.flen)?,
                fv_linear_extrap_threshold: l.f64_or("fv_linear_extrap_threshold", d.fv_linear_extrap_threshold)?,
                maximum_pennation_angle_rad: l.f64_or("maximum_pennation_angle", d.maximum_pennation_angle_rad)?,
                activation_time_constant_s: l.f64_or("activation_time_constant", d.activation_time_constant_s)?,
                deactivation_time_constant_s: l.f64_or("deactivation_time_constant", d.deactivation_time_constant_s)?,
                minimum_activation: l.f64_or("minimum_activation", d.minimum_activation)?,
                default_activation: l.f64_or("default_activation", d.default_activation)?,
                default_fiber_length_m: l.f64("default_fiber_length")?,
            };
        }
        MuscleLaw::Thelen2003Deprecated(t) => {
            let d = Thelen2003DeprecatedParams::default();
            *t = Thelen2003DeprecatedParams {
                activation_time_constant_s: l.f64_or("activation_time_constant", d.activation_time_constant_s)?,
                deactivation_time_constant_s: l.f64_or("deactivation_time_constant", d.deactivation_time_constant_s)?,
                vmax: l.f64_or("Vmax", d.vmax)?,
                vmax0: l.f64_or("Vmax0", d.vmax0)?,
                fmax_tendon_strain: l.f64_or("FmaxTendonStrain", d.fmax_tendon_strain)?,
                fmax_muscle_strain: l.f64_or("FmaxMuscleStrain", d.fmax_muscle_strain)?,
                kshape_active: l.f64_or("KshapeActive", d.kshape_active)?,
                kshape_passive: l.f64_or("KshapePassive", d.kshape_passive)?,
                damping: l.f64_or("damping", d.damping)?,
                af: l.f64_or("Af", d.af)?,
                flen: l.f64_or("Flen", d.flen)?,
            };
        }
        MuscleLaw::Millard2012(m) => {
            let d = Millard2012Params::default();
            *m = Millard2012Params {
                fiber_damping: l.f64_or("fiber_damping", d.fiber_damping)?,
                default_activation: l.f64_or("default_activation", d.default_activation)?,
                default_fiber_length_m: l.f64("default_fiber_length")?,
                activation_time_constant_s: l.f64_or("activation_time_constant", d.activation_time_constant_s)?,
                deactivation_time_constant_s: l.f64_or("deactivation_time_constant", d.deactivation_time_constant_s)?,
                minimum_activation: l.f64_or("minimum_activation", d.minimum_activation)?,
                maximum_pennation_angle_rad: l.f64_or("maximum_pennation_angle", d.maximum_pennation_angle_rad)?,
                active_force_length: read_active_force_length(l.curve_object("ActiveForceLengthCurve"))?,
                force_velocity: read_force_velocity(l.curve_object("ForceVelocityCurve"))?,
                fiber_force_length: read_fiber_force_length(l.curve_object("FiberForceLengthCurve"))?,
                tendon_force_length: read_tendon_force_length(l.curve_object("TendonForceLengthCurve"))?,
            };
            m.apply_load_time_adjustments(p.ignore_tendon_compliance);
        }
        MuscleLaw::RigidTendon(r) => {
            for (prop, slot) in [
                ("active_force_length_curve", &mut r.active_force_length_curve),
                ("passive_force_length_curve", &mut r.passive_force_length_curve),
                ("force_velocity_curve", &mut r.force_velocity_curve),
            ] {
                if let Some(f) = l.function(prop)? {
                    *slot = f;
                }
            }
        }
        MuscleLaw::Schutte1993Deprecated(m) => {
            let d = Schutte1993DeprecatedParams::default();
            m.time_scale_s = l.f64_or("time_scale", d.time_scale_s)?;
            m.activation1 = l.f64_or("activation1", d.activation1)?;
            m.activation2 = l.f64_or("activation2", d.activation2)?;
            m.damping = l.f64_or("damping", d.damping)?;
            for (prop, slot) in [
                ("tendon_force_length_curve", &mut m.tendon_force_length_curve),
                ("active_force_length_curve", &mut m.active_force_length_curve),
                ("passive_force_length_curve", &mut m.passive_force_length_curve),
            ] {
                *slot = l.function(prop)?;
            }
        }
        MuscleLaw::Delp1990Deprecated(m) => {
            m.time_scale_s = l.f64("time_scale")?;
            m.activation1 = l.f64("activation1")?;
            m.activation2 = l.f64("activation2")?;
            m.mass = l.f64("mass")?;
            for (prop, slot) in [
                ("tendon_force_length_curve", &mut m.tendon_force_length_curve),
                ("active_force_length_curve", &mut m.active_force_length_curve),
                ("passive_force_length_curve", &mut m.passive_force_length_curve),
                ("force_velocity_curve", &mut m.force_velocity_curve),
            ] {
                *slot = l.function(prop)?;
            }
        }
    }
    p.law = law;

    p.validate().map_err(|e| {
        let leaf = e.property.rsplit('/').next().unwrap_or(&e.property).to_string();
        let at = l.find(&leaf).unwrap_or(node);
        err(at, e.to_string())
    })?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(xml: &str, version: u32) -> Result<MuscleParams, XmlErr> {
        let doc = roxmltree::Document::parse(xml).unwrap();
        let m = doc.descendants().find(|n| n.attribute("name") == Some("m")).unwrap();
        parse_muscle(m, m.tag_name().name(), version)
    }

    #[test]
    fn significant_real_matches_simtk() {
        assert_eq!(SIGNIFICANT_REAL, f64::EPSILON.powf(0.875));
        assert_eq!(SQRT_EPS, f64::EPSILON.sqrt());
    }

    #[test]
    fn thelen_defaults_and_4x_properties() {
        let p = parse(
            r#"<Thelen2003Muscle name="m"><max_isometric_force>500</max_isometric_force>
               <FmaxTendonStrain>0.033</FmaxTendonStrain><minimum_activation>0.02</minimum_activation>
               <min_control>0.02</min_control></Thelen2003Muscle>"#,
            40000,
        )
        .unwrap();
        assert_eq!(p.max_isometric_force_n, 500.0);
        assert_eq!(p.optimal_fiber_length_m, 0.1);
        assert_eq!(p.control_range, [0.02, 1.0]);
        let MuscleLaw::Thelen2003(t) = &p.law else { panic!() };
        assert_eq!(t.fmax_tendon_strain, 0.033);
        assert_eq!(t.kshape_active, 0.45);
        assert_eq!(t.minimum_activation, 0.02);
    }

    #[test]
    fn thelen_minimum_activation_below_001_is_an_error() {
        let e = parse(
            r#"<Thelen2003Muscle name="m"><min_control>0.00001</min_control>
               <minimum_activation> 0.0 </minimum_activation></Thelen2003Muscle>"#,
            30000,
        )
        .unwrap_err();
        assert!(e.message.contains("minimum_activation"), "{}", e.message);
        assert_eq!(e.element, "<minimum_activation>");
    }

    #[test]
    fn thelen_min_control_below_minimum_activation_is_an_error() {
        // 4.x: min_control = 0 is not deleted.
        let e = parse(r#"<Thelen2003Muscle name="m"><min_control>0</min_control></Thelen2003Muscle>"#, 40000).unwrap_err();
        assert!(e.message.contains("'min_control'"), "{}", e.message);
        // Class default min_control is 0.01 whatever minimum_activation says.
        let e = parse(r#"<Thelen2003Muscle name="m"><minimum_activation>0.05</minimum_activation></Thelen2003Muscle>"#, 40000).unwrap_err();
        assert!(e.message.contains("min_control"), "{}", e.message);
    }

    #[test]
    fn rule_30513_deletes_min_control_zero_and_max_control_one() {
        let xml = r#"<Thelen2003Muscle name="m"><min_control>0</min_control><max_control>1</max_control></Thelen2003Muscle>"#;
        let p = parse(xml, 30000).unwrap();
        assert_eq!(p.control_range, [0.01, 1.0]);
        let xml = r#"<RigidTendonMuscle name="m"><min_control>0.0</min_control><max_control>0.8</max_control></RigidTendonMuscle>"#;
        assert_eq!(parse(xml, 30000).unwrap().control_range, [0.0, 0.8]);
    }

    #[test]
    fn old_pennation_angle_and_is_disabled() {
        let xml = r#"<Thelen2003Muscle name="m"><isDisabled> true </isDisabled>
            <pennation_angle> 0.20943951 </pennation_angle><Vmax>7</Vmax></Thelen2003Muscle>"#;
        let p = parse(xml, 20300).unwrap();
        assert_eq!(p.pennation_angle_at_optimal_rad, 0.20943951);
        assert!(!p.applies_force);
        assert_eq!(p.max_contraction_velocity, 10.0);
        // After 20301 the old name is an unknown property.
        let p = parse(xml, 30000).unwrap();
        assert_eq!(p.pennation_angle_at_optimal_rad, 0.0);
        let xml = r#"<Thelen2003Muscle_Deprecated name="m"><Vmax>7</Vmax><damping>0.1</damping></Thelen2003Muscle_Deprecated>"#;
        let p = parse(xml, 10901).unwrap();
        let MuscleLaw::Thelen2003Deprecated(d) = &p.law else { panic!() };
        assert_eq!((d.vmax, d.damping, d.af), (7.0, 0.1, 0.3));
        assert_eq!(p.control_range, [0.0, 1.0]);
    }

    #[test]
    fn millard_curves_unwrapped_and_wrapped_and_mutation() {
        let xml = r#"<Millard2012EquilibriumMuscle name="m">
            <ignore_tendon_compliance>true</ignore_tendon_compliance>
            <ActiveForceLengthCurve name="m_ActiveForceLengthCurve">
              <min_norm_active_fiber_length>0.25</min_norm_active_fiber_length>
              <minimum_value>0.2</minimum_value></ActiveForceLengthCurve>
            <ForceVelocityCurve><ForceVelocityCurve name="x"><concentric_slope_at_vmax>0.1</concentric_slope_at_vmax>
              <isometric_slope>4</isometric_slope></ForceVelocityCurve></ForceVelocityCurve>
            <FiberForceLengthCurve><strain_at_one_norm_force>0.6</strain_at_one_norm_force></FiberForceLengthCurve>
            </Millard2012EquilibriumMuscle>"#;
        let p = parse(xml, 40000).unwrap();
        let MuscleLaw::Millard2012(m) = &p.law else { panic!() };
        assert_eq!(m.active_force_length.min_norm_active_fiber_length, 0.25);
        assert_eq!(m.active_force_length.minimum_value, 0.0);
        assert_eq!(m.force_velocity.isometric_slope, 4.0);
        assert_eq!(m.force_velocity.concentric_slope_at_vmax, 0.0);
        assert_eq!(m.fiber_force_length.strain_at_one_norm_force, 0.6);
        assert_eq!(p.control_range, [0.01, 1.0]);
        // Classic Hill (compliant, undamped): raises.
        let xml = r#"<Millard2012EquilibriumMuscle name="m"><fiber_damping>0.0005</fiber_damping></Millard2012EquilibriumMuscle>"#;
        let p = parse(xml, 40000).unwrap();
        let MuscleLaw::Millard2012(m) = &p.law else { panic!() };
        assert_eq!(m.fiber_damping, 0.0);
        assert_eq!(m.active_force_length.minimum_value, 0.1);
        assert_eq!(m.force_velocity.concentric_slope_at_vmax, 0.125);
        assert_eq!(m.force_velocity.eccentric_slope_at_vmax, 0.075);
    }

    #[test]
    fn millard_partial_optional_curve_parameters_are_an_error() {
        let xml = r#"<Millard2012EquilibriumMuscle name="m"><TendonForceLengthCurve>
            <curviness>0.3</curviness></TendonForceLengthCurve></Millard2012EquilibriumMuscle>"#;
        let e = parse(xml, 40000).unwrap_err();
        assert!(e.message.contains("TendonForceLengthCurve"), "{}", e.message);
    }

    #[test]
    fn defaults_block_supplies_unset_properties() {
        let xml = r#"<OpenSimDocument Version="30000"><Model name="x"><defaults>
            <Millard2012EquilibriumMuscle name="default"><min_control>0.02</min_control><max_control>1</max_control>
            <max_isometric_force>546</max_isometric_force><fiber_damping>0.2</fiber_damping></Millard2012EquilibriumMuscle>
            </defaults><ForceSet><objects>
            <Millard2012EquilibriumMuscle name="m"><min_control>0</min_control>
              <optimal_fiber_length>0.05</optimal_fiber_length></Millard2012EquilibriumMuscle>
            </objects></ForceSet></Model></OpenSimDocument>"#;
        let p = parse(xml, 30000).unwrap();
        assert_eq!(p.control_range, [0.02, 1.0]);
        assert_eq!(p.max_isometric_force_n, 546.0);
        assert_eq!(p.optimal_fiber_length_m, 0.05);
        let MuscleLaw::Millard2012(m) = &p.law else { panic!() };
        assert_eq!(m.fiber_damping, 0.2);
    }

    #[test]
    fn rigid_tendon_curves() {
        let p = parse(r#"<RigidTendonMuscle name="m"/>"#, 40000).unwrap();
        let MuscleLaw::RigidTendon(r) = &p.law else { panic!() };
        assert!((r.active_force_length_curve.eval(1.045).value - 0.993333).abs() < 1e-12);
        let xml = r#"<RigidTendonMuscle name="m"><force_velocity_curve><SimmSpline><x>-1 0 1</x><y>0 1 1.5</y></SimmSpline></force_velocity_curve>
            <PiecewiseLinearFunction name="passive_force_length_curve"><x>1 2</x><y>0 1</y></PiecewiseLinearFunction></RigidTendonMuscle>"#;
        let p = parse(xml, 40000).unwrap();
        let MuscleLaw::RigidTendon(r) = &p.law else { panic!() };
        assert_eq!(r.passive_force_length_curve.eval(1.5).value, 0.5);
        assert!((r.force_velocity_curve.eval(1.0).value - 1.5).abs() < 1e-12);
    }

    /// Every muscle of the shared OpenSim reference models, with the outcomes OpenSim 4.6 has.
    #[test]
    fn reference_model_muscles() {
        let dir = crate::reference::opensim_reference();
        let read = |rel: &str| std::fs::read_to_string(dir.join(rel)).unwrap();
        // (file, parse-as type or None = as written) -> all muscles parsed
        let load = |text: &str, rename: Option<&str>| -> Vec<Result<MuscleParams, XmlErr>> {
            let doc = roxmltree::Document::parse(text).unwrap();
            let version: u32 = doc.root_element().attribute("Version").unwrap().parse().unwrap();
            doc.descendants()
                .filter(|n| n.is_element() && n.parent().is_some_and(|p| p.tag_name().name() == "objects"))
                .filter(|n| MuscleLaw::default_for(n.tag_name().name()).is_some())
                .map(|n| parse_muscle(n, rename.unwrap_or(n.tag_name().name()), version))
                .collect()
        };
        let arm26 = read("arm26/arm26.osim");
        let as_thelen = load(&arm26, None);
        assert_eq!(as_thelen.len(), 6);
        for r in &as_thelen {
            let e = r.as_ref().unwrap_err();
            assert!(e.message.contains("'minimum_activation'") && e.message.contains("0.01"), "{}", e.message);
        }
        let dep = load(&arm26, Some("Thelen2003Muscle_Deprecated"));
        for r in &dep {
            assert_eq!(r.as_ref().unwrap().control_range, [0.00001, 1.0]);
        }
        assert_eq!(dep[0].as_ref().unwrap().pennation_angle_at_optimal_rad, 0.20943951);
        for r in load(&arm26, Some("Millard2012EquilibriumMuscle")) {
            let p = r.unwrap();
            let MuscleLaw::Millard2012(m) = &p.law else { panic!() };
            assert_eq!((m.minimum_activation, m.active_force_length.minimum_value), (0.0, 0.0));
        }
        for file in ["arm26/arm26_bounds.osim", "arm26/id_tool/arm26.osim"] {
            let ps = load(&read(file), None);
            assert_eq!(ps.len(), 6, "{file}");
            let tri = ps[0].as_ref().unwrap();
            assert_eq!(tri.pennation_angle_at_optimal_rad, 0.20943951, "{file}");
            assert_eq!(tri.control_range, [0.01, 1.0], "{file}");
        }
        let tsm = load(&read("thoracoscapular/tsm_thoraxlocked.osim"), None);
        assert_eq!(tsm.len(), 33);
        let rigid = tsm.iter().filter(|r| r.as_ref().unwrap().ignore_tendon_compliance).count();
        assert_eq!(rigid, 17);
        for r in load(&read("wrapping/walk_gait1018_subject01.osim"), None) {
            assert_eq!(r.unwrap().control_range, [0.01, 1.0]);
        }
        let walk = load(&read("wrapping/subject_walk_armless_18musc.osim"), None);
        assert_eq!(walk.len(), 18);
        for r in walk {
            let p = r.unwrap();
            assert_eq!(p.control_range, [0.01, 1.0]);
            assert!(p.applies_force);
        }
    }

    #[test]
    fn thelen_classes_reject_rigid_tendon_and_no_activation_dynamics() {
        for t in ["Thelen2003Muscle", "Thelen2003Muscle_Deprecated"] {
            for flag in ["ignore_tendon_compliance", "ignore_activation_dynamics"] {
                let xml = format!("<{t} name=\"m\"><{flag}>true</{flag}></{t}>");
                let e = parse(&xml, 40000).unwrap_err();
                assert!(e.message.contains(flag), "{}", e.message);
                assert_eq!(e.element, format!("<{flag}>"));
            }
        }
    }

    #[test]
    fn unsupported_type() {
        let e = parse(r#"<Schutte1993Muscle name="m"/>"#, 40000).unwrap_err();
        assert!(e.message.contains("not supported"));
    }
}
