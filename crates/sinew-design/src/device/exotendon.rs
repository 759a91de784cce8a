//! Passive exotendon: OpenSim's `PathSpring` law along a wrapped path,
//! `T = k max(0, L - L0) (1 + d L-dot)`, tension only.

use super::path::{add_path_force, compile_path, path_interface_forces, path_point_forces, update_path, PathTemplate};
use super::{
    Device, DeviceBehaviour, DeviceFrame, DeviceScratch, DeviceSpec, DeviceSpecKind, DeviceTemplate, DeviceTemplateKind, FrameContext, InterfaceSlot, Param,
};
use crate::check::DeviceCx;
use crate::spec::{PointSpec, Value, WrapUse};
use serde::Deserialize;
use sinew_kinematics::path::CompiledPath;
use sinew_kinematics::{NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use toml::Spanned;

/// `[[device]] kind = "exotendon"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExotendonSpec {
    /// Name.
    pub name: String,
    /// `"exotendon"`.
    pub kind: serde::de::IgnoredAny,
    /// Path points.
    pub point: Vec<Spanned<PointSpec>>,
    /// Wrap surfaces the path uses (see [`WrapUse`]).
    #[serde(default)]
    pub wraps: Vec<Spanned<WrapUse>>,
    /// Stiffness, N/m (> 0).
    pub stiffness_npm: Value,
    /// Rest length, m (> 0).
    pub rest_length_m: Value,
    /// Dissipation, s/m (default 0).
    pub dissipation_spm: Option<Value>,
}

/// A compiled exotendon.
#[derive(Clone, Debug)]
pub struct ExotendonTemplate {
    name: String,
    path: PathTemplate,
    stiffness_npm: Param,
    rest_length_m: Param,
    dissipation_spm: Param,
}

/// An exotendon with bound parameters.
#[derive(Clone, Debug)]
pub struct Exotendon {
    /// Name.
    pub name: String,
    /// Compiled path.
    pub path: CompiledPath,
    /// Stiffness, N/m.
    pub stiffness_npm: f64,
    /// Rest length, m.
    pub rest_length_m: f64,
    /// Dissipation, s/m.
    pub dissipation_spm: f64,
}

impl DeviceSpecKind for ExotendonSpec {
    fn name(&self) -> &str {
        &self.name
    }

    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate> {
        let n = &self.name;
        let path = compile_path(cx, at, n, &self.point, &self.wraps);
        let k = cx.param(at, n, "stiffness_npm", &self.stiffness_npm, Some(0.0));
        let l0 = cx.param(at, n, "rest_length_m", &self.rest_length_m, Some(0.0));
        let d = cx.param_or(at, n, "dissipation_spm", &self.dissipation_spm, 0.0, None);
        Some(DeviceTemplate::Exotendon(ExotendonTemplate { name: n.clone(), path: path?, stiffness_npm: k?, rest_length_m: l0?, dissipation_spm: d? }))
    }
}

impl DeviceTemplateKind for ExotendonTemplate {
    fn name(&self) -> &str {
        &self.name
    }

    fn bind(&self, model: &Model, tree: &Tree, x: &[f64]) -> Device {
        Device::Exotendon(Exotendon {
            name: self.name.clone(),
            path: self.path.bind(model, tree, &self.name, x),
            stiffness_npm: self.stiffness_npm.at(x),
            rest_length_m: self.rest_length_m.at(x),
            dissipation_spm: self.dissipation_spm.at(x),
        })
    }

    fn interface_slots(&self) -> Vec<InterfaceSlot> {
        self.path.interface_slots()
    }
}

impl DeviceBehaviour for Exotendon {
    fn name(&self) -> &str {
        &self.name
    }

    fn path(&self) -> Option<&CompiledPath> {
        Some(&self.path)
    }

    fn interface_count(&self) -> usize {
        self.path.points.len() + self.path.wraps.len()
    }

    fn evaluate(&self, ctx: &FrameContext, scratch: &mut DeviceScratch, gen: &mut [f64], _column: &mut [f64]) -> DeviceFrame {
        let precomputed = scratch.path_precomputed;
        let data = scratch.path.as_mut().expect("path device");
        if !precomputed {
            update_path(ctx, &self.path, data);
        }
        let stretch = (data.length_m - self.rest_length_m).max(0.0);
        let tension = (self.stiffness_npm * stretch * (1.0 + self.dissipation_spm * data.lengthening_speed_mps)).max(0.0);
        if tension > 0.0 {
            add_path_force(data, tension, gen);
        }
        DeviceFrame { force: tension, length: data.length_m, speed: data.lengthening_speed_mps, power_w: tension * data.lengthening_speed_mps }
    }

    fn point_forces(&self, _ctx: &FrameContext, scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]) {
        path_point_forces(scratch.path.as_ref().expect("path device"), value, apply, mobility)
    }

    fn interface_forces(&self, _ctx: &FrameContext, scratch: &DeviceScratch, value: f64, out: &mut [Vec3]) {
        path_interface_forces(&self.path, scratch.path.as_ref().expect("path device"), value, out)
    }
}
