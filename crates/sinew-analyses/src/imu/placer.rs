//! The IMU Placer as OpenSim 4.6's `IMUPlacer::run` calibrates:
//!
//! 1. Every quaternion of the calibration file is rotated by `sensor_to_opensim_rotations`
//!    (space-fixed XYZ), so that the data's up axis is OpenSim's Y.
//! 2. Heading correction (when both `base_imu_label` and `base_heading_axis` are given): the base
//!    IMU's heading axis (`±x|y|z` of its frame, first row) is compared with the X axis, in
//!    ground at the model's default pose, of the base segment (the child body of the first joint
//!    whose parent is ground). The angle between them (`acos` of the dot product of the two 3D
//!    vectors, not of their horizontal projections: 4.6's formula), negative when
//!    `(x_base × heading)·Y > 0`, is a rotation about ground Y applied to all data.
//! 3. Calibration at the first row's time with the model at its default pose: for each column
//!    `<body>_imu` (the prefix before the last `_imu`) naming a body, the IMU frame's rotation in
//!    the body is `R_body,imu = R_G,body^T R_G,imu`. A new frame `<body>_imu` is placed at the
//!    body's mass center (4.6 does this) and owned by the body; an existing
//!    `PhysicalOffsetFrame` of that name keeps its translation and gets the new rotation.
//!    Columns naming no body are skipped with a warning (as 4.6 skips them silently); no column
//!    at all naming a body is an error.
//!
//! The calibrated model is the source document with the frames inserted (a `<components>` list
//! in each body, and an `IMU` component per new frame in the model's `<components>`, as 4.6
//! writes them); nothing else of the document changes. Deviation from 4.6: 4.6 assembles the
//! default pose when the model has constraints; sinew uses the default coordinate values as
//! they are (the same pose whenever they satisfy the constraints, as in the OpenSense models).

use super::setup::ImuPlacerSetup;
use super::{rotate_orientations, space_fixed_xyz, ImuError};
use sinew_kinematics::{forward::KinematicsData, tree::Tree};
use sinew_model::ids::BodyId;
use sinew_model::io::orientations::{quat_to_rotation, Orientations};
use sinew_model::io::osim::NamedFrame;
use sinew_model::math::spatial::{rot_y, to_body_fixed_xyz, Mat3, Vec3};
use sinew_model::Model;
use std::path::Path;

/// One calibrated IMU frame.
#[derive(Clone, Debug)]
pub struct ImuFrame {
    /// Frame name (the data column, e.g. `pelvis_imu`).
    pub name: String,
    /// Body it is fixed to.
    pub body: BodyId,
    /// `R_body,imu`: the IMU frame's orientation in the body frame.
    pub rotation: Mat3,
    /// Origin in the body frame, m (the body's mass center for a new frame).
    pub translation_m: Vec3,
    /// The model already had a `PhysicalOffsetFrame` of this name (its rotation is replaced).
    pub existed: bool,
}

/// The IMU Placer's result.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// Calibrated frames, in the data's column order.
    pub frames: Vec<ImuFrame>,
    /// Heading correction applied about ground Y, rad (`None`: none requested).
    pub heading_rad: Option<f64>,
    /// Time of the calibration row, s.
    pub time_s: f64,
    /// Columns skipped and settings without effect, for the user.
    pub warnings: Vec<String>,
}

/// Heading axis of the base IMU: `(axis index, sign)`.
fn heading_axis(setup: &ImuPlacerSetup) -> Result<(usize, f64), ImuError> {
    let a = setup.base_heading_axis.trim().to_ascii_lowercase();
    let (sign, rest) = match a.strip_prefix('-') {
        Some(r) => (-1.0, r),
        None => (1.0, a.strip_prefix('+').unwrap_or(&a)),
    };
    let axis = match rest {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => {
            return Err(ImuError::Invalid {
                path: setup.file.clone(),
                message: format!(
                    "line {}: {}: base_heading_axis '{}' is not one of x, -x, y, -y, z, -z",
                    setup.base_heading_axis_at.0, setup.base_heading_axis_at.1, setup.base_heading_axis
                ),
            })
        }
    };
    Ok((axis, sign))
}

