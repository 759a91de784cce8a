//! Bodies, joints and coordinates, for the old (joint inside body) and the 4.x
//! (`JointSet`) layouts; joints are put in tree order and coordinates numbered.

use super::frames::{FrameRef, Frames};
use super::functions::{function_prop, parse_function};
use super::xml::*;
use crate::ids::*;
use crate::math::function::Function;
use crate::math::spatial::{Mat3, Transform, Vec3};
use crate::model::*;
use roxmltree::Node;
use std::collections::HashMap;
use std::path::PathBuf;

/// Loader state shared by the parsing stages.
pub struct Builder<'a, 'i> {
    /// The `<Model>` element.
    pub model_node: Node<'a, 'i>,
    /// Document version.
    pub version: u32,
    /// Frame registry.
    pub frames: Frames,
    /// Bodies (ground first).
    pub bodies: Vec<Body>,
    /// The XML element of each body (None for an implicit ground).
    pub body_nodes: Vec<Option<Node<'a, 'i>>>,
    /// Joints in tree order.
    pub joints: Vec<Joint>,
    /// Coordinates in tree order.
    pub coordinates: Vec<Coordinate>,
    /// Coordinate ids by name.
    pub coord_by_name: HashMap<String, CoordId>,
    /// Constraints.
    pub constraints: Vec<Constraint>,
    /// Wrap objects.
    pub wrap_objects: Vec<WrapObject>,
    /// Forces.
    pub forces: Vec<Force>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Gravity.
    pub gravity: Vec3,
    /// Loader warnings (see [`Model::warnings`]).
    pub warnings: Vec<String>,
    /// Muscle class override (see `LoadOptions::muscle_type`).
    pub muscle_type: Option<String>,
}

struct RawCoord<'a, 'i> {
    node: Node<'a, 'i>,
    coord: Coordinate,
}

struct RawJoint<'a, 'i> {
    node: Node<'a, 'i>,
    name: String,
    type_name: String,
    parent: BodyId,
    child: BodyId,
    parent_frame: Transform,
    child_frame: Transform,
    coords: Vec<RawCoord<'a, 'i>>,
    /// For CustomJoint: (axis node, unit axis, coordinate names, function).
    axes: Vec<(Node<'a, 'i>, Vec3, Vec<String>, Function)>,
}

impl<'a, 'i> Builder<'a, 'i> {
    /// New builder for a `<Model>` element.
    pub fn new(model_node: Node<'a, 'i>, version: u32) -> Self {
        Builder {
            model_node,
            version,
            frames: Frames::default(),
            bodies: Vec::new(),
            body_nodes: Vec::new(),
            joints: Vec::new(),
            coordinates: Vec::new(),
            coord_by_name: HashMap::new(),
            constraints: Vec::new(),
            wrap_objects: Vec::new(),
            forces: Vec::new(),
            markers: Vec::new(),
            gravity: Vec3::new(0.0, -9.80665, 0.0),
            warnings: Vec::new(),
            muscle_type: None,
        }
    }

    /// Coordinate id by name, or an error at `node`.
    pub fn coord(&self, node: Node, name: &str) -> XResult<CoordId> {
        self.coord_by_name.get(name.trim()).copied().ok_or_else(|| err(node, format!("refers to coordinate '{}', which the model does not have", name.trim())))
    }

    /// Body by bare name, or an error at `node`.
    pub fn body(&self, node: Node, name: &str) -> XResult<BodyId> {
        self.frames.body_by_name(name).ok_or_else(|| err(node, format!("refers to body '{}', which the model does not have", name.trim())))
    }

    /// Resolves a frame reference (socket path or body name) owned by `owner_path`.
    pub fn frame(&self, node: Node, owner_path: &str, value: &str) -> XResult<FrameRef> {
        self.frames.resolve(owner_path, value).ok_or_else(|| err(node, format!("refers to frame or body '{}', which the model does not have", value.trim())))
    }

