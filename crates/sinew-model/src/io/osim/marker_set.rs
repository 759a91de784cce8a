//! Marker-set files (`<MarkerSet>` documents such as a ScaleTool's `marker_set_file`) and the
//! `fixed` flags of markers, which the [`Model`] does not keep.

use super::xml::{child, err, name, prop_bool, prop_text, prop_vec3, set_objects, socket_text};
use crate::error::{Error, Result};
use crate::model::{Marker, Model};
use std::collections::HashMap;
use std::path::Path;

/// A marker read from a marker-set file.
#[derive(Clone, Debug)]
pub struct MarkerSetEntry {
    /// The marker (body resolved against the model, location in the body frame, m).
    pub marker: Marker,
    /// `fixed`: the MarkerPlacer does not move it.
    pub fixed: bool,
}

/// Reads a marker-set file against `model`: every marker's frame (`socket_parent_frame`, or
/// the 3.x `body`) must name one of the model's bodies (`/bodyset/<name>`, `<name>` or `/ground`).
pub fn read_marker_set_file(path: &Path, model: &Model) -> Result<Vec<MarkerSetEntry>> {
    let raw = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    let text = super::xml::legalize_tag_names(&raw);
    let doc = super::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let to_err = |e: super::xml::XmlErr| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message };
    let root = doc.root_element();
    let set = if root.tag_name().name() == "MarkerSet" { Some(root) } else { child(root, "MarkerSet") };
    let set = set.ok_or_else(|| to_err(err(root, "no <MarkerSet> in this file")))?;
    let mut out = Vec::new();
    for m in set_objects(set) {
        if m.tag_name().name() != "Marker" {
            return Err(to_err(err(m, "not a <Marker>")));
        }
        let frame = socket_text(m, "parent_frame").or_else(|| prop_text(m, "body")).ok_or_else(|| to_err(err(m, "marker without a frame")))?;
        let last = frame.rsplit('/').next().unwrap_or("");
        let body = if last == "ground" { Some(crate::ids::BodyId(0)) } else { model.body_id(last) };
        let body = body.ok_or_else(|| to_err(err(m, format!("frame '{frame}' is not a body of model '{}'", model.name))))?;
        let location_m = prop_vec3(m, "location").map_err(to_err)?.unwrap_or_else(crate::math::spatial::Vec3::zeros);
        let fixed = prop_bool(m, "fixed").map_err(to_err)?.unwrap_or(false);
        out.push(MarkerSetEntry { marker: Marker { name: name(m).to_string(), body, location_m }, fixed });
    }
    Ok(out)
}

/// The `fixed` flag of every marker of an `.osim` document's MarkerSet, by name.
pub fn marker_fixed_flags(osim_text: &str, path: &Path) -> Result<HashMap<String, bool>> {
    let text = super::xml::legalize_tag_names(osim_text);
    let doc = super::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let root = doc.root_element();
    let model = if root.tag_name().name() == "Model" { Some(root) } else { child(root, "Model") };
    let mut out = HashMap::new();
    if let Some(set) = model.and_then(|m| child(m, "MarkerSet")) {
        for m in set_objects(set) {
            let fixed = prop_bool(m, "fixed")
                .map_err(|e| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message })?
                .unwrap_or(false);
            out.insert(name(m).to_string(), fixed);
        }
    }
    Ok(out)
}

/// OpenSim's `Model::updateMarkerSet`: each new marker replaces the model's marker of the same
/// name (removed from its place) and is appended at the end.
pub fn update_marker_set(model: &mut Model, fixed: &mut HashMap<String, bool>, entries: &[MarkerSetEntry]) {
    for e in entries {
        model.markers.retain(|m| m.name != e.marker.name);
        model.markers.push(e.marker.clone());
        fixed.insert(e.marker.name.clone(), e.fixed);
    }
}