/// Runs the IMU Placer on `model` (with its named frames from
/// [`sinew_model::io::osim::load_osim_with_frames`]) and the calibration orientations.
pub fn calibrate(model: &Model, frames: &[NamedFrame], setup: &ImuPlacerSetup, data: &Orientations) -> Result<Calibration, ImuError> {
    let mut data = data.clone();
    let mut warnings = Vec::new();
    rotate_orientations(&mut data, &space_fixed_xyz(&setup.sensor_to_opensim_rad));

    // The model at its default pose.
    let tree = Tree::new(model);
    let mut kin = KinematicsData::new(&tree);
    kin.update_positions(&tree, &model.default_q());
    let r_gb = |b: BodyId| kin.node_pose[tree.node_of(b).idx()].rotation;

    let heading_requested = !setup.base_heading_axis.trim().is_empty() && !setup.base_imu_label.trim().is_empty();
    let mut heading_rad = None;
    if heading_requested {
        let (axis, sign) = heading_axis(setup)?;
        let label = setup.base_imu_label.trim();
        let col = data.column_index(label).ok_or_else(|| ImuError::Invalid {
            path: data.path.clone(),
            message: format!(
                "the base IMU '{label}' (base_imu_label of {}) is not a column of this file (columns: {})",
                setup.file.display(),
                data.labels.join(", ")
            ),
        })?;
        let q = data.quaternions[0][col].ok_or_else(|| ImuError::Data {
            path: data.path.clone(),
            line: data.lines[0],
            message: format!("row 1, column '{label}': the base IMU's orientation is NaN, so no heading correction can be computed"),
        })?;
        let heading = quat_to_rotation(&q).column(axis) * sign;
        let base = model.joints.iter().filter(|j| j.parent == BodyId(0)).min_by_key(|j| j.set_index).ok_or_else(|| ImuError::Invalid {
            path: model.source.clone().unwrap_or_default(),
            message: "no joint has ground as parent: no base segment for heading correction".into(),
        })?;
        let x_base = r_gb(base.child).column(0).into_owned();
        let mut angle = heading.dot(&x_base).clamp(-1.0, 1.0).acos();
        if x_base.cross(&heading).y > 0.0 {
            angle = -angle;
        }
        rotate_orientations(&mut data, &rot_y(angle));
        heading_rad = Some(angle);
    } else if !setup.base_heading_axis.trim().is_empty() || !setup.base_imu_label.trim().is_empty() {
        warnings.push(format!(
            "{}: no heading correction: it needs both base_imu_label and base_heading_axis (only one is given; OpenSim 4.6 then applies none either)",
            setup.file.display()
        ));
    }

    let mut out = Vec::new();
    for (col, label) in data.labels.iter().enumerate() {
        let Some(ix) = label.rfind("_imu") else {
            warnings.push(format!("{}: column '{label}' is not named <body>_imu; skipped (as OpenSim 4.6 skips it)", data.path.display()));
            continue;
        };
        let body_name = &label[..ix];
        let Some(frame) = frames.iter().find(|f| f.name == body_name) else {
            warnings
                .push(format!("{}: column '{label}': the model has no body '{body_name}'; this IMU is skipped (as OpenSim 4.6 skips it)", data.path.display()));
            continue;
        };
        if frame.path != "/ground" && !frame.path.starts_with("/bodyset/") || frame.path.matches('/').count() > 2 {
            warnings.push(format!(
                "{}: column '{label}': '{body_name}' is a frame, not a body; sinew places IMUs on bodies only, so it is skipped",
                data.path.display()
            ));
            continue;
        }
        let q = data.quaternions[0][col].ok_or_else(|| ImuError::Data {
            path: data.path.clone(),
            line: data.lines[0],
            message: format!("row 1 (time {} s), column '{label}': the calibration orientation is NaN", data.time_s[0]),
        })?;
        let rotation = r_gb(frame.body).transpose() * quat_to_rotation(&q);
        let existing = frames.iter().find(|f| f.name == *label && f.path.matches('/').count() > 2);
        let translation_m = match existing {
            Some(f) => f.in_body.translation_m,
            None => model.bodies[frame.body.0 as usize].mass_center_m,
        };
        out.push(ImuFrame { name: label.clone(), body: frame.body, rotation, translation_m, existed: existing.is_some() });
    }
    if out.is_empty() {
        return Err(ImuError::Invalid {
            path: data.path.clone(),
            message: format!("no column names a model body: columns must be named <body>_imu (columns: {})", data.labels.join(", ")),
        });
    }
    Ok(Calibration { frames: out, heading_rad, time_s: data.time_s[0], warnings })
}

