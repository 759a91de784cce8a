//! Rigid transforms and rotation helpers (right-handed, SI units).

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// 3-vector of `f64`.
pub type Vec3 = Vector3<f64>;
/// 3x3 matrix of `f64`.
pub type Mat3 = Matrix3<f64>;

/// A rigid transform `X_AB`: frame B's orientation `rotation` (R_AB) and origin `translation_m`
/// (p_AB, in A), so that a point `p_B` maps to `p_A = R_AB p_B + p_AB`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// R_AB: columns are B's axes expressed in A.
    pub rotation: Mat3,
    /// p_AB: B's origin expressed in A, metres.
    pub translation_m: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { rotation: Mat3::identity(), translation_m: Vec3::zeros() }
    }
    /// Transform from a rotation and a translation.
    pub fn new(rotation: Mat3, translation_m: Vec3) -> Self {
        Self { rotation, translation_m }
    }
    /// OpenSim frame offset: body-fixed XYZ Euler angles (rad) and a translation (m).
    pub fn from_xyz_euler(orientation_rad: Vec3, translation_m: Vec3) -> Self {
        Self { rotation: body_fixed_xyz(orientation_rad), translation_m }
    }
    /// `X_AC = X_AB * X_BC`.
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform { rotation: self.rotation * other.rotation, translation_m: self.rotation * other.translation_m + self.translation_m }
    }
    /// `X_BA = X_AB^-1`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation_m: -(rt * self.translation_m) }
    }
    /// Maps a point given in B to A.
    #[inline]
    pub fn apply(&self, p_b: &Vec3) -> Vec3 {
        self.rotation * p_b + self.translation_m
    }
    /// Maps a point given in A to B.
    #[inline]
    pub fn apply_inverse(&self, p_a: &Vec3) -> Vec3 {
        self.rotation.transpose() * (p_a - self.translation_m)
    }
    /// True if the transform is exactly the identity.
    pub fn is_identity(&self) -> bool {
        self.rotation == Mat3::identity() && self.translation_m == Vec3::zeros()
    }
}

/// Rotation about x by `a` rad.
#[inline]
pub fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
/// Rotation about y by `a` rad.
#[inline]
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
/// Rotation about z by `a` rad.
#[inline]
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Body-fixed XYZ Euler rotation `R_x(a0) R_y(a1) R_z(a2)` (Simbody `setRotationToBodyFixedXYZ`).
#[inline]
pub fn body_fixed_xyz(angles_rad: Vec3) -> Mat3 {
    rot_x(angles_rad.x) * rot_y(angles_rad.y) * rot_z(angles_rad.z)
}

/// Body-fixed XYZ Euler angles (rad) of a rotation matrix; inverse of [`body_fixed_xyz`].
pub fn to_body_fixed_xyz(r: &Mat3) -> Vec3 {
    // R = Rx(a) Ry(b) Rz(c): R[0,2] = sin b, R[1,2] = -sin a cos b, R[2,2] = cos a cos b,
    // R[0,1] = -cos b sin c, R[0,0] = cos b cos c.
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    Vec3::new(a, b, c)
}

/// Rotation by `angle_rad` about the unit `axis` (Rodrigues).
#[inline]
pub fn axis_angle(axis: &Vec3, angle_rad: f64) -> Mat3 {
    Rotation3::from_axis_angle(&Unit::new_unchecked(*axis), angle_rad).into_inner()
}

/// Skew-symmetric cross-product matrix `[v]x` so that `[v]x w = v x w`.
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip() {
        let a = Vec3::new(0.3, -0.7, 1.9);
        let r = body_fixed_xyz(a);
        assert!((to_body_fixed_xyz(&r) - a).norm() < 1e-14);
    }

    #[test]
    fn compose_inverse_is_identity() {
        let x = Transform::from_xyz_euler(Vec3::new(0.1, 0.2, 0.3), Vec3::new(1.0, -2.0, 0.5));
        let i = x.compose(&x.inverse());
        assert!((i.rotation - Mat3::identity()).norm() < 1e-15);
        assert!(i.translation_m.norm() < 1e-15);
    }
}
