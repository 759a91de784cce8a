//! A small reader of VTK PolyData (`.vtp`) meshes as OpenSim's Geometry files are written, and
//! of the `<Mesh>` geometry a model attaches to its bodies.
//!
//! Supported: `<Piece>` `<Points>` with one 3-component `Float32`/`Float64` `DataArray`, and
//! `<Polys>`/`<Strips>` `connectivity` + `offsets` (`Int32`/`Int64`/`UInt32`/`UInt64`), in
//! `format="ascii"`, `format="binary"` (base64, uncompressed, 32- or 64-bit size header) or
//! `format="appended"` (`<AppendedData encoding="base64">` or `"raw"`). Polygons are fanned into
//! triangles; strips into alternating triangles. Compressed files (`compressor=`) and big-endian
//! files are refused by name. `Verts`/`Lines` and point data (normals) are ignored: the viewer
//! shades flat.

use crate::math::spatial::{Transform, Vec3};
use std::path::{Path, PathBuf};

/// Why a `.vtp` file or a model's meshes could not be read.
#[derive(Debug, thiserror::Error)]
pub enum VtpError {
    /// The file could not be read.
    #[error("{}: cannot read file: {source}", path.display())]
    Io {
        /// File.
        path: PathBuf,
        /// OS error.
        source: std::io::Error,
    },
    /// The XML is not well formed.
    #[error("{}: malformed XML: {message}", path.display())]
    Xml {
        /// File.
        path: PathBuf,
        /// Parser message (line and column).
        message: String,
    },
    /// An element is missing, unsupported or inconsistent.
    #[error("{}:{line}: <{element}>: {message}", path.display())]
    Invalid {
        /// File.
        path: PathBuf,
        /// 1-based line of the element.
        line: u32,
        /// Element name.
        element: String,
        /// What is wrong.
        message: String,
    },
}

/// A triangle mesh in its file's frame (m, before the model's scale factors).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertices, m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A `<Mesh>` a model attaches to a body: file name, frame and scale.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRef {
    /// Body name (`ground` for the ground frame).
    pub body: String,
    /// `mesh_file` as written in the model.
    pub mesh_file: String,
    /// The mesh frame in the body frame (identity unless attached to a `PhysicalOffsetFrame`).
    pub frame_in_body: Transform,
    /// `scale_factors` (x, y, z), applied in the mesh frame.
    pub scale: Vec3,
}

struct Cx<'a> {
    path: &'a Path,
    doc: &'a roxmltree::Document<'a>,
}

impl Cx<'_> {
    fn err(&self, n: roxmltree::Node, message: impl Into<String>) -> VtpError {
        let line = self.doc.text_pos_at(n.range().start).row;
        VtpError::Invalid { path: self.path.to_path_buf(), line, element: n.tag_name().name().to_string(), message: message.into() }
    }
}

/// Reads a `.vtp` file.
pub fn read_vtp(path: &Path) -> Result<TriMesh, VtpError> {
    let bytes = std::fs::read(path).map_err(|source| VtpError::Io { path: path.to_path_buf(), source })?;
    parse_vtp(&bytes, path)
}

