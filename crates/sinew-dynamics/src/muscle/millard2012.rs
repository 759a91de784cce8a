//! `Millard2012EquilibriumMuscle` (`Actuators/Millard2012EquilibriumMuscle.cpp`, primer §3.3).
//!
//! The four curves are built once from the (load-time adjusted) curve parameters.
//! SO's force per activation uses the rigid-tendon fibre length and the correct
//! `v = L̇ cos φ(l)`, but multiplies by `cos φ*` where φ* is the pennation model evaluated
//! at the *normalized* fibre length (OpenSim quirk, selectable by [`MillardPennation`]).
//! The minimum fibre length is `max(SignificantReal, l_o·min_norm_active_fiber_length,
//! pennation minimum)`.

use super::curves::{self, SmoothSegmentedFunction};
use super::{finite_or_zero, FixedWidthPennation, MillardPennation, RigidTendonState, SIGNIFICANT_REAL};
use sinew_model::{Millard2012Params, MuscleParams};

/// Compiled Millard2012EquilibriumMuscle.
#[derive(Clone, Debug)]
pub struct Millard2012 {
    fmax: f64,
    lo: f64,
    lts: f64,
    vmax: f64,
    penn: FixedWidthPennation,
    l_min: f64,
    min_activation: f64,
    damping: f64,
    pennation: MillardPennation,
    active_force_length: SmoothSegmentedFunction,
    force_velocity: SmoothSegmentedFunction,
    fiber_force_length: SmoothSegmentedFunction,
    tendon_force_length: SmoothSegmentedFunction,
}

/// A Millard curve that cannot be built, with the curve's OpenSim class.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{curve}: {source}")]
pub struct Millard2012Error {
    /// OpenSim class of the curve, e.g. `ActiveForceLengthCurve`.
    pub curve: &'static str,
    /// Why it cannot be built.
    pub source: curves::CurveError,
}

impl Millard2012 {
    /// Compiles from validated, load-time adjusted parameters; errors if a curve cannot be built.
    pub fn new(p: &MuscleParams, m: &Millard2012Params, pennation: MillardPennation) -> Result<Self, Millard2012Error> {
        let lo = p.optimal_fiber_length_m;
        let penn = FixedWidthPennation::new(lo, p.pennation_angle_at_optimal_rad, m.maximum_pennation_angle_rad);
        let l_min = SIGNIFICANT_REAL.max((m.active_force_length.min_norm_active_fiber_length * lo).max(penn.l_min));
        // With ignore_activation_dynamics OpenSim does not pass minimum_activation on to
        // its activation model, which keeps its own default of 0.01.
        let min_activation = if p.ignore_activation_dynamics { 0.01 } else { m.minimum_activation };
        Ok(Millard2012 {
            fmax: p.max_isometric_force_n,
            lo,
            lts: p.tendon_slack_length_m,
            vmax: p.max_contraction_velocity,
            penn,
            l_min,
            min_activation,
            damping: m.fiber_damping,
            pennation,
            active_force_length: curves::active_force_length_curve(&m.active_force_length)
                .map_err(|source| Millard2012Error { curve: "ActiveForceLengthCurve", source })?,
            force_velocity: curves::force_velocity_curve(&m.force_velocity).map_err(|source| Millard2012Error { curve: "ForceVelocityCurve", source })?,
            fiber_force_length: curves::fiber_force_length_curve(&m.fiber_force_length)
                .map_err(|source| Millard2012Error { curve: "FiberForceLengthCurve", source })?,
            tendon_force_length: curves::tendon_force_length_curve(&m.tendon_force_length)
                .map_err(|source| Millard2012Error { curve: "TendonForceLengthCurve", source })?,
        })
    }

    /// The active force-length curve f_AL(l̃) in use.
    pub fn active_force_length(&self) -> &SmoothSegmentedFunction {
        &self.active_force_length
    }

    /// The force-velocity curve f_V(ṽ) in use.
    pub fn force_velocity(&self) -> &SmoothSegmentedFunction {
        &self.force_velocity
    }

    /// The passive fibre force-length curve f_PE(l̃).
    pub fn fiber_force_length(&self) -> &SmoothSegmentedFunction {
        &self.fiber_force_length
    }

    /// The tendon force-length curve f_SE(l_t/l_ts) (not used with a rigid tendon).
    pub fn tendon_force_length(&self) -> &SmoothSegmentedFunction {
        &self.tendon_force_length
    }

    /// Minimum fibre length, m.
    pub fn minimum_fiber_length_m(&self) -> f64 {
        self.l_min
    }

    /// `calcInextensibleTendonActiveFiberForce(s, a)`, N.
    pub fn active_fiber_force_along_tendon(&self, length: f64, speed: f64, activation: f64) -> f64 {
        let lce = self.penn.fiber_length(length, self.lts);
        let phi = self.penn.angle(lce);
        let dlce = speed * phi.cos();
        if dlce.is_nan() || lce <= self.l_min {
            return 0.0;
        }
        let a = activation.clamp(self.min_activation, 1.0);
        let lce_n = lce / self.lo;
        let dlce_n = dlce / (self.lo * self.vmax);
        let fal = self.active_force_length.value(lce_n);
        let fv = self.force_velocity.value(dlce_n);
        let phi_f = match self.pennation {
            MillardPennation::OpenSim => self.penn.angle(lce_n),
            MillardPennation::Physical => phi,
        };
        let fa = self.fmax * (a * fal * fv);
        finite_or_zero(fa * phi_f.cos())
    }

