//! An exoskeleton joint whose torque reaches the limb through contact cuffs (seed 004, UB-AXO):
//! N nodes per cuff on an arc of given radius and width, each carrying a unilateral normal force
//! and friction inside a linearized friction cone. The node forces are unknowns recruited with
//! the muscles (`crate::contact`), not known forces.
//!
//! Exoskeleton (massless; the controller's own gravity term `tau_exo = g(theta)` cancels the
//! exoskeleton's weight, so the joint torque the limb sees is the profile's, e.g.
//! `K (tau_g + tau_load)` as in seed 004 eq. 7):
//! - its joint axis is the human coordinate's axis shifted by `misalignment_m` (proximal body frame);
//! - the proximal exo segment follows the proximal body: a hard `harness` on it (transmits any
//!   wrench), or a soft proximal contact `cuff` (the exoskeleton then floats on the limb);
//! - the distal exo segment turns about the exo axis to the angle that brings its cuff nearest the
//!   limb's cuff centre; its nodes' normals are the exo cuff's inward radial directions there.
//!
//! Equilibrium of the exoskeleton enters the recruitment as equality rows: the distal segment's
//! moment about the exo axis equals the controller torque; with a soft proximal cuff also the
//! whole exoskeleton's six wrench components vanish.
//!
//! Compliant cuffs (`stiffness_n_per_m` on every cuff): the nodes are springs between the exo
//! cuff and the limb instead of recruited unknowns; [`ContactCuff::settle`] places the
//! exoskeleton at the equilibrium of its springs under the joint torque (so a misalignment
//! preloads the cuffs) and the spring forces are known loads on the limb.
//!
//! Friction cone: the node force is `f = sum_k w_k (n + mu t_k)`, `w_k >= 0`, over `facets` edge
//! rays (`t_k` evenly spaced unit tangents). The polygon is inscribed in the true cone: it never
//! lets friction exceed `mu N`, and in the worst direction it allows only `cos(pi/K) mu N`
//! (friction underestimated by at most `1 - cos(pi/K)`, 7.6 % for K = 8, 1.9 % for K = 16).

use super::joint_assist::{compile_profile, JointAssist, Profile, ProfileKind};
use super::{Device, DeviceBehaviour, DeviceFrame, DeviceScratch, DeviceSpec, DeviceSpecKind, DeviceTemplate, DeviceTemplateKind, FrameContext};
use super::{InterfaceSlot, Param};
use crate::check::DeviceCx;
use crate::spec::{PointSpec, Value, Vec3Spec};
use serde::Deserialize;
use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{Model, MotionType};
use toml::Spanned;

/// Default number of nodes per cuff (seed 004).
pub const DEFAULT_NODES: usize = 12;
/// Default number of friction-cone facets.
pub const DEFAULT_FACETS: usize = 8;

/// How the proximal exoskeleton segment is attached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Attachment {
    /// Hard: rigidly strapped to the proximal body at `harness` (any wrench).
    Harness,
    /// Soft: the first `cuff` is a contact cuff on the proximal body; the exoskeleton floats.
    Cuff,
    /// Chained: the proximal exo segment is the distal segment of the harness-attached contact
    /// cuff `carried_by` (one shared exoskeleton link, e.g. the upper arm between a shoulder and
    /// an elbow joint); one (distal) cuff.
    Exoskeleton,
}

/// One `[[device.cuff]]` as read.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CuffSpec {
    /// Limb body.
    pub body: Spanned<String>,
    /// Cuff centre on the limb axis, body frame, m.
    pub center_m: Vec3Spec,
    /// Limb long axis, body frame (default `[0, 1, 0]`).
    pub axis: Option<[f64; 3]>,
    /// Direction (body frame) of the arc's middle (default: body x, or z if x is the axis).
    pub arc_center: Option<[f64; 3]>,
    /// Arc span, degrees (default 360: nodes evenly around the limb).
    pub arc_deg: Option<f64>,
    /// Limb radius at the cuff, m (half the cuff diameter).
    pub radius_m: Value,
    /// Cuff width along the limb, m (pressure area; node rings at +-width/2 when `rings = 2`).
    pub width_m: Value,
    /// Nodes (default 12, at least 3).
    pub nodes: Option<Spanned<i64>>,
    /// Rings of nodes across the width: 1 (centre plane) or 2 (both edges, alternating).
    pub rings: Option<Spanned<i64>>,
    /// Friction coefficient (>= 0; 0 for frictionless nodes).
    pub mu: Option<Spanned<f64>>,
    /// Edge rays of the linearized cone (>= 8).
    pub facets: Option<Spanned<i64>>,
    /// Optimal force N_C of each node in the polynomial criterion `(f/N_C)^p`, N (> 0).
    pub optimal_force_n: Option<Spanned<f64>>,
    /// Pressure pain threshold, kPa (for the fraction of the motion above it).
    pub ppt_kpa: Option<Spanned<f64>>,
    /// Compliant cuff: normal stiffness of each node, N/m (compression only). Given on every
    /// cuff of a device or on none (rigid, recruited nodes).
    pub stiffness_n_per_m: Option<Spanned<f64>>,
    /// Compliant cuff: shear stiffness of each node's strapped liner, N/m (default 0).
    pub shear_stiffness_n_per_m: Option<Spanned<f64>>,
}

