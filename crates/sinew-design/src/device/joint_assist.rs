//! Ideal joint assistance (OpenSim `CoordinateActuator` with a fixed profile): a generalized
//! force on one coordinate as a function of its angle, of time, a fraction of the biological
//! inverse-dynamics torque, or gravity compensation `K (tau_g + tau_load)`.
//!
//! With [`Cuffs`] the torque of a rotational coordinate reaches the body as a rigid exoskeleton
//! delivers it: a force at the distal cuff, perpendicular to the joint axis and to the cuff's
//! lever arm, of the size that makes the torque about the axis, and the opposite force plus the
//! balancing moment at the proximal attachment (a rigid harness). The massless exoskeleton then
//! applies no net wrench to the body; the coordinate gets the same generalized force as the ideal
//! torque, but the joint reactions and the interface loads are those of the cuffs.

use super::path::{compile_points, PointTemplate};
use super::{
    interpolate, Device, DeviceBehaviour, DeviceFrame, DeviceScratch, DeviceSpec, DeviceSpecKind, DeviceTemplate, DeviceTemplateKind, FrameContext,
    InterfaceSlot, Param,
};
use crate::check::DeviceCx;
use crate::spec::{PointSpec, Value};
use serde::Deserialize;
use sinew_kinematics::{NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{Model, MotionType};
use toml::Spanned;

/// The assistance profile's kind in the study file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileKind {
    /// Moment from `table` over the coordinate value (degrees for rotational coordinates), times `gain` (default 1).
    Angle,
    /// Moment from `table` over time, times `gain` (default 1).
    Time,
    /// `gain` x the net inverse-dynamics torque.
    IdFraction,
    /// `gain` x the gravity-holding torque.
    GravityCompensation,
}

/// `[[device]] kind = "joint_assist"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointAssistSpec {
    /// Name.
    pub name: String,
    /// `"joint_assist"`.
    pub kind: serde::de::IgnoredAny,
    /// The coordinate.
    pub coordinate: Spanned<String>,
    /// Profile.
    pub profile: Spanned<ProfileKind>,
    /// Table `[[x, y], ...]`: angle (deg) -> moment (N m) or time (s) -> moment.
    pub table: Option<Vec<[f64; 2]>>,
    /// Fraction of the ID torque, gravity-compensation gain K, or a factor on the table's moments.
    pub gain: Option<Value>,
    /// Cuffs: `[proximal attachment, distal cuff]` (2 points), or none for an ideal torque.
    #[serde(default)]
    pub point: Vec<Spanned<PointSpec>>,
}

/// A compiled joint assistance.
#[derive(Clone, Debug)]
pub struct JointAssistTemplate {
    name: String,
    coord: usize,
    rotational: bool,
    profile: ProfileKind,
    table: Vec<[f64; 2]>,
    gain: Param,
    cuffs: Option<[PointTemplate; 2]>,
}

impl DeviceSpecKind for JointAssistSpec {
    fn name(&self) -> &str {
        &self.name
    }

    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate> {
        let n = &self.name;
        let coord = cx.model.coord_id(self.coordinate.get_ref()).map(|c| c.idx());
        if coord.is_none() {
            cx.problem(&self.coordinate, n, format!("the model has no coordinate '{}'", self.coordinate.get_ref()));
        }
        let rotational = coord.is_some_and(|c| cx.model.coordinates[c].motion_type == MotionType::Rotational);
        let mut cuffs = None;
        let mut ok = true;
        if !self.point.is_empty() {
            if self.point.len() != 2 {
                cx.problem(at, n, format!("joint_assist cuffs are `point = [proximal attachment, distal cuff]` (2 points), got {}", self.point.len()));
                ok = false;
            }
            if coord.is_some() && !rotational {
                cx.problem(at, n, "cuffs need a rotational coordinate");
                ok = false;
            }
            let pts = compile_points(cx, n, &self.point);
            cuffs = pts.and_then(|p| <[PointTemplate; 2]>::try_from(p).ok());
            ok &= cuffs.is_some();
        }
        let profile = *self.profile.get_ref();
        let (table, gain) = compile_profile(cx, at, n, &self.profile, &self.table, &self.gain);
        if !ok {
            return None;
        }
        Some(DeviceTemplate::JointAssist(JointAssistTemplate { name: n.clone(), coord: coord?, rotational, profile, table, gain: gain?, cuffs }))
    }
}

impl DeviceTemplateKind for JointAssistTemplate {
    fn name(&self) -> &str {
        &self.name
    }