    /// OpenSim's state with `ignore_tendon_compliance = true` (true pennation angle, fibre
    /// length clamped to the minimum, fibre velocity 0 when the tendon is slack or the fibre
    /// is clamped, damping `F_max β ṽ` in the passive force, fibre force saturated at 0).
    pub fn rigid_tendon_state(&self, length: f64, speed: f64, activation: f64) -> RigidTendonState {
        let l = self.penn.fiber_length(length, self.lts).max(self.l_min);
        let l_n = l / self.lo;
        let phi = self.penn.angle(l);
        let cos = phi.cos();
        let tendon = length - l * cos;
        let fpe = self.fiber_force_length.value(l_n);
        let fal = self.active_force_length.value(l_n);
        let (mut v, mut v_n, mut fv) = if tendon < self.lts - SIGNIFICANT_REAL {
            (0.0, 0.0, 1.0)
        } else {
            let v = speed * cos;
            let v_n = v / (self.lo * self.vmax);
            (v, v_n, self.force_velocity.value(v_n))
        };
        let clamped = (l <= self.l_min && v <= 0.0) || l < self.l_min;
        if clamped {
            (v, v_n, fv) = (0.0, 0.0, 1.0);
        }
        let a = activation.clamp(self.min_activation, 1.0);
        let (mut active, mut passive, mut fiber, mut along) = (0.0, 0.0, 0.0, 0.0);
        if !clamped {
            active = self.fmax * (a * fal * fv);
            let elastic = self.fmax * fpe;
            let mut damping = self.fmax * self.damping * v_n;
            fiber = active + (elastic + damping);
            if fiber < 0.0 {
                fiber = 0.0;
                damping = -active - elastic;
            }
            passive = elastic + damping;
            along = fiber * cos;
        }
        let tendon_force = (along / self.fmax) * self.fmax;
        RigidTendonState {
            fiber_length_m: l,
            normalized_fiber_length: l_n,
            tendon_length_m: tendon,
            pennation_angle_rad: phi,
            cos_pennation: cos,
            fiber_velocity_mps: v,
            normalized_fiber_velocity: v_n,
            activation: a,
            active_force_length_multiplier: fal,
            force_velocity_multiplier: fv,
            passive_force_multiplier: fpe,
            active_fiber_force_n: finite_or_zero(active),
            passive_fiber_force_n: finite_or_zero(passive),
            fiber_force_n: finite_or_zero(fiber),
            tendon_force_n: finite_or_zero(tendon_force),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::MuscleLaw;

    fn muscle(phi_o: f64, lo: f64, pennation: MillardPennation) -> Millard2012 {
        let mut m = Millard2012Params::default();
        m.apply_load_time_adjustments(false);
        let mut p = MuscleParams::new(MuscleLaw::Millard2012(m.clone()));
        p.pennation_angle_at_optimal_rad = phi_o;
        p.optimal_fiber_length_m = lo;
        Millard2012::new(&p, &m, pennation).unwrap()
    }

    /// Primer §3.3 [verified]: φ_o = 0.4, l_o = 0.1, l_ts = 0.2, L = 0.3 m (l_AT = l_o),
    /// isometric, F_max = 1000 N: OpenSim 983.98 N, correct cos φ 917.51 N.
    #[test]
    fn pennation_quirk_example() {
        let lo = 0.1;
        let phi_o: f64 = 0.4;
        let length = 0.2 + lo;
        let q = muscle(phi_o, lo, MillardPennation::OpenSim).active_fiber_force_along_tendon(length, 0.0, 1.0);
        let c = muscle(phi_o, lo, MillardPennation::Physical).active_fiber_force_along_tendon(length, 0.0, 1.0);
        assert!((q - 983.98).abs() < 0.005, "{q}");
        assert!((c - 917.51).abs() < 0.005, "{c}");
        let l = (lo * lo + (lo * phi_o.sin()).powi(2)).sqrt();
        let m = muscle(phi_o, lo, MillardPennation::OpenSim);
        let fal = m.active_force_length().value(l / lo);
        assert!((c - 1000.0 * fal * lo / l).abs() < 1e-9);
        assert!((q - 1000.0 * fal * (lo * phi_o.sin() / (l / lo)).asin().cos()).abs() < 1e-9);
    }

    #[test]
    fn damped_default_has_zero_active_minimum() {
        let m = muscle(0.0, 0.1, MillardPennation::OpenSim);
        assert_eq!(m.active_force_length().value(0.3), 0.0);
        assert!((m.active_force_length().value(0.5) - 0.0985324896).abs() < 1e-9);
        assert!((m.minimum_fiber_length_m() - 0.04441).abs() < 1e-15);
    }
}
