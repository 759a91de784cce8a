//! `Thelen2003Muscle_Deprecated` (`Actuators/Thelen2003Muscle_Deprecated.cpp`,
//! `Simulation/Model/ActivationFiberLengthMuscle_Deprecated.cpp`).
//!
//! Unlike the newer classes, this class's `calcInextensibleTendonActiveFiberForce(s, a)` is
//! *not* a rigid-tendon active force: it runs the class's iterative isometric equilibrium
//! (`computeIsometricForce`: compliant tendon, passive force included, stopping when
//! |tendon force − fibre force·cos φ| ≤ 0.01 N, at most 100 iterations) and multiplies the
//! resulting tendon force by a generic sigmoid force-velocity factor
//! `1.8 − 1.8/(1 + exp((0.04 − v)/0.18))` with `v = −cos φ_o L̇ /(v_max l_o)`
//! (`max_contraction_velocity`, not `Vmax`). Both are reproduced step by step.
//!
//! Curves (normalized by l_o; tendon strain relative to l_ts):
//! active `exp(−(l̃−1)²/γ)`; passive `exp(k(l̃−1)/e0)/exp(k)` (linear beyond 1 + e0);
//! tendon `k_lin(ε − 0.609 e0) + 1/3` above the toe, `(1/3)(exp(3ε/ε_toe) − 1)/(e³ − 1)` in the
//! toe, 0 below, plus `0.001(1 + ε)` everywhere (`k_lin = 1.712/e0`).

use super::{finite_or_zero, RigidTendonState};
use sinew_model::{MuscleParams, Thelen2003DeprecatedParams};

/// SIMM `ROUNDOFF_ERROR`.
const ROUNDOFF_ERROR: f64 = 0.0000000000002;

/// Compiled Thelen2003Muscle_Deprecated.
#[derive(Clone, Debug)]
pub struct Thelen2003Deprecated {
    fmax: f64,
    lo: f64,
    lts: f64,
    phi_opt: f64,
    vmax: f64,
    fmax_tendon_strain: f64,
    fmax_muscle_strain: f64,
    kshape_active: f64,
    kshape_passive: f64,
}

/// SIMM `DSIGN`.
fn dsign(a: f64) -> i32 {
    if a >= 0.0 {
        1
    } else {
        -1
    }
}

impl Thelen2003Deprecated {
    /// Compiles from parameters.
    pub fn new(p: &MuscleParams, t: &Thelen2003DeprecatedParams) -> Self {
        Thelen2003Deprecated {
            fmax: p.max_isometric_force_n,
            lo: p.optimal_fiber_length_m,
            lts: p.tendon_slack_length_m,
            phi_opt: p.pennation_angle_at_optimal_rad,
            vmax: p.max_contraction_velocity,
            fmax_tendon_strain: t.fmax_tendon_strain,
            fmax_muscle_strain: t.fmax_muscle_strain,
            kshape_active: t.kshape_active,
            kshape_passive: t.kshape_passive,
        }
    }

    /// Normalized tendon force at tendon length normalized by l_o.
    pub fn tendon_force(&self, norm_tendon_length: f64) -> f64 {
        let rest = self.lts / self.lo;
        let strain = (norm_tendon_length - rest) / rest;
        let k_toe = 3.0;
        let toe_strain = 0.609 * self.fmax_tendon_strain;
        let toe_force = 0.333333;
        let klin = 1.712 / self.fmax_tendon_strain;
        let f = if strain > toe_strain {
            klin * (strain - toe_strain) + toe_force
        } else if strain > 0.0 {
            toe_force * ((k_toe * strain / toe_strain).exp() - 1.0) / (f64::exp(k_toe) - 1.0)
        } else {
            0.0
        };
        f + 0.001 * (1.0 + strain)
    }

    /// Normalized passive fibre force at normalized fibre length.
    pub fn passive_force(&self, lce_n: f64) -> f64 {
        let (k, e0) = (self.kshape_passive, self.fmax_muscle_strain);
        if lce_n > 1.0 + e0 {
            let slope = (k / e0) * (k * (1.0 + e0 - 1.0) / e0).exp() / k.exp();
            1.0 + slope * (lce_n - (1.0 + e0))
        } else {
            (k * (lce_n - 1.0) / e0).exp() / k.exp()
        }
    }