    /// Reads gravity, bodies, frames, joints and coordinates.
    pub fn read_bodies_and_joints(&mut self) -> XResult<()> {
        let m = self.model_node;
        if let Some(g) = prop_vec3(m, "gravity")? {
            self.gravity = g;
        }
        // Ground.
        let ground = child(m, "Ground");
        let body_set = child(m, "BodySet");
        let body_elems: Vec<Node> = body_set.map(set_objects).unwrap_or_default();
        match ground {
            Some(g) => {
                self.push_body(Some(g), name(g).to_string(), true)?;
                self.frames.add_body("/ground", name(g), BodyId(0));
                self.frames.add_body(&format!("/{}", name(g)), name(g), BodyId(0));
            }
            None => {
                // Old layout: the body named "ground" (or one without a joint).
                let gnode = body_elems
                    .iter()
                    .find(|b| name(**b) == "ground")
                    .or_else(|| body_elems.iter().find(|b| old_joint_element(**b).is_none()))
                    .copied()
                    .ok_or_else(|| err(m, "no ground body found"))?;
                let gname = name(gnode).to_string();
                self.push_body(Some(gnode), gname.clone(), true)?;
                self.frames.add_body("/ground", &gname, BodyId(0));
                self.frames.add_body(&format!("/bodyset/{gname}"), &gname, BodyId(0));
            }
        }
        for b in &body_elems {
            if b.tag_name().name() != "Body" {
                return Err(err(*b, format!("body type '{}' is not supported", b.tag_name().name())));
            }
            if self.body_nodes.first().copied().flatten() == Some(*b) {
                continue;
            }
            let bname = name(*b).to_string();
            if bname.is_empty() {
                return Err(err(*b, "body without a name"));
            }
            if self.frames.body_by_name(&bname).is_some() {
                return Err(err(*b, format!("duplicate body name '{bname}'")));
            }
            let id = BodyId(self.bodies.len() as u32);
            self.push_body(Some(*b), bname.clone(), false)?;
            self.frames.add_body(&format!("/bodyset/{bname}"), &bname, id);
        }
        // Frames owned by the model, ground and bodies.
        self.frames.add_owned_frames("/", m)?;
        for (i, node) in self.body_nodes.clone().iter().enumerate() {
            if let Some(n) = node {
                let p = if i == 0 { "/ground".to_string() } else { format!("/bodyset/{}", self.bodies[i].name) };
                self.frames.add_owned_frames(&p, *n)?;
            }
        }
        // Joints.
        let mut raw = Vec::new();
        if let Some(js) = child(m, "JointSet") {
            for j in set_objects(js) {
                raw.push(self.read_joint_4x(j)?);
            }
        }
        for (i, node) in self.body_nodes.clone().iter().enumerate().skip(1) {
            if let Some(jn) = node.and_then(old_joint_element) {
                raw.push(self.read_joint_old(jn, BodyId(i as u32))?);
            }
        }
        self.order_joints(raw)
    }

    fn push_body(&mut self, node: Option<Node<'a, 'i>>, body_name: String, is_ground: bool) -> XResult<()> {
        let (mass, com, inertia) = match (node, is_ground) {
            (Some(n), false) => read_mass_properties(n)?,
            _ => (0.0, Vec3::zeros(), Mat3::zeros()),
        };
        if let Some(n) = node.filter(|_| !is_ground) {
            // OpenSim 4.6 loads an inertia with a negative principal moment; it is physically
            // impossible, so sinew loads it too (for OpenSim's numbers) and says so.
            let smallest = inertia.symmetric_eigenvalues().min();
            if smallest < -1e-12 * inertia.norm().max(1e-300) {
                let e = err(n, "");
                self.warnings
                    .push(format!("line {}: {}: inertia has a negative principal moment ({smallest:e} kg m^2), which no real body has", e.line, e.element));
            }
        }
        self.bodies.push(Body { name: body_name, mass_kg: mass, mass_center_m: com, inertia_com_kgm2: inertia, parent_joint: None });
        self.body_nodes.push(node);
        Ok(())
    }

    fn read_joint_4x(&mut self, j: Node<'a, 'i>) -> XResult<RawJoint<'a, 'i>> {
        let jname = name(j).to_string();
        let owner = format!("/jointset/{jname}");
        self.frames.add_owned_frames(&owner, j)?;
        let parent_val = socket_text(j, "parent_frame");
        let child_val = socket_text(j, "child_frame");
        let (pv, cv) = match (parent_val, child_val) {
            (Some(p), Some(c)) => (p, c),
            _ => return Err(err(j, "joint without socket_parent_frame / socket_child_frame")),
        };
        let pf = self.frames.resolve(&owner, pv).ok_or_else(|| err(j, format!("parent frame '{pv}' does not exist")))?;
        let cf = self.frames.resolve(&owner, cv).ok_or_else(|| err(j, format!("child frame '{cv}' does not exist")))?;
        let coord_nodes: Vec<Node> = match child(j, "coordinates") {
            Some(c) => elements(c).collect(),
            None => child(j, "CoordinateSet").map(set_objects).unwrap_or_default(),
        };
        self.make_raw_joint(j, jname, pf, cf, coord_nodes)
    }

