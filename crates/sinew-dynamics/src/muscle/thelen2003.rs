//! `Thelen2003Muscle` (OpenSim 4.x, `Actuators/Thelen2003Muscle.cpp`, primer §3.2).
//!
//! Curves: Gaussian active force-length `exp(−(l̃−1)²/γ)`, exponential passive
//! `(exp(k_PE(l̃−1)/e0_m) − 1)/(exp(k_PE) − 1)` for l̃ > 1, and the tendon curve with
//! `ε_toe = 99 e0 e³/(166 e³ − 67)`, `k_lin = 0.67/(e0 − ε_toe)`. The force-velocity
//! relation is defined implicitly (ṽ as a function of the active force, Thelen 2003
//! eqs. 6–7, linearly extrapolated outside `(0, threshold·Flen·a·f_AL)`); OpenSim inverts
//! it by Newton's method, which is reproduced here step by step (including the extra
//! Newton update taken after the tolerance test), with the exact closed form available
//! as an alternative ([`ThelenForceVelocity::ClosedForm`]).

// `!(x > bound)` is used on purpose so that NaN takes the "no force" branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{finite_or_zero, FixedWidthPennation, RigidTendonState, ThelenForceVelocity, SIGNIFICANT_REAL};
use sinew_model::{MuscleParams, Thelen2003Params};

/// Newton tolerance on the normalized fibre velocity in OpenSim's `calcfvInv` call.
const FV_TOL: f64 = 1e-6;
/// Newton iteration limit in OpenSim's `calcfvInv` call.
const FV_MAX_ITER: usize = 100;

/// Compiled Thelen2003Muscle.
#[derive(Clone, Debug)]
pub struct Thelen2003 {
    fmax: f64,
    lo: f64,
    lts: f64,
    vmax: f64,
    penn: FixedWidthPennation,
    kshape_active: f64,
    kshape_passive: f64,
    fmax_muscle_strain: f64,
    af: f64,
    flen: f64,
    threshold: f64,
    min_activation: f64,
    toe_strain: f64,
    linear_stiffness: f64,
    fv_method: ThelenForceVelocity,
    /// `exp(k_PE) - 1` (the passive curve's denominator; the same bits as computed per call).
    passive_denominator: f64,
    /// `0.33 / (exp(3) - 1)` (the tendon toe curve's factor; the same bits as computed per call).
    toe_factor: f64,
}

impl Thelen2003 {
    /// Compiles from validated parameters.
    pub fn new(p: &MuscleParams, t: &Thelen2003Params, fv_method: ThelenForceVelocity) -> Self {
        let e0 = t.fmax_tendon_strain;
        let e3 = 3.0f64.exp();
        let toe_strain = (99.0 * e0 * e3) / (166.0 * e3 - 67.0);
        let linear_stiffness = (67.0 / 100.0) * 1.0 / (e0 - toe_strain);
        Thelen2003 {
            fmax: p.max_isometric_force_n,
            lo: p.optimal_fiber_length_m,
            lts: p.tendon_slack_length_m,
            vmax: p.max_contraction_velocity,
            penn: FixedWidthPennation::new(p.optimal_fiber_length_m, p.pennation_angle_at_optimal_rad, t.maximum_pennation_angle_rad),
            kshape_active: t.kshape_active,
            kshape_passive: t.kshape_passive,
            fmax_muscle_strain: t.fmax_muscle_strain,
            af: t.af,
            flen: t.flen,
            threshold: t.fv_linear_extrap_threshold,
            min_activation: t.minimum_activation,
            toe_strain,
            linear_stiffness,
            fv_method,
            passive_denominator: t.kshape_passive.exp() - 1.0,
            toe_factor: 0.33 / (f64::exp(3.0) - 1.0),
        }
    }

    /// Tendon toe strain ε_toe (= 0.609 e0_t).
    pub fn toe_strain(&self) -> f64 {
        self.toe_strain
    }

    /// Tendon linear-region stiffness k_lin (normalized force per unit strain).
    pub fn linear_stiffness(&self) -> f64 {
        self.linear_stiffness
    }

    /// Minimum fibre length of the pennation model, m.
    pub fn minimum_fiber_length_m(&self) -> f64 {
        self.penn.l_min
    }

    /// Active force-length multiplier at normalized fibre length `lce_n`.
    pub fn active_force_length(&self, lce_n: f64) -> f64 {
        let x = (lce_n - 1.0) * (lce_n - 1.0);
        (-x / self.kshape_active).exp()
    }

