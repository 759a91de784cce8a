//! `PrescribedForce`: a force at a point and a torque, each three functions of time, on one
//! frame; force and torque in ground (`forceIsGlobal`) or in the frame, the point in ground
//! (`pointIsGlobal`) or in the frame (default: the frame origin).

use super::ForceSink;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::function::Function;
use sinew_model::math::spatial::Vec3;
use sinew_model::PrescribedForceParams;

fn eval3(f: &[Function; 3], t: f64) -> Vec3 {
    Vec3::new(f[0].eval(t).value, f[1].eval(t).value, f[2].eval(t).value)
}

/// Applies the force and torque at time `t`, s.
pub fn apply(p: &PrescribedForceParams, t: f64, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let node = tree.node_of(p.body);
    let x_g_frame = kin.node_pose[node.idx()].compose(&p.frame_in_body);
    let to_ground = |v: Vec3| if p.force_is_global { v } else { x_g_frame.rotation * v };
    if let Some(f) = &p.force {
        let point = match &p.point {
            Some(pf) if p.point_is_global => eval3(pf, t),
            Some(pf) => x_g_frame.apply(&eval3(pf, t)),
            None => x_g_frame.translation_m,
        };
        sink.point_force(node, &point, &to_ground(eval3(f, t)));
    }
    if let Some(m) = &p.torque {
        sink.moment(node, &to_ground(eval3(m, t)));
    }
}