    /// Active force-length multiplier at normalized fibre length.
    pub fn active_force(&self, lce_n: f64) -> f64 {
        let x = -(lce_n - 1.0) * (lce_n - 1.0) / self.kshape_active;
        x.exp()
    }

    /// The deprecated class's pennation angle for fibre length `l` (same units as `lo`).
    fn pennation(l: f64, lo: f64, phi_o: f64) -> f64 {
        if l < f64::EPSILON {
            return 0.0;
        }
        let v = lo * phi_o.sin() / l;
        if v.is_nan() || v <= 0.0 {
            0.0
        } else if v >= 1.0 {
            std::f64::consts::FRAC_PI_2
        } else {
            v.asin()
        }
    }

    /// Generic force-velocity factor at velocity `v` normalized by `v_max l_o`, shortening positive.
    pub fn generic_force_velocity(v: f64) -> f64 {
        1.8 - 1.8 / (1.0 + ((0.04 - v) / 0.18).exp())
    }

    /// `computeIsometricForce(s, a)`: isometric compliant-tendon equilibrium tendon force, N,
    /// and the fibre length it ends at, m.
    pub fn isometric_force(&self, length: f64, activation: f64) -> (f64, f64) {
        let (lo, lts, fmax) = (self.lo, self.lts, self.fmax);
        if lo < ROUNDOFF_ERROR {
            return (0.0, 0.0);
        }
        let width = lo * self.phi_opt.sin();
        let (mut fiber_length, mut cos_factor, mut tendon_length);
        if lts < ROUNDOFF_ERROR {
            cos_factor = (width / length).atan().cos();
            fiber_length = length / cos_factor;
            let active = (self.active_force(fiber_length / lo) * activation).max(0.0);
            let passive = self.passive_force(fiber_length / lo).max(0.0);
            return ((active + passive) * fmax * cos_factor, fiber_length);
        } else if length < lts {
            return (0.0, width);
        } else {
            fiber_length = lo;
            cos_factor = Self::pennation(fiber_length, lo, self.phi_opt).cos();
            tendon_length = length - fiber_length * cos_factor;
            if tendon_length < lts {
                tendon_length = lts;
                cos_factor = (width / (length - tendon_length)).atan().cos();
                fiber_length = (length - tendon_length) / cos_factor;
                if fiber_length < width {
                    fiber_length = width;
                }
            }
        }
        let mut error_force = 0.0f64;
        let mut old_fiber_length = 0.0f64;
        let mut tendon_force = 0.0;
        for i in 0..100 {
            let active = (self.active_force(fiber_length / lo) * activation).max(0.0);
            let passive = self.passive_force(fiber_length / lo).max(0.0);
            let fiber_force = (active + passive) * fmax * cos_factor;
            let norm_tendon_length = tendon_length / lo;
            tendon_force = self.tendon_force(norm_tendon_length) * fmax;
            let mut old_error_force = error_force;
            error_force = tendon_force - fiber_force;
            if error_force.abs() <= 0.01 {
                break;
            }
            if i == 0 {
                old_error_force = error_force;
            }
            if dsign(error_force) != dsign(old_error_force) {
                let percent = error_force.abs() / (error_force.abs() + old_error_force.abs());
                let tmp = old_fiber_length;
                old_fiber_length = fiber_length;
                fiber_length += percent * (tmp - fiber_length);
            } else {
                let (modulus, max_stress) = (1200.0, 32.0);
                let mut tendon_stiffness = self.tendon_force(norm_tendon_length) * fmax / lts;
                let min_tendon_stiffness = (active + passive) * modulus * fmax / (max_stress * lts);
                if tendon_stiffness < min_tendon_stiffness {
                    tendon_stiffness = min_tendon_stiffness;
                }
                let fiber_stiffness = fmax / lo * (self.active_force(fiber_length / lo) + self.passive_force(fiber_length / lo));
                let mut change = (error_force / (fiber_stiffness / cos_factor + tendon_stiffness)).abs();
                if (change / lo).abs() > 0.5 {
                    change = 0.5 * lo;
                }
                old_fiber_length = fiber_length;
                if error_force > 0.0 {
                    fiber_length += change;
                } else {
                    fiber_length -= change;
                }
            }
            cos_factor = Self::pennation(fiber_length, lo, self.phi_opt).cos();
            tendon_length = length - fiber_length * cos_factor;
            if tendon_length < lts {
                tendon_length = lts;
                cos_factor = (width / (length - tendon_length)).atan().cos();
                fiber_length = (length - tendon_length) / cos_factor;
            }
        }
        (tendon_force, fiber_length)
    }

