//! Muscle force laws with a rigid tendon, as OpenSim static optimization uses them.
//!
//! A [`CompiledMuscle`] is built once per muscle from [`sinew_model::MuscleParams`]
//! (curves constructed, constants derived) and is immutable, `Send + Sync`; every
//! evaluation is allocation-free and returns finite numbers for finite inputs.
//!
//! The central quantity is OpenSim's `calcInextensibleTendonActiveFiberForce(s, a)`
//! ([`CompiledMuscle::active_fiber_force_along_tendon`]); SO uses it with `a = 1` as the
//! force per unit activation ([`CompiledMuscle::active_force_per_activation`], primer §3.5):
//!
//! | class | force per unit activation |
//! |---|---|
//! | `Thelen2003Muscle` | `F_max f_AL(l̃) f_V(ṽ; a = 1) cos φ`, f_V inverted by OpenSim's Newton iteration |
//! | `Millard2012EquilibriumMuscle` | `F_max f_AL(l̃) f_V(ṽ) cos φ*`, φ* = pennation evaluated at the *normalized* length (OpenSim quirk, [`MillardPennation`]) |
//! | `RigidTendonMuscle` | `F_max f_AL(l̃) f_V(L̇ /(l_o v_max)) cos φ` (fibre velocity = L̇, OpenSim quirk) |
//! | `Thelen2003Muscle_Deprecated` | isometric compliant-tendon equilibrium force (incl. passive) × a generic sigmoid f_V |
//!
//! Lengths in m, speeds in m/s (lengthening positive), forces in N.

pub mod curves;
pub mod millard2012;
pub mod rigid_tendon;
pub mod thelen2003;
pub mod thelen2003_deprecated;

use sinew_model::{MuscleLaw, MuscleParamError, MuscleParams};

/// SimTK `SignificantReal` = ε^(7/8).
pub(crate) const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;

/// Which pennation angle multiplies the Millard active force in
/// [`CompiledMuscle::active_fiber_force_along_tendon`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MillardPennation {
    /// OpenSim 4.6 (default): `cos φ*` with φ* = `calcPennationAngle(l̃)`, i.e. the
    /// pennation model is handed the normalized fibre length where it expects metres
    /// (φ* = asin(l_o sin φ_o / l̃), or φ_max when l̃ is below the minimum fibre length in m).
    /// For l_o ≪ 1 m this is much smaller than the true angle (φ_o = 0.4, l_o = 0.1:
    /// 983.98 N instead of 917.51 N at optimal length).
    #[default]
    OpenSim,
    /// The physically correct `cos φ(l)` of the actual fibre length.
    Physical,
}

/// How the Thelen2003Muscle force-velocity multiplier is obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ThelenForceVelocity {
    /// OpenSim's `calcfvInv` Newton iteration (default; tolerance 1e-6 on ṽ, 100 iterations),
    /// reproduced step by step so results agree with OpenSim to rounding.
    #[default]
    Newton,
    /// The exact closed-form inverse of Thelen's piecewise f-v equations (differs from
    /// OpenSim by up to the Newton tolerance, ≈ 3e-3 N on arm26).
    ClosedForm,
}

/// Options of [`CompiledMuscle::with_options`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MuscleOptions {
    /// Millard pennation cosine in the SO force (default: OpenSim's quirk).
    pub millard_pennation: MillardPennation,
    /// Thelen force-velocity inversion (default: OpenSim's Newton iteration).
    pub thelen_force_velocity: ThelenForceVelocity,
}

