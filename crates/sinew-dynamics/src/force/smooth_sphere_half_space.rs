//! `SmoothSphereHalfSpaceForce` (OpenSim 4.6 over Simbody's `SmoothSphereHalfSpaceForce`,
//! Falisse et al. 2019): Hertz force smoothed by `tanh` in the indentation, Hunt-Crossley
//! dissipation smoothed by `tanh` in the normal speed, and Stribeck friction on a smoothed slip
//! speed. It acts at every state (also without contact, with a vanishing magnitude).

use super::ForceSink;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::SmoothSphereHalfSpaceParams;

/// Applies the contact force: `-F` on the sphere body, `+F` on the half-space body, both at the
/// contact point midway through the indentation. `F` is along the half-space frame's +x axis
/// (into the solid) plus friction along the tangential slip.
pub fn apply(p: &SmoothSphereHalfSpaceParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let (sn, hn) = (tree.node_of(p.sphere_body), tree.node_of(p.half_space_body));
    let centre = kin.station_in_ground(sn, &p.sphere_centre_m);
    let x_gh = kin.node_pose[hn.idx()].compose(&p.half_space_in_body);
    let normal = x_gh.rotation * Vec3::x();
    // Indentation: the sphere's reach past the plane x = 0 of the half-space frame.
    let indentation = (centre - x_gh.translation_m).dot(&normal) + p.radius_m;
    let point = centre + normal * (p.radius_m - 0.5 * indentation);
    let v = kin.point_velocity(sn, &point) - kin.point_velocity(hn, &point);
    let vn = v.dot(&normal);
    let vt = v - normal * vn;
    let cf = p.constant_contact_force;
    // Hertz with half the stiffness^(2/3) (two equal materials), smoothed.
    let k = 0.5 * p.stiffness.powf(2.0 / 3.0);
    let fh = 4.0 / 3.0 * k * (p.radius_m * k).sqrt() * (indentation * indentation + cf).sqrt().powf(1.5);
    let fh = fh * (0.5 + 0.5 * (p.hertz_smoothing * indentation).tanh());
    // Hunt-Crossley, smoothed around the separation speed -2/(3c).
    let c = p.dissipation;
    let fhc = fh * (1.0 + 1.5 * c * vn) * (0.5 + 0.5 * (p.hunt_crossley_smoothing * (vn + 2.0 / (3.0 * c))).tanh());
    // Friction on the smoothed slip speed.
    let slip = (vt.norm_squared() + cf).sqrt();
    let vrel = slip / p.transition_velocity_mps;
    let (us, ud) = (p.static_friction, p.dynamic_friction);
    let ff = fhc * (vrel.min(1.0) * (ud + 2.0 * (us - ud) / (1.0 + vrel * vrel)) + p.viscous_friction * slip);
    // With constant_contact_force = 0 and no slip Simbody divides 0 by 0; the limit is no friction.
    let force = if slip > 0.0 { normal * fhc + vt * (ff / slip) } else { normal * fhc };
    sink.point_force(sn, &point, &(-force));
    sink.point_force(hn, &point, &force);
}