    fn read_joint_old(&self, holder: Node<'a, 'i>, child_body: BodyId) -> XResult<RawJoint<'a, 'i>> {
        let jname = name(holder).to_string();
        let parent_name = prop_text(holder, "parent_body").ok_or_else(|| err(holder, "joint without parent_body"))?;
        let parent = self.body(holder, parent_name)?;
        if prop_bool(holder, "reverse")?.unwrap_or(false) {
            return Err(err(holder, "reverse=true joints are not supported; re-save the model with OpenSim 4"));
        }
        let lp = prop_vec3(holder, "location_in_parent")?.unwrap_or_else(Vec3::zeros);
        let op = prop_vec3(holder, "orientation_in_parent")?.unwrap_or_else(Vec3::zeros);
        let lc = prop_vec3(holder, "location")?.or(prop_vec3(holder, "location_in_child")?).unwrap_or_else(Vec3::zeros);
        let oc = prop_vec3(holder, "orientation")?.or(prop_vec3(holder, "orientation_in_child")?).unwrap_or_else(Vec3::zeros);
        // OpenSim's 30505 upgrade rewrites these four properties into offset frames through a
        // default-precision stream, keeping 6 significant digits; copy that to match its poses.
        let (lp, op, lc, oc) = (round6(lp), round6(op), round6(lc), round6(oc));
        let pf = FrameRef { body: parent, in_body: Transform::from_xyz_euler(op, lp) };
        let cf = FrameRef { body: child_body, in_body: Transform::from_xyz_euler(oc, lc) };
        let coord_nodes: Vec<Node> = child(holder, "CoordinateSet").map(set_objects).unwrap_or_default();
        self.make_raw_joint(holder, jname, pf, cf, coord_nodes)
    }