    /// Passive force-length multiplier (0 for l̃ ≤ 1).
    pub fn passive_force_length(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let t5 = (self.kshape_passive * (lce_n - 1.0) / self.fmax_muscle_strain).exp();
            (t5 - 1.0) / self.passive_denominator
        } else {
            0.0
        }
    }

    /// Tendon force-length multiplier at normalized tendon length `tl_n` = l_t / l_ts.
    pub fn tendon_force_length(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        let (k_toe, f_toe) = (3.0, 0.33);
        if x > self.toe_strain {
            self.linear_stiffness * (x - self.toe_strain) + f_toe
        } else if x > 0.0 {
            self.toe_factor * ((k_toe * x / self.toe_strain).exp() - 1.0)
        } else {
            0.0
        }
    }

    /// d f_AL / d l̃ (`calcDfalDlceN`).
    pub fn active_force_length_derivative(&self, lce_n: f64) -> f64 {
        let t1 = lce_n - 1.0;
        let t2 = 1.0 / self.kshape_active;
        -2.0 * t1 * t2 * (-t1 * t1 * t2).exp()
    }

    /// d f_PE / d l̃ (`calcDfpeDlceN`; 0 for l̃ ≤ 1).
    pub fn passive_force_length_derivative(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let t1 = 1.0 / self.fmax_muscle_strain;
            self.kshape_passive * t1 * (self.kshape_passive * (lce_n - 1.0) * t1).exp() / (self.kshape_passive.exp() - 1.0)
        } else {
            0.0
        }
    }

    /// d f_SE / d l̃_t (`calcDfseDtlN`).
    pub fn tendon_force_length_derivative(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        let (k_toe, f_toe) = (3.0, 0.33);
        if x > self.toe_strain {
            self.linear_stiffness
        } else if x > 0.0 {
            (f_toe / (f64::exp(k_toe) - 1.0)) * (k_toe / self.toe_strain) * (k_toe * x / self.toe_strain).exp()
        } else {
            0.0
        }
    }

    /// Implicit f-v relation: normalized fibre velocity for activation `a`, active
    /// force-length multiplier `fal` and normalized active force `a·fal·fv` (`calcdlceN`).
    pub fn norm_fiber_velocity(&self, a: f64, fal: f64, a_fal_fv: f64) -> f64 {
        let (af, flen, th) = (self.af, self.flen, self.threshold);
        let afl = a * fal;
        let fm = a_fal_fv;
        let asy_e = afl * flen;
        let k = 0.25 + 0.75 * a;
        if fm > 0.0 && fm < asy_e * th {
            let b = if fm <= afl { afl + fm / af } else { ((2.0 + 2.0 / af) * (afl * flen - fm)) / (flen - 1.0) };
            k * (fm - afl) / b
        } else {
            let (fm0, b, db) = self.extrapolation_anchor(afl, fm, asy_e);
            let dlce0 = k * (fm0 - afl) / b;
            let slope = k * 1.0 / b - (k * (fm0 - afl) / (b * b)) * db;
            dlce0 + slope * (fm - fm0)
        }
    }

    /// Anchor point (F0, b, db/dF) of the linear extrapolation.
    fn extrapolation_anchor(&self, afl: f64, fm: f64, asy_e: f64) -> (f64, f64, f64) {
        let (af, flen) = (self.af, self.flen);
        if fm <= 0.0 {
            let fm0 = 0.0;
            (fm0, afl + fm0 / af, 1.0 / af)
        } else {
            let fm0 = self.threshold * asy_e;
            (fm0, ((2.0 + 2.0 / af) * (afl * flen - fm0)) / (flen - 1.0), -(2.0 + 2.0 / af) / (flen - 1.0))
        }
    }

    /// d(ṽ)/d(a·fal·fv) of [`Thelen2003::norm_fiber_velocity`] (`calcDdlceDaFalFv`).
    fn d_norm_fiber_velocity(&self, a: f64, fal: f64, a_fal_fv: f64) -> f64 {
        let (af, flen, th) = (self.af, self.flen, self.threshold);
        let afl = a * fal;
        let fm = a_fal_fv;
        let asy_e = a * fal * flen;
        let k = 0.25 + 0.75 * a;
        if fm > 0.0 && fm < asy_e * th {
            let (b, db) =
                if fm <= afl { (afl + fm / af, 1.0 / af) } else { (((2.0 + 2.0 / af) * (afl * flen - fm)) / (flen - 1.0), -(2.0 + 2.0 / af) / (flen - 1.0)) };
            k * 1.0 / b - (k * (fm - afl) / (b * b)) * db
        } else {
            let (fm0, b, db) = self.extrapolation_anchor(afl, fm, asy_e);
            k * 1.0 / b - (k * (fm0 - afl) / (b * b)) * db
        }
    }

    /// OpenSim's `calcfvInv(a, fal, ṽ, 1e-6, 100)`: the f-v multiplier by Newton's method,
    /// `None` where OpenSim would throw (no convergence).
    pub fn force_velocity_newton(&self, a: f64, fal: f64, dlce_n: f64) -> Option<f64> {
        self.force_velocity_newton_with(a, fal, dlce_n, FV_TOL, FV_MAX_ITER)
    }

    /// [`Self::force_velocity_newton`] with OpenSim's tolerance and iteration limit as
    /// arguments (`initMuscleState` passes its force tolerance, 1e-8 F_max N, and 100).
    pub fn force_velocity_newton_with(&self, a: f64, fal: f64, dlce_n: f64, tol: f64, max_iter: usize) -> Option<f64> {
        let mut ferr = 1.0f64;
        let mut iter = 0;
        let mut a_fal_fv = 1.0 * a * fal;
        while ferr.abs() >= tol && iter < max_iter {
            let v = self.norm_fiber_velocity(a, fal, a_fal_fv);
            ferr = v - dlce_n;
            let d = self.d_norm_fiber_velocity(a, fal, a_fal_fv);
            if d.abs() > SIGNIFICANT_REAL {
                a_fal_fv += -ferr / d;
            }
            iter += 1;
        }
        (ferr.abs() < tol).then(|| (a_fal_fv / (a * fal)).max(0.0))
    }

    /// Exact inverse of the f-v relation: f_V for activation `a` at normalized fibre
    /// velocity `dlce_n` (the relation depends on `a` only through ṽ/(0.25 + 0.75a)).
    pub fn force_velocity_closed_form(&self, a: f64, dlce_n: f64) -> f64 {
        let (af, flen, th) = (self.af, self.flen, self.threshold);
        let w = dlce_n / (0.25 + 0.75 * a);
        let c = 2.0 + 2.0 / af;
        if w <= -1.0 {
            0.0
        } else if w <= 0.0 {
            (1.0 + w) / (1.0 - w / af)
        } else {
            let f0 = th * flen;
            let w0 = (f0 - 1.0) * (flen - 1.0) / (c * (flen - f0));
            if w <= w0 {
                (flen - 1.0 + w * c * flen) / (flen - 1.0 + w * c)
            } else {
                let s = (flen - 1.0) * (flen - 1.0) / (c * (flen - f0) * (flen - f0));
                f0 + (w - w0) / s
            }
        }
    }

    /// The f-v multiplier as configured (Newton by default; closed form if Newton fails).
    pub fn force_velocity(&self, a: f64, fal: f64, dlce_n: f64) -> f64 {
        match self.fv_method {
            ThelenForceVelocity::Newton => self.force_velocity_newton(a, fal, dlce_n).unwrap_or_else(|| self.force_velocity_closed_form(a, dlce_n)),
            ThelenForceVelocity::ClosedForm => self.force_velocity_closed_form(a, dlce_n),
        }
    }

    fn clamp_activation(&self, a: f64) -> f64 {
        a.clamp(self.min_activation, 1.0)
    }

    /// `calcInextensibleTendonActiveFiberForce(s, a)`, N.
    pub fn active_fiber_force_along_tendon(&self, length: f64, speed: f64, activation: f64) -> f64 {
        let lce = self.penn.fiber_length(length, self.lts);
        if !(lce > self.penn.l_min) {
            return 0.0;
        }
        let phi = self.penn.angle(lce);
        let dlce = speed * phi.cos();
        let ca = self.clamp_activation(activation);
        let lce_n = lce / self.lo;
        let dlce_n = dlce / (self.lo * self.vmax);
        let fal = self.active_force_length(lce_n);
        if !(fal > 0.0) {
            return 0.0;
        }
        let fv = self.force_velocity(ca, fal, dlce_n);
        finite_or_zero(self.fmax * ca * fal * fv * phi.cos())
    }

    /// Rigid-tendon analog (OpenSim's Thelen2003Muscle always has a compliant tendon):
    /// fibre length from the pennation model with `l_t = l_ts`, `v = L̇ cos φ`, active force
    /// `F_max a f_AL f_V` (Newton f-v, as in SO), passive `F_max f_PE`, tendon force
    /// `(active + passive) cos φ`. At or below the minimum fibre length: velocity 0, active 0.
    pub fn rigid_tendon_state(&self, length: f64, speed: f64, activation: f64) -> RigidTendonState {
        let raw = self.penn.fiber_length(length, self.lts);
        let l = raw.max(self.penn.l_min);
        let phi = self.penn.angle(l);
        let cos = phi.cos();
        let a = self.clamp_activation(activation);
        let l_n = l / self.lo;
        let fal = finite_or_zero(self.active_force_length(l_n));
        let fpe = finite_or_zero(self.passive_force_length(l_n));
        let moving = raw > self.penn.l_min;
        let v = if moving { speed * cos } else { 0.0 };
        let v_n = v / (self.lo * self.vmax);
        let fv = if moving && fal > 0.0 { finite_or_zero(self.force_velocity(a, fal, v_n)) } else { 1.0 };
        let active = if moving { finite_or_zero(self.fmax * a * fal * fv) } else { 0.0 };
        let passive = finite_or_zero(self.fmax * fpe);
        let fiber = active + passive;
        RigidTendonState {
            fiber_length_m: l,
            normalized_fiber_length: l_n,
            tendon_length_m: length - l * cos,
            pennation_angle_rad: phi,
            cos_pennation: cos,
            fiber_velocity_mps: v,
            normalized_fiber_velocity: v_n,
            activation: a,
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

    fn thelen(e0: f64) -> Thelen2003 {
        let t = Thelen2003Params { fmax_tendon_strain: e0, ..Default::default() };
        let p = MuscleParams::new(MuscleLaw::Thelen2003(t.clone()));
        Thelen2003::new(&p, &t, ThelenForceVelocity::Newton)
    }

    #[test]
    fn tendon_constants_match_primer() {
        let m = thelen(0.04);
        assert!((m.toe_strain() - 0.0243446).abs() < 5e-8, "{}", m.toe_strain());
        assert!((m.linear_stiffness() - 42.7968).abs() < 5e-5, "{}", m.linear_stiffness());
        let m = thelen(0.033);
        assert!((m.toe_strain() - 0.0200843).abs() < 5e-8);
        assert!((m.linear_stiffness() - 51.8749).abs() < 5e-5);
        assert!((m.toe_strain() / 0.033 - 0.609).abs() < 1e-3);
        // Continuity at the toe.
        let x = 1.0 + m.toe_strain();
        assert!((m.tendon_force_length(x) - 0.33).abs() < 1e-12);
        assert!((m.tendon_force_length(x + 1e-9) - 0.33).abs() < 1e-7);
    }

    #[test]
    fn closed_form_constants_match_primer() {
        // Defaults: ṽ0 = 0.188571, s = 3.26531.
        let m = thelen(0.04);
        let c: f64 = 2.0 + 2.0 / 0.25;
        let v0 = (0.95 * 1.4 - 1.0) * (1.4 - 1.0) / (c * 0.05 * 1.4);
        let s = (1.4f64 - 1.0).powi(2) / (c * (0.05f64 * 1.4).powi(2));
        assert!((v0 - 0.188571).abs() < 1e-6 && (s - 3.26531).abs() < 1e-5);
        assert!((m.force_velocity_closed_form(1.0, v0) - 0.95 * 1.4).abs() < 1e-12);
        assert_eq!(m.force_velocity_closed_form(1.0, -1.0), 0.0);
        assert_eq!(m.force_velocity_closed_form(1.0, 0.0), 1.0);
    }

    #[test]
    fn newton_agrees_with_closed_form_and_inverts_the_relation() {
        let m = thelen(0.04);
        for a in [1.0, 0.6, 0.1, 0.01] {
            for fal in [1.0, 0.5, 0.05] {
                for i in 0..=80 {
                    let v = -1.5 + i as f64 * 0.04;
                    let fn_ = m.force_velocity_newton(a, fal, v).expect("converges");
                    let fc = m.force_velocity_closed_form(a, v);
                    // Newton stops at |ṽ error| < 1e-6 (then one more step): agreement to ~1e-6 in f_V.
                    assert!((fn_ - fc).abs() < 2e-6, "a={a} fal={fal} v={v}: {fn_} vs {fc}");
                    if fc > 0.0 {
                        let back = m.norm_fiber_velocity(a, fal, a * fal * fc);
                        assert!((back - v).abs() < 1e-12, "a={a} fal={fal} v={v}: {back}");
                    }
                }
            }
        }
    }
}