    fn bind(&self, _model: &Model, tree: &Tree, x: &[f64]) -> Device {
        let gain = self.gain.at(x);
        let scaled = || self.table.iter().map(|[t, y]| [*t, y * gain]).collect();
        let profile = match self.profile {
            ProfileKind::Angle => Profile::Angle(scaled()),
            ProfileKind::Time => Profile::Time(scaled()),
            ProfileKind::IdFraction => Profile::IdFraction(gain),
            ProfileKind::GravityCompensation => Profile::GravityCompensation(gain),
        };
        let cuffs = self.cuffs.as_ref().map(|[p, d]| Cuffs {
            proximal: (tree.node_of(p.body), Param::vec3(&p.location_m, x)),
            distal: (tree.node_of(d.body), Param::vec3(&d.location_m, x)),
        });
        Device::JointAssist(JointAssist { name: self.name.clone(), coord: self.coord, rotational: self.rotational, profile, cuffs })
    }

    fn interface_slots(&self) -> Vec<InterfaceSlot> {
        match &self.cuffs {
            Some([p, d]) => vec![(format!("cuff_{}", d.body_name), d.contact_area_m2), (format!("harness_{}", p.body_name), p.contact_area_m2)],
            None => Vec::new(),
        }
    }
}

/// Where a rigid exoskeleton's torque enters the body.
#[derive(Clone, Debug)]
pub struct Cuffs {
    /// Proximal attachment (harness, transmits force and moment): node and point in its frame, m.
    pub proximal: (NodeId, Vec3),
    /// Distal cuff (transmits force only): node and point in its frame, m.
    pub distal: (NodeId, Vec3),
}

/// Loads of a cuff-delivered torque at one frame, ground frame.
#[derive(Clone, Copy, Debug)]
pub struct CuffLoads {
    /// Distal cuff point, m.
    pub distal_point: Vec3,
    /// Force on the body at the distal cuff, N.
    pub distal_force: Vec3,
    /// Proximal attachment point, m.
    pub proximal_point: Vec3,
    /// Force on the body at the proximal attachment (= -distal force), N.
    pub proximal_force: Vec3,
    /// Moment on the body at the proximal attachment, N m.
    pub proximal_moment: Vec3,
}

/// Assistance profile.
#[derive(Clone, Debug)]
pub enum Profile {
    /// Moment (N m) from a table over the coordinate value (degrees for rotational coordinates).
    Angle(Vec<[f64; 2]>),
    /// Moment (N m) from a table over time (s).
    Time(Vec<[f64; 2]>),
    /// `gain x` the net ID torque of the coordinate.
    IdFraction(f64),
    /// `K x` the torque holding the pose against gravity (model plus welded loads).
    GravityCompensation(f64),
}

/// A joint assistance device.
#[derive(Clone, Debug)]
pub struct JointAssist {
    /// Name.
    pub name: String,
    /// Coordinate index.
    pub coord: usize,
    /// True if the coordinate is rotational (tables in degrees).
    pub rotational: bool,
    /// Profile.
    pub profile: Profile,
    /// Delivery through cuffs instead of an ideal generalized force.
    pub cuffs: Option<Cuffs>,
}

impl JointAssist {
    /// The assisting generalized force at the frame.
    pub fn moment(&self, ctx: &FrameContext) -> f64 {
        let q = ctx.q[self.coord];
        match &self.profile {
            Profile::Angle(t) => interpolate(t, if self.rotational { q.to_degrees() } else { q }),
            Profile::Time(t) => interpolate(t, ctx.time),
            Profile::IdFraction(g) => g * ctx.id_tau[self.coord],
            Profile::GravityCompensation(k) => k * ctx.gravity_tau[self.coord],
        }
    }

    /// The cuff loads of moment `m` at this frame, if the device has cuffs and the coordinate's
    /// mobility is a rotation (axis from its ground twist).
    pub fn cuff_loads(&self, ctx: &FrameContext, m: f64) -> Option<CuffLoads> {
        let c = self.cuffs.as_ref()?;
        let (w, v0) = (ctx.kin.twist_w[self.coord], ctx.kin.twist_v0[self.coord]);
        let wn = w.norm();
        if wn < 1e-12 {
            return None;
        }
        let axis = w / wn;
        // A point of the axis: v0 = -w x o, so o = w x v0 / |w|^2 (the one nearest the origin).
        let o = w.cross(&v0) / (wn * wn);
        let b = ctx.kin.station_in_ground(c.distal.0, &c.distal.1);
        let a = ctx.kin.station_in_ground(c.proximal.0, &c.proximal.1);
        let r = b - o;
        let r_perp = r - axis * r.dot(&axis);
        let d2 = r_perp.norm_squared();
        if d2 < 1e-12 {
            return None;
        }
        // Moment about the axis m / |w| per unit twist, so that w . (r x f) = m.
        let f = axis.cross(&r_perp) * (m / wn / d2);
        Some(CuffLoads { distal_point: b, distal_force: f, proximal_point: a, proximal_force: -f, proximal_moment: -(b - a).cross(&f) })
    }
}

