//! `ExpressionBasedBushingForce` (primer-simulation section 3.4): the bushing deflections of
//! [`super::bushing`], elastic part `-expr(θ, δ)`, damping `-c q̇`, mapped to the frames as the
//! linear bushing.

use super::{bushing, ForceSink};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::ExpressionBushingParams;

/// Applies the bushing's loads on both bodies.
pub fn apply(p: &ExpressionBushingParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let b = &p.bushing;
    let (theta, delta, theta_dot, delta_dot) = bushing::deflection(b, tree, kin);
    let x = [theta.x, theta.y, theta.z, delta.x, delta.y, delta.z];
    let e = |i: usize| p.expressions[i].eval(&x);
    let f_rot = -Vec3::new(e(0), e(1), e(2)) - b.rotational_damping.component_mul(&theta_dot);
    let f_tr = -Vec3::new(e(3), e(4), e(5)) - b.translational_damping.component_mul(&delta_dot);
    bushing::apply_internal(b, tree, kin, &theta, &f_rot, &f_tr, sink);
}