/// `[[device]] kind = "contact_cuff"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactCuffSpec {
    /// Name.
    pub name: String,
    /// `"contact_cuff"`.
    pub kind: serde::de::IgnoredAny,
    /// The human coordinate the exo joint assists (rotational).
    pub coordinate: Spanned<String>,
    /// Controller profile (as `joint_assist`).
    pub profile: Spanned<ProfileKind>,
    /// Table for `angle`/`time` profiles.
    pub table: Option<Vec<[f64; 2]>>,
    /// Gain (gravity-compensation K, ID fraction, or table factor).
    pub gain: Option<Value>,
    /// Exo joint axis offset from the human's, proximal body frame, m (default 0).
    pub misalignment_m: Option<Vec3Spec>,
    /// `harness` (default) or `cuff`.
    pub attachment: Option<Spanned<Attachment>>,
    /// The hard attachment point on the proximal body (`attachment = "harness"`).
    pub harness: Option<Spanned<PointSpec>>,
    /// The contact-cuff device whose distal segment carries this one (`attachment = "exoskeleton"`).
    pub carried_by: Option<Spanned<String>>,
    /// Contact cuffs: `[distal]` with a harness or `carried_by`, `[proximal, distal]` with `attachment = "cuff"`.
    #[serde(default)]
    pub cuff: Vec<Spanned<CuffSpec>>,
}

/// A compiled cuff.
#[derive(Clone, Debug)]
pub struct CuffTemplate {
    body: sinew_model::BodyId,
    body_name: String,
    center_m: [Param; 3],
    axis: Vec3,
    arc_center: Vec3,
    arc_rad: f64,
    radius_m: Param,
    width_m: Param,
    nodes: usize,
    rings: usize,
    mu: f64,
    facets: usize,
    optimal_force_n: f64,
    ppt_kpa: Option<f64>,
    stiffness: Option<Stiffness>,
}

/// A compiled contact-cuff exoskeleton joint.
#[derive(Clone, Debug)]
pub struct ContactCuffTemplate {
    name: String,
    coord: usize,
    profile: ProfileKind,
    table: Vec<[f64; 2]>,
    gain: Param,
    misalignment_m: [Param; 3],
    /// Proximal body whose frame holds the misalignment.
    proximal_body: sinew_model::BodyId,
    harness: Option<(sinew_model::BodyId, [Param; 3])>,
    carried_by: Option<String>,
    cuffs: Vec<CuffTemplate>,
}

impl ContactCuffTemplate {
    /// The carrying device's name (`attachment = "exoskeleton"`).
    pub fn carried_by(&self) -> Option<&str> {
        self.carried_by.as_deref()
    }

    /// True with a hard harness (rigid cuffs: a chained joint's carrier must be one).
    pub fn has_harness(&self) -> bool {
        self.harness.is_some() && self.cuffs.iter().all(|c| c.stiffness.is_none())
    }

    /// The device's name.
    pub fn kind_name(&self) -> &str {
        &self.name
    }
}

fn positive_int(cx: &mut DeviceCx, v: &Option<Spanned<i64>>, at: &Spanned<CuffSpec>, n: &str, what: &str, default: usize, min: i64, max: i64) -> Option<usize> {
    match v {
        None => Some(default),
        Some(s) if (min..=max).contains(s.get_ref()) => Some(*s.get_ref() as usize),
        Some(s) => {
            cx.problem(s, n, format!("`{what}` must be an integer in {min}..={max}, got {}", s.get_ref()));
            let _ = at;
            None
        }
    }
}

fn unit(v: [f64; 3]) -> Option<Vec3> {
    let v = Vec3::new(v[0], v[1], v[2]);
    let n = v.norm();
    (n.is_finite() && n > 1e-12).then(|| v / n)
}

