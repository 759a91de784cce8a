//! What path devices (exotendon, cable) share: their points and wrap surfaces compiled once, the
//! path bound per design, and its forces at a frame. Joint-assistance cuffs reuse the points.

use super::{DeviceSpec, FrameContext, InterfaceSlot, Param};
use crate::check::DeviceCx;
use crate::spec::{PointSpec, WrapUse};
use sinew_kinematics::path::{CompiledPath, PathData};
use sinew_kinematics::{NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{BodyId, GeometryPath, Model, PathPoint, PathPointKind, PathWrap, WrapMethod};
use toml::Spanned;

/// A compiled device point.
#[derive(Clone, Debug)]
pub struct PointTemplate {
    /// Body.
    pub body: BodyId,
    /// Body name (interface slot names).
    pub body_name: String,
    /// Location in the body frame, m.
    pub location_m: [Param; 3],
    /// Skin contact area, m^2.
    pub contact_area_m2: Option<f64>,
}

/// Compiles device points (bodies, locations, contact areas).
pub fn compile_points(cx: &mut DeviceCx, device: &str, points: &[Spanned<PointSpec>]) -> Option<Vec<PointTemplate>> {
    let mut out = Vec::new();
    let mut ok = true;
    for (k, p) in points.iter().enumerate() {
        let ps = p.get_ref();
        let body = cx.body(&ps.body, device);
        let loc = cx.vec3(p, device, &format!("point {} location_m", k + 1), &ps.location_m);
        if let Some(a) = ps.contact_area_m2 {
            if !(a.is_finite() && a > 0.0) {
                cx.problem(p, device, format!("contact_area_m2 must be a positive area, got {a}"));
                ok = false;
            }
        }
        match (body, loc) {
            (Some(body), Some(location_m)) => {
                out.push(PointTemplate { body, body_name: ps.body.get_ref().clone(), location_m, contact_area_m2: ps.contact_area_m2 })
            }
            _ => ok = false,
        }
    }
    ok.then_some(out)
}

/// A compiled device path.
#[derive(Clone, Debug)]
pub struct PathTemplate {
    /// Points in order.
    pub points: Vec<PointTemplate>,
    /// Wraps with their names.
    pub wraps: Vec<(PathWrap, String)>,
}

/// Compiles a path of >= 2 points over wrap surfaces of the model or the study.
pub fn compile_path(
    cx: &mut DeviceCx,
    at: &Spanned<DeviceSpec>,
    device: &str,
    points: &[Spanned<PointSpec>],
    wraps: &[Spanned<WrapUse>],
) -> Option<PathTemplate> {
    if points.len() < 2 {
        cx.problem(at, device, "a path needs at least 2 points");
    }
    let pts = compile_points(cx, device, points);
    let mut ws = Vec::new();
    let n = points.len() as i32;
    for w in wraps {
        let name = w.get_ref().name();
        let id = cx.model.wrap_id(name);
        if id.is_none() {
            cx.problem(w, device, format!("no wrap object '{name}' in the model or the study's [[wrap]]s"));
        }
        let (range, method) = match w.get_ref() {
            WrapUse::Name(_) => ([-1, -1], Some(WrapMethod::Hybrid)),
            WrapUse::Ranged { range, method, .. } => {
                if range.iter().any(|r| *r == 0 || *r > n || *r < -1) || (range[0] > 0 && range[1] > 0 && range[0] > range[1]) {
                    cx.problem(w, device, format!("wrap range {range:?} is not within the path's points 1..{n} (-1 = first/last)"));
                }
                let m = match method.as_deref() {
                    None | Some("hybrid") => Some(WrapMethod::Hybrid),
                    Some("midpoint") => Some(WrapMethod::Midpoint),
                    Some("axial") => Some(WrapMethod::Axial),
                    Some(other) => {
                        cx.problem(w, device, format!("wrap method '{other}' is not hybrid, midpoint or axial"));
                        None
                    }
                };
                (*range, m)
            }
        };
        if let (Some(wrap), Some(method)) = (id, method) {
            ws.push((PathWrap { wrap, method, range }, name.to_string()));
        }
    }
    (points.len() >= 2 && ws.len() == wraps.len()).then_some(PathTemplate { points: pts?, wraps: ws })
}

impl PathTemplate {
    /// The path at design point `x`.
    pub fn bind(&self, model: &Model, tree: &Tree, device: &str, x: &[f64]) -> CompiledPath {
        let gp = GeometryPath {
            points: self
                .points
                .iter()
                .enumerate()
                .map(|(i, p)| PathPoint {
                    name: format!("{device}-P{}", i + 1),
                    body: p.body,
                    kind: PathPointKind::Fixed { location_m: Param::vec3(&p.location_m, x) },
                })
                .collect(),
            wraps: self.wraps.iter().map(|(w, _)| w.clone()).collect(),
        };
        CompiledPath::new(model, tree, &gp)
    }

    /// `p<k>_<body>` per point (1-based, with its contact area), then `wrap_<name>`.
    pub fn interface_slots(&self) -> Vec<InterfaceSlot> {
        let points = self.points.iter().enumerate().map(|(k, p)| (format!("p{}_{}", k + 1, p.body_name), p.contact_area_m2));
        points.chain(self.wraps.iter().map(|(_, n)| (format!("wrap_{n}"), None))).collect()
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

/// A path's point forces at tension `value` (joint reactions).
pub(crate) fn path_point_forces(data: &PathData, value: f64, apply: &mut dyn FnMut(NodeId, &Vec3, &Vec3), mobility: &mut [f64]) {
    for f in &data.unit_forces {
        if f.force.iter().all(|x| x.is_finite()) {
            apply(f.node, &f.point, &(f.force * value));
        }
    }
    for (c, v) in &data.unit_mobility_forces {
        mobility[*c] += v * value;
    }
}

/// A path's interface forces at tension `value`, per point then wrap surface.
pub(crate) fn path_interface_forces(path: &CompiledPath, data: &PathData, value: f64, out: &mut [Vec3]) {
    data.interface_forces(path, out);
    for f in out.iter_mut() {
        *f *= value;
    }
}
