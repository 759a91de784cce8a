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

use super::{interpolate, DeviceFrame, FrameContext};
use sinew_kinematics::NodeId;
use sinew_model::math::spatial::Vec3;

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

    /// Adds the moment (or its cuff loads) to `gen`.
    pub fn evaluate(&self, ctx: &FrameContext, gen: &mut [f64]) -> DeviceFrame {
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
}