impl CuffSpec {
    fn compile(c: &Spanned<CuffSpec>, cx: &mut DeviceCx, n: &str) -> Option<CuffTemplate> {
        let s = c.get_ref();
        let body = cx.body(&s.body, n);
        let center = cx.vec3(c, n, "cuff center_m", &s.center_m);
        let radius = cx.param(c, n, "cuff radius_m", &s.radius_m, Some(0.0));
        let width = cx.param(c, n, "cuff width_m", &s.width_m, Some(0.0));
        let nodes = positive_int(cx, &s.nodes, c, n, "nodes", DEFAULT_NODES, 3, 1000);
        let rings = positive_int(cx, &s.rings, c, n, "rings", 1, 1, 2);
        let facets = positive_int(cx, &s.facets, c, n, "facets", DEFAULT_FACETS, 8, 64);
        let mut ok = true;
        let mu = match &s.mu {
            None => 0.0,
            Some(m) if m.get_ref().is_finite() && *m.get_ref() >= 0.0 => *m.get_ref(),
            Some(m) => {
                cx.problem(m, n, format!("cuff friction coefficient `mu` must be a finite number >= 0, got {}", m.get_ref()));
                ok = false;
                0.0
            }
        };
        let nc = match &s.optimal_force_n {
            None => 1000.0,
            Some(f) if f.get_ref().is_finite() && *f.get_ref() > 0.0 => *f.get_ref(),
            Some(f) => {
                cx.problem(f, n, format!("cuff `optimal_force_n` must be a finite number > 0, got {}", f.get_ref()));
                ok = false;
                1.0
            }
        };
        let ppt = match &s.ppt_kpa {
            None => None,
            Some(p) if p.get_ref().is_finite() && *p.get_ref() > 0.0 => Some(*p.get_ref()),
            Some(p) => {
                cx.problem(p, n, format!("cuff `ppt_kpa` must be a finite number > 0, got {}", p.get_ref()));
                ok = false;
                None
            }
        };
        let mut stiff = |v: &Option<Spanned<f64>>, what: &str, min_ok: f64| match v {
            None => None,
            Some(k) if k.get_ref().is_finite() && *k.get_ref() >= min_ok && (min_ok > 0.0 || *k.get_ref() >= 0.0) => Some(*k.get_ref()),
            Some(k) => {
                cx.problem(k, n, format!("cuff `{what}` must be a finite number {} 0, got {}", if min_ok > 0.0 { ">" } else { ">=" }, k.get_ref()));
                ok = false;
                None
            }
        };
        let kn = stiff(&s.stiffness_n_per_m, "stiffness_n_per_m", f64::MIN_POSITIVE);
        let kt = stiff(&s.shear_stiffness_n_per_m, "shear_stiffness_n_per_m", 0.0);
        if let (None, Some(k)) = (&s.stiffness_n_per_m, &s.shear_stiffness_n_per_m) {
            cx.problem(k, n, "cuff `shear_stiffness_n_per_m` needs `stiffness_n_per_m` (a compliant cuff)");
            ok = false;
        }
        let stiffness = kn.map(|normal| Stiffness { normal_n_per_m: normal, shear_n_per_m: kt.unwrap_or(0.0) });
        let axis = unit(s.axis.unwrap_or([0.0, 1.0, 0.0]));
        if axis.is_none() {
            cx.problem(c, n, "cuff `axis` must be a finite non-zero vector");
            ok = false;
        }
        let ax = axis.unwrap_or(Vec3::y());
        let pick = s.arc_center.and_then(unit).unwrap_or(if ax.x.abs() < 0.9 { Vec3::x() } else { Vec3::z() });
        let perp = pick - ax * pick.dot(&ax);
        if perp.norm() < 1e-9 {
            cx.problem(c, n, "cuff `arc_center` must not be parallel to `axis`");
            ok = false;
        }
        let arc = s.arc_deg.unwrap_or(360.0);
        if !(arc.is_finite() && arc > 0.0 && arc <= 360.0) {
            cx.problem(c, n, format!("cuff `arc_deg` must be in (0, 360], got {arc}"));
            ok = false;
        }
        if !ok {
            return None;
        }
        Some(CuffTemplate {
            body: body?,
            body_name: s.body.get_ref().clone(),
            center_m: center?,
            axis: ax,
            arc_center: perp.normalize(),
            arc_rad: arc.to_radians(),
            radius_m: radius?,
            width_m: width?,
            nodes: nodes?,
            rings: rings?,
            mu,
            facets: facets?,
            optimal_force_n: nc,
            ppt_kpa: ppt,
            stiffness,
        })
    }
}

impl DeviceSpecKind for ContactCuffSpec {
    fn name(&self) -> &str {
        &self.name
    }

