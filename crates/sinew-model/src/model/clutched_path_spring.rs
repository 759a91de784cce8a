//! OpenSim's `ClutchedPathSpring` (`Actuators/ClutchedPathSpring.cpp`, 4.6): a path actuator
//! whose spring has a `stretch` state (m). The control is the clutch:
//! - tension `T = clamp(c, 0, 1) k s (1 + d L-dot)` (N; not limited to >= 0: a negative stretch
//!   or `d L-dot < -1` pushes, as 4.6 applies it);
//! - `s-dot = L-dot` while the clutch is engaged (`c > SimTK::SignificantReal`, the raw
//!   control), else `-s / tau` (the spring slips back to slack with time constant `tau`).

/// Simbody's `SignificantReal` for doubles (`eps^(7/8)`): the clutch is engaged above it.
pub const CLUTCH_ENGAGED_ABOVE: f64 = 2.009_718_347_115_232_2e-14;

/// Parameters of a `ClutchedPathSpring` (its path is in the force element).
#[derive(Clone, Debug, PartialEq)]
pub struct ClutchedPathSpringParams {
    /// `stiffness`, N/m (>= 0).
    pub stiffness_npm: f64,
    /// `dissipation`, s/m (>= 0).
    pub dissipation_spm: f64,
    /// `relaxation_time_constant`, s (> 0): the slip while the clutch is disengaged.
    pub relaxation_time_constant_s: f64,
    /// `initial_stretch`, m (>= 0): the state's default value.
    pub initial_stretch_m: f64,
    /// `min_control`, `max_control` (OpenSim's defaults 0, 1).
    pub control_range: [f64; 2],
}

impl ClutchedPathSpringParams {
    /// Tension (N) at stretch `stretch_m`, clutch control `control` and path lengthening speed
    /// `speed_mps` (the control clamped to [0, 1], as `computeActuation`).
    #[inline]
    pub fn tension_n(&self, stretch_m: f64, control: f64, speed_mps: f64) -> f64 {
        control.clamp(0.0, 1.0) * self.stiffness_npm * stretch_m * (1.0 + self.dissipation_spm * speed_mps)
    }

    /// Rate of the stretch state (m/s): the path's lengthening speed while engaged, else the
    /// relaxation `-s / tau` (`computeStateVariableDerivatives`, unclamped control).
    #[inline]
    pub fn stretch_rate_mps(&self, stretch_m: f64, control: f64, speed_mps: f64) -> f64 {
        if control > CLUTCH_ENGAGED_ABOVE {
            speed_mps
        } else {
            -stretch_m / self.relaxation_time_constant_s
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clutch_law() {
        let p = ClutchedPathSpringParams {
            stiffness_npm: 100.0,
            dissipation_spm: 0.5,
            relaxation_time_constant_s: 0.01,
            initial_stretch_m: 0.0,
            control_range: [0.0, 1.0],
        };
        assert_eq!(p.tension_n(0.1, 2.0, 1.0), 100.0 * 0.1 * 1.5);
        assert_eq!(p.tension_n(0.1, 0.5, 0.0), 5.0);
        assert_eq!(p.tension_n(0.1, -1.0, 0.0), 0.0);
        assert!(p.tension_n(-0.1, 1.0, 0.0) < 0.0);
        assert_eq!(p.stretch_rate_mps(0.1, 0.3, -0.7), -0.7);
        assert!((p.stretch_rate_mps(0.1, 0.0, -0.7) + 10.0).abs() < 1e-12);
        assert!((CLUTCH_ENGAGED_ABOVE - f64::EPSILON.powf(0.875)).abs() < 1e-27);
    }
}