/// Parses `.vtp` bytes (`path` names the file in errors).
pub fn parse_vtp(bytes: &[u8], path: &Path) -> Result<TriMesh, VtpError> {
    // Raw appended data is not XML text: cut it off before parsing, keep its bytes.
    let (xml_bytes, raw) = split_raw_appended(bytes);
    let text = std::str::from_utf8(&xml_bytes).map_err(|e| VtpError::Xml { path: path.to_path_buf(), message: format!("not UTF-8: {e}") })?;
    let doc = roxmltree::Document::parse(text).map_err(|e| VtpError::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    let cx = Cx { path, doc: &doc };
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" {
        return Err(cx.err(root, "the root element is not <VTKFile>"));
    }
    if root.attribute("type") != Some("PolyData") {
        return Err(cx.err(root, format!("type '{}' is not PolyData", root.attribute("type").unwrap_or(""))));
    }
    if let Some(c) = root.attribute("compressor") {
        return Err(cx.err(root, format!("compressed data ({c}) is not supported; write the file uncompressed")));
    }
    if root.attribute("byte_order").is_some_and(|b| b != "LittleEndian") {
        return Err(cx.err(root, "big-endian data is not supported"));
    }
    let header64 = root.attribute("header_type") == Some("UInt64");
    let appended = root.children().find(|n| n.has_tag_name("AppendedData"));
    let app_data: Option<AppendedBlock> = match appended {
        None => None,
        Some(a) => match a.attribute("encoding").unwrap_or("raw") {
            "base64" => Some(AppendedBlock::Base64(a.text().unwrap_or("").trim_start().trim_start_matches('_').to_string())),
            "raw" => Some(AppendedBlock::Raw(raw.unwrap_or(&[]))),
            other => return Err(cx.err(a, format!("encoding '{other}' is not base64 or raw"))),
        },
    };
    let poly = root.children().find(|n| n.has_tag_name("PolyData")).ok_or_else(|| cx.err(root, "no <PolyData>"))?;
    let mut mesh = TriMesh::default();
    for piece in poly.children().filter(|n| n.has_tag_name("Piece")) {
        let npts: usize = piece.attribute("NumberOfPoints").and_then(|s| s.trim().parse().ok()).ok_or_else(|| cx.err(piece, "no NumberOfPoints"))?;
        let base = mesh.vertices.len() as u32;
        let points = piece.children().find(|n| n.has_tag_name("Points")).ok_or_else(|| cx.err(piece, "no <Points>"))?;
        let arr = points.children().find(|n| n.has_tag_name("DataArray")).ok_or_else(|| cx.err(points, "no <DataArray>"))?;
        let xyz = read_array(&cx, arr, header64, app_data.as_ref())?;
        if xyz.len() != 3 * npts {
            return Err(cx.err(arr, format!("{} values for {npts} points of 3 components", xyz.len())));
        }
        if let Some(v) = xyz.iter().find(|v| !v.is_finite()) {
            return Err(cx.err(arr, format!("non-finite coordinate {v}")));
        }
        mesh.vertices.extend(xyz.chunks(3).map(|c| [c[0], c[1], c[2]]));
        for (tag, strips) in [("Polys", false), ("Strips", true)] {
            let Some(cells) = piece.children().find(|n| n.has_tag_name(tag)) else { continue };
            let get = |name: &str| -> Result<Vec<f64>, VtpError> {
                let a = cells
                    .children()
                    .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
                    .ok_or_else(|| cx.err(cells, format!("no DataArray Name=\"{name}\"")))?;
                read_array(&cx, a, header64, app_data.as_ref())
            };
            let conn = get("connectivity")?;
            let offs = get("offsets")?;
            let mut start = 0usize;
            for &o in &offs {
                let end = o as usize;
                if o < 0.0 || end < start || end > conn.len() {
                    return Err(cx.err(cells, format!("offset {o} is outside the {} connectivity entries", conn.len())));
                }
                let ids = &conn[start..end];
                if let Some(i) = ids.iter().find(|i| **i < 0.0 || **i as usize >= npts) {
                    return Err(cx.err(cells, format!("point index {i} is not below NumberOfPoints {npts}")));
                }
                let id = |k: usize| base + ids[k] as u32;
                if ids.len() >= 3 {
                    for k in 1..ids.len() - 1 {
                        if strips {
                            let t = if (k - 1) % 2 == 0 { [id(k - 1), id(k), id(k + 1)] } else { [id(k), id(k - 1), id(k + 1)] };
                            mesh.triangles.push(t);
                        } else {
                            mesh.triangles.push([id(0), id(k), id(k + 1)]);
                        }
                    }
                }
                start = end;
            }
        }
    }
    Ok(mesh)
}

enum AppendedBlock<'a> {
    Base64(String),
    Raw(&'a [u8]),
}

/// Splits off raw appended data (after `<AppendedData encoding="raw">` and its `_` marker); the
/// XML part gets a closing tag so it still parses.
fn split_raw_appended(bytes: &[u8]) -> (std::borrow::Cow<'_, [u8]>, Option<&[u8]>) {
    use std::borrow::Cow;
    let needle = b"<AppendedData";
    let Some(at) = bytes.windows(needle.len()).position(|w| w == needle) else { return (Cow::Borrowed(bytes), None) };
    let tag_end = match bytes[at..].iter().position(|b| *b == b'>') {
        Some(e) => at + e,
        None => return (Cow::Borrowed(bytes), None),
    };
    let tag = String::from_utf8_lossy(&bytes[at..tag_end]);
    if tag.contains("base64") {
        return (Cow::Borrowed(bytes), None);
    }
    let Some(us) = bytes[tag_end..].iter().position(|b| *b == b'_') else { return (Cow::Borrowed(bytes), None) };
    // The XML up to the tag, closed again; the raw bytes after the `_` marker.
    let mut xml = bytes[..tag_end + 1].to_vec();
    xml.extend_from_slice(b"</AppendedData></VTKFile>");
    (Cow::Owned(xml), Some(&bytes[tag_end + us + 1..]))
}

fn b64_value(c: u8) -> Option<u32> {
    Some(match c {
        b'A'..=b'Z' => (c - b'A') as u32,
        b'a'..=b'z' => (c - b'a') as u32 + 26,
        b'0'..=b'9' => (c - b'0') as u32 + 52,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    })
}