    fn make_raw_joint(&self, j: Node<'a, 'i>, jname: String, pf: FrameRef, cf: FrameRef, coord_nodes: Vec<Node<'a, 'i>>) -> XResult<RawJoint<'a, 'i>> {
        let type_name = j.tag_name().name().to_string();
        if jname.is_empty() {
            return Err(err(j, "joint without a name"));
        }
        let mut coords = Vec::new();
        for c in coord_nodes {
            if c.tag_name().name() != "Coordinate" {
                return Err(err(c, "expected a <Coordinate>"));
            }
            coords.push(RawCoord { node: c, coord: read_coordinate(c)? });
        }
        let mut axes = Vec::new();
        if type_name == "CustomJoint" {
            let st = child(j, "SpatialTransform").ok_or_else(|| err(j, "CustomJoint without SpatialTransform"))?;
            for (k, axis_name) in ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"].iter().enumerate() {
                let ax = elements(st)
                    .find(|a| a.tag_name().name() == "TransformAxis" && name(*a) == *axis_name)
                    .or_else(|| child(st, axis_name).and_then(|w| elements(w).find(|a| a.tag_name().name() == "TransformAxis")))
                    .or_else(|| elements(st).filter(|a| a.tag_name().name() == "TransformAxis").nth(k));
                let ax = match ax {
                    Some(a) => a,
                    None => return Err(err(st, format!("SpatialTransform without TransformAxis '{axis_name}'"))),
                };
                let v = prop_vec3(ax, "axis")?.unwrap_or_else(|| Vec3::new(1.0, 0.0, 0.0));
                let n = v.norm();
                if !(n > 0.0) || !n.is_finite() {
                    return Err(err(ax, "axis has zero length"));
                }
                let names: Vec<String> = prop_text(ax, "coordinates").unwrap_or("").split_whitespace().map(String::from).collect();
                let f = match function_prop(ax, "function")? {
                    Some(f) => f,
                    None if names.len() == 1 => Function::Linear(vec![1.0, 0.0]),
                    None if names.is_empty() => Function::Constant(0.0),
                    None => return Err(err(ax, "TransformAxis with several coordinates needs a function")),
                };
                let f = if names.is_empty() { Function::Constant(f.eval(0.0).value) } else { f };
                axes.push((ax, v / n, names, f));
            }
            for g in [0usize, 3] {
                for a in g..g + 3 {
                    for b in a + 1..g + 3 {
                        if axes[a].1.cross(&axes[b].1).norm() < 1e-5 {
                            return Err(err(axes[b].0, format!("axis is parallel to axis {}", a + 1)));
                        }
                    }
                }
            }
        }
        Ok(RawJoint { node: j, name: jname, type_name, parent: pf.body, child: cf.body, parent_frame: pf.in_body, child_frame: cf.in_body, coords, axes })
    }

    /// Orders joints parent-first (breadth first from ground, file order within a level),
    /// numbers coordinates, infers motion types and builds the joint kinds.
    fn order_joints(&mut self, raw: Vec<RawJoint<'a, 'i>>) -> XResult<()> {
        let mut has_parent = vec![false; self.bodies.len()];
        for r in &raw {
            if r.child == BodyId(0) {
                return Err(err(r.node, "ground cannot be the child of a joint"));
            }
            if has_parent[r.child.idx()] {
                return Err(err(r.node, format!("body '{}' is the child of two joints (closed loops need a constraint)", self.bodies[r.child.idx()].name)));
            }
            has_parent[r.child.idx()] = true;
        }
        let mut placed = vec![false; raw.len()];
        let mut level = vec![BodyId(0)];
        let mut order = Vec::new();
        while !level.is_empty() {
            let mut next = Vec::new();
            for (i, r) in raw.iter().enumerate() {
                if !placed[i] && level.contains(&r.parent) {
                    placed[i] = true;
                    order.push(i);
                    next.push(r.child);
                }
            }
            level = next;
        }
        if let Some(i) = placed.iter().position(|p| !p) {
            return Err(err(raw[i].node, "joint is not connected to ground (its parent body has no path to ground)"));
        }
        for (bi, b) in self.bodies.iter().enumerate().skip(1) {
            if !has_parent[bi] {
                let node = self.body_nodes[bi].unwrap_or(self.model_node);
                return Err(err(node, format!("body '{}' has no joint connecting it to the model", b.name)));
            }
        }
        let mut raw: Vec<Option<RawJoint>> = raw.into_iter().map(Some).collect();
        for i in order {
            let r = raw[i].take().expect("each joint placed once");
            self.add_joint(r, i as u32)?;
        }
        Ok(())
    }

    fn add_joint(&mut self, mut r: RawJoint<'a, 'i>, set_index: u32) -> XResult<()> {
        let jid = JointId(self.joints.len() as u32);
        // Coordinate order: CustomJoint = first appearance over the axes, then unused ones.
        if r.type_name == "CustomJoint" {
            let mut ordered: Vec<RawCoord> = Vec::new();
            let mut pool: Vec<Option<RawCoord>> = r.coords.drain(..).map(Some).collect();
            for (_, _, names, _) in &r.axes {
                for n in names {
                    if let Some(pos) = pool.iter().position(|c| c.as_ref().is_some_and(|c| &c.coord.name == n)) {
                        ordered.push(pool[pos].take().unwrap());
                    }
                }
            }
            ordered.extend(pool.into_iter().flatten());
            r.coords = ordered;
        }
        let expected = match r.type_name.as_str() {
            "WeldJoint" => Some(0),
            "PinJoint" | "SliderJoint" => Some(1),
            "UniversalJoint" => Some(2),
            "GimbalJoint" | "BallJoint" | "EllipsoidJoint" | "PlanarJoint" => Some(3),
            "FreeJoint" => Some(6),
            "ScapulothoracicJoint" => Some(4),
            "CustomJoint" => None,
            other => {
                return Err(err(r.node, format!("joint type '{other}' is not supported (supported: CustomJoint, WeldJoint, PinJoint, SliderJoint, UniversalJoint, GimbalJoint, BallJoint, FreeJoint, PlanarJoint, EllipsoidJoint, ScapulothoracicJoint)")))
            }
        };
        if let Some(n) = expected {
            if r.coords.len() != n {
                return Err(err(r.node, format!("{} needs {n} coordinates, the file lists {}", r.type_name, r.coords.len())));
            }
        }
        let first = self.coordinates.len() as u32;
        for rc in &r.coords {
            if self.coord_by_name.contains_key(&rc.coord.name) {
                return Err(err(rc.node, format!("duplicate coordinate name '{}'", rc.coord.name)));
            }
            let cid = CoordId(self.coordinates.len() as u32);
            self.coord_by_name.insert(rc.coord.name.clone(), cid);
            let mut c = rc.coord.clone();
            c.joint = jid;
            self.coordinates.push(c);
        }
        let last = self.coordinates.len() as u32;
        let rot = MotionType::Rotational;
        let tr = MotionType::Translational;
        let types: Vec<MotionType> = match r.type_name.as_str() {
            "SliderJoint" => vec![tr],
            "PlanarJoint" => vec![rot, tr, tr],
            "FreeJoint" => vec![rot, rot, rot, tr, tr, tr],
            "CustomJoint" => Vec::new(),
            _ => vec![rot; r.coords.len()],
        };
        for (k, t) in types.into_iter().enumerate() {
            self.coordinates[first as usize + k].motion_type = t;
        }
        let p = |k: &str| -> XResult<Option<Vec3>> { prop_vec3(r.node, k) };
        let kind = match r.type_name.as_str() {
            "WeldJoint" => JointKind::Weld,
            "PinJoint" => JointKind::Pin,
            "SliderJoint" => JointKind::Slider,
            "UniversalJoint" => JointKind::Universal,
            "GimbalJoint" => JointKind::Gimbal,
            "BallJoint" => JointKind::Ball,
            "FreeJoint" => JointKind::Free,
            "PlanarJoint" => JointKind::Planar,
            "EllipsoidJoint" => JointKind::Ellipsoid { radii_m: p("radii_x_y_z")?.ok_or_else(|| err(r.node, "EllipsoidJoint without radii_x_y_z"))? },
            "ScapulothoracicJoint" => {
                let radii = p("thoracic_ellipsoid_radii_x_y_z")?.ok_or_else(|| err(r.node, "ScapulothoracicJoint without thoracic_ellipsoid_radii_x_y_z"))?;
                let o = prop_vec(r.node, "scapula_winging_axis_origin", 2)?.unwrap_or(vec![0.0, 0.0]);
                let d = prop_f64_or(r.node, "scapula_winging_axis_direction", 0.0)?;
                JointKind::Scapulothoracic { radii_m: radii, winging_origin_m: [o[0], o[1]], winging_direction_rad: d }
            }
            _ => {
                // CustomJoint: resolve axis coordinates and infer motion types.
                let mut axes_out = Vec::with_capacity(6);
                let mut inferred: HashMap<CoordId, Option<MotionType>> = HashMap::new();
                for (k, (an, axis, names, f)) in r.axes.iter().enumerate() {
                    let mut ids = Vec::new();
                    for n in names {
                        let id = self.coord(*an, n)?;
                        if id.0 < first || id.0 >= last {
                            return Err(err(*an, format!("coordinate '{n}' does not belong to this joint")));
                        }
                        ids.push(id);
                    }
                    if ids.len() > 1 && f.arg_count() != ids.len() {
                        return Err(err(*an, format!("function takes {} arguments but {} coordinates are listed", f.arg_count(), ids.len())));
                    }
                    for id in &ids {
                        let e = inferred.entry(*id).or_insert(None);
                        if ids.len() == 1 && f.is_unit_slope_linear() {
                            *e = Some(if k < 3 { rot } else { tr });
                        } else if e.is_none() {
                            *e = Some(MotionType::Coupled);
                        }
                    }
                    axes_out.push(TransformAxis { axis: *axis, coords: ids, function: f.clone() });
                }
                for (id, t) in inferred {
                    self.coordinates[id.idx()].motion_type = t.unwrap_or(MotionType::Coupled);
                }
                let axes: [TransformAxis; 6] = axes_out.try_into().map_err(|_| err(r.node, "CustomJoint needs 6 transform axes"))?;
                JointKind::Custom(Box::new(SpatialTransform { axes }))
            }
        };
        self.bodies[r.child.idx()].parent_joint = Some(jid);
        self.joints.push(Joint {
            name: r.name,
            type_name: r.type_name,
            kind,
            parent: r.parent,
            child: r.child,
            parent_frame: r.parent_frame,
            child_frame: r.child_frame,
            coords: first..last,
            set_index,
        });
        Ok(())
    }

    /// Assembles the final model.
    pub fn finish(self, name: String, source: Option<PathBuf>) -> XResult<Model> {
        Ok(Model {
            name,
            source,
            document_version: self.version,
            gravity_mps2: self.gravity,
            bodies: self.bodies,
            joints: self.joints,
            coordinates: self.coordinates,
            constraints: self.constraints,
            wrap_objects: self.wrap_objects,
            forces: self.forces,
            markers: self.markers,
            warnings: self.warnings,
        })
    }
}

