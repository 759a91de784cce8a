//! Resolution of frame references (4.x socket paths, old body names) to a body and
//! the frame's pose in that body.

use super::xml::{child, elements, err, name, prop_vec3, XResult};
use crate::ids::BodyId;
use crate::math::spatial::{Transform, Vec3};
use roxmltree::Node;
use std::collections::HashMap;

/// A frame resolved to its body: `X_body,frame`.
#[derive(Clone, Copy, Debug)]
pub struct FrameRef {
    /// Body the frame is fixed to.
    pub body: BodyId,
    /// Pose of the frame in the body frame.
    pub in_body: Transform,
}

#[derive(Clone, Debug)]
enum Entry {
    Body(BodyId),
    Offset { parent: String, transform: Transform },
}

/// Registry of every frame of a model by absolute component path.
#[derive(Default, Debug)]
pub struct Frames {
    entries: HashMap<String, Entry>,
    body_names: HashMap<String, BodyId>,
    /// Every `PhysicalOffsetFrame` registered: (document position, absolute path).
    offset_order: Vec<(usize, String)>,
}

/// Joins a relative component path to an owner path and normalizes `.` and `..`.
pub fn join_path(owner: &str, rel: &str) -> String {
    let mut parts: Vec<&str> = if rel.starts_with('/') { Vec::new() } else { owner.split('/').filter(|s| !s.is_empty()).collect() };
    for seg in rel.split('/').filter(|s| !s.is_empty()) {
        match seg {
            "." => {}
            ".." => {
                parts.pop();
            }
            s => parts.push(s),
        }
    }
    format!("/{}", parts.join("/"))
}

impl Frames {
    /// Registers a body under `/bodyset/<name>` (or `/ground`) and its bare name.
    pub fn add_body(&mut self, path: &str, body_name: &str, id: BodyId) {
        self.entries.insert(path.to_string(), Entry::Body(id));
        self.body_names.insert(body_name.to_string(), id);
    }

    /// Registers a `PhysicalOffsetFrame` element owned by the component at `owner_path`.
    pub fn add_offset_frame(&mut self, owner_path: &str, node: Node) -> XResult<String> {
        let path = join_path(owner_path, name(node));
        let parent_rel = super::xml::socket_text(node, "parent").map(str::to_string).ok_or_else(|| err(node, "PhysicalOffsetFrame without socket_parent"))?;
        // A socket path is relative to the component owning the socket: the frame itself
        // (`..` is the frame's owner, as OpenSense's calibrated `<body>_imu` frames write it).
        let parent = join_path(&path, &parent_rel);
        let t = prop_vec3(node, "translation")?.unwrap_or_else(Vec3::zeros);
        let o = prop_vec3(node, "orientation")?.unwrap_or_else(Vec3::zeros);
        self.entries.insert(path.clone(), Entry::Offset { parent, transform: Transform::from_xyz_euler(o, t) });
        self.offset_order.push((node.range().start, path.clone()));
        Ok(path)
    }

    /// Registers every `PhysicalOffsetFrame` in `<frames>` or `<components>` of `node`.
    pub fn add_owned_frames(&mut self, owner_path: &str, node: Node) -> XResult<()> {
        for list in ["frames", "components"] {
            if let Some(l) = child(node, list) {
                for f in elements(l) {
                    if f.tag_name().name() == "PhysicalOffsetFrame" {
                        self.add_offset_frame(owner_path, f)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Resolves an absolute path.
    pub fn resolve_abs(&self, path: &str) -> Option<FrameRef> {
        self.resolve_depth(path, 0)
    }

    fn resolve_depth(&self, path: &str, depth: usize) -> Option<FrameRef> {
        if depth > 64 {
            return None;
        }
        match self.entries.get(path)? {
            Entry::Body(b) => Some(FrameRef { body: *b, in_body: Transform::identity() }),
            Entry::Offset { parent, transform } => {
                let p = self.resolve_depth(parent, depth + 1)?;
                Some(FrameRef { body: p.body, in_body: p.in_body.compose(transform) })
            }
        }
    }

    /// Resolves a socket value relative to its owner; falls back to a bare body name
    /// and to a unique frame with that last path segment.
    pub fn resolve(&self, owner_path: &str, value: &str) -> Option<FrameRef> {
        let value = value.trim();
        if let Some(f) = self.resolve_abs(&join_path(owner_path, value)) {
            return Some(f);
        }
        if let Some(f) = self.resolve_abs(&join_path("/", value)) {
            return Some(f);
        }
        let last = value.rsplit('/').next().unwrap_or(value);
        if let Some(b) = self.body_names.get(last) {
            return Some(FrameRef { body: *b, in_body: Transform::identity() });
        }
        let mut hits = self.entries.keys().filter(|k| k.rsplit('/').next() == Some(last));
        match (hits.next(), hits.next()) {
            (Some(k), None) => self.resolve_abs(k),
            _ => None,
        }
    }

    /// Every `PhysicalOffsetFrame` that resolves to a body: (document position, absolute path,
    /// the frame in its body), in document order.
    pub fn offset_frames(&self) -> Vec<(usize, String, FrameRef)> {
        let mut v: Vec<(usize, String, FrameRef)> = self.offset_order.iter().filter_map(|(pos, p)| Some((*pos, p.clone(), self.resolve_abs(p)?))).collect();
        v.sort_by_key(|e| e.0);
        v
    }

    /// Body id by bare name.
    pub fn body_by_name(&self, name: &str) -> Option<BodyId> {
        self.body_names.get(name.trim()).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::join_path;

    #[test]
    fn joins_relative_paths() {
        assert_eq!(join_path("/jointset/hip", "pelvis_offset"), "/jointset/hip/pelvis_offset");
        assert_eq!(join_path("/jointset/hip", "../../bodyset/pelvis"), "/bodyset/pelvis");
        assert_eq!(join_path("/x/y", "/ground"), "/ground");
    }
}
