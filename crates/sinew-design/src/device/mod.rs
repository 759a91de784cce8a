//! Devices attached to a model, one file per kind. A device either applies a known force
//! (exotendon, prescribed cable, joint assistance, body force), entering static optimization as
//! part of the constant term, or adds an actuator that SO controls (cable with an optimal force).
//!
//! Templates hold values that may be design variables; [`DeviceTemplate::instantiate`] binds them.

pub mod body_force;
pub mod cable;
pub mod exotendon;
pub mod joint_assist;

use sinew_kinematics::path::{CompiledPath, PathData};
use sinew_model::math::spatial::Vec3;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::Model;

/// What a device sees at one frame.
pub struct FrameContext<'a> {
    /// Model.
    pub model: &'a Model,
    /// Tree.
    pub tree: &'a Tree,
    /// Kinematics at (q, u).
    pub kin: &'a KinematicsData,
    /// Coordinates.
    pub q: &'a [f64],
    /// Speeds.
    pub u: &'a [f64],
    /// Time, s.
    pub time: f64,
    /// Net generalized forces the motion demands (inverse dynamics, no device).
    pub id_tau: &'a [f64],
    /// Generalized forces that hold the pose against gravity (ID with zero speed and acceleration).
    pub gravity_tau: &'a [f64],
}

/// A device's state at one frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct DeviceFrame {
    /// Tension or force magnitude (N), or moment (N m) for joint assistance.
    pub force: f64,
    /// Path length (m), or coordinate value for joint assistance.
    pub length: f64,
    /// Lengthening speed (m/s), or coordinate speed.
    pub speed: f64,
    /// Power absorbed by the device, W (tension x lengthening speed; - moment x speed for joints).
    pub power_w: f64,
}

/// A device with its values bound.
#[derive(Clone, Debug)]
pub enum Device {
    /// Passive elastic band along a path.
    Exotendon(exotendon::Exotendon),
    /// Cable along a path, SO-controlled or with a prescribed tension.
    Cable(cable::Cable),
    /// Ideal generalized force on a coordinate.
    JointAssist(joint_assist::JointAssist),
    /// Force at a body point along a body-fixed direction.
    BodyForce(body_force::BodyForce),
}

/// Per-thread scratch of a device (its path buffers).
pub struct DeviceScratch {
    /// Path buffers, for path devices.
    pub path: Option<PathData>,
}

impl Device {
    /// Name.
    pub fn name(&self) -> &str {
        match self {
            Device::Exotendon(d) => &d.name,
            Device::Cable(d) => &d.name,
            Device::JointAssist(d) => &d.name,
            Device::BodyForce(d) => &d.name,
        }
    }

    /// The device's compiled path, if it has one.
    pub fn path(&self) -> Option<&CompiledPath> {
        match self {
            Device::Exotendon(d) => Some(&d.path),
            Device::Cable(d) => Some(&d.path),
            _ => None,
        }
    }

    /// Number of interface slots (see `Engine::interface_slots`).
    pub fn interface_count(&self) -> usize {
        match self {
            Device::Exotendon(_) | Device::Cable(_) => self.path().map_or(0, |p| p.points.len() + p.wraps.len()),
            Device::JointAssist(d) if d.cuffs.is_some() => 2,
            _ => 0,
        }
    }

    /// Scratch sized for this device.
    pub fn scratch(&self, nu: usize) -> DeviceScratch {
        DeviceScratch { path: self.path().map(|p| PathData::new(p, nu)) }
    }

    /// Number of SO controls the device adds (0 or 1).
    pub fn controls(&self) -> usize {
        match self {
            Device::Cable(c) if c.tension_profile.is_none() => 1,
            _ => 0,
        }
    }

    /// Updates the device's path at this frame (if any) and adds its known generalized force
    /// into `gen`; for SO-controlled devices fills `column` (generalized force per unit control)
    /// and returns the force per unit control in `DeviceFrame::force`.
    pub fn evaluate(&self, ctx: &FrameContext, scratch: &mut DeviceScratch, gen: &mut [f64], column: &mut [f64]) -> DeviceFrame {
        match self {
            Device::Exotendon(d) => d.evaluate(ctx, scratch.path.as_mut().expect("path device"), gen),
            Device::Cable(d) => d.evaluate(ctx, scratch.path.as_mut().expect("path device"), gen, column),
            Device::JointAssist(d) => d.evaluate(ctx, gen),
            Device::BodyForce(d) => d.evaluate(ctx, gen),
        }
    }

    /// Adds the device's point forces (ground) for a tension/force value into `apply`
    /// (used for joint reactions).
    pub fn point_forces(&self, ctx: &FrameContext, scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(sinew_kinematics::NodeId, &sinew_model::math::spatial::Vec3, &sinew_model::math::spatial::Vec3), mobility: &mut [f64]) {
        match self {
            Device::Exotendon(_) | Device::Cable(_) => {
                let p = scratch.path.as_ref().expect("path device");
                for f in &p.unit_forces {
                    if f.force.iter().all(|x| x.is_finite()) {
                        apply(f.node, &f.point, &(f.force * value));
                    }
                }
                for (c, v) in &p.unit_mobility_forces {
                    mobility[*c] += v * value;
                }
            }
            Device::JointAssist(d) => match (d.cuffs.as_ref(), d.cuff_loads(ctx, value)) {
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
                _ => mobility[d.coord] += value,
            },
            Device::BodyForce(d) => d.point_force(ctx, value, apply),
        }
    }
}

/// Adds `tension * unit generalized force` of a computed path into `gen`.
pub(crate) fn add_path_force(path: &PathData, tension: f64, gen: &mut [f64]) {
    for (g, u) in gen.iter_mut().zip(&path.unit_generalized_force) {
        *g += tension * u;
    }
}

/// Computes a device path's geometry, speed and unit forces at the frame.
pub(crate) fn update_path(ctx: &FrameContext, path: &CompiledPath, data: &mut PathData) {
    data.compute_geometry(ctx.model, path, ctx.kin, ctx.q);
    data.compute_speed(ctx.model, path, ctx.kin, ctx.q, ctx.u);
    data.compute_forces(ctx.model, ctx.tree, path, ctx.kin, ctx.q);
}

/// Piecewise-linear interpolation in a table of `[x, y]` rows (ascending x), constant outside.
pub fn interpolate(table: &[[f64; 2]], x: f64) -> f64 {
    if table.is_empty() {
        return 0.0;
    }
    if x <= table[0][0] {
        return table[0][1];
    }
    for w in table.windows(2) {
        if x <= w[1][0] {
            let s = (x - w[0][0]) / (w[1][0] - w[0][0]).max(1e-300);
            return w[0][1] + s * (w[1][1] - w[0][1]);
        }
    }
    table[table.len() - 1][1]
}
