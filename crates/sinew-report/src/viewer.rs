//! The 3-D view of a study's motion in the report (and standalone, `sinew view`): the engine's
//! view frames (`view_frames_<motion>.bin`, written by `sinew_design::view_frames`) and meshes
//! (`view_meshes.bin`) embedded as base64, drawn by the inlined WebGL renderer `assets/viewer.js`.
//! This module only checks the files' magic and length and writes HTML; it computes nothing.

use crate::html::esc;
use crate::{io_err, ReportError, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The renderer (hand-written WebGL, no libraries).
pub const VIEWER_JS: &str = include_str!("../assets/viewer.js");

const VIEWER_CSS: &str = ".sinew-viewer { border: 1px solid #d9d9d9; border-radius: 6px; padding: 10px; margin: 14px 0; }\n\
.sinew-viewer canvas { display: block; width: 100%; height: 560px; background: #f6f7f9; cursor: grab; }\n\
.sinew-viewer .sv-bar { display: flex; gap: 10px; align-items: center; margin-top: 6px; font-size: 0.9em; }\n\
.sinew-viewer .sv-slider { flex: 1; }\n\
.sinew-viewer .sv-status { color: #5a5a5a; font-size: 0.88em; margin-top: 4px; min-height: 1.2em; }\n";

/// Checks that `bytes` are a view blob with `magic` (8 bytes, header length, JSON header).
fn check_blob(bytes: &[u8], magic: &[u8; 8], path: &Path) -> Result<()> {
    let bad = |m: String| ReportError::Parse { path: path.to_path_buf(), message: m };
    if bytes.len() < 12 || &bytes[..8] != magic {
        return Err(bad(format!("not a sinew view file (expected it to start with {})", String::from_utf8_lossy(magic))));
    }
    let h = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
    if !h.is_multiple_of(4) || 12 + h > bytes.len() || !(bytes.len() - 12 - h).is_multiple_of(4) {
        return Err(bad(format!("header length {h} does not fit the file's {} bytes", bytes.len())));
    }
    serde_json::from_slice::<serde_json::Value>(&bytes[12..12 + h]).map_err(|e| bad(format!("header: {e}")))?;
    Ok(())
}

fn base64(bytes: &[u8]) -> String {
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

/// One viewer block: canvas, controls and the embedded data (checked first).
pub fn viewer_block(title: &str, frames: &[u8], frames_path: &Path, meshes: Option<(&[u8], &Path)>) -> Result<String> {
    check_blob(frames, b"SNWVIEW1", frames_path)?;
    if let Some((m, p)) = meshes {
        check_blob(m, b"SNWMESH1", p)?;
    }
    let mut h = String::new();
    let _ = writeln!(h, "<div class=\"sinew-viewer\" data-title=\"{}\">", esc(title));
    let _ = writeln!(h, "<canvas width=\"900\" height=\"560\" aria-label=\"3-D view of {}\"></canvas>", esc(title));
    let _ = writeln!(
        h,
        "<div class=\"sv-bar\"><button type=\"button\" class=\"sv-play\">Play</button><input type=\"range\" class=\"sv-slider\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"frame\"><select class=\"sv-scene\" aria-label=\"scene\"></select></div>"
    );
    let _ = writeln!(h, "<div class=\"sv-status\"></div>");
    let _ = writeln!(h, "<script type=\"application/octet-stream\" class=\"sv-frames\">{}</script>", base64(frames));
    if let Some((m, _)) = meshes {
        let _ = writeln!(h, "<script type=\"application/octet-stream\" class=\"sv-meshes\">{}</script>", base64(m));
    }
    let _ = writeln!(h, "</div>");
    Ok(h)
}

/// The renderer and its style (once per page, after the viewer blocks).
pub fn viewer_assets() -> String {
    format!("<style>{VIEWER_CSS}</style>\n<script>\n{VIEWER_JS}\n</script>\n")
}

/// The `view_frames_<motion>.bin` files of a study output folder, sorted, with their motions.
pub fn view_files(dir: &Path) -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_str()?.to_string();
            let motion = name.strip_prefix("view_frames_")?.strip_suffix(".bin")?.to_string();
            Some((motion, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// The report's 3-D view section (empty if the folder holds no view frames; a note if a file
/// is unreadable).
pub fn report_section(dir: &Path) -> String {
    let files = view_files(dir);
    if files.is_empty() {
        return String::new();
    }
    let mut h = String::from("<h2 id=\"view\">3-D view</h2>\n");
    h.push_str("<p class=\"meta\">The model over the motion as the engine evaluated it: bones between joint frames (dots: mass centres), meshes where given, muscles coloured by SO activation (blue 0 → red 1), wrap surfaces translucent, the device path coloured by tension (yellow slack → magenta at its peak) with its attachment points (cyan) and interface forces (green arrows). Drag to orbit, right-drag or shift-drag to pan, wheel to zoom; the menu toggles the best design and no device.</p>\n");
    let mesh_path = dir.join("view_meshes.bin");
    let meshes = std::fs::read(&mesh_path).ok();
    let mut any = false;
    for (motion, path) in files {
        let block =
            std::fs::read(&path).map_err(io_err(&path)).and_then(|b| viewer_block(&motion, &b, &path, meshes.as_deref().map(|m| (m, mesh_path.as_path()))));
        match block {
            Ok(b) => {
                let _ = writeln!(h, "<h3>Motion <code>{}</code></h3>", esc(&motion));
                h.push_str(&b);
                any = true;
            }
            Err(e) => {
                let _ = writeln!(h, "<div class=\"warn\">3-D view of <code>{}</code> not shown: {}</div>", esc(&motion), esc(&e.to_string()));
            }
        }
    }
    if any {
        h.push_str(&viewer_assets());
    }
    h
}

/// A standalone page with one viewer per `(title, frames)` (and the meshes), as `sinew view` writes.
pub fn standalone_html(title: &str, views: &[(String, Vec<u8>, PathBuf)], meshes: Option<(&[u8], &Path)>) -> Result<String> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sinew view: {}</title>\n<style>body {{ margin: 0; font-family: \"DejaVu Sans\", Arial, sans-serif; }} main {{ padding: 12px 20px; }} h1 {{ font-size: 1.3em; margin: 0.2em 0; }}</style>\n</head>\n<body>\n<main>\n<h1>{}</h1>\n",
        esc(title),
        esc(title)
    );
    for (t, b, p) in views {
        h.push_str(&viewer_block(t, b, p, meshes)?);
    }
    h.push_str(&viewer_assets());
    h.push_str("</main>\n</body>\n</html>\n");
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_a_file_that_is_not_a_view() {
        let e = viewer_block("m", b"not a view file at all", Path::new("x.bin"), None).unwrap_err().to_string();
        assert!(e.contains("x.bin") && e.contains("SNWVIEW1"), "{e}");
        let mut b = b"SNWVIEW1".to_vec();
        b.extend_from_slice(&1000u32.to_le_bytes());
        let e = viewer_block("m", &b, Path::new("y.bin"), None).unwrap_err().to_string();
        assert!(e.contains("y.bin") && e.contains("header length 1000"), "{e}");
    }

    #[test]
    fn base64_matches_known_text() {
        assert_eq!(base64(b"sinew"), "c2luZXc=");
        assert_eq!(base64(b"ab"), "YWI=");
        assert_eq!(base64(b"abc"), "YWJj");
    }
}
