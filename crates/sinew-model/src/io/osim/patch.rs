//! Writing a model back into its own `.osim` document by patching the original text.
//!
//! [`patch_osim`] takes the text a [`Model`] was read from and the model after in-memory edits
//! (e.g. scaling) and returns the document with only the changed numbers replaced; every other
//! byte (comments, formatting, visual elements, properties sinew does not read) stays as it
//! was. A value element is rewritten only if one of its numbers differs (bitwise) from the
//! file's; numbers are written with Rust's shortest round-trip representation, so reading the
//! result gives the model's values exactly.
//!
//! Written, for 4.x documents (version >= 40000):
//! - body `mass`, `mass_center`, `inertia`;
//! - the `translation` of a joint's parent or child `PhysicalOffsetFrame` (one fixed to a body;
//!   rotations are not written);
//! - CustomJoint translation functions and MovingPathPoint location functions that became a
//!   `MultiplierFunction` (the original function is wrapped, as OpenSim prints it) or whose
//!   `MultiplierFunction` scale changed; a coordinate-free axis (held by the reader as a
//!   constant) gets its `<Constant>` value rewritten;
//! - the `scale_factor` of a CoordinateCouplerConstraint;
//! - path point `location`s (fixed and conditional points on a body);
//! - wrap object `translation` and size (`radius`, `length`, `dimensions`, `inner_radius`,
//!   `outer_radius`);
//! - muscle `optimal_fiber_length` and `tendon_slack_length`, PathSpring and Ligament
//!   `resting_length`;
//! - the `MarkerSet`: marker `location`s and frames; if markers were added, removed or
//!   reordered, the set's objects are rewritten in the model's order (markers already in the
//!   document keep their text, new ones get `socket_parent_frame`, `location` and `fixed`).
//!
//! Anything else that differs between the model and the document is not detected: the
//! function is for edits of the kinds above. A change the document cannot hold (a value on an
//! offset frame fixed to another offset frame, a missing element) is an error naming the line.
//!
//! [`TextPatch`] is the underlying list of byte-range replacements, for other writers.

use super::xml::{child, elements, err, name, parse_f64, set_objects, socket_text, XResult};
use crate::error::{Error, Result};
use crate::math::function::Function;
use crate::math::spatial::Vec3;
use crate::model::*;
use roxmltree::Node;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

/// Byte-range replacements of a text, applied together.
#[derive(Clone, Debug, Default)]
pub struct TextPatch {
    edits: Vec<(Range<usize>, String)>,
}

impl TextPatch {
    /// Replaces the bytes `range` of the original text by `text`.
    pub fn replace(&mut self, range: Range<usize>, text: String) {
        self.edits.push((range, text));
    }
    /// Number of replacements.
    pub fn len(&self) -> usize {
        self.edits.len()
    }
    /// True without replacements.
    pub fn is_empty(&self) -> bool {
        self.edits.is_empty()
    }
    /// The patched text; `None` if two replacements overlap or one is outside `original`.
    pub fn apply(mut self, original: &str) -> Option<String> {
        self.edits.sort_by_key(|(r, _)| (r.start, r.end));
        let mut out = String::with_capacity(original.len() + 1024);
        let mut at = 0;
        for (r, t) in &self.edits {
            if r.start < at || r.end > original.len() || r.start > r.end {
                return None;
            }
            out.push_str(original.get(at..r.start)?);
            out.push_str(t);
            at = r.end;
        }
        out.push_str(original.get(at..)?);
        Some(out)
    }
}

/// Options of [`patch_osim_with`].
#[derive(Clone, Debug, Default)]
pub struct PatchOptions {
    /// `fixed` of markers that are not in the document (default false).
    pub marker_fixed: HashMap<String, bool>,
}

/// Shortest round-trip text of a number (`{:?}`: `1.0`, `0.25`, `1e-20`).
pub fn fmt_number(x: f64) -> String {
    format!("{x:?}")
}

fn fmt_numbers(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| fmt_number(*x)).collect();
    format!(" {}", s.join(" "))
}

/// Writes `model` into `original` (the text it was read from; `path` names errors).
pub fn patch_osim(original: &str, path: &Path, model: &Model) -> Result<String> {
    patch_osim_with(original, path, model, &PatchOptions::default())
}

/// [`patch_osim`] with options.
pub fn patch_osim_with(original: &str, path: &Path, model: &Model, options: &PatchOptions) -> Result<String> {
    let text = super::xml::legalize_tag_names(original);
    let doc = super::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let to_err = |e: super::xml::XmlErr| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message };
    let mut p = Patcher { src: original, patch: TextPatch::default(), model };
    p.run(&doc, options).map_err(to_err)?;
    p.patch.apply(original).ok_or_else(|| Error::Invalid(format!("{}: overlapping edits while writing the model", path.display())))
}