/// Rigid-tendon fibre kinematics and forces at one activation (MuscleAnalysis-style outputs).
///
/// For Millard2012EquilibriumMuscle and RigidTendonMuscle this is exactly OpenSim's state
/// with `ignore_tendon_compliance = true` (Millard: fibre length clamped to its minimum,
/// passive force includes fibre damping, total fibre force saturated at 0). The two Thelen
/// classes have no rigid-tendon mode in OpenSim; their state is the rigid-tendon analog
/// with the class's own curves (see the law modules).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidTendonState {
    /// Fibre length l, m.
    pub fiber_length_m: f64,
    /// l / l_o.
    pub normalized_fiber_length: f64,
    /// Tendon length, m.
    pub tendon_length_m: f64,
    /// Pennation angle φ, rad.
    pub pennation_angle_rad: f64,
    /// cos φ.
    pub cos_pennation: f64,
    /// Fibre lengthening velocity, m/s.
    pub fiber_velocity_mps: f64,
    /// Fibre velocity / (l_o v_max).
    pub normalized_fiber_velocity: f64,
    /// Activation used (after the class's clamping).
    pub activation: f64,
    /// Active force-length multiplier f_AL.
    pub active_force_length_multiplier: f64,
    /// Force-velocity multiplier f_V.
    pub force_velocity_multiplier: f64,
    /// Passive force-length multiplier f_PE.
    pub passive_force_multiplier: f64,
    /// Active fibre force along the fibre, N.
    pub active_fiber_force_n: f64,
    /// Passive fibre force along the fibre (elastic, plus damping for Millard), N.
    pub passive_fiber_force_n: f64,
    /// Total fibre force along the fibre, N.
    pub fiber_force_n: f64,
    /// Tendon force = fibre force × cos φ, N.
    pub tendon_force_n: f64,
}

/// The fixed-width pennation model (`MuscleFixedWidthPennationModel`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FixedWidthPennation {
    /// φ_o, rad.
    pub phi_opt: f64,
    /// φ_max, rad.
    pub phi_max: f64,
    /// Parallelogram height l_o sin φ_o, m.
    pub height: f64,
    /// sin φ_max.
    pub sin_max: f64,
    /// Minimum fibre length, m.
    pub l_min: f64,
    /// Minimum fibre length along the tendon, m.
    pub l_min_along_tendon: f64,
}

impl FixedWidthPennation {
    pub fn new(lo: f64, phi_opt: f64, phi_max: f64) -> Self {
        let height = lo * phi_opt.sin();
        let sin_max = phi_max.sin();
        let l_min = if phi_max > SIGNIFICANT_REAL { height / sin_max } else { 0.01 * lo };
        FixedWidthPennation { phi_opt, phi_max, height, sin_max, l_min, l_min_along_tendon: l_min * phi_max.cos() }
    }

    /// Pennation angle at fibre length `l` (m).
    pub fn angle(&self, l: f64) -> f64 {
        if self.phi_opt > f64::EPSILON {
            if l > self.l_min {
                let s = self.height / l;
                if s < self.sin_max {
                    s.asin()
                } else {
                    self.phi_max
                }
            } else {
                self.phi_max
            }
        } else {
            0.0
        }
    }

    /// Fibre length for MTU length `length` and tendon length `tendon`.
    pub fn fiber_length(&self, length: f64, tendon: f64) -> f64 {
        let l_at = length - tendon;
        if l_at >= self.l_min_along_tendon {
            (self.height * self.height + l_at * l_at).sqrt()
        } else {
            self.l_min
        }
    }
}

/// Finite or zero.
#[inline]
pub(crate) fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

#[derive(Clone, Debug)]
enum Law {
    Thelen(thelen2003::Thelen2003),
    Deprecated(thelen2003_deprecated::Thelen2003Deprecated),
    Millard(Box<millard2012::Millard2012>),
    Rigid(Box<rigid_tendon::RigidTendon>),
}

/// Muscle compiled once per model (curves built, constants derived); immutable, Send + Sync.
#[derive(Clone, Debug)]
pub struct CompiledMuscle {
    law: Law,
    max_isometric_force_n: f64,
}

impl CompiledMuscle {
    /// Compiles with the default (OpenSim-matching) [`MuscleOptions`].
    ///
    /// # Panics
    /// If `params.validate()` fails or a curve cannot be built (parameters produced by
    /// [`sinew_model::model::parse_muscle`] never do); use [`CompiledMuscle::try_new`] otherwise.
    pub fn new(params: &MuscleParams) -> Self {
        Self::with_options(params, MuscleOptions::default())
    }

    /// Compiles with explicit options; panics like [`CompiledMuscle::new`].
    pub fn with_options(params: &MuscleParams, options: MuscleOptions) -> Self {
        match Self::try_new(params, options) {
            Ok(m) => m,
            Err(e) => panic!("invalid muscle parameters: {e}"),
        }
    }