    fn compile(&self, cx: &mut DeviceCx, at: &Spanned<DeviceSpec>) -> Option<DeviceTemplate> {
        let n = &self.name;
        let coord = cx.model.coord_id(self.coordinate.get_ref()).map(|c| c.idx());
        match coord {
            None => cx.problem(&self.coordinate, n, format!("the model has no coordinate '{}'", self.coordinate.get_ref())),
            Some(c) if cx.model.coordinates[c].motion_type != MotionType::Rotational => {
                cx.problem(&self.coordinate, n, "contact cuffs need a rotational coordinate")
            }
            _ => {}
        }
        let attachment = self.attachment.as_ref().map(|a| *a.get_ref()).unwrap_or(Attachment::Harness);
        let cuffs: Vec<Option<CuffTemplate>> = self.cuff.iter().map(|c| CuffSpec::compile(c, cx, n)).collect();
        let mut ok = cuffs.iter().all(|c| c.is_some());
        let compliant = self.cuff.iter().filter(|c| c.get_ref().stiffness_n_per_m.is_some()).count();
        if compliant != 0 && compliant != self.cuff.len() {
            cx.problem(at, n, "give `stiffness_n_per_m` on every [[device.cuff]] of the device (compliant) or on none (rigid)");
            ok = false;
        }
        let want = if attachment == Attachment::Cuff { 2 } else { 1 };
        if self.cuff.len() != want {
            cx.problem(
                at,
                n,
                format!(
                    "attachment = \"{}\" needs {want} [[device.cuff]] ({}), got {}",
                    match attachment {
                        Attachment::Harness => "harness",
                        Attachment::Cuff => "cuff",
                        Attachment::Exoskeleton => "exoskeleton",
                    },
                    if want == 1 { "the distal cuff" } else { "proximal, then distal" },
                    self.cuff.len()
                ),
            );
            ok = false;
        }
        let carried_by = match (attachment, &self.carried_by) {
            (Attachment::Exoskeleton, Some(c)) => Some(c.get_ref().clone()),
            (Attachment::Exoskeleton, None) => {
                cx.problem(at, n, "attachment = \"exoskeleton\" needs `carried_by = \"<contact cuff device>\"` (whose distal segment carries this joint)");
                ok = false;
                None
            }
            (_, Some(c)) => {
                cx.problem(c, n, "`carried_by` is only for attachment = \"exoskeleton\"");
                ok = false;
                None
            }
            (_, None) => None,
        };
        let harness = match (attachment, &self.harness) {
            (Attachment::Harness, Some(h)) => {
                let b = cx.body(&h.get_ref().body, n);
                let p = cx.vec3(h, n, "harness location_m", &h.get_ref().location_m);
                ok &= b.is_some() && p.is_some();
                b.zip(p)
            }
            (Attachment::Harness, None) => {
                cx.problem(at, n, "attachment = \"harness\" needs `harness = { body = ..., location_m = [...] }` (the hard attachment on the proximal body)");
                ok = false;
                None
            }
            (_, Some(h)) => {
                cx.problem(h, n, "`harness` is only for attachment = \"harness\"");
                ok = false;
                None
            }
            (_, None) => None,
        };
        let zero = [Value::Number(0.0), Value::Number(0.0), Value::Number(0.0)];
        let mis = cx.vec3(at, n, "misalignment_m", self.misalignment_m.as_ref().unwrap_or(&zero));
        let profile = *self.profile.get_ref();
        let (table, gain) = compile_profile(cx, at, n, &self.profile, &self.table, &self.gain);
        if !ok {
            return None;
        }
        let cuffs: Vec<CuffTemplate> = cuffs.into_iter().map(|c| c.expect("checked")).collect();
        let proximal_body = match (&harness, attachment) {
            (Some((b, _)), _) => *b,
            // Chained: the joint's parent body (the carrier's distal cuff's limb) holds the misalignment.
            (None, Attachment::Exoskeleton) => cx.model.joints[cx.model.coordinates[coord?].joint.idx()].parent,
            _ => cuffs[0].body,
        };
        Some(DeviceTemplate::ContactCuff(ContactCuffTemplate {
            name: n.clone(),
            coord: coord?,
            profile,
            table,
            gain: gain?,
            misalignment_m: mis?,
            proximal_body,
            harness,
            carried_by,
            cuffs,
        }))
    }
}