/// The joint element nested in an old-layout body (`<Joint><CustomJoint/></Joint>`).
fn old_joint_element<'a, 'i>(body: Node<'a, 'i>) -> Option<Node<'a, 'i>> {
    child(body, "Joint").and_then(|j| elements(j).next())
}

fn read_mass_properties(n: Node) -> XResult<(f64, Vec3, Mat3)> {
    let mass = prop_f64(n, "mass")?.ok_or_else(|| err(n, "body without <mass>"))?;
    if !(mass >= 0.0) || !mass.is_finite() {
        return Err(err(n, format!("mass must be a finite number >= 0, is {mass}")));
    }
    let com = prop_vec3(n, "mass_center")?.unwrap_or_else(Vec3::zeros);
    let i6 = if let Some(v) = prop_vec(n, "inertia", 6)? {
        v
    } else {
        let g = |k: &str| prop_f64_or(n, k, 0.0);
        vec![g("inertia_xx")?, g("inertia_yy")?, g("inertia_zz")?, g("inertia_xy")?, g("inertia_xz")?, g("inertia_yz")?]
    };
    if i6.iter().chain(com.iter()).any(|v| !v.is_finite()) {
        return Err(err(n, "mass center or inertia is not finite"));
    }
    let mut inertia = Mat3::new(i6[0], i6[3], i6[4], i6[3], i6[1], i6[5], i6[4], i6[5], i6[2]);
    if mass < f64::EPSILON {
        inertia = Mat3::zeros();
    }
    // OpenSim 4.6 (release build) keeps an inertia that violates the triangle inequality
    // as written (its replacement only runs when Simbody's debug check throws): measured,
    // the thoracoscapular radius body, with such an inertia, reproduces OpenSim's ID to 5e-9 N m.
    Ok((mass, com, inertia))
}

