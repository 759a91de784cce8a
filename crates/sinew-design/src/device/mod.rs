//! Devices attached to a model, one file per kind. A device either applies a known force
//! (exotendon, prescribed cable, joint assistance, body force), entering static optimization as
//! part of the constant term, or adds an actuator that SO controls (cable with an optimal force).
//!
//! Each kind's file holds three types and their behaviour:
//! - its `[[device]]` keys as read (`XSpec`, serde) and [`DeviceSpecKind::compile`], which checks
//!   them against the model and the design variables once (names resolved to ids, `"$var"` to
//!   variable indices) and gives
//! - its template (`XTemplate`, [`DeviceTemplateKind`]), which binds a design vector to
//! - the device itself ([`DeviceBehaviour`]): its forces at a frame.
//!
//! A new kind is one new file plus one arm in the [`device_kinds!`] list below; the compiler
//! then checks every place that dispatches on the kind.

pub mod body_force;
pub mod cable;
pub mod contact_cuff;
pub mod exotendon;
pub mod joint_assist;
pub mod path;

use crate::check::DeviceCx;
use serde::Deserialize;
use sinew_kinematics::path::{CompiledPath, PathData};
use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use std::cell::RefCell;
use std::collections::VecDeque;
use toml::Spanned;

/// A device number fixed by the study file or given by a design variable (resolved once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Param {
    /// A literal.
    Const(f64),
    /// Index of the design variable.
    Var(usize),
}

impl Param {
    /// The value at design point `x` (variables in study order).
    pub fn at(&self, x: &[f64]) -> f64 {
        match self {
            Param::Const(v) => *v,
            Param::Var(i) => x[*i],
        }
    }

    /// A 3-vector at design point `x`.
    pub fn vec3(p: &[Param; 3], x: &[f64]) -> Vec3 {
        Vec3::new(p[0].at(x), p[1].at(x), p[2].at(x))
    }
}

/// An interface slot of a device: its name and contact area (m^2) if the study gives one.
pub type InterfaceSlot = (String, Option<f64>);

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

/// Per-thread scratch of a device (its path buffers).
pub struct DeviceScratch {
    /// Path buffers, for path devices.
    pub path: Option<PathData>,
    /// True when the runner has already filled `path` with this frame's results (a replay of an
    /// identical path geometry, see `runner.rs`): `evaluate` then skips recomputing the path.
    pub path_precomputed: bool,
}

/// The `[[device]]` keys of one kind, as read.
pub trait DeviceSpecKind {
    /// The device's name.
    fn name(&self) -> &str;
    /// Checks the keys against the model and the variables (problems go to `cx`, at `at` or a
    /// finer element) and resolves them into a template.
    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate>;
}

/// A compiled device of one kind, waiting for a design vector.
pub trait DeviceTemplateKind {
    /// The device's name.
    fn name(&self) -> &str;
    /// The device at design point `x`.
    fn bind(&self, model: &Model, tree: &Tree, x: &[f64]) -> Device;
    /// Interface slots (`p<k>_<body>` per path point then `wrap_<name>`; `cuff_<body>` and
    /// `harness_<body>` for cuffs; none otherwise), in the order of
    /// [`DeviceBehaviour::interface_forces`].
    fn interface_slots(&self) -> Vec<InterfaceSlot> {
        Vec::new()
    }
    /// Number of SO controls every binding of this template adds (0 or 1; as
    /// [`DeviceBehaviour::controls`], known before a design is bound).
    fn controls(&self) -> usize {
        0
    }
}

/// A device with its values bound: what it does at a frame.
pub trait DeviceBehaviour {
    /// Name.
    fn name(&self) -> &str;
    /// The device's compiled path, if it has one.
    fn path(&self) -> Option<&CompiledPath> {
        None
    }
    /// Number of SO controls the device adds (0 or 1).
    fn controls(&self) -> usize {
        0
    }
    /// Number of interface slots.
    fn interface_count(&self) -> usize {
        0
    }
    /// Updates the device's path at this frame (if any) and adds its known generalized force
    /// into `gen`; an SO-controlled device fills `column` (generalized force per unit control)
    /// and returns the force per unit control in `DeviceFrame::force`.
    fn evaluate(&self, ctx: &FrameContext, scratch: &mut DeviceScratch, gen: &mut [f64], column: &mut [f64]) -> DeviceFrame;
    /// Calls `apply(node, point, force)` (ground) for the device's point forces at tension/force
    /// `value`, and adds generalized forces it applies directly into `mobility` (joint reactions).
    fn point_forces(&self, ctx: &FrameContext, scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]);
    /// The force (ground, N) at each interface slot for tension/force `value`, after `evaluate`
    /// at this frame. Slots the frame does not define keep their previous value.
    fn interface_forces(&self, _ctx: &FrameContext, _scratch: &DeviceScratch, _value: f64, _out: &mut [Vec3]) {}
}