impl DeviceTemplateKind for ContactCuffTemplate {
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
        let assist = JointAssist { name: self.name.clone(), coord: self.coord, rotational: true, profile, cuffs: None };
        let cuffs = self
            .cuffs
            .iter()
            .map(|c| {
                let (r, w) = (c.radius_m.at(x), c.width_m.at(x));
                let mut nodes = Vec::with_capacity(c.nodes);
                let v = c.axis.cross(&c.arc_center);
                for i in 0..c.nodes {
                    let alpha = if c.arc_rad >= std::f64::consts::TAU - 1e-12 {
                        std::f64::consts::TAU * i as f64 / c.nodes as f64
                    } else {
                        -0.5 * c.arc_rad + c.arc_rad * i as f64 / (c.nodes - 1) as f64
                    };
                    let radial = c.arc_center * alpha.cos() + v * alpha.sin();
                    let along = if c.rings == 2 { (if i % 2 == 0 { -0.5 } else { 0.5 }) * w } else { 0.0 };
                    nodes.push(NodeGeometry { radial, along_m: along });
                }
                let arc_len = c.arc_rad * r;
                Cuff {
                    node: tree.node_of(c.body),
                    body_name: c.body_name.clone(),
                    center_m: Param::vec3(&c.center_m, x),
                    axis: c.axis,
                    radius_m: r,
                    width_m: w,
                    nodes,
                    mu: c.mu,
                    facets: if c.mu > 0.0 { c.facets } else { 1 },
                    optimal_force_n: c.optimal_force_n,
                    node_area_m2: arc_len * w / c.nodes as f64,
                    ppt_kpa: c.ppt_kpa,
                    stiffness: c.stiffness,
                }
            })
            .collect();
        Device::ContactCuff(ContactCuff {
            name: self.name.clone(),
            assist,
            misalignment_m: Param::vec3(&self.misalignment_m, x),
            proximal: tree.node_of(self.proximal_body),
            harness: self.harness.as_ref().map(|(b, p)| (tree.node_of(*b), Param::vec3(p, x))),
            carried_by: self.carried_by.clone(),
            cuffs,
        })
    }

    fn interface_slots(&self) -> Vec<InterfaceSlot> {
        let mut s = Vec::new();
        for c in &self.cuffs {
            // Node area (arc length x width / nodes) when the geometry is fixed by the file.
            let area = match (c.radius_m, c.width_m) {
                (Param::Const(r), Param::Const(w)) => Some(c.arc_rad * r * w / c.nodes as f64),
                _ => None,
            };
            for i in 0..c.nodes {
                s.push((format!("{}_n{}", c.body_name, i + 1), area));
            }
        }
        s
    }
}

/// A node of a cuff in its limb body's frame: unit radial direction and offset along the axis.
#[derive(Clone, Copy, Debug)]
pub struct NodeGeometry {
    /// Outward radial unit vector, body frame.
    pub radial: Vec3,
    /// Offset along the limb axis from the cuff centre, m.
    pub along_m: f64,
}

/// A bound contact cuff.
#[derive(Clone, Debug)]
pub struct Cuff {
    /// Limb node.
    pub node: NodeId,
    /// Limb body name.
    pub body_name: String,
    /// Cuff centre, body frame, m.
    pub center_m: Vec3,
    /// Limb axis, body frame (unit).
    pub axis: Vec3,
    /// Limb radius, m.
    pub radius_m: f64,
    /// Cuff width, m.
    pub width_m: f64,
    /// Nodes.
    pub nodes: Vec<NodeGeometry>,
    /// Friction coefficient.
    pub mu: f64,
    /// Edge rays per node (1 when frictionless).
    pub facets: usize,
    /// Optimal force N_C per node, N.
    pub optimal_force_n: f64,
    /// Equivalent contact area of one node (arc length x width / nodes), m^2.
    pub node_area_m2: f64,
    /// Pressure pain threshold, kPa.
    pub ppt_kpa: Option<f64>,
    /// Node springs of a compliant cuff (`None`: rigid, recruited nodes).
    pub stiffness: Option<Stiffness>,
}

/// Node springs of a compliant cuff: the force on the limb is `k_n max(d.n, 0) n + k_t (d - (d.n) n)`
/// with `d` = exo base node minus limb point (ground), `n` the exo cuff's inward normal: the
/// cuff pushes only (compression), its strapped liner shears both ways, with no slip limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stiffness {
    /// Normal stiffness per node, N/m.
    pub normal_n_per_m: f64,
    /// Shear stiffness per node, N/m.
    pub shear_n_per_m: f64,
}

/// An exoskeleton joint delivering its torque through contact cuffs.
#[derive(Clone, Debug)]
pub struct ContactCuff {
    /// Name.
    pub name: String,
    /// The controller (profile on the human coordinate; no cuffs of its own).
    pub assist: JointAssist,
    /// Exo axis offset from the human's, proximal body frame, m.
    pub misalignment_m: Vec3,
    /// Proximal limb node (frame of the misalignment).
    pub proximal: NodeId,
    /// Hard attachment (node, point in its frame, m), or `None` for a floating or carried exoskeleton.
    pub harness: Option<(NodeId, Vec3)>,
    /// The contact cuff whose distal segment carries this joint (`attachment = "exoskeleton"`).
    pub carried_by: Option<String>,
    /// Cuffs: `[distal]` or `[proximal, distal]`.
    pub cuffs: Vec<Cuff>,
}

/// Ground-frame geometry of one node at a frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct NodeFrame {
    /// Contact point on the limb (target node), m.
    pub point: Vec3,
    /// Exo base node, m.
    pub base: Vec3,
    /// Inward normal of the exo cuff (force on the limb is along +normal), unit.
    pub normal: Vec3,
    /// Limb-axis tangent of the exo cuff, unit.
    pub t1: Vec3,
    /// Circumferential tangent of the exo cuff, unit.
    pub t2: Vec3,
    /// Compliant cuffs: the node spring's force on the limb at the settled placement (ground, N).
    pub spring_force: Vec3,
}