struct Patcher<'s, 'm> {
    src: &'s str,
    patch: TextPatch,
    model: &'m Model,
}

fn objects_of<'a, 'i>(node: Node<'a, 'i>, set: &str) -> Vec<Node<'a, 'i>> {
    child(node, set).map(set_objects).unwrap_or_default()
}

/// The body a frame socket value names directly (`/bodyset/x`, `../x`, `x`, `/ground`), if any.
fn body_of_socket(model: &Model, value: &str) -> Option<usize> {
    let last = value.trim().rsplit('/').next().unwrap_or("");
    let last = if last == "ground" { model.bodies[0].name.as_str() } else { last };
    model.bodies.iter().position(|b| b.name == last)
}

fn is_function_tag(t: &str) -> bool {
    !matches!(t, "coordinates" | "axis")
}

impl<'s, 'm> Patcher<'s, 'm> {
    fn slice(&self, n: Node) -> &'s str {
        &self.src[n.range()]
    }

    /// Rewrites the value element `tag` of `node` if its numbers differ from `values`.
    fn set_values(&mut self, node: Node, tag: &str, values: &[f64]) -> XResult<()> {
        let Some(c) = child(node, tag) else {
            if values.iter().all(|v| *v == 0.0) {
                return Ok(());
            }
            return Err(err(node, format!("has no <{tag}> to write {} into", fmt_numbers(values).trim())));
        };
        let old: Vec<Option<f64>> = c.text().unwrap_or("").split_whitespace().map(parse_f64).collect();
        let same = old.len() == values.len() && old.iter().zip(values).all(|(o, v)| o.is_some_and(|o| o.to_bits() == v.to_bits() || (o == 0.0 && *v == 0.0)));
        if !same {
            self.patch.replace(c.range(), format!("<{tag}>{}</{tag}>", fmt_numbers(values)));
        }
        Ok(())
    }

    fn run(&mut self, doc: &roxmltree::Document, options: &PatchOptions) -> XResult<()> {
        let root = doc.root_element();
        let version: u32 = root.attribute("Version").and_then(|v| v.trim().parse().ok()).unwrap_or(0);
        let m = if root.tag_name().name() == "OpenSimDocument" { child(root, "Model") } else { None };
        let Some(m) = m.filter(|_| version >= 40000) else {
            return Err(err(root, "writing a model is supported for 4.x documents (<OpenSimDocument Version=\"40000\"> or later) only"));
        };
        self.bodies(m)?;
        self.joints(m)?;
        self.constraints(m)?;
        self.forces(m)?;
        self.markers(m, options)?;
        Ok(())
    }

    fn bodies(&mut self, m: Node) -> XResult<()> {
        for b in objects_of(m, "BodySet") {
            let Some(id) = self.model.body_id(name(b)) else { return Err(err(b, "body not in the model")) };
            let body = &self.model.bodies[id.idx()];
            self.set_values(b, "mass", &[body.mass_kg])?;
            self.set_values(b, "mass_center", body.mass_center_m.as_slice())?;
            let i = &body.inertia_com_kgm2;
            self.set_values(b, "inertia", &[i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]])?;
            self.wraps(b, id.idx())?;
        }
        if let Some(g) = child(m, "Ground") {
            self.wraps(g, 0)?;
        }
        Ok(())
    }

    fn wraps(&mut self, b: Node, body: usize) -> XResult<()> {
        for w in objects_of(b, "WrapObjectSet") {
            let Some(obj) = self.model.wrap_objects.iter().find(|o| o.body.idx() == body && o.name == name(w)) else {
                return Err(err(w, "wrap object not in the model"));
            };
            self.set_values(w, "translation", obj.frame_in_body.translation_m.as_slice())?;
            match obj.shape {
                WrapShape::Cylinder { radius_m, length_m } => {
                    self.set_values(w, "radius", &[radius_m])?;
                    self.set_values(w, "length", &[length_m])?;
                }
                WrapShape::Sphere { radius_m } => self.set_values(w, "radius", &[radius_m])?,
                WrapShape::Ellipsoid { dimensions_m } => self.set_values(w, "dimensions", dimensions_m.as_slice())?,
                WrapShape::Torus { inner_radius_m, outer_radius_m } => {
                    self.set_values(w, "inner_radius", &[inner_radius_m])?;
                    self.set_values(w, "outer_radius", &[outer_radius_m])?;
                }
            }
        }
        Ok(())
    }

    fn joints(&mut self, m: Node) -> XResult<()> {
        for j in objects_of(m, "JointSet") {
            let Some(id) = self.model.joint_id(name(j)) else { return Err(err(j, "joint not in the model")) };
            let joint = &self.model.joints[id.idx()];
            for (socket, t) in [("parent_frame", joint.parent_frame.translation_m), ("child_frame", joint.child_frame.translation_m)] {
                let Some(value) = socket_text(j, socket) else { continue };
                let last = value.rsplit('/').next().unwrap_or("");
                let frame = child(j, "frames").and_then(|fs| elements(fs).find(|f| name(*f) == last && f.tag_name().name() == "PhysicalOffsetFrame"));
                match frame {
                    Some(f) => {
                        let parent = socket_text(f, "parent").unwrap_or("");
                        if body_of_socket(self.model, parent).is_none() {
                            return Err(err(f, format!("this frame is fixed to '{parent}', not to a body: writing its translation is not supported")));
                        }
                        self.set_values(f, "translation", t.as_slice())?;
                    }
                    None if t == Vec3::zeros() => {}
                    None => return Err(err(j, format!("the {socket} '{value}' is not one of the joint's offset frames: its translation cannot be written"))),
                }
            }
            if let JointKind::Custom(st) = &joint.kind {
                let Some(sp) = child(j, "SpatialTransform") else { continue };
                for (k, ax) in elements(sp).enumerate().take(6) {
                    let axis = &st.axes[k];
                    let Some(fnode) = elements(ax).find(|c| is_function_tag(c.tag_name().name())) else { continue };
                    if let (true, Function::Constant(v)) = (axis.coords.is_empty(), &axis.function) {
                        // A coordinate-free axis is held as its constant value (see the reader).
                        let obj = if fnode.tag_name().name() == "function" { elements(fnode).next().unwrap_or(fnode) } else { fnode };
                        let old = super::functions::parse_function(obj)?.eval(0.0).value;
                        if old.to_bits() != v.to_bits() {
                            if obj.tag_name().name() != "Constant" {
                                return Err(err(
                                    obj,
                                    format!("this coordinate-free {} changed to the constant {v}: only a <Constant> can be rewritten", obj.tag_name().name()),
                                ));
                            }
                            self.set_values(obj, "value", &[*v])?;
                        }
                        continue;
                    }
                    self.function(fnode, &axis.function)?;
                }
            }
        }
        Ok(())
    }

    /// Writes a function that may have become a `MultiplierFunction`.
    fn function(&mut self, fnode: Node, f: &Function) -> XResult<()> {
        let Function::Multiplier { scale, .. } = f else { return Ok(()) };
        // `<x_location><SimmSpline/></x_location>` (property wrapper) or `<SimmSpline name="function">`.
        let (obj, wrapped) = match fnode.tag_name().name() {
            "x_location" | "y_location" | "z_location" | "function" => match elements(fnode).next() {
                Some(o) => (o, true),
                None => return Err(err(fnode, "has no function to scale")),
            },
            _ => (fnode, false),
        };
        if obj.tag_name().name() == "MultiplierFunction" {
            return self.set_values(obj, "scale", &[*scale]);
        }
        let inner = self.slice(obj);
        let attr = if wrapped { String::new() } else { format!(" name=\"{}\"", name(obj)) };
        self.patch
            .replace(obj.range(), format!("<MultiplierFunction{attr}><function>{inner}</function><scale>{}</scale></MultiplierFunction>", fmt_number(*scale)));
        Ok(())
    }

    fn constraints(&mut self, m: Node) -> XResult<()> {
        for c in objects_of(m, "ConstraintSet") {
            if c.tag_name().name() != "CoordinateCouplerConstraint" {
                continue;
            }
            if let Some(Constraint::CoordinateCoupler { scale, .. }) = self.model.constraints.iter().find(|k| k.name() == name(c)) {
                if child(c, "scale_factor").is_some() || *scale != 1.0 {
                    self.set_values(c, "scale_factor", &[*scale])?;
                }
            }
        }
        Ok(())
    }

    fn forces(&mut self, m: Node) -> XResult<()> {
        for f in objects_of(m, "ForceSet") {
            let Some(id) = self.model.force_id(name(f)) else { continue };
            let force = &self.model.forces[id.idx()];
            match &force.kind {
                ForceKind::Muscle { params, .. } => {
                    self.set_values(f, "optimal_fiber_length", &[params.optimal_fiber_length_m])?;
                    self.set_values(f, "tendon_slack_length", &[params.tendon_slack_length_m])?;
                }
                ForceKind::PathSpring { resting_length_m, .. } => self.set_values(f, "resting_length", &[*resting_length_m])?,
                ForceKind::Ligament { params, .. } => self.set_values(f, "resting_length", &[params.resting_length_m])?,
                _ => {}
            }
            let Some(path) = force.kind.path() else { continue };
            let Some(gp) = elements(f).find(|c| c.tag_name().name() == "GeometryPath") else { continue };
            let Some(pps) = child(gp, "PathPointSet") else { continue };
            for pt in set_objects(pps) {
                let Some(point) = path.points.iter().find(|p| p.name == name(pt)) else { return Err(err(pt, "path point not in the model")) };
                match &point.kind {
                    PathPointKind::Fixed { location_m } | PathPointKind::Conditional { location_m, .. } => {
                        let frame = socket_text(pt, "parent_frame").or_else(|| super::xml::prop_text(pt, "body")).unwrap_or("");
                        if body_of_socket(self.model, frame).is_none() {
                            let old = super::xml::prop_vec3(pt, "location")?.unwrap_or_else(Vec3::zeros);
                            if old != *location_m {
                                return Err(err(pt, format!("this point is on the frame '{frame}', not on a body: writing its location is not supported")));
                            }
                            continue;
                        }
                        self.set_values(pt, "location", location_m.as_slice())?;
                    }
                    PathPointKind::Moving { functions, .. } => {
                        for (k, tag) in ["x_location", "y_location", "z_location"].iter().enumerate() {
                            let Some(fnode) = child(pt, tag) else {
                                if matches!(functions[k], Function::Multiplier { .. }) {
                                    return Err(err(pt, format!("has no <{tag}> to write the scaled function into")));
                                }
                                continue;
                            };
                            self.function(fnode, &functions[k])?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn frame_path(&self, body: usize) -> String {
        if body == 0 {
            "/ground".to_string()
        } else {
            format!("/bodyset/{}", self.model.bodies[body].name)
        }
    }

    fn marker_text(&self, marker: &Marker, fixed: bool) -> String {
        format!(
            "<Marker name=\"{}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location><fixed>{fixed}</fixed></Marker>",
            marker.name,
            self.frame_path(marker.body.idx()),
            fmt_numbers(marker.location_m.as_slice())
        )
    }

    fn markers(&mut self, m: Node, options: &PatchOptions) -> XResult<()> {
        let set = child(m, "MarkerSet");
        let existing: Vec<Node> = set.map(set_objects).unwrap_or_default();
        let names: Vec<&str> = existing.iter().map(|n| name(*n)).collect();
        let wanted: Vec<&str> = self.model.markers.iter().map(|k| k.name.as_str()).collect();
        if names == wanted {
            for (n, mk) in existing.iter().zip(&self.model.markers) {
                self.marker_in_place(*n, mk)?;
            }
            return Ok(());
        }
        // Rewrite the objects in the model's order.
        let mut body = String::new();
        for mk in &self.model.markers {
            body.push_str("\n\t\t\t\t");
            match existing.iter().find(|n| name(**n) == mk.name) {
                Some(n) => {
                    let mut sub = Patcher { src: self.src, patch: TextPatch::default(), model: self.model };
                    sub.marker_in_place(*n, mk)?;
                    let r = n.range();
                    let shifted = TextPatch { edits: sub.patch.edits.into_iter().map(|(e, t)| (e.start - r.start..e.end - r.start, t)).collect() };
                    body.push_str(&shifted.apply(&self.src[r.clone()]).ok_or_else(|| err(*n, "overlapping edits"))?);
                }
                None => body.push_str(&self.marker_text(mk, options.marker_fixed.get(&mk.name).copied().unwrap_or(false))),
            }
        }
        body.push_str("\n\t\t\t");
        match set {
            Some(s) => match child(s, "objects") {
                Some(o) => self.patch.replace(o.range(), format!("<objects>{body}</objects>")),
                None => return Err(err(s, "MarkerSet without <objects>: cannot write markers")),
            },
            None => {
                let end = m.range().end;
                let close = self.src[..end].rfind("</").ok_or_else(|| err(m, "cannot find the end of <Model>"))?;
                self.patch.replace(close..close, format!("\t<MarkerSet name=\"markerset\"><objects>{body}</objects><groups /></MarkerSet>\n\t"));
            }
        }
        Ok(())
    }

    fn marker_in_place(&mut self, n: Node, mk: &Marker) -> XResult<()> {
        let frame = socket_text(n, "parent_frame").or_else(|| super::xml::prop_text(n, "body")).unwrap_or("");
        match body_of_socket(self.model, frame) {
            Some(b) if b == mk.body.idx() => {}
            Some(_) => {
                let tag = if child(n, "socket_parent_frame").is_some() { "socket_parent_frame" } else { "body" };
                let c = child(n, tag).ok_or_else(|| err(n, "marker without a frame"))?;
                let value = if tag == "body" { self.model.bodies[mk.body.idx()].name.clone() } else { self.frame_path(mk.body.idx()) };
                self.patch.replace(c.range(), format!("<{tag}>{value}</{tag}>"));
            }
            None => return Err(err(n, format!("this marker is on the frame '{frame}', not on a body: writing its location is not supported"))),
        }
        self.set_values(n, "location", mk.location_m.as_slice())
    }
}
