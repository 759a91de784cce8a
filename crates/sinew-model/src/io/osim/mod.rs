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
mod paths;
pub mod patch;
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

fn build(doc: &roxmltree::Document, path: &Path, options: &LoadOptions) -> xml::XResult<Model> {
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
    let model = ctx.finish(name, Some(PathBuf::from(path)))?;
    Ok(model)
}