/// Declares the device kinds: `Variant(module::{Spec, Template, Device}) = "kind"`. Generates
/// [`DeviceSpec`], [`DeviceTemplate`] and [`Device`] and their dispatch.
macro_rules! device_kinds {
    ($($variant:ident($module:ident::{$spec:ident, $template:ident, $device:ident}) = $tag:literal),* $(,)?) => {
        /// `[[device]]` as read, by `kind`.
        #[derive(Clone, Debug)]
        pub enum DeviceSpec {
            $(#[doc = concat!("`kind = \"", $tag, "\"`.")] $variant($module::$spec),)*
        }

        /// A compiled device template (see the module docs).
        #[derive(Clone, Debug)]
        pub enum DeviceTemplate {
            $(#[doc = concat!("`kind = \"", $tag, "\"`.")] $variant($module::$template),)*
        }

        /// A device with its values bound.
        #[derive(Clone, Debug)]
        pub enum Device {
            $(#[doc = concat!("`kind = \"", $tag, "\"`.")] $variant($module::$device),)*
        }

        /// Every `kind` a `[[device]]` may have.
        pub const DEVICE_KINDS: &[&str] = &[$($tag),*];

        impl DeviceSpec {
            fn deserialize_kind<'de, D: serde::Deserializer<'de>>(kind: &str, d: D) -> Result<DeviceSpec, D::Error> {
                match kind {
                    $($tag => $module::$spec::deserialize(d).map(DeviceSpec::$variant),)*
                    other => Err(serde::de::Error::custom(format!("device kind '{other}' is not one of {}", DEVICE_KINDS.join(", ")))),
                }
            }

            /// The kind's keys.
            pub fn kind(&self) -> &dyn DeviceSpecKind {
                match self {
                    $(DeviceSpec::$variant(s) => s,)*
                }
            }
        }

        impl DeviceTemplate {
            /// The kind's template.
            pub fn kind(&self) -> &dyn DeviceTemplateKind {
                match self {
                    $(DeviceTemplate::$variant(s) => s,)*
                }
            }
        }

        impl Device {
            /// The kind's behaviour.
            pub fn kind(&self) -> &dyn DeviceBehaviour {
                match self {
                    $(Device::$variant(s) => s,)*
                }
            }
        }
    };
}

device_kinds! {
    Exotendon(exotendon::{ExotendonSpec, ExotendonTemplate, Exotendon}) = "exotendon",
    Cable(cable::{CableSpec, CableTemplate, Cable}) = "cable",
    JointAssist(joint_assist::{JointAssistSpec, JointAssistTemplate, JointAssist}) = "joint_assist",
    BodyForce(body_force::{BodyForceSpec, BodyForceTemplate, BodyForce}) = "body_force",
    ContactCuff(contact_cuff::{ContactCuffSpec, ContactCuffTemplate, ContactCuff}) = "contact_cuff",
}

thread_local! {
    /// The `kind` of each `[[device]]` of the file being read, in file order (see [`read_kinds`]).
    static KINDS: RefCell<VecDeque<String>> = const { RefCell::new(VecDeque::new()) };
}

/// Reads every `[[device]]`'s `kind` first, so that [`DeviceSpec`] can deserialize the right
/// kind's keys directly from the TOML deserializer (an internally tagged serde enum would buffer
/// the table and lose the line numbers of its elements). Call before deserializing a study text;
/// the queue is consumed as the devices are read.
pub(crate) fn read_kinds(text: &str) {
    #[derive(Deserialize)]
    struct Kind {
        kind: Option<String>,
    }
    #[derive(Deserialize)]
    struct Kinds {
        #[serde(default)]
        device: Vec<Kind>,
    }
    let kinds: VecDeque<String> = toml::from_str::<Kinds>(text).map(|k| k.device.into_iter().map(|d| d.kind.unwrap_or_default()).collect()).unwrap_or_default();
    KINDS.with(|k| *k.borrow_mut() = kinds);
}

impl<'de> Deserialize<'de> for DeviceSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match KINDS.with(|k| k.borrow_mut().pop_front()) {
            Some(kind) if kind.is_empty() => Err(serde::de::Error::custom(format!("a [[device]] needs `kind` (one of {})", DEVICE_KINDS.join(", ")))),
            Some(kind) => DeviceSpec::deserialize_kind(&kind, d),
            None => Err(serde::de::Error::custom("device tables are read through sinew_design::study::Study (which reads their kinds first)")),
        }
    }
}

impl Device {
    /// Name.
    pub fn name(&self) -> &str {
        self.kind().name()
    }

    /// The device's compiled path, if it has one.
    pub fn path(&self) -> Option<&CompiledPath> {
        self.kind().path()
    }

    /// Number of interface slots.
    pub fn interface_count(&self) -> usize {
        self.kind().interface_count()
    }

    /// Scratch sized for this device.
    pub fn scratch(&self, nu: usize) -> DeviceScratch {
        DeviceScratch { path: self.path().map(|p| PathData::new(p, nu)), path_precomputed: false }
    }

    /// Number of SO controls the device adds (0 or 1).
    pub fn controls(&self) -> usize {
        self.kind().controls()
    }

    /// See [`DeviceBehaviour::evaluate`].
    pub fn evaluate(&self, ctx: &FrameContext, scratch: &mut DeviceScratch, gen: &mut [f64], column: &mut [f64]) -> DeviceFrame {
        self.kind().evaluate(ctx, scratch, gen, column)
    }

    /// See [`DeviceBehaviour::point_forces`].
    pub fn point_forces(&self, ctx: &FrameContext, scratch: &DeviceScratch, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]) {
        self.kind().point_forces(ctx, scratch, value, apply, mobility)
    }

    /// See [`DeviceBehaviour::interface_forces`].
    pub fn interface_forces(&self, ctx: &FrameContext, scratch: &DeviceScratch, value: f64, out: &mut [Vec3]) {
        self.kind().interface_forces(ctx, scratch, value, out)
    }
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
