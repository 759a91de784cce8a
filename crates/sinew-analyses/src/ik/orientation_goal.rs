//! Orientation goal: a sensor frame fixed in a body tracks a measured rotation in ground
//! (Simbody `OrientationSensors`, used by OpenSense IMU IK).
//!
//! Residual: the rotation vector `e = log(R_target^T R_current)` (|e| is the angle Simbody's
//! goal squares), with `R_current = R_GB R_sensor_in_body`. Its Jacobian column for mobility k
//! is `J_l^-1(e) R_target^T w_k` (`w_k` the mobility's angular twist in ground; `J_l^-1` the
//! inverse left Jacobian of SO(3)), exact for any residual size.

use nalgebra::{DMatrix, Rotation3};
use sinew_kinematics::{KinematicsData, NodeId};
use sinew_model::math::spatial::{skew, Mat3, Vec3};

/// A body-fixed sensor frame tracking a measured orientation in ground.
#[derive(Clone, Debug)]
pub struct OrientationGoal {
    /// Sensor name (messages and outputs).
    pub name: String,
    /// Tree node of the body carrying the sensor.
    pub node: NodeId,
    /// Rotation of the sensor frame in the body frame (R_BS).
    pub sensor_in_body: Mat3,
    /// Measured rotation of the sensor frame in ground (R_GS); any NaN drops the goal.
    pub target_in_ground: Mat3,
    /// Weight (>= 0).
    pub weight: f64,
}

impl OrientationGoal {
    /// Current rotation of the sensor frame in ground.
    pub fn rotation_in_ground(&self, kin: &KinematicsData) -> Mat3 {
        kin.node_pose[self.node.idx()].rotation * self.sensor_in_body
    }

    /// Rotation vector of `R_target^T R_current` (rad): the orientation error.
    pub fn error_vector(&self, kin: &KinematicsData) -> Vec3 {
        log_so3(&(self.target_in_ground.transpose() * self.rotation_in_ground(kin)))
    }

    pub(crate) fn fill(&self, kin: &KinematicsData, s: f64, chain: &[usize], r: &mut [f64], j: &mut DMatrix<f64>, row: usize) {
        let e = self.error_vector(kin);
        for a in 0..3 {
            r[a] = s * e[a];
        }
        let map = inverse_left_jacobian(&e) * self.target_in_ground.transpose();
        for &k in chain {
            let col = map * kin.twist_w[k];
            for a in 0..3 {
                j[(row + a, k)] = s * col[a];
            }
        }
    }
}

/// Rotation vector of a rotation matrix, accurate to rounding near the identity (angle from
/// `atan2(|v|, (tr - 1) / 2)` with `v` the axial vector of the skew part).
fn log_so3(r: &Mat3) -> Vec3 {
    let v = 0.5 * Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let s = v.norm();
    let c = 0.5 * (r.trace() - 1.0);
    if c > -0.99 {
        let th = s.atan2(c);
        if s < 1e-300 {
            v
        } else {
            v * (th / s)
        }
    } else {
        // Near pi the skew part loses the axis; take it from the quaternion.
        Rotation3::from_matrix_unchecked(*r).scaled_axis()
    }
}

/// Inverse of SO(3)'s left Jacobian at rotation vector `e`.
fn inverse_left_jacobian(e: &Vec3) -> Mat3 {
    let th = e.norm();
    let k = skew(e);
    let c = if th < 1e-4 { 1.0 / 12.0 + th * th / 720.0 } else { 1.0 / (th * th) - (1.0 + th.cos()) / (2.0 * th * th.sin()) };
    Mat3::identity() - 0.5 * k + c * (k * k)
}