/// Formats a number as C++'s `%.17g` would round-trip it (shortest exact representation).
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The calibrated model document: `source` (the `.osim` text the model was read from) with each
/// calibrated frame inserted into its body (or its existing frame's orientation replaced) and an
/// `IMU` component per new frame. `source_path` names the file in errors.
pub fn calibrated_model_text(source: &str, source_path: &Path, model: &Model, cal: &Calibration) -> Result<String, ImuError> {
    let invalid = |message: String| ImuError::Invalid { path: source_path.to_path_buf(), message };
    let doc = sinew_model::io::osim::xml::parse_document(source).map_err(|e| invalid(format!("malformed XML: {e}")))?;
    let model_node = doc.descendants().find(|n| n.has_tag_name("Model")).ok_or_else(|| invalid("no <Model> element".into()))?;
    // (byte offset, text to insert) or (range, replacement).
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    let indent = |n: roxmltree::Node| -> String {
        let start = n.range().start;
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        source[line_start..start].chars().take_while(|c| c.is_whitespace()).collect()
    };
    for f in cal.frames.iter().filter(|f| f.existed) {
        let node = doc
            .descendants()
            .find(|n| n.has_tag_name("PhysicalOffsetFrame") && n.attribute("name") == Some(f.name.as_str()))
            .ok_or_else(|| invalid(format!("PhysicalOffsetFrame '{}' not found", f.name)))?;
        let e = to_body_fixed_xyz(&f.rotation);
        let value = format!("{} {} {}", num(e.x), num(e.y), num(e.z));
        match node.children().find(|c| c.has_tag_name("orientation")) {
            Some(o) => {
                let t = o.first_child().filter(|c| c.is_text());
                match t {
                    Some(t) => edits.push((t.range(), value)),
                    None => edits.push((o.range(), format!("<orientation>{value}</orientation>"))),
                }
            }
            None => {
                let close = node.range().end - format!("</{}>", node.tag_name().name()).len();
                edits.push((close..close, format!("\t<orientation>{value}</orientation>\n{}", indent(node))));
            }
        }
    }
    let bodies: Vec<roxmltree::Node> = model_node
        .children()
        .filter(|n| n.has_tag_name("BodySet"))
        .flat_map(|s| s.children().filter(|n| n.has_tag_name("objects")))
        .flat_map(|o| o.children().filter(|n| n.has_tag_name("Body")))
        .collect();
    for (bi, body) in model.bodies.iter().enumerate() {
        let new: Vec<&ImuFrame> = cal.frames.iter().filter(|f| !f.existed && f.body.0 as usize == bi).collect();
        if new.is_empty() {
            continue;
        }
        let node = if bi == 0 {
            model_node.children().find(|n| n.has_tag_name("Ground"))
        } else {
            bodies.iter().copied().find(|n| n.attribute("name") == Some(body.name.as_str()))
        }
        .ok_or_else(|| invalid(format!("body '{}' not found in the document", body.name)))?;
        let ind = indent(node);
        let mut frames_text = String::new();
        for f in &new {
            let e = to_body_fixed_xyz(&f.rotation);
            let t = f.translation_m;
            frames_text.push_str(&format!(
                "{ind}\t\t<PhysicalOffsetFrame name=\"{}\">\n{ind}\t\t\t<FrameGeometry name=\"frame_geometry\">\n{ind}\t\t\t\t<socket_frame>..</socket_frame>\n{ind}\t\t\t\t<scale_factors>0.20000000000000001 0.20000000000000001 0.20000000000000001</scale_factors>\n{ind}\t\t\t</FrameGeometry>\n{ind}\t\t\t<socket_parent>..</socket_parent>\n{ind}\t\t\t<translation>{} {} {}</translation>\n{ind}\t\t\t<orientation>{} {} {}</orientation>\n{ind}\t\t</PhysicalOffsetFrame>\n",
                f.name,
                num(t.x),
                num(t.y),
                num(t.z),
                num(e.x),
                num(e.y),
                num(e.z)
            ));
        }
        edits.push(insert_into_list(source, node, "components", &ind, &frames_text)?);
    }
    let imus: Vec<&ImuFrame> = cal.frames.iter().filter(|f| !f.existed).collect();
    if !imus.is_empty() {
        let ind = indent(model_node);
        let mut t = String::new();
        for f in imus {
            let owner = if f.body.0 == 0 { "/ground".to_string() } else { format!("/bodyset/{}", model.bodies[f.body.0 as usize].name) };
            t.push_str(&format!("{ind}\t\t<IMU name=\"{}\">\n{ind}\t\t\t<socket_frame>{owner}/{}</socket_frame>\n{ind}\t\t</IMU>\n", f.name, f.name));
        }
        edits.push(insert_into_list(source, model_node, "components", &ind, &t)?);
    }
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut text = source.to_string();
    for (range, s) in edits {
        text.replace_range(range, &s);
    }
    Ok(text)
}

