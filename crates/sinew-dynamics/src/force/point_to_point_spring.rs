//! `PointToPointSpring` (Simbody `TwoPointLinearSpring`): tension `k (|p2 - p1| - L0)` along
//! the line between the points (pushes when compressed, nothing at zero distance).

use super::ForceSink;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::PointToPointSpringParams;

/// Applies the spring's forces on both bodies.
pub fn apply(p: &PointToPointSpringParams, tree: &Tree, kin: &KinematicsData, sink: &mut impl ForceSink) {
    let (n1, n2) = (tree.node_of(p.body1), tree.node_of(p.body2));
    let p1 = kin.station_in_ground(n1, &p.point1_m);
    let p2 = kin.station_in_ground(n2, &p.point2_m);
    let d = p2 - p1;
    let length = d.norm();
    if length == 0.0 {
        return;
    }
    let f = d * (p.stiffness_npm * (length - p.rest_length_m) / length);
    sink.point_force(n1, &p1, &f);
    sink.point_force(n2, &p2, &(-f));
}