fn read_coordinate(c: Node) -> XResult<Coordinate> {
    let cname = name(c).to_string();
    if cname.is_empty() {
        return Err(err(c, "coordinate without a name"));
    }
    let range = prop_vec(c, "range", 2)?.unwrap_or(vec![-10.0, 10.0]);
    // OpenSim's Coordinate::extendFinalizeFromProperties refuses both cases.
    if range.iter().any(|x| x.is_nan()) || range[0] > range[1] {
        return Err(err(child(c, "range").unwrap_or(c), format!("range must be [lower, upper] with lower <= upper, is [{}, {}]", range[0], range[1])));
    }
    let default_value = prop_f64_or(c, "default_value", 0.0)?;
    if !default_value.is_finite() || default_value < range[0] || default_value > range[1] {
        return Err(err(child(c, "default_value").unwrap_or(c), format!("default_value {default_value} is outside the range [{}, {}]", range[0], range[1])));
    }
    let default_speed = prop_f64_or(c, "default_speed_value", 0.0)?;
    if !default_speed.is_finite() {
        return Err(err(child(c, "default_speed_value").unwrap_or(c), format!("default_speed_value must be finite, is {default_speed}")));
    }
    let prescribed = prop_bool(c, "prescribed")?.unwrap_or(false);
    let pf = function_prop(c, "prescribed_function")?;
    let _ = parse_function; // re-exported for other stages
    Ok(Coordinate {
        name: cname,
        joint: JointId(0),
        motion_type: MotionType::Rotational,
        default_value,
        default_speed,
        range: [range[0], range[1]],
        clamped: prop_bool(c, "clamped")?.unwrap_or(false),
        locked: prop_bool(c, "locked")?.unwrap_or(false),
        prescribed_function: if prescribed { pf } else { None },
        free_to_satisfy_constraints: prop_bool(c, "is_free_to_satisfy_constraints")?.unwrap_or(false),
        dependent: false,
    })
}

/// Rounds each component to 6 significant digits, as C++'s default `ostream << double` (`%g`).
fn round6(v: Vec3) -> Vec3 {
    v.map(|x| if x == 0.0 || !x.is_finite() { x } else { format!("{x:.5e}").parse().unwrap_or(x) })
}

#[cfg(test)]
mod tests {
    #[test]
    fn round6_matches_percent_g() {
        let v = super::round6(super::Vec3::new(0.08555243, -1.234567890, 123456.7));
        assert_eq!(v, super::Vec3::new(0.0855524, -1.23457, 123457.0));
    }
}