/// Inserts `items` (whole lines) at the end of the `<list>` child of `node`, creating the list
/// right after the start tag of `node` if it has none.
fn insert_into_list(source: &str, node: roxmltree::Node, list: &str, ind: &str, items: &str) -> Result<(std::ops::Range<usize>, String), ImuError> {
    if let Some(l) = node.children().find(|c| c.has_tag_name(list)) {
        let close = format!("</{list}>");
        let r = l.range();
        if source[r.clone()].ends_with(&close) {
            // Before the closing tag's line indentation.
            let end = r.end - close.len();
            let line_start = source[..end].rfind('\n').map_or(end, |i| i + 1);
            let at = if source[line_start..end].trim().is_empty() { line_start } else { end };
            let prefix = if at == end { "\n" } else { "" };
            return Ok((at..at, format!("{prefix}{items}")));
        }
        // An empty `<list/>`.
        return Ok((r, format!("<{list}>\n{items}{ind}\t</{list}>")));
    }
    // After the start tag.
    let start = node.range().start;
    let gt = source[start..].find('>').map(|i| start + i + 1).unwrap_or(start);
    Ok((gt..gt, format!("\n{ind}\t<{list}>\n{items}{ind}\t</{list}>")))
}

/// What [`run_setup`] did.
#[derive(Clone, Debug)]
pub struct PlacerRun {
    /// The calibration.
    pub calibration: Calibration,
    /// The model calibrated.
    pub model_file: std::path::PathBuf,
    /// The calibrated model written.
    pub output_model_file: std::path::PathBuf,
}

/// The calibrated model's default name: `<model stem>_calibrated.osim` in the setup's folder
/// (OpenSim 4.6 writes no model when `output_model_file` is empty; sinew always writes one).
pub fn default_output_model(setup: &ImuPlacerSetup, model_file: &Path) -> std::path::PathBuf {
    let stem = model_file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into());
    setup.file.parent().unwrap_or(Path::new("")).join(format!("{stem}_calibrated.osim"))
}

/// Runs an `<IMUPlacer>` setup: `model_file` (or the setup's), calibration, and the calibrated
/// model written to `output_model_file` (or the setup's, or [`default_output_model`]).
pub fn run_setup(setup: &ImuPlacerSetup, model_file: Option<&Path>, output_model_file: Option<&Path>) -> Result<PlacerRun, ImuError> {
    let model_file = model_file.map(Path::to_path_buf).or_else(|| setup.model_file.clone()).ok_or_else(|| ImuError::Invalid {
        path: setup.file.clone(),
        message: "<IMUPlacer> has no model_file (OpenSim's tutorial sets it from a script): name the model to calibrate".into(),
    })?;
    let (model, frames) = sinew_model::io::osim::load_osim_with_frames(&model_file)?;
    let data = Orientations::read(&setup.orientation_file)?;
    let calibration = calibrate(&model, &frames, setup, &data)?;
    let source = std::fs::read_to_string(&model_file).map_err(|source| sinew_model::Error::Io { path: model_file.clone(), source })?;
    let text = calibrated_model_text(&source, &model_file, &model, &calibration)?;
    let out = output_model_file.map(Path::to_path_buf).or_else(|| setup.output_model_file.clone()).unwrap_or_else(|| default_output_model(setup, &model_file));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ImuError::Write { path: dir.to_path_buf(), source })?;
    }
    std::fs::write(&out, text).map_err(|source| ImuError::Write { path: out.clone(), source })?;
    Ok(PlacerRun { calibration, model_file, output_model_file: out })
}