impl DeviceBehaviour for JointAssist {
    fn name(&self) -> &str {
        &self.name
    }

    fn interface_count(&self) -> usize {
        if self.cuffs.is_some() {
            2
        } else {
            0
        }
    }

    /// Adds the moment (or its cuff loads) to `gen`.
    fn evaluate(&self, ctx: &FrameContext, _scratch: &mut DeviceScratch, gen: &mut [f64], _column: &mut [f64]) -> DeviceFrame {
        let m = self.moment(ctx);
        match (self.cuffs.as_ref(), self.cuff_loads(ctx, m)) {
            (Some(c), Some(l)) => {
                ctx.kin.add_point_force(ctx.tree, c.distal.0, &l.distal_point, &l.distal_force, gen);
                let about_origin = l.proximal_point.cross(&l.proximal_force) + l.proximal_moment;
                ctx.kin.add_spatial_force(ctx.tree, c.proximal.0, &about_origin, &l.proximal_force, gen);
            }
            _ => gen[self.coord] += m,
        }
        let speed = ctx.u[self.coord];
        DeviceFrame { force: m, length: ctx.q[self.coord], speed, power_w: -m * speed }
    }

    fn point_forces(&self, ctx: &FrameContext, _scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]) {
        match (self.cuffs.as_ref(), self.cuff_loads(ctx, value)) {
            (Some(c), Some(l)) => {
                apply(c.distal.0, &l.distal_point, &l.distal_force);
                apply(c.proximal.0, &l.proximal_point, &l.proximal_force);
                // The harness moment as a couple of two point forces 0.1 m apart.
                let mm = l.proximal_moment;
                if mm.norm() > 0.0 {
                    let pick = if mm.x.abs() < 0.9 * mm.norm() { Vec3::x() } else { Vec3::y() };
                    let u = (pick - mm * (pick.dot(&mm) / mm.norm_squared())).normalize() * 0.1;
                    let f = mm.cross(&u) / u.norm_squared();
                    apply(c.proximal.0, &(l.proximal_point + u), &f);
                    apply(c.proximal.0, &l.proximal_point, &(-f));
                }
            }
            _ => mobility[self.coord] += value,
        }
    }

    fn interface_forces(&self, ctx: &FrameContext, _scratch: &DeviceScratch, value: f64, out: &mut [Vec3]) {
        if let Some(l) = self.cuff_loads(ctx, value) {
            out[0] = l.distal_force;
            out[1] = l.proximal_force;
        }
    }
}

/// The assistance profile's table and gain, checked (shared by the ideal joint assistance and the
/// contact cuff): angle and time profiles need a `table` (gain defaults to 1), ID-fraction and
/// gravity-compensation profiles need a `gain`. `None` gain: a problem was recorded.
pub(super) fn compile_profile(
    cx: &mut DeviceCx,
    at: &Spanned<DeviceSpec>,
    n: &str,
    profile: &Spanned<ProfileKind>,
    table: &Option<Vec<[f64; 2]>>,
    gain: &Option<Value>,
) -> (Vec<[f64; 2]>, Option<Param>) {
    match profile.get_ref() {
        ProfileKind::Angle | ProfileKind::Time => match table {
            Some(t) if cx.table(profile, n, "table", t) => (t.clone(), cx.param_or(at, n, "gain", gain, 1.0, None)),
            Some(_) => (Vec::new(), None),
            None => {
                cx.problem(profile, n, "profile needs `table` with >= 2 rows of ascending x");
                (Vec::new(), None)
            }
        },
        ProfileKind::IdFraction | ProfileKind::GravityCompensation => match gain {
            Some(g) => (Vec::new(), cx.param(at, n, "gain", g, None)),
            None => {
                cx.problem(at, n, "`gain` is required");
                (Vec::new(), None)
            }
        },
    }
}
