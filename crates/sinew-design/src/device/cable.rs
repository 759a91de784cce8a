//! Cable (OpenSim `PathActuator`): tension along a path, either an SO actuator with an
//! optimal force (tension = control x optimal force, control >= 0: cables only pull) or a
//! prescribed tension profile over time.

use super::path::{add_path_force, compile_path, path_interface_forces, path_point_forces, update_path, PathTemplate};
use super::{
    interpolate, Device, DeviceBehaviour, DeviceFrame, DeviceScratch, DeviceSpec, DeviceSpecKind, DeviceTemplate, DeviceTemplateKind, FrameContext,
    InterfaceSlot, Param,
};
use crate::check::DeviceCx;
use crate::spec::{PointSpec, Value, WrapUse};
use serde::Deserialize;
use sinew_kinematics::path::CompiledPath;
use sinew_kinematics::{NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use toml::Spanned;

/// `[[device]] kind = "cable"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableSpec {
    /// Name.
    pub name: String,
    /// `"cable"`.
    pub kind: serde::de::IgnoredAny,
    /// Path points.
    pub point: Vec<Spanned<PointSpec>>,
    /// Wrap surfaces the path uses (see [`WrapUse`]).
    #[serde(default)]
    pub wraps: Vec<Spanned<WrapUse>>,
    /// Optimal force, N (SO actuator; > 0, required without `tension_profile`).
    pub optimal_force_n: Option<Value>,
    /// Prescribed tension `[[t, N], ...]` instead of SO control.
    pub tension_profile: Option<Vec<[f64; 2]>>,
}

/// A compiled cable.
#[derive(Clone, Debug)]
pub struct CableTemplate {
    name: String,
    path: PathTemplate,
    optimal_force_n: Param,
    tension_profile: Option<Vec<[f64; 2]>>,
}

/// A cable with bound parameters.
#[derive(Clone, Debug)]
pub struct Cable {
    /// Name.
    pub name: String,
    /// Compiled path.
    pub path: CompiledPath,
    /// Optimal force, N (tension per unit control).
    pub optimal_force_n: f64,
    /// Prescribed tension `[[t, N], ...]` instead of SO control.
    pub tension_profile: Option<Vec<[f64; 2]>>,
}

impl DeviceSpecKind for CableSpec {
    fn name(&self) -> &str {
        &self.name
    }

    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate> {
        let n = &self.name;
        let path = compile_path(cx, at, n, &self.point, &self.wraps);
        let f = match (&self.tension_profile, &self.optimal_force_n) {
            (Some(t), _) => cx.table(at, n, "tension_profile", t).then_some(Param::Const(1.0)),
            (None, Some(v)) => cx.param(at, n, "optimal_force_n", v, Some(0.0)),
            (None, None) => {
                cx.problem(at, n, "`optimal_force_n` is required (or a `tension_profile`)");
                None
            }
        };
        Some(DeviceTemplate::Cable(CableTemplate { name: n.clone(), path: path?, optimal_force_n: f?, tension_profile: self.tension_profile.clone() }))
    }
}

impl DeviceTemplateKind for CableTemplate {
    fn controls(&self) -> usize {
        usize::from(self.tension_profile.is_none())
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn bind(&self, model: &Model, tree: &Tree, x: &[f64]) -> Device {
        Device::Cable(Cable {
            name: self.name.clone(),
            path: self.path.bind(model, tree, &self.name, x),
            optimal_force_n: self.optimal_force_n.at(x),
            tension_profile: self.tension_profile.clone(),
        })
    }

    fn interface_slots(&self) -> Vec<InterfaceSlot> {
        self.path.interface_slots()
    }
}

impl DeviceBehaviour for Cable {
    fn name(&self) -> &str {
        &self.name
    }

    fn path(&self) -> Option<&CompiledPath> {
        Some(&self.path)
    }

    fn controls(&self) -> usize {
        usize::from(self.tension_profile.is_none())
    }

    fn interface_count(&self) -> usize {
        self.path.points.len() + self.path.wraps.len()
    }

    /// Prescribed: adds the tension's generalized force. Controlled: fills `column`.
    fn evaluate(&self, ctx: &FrameContext, scratch: &mut DeviceScratch, gen: &mut [f64], column: &mut [f64]) -> DeviceFrame {
        let precomputed = scratch.path_precomputed;
        let data = scratch.path.as_mut().expect("path device");
        if !precomputed {
            update_path(ctx, &self.path, data);
        }
        match &self.tension_profile {
            Some(t) => {
                let tension = interpolate(t, ctx.time).max(0.0);
                add_path_force(data, tension, gen);
                DeviceFrame { force: tension, length: data.length_m, speed: data.lengthening_speed_mps, power_w: tension * data.lengthening_speed_mps }
            }
            None => {
                for (c, u) in column.iter_mut().zip(&data.unit_generalized_force) {
                    *c = self.optimal_force_n * u;
                }
                DeviceFrame { force: self.optimal_force_n, length: data.length_m, speed: data.lengthening_speed_mps, power_w: 0.0 }
            }
        }
    }

    fn point_forces(&self, _ctx: &FrameContext, scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]) {
        path_point_forces(scratch.path.as_ref().expect("path device"), value, apply, mobility)
    }

    fn interface_forces(&self, _ctx: &FrameContext, scratch: &DeviceScratch, value: f64, out: &mut [Vec3]) {
        path_interface_forces(&self.path, scratch.path.as_ref().expect("path device"), value, out)
    }
}
