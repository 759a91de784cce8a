//! A force at a point of a body along a direction fixed in that body (e.g. a back-support
//! force perpendicular or parallel to the spine), with a constant or time-tabulated magnitude.

use super::{
    interpolate, Device, DeviceBehaviour, DeviceFrame, DeviceScratch, DeviceSpec, DeviceSpecKind, DeviceTemplate, DeviceTemplateKind, FrameContext, Param,
};
use crate::check::DeviceCx;
use crate::spec::{Value, Vec3Spec};
use serde::Deserialize;
use sinew_kinematics::{NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{BodyId, Model};
use toml::Spanned;

/// `[[device]] kind = "body_force"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyForceSpec {
    /// Name.
    pub name: String,
    /// `"body_force"`.
    pub kind: serde::de::IgnoredAny,
    /// The body.
    pub body: Spanned<String>,
    /// Application point in the body, m.
    pub location_m: Vec3Spec,
    /// Direction in the body frame (normalized).
    pub direction: Vec3Spec,
    /// Magnitude, N (or a time table via `table`).
    pub force_n: Option<Value>,
    /// Magnitude over time `[[t, N], ...]`.
    pub table: Option<Vec<[f64; 2]>>,
}

/// A compiled body force.
#[derive(Clone, Debug)]
pub struct BodyForceTemplate {
    name: String,
    body: BodyId,
    location_m: [Param; 3],
    direction: [Param; 3],
    magnitude: Result<Param, Vec<[f64; 2]>>,
}

impl DeviceSpecKind for BodyForceSpec {
    fn name(&self) -> &str {
        &self.name
    }

    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate> {
        let n = &self.name;
        let body = cx.body(&self.body, n);
        let loc = cx.vec3(at, n, "location_m", &self.location_m);
        let dir = cx.vec3(at, n, "direction", &self.direction);
        let magnitude = match (&self.force_n, &self.table) {
            (Some(f), _) => cx.param(at, n, "force_n", f, None).map(Ok),
            (None, Some(t)) => cx.table(at, n, "table", t).then(|| Err(t.clone())),
            (None, None) => {
                cx.problem(at, n, "body_force needs `force_n` or a time `table`");
                None
            }
        };
        Some(DeviceTemplate::BodyForce(BodyForceTemplate { name: n.clone(), body: body?, location_m: loc?, direction: dir?, magnitude: magnitude? }))
    }
}

impl DeviceTemplateKind for BodyForceTemplate {
    fn name(&self) -> &str {
        &self.name
    }

    fn bind(&self, _model: &Model, tree: &Tree, x: &[f64]) -> Device {
        let dir = Param::vec3(&self.direction, x);
        Device::BodyForce(BodyForce {
            name: self.name.clone(),
            node: tree.node_of(self.body),
            location_m: Param::vec3(&self.location_m, x),
            direction: if dir.norm() > 0.0 { dir.normalize() } else { dir },
            magnitude: self.magnitude.as_ref().map(|p| p.at(x)).map_err(|t| t.clone()),
        })
    }
}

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
}

impl DeviceBehaviour for BodyForce {
    fn name(&self) -> &str {
        &self.name
    }

    /// Adds the force's generalized force.
    fn evaluate(&self, ctx: &FrameContext, _scratch: &mut DeviceScratch, gen: &mut [f64], _column: &mut [f64]) -> DeviceFrame {
        let mag = self.magnitude_at(ctx.time);
        let p = ctx.kin.station_in_ground(self.node, &self.location_m);
        let f = ctx.kin.node_pose[self.node.idx()].rotation * self.direction * mag;
        ctx.kin.add_point_force(ctx.tree, self.node, &p, &f, gen);
        let v = ctx.kin.point_velocity(self.node, &p);
        DeviceFrame { force: mag, length: 0.0, speed: 0.0, power_w: -f.dot(&v) }
    }

    /// The point force for joint reactions.
    fn point_forces(&self, ctx: &FrameContext, _scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), _mobility: &mut [f64]) {
        let p = ctx.kin.station_in_ground(self.node, &self.location_m);
        let f = ctx.kin.node_pose[self.node.idx()].rotation * self.direction * value;
        apply(self.node, &p, &f);
    }
}
