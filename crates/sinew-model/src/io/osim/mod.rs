//! `.osim` model reader for document versions 1.x (10901) to 4.x (40000+).
//!
//! The reader converts the old layouts (bodies owning their joints, `MusclePoint`,
//! `<body>` references, `isDisabled`) the way OpenSim's `updateFromXMLNode` does, and
//! builds an immutable [`Model`]. Purely visual elements are skipped; any other element
//! that would change the mechanics and is not supported is an error naming the file,
//! line and element.

mod bodies;
mod force_elements;
mod force_set;
mod forces;
mod frames;
pub mod functions;
pub mod marker_set;
pub mod patch;
mod paths;
pub mod xml;

pub use force_set::{read_force_set_file, update_model_forces};
pub use forces::{read_scalar_actuator, ComponentNames};

use crate::error::{Error, Result};
use crate::model::*;
use std::path::{Path, PathBuf};
use xml::{child, err, XmlErr};

/// Options of the reader.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Read every muscle as this class instead (OpenSim's `Object::renameType`, as the
    /// opensim-core tests use to run `Thelen2003Muscle` files as `Thelen2003Muscle_Deprecated`).
    pub muscle_type: Option<String>,
}

/// Reads an `.osim` file.
pub fn load_osim(path: &Path) -> Result<Model> {
    load_osim_with(path, &LoadOptions::default())
}

/// Reads an `.osim` file with options.
pub fn load_osim_with(path: &Path, options: &LoadOptions) -> Result<Model> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    parse_osim_with(&text, path, options)
}

/// Parses `.osim` text; `path` is used for error messages and as the model's source.
pub fn parse_osim(text: &str, path: &Path) -> Result<Model> {
    parse_osim_with(text, path, &LoadOptions::default())
}

/// Parses `.osim` text with options.
pub fn parse_osim_with(text: &str, path: &Path, options: &LoadOptions) -> Result<Model> {
    let text = xml::legalize_tag_names(text);
    let doc = xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let to_err = |e: XmlErr| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message };
    build(&doc, path, options).map_err(to_err)
}

/// A physical frame of a model file by name: ground, a body or a `PhysicalOffsetFrame`, resolved
/// to the body it is fixed to (e.g. the `<name>_imu` frames of an OpenSense calibrated model).
#[derive(Clone, Debug)]
pub struct NamedFrame {
    /// The frame's name (last path segment).
    pub name: String,
    /// Its absolute component path, e.g. `/bodyset/pelvis/pelvis_imu`.
    pub path: String,
    /// The body it is fixed to.
    pub body: crate::ids::BodyId,
    /// `X_body,frame`: its pose in that body (m, rad).
    pub in_body: crate::math::spatial::Transform,
}

/// Reads an `.osim` file and also lists its physical frames (ground, bodies, offset frames), in
/// the order OpenSim's component list visits them (document order: a body, then the frames it
/// owns).
pub fn load_osim_with_frames(path: &Path) -> Result<(Model, Vec<NamedFrame>)> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    let text = xml::legalize_tag_names(&text);
    let doc = xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let to_err = |e: XmlErr| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message };
    build_with_frames(&doc, path, &LoadOptions::default()).map_err(to_err)
}

fn build(doc: &roxmltree::Document, path: &Path, options: &LoadOptions) -> xml::XResult<Model> {
    build_with_frames(doc, path, options).map(|(m, _)| m)
}

fn build_with_frames(doc: &roxmltree::Document, path: &Path, options: &LoadOptions) -> xml::XResult<(Model, Vec<NamedFrame>)> {
    let root = doc.root_element();
    let (version, model_node) = if root.tag_name().name() == "OpenSimDocument" {
        let v = root
            .attribute("Version")
            .ok_or_else(|| err(root, "missing Version attribute"))?
            .trim()
            .parse::<u32>()
            .map_err(|_| err(root, "Version attribute is not an integer"))?;
        let m = child(root, "Model").ok_or_else(|| err(root, "no <Model> element"))?;
        (v, m)
    } else if root.tag_name().name() == "Model" {
        (10500, root)
    } else {
        return Err(err(root, "not an OpenSim model: expected <OpenSimDocument> or <Model>"));
    };
    if version > 49999 {
        return Err(err(root, format!("document version {version} is newer than this reader supports (up to 4.x)")));
    }
    let mut ctx = bodies::Builder::new(model_node, version);
    ctx.muscle_type = options.muscle_type.clone();
    ctx.read_bodies_and_joints()?;
    paths::read_wrap_objects(&mut ctx)?;
    forces::read_constraints(&mut ctx)?;
    forces::read_forces(&mut ctx)?;
    forces::read_markers(&mut ctx)?;
    forces::check_other_sets(&ctx)?;
    let name = model_node.attribute("name").unwrap_or("").to_string();
    let mut frames: Vec<(usize, NamedFrame)> = ctx
        .body_nodes
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            let n = (*n)?;
            let bname = ctx.bodies[i].name.clone();
            let path = if i == 0 { "/ground".to_string() } else { format!("/bodyset/{bname}") };
            Some((n.range().start, NamedFrame { name: bname, path, body: crate::ids::BodyId(i as u32), in_body: crate::math::spatial::Transform::identity() }))
        })
        .collect();
    for (pos, p, f) in ctx.frames.offset_frames() {
        let name = p.rsplit('/').next().unwrap_or("").to_string();
        frames.push((pos, NamedFrame { name, path: p, body: f.body, in_body: f.in_body }));
    }
    frames.sort_by_key(|e| e.0);
    let model = ctx.finish(name, Some(PathBuf::from(path)))?;
    Ok((model, frames.into_iter().map(|e| e.1).collect()))
}