/// Decodes base64 (whitespace ignored; `=` padding ends a block, as VTK writes each block
/// padded). Returns `None` on a character that is not base64.
pub fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut n) = (0u32, 0);
    for &c in s.as_bytes() {
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'=' {
            // Padding: flush the partial group and start a new block.
            if n == 2 {
                out.push((acc >> 4) as u8);
            } else if n == 3 {
                out.push((acc >> 10) as u8);
                out.push((acc >> 2) as u8);
            }
            acc = 0;
            n = 0;
            continue;
        }
        acc = (acc << 6) | b64_value(c)?;
        n += 1;
        if n == 4 {
            out.extend_from_slice(&[(acc >> 16) as u8, (acc >> 8) as u8, acc as u8]);
            acc = 0;
            n = 0;
        }
    }
    match n {
        0 => {}
        2 => out.push((acc >> 4) as u8),
        3 => {
            out.push((acc >> 10) as u8);
            out.push((acc >> 2) as u8);
        }
        _ => return None,
    }
    Some(out)
}

/// Encodes bytes as base64 (with `=` padding).
pub fn base64_encode(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let v = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        s.push(T[(v >> 18) as usize & 63] as char);
        s.push(T[(v >> 12) as usize & 63] as char);
        s.push(if c.len() > 1 { T[(v >> 6) as usize & 63] as char } else { '=' });
        s.push(if c.len() > 2 { T[v as usize & 63] as char } else { '=' });
    }
    s
}

fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "Float32" | "Int32" | "UInt32" => 4,
        "Float64" | "Int64" | "UInt64" => 8,
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        _ => return None,
    })
}

fn decode_le(t: &str, b: &[u8]) -> f64 {
    match t {
        "Float32" => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "Float64" => f64::from_le_bytes(b.try_into().unwrap_or([0; 8])),
        "Int32" => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "UInt32" => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "Int64" => i64::from_le_bytes(b.try_into().unwrap_or([0; 8])) as f64,
        "UInt64" => u64::from_le_bytes(b.try_into().unwrap_or([0; 8])) as f64,
        "Int8" => b[0] as i8 as f64,
        "UInt8" => b[0] as f64,
        "Int16" => i16::from_le_bytes([b[0], b[1]]) as f64,
        _ => u16::from_le_bytes([b[0], b[1]]) as f64,
    }
}

/// Values of one binary block: a size header (u32 or u64 bytes count) then the data.
fn binary_block(cx: &Cx, n: roxmltree::Node, t: &str, data: &[u8], header64: bool) -> Result<Vec<f64>, VtpError> {
    let hs = if header64 { 8 } else { 4 };
    if data.len() < hs {
        return Err(cx.err(n, "binary data shorter than its size header"));
    }
    let len = if header64 {
        u64::from_le_bytes(data[..8].try_into().unwrap_or([0; 8])) as usize
    } else {
        u32::from_le_bytes([data[0], data[1], data[2], data[3]]) as usize
    };
    let size = type_size(t).ok_or_else(|| cx.err(n, format!("type '{t}' is not supported")))?;
    if data.len() < hs + len || len % size != 0 {
        return Err(cx.err(n, format!("binary block of {len} bytes does not fit the {} bytes given or {t}", data.len() - hs)));
    }
    Ok(data[hs..hs + len].chunks(size).map(|c| decode_le(t, c)).collect())
}

fn read_array(cx: &Cx, n: roxmltree::Node, header64: bool, app: Option<&AppendedBlock>) -> Result<Vec<f64>, VtpError> {
    let t = n.attribute("type").ok_or_else(|| cx.err(n, "DataArray without type"))?;
    type_size(t).ok_or_else(|| cx.err(n, format!("type '{t}' is not supported")))?;
    match n.attribute("format").unwrap_or("ascii") {
        "ascii" => n.text().unwrap_or("").split_ascii_whitespace().map(|w| w.parse::<f64>().map_err(|_| cx.err(n, format!("'{w}' is not a number")))).collect(),
        "binary" => {
            let bytes = base64_decode(n.text().unwrap_or("")).ok_or_else(|| cx.err(n, "binary data is not base64"))?;
            binary_block(cx, n, t, &bytes, header64)
        }
        "appended" => {
            let off: usize = n.attribute("offset").and_then(|o| o.trim().parse().ok()).ok_or_else(|| cx.err(n, "appended DataArray without offset"))?;
            match app {
                None => Err(cx.err(n, "appended DataArray but no <AppendedData>")),
                Some(AppendedBlock::Raw(raw)) => {
                    let d = raw.get(off..).ok_or_else(|| cx.err(n, format!("offset {off} is past the {} appended bytes", raw.len())))?;
                    binary_block(cx, n, t, d, header64)
                }
                Some(AppendedBlock::Base64(s)) => {
                    // The offset counts base64 characters; each block is encoded on its own.
                    let d = s.get(off..).ok_or_else(|| cx.err(n, format!("offset {off} is past the {} appended characters", s.len())))?;
                    let hs: usize = if header64 { 8 } else { 4 };
                    let head_chars = hs.div_ceil(3) * 4;
                    let head = base64_decode(d.get(..head_chars).unwrap_or("")).ok_or_else(|| cx.err(n, "appended data is not base64"))?;
                    let len = if head.len() < hs {
                        return Err(cx.err(n, "appended data shorter than its size header"));
                    } else if header64 {
                        u64::from_le_bytes(head[..8].try_into().unwrap_or([0; 8])) as usize
                    } else {
                        u32::from_le_bytes([head[0], head[1], head[2], head[3]]) as usize
                    };
                    // VTK encodes header and data as one stream or as two blocks; try both.
                    let joint_chars = (hs + len).div_ceil(3) * 4;
                    if let Some(b) = d.get(..joint_chars).and_then(base64_decode).filter(|b| b.len() >= hs + len) {
                        if let Ok(v) = binary_block(cx, n, t, &b, header64) {
                            return Ok(v);
                        }
                    }
                    let data_chars = len.div_ceil(3) * 4;
                    let body = d.get(head_chars..head_chars + data_chars).and_then(base64_decode).ok_or_else(|| cx.err(n, "appended data is not base64"))?;
                    let mut b = head[..hs].to_vec();
                    b.extend_from_slice(&body);
                    binary_block(cx, n, t, &b, header64)
                }
            }
        }
        other => Err(cx.err(n, format!("format '{other}' is not ascii, binary or appended"))),
    }
}