/// Ground-frame exoskeleton geometry at a frame.
#[derive(Clone, Debug, Default)]
pub struct ExoFrame {
    /// Exo joint axis, unit.
    pub axis: Vec3,
    /// A point of the exo joint axis, m.
    pub origin: Vec3,
    /// A point of the human joint axis, m.
    pub human_origin: Vec3,
    /// Per cuff, per node.
    pub nodes: Vec<Vec<NodeFrame>>,
    /// Rotation (rad) of the distal exo segment relative to the limb about the axis.
    pub distal_rotation_rad: f64,
}

fn rotate(v: &Vec3, axis: &Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

impl ContactCuff {
    /// True for compliant cuffs (node springs; no recruited columns or rows).
    pub fn compliant(&self) -> bool {
        self.cuffs.iter().any(|c| c.stiffness.is_some())
    }

    /// Number of unknown columns (edge-ray weights) the device adds (0 when compliant).
    pub fn columns(&self) -> usize {
        if self.compliant() {
            return 0;
        }
        self.cuffs.iter().map(|c| c.nodes.len() * c.facets).sum()
    }

    /// Number of exoskeleton equilibrium rows (1 with a harness, 7 floating; 0 when compliant).
    pub fn rows(&self) -> usize {
        if self.compliant() {
            0
        } else if self.harness.is_some() || self.carried_by.is_some() {
            1
        } else {
            7
        }
    }

    /// Index of the distal cuff.
    pub fn distal(&self) -> usize {
        self.cuffs.len() - 1
    }

    /// An [`ExoFrame`] sized for this device.
    pub fn exo_frame(&self) -> ExoFrame {
        ExoFrame { nodes: self.cuffs.iter().map(|c| vec![NodeFrame::default(); c.nodes.len()]).collect(), ..Default::default() }
    }

    /// The exoskeleton's placement at this frame (follows the body), into `out`. `None` if the
    /// coordinate's mobility is not a rotation at this pose.
    pub fn place(&self, kin: &KinematicsData, out: &mut ExoFrame) -> Option<()> {
        self.place_on(kin, out, None)
    }

    /// [`Self::place`] for a joint carried by another exoskeleton segment: `link` = the carrier's
    /// exo axis point, axis and distal turn (rad); this joint's axis turns with that segment.
    pub fn place_on(&self, kin: &KinematicsData, out: &mut ExoFrame, link: Option<(Vec3, Vec3, f64)>) -> Option<()> {
        let coord = self.assist.coord;
        let (w, v0) = (kin.twist_w[coord], kin.twist_v0[coord]);
        let wn = w.norm();
        if wn < 1e-12 {
            return None;
        }
        let mut axis = w / wn;
        let o_h = w.cross(&v0) / (wn * wn);
        let rp = kin.node_pose[self.proximal.idx()].rotation;
        let mut o_e = o_h + rp * self.misalignment_m;
        if let Some((lo, la, angle)) = link {
            o_e = lo + rotate(&(o_e - lo), &la, angle);
            axis = rotate(&axis, &la, angle);
        }
        out.axis = axis;
        out.origin = o_e;
        out.human_origin = o_h;
        let nd = self.distal();
        for (ci, c) in self.cuffs.iter().enumerate() {
            let pose = &kin.node_pose[c.node.idx()];
            let r = pose.rotation;
            let center = pose.apply(&c.center_m);
            let e = r * c.axis;
            // Distal exo segment: turned about the exo axis towards the limb's cuff centre.
            let (angle, shift) = if ci == nd {
                let perp = |p: Vec3| p - axis * p.dot(&axis);
                let (rh, re) = (perp(center - o_h), perp(center - o_e));
                let beta = axis.dot(&rh.cross(&re)).atan2(rh.dot(&re));
                let ce = o_e + axis * (center - o_e).dot(&axis) + re.normalize() * rh.norm();
                (beta, ce - center)
            } else {
                (0.0, Vec3::zeros())
            };
            if ci == nd {
                out.distal_rotation_rad = angle;
            }
            let ee = rotate(&e, &axis, angle);
            for (k, g) in c.nodes.iter().enumerate() {
                let radial = r * g.radial;
                let point = center + radial * c.radius_m + e * g.along_m;
                let re = rotate(&radial, &axis, angle);
                let base = center + shift + re * c.radius_m + ee * g.along_m;
                out.nodes[ci][k] = NodeFrame { point, base, normal: -re, t1: ee, t2: ee.cross(&re), spring_force: Vec3::zeros() };
            }
        }
        Some(())
    }

    /// Edge ray `k` (of `facets`) of node `nf` of cuff `c`: `n + mu t_k`, ground, per unit weight.
    pub fn ray(c: &Cuff, nf: &NodeFrame, k: usize) -> Vec3 {
        if c.facets <= 1 || c.mu == 0.0 {
            return nf.normal;
        }
        let th = std::f64::consts::TAU * k as f64 / c.facets as f64;
        nf.normal + (nf.t1 * th.cos() + nf.t2 * th.sin()) * c.mu
    }
}

/// Length that scales the settle iteration's rotations and moments, m.
const SETTLE_LENGTH_M: f64 = 0.1;
/// Relative residual at which the settled exoskeleton counts as in equilibrium.
const SETTLE_TOLERANCE: f64 = 1e-12;
/// Absolute floor of the settle residual, N (rounding of an unloaded, aligned placement).
const SETTLE_FLOOR_N: f64 = 1e-10;

/// `[v]_x`, the cross-product matrix.
fn skew(v: &Vec3) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The settle iteration's pose of the exoskeleton relative to its nominal placement: a rotation
/// `r` and translation `t` of the whole exoskeleton about the exo axis point, and the distal
/// segment's extra turn `alpha` about the exo axis.
#[derive(Clone, Copy)]
struct ExoPose {
    r: nalgebra::Matrix3<f64>,
    t: Vec3,
    alpha: f64,
}

impl ContactCuff {
    /// Node `k` of cuff `ci` at `pose`: base, normal, limb-axis and circumferential tangents.
    fn moved(&self, ex: &ExoFrame, pose: &ExoPose, ci: usize, k: usize) -> (Vec3, Vec3, Vec3, Vec3) {
        let nf = &ex.nodes[ci][k];
        let o = ex.origin;
        let turn = |v: &Vec3| if ci == self.distal() { rotate(v, &ex.axis, pose.alpha) } else { *v };
        let base = o + pose.t + pose.r * turn(&(nf.base - o));
        (base, pose.r * turn(&nf.normal), pose.r * turn(&nf.t1), pose.r * turn(&nf.t2))
    }

    /// Residual (scaled: forces N, moments / L) of the exoskeleton's equilibrium at `pose` and,
    /// with `jac`, its Gauss-Newton Jacobian (node springs' stiffness, geometric terms left out)
    /// over `[rotation L, translation, alpha L]`. Floating: the limb forces' total force and
    /// moment about the exo axis point, then the distal forces' moment about the exo axis minus
    /// `tau`; with a harness only the last row (and `alpha`).
    fn settle_residual(&self, ex: &ExoFrame, pose: &ExoPose, tau: f64, mut jac: Option<&mut nalgebra::SMatrix<f64, 7, 7>>) -> (nalgebra::SVector<f64, 7>, f64) {
        let l = SETTLE_LENGTH_M;
        let floating = self.harness.is_none();
        let o = ex.origin + pose.t;
        let axis = pose.r * ex.axis;
        let mut res = nalgebra::SVector::<f64, 7>::zeros();
        let mut scale = tau.abs() / l;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        for (ci, c) in self.cuffs.iter().enumerate() {
            let Some(k) = c.stiffness else { continue };
            for i in 0..c.nodes.len() {
                let (b, n, _, _) = self.moved(ex, pose, ci, i);
                let p = ex.nodes[ci][i].point;
                let d = b - p;
                let dn = d.dot(&n);
                let f = n * (k.normal_n_per_m * dn.max(0.0)) + (d - n * dn) * k.shear_n_per_m;
                scale += f.norm();
                let lever = p - o;
                let m = lever.cross(&f);
                let distal = ci == self.distal();
                if floating {
                    for a in 0..3 {
                        res[a] += f[a];
                        res[3 + a] += m[a] / l;
                    }
                }
                if distal {
                    res[6] += axis.dot(&m) / l;
                }
                if let Some(j) = jac.as_deref_mut() {
                    let nn = n * n.transpose();
                    let on = if dn >= 0.0 { k.normal_n_per_m } else { 0.0 };
                    let sm = nn * on + (nalgebra::Matrix3::identity() - nn) * k.shear_n_per_m;
                    let r = b - o;
                    // d(base)/d[phi L, t, alpha L] (3 x 7).
                    let mut bm = nalgebra::SMatrix::<f64, 3, 7>::zeros();
                    if floating {
                        bm.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&r) / l));
                        bm.fixed_view_mut::<3, 3>(0, 3).copy_from(&nalgebra::Matrix3::identity());
                    }
                    if distal {
                        bm.set_column(6, &(axis.cross(&r) / l));
                    }
                    let df = sm * bm;
                    let dm = skew(&lever) * df;
                    if floating {
                        for a in 0..3 {
                            for q in 0..7 {
                                j[(a, q)] += df[(a, q)];
                                j[(3 + a, q)] += dm[(a, q)] / l;
                            }
                        }
                    }
                    if distal {
                        let row = axis.transpose() * dm;
                        for q in 0..7 {
                            j[(6, q)] += row[q] / l;
                        }
                    }
                }
            }
        }
        res[6] -= tau / l;
        (res, scale)
    }

    /// Compliant cuffs: moves the exoskeleton in `ex` from its nominal placement (from
    /// [`Self::place`]) to the equilibrium of its node springs under the joint torque `tau_nm`:
    /// floating, the whole exoskeleton (6 degrees of freedom) and its distal segment's turn about
    /// the exo axis (1); with a harness only the turn. Damped Gauss-Newton on the equilibrium
    /// residual from the nominal placement (zero-stiffness directions, such as a frictionless
    /// cuff sliding along the limb, are held by a 1e-12 relative damping). Writes the settled
    /// exo axis, nodes and `spring_force`s. False if the residual does not reach 1e-12 of the
    /// forces (+ 1e-10 N) in 200 iterations.
    pub fn settle(&self, ex: &mut ExoFrame, tau_nm: f64) -> bool {
        let mut pose = ExoPose { r: nalgebra::Matrix3::identity(), t: Vec3::zeros(), alpha: 0.0 };
        let mut jac = nalgebra::SMatrix::<f64, 7, 7>::zeros();
        let (mut res, mut scale) = self.settle_residual(ex, &pose, tau_nm, Some(&mut jac));
        let mut ok = false;
        for _ in 0..200 {
            let norm = res.norm();
            if norm <= SETTLE_TOLERANCE * scale + SETTLE_FLOOR_N {
                ok = true;
                break;
            }
            let mut h = jac.transpose() * jac;
            let mu = 1e-12 * h.trace().max(1e-300);
            for q in 0..7 {
                h[(q, q)] += mu;
            }
            let Some(ch) = h.cholesky() else { break };
            let step = -ch.solve(&(jac.transpose() * res));
            let mut s = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                let rot = nalgebra::Rotation3::new(Vec3::new(step[0], step[1], step[2]) * (s / SETTLE_LENGTH_M));
                let trial = ExoPose {
                    r: rot.matrix() * pose.r,
                    t: pose.t + Vec3::new(step[3], step[4], step[5]) * s,
                    alpha: pose.alpha + step[6] * s / SETTLE_LENGTH_M,
                };
                let (r2, sc2) = self.settle_residual(ex, &trial, tau_nm, None);
                if r2.norm() < norm * (1.0 - 1e-4 * s) {
                    pose = trial;
                    res = r2;
                    scale = sc2;
                    accepted = true;
                    break;
                }
                s *= 0.5;
            }
            if !accepted {
                ok = res.norm() <= 1e3 * SETTLE_TOLERANCE * scale + SETTLE_FLOOR_N;
                break;
            }
            let _ = self.settle_residual(ex, &pose, tau_nm, Some(&mut jac));
        }
        // The settled placement and spring forces.
        let o = ex.origin + pose.t;
        let axis = pose.r * ex.axis;
        for (ci, c) in self.cuffs.iter().enumerate() {
            let k = c.stiffness.unwrap_or(Stiffness { normal_n_per_m: 0.0, shear_n_per_m: 0.0 });
            for i in 0..c.nodes.len() {
                let (b, n, t1, t2) = self.moved(ex, &pose, ci, i);
                let d = b - ex.nodes[ci][i].point;
                let dn = d.dot(&n);
                let nf = &mut ex.nodes[ci][i];
                nf.spring_force = n * (k.normal_n_per_m * dn.max(0.0)) + (d - n * dn) * k.shear_n_per_m;
                nf.base = b;
                nf.normal = n;
                nf.t1 = t1;
                nf.t2 = t2;
            }
        }
        ex.origin = o;
        ex.axis = axis;
        ex.distal_rotation_rad += pose.alpha;
        ok
    }
}

impl DeviceBehaviour for ContactCuff {
    fn name(&self) -> &str {
        &self.name
    }

    fn interface_count(&self) -> usize {
        self.cuffs.iter().map(|c| c.nodes.len()).sum()
    }

    /// Applies no known force: its node forces are recruited unknowns (`crate::contact`).
    fn evaluate(&self, ctx: &FrameContext, _scratch: &mut DeviceScratch, _gen: &mut [f64], _column: &mut [f64]) -> DeviceFrame {
        let m = self.assist.moment(ctx);
        let speed = ctx.u[self.assist.coord];
        DeviceFrame { force: m, length: ctx.q[self.assist.coord], speed, power_w: -m * speed }
    }

    /// Node forces are applied by `crate::contact` from the recruited weights.
    fn point_forces(&self, _ctx: &FrameContext, _scratch: &DeviceScratch, _value: f64, _apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), _mobility: &mut [f64]) {}
}
