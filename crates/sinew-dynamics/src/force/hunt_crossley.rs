//! `HuntCrossleyForce` (Simbody `HuntCrossleyForce`, primer-simulation section 3.1): Hertz
//! contact with Hunt-Crossley dissipation and Stribeck friction between every pair of its
//! surfaces. Point contacts only: halfspace-sphere and sphere-sphere (mesh contacts give
//! Simbody triangle-mesh contacts, which this force ignores, as OpenSim does).

use super::ForceSink;
use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{ContactForceParams, ContactShape, ContactSurface};

/// A point contact: depth (m, > 0), normal from surface 1 into 2, contact location (ground)
/// and effective radius (m).
struct PointContact {
    depth: f64,
    normal: Vec3,
    location: Vec3,
    radius: f64,
}

fn sphere_centre(s: &ContactSurface, node: NodeId, kin: &KinematicsData) -> Vec3 {
    kin.station_in_ground(node, &s.frame_in_body.translation_m)
}

/// Contact of halfspace `h` (surface 1) with sphere `s` of radius `r` (surface 2).
fn halfspace_sphere(h: &ContactSurface, hn: NodeId, s: &ContactSurface, sn: NodeId, r: f64, kin: &KinematicsData) -> Option<PointContact> {
    let x_gh = kin.node_pose[hn.idx()].compose(&h.frame_in_body);
    let p = x_gh.apply_inverse(&sphere_centre(s, sn, kin));
    let depth = r + p.x;
    (depth > 0.0).then(|| PointContact { depth, normal: -(x_gh.rotation * Vec3::x()), location: x_gh.apply(&Vec3::new(depth / 2.0, p.y, p.z)), radius: r })
}

fn sphere_sphere(a: &ContactSurface, an: NodeId, ra: f64, b: &ContactSurface, bn: NodeId, rb: f64, kin: &KinematicsData) -> Option<PointContact> {
    let (c1, c2) = (sphere_centre(a, an, kin), sphere_centre(b, bn, kin));
    let d = c2 - c1;
    let dist = d.norm();
    let depth = ra + rb - dist;
    if !(depth > 0.0) || dist == 0.0 {
        return None;
    }
    let n = d / dist;
    Some(PointContact { depth, normal: n, location: c1 + n * (ra - depth / 2.0), radius: ra * rb / (ra + rb) })
}

/// Friction coefficient of two surfaces: `2 μ1 μ2 / (μ1 + μ2)` (0 if both are 0).
fn combine(m1: f64, m2: f64) -> f64 {
    if m1 + m2 == 0.0 {
        0.0
    } else {
        2.0 * m1 * m2 / (m1 + m2)
    }
}

/// Applies the contact forces of every touching pair of surfaces. As Simbody, a contact whose
/// normal force would be <= 0 (fast separation) ends the evaluation: later contacts of this
/// force apply nothing in this state.
pub fn apply(p: &ContactForceParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let n = p.surfaces.len();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&p.surfaces[i], &p.surfaces[j]);
            let (an, bn) = (tree.node_of(a.body), tree.node_of(b.body));
            // Surface 1 is the halfspace when there is one.
            let (s1, n1, s2, n2, contact) = match (&a.shape, &b.shape) {
                (ContactShape::HalfSpace, ContactShape::Sphere { radius_m }) => (a, an, b, bn, halfspace_sphere(a, an, b, bn, *radius_m, kin)),
                (ContactShape::Sphere { radius_m }, ContactShape::HalfSpace) => (b, bn, a, an, halfspace_sphere(b, bn, a, an, *radius_m, kin)),
                (ContactShape::Sphere { radius_m: ra }, ContactShape::Sphere { radius_m: rb }) => (a, an, b, bn, sphere_sphere(a, an, *ra, b, bn, *rb, kin)),
                _ => continue,
            };
            let Some(c) = contact else { continue };
            let (k1, k2) = (s1.stiffness.powf(2.0 / 3.0), s2.stiffness.powf(2.0 / 3.0));
            let w1 = k2 / (k1 + k2);
            let w2 = 1.0 - w1;
            let k = k1 * w1;
            let damping = s1.dissipation * w1 + s2.dissipation * w2;
            let point = c.location + c.normal * (c.depth * (0.5 - w1));
            let f_hertz = 4.0 / 3.0 * k * c.depth * (c.radius * k * c.depth).sqrt();
            let v = kin.point_velocity(n1, &point) - kin.point_velocity(n2, &point);
            let vn = v.dot(&c.normal);
            let vt = v - c.normal * vn;
            let f = f_hertz * (1.0 + 1.5 * damping * vn);
            if f <= 0.0 {
                return;
            }
            let mut force = c.normal * f;
            let slip = vt.norm();
            if slip > 0.0 {
                let us = combine(s1.static_friction, s2.static_friction);
                let ud = combine(s1.dynamic_friction, s2.dynamic_friction);
                let uv = combine(s1.viscous_friction, s2.viscous_friction);
                let vr = slip / p.transition_velocity_mps;
                let f_fr = f * (vr.min(1.0) * (ud + 2.0 * (us - ud) / (1.0 + vr * vr)) + uv * slip);
                force += vt * (f_fr / slip);
            }
            sink.point_force(n2, &point, &force);
            sink.point_force(n1, &point, &(-force));
        }
    }
}
