//! `RigidTendonMuscle` (`Actuators/RigidTendonMuscle.cpp`, primer §3.4).
//!
//! Width `w = l_o sin φ_o`; `l_AT = max(0, L − l_ts)`; `l = sqrt(l_AT² + w²)`,
//! `cos φ = l_AT / l` (if `w ≤ √ε`: `l = l_AT`, `cos φ = 1`). The fibre velocity is
//! taken as L̇ itself (not `L̇ cos φ`, an OpenSim quirk), the passive multiplier is clamped
//! to [0, 10], and the activation (= control) is not clamped.

use super::{finite_or_zero, RigidTendonState};
use sinew_model::math::function::Function;
use sinew_model::{MuscleParams, RigidTendonParams};

/// Compiled RigidTendonMuscle.
#[derive(Clone, Debug)]
pub struct RigidTendon {
    fmax: f64,
    lo: f64,
    lts: f64,
    vmax: f64,
    width: f64,
    active_force_length: Function,
    passive_force_length: Function,
    force_velocity: Function,
}

struct Kinematics {
    l: f64,
    cos: f64,
    l_n: f64,
    v_n: f64,
    fal: f64,
    fpe: f64,
    fv: f64,
}

impl RigidTendon {
    /// Compiles from parameters.
    pub fn new(p: &MuscleParams, r: &RigidTendonParams) -> Self {
        RigidTendon {
            fmax: p.max_isometric_force_n,
            lo: p.optimal_fiber_length_m,
            lts: p.tendon_slack_length_m,
            vmax: p.max_contraction_velocity,
            width: p.optimal_fiber_length_m * p.pennation_angle_at_optimal_rad.sin(),
            active_force_length: r.active_force_length_curve.clone(),
            passive_force_length: r.passive_force_length_curve.clone(),
            force_velocity: r.force_velocity_curve.clone(),
        }
    }

    fn kinematics(&self, length: f64, speed: f64) -> Kinematics {
        let l_at = (length - self.lts).max(0.0);
        let (l, cos) = if self.width > f64::EPSILON.sqrt() {
            let l = (l_at * l_at + self.width * self.width).sqrt();
            (l, l_at / l)
        } else {
            (l_at, 1.0)
        };
        let l_n = l / self.lo;
        let v_n = speed / (self.lo * self.vmax);
        Kinematics {
            l,
            cos,
            l_n,
            v_n,
            fal: finite_or_zero(self.active_force_length.eval(l_n).value),
            fpe: finite_or_zero(self.passive_force_length.eval(l_n).value).clamp(0.0, 10.0),
            fv: finite_or_zero(self.force_velocity.eval(v_n).value),
        }
    }

    /// `calcInextensibleTendonActiveFiberForce(s, a)` (base `Muscle` version), N.
    pub fn active_fiber_force_along_tendon(&self, length: f64, speed: f64, activation: f64) -> f64 {
        let k = self.kinematics(length, speed);
        finite_or_zero(self.fmax * activation * k.fal * k.fv * k.cos)
    }

    /// OpenSim's muscle state (tendon length = l_ts; fibre velocity = L̇).
    pub fn rigid_tendon_state(&self, length: f64, speed: f64, activation: f64) -> RigidTendonState {
        let k = self.kinematics(length, speed);
        let active = finite_or_zero(self.fmax * (activation * k.fal * k.fv));
        let passive = finite_or_zero(self.fmax * k.fpe);
        let fiber = active + passive;
        RigidTendonState {
            fiber_length_m: k.l,
            normalized_fiber_length: k.l_n,
            tendon_length_m: self.lts,
            pennation_angle_rad: k.cos.clamp(-1.0, 1.0).acos(),
            cos_pennation: k.cos,
            fiber_velocity_mps: speed,
            normalized_fiber_velocity: k.v_n,
            activation,
            active_force_length_multiplier: k.fal,
            force_velocity_multiplier: k.fv,
            passive_force_multiplier: k.fpe,
            active_fiber_force_n: active,
            passive_fiber_force_n: passive,
            fiber_force_n: fiber,
            tendon_force_n: fiber * k.cos,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::MuscleLaw;

    #[test]
    fn default_curves_at_optimum() {
        let r = RigidTendonParams::default();
        let p = MuscleParams::new(MuscleLaw::RigidTendon(r.clone()));
        let m = RigidTendon::new(&p, &r);
        // l = l_o, isometric: F = F_max f_AL(1) f_V(0).
        let f = m.active_fiber_force_along_tendon(0.3, 0.0, 1.0);
        let expect = 1000.0 * r.active_force_length_curve.eval(1.0).value * 1.0;
        assert!((f - expect).abs() < 1e-9, "{f} {expect}");
        // Fibre velocity is L-dot itself.
        let s = m.rigid_tendon_state(0.3, 0.5, 1.0);
        assert_eq!(s.fiber_velocity_mps, 0.5);
        assert!((s.normalized_fiber_velocity - 0.5).abs() < 1e-15);
    }
}
