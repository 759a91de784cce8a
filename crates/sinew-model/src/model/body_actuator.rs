//! Scalar actuators that act on bodies rather than along a path or a coordinate: OpenSim's
//! `PointActuator` (a force at a body point) and `TorqueActuator` (a torque on one body with
//! the opposite torque on another), as `Actuators/PointActuator.cpp` and `TorqueActuator.cpp`
//! compute them. Both apply `control * optimal_force`.

use crate::ids::BodyId;
use crate::math::spatial::{Mat3, Transform, Vec3};

/// `PointActuator`: force `control * optimal_force` along `direction` at a point of `body`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointActuator {
    /// The body the force acts on (a BodySet body).
    pub body: BodyId,
    /// Application point, m: in the body frame, or in ground if `point_is_global`.
    pub point_m: Vec3,
    /// `point_is_global`: the point is a fixed ground location (the force acts at the body
    /// material point that is there at the current pose).
    pub point_is_global: bool,
    /// Unit force direction: in the body frame, or in ground if `force_is_global`.
    pub direction: Vec3,
    /// `force_is_global`: the direction is fixed in ground.
    pub force_is_global: bool,
    /// `optimal_force`, N.
    pub optimal_force_n: f64,
    /// `min_control`, `max_control`.
    pub control_range: [f64; 2],
}

impl PointActuator {
    /// Ground application point (m) and ground force (N) of a force magnitude `force_n`
    /// (= control * optimal force) with the body at pose `x_gb` (body frame in ground).
    #[inline]
    pub fn load_in_ground(&self, x_gb: &Transform, force_n: f64) -> (Vec3, Vec3) {
        let point_g = if self.point_is_global { self.point_m } else { x_gb.apply(&self.point_m) };
        let dir_g = if self.force_is_global { self.direction } else { x_gb.rotation * self.direction };
        (point_g, dir_g * force_n)
    }
}

/// `TorqueActuator`: torque `control * optimal_force` about `axis` on `body_a`, and the
/// opposite torque on `body_b`.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueActuator {
    /// `bodyA`: receives `+torque`.
    pub body_a: BodyId,
    /// `bodyB`: receives `-torque` (ground allowed).
    pub body_b: BodyId,
    /// Unit axis: in ground if `torque_is_global` (OpenSim's default), else in body A's frame.
    pub axis: Vec3,
    /// `torque_is_global`.
    pub torque_is_global: bool,
    /// `optimal_force`, N m.
    pub optimal_force_nm: f64,
    /// `min_control`, `max_control`.
    pub control_range: [f64; 2],
}

impl TorqueActuator {
    /// The torque on body A in ground (N m) for a magnitude `torque_nm` (= control * optimal
    /// force), with body A's orientation `r_ga`.
    #[inline]
    pub fn torque_in_ground(&self, r_ga: &Mat3, torque_nm: f64) -> Vec3 {
        if self.torque_is_global {
            self.axis * torque_nm
        } else {
            r_ga * self.axis * torque_nm
        }
    }
}

/// `v / |v|`, or `None` for a zero or non-finite vector (OpenSim normalizes direction and axis
/// at every evaluation; a zero vector would give NaN forces).
pub fn unit(v: Vec3) -> Option<Vec3> {
    let n = v.norm();
    (n > 0.0 && n.is_finite()).then(|| v / n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::spatial::rot_z;

    #[test]
    fn global_and_body_fixed_point_and_direction() {
        let x = Transform::new(rot_z(std::f64::consts::FRAC_PI_2), Vec3::new(1.0, 2.0, 0.0));
        let mut a = PointActuator {
            body: BodyId(1),
            point_m: Vec3::new(0.5, 0.0, 0.0),
            point_is_global: false,
            direction: Vec3::x(),
            force_is_global: true,
            optimal_force_n: 1.0,
            control_range: [-1.0, 1.0],
        };
        let (p, f) = a.load_in_ground(&x, 3.0);
        assert!((p - Vec3::new(1.0, 2.5, 0.0)).norm() < 1e-15 && (f - Vec3::new(3.0, 0.0, 0.0)).norm() < 1e-15);
        a.point_is_global = true;
        a.force_is_global = false;
        let (p, f) = a.load_in_ground(&x, 3.0);
        assert!((p - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-15 && (f - Vec3::new(0.0, 3.0, 0.0)).norm() < 1e-15);
        let t = TorqueActuator {
            body_a: BodyId(1),
            body_b: BodyId(0),
            axis: Vec3::x(),
            torque_is_global: false,
            optimal_force_nm: 1.0,
            control_range: [-1.0, 1.0],
        };
        assert!((t.torque_in_ground(&x.rotation, 2.0) - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-15);
        assert_eq!(unit(Vec3::zeros()), None);
    }
}