    /// `calcInextensibleTendonActiveFiberForce(s, a)` of the deprecated class, N (see module docs).
    pub fn active_fiber_force_along_tendon(&self, length: f64, speed: f64, activation: f64) -> f64 {
        let (iso, _) = self.isometric_force(length, activation);
        let v = -self.phi_opt.cos() * speed / (self.vmax * self.lo);
        finite_or_zero(iso * Self::generic_force_velocity(v))
    }

    /// Rigid-tendon analog (the class has no rigid-tendon mode in OpenSim): `l_AT = L − l_ts`,
    /// fixed width `l_o sin φ_o`, `v = L̇ cos φ`, active `F_max a f_AL f_V` with the generic
    /// sigmoid f_V, passive `F_max f_PE`, tendon force `(active + passive) cos φ`.
    pub fn rigid_tendon_state(&self, length: f64, speed: f64, activation: f64) -> RigidTendonState {
        let width = self.lo * self.phi_opt.sin();
        let l_at = (length - self.lts).max(0.0);
        let l = (l_at * l_at + width * width).sqrt();
        let phi = Self::pennation(l, self.lo, self.phi_opt);
        let cos = phi.cos();
        let l_n = l / self.lo;
        let v = speed * cos;
        let v_n = v / (self.lo * self.vmax);
        let fal = finite_or_zero(self.active_force(l_n));
        let fpe = finite_or_zero(self.passive_force(l_n));
        let fv = Self::generic_force_velocity(-v_n);
        let active = finite_or_zero(self.fmax * activation * fal * fv);
        let passive = finite_or_zero(self.fmax * fpe);
        let fiber = active + passive;
        RigidTendonState {
            fiber_length_m: l,
            normalized_fiber_length: finite_or_zero(l_n),
            tendon_length_m: length - l * cos,
            pennation_angle_rad: phi,
            cos_pennation: cos,
            fiber_velocity_mps: v,
            normalized_fiber_velocity: finite_or_zero(v_n),
            activation,
            active_force_length_multiplier: fal,
            force_velocity_multiplier: fv,
            passive_force_multiplier: fpe,
            active_fiber_force_n: active,
            passive_fiber_force_n: passive,
            fiber_force_n: fiber,
            tendon_force_n: fiber * cos,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::MuscleLaw;

    #[test]
    fn isometric_equilibrium_balances_forces() {
        let t = Thelen2003DeprecatedParams::default();
        let mut p = MuscleParams::new(MuscleLaw::Thelen2003Deprecated(t.clone()));
        p.pennation_angle_at_optimal_rad = 0.2;
        let m = Thelen2003Deprecated::new(&p, &t);
        for length in [0.28, 0.3, 0.32, 0.35] {
            let (ft, l) = m.isometric_force(length, 1.0);
            let phi = Thelen2003Deprecated::pennation(l, 0.1, 0.2);
            let fm = (m.active_force(l / 0.1) + m.passive_force(l / 0.1)) * 1000.0 * phi.cos();
            assert!((ft - fm).abs() < 0.02, "L={length}: {ft} vs {fm}");
        }
        // Isometric factor of the generic f-v curve is not exactly 1.
        assert!((Thelen2003Deprecated::generic_force_velocity(0.0) - 0.99955).abs() < 1e-4);
    }
}
