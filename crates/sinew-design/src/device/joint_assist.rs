//! Ideal joint assistance (OpenSim `CoordinateActuator` with a fixed profile): a generalized
//! force on one coordinate as a function of its angle, of time, a fraction of the biological
//! inverse-dynamics torque, or gravity compensation `K (tau_g + tau_load)`.

use super::{interpolate, DeviceFrame, FrameContext};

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

    /// Adds the moment to `gen`.
    pub fn evaluate(&self, ctx: &FrameContext, gen: &mut [f64]) -> DeviceFrame {
        let m = self.moment(ctx);
        gen[self.coord] += m;
        let speed = ctx.u[self.coord];
        DeviceFrame { force: m, length: ctx.q[self.coord], speed, power_w: -m * speed }
    }
}
