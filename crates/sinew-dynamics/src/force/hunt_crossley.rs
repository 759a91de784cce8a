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

/// Largest number of surfaces of one force ordered on the stack (more use a heap buffer).
const STACK_SURFACES: usize = 16;

/// Simbody's bounding sphere of a surface in ground: the frame origin (centre of a sphere;
/// the origin of a halfspace, radius infinite). A mesh counts with its frame origin and radius
/// 0 (sinew does not load mesh vertices; meshes only affect the order of the point contacts).
fn bounding_sphere(s: &ContactSurface, node: NodeId, kin: &KinematicsData) -> (Vec3, f64) {
    let r = match s.shape {
        ContactShape::Sphere { radius_m } => radius_m,
        ContactShape::HalfSpace => f64::INFINITY,
        ContactShape::Mesh { .. } => 0.0,
    };
    (sphere_centre(s, node, kin), r)
}

/// Writes into `order` the surfaces in the order Simbody's `GeneralContactSubsystem` visits
/// them (its sweep-and-prune): along the ground axis on which the bounding-sphere centres
/// deviate most from their mean (sum of absolute deviations; ties to the lower axis), sorted
/// by the start `c - r` of each bounding sphere on that axis (so a halfspace comes first).
fn simbody_order(p: &ContactForceParams, tree: &Tree, kin: &KinematicsData, order: &mut [usize], start: &mut [f64]) {
    let n = order.len();
    let mut mean = Vec3::zeros();
    for s in &p.surfaces {
        mean += sphere_centre(s, tree.node_of(s.body), kin);
    }
    mean /= n as f64;
    let mut dev = Vec3::zeros();
    for s in &p.surfaces {
        dev += (sphere_centre(s, tree.node_of(s.body), kin) - mean).abs();
    }
    let mut axis = if dev.x > dev.y { 0 } else { 1 };
    if dev.z > dev[axis] {
        axis = 2;
    }
    for (k, s) in p.surfaces.iter().enumerate() {
        let (c, r) = bounding_sphere(s, tree.node_of(s.body), kin);
        start[k] = c[axis] - r;
        order[k] = k;
    }
    // Insertion sort: stable, allocation-free, and the sets are small.
    for i in 1..n {
        let mut j = i;
        while j > 0 && start[order[j]] < start[order[j - 1]] {
            order.swap(j, j - 1);
            j -= 1;
        }
    }
}

/// Applies the contact forces of every touching pair of surfaces, pairs visited in Simbody's
/// order (see [`simbody_order`]). As Simbody, a contact whose normal force would be <= 0 (fast
/// separation) ends the evaluation: later contacts of this force apply nothing in this state.
pub fn apply(p: &ContactForceParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let n = p.surfaces.len();
    if n <= STACK_SURFACES {
        let mut order = [0usize; STACK_SURFACES];
        let mut start = [0.0f64; STACK_SURFACES];
        simbody_order(p, tree, kin, &mut order[..n], &mut start[..n]);
        apply_in_order(p, tree, kin, &order[..n], sink);
    } else {
        let mut order = vec![0usize; n];
        let mut start = vec![0.0f64; n];
        simbody_order(p, tree, kin, &mut order, &mut start);
        apply_in_order(p, tree, kin, &order, sink);
    }
}

fn apply_in_order(p: &ContactForceParams, tree: &Tree, kin: &KinematicsData, order: &[usize], sink: &mut impl ForceSink) {
    let n = order.len();
    for oi in 0..n {
        for oj in oi + 1..n {
            let (i, j) = (order[oi], order[oj]);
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
