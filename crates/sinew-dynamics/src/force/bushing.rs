//! `BushingForce` (Simbody `Force::LinearBushing`, primer-simulation section 3.4): deflections
//! `(θx, θy, θz, δx, δy, δz)` = body-fixed XYZ angles of frame 2 (M) in frame 1 (F) and M's
//! origin in F; `f_i = -(k_i q_i + c_i q̇_i)`; the angle forces act on M as the moment `Nᵀ f`
//! (in M), the translation forces along F's axes at M's origin; F gets the opposite.

use super::ForceSink;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::{Mat3, Vec3};
use sinew_model::BushingParams;

/// Body-fixed X-Y-Z angles of `r` (`r = R_x(a) R_y(b) R_z(c)`), rad.
pub fn body_xyz_angles(r: &Mat3) -> Vec3 {
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    Vec3::new(a, b, c)
}

/// `N(θ)` with `θ̇ = N ω`, ω the angular velocity expressed in the rotated (M) frame
/// (Simbody `calcNForBodyXYZInBodyFrame`; singular at θy = ±90°).
pub fn n_body_xyz_in_body(theta: &Vec3) -> Mat3 {
    let (sb, cb) = theta.y.sin_cos();
    let (sc, cc) = theta.z.sin_cos();
    Mat3::new(cc / cb, -sc / cb, 0.0, sc, cc, 0.0, -sb * cc / cb, sb * sc / cb, 1.0)
}

/// Deflections and their rates: `(θ, δ, θ̇, δ̇)`.
pub fn deflection(p: &BushingParams, tree: &Tree, kin: &KinematicsData) -> (Vec3, Vec3, Vec3, Vec3) {
    let (n1, n2) = (tree.node_of(p.body1), tree.node_of(p.body2));
    let x_gf = kin.node_pose[n1.idx()].compose(&p.frame1);
    let x_gm = kin.node_pose[n2.idx()].compose(&p.frame2);
    let r_fm = x_gf.rotation.transpose() * x_gm.rotation;
    let theta = body_xyz_angles(&r_fm);
    let o_m = x_gm.translation_m;
    let delta = x_gf.rotation.transpose() * (o_m - x_gf.translation_m);
    let w_fm_in_m = x_gm.rotation.transpose() * (kin.node_omega[n2.idx()] - kin.node_omega[n1.idx()]);
    let theta_dot = n_body_xyz_in_body(&theta) * w_fm_in_m;
    let delta_dot = x_gf.rotation.transpose() * (kin.point_velocity(n2, &o_m) - kin.point_velocity(n1, &o_m));
    (theta, delta, theta_dot, delta_dot)
}

/// Applies the bushing's loads on both bodies.
pub fn apply(p: &BushingParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let (theta, delta, theta_dot, delta_dot) = deflection(p, tree, kin);
    let f_rot = -(p.rotational_stiffness.component_mul(&theta) + p.rotational_damping.component_mul(&theta_dot));
    let f_tr = -(p.translational_stiffness.component_mul(&delta) + p.translational_damping.component_mul(&delta_dot));
    apply_internal(p, tree, kin, &theta, &f_rot, &f_tr, sink);
}

/// Applies the generalized forces `f_rot` (per angle, N m) and `f_tr` (per translation, N) of
/// the deflection coordinates at angles `theta` as loads on the two frames' bodies
/// (OpenSim's `convertInternalForceToForcesOnFrames`).
pub fn apply_internal(p: &BushingParams, tree: &Tree, kin: &KinematicsData, theta: &Vec3, f_rot: &Vec3, f_tr: &Vec3, sink: &mut impl ForceSink) {
    let (n1, n2) = (tree.node_of(p.body1), tree.node_of(p.body2));
    let x_gf = kin.node_pose[n1.idx()].compose(&p.frame1);
    let x_gm = kin.node_pose[n2.idx()].compose(&p.frame2);
    let m_g = x_gm.rotation * (n_body_xyz_in_body(theta).transpose() * f_rot);
    let f_g = x_gf.rotation * f_tr;
    let o_m = x_gm.translation_m;
    sink.moment(n2, &m_g);
    sink.point_force(n2, &o_m, &f_g);
    sink.moment(n1, &(-m_g));
    sink.point_force(n1, &o_m, &(-f_g));
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::math::spatial::Transform;

    #[test]
    fn angles_round_trip_and_rates() {
        let th = Vec3::new(0.3, -0.4, 1.1);
        let r = Transform::from_xyz_euler(th, Vec3::zeros()).rotation;
        assert!((body_xyz_angles(&r) - th).norm() < 1e-14);
        // θ̇ = N ω_M: finite difference of the angles along a small rotation about a body axis.
        let w = Vec3::new(0.2, -0.7, 0.5);
        let h = 1e-7;
        let dr = nalgebra::Rotation3::from_scaled_axis(w * h).into_inner();
        let fd = (body_xyz_angles(&(r * dr)) - th) / h;
        assert!((fd - n_body_xyz_in_body(&th) * w).norm() < 1e-6);
    }
}