    /// Compiles, returning OpenSim's validation error instead of panicking. Millard
    /// load-time curve adjustments are (re)applied, so hand-built parameters behave like loaded ones.
    pub fn try_new(params: &MuscleParams, options: MuscleOptions) -> Result<Self, MuscleParamError> {
        let mut p = params.clone();
        if let MuscleLaw::Millard2012(m) = &mut p.law {
            m.apply_load_time_adjustments(p.ignore_tendon_compliance);
        }
        p.validate()?;
        let law = match &p.law {
            MuscleLaw::Thelen2003(t) => Law::Thelen(thelen2003::Thelen2003::new(&p, t, options.thelen_force_velocity)),
            MuscleLaw::Thelen2003Deprecated(t) => Law::Deprecated(thelen2003_deprecated::Thelen2003Deprecated::new(&p, t)),
            MuscleLaw::Millard2012(m) => Law::Millard(Box::new(
                millard2012::Millard2012::new(&p, m, options.millard_pennation)
                    .map_err(|e| MuscleParamError { property: "Millard2012EquilibriumMuscle curves".into(), message: e.to_string() })?,
            )),
            MuscleLaw::RigidTendon(r) => Law::Rigid(Box::new(rigid_tendon::RigidTendon::new(&p, r))),
            MuscleLaw::Schutte1993Deprecated(_) | MuscleLaw::Delp1990Deprecated(_) => {
                let class = p.law.type_name();
                return Err(MuscleParamError {
                    property: class.into(),
                    message: format!("sinew has no force law for {class} yet (its parameters are loaded; analyses that need the muscle's force cannot run)"),
                });
            }
        };
        Ok(CompiledMuscle { law, max_isometric_force_n: p.max_isometric_force_n })
    }

    /// OpenSim's calcInextensibleTendonActiveFiberForce(s, 1.0): force along the tendon per unit activation, N,
    /// given MTU path length (m) and lengthening speed (m/s), with a rigid tendon (what SO uses, primer §3.5).
    pub fn active_force_per_activation(&self, length_m: f64, lengthening_speed_mps: f64) -> f64 {
        self.active_fiber_force_along_tendon(length_m, lengthening_speed_mps, 1.0)
    }

    /// OpenSim's `calcInextensibleTendonActiveFiberForce(s, activation)`, N. The activation
    /// is clamped as the class does (Thelen/Millard to `[minimum_activation, 1]`,
    /// RigidTendonMuscle not at all). Returns 0 when the fibre is at or below its minimum length.
    pub fn active_fiber_force_along_tendon(&self, length_m: f64, lengthening_speed_mps: f64, activation: f64) -> f64 {
        let f = match &self.law {
            Law::Thelen(m) => m.active_fiber_force_along_tendon(length_m, lengthening_speed_mps, activation),
            Law::Deprecated(m) => m.active_fiber_force_along_tendon(length_m, lengthening_speed_mps, activation),
            Law::Millard(m) => m.active_fiber_force_along_tendon(length_m, lengthening_speed_mps, activation),
            Law::Rigid(m) => m.active_fiber_force_along_tendon(length_m, lengthening_speed_mps, activation),
        };
        finite_or_zero(f)
    }

    /// Rigid-tendon fibre kinematics and forces at a given activation, for MuscleAnalysis-style outputs
    /// (see [`RigidTendonState`] for which classes match OpenSim exactly).
    pub fn rigid_tendon_state(&self, length_m: f64, lengthening_speed_mps: f64, activation: f64) -> RigidTendonState {
        match &self.law {
            Law::Thelen(m) => m.rigid_tendon_state(length_m, lengthening_speed_mps, activation),
            Law::Deprecated(m) => m.rigid_tendon_state(length_m, lengthening_speed_mps, activation),
            Law::Millard(m) => m.rigid_tendon_state(length_m, lengthening_speed_mps, activation),
            Law::Rigid(m) => m.rigid_tendon_state(length_m, lengthening_speed_mps, activation),
        }
    }

    /// `max_isometric_force`, N (what SO uses for `use_muscle_physiology = false`).
    pub fn max_isometric_force_n(&self) -> f64 {
        self.max_isometric_force_n
    }