fn parse_vec3(cx: &Cx, n: roxmltree::Node, child: &str, default: Vec3) -> Result<Vec3, VtpError> {
    let Some(c) = n.children().find(|c| c.has_tag_name(child)) else { return Ok(default) };
    let v: Vec<f64> =
        c.text().unwrap_or("").split_ascii_whitespace().map(|w| w.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| cx.err(c, "not numbers"))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(cx.err(c, format!("expected 3 finite numbers, got {v:?}")));
    }
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// The `<Mesh>` geometry of a model file (OpenSim 4 layout: `<attached_geometry>` of a `Body`,
/// the `Ground` or a `PhysicalOffsetFrame` in a body's `<components>`).
pub fn model_meshes(osim: &Path) -> Result<Vec<MeshRef>, VtpError> {
    let text = std::fs::read_to_string(osim).map_err(|source| VtpError::Io { path: osim.to_path_buf(), source })?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| VtpError::Xml { path: osim.to_path_buf(), message: e.to_string() })?;
    let cx = Cx { path: osim, doc: &doc };
    let mut out = Vec::new();
    for mesh in doc.descendants().filter(|n| n.has_tag_name("Mesh")) {
        let Some(file) = mesh.children().find(|c| c.has_tag_name("mesh_file")).and_then(|c| c.text()).map(str::trim).filter(|s| !s.is_empty()) else {
            continue;
        };
        let scale = parse_vec3(&cx, mesh, "scale_factors", Vec3::new(1.0, 1.0, 1.0))?;
        // The frame the geometry is attached to: the element holding <attached_geometry>.
        let Some(frame) = mesh.parent().and_then(|p| p.parent()).filter(|f| f.is_element()) else { continue };
        let (body, frame_in_body) = match frame.tag_name().name() {
            "Body" => (frame.attribute("name").unwrap_or("").to_string(), Transform::identity()),
            "Ground" => ("ground".to_string(), Transform::identity()),
            "PhysicalOffsetFrame" => {
                let t = parse_vec3(&cx, frame, "translation", Vec3::zeros())?;
                let r = parse_vec3(&cx, frame, "orientation", Vec3::zeros())?;
                let parent = frame.children().find(|c| c.has_tag_name("socket_parent")).and_then(|c| c.text()).unwrap_or("..").trim();
                let named = parent.rsplit('/').next().unwrap_or("");
                let body = if named.is_empty() || named == ".." {
                    frame.ancestors().find(|a| a.has_tag_name("Body") || a.has_tag_name("Ground")).map(|b| b.attribute("name").unwrap_or("ground").to_string())
                } else {
                    Some(named.to_string())
                };
                match body {
                    Some(b) => (b, Transform::from_xyz_euler(r, t)),
                    None => return Err(cx.err(frame, format!("cannot tell the body of offset frame parent '{parent}'"))),
                }
            }
            other => return Err(cx.err(mesh, format!("<Mesh> attached to a <{other}> is not supported (Body, Ground or PhysicalOffsetFrame)"))),
        };
        out.push(MeshRef { body, mesh_file: file.to_string(), frame_in_body, scale });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip() {
        for n in 0..10 {
            let b: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            assert_eq!(base64_decode(&base64_encode(&b)).unwrap(), b);
        }
        assert!(base64_decode("ab!c").is_none());
    }
}
