//! A force at a point of a body along a direction fixed in that body (e.g. a back-support
//! force perpendicular or parallel to the spine), with a constant or time-tabulated magnitude.

use super::{interpolate, DeviceFrame, FrameContext};
use sinew_kinematics::NodeId;
use sinew_model::math::spatial::Vec3;

/// A body-force device.
#[derive(Clone, Debug)]
pub struct BodyForce {
    /// Name.
    pub name: String,
    /// Node of the body.
    pub node: NodeId,
    /// Application point in the body, m.
    pub location_m: Vec3,
    /// Unit direction in the body frame.
    pub direction: Vec3,
    /// Magnitude, N, or a table over time.
    pub magnitude: Result<f64, Vec<[f64; 2]>>,
}

impl BodyForce {
    fn magnitude_at(&self, t: f64) -> f64 {
        match &self.magnitude {
            Ok(v) => *v,
            Err(table) => interpolate(table, t),
        }
    }

    /// Adds the force's generalized force.
    pub fn evaluate(&self, ctx: &FrameContext, gen: &mut [f64]) -> DeviceFrame {
        let mag = self.magnitude_at(ctx.time);
        let p = ctx.kin.station_in_ground(self.node, &self.location_m);
        let f = ctx.kin.node_pose[self.node.idx()].rotation * self.direction * mag;
        ctx.kin.add_point_force(ctx.tree, self.node, &p, &f, gen);
        let v = ctx.kin.point_velocity(self.node, &p);
        DeviceFrame { force: mag, length: 0.0, speed: 0.0, power_w: -f.dot(&v) }
    }

    /// The point force for joint reactions.
    pub fn point_force(&self, ctx: &FrameContext, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3)) {
        let p = ctx.kin.station_in_ground(self.node, &self.location_m);
        let f = ctx.kin.node_pose[self.node.idx()].rotation * self.direction * value;
        apply(self.node, &p, &f);
    }
}