    /// OpenSim class name of the compiled law.
    pub fn type_name(&self) -> &'static str {
        match &self.law {
            Law::Thelen(_) => "Thelen2003Muscle",
            Law::Deprecated(_) => "Thelen2003Muscle_Deprecated",
            Law::Millard(_) => "Millard2012EquilibriumMuscle",
            Law::Rigid(_) => "RigidTendonMuscle",
        }
    }

    /// The Millard law, if this is a Millard2012EquilibriumMuscle (curve access).
    pub fn as_millard(&self) -> Option<&millard2012::Millard2012> {
        match &self.law {
            Law::Millard(m) => Some(m),
            _ => None,
        }
    }

    /// The Thelen2003Muscle law, if this is one.
    pub fn as_thelen(&self) -> Option<&thelen2003::Thelen2003> {
        match &self.law {
            Law::Thelen(m) => Some(m),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::{Millard2012Params, MuscleLaw, RigidTendonParams, Thelen2003DeprecatedParams, Thelen2003Params};

    fn all_laws() -> Vec<MuscleParams> {
        let mut v = vec![
            MuscleParams::new(MuscleLaw::Thelen2003(Thelen2003Params::default())),
            MuscleParams::new(MuscleLaw::Thelen2003Deprecated(Thelen2003DeprecatedParams::default())),
            MuscleParams::new(MuscleLaw::Millard2012(Millard2012Params::default())),
            MuscleParams::new(MuscleLaw::RigidTendon(RigidTendonParams::default())),
        ];
        for p in &mut v {
            p.pennation_angle_at_optimal_rad = 0.3;
        }
        let mut zero_width = v.clone();
        for p in &mut zero_width {
            p.pennation_angle_at_optimal_rad = 0.0;
        }
        v.extend(zero_width);
        v
    }

    #[test]
    fn compiled_muscle_is_send_sync() {
        fn check<T: Send + Sync>() {}
        check::<CompiledMuscle>();
    }

    #[test]
    fn never_nan_for_finite_inputs() {
        let lengths = [-1.0, 0.0, 0.1, 0.2, 0.2 + 1e-12, 0.25, 0.3, 0.35, 0.5, 1.0, 10.0, 1e6];
        let speeds = [-1e6, -10.0, -1.0, -0.5, 0.0, 0.3, 1.0, 10.0, 1e6];
        for p in all_laws() {
            let m = CompiledMuscle::new(&p);
            for &l in &lengths {
                for &v in &speeds {
                    for a in [0.0, 0.5, 1.0] {
                        let f = m.active_fiber_force_along_tendon(l, v, a);
                        assert!(f.is_finite(), "{} L={l} v={v} a={a}: {f}", m.type_name());
                        let s = m.rigid_tendon_state(l, v, a);
                        for x in [
                            s.fiber_length_m,
                            s.tendon_length_m,
                            s.pennation_angle_rad,
                            s.fiber_velocity_mps,
                            s.active_fiber_force_n,
                            s.passive_fiber_force_n,
                            s.tendon_force_n,
                        ] {
                            assert!(x.is_finite(), "{} state L={l} v={v} a={a}: {s:?}", m.type_name());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn zero_below_minimum_fiber_length() {
        for p in all_laws() {
            let m = CompiledMuscle::new(&p);
            // MTU shorter than the tendon: no active force. (RigidTendonMuscle without
            // pennation keeps f_AL(0) ≈ 0.09 of its spline, as OpenSim does.)
            let f = m.active_force_per_activation(0.15, 0.0);
            if m.type_name() == "RigidTendonMuscle" && p.pennation_angle_at_optimal_rad == 0.0 {
                assert!(f > 0.0);
            } else {
                assert_eq!(f, 0.0, "{}", m.type_name());
            }
        }
    }

    #[test]
    fn invalid_parameters_are_reported() {
        let mut p = MuscleParams::new(MuscleLaw::Thelen2003(Thelen2003Params::default()));
        p.control_range[0] = 0.0;
        let e = CompiledMuscle::try_new(&p, MuscleOptions::default()).unwrap_err();
        assert_eq!(e.property, "min_control");
    }
}
