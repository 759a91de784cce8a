//! Torque controllers on exoskeleton actuators (seed 003's two kinds plus PD). Each drives a
//! generalized torque on one exoskeleton coordinate (N m or N), e.g. the exo's hinge.
//!
//! - `InterferenceReduction`: `tau = gain * F_axis` with `F_axis` the strap's force on the
//!   exoskeleton along one axis of the human segment's frame (N) and `gain` the lever arm (m)
//!   of that axis about the actuated coordinate: the actuator supplies the moment the strap
//!   was supplying, driving the strap force toward zero (by `lever / (lever + gain)`).
//! - `Assistance`: `tau = fraction * tau_human` with `tau_human` the muscles' generalized
//!   force on a human coordinate (the recruited muscles, path and coordinate actuators, not
//!   SO's reserves) at the same evaluation: the recruiter solves the fixed point (see
//!   `Recruiter::solve_with_assistance`; zero in forward mode).
//! - `Pd`: `tau = kp (q_ref - q) - kd u` on a coordinate.
//! - `Profile`: `tau = f(q)`, piecewise linear through (angle, torque) points of a coordinate,
//!   zero outside them (seed 003's EksoVest-like shoulder zone: 0 at -40 deg, 10 N m at 0,
//!   0 at 40 deg).

use super::strap::StrapState;
use sinew_kinematics::{KinematicsData, Tree};

/// Inputs of a control law at one evaluation.
pub struct ControllerInputs<'a> {
    /// Coordinates (model order).
    pub q: &'a [f64],
    /// Speeds.
    pub u: &'a [f64],
    /// The straps at this evaluation.
    pub straps: &'a [StrapState],
    /// Muscles' generalized force per coordinate, N m or N (the recruiter evaluates assistance
    /// laws itself, at the same evaluation's recruitment).
    pub human_tau_nm: &'a [f64],
}

/// A control law.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlLaw {
    /// `gain * strap force on the exo along axis`.
    InterferenceReduction {
        /// Strap index.
        strap: usize,
        /// Axis (0 x, 1 y, 2 z of the human segment's frame).
        axis: usize,
        /// N m per N.
        gain_m: f64,
    },
    /// `fraction * human torque on coordinate`.
    Assistance {
        /// Human coordinate.
        coord: usize,
        /// Fraction (0.3 = 30 %).
        fraction: f64,
    },
    /// `kp (q_ref - q) - kd u` on coordinate `coord`.
    Pd {
        /// Coordinate measured.
        coord: usize,
        /// Reference, rad or m.
        reference: f64,
        /// N m / rad.
        kp: f64,
        /// N m s / rad.
        kd: f64,
    },
    /// Piecewise-linear torque of a coordinate's value, zero outside the points.
    Profile {
        /// Coordinate measured.
        coord: usize,
        /// Increasing coordinate values, rad or m.
        at: Vec<f64>,
        /// Torque at each, N m.
        torque_nm: Vec<f64>,
    },
}

/// A controller: a law and the exoskeleton coordinate it drives.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    /// Name (output column).
    pub name: String,
    /// Coordinate receiving the torque.
    pub actuated_coord: usize,
    /// Law.
    pub law: ControlLaw,
    /// Torque limit, N m (|tau| clipped).
    pub max_torque_nm: f64,
}

impl Controller {
    /// The torque at one evaluation, N m.
    pub fn torque_nm(&self, x: &ControllerInputs) -> f64 {
        let t = match &self.law {
            &ControlLaw::InterferenceReduction { strap, axis, gain_m } => gain_m * x.straps.get(strap).map_or(0.0, |s| s.force_on_exo_n[axis]),
            &ControlLaw::Assistance { coord, fraction } => fraction * x.human_tau_nm.get(coord).copied().unwrap_or(0.0),
            &ControlLaw::Pd { coord, reference, kp, kd } => kp * (reference - x.q[coord]) - kd * x.u[coord],
            ControlLaw::Profile { coord, at, torque_nm } => profile(at, torque_nm, x.q[*coord]),
        };
        t.clamp(-self.max_torque_nm, self.max_torque_nm)
    }

    /// Adds the torque to the generalized forces.
    pub fn apply(&self, _tree: &Tree, _kin: &KinematicsData, torque_nm: f64, tau: &mut [f64]) {
        tau[self.actuated_coord] += torque_nm;
    }
}

/// Piecewise-linear interpolation through `(at, value)`, zero outside `[at_0, at_last]`.
fn profile(at: &[f64], value: &[f64], x: f64) -> f64 {
    if at.is_empty() || x < at[0] || x > at[at.len() - 1] {
        return 0.0;
    }
    let k = at.partition_point(|a| *a <= x).clamp(1, at.len().max(2) - 1);
    if at.len() == 1 {
        return value[0];
    }
    let (a0, a1) = (at[k - 1], at[k]);
    let w = if a1 > a0 { (x - a0) / (a1 - a0) } else { 0.0 };
    value[k - 1] + w * (value[k] - value[k - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seed 003's shoulder zone: 0 at -40 deg, 10 N m at 0, 0 at 40 deg, nothing outside.
    #[test]
    fn eksovest_zone_profile() {
        let d = |v: f64| v.to_radians();
        let c = Controller {
            name: "zone".into(),
            actuated_coord: 0,
            law: ControlLaw::Profile { coord: 0, at: vec![d(-40.0), 0.0, d(40.0)], torque_nm: vec![0.0, 10.0, 0.0] },
            max_torque_nm: f64::INFINITY,
        };
        let at = |deg: f64| c.torque_nm(&ControllerInputs { q: &[d(deg)], u: &[0.0], straps: &[], human_tau_nm: &[] });
        for (deg, want) in [(-50.0, 0.0), (-40.0, 0.0), (-20.0, 5.0), (0.0, 10.0), (10.0, 7.5), (40.0, 0.0), (41.0, 0.0)] {
            assert!((at(deg) - want).abs() < 1e-12, "{deg}: {} vs {want}", at(deg));
        }
    }
}
