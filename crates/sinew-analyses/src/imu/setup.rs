//! `<IMUPlacer>` and `<IMUInverseKinematicsTool>` setup files (OpenSim 4.6 properties), parsed
//! into plain settings. Relative file names are resolved against the setup file's folder, as the
//! other sinew tools do (OpenSim 4.6's OpenSense classes open them relative to the working
//! directory; the tutorial runs from the setup's folder, where both agree).
//!
//! Properties 4.6 reads but ignores are accepted with a note: the IK tool's `accuracy` (4.6
//! solves at a fixed 1e-4) and `constraint_weight` (4.6 always enforces the constraints
//! exactly). Unknown elements are errors naming the element and line.

use crate::setup_xml::{boolean, file_value, line_of, resolve, text, unknown};
use roxmltree::Node;
use sinew_model::io::osim::xml::{describe, elements, err, parse_f64, XmlErr};
use sinew_model::math::spatial::Vec3;
use std::path::{Path, PathBuf};

/// `<IMUPlacer>` settings.
#[derive(Clone, Debug)]
pub struct ImuPlacerSetup {
    /// The setup file.
    pub file: PathBuf,
    /// `model_file`, resolved (`None`: not given; the command line must name the model).
    pub model_file: Option<PathBuf>,
    /// `base_imu_label` (empty: no heading correction).
    pub base_imu_label: String,
    /// `base_heading_axis` as written (`x`, `-x`, `y`, `-y`, `z`, `-z`; empty: no heading correction).
    pub base_heading_axis: String,
    /// Where `base_heading_axis` is (line, element), for errors.
    pub base_heading_axis_at: (u32, String),
    /// `sensor_to_opensim_rotations`: space-fixed XYZ angles from IMU space to OpenSim, rad.
    pub sensor_to_opensim_rad: Vec3,
    /// `orientation_file_for_calibration`, resolved.
    pub orientation_file: PathBuf,
    /// `output_model_file`, resolved (`None`: OpenSim writes no model).
    pub output_model_file: Option<PathBuf>,
    /// Elements accepted without effect, for the user.
    pub notes: Vec<String>,
}

/// `<IMUInverseKinematicsTool>` settings.
#[derive(Clone, Debug)]
pub struct ImuIkSetup {
    /// The setup file.
    pub file: PathBuf,
    /// `model_file`, resolved (`None`: not given; the command line must name the model).
    pub model_file: Option<PathBuf>,
    /// `results_directory`, resolved (default: the folder of `output_motion_file` as 4.6 takes
    /// it, else the setup's folder).
    pub results_directory: PathBuf,
    /// `time_range`, s (default -inf..inf: every row).
    pub time_range_s: (f64, f64),
    /// `output_motion_file` as written (a file name; `None`: `ik_<orientations file name>`).
    pub output_motion_file: Option<String>,
    /// `report_errors` (default true): write `<output_motion_file>_orientationErrors.sto`.
    pub report_errors: bool,
    /// `sensor_to_opensim_rotations`: space-fixed XYZ angles from IMU space to OpenSim, rad.
    pub sensor_to_opensim_rad: Vec3,
    /// `orientations_file`, resolved.
    pub orientations_file: PathBuf,
    /// `orientation_weights`: (IMU name, weight) pairs; unlisted IMUs weigh 1.
    pub orientation_weights: Vec<(String, f64)>,
    /// Elements accepted without effect (ignored by 4.6), for the user.
    pub notes: Vec<String>,
}

fn vec3(n: Node) -> Result<Vec3, XmlErr> {
    let v: Vec<f64> = text(n)
        .split_whitespace()
        .map(|t| parse_f64(t).filter(|x| x.is_finite()).ok_or_else(|| err(n, format!("'{t}' is not a finite number"))))
        .collect::<Result<_, _>>()?;
    if v.len() != 3 {
        return Err(err(n, format!("expected 3 angles (rad), found {}", v.len())));
    }
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// Parses an `<IMUPlacer>` element of `path` (relative files from `dir`).
pub fn parse_placer(tool: Node, path: &Path, dir: &Path) -> Result<ImuPlacerSetup, XmlErr> {
    let mut s = ImuPlacerSetup {
        file: path.to_path_buf(),
        model_file: None,
        base_imu_label: String::new(),
        base_heading_axis: String::new(),
        base_heading_axis_at: (line_of(tool), describe(tool)),
        sensor_to_opensim_rad: Vec3::zeros(),
        orientation_file: PathBuf::new(),
        output_model_file: None,
        notes: Vec::new(),
    };
    let mut orient = None;
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => s.model_file = file_value(c).map(|v| resolve(dir, &v)),
            "base_imu_label" => s.base_imu_label = text(c).to_string(),
            "base_heading_axis" => {
                s.base_heading_axis = text(c).to_string();
                s.base_heading_axis_at = (line_of(c), describe(c));
            }
            "sensor_to_opensim_rotations" => s.sensor_to_opensim_rad = vec3(c)?,
            "orientation_file_for_calibration" => orient = file_value(c),
            "output_model_file" => s.output_model_file = file_value(c).map(|v| resolve(dir, &v)),
            _ => return Err(unknown(c, "IMUPlacer")),
        }
    }
    s.orientation_file = resolve(dir, &orient.ok_or_else(|| err(tool, "no orientation_file_for_calibration given"))?);
    Ok(s)
}

/// Parses an `<IMUInverseKinematicsTool>` element of `path` (relative files from `dir`).
pub fn parse_ik(tool: Node, path: &Path, dir: &Path) -> Result<ImuIkSetup, XmlErr> {
    let mut s = ImuIkSetup {
        file: path.to_path_buf(),
        model_file: None,
        results_directory: dir.to_path_buf(),
        time_range_s: (f64::NEG_INFINITY, f64::INFINITY),
        output_motion_file: None,
        report_errors: true,
        sensor_to_opensim_rad: Vec3::zeros(),
        orientations_file: PathBuf::new(),
        orientation_weights: Vec::new(),
        notes: Vec::new(),
    };
    let mut explicit_results_dir = false;
    let note = |c: Node, what: &str| format!("{}:{}: <{}> {what}", path.display(), line_of(c), c.tag_name().name());
    let mut orient = None;
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => s.model_file = file_value(c).map(|v| resolve(dir, &v)),
            "results_directory" => {
                explicit_results_dir = file_value(c).is_some();
                s.results_directory = file_value(c).map_or_else(|| dir.to_path_buf(), |v| resolve(dir, &v))
            }
            "time_range" => {
                let v: Vec<f64> =
                    text(c).split_whitespace().map(|t| parse_f64(t).ok_or_else(|| err(c, format!("'{t}' is not a number")))).collect::<Result<_, _>>()?;
                if v.len() != 2 || v.iter().any(|x| x.is_nan()) || v[0] > v[1] {
                    return Err(err(c, format!("time_range must be two numbers, start <= end; found '{}'", text(c))));
                }
                s.time_range_s = (v[0], v[1]);
            }
            "output_motion_file" => s.output_motion_file = file_value(c),
            "report_errors" => s.report_errors = boolean(c)?,
            "sensor_to_opensim_rotations" => s.sensor_to_opensim_rad = vec3(c)?,
            "orientations_file" => orient = file_value(c),
            "orientation_weights" | "OrientationWeightSet" => s.orientation_weights = weights(c)?,
            "accuracy" => s.notes.push(note(c, "is ignored, as OpenSim 4.6's IMU IK ignores it (it solves at a fixed accuracy of 1e-4)")),
            "constraint_weight" => s.notes.push(note(c, "is ignored, as OpenSim 4.6's IMU IK ignores it (constraints are enforced exactly)")),
            "marker_file" if file_value(c).is_none() => {}
            "marker_file" => return Err(err(c, "marker_file is not used by OpenSim 4.6's IMU IK (it tracks orientations only); leave it empty")),
            _ => return Err(unknown(c, "IMUInverseKinematicsTool")),
        }
    }
    s.orientations_file = resolve(dir, &orient.ok_or_else(|| err(tool, "no orientations_file given"))?);
    let out_dir = s.output_motion_file.as_deref().and_then(|o| Path::new(o).parent()).filter(|p| !p.as_os_str().is_empty()).map(Path::to_path_buf);
    if !explicit_results_dir {
        // 4.6: without results_directory, the folder of output_motion_file is the results folder.
        if let Some(d) = &out_dir {
            s.results_directory = resolve(dir, &d.to_string_lossy());
        }
    }
    if !explicit_results_dir && out_dir.is_none() {
        s.notes.push(format!(
            "{}: results_directory is empty and output_motion_file names no folder: OpenSim 4.6 then writes no output file at all (and reports success); sinew writes into the setup's folder unless told otherwise",
            path.display()
        ));
    }
    Ok(s)
}

/// `<OrientationWeightSet>` (directly, or inside `<orientation_weights>`): `<objects>` of
/// `<OrientationWeight name=".."><weight>w</weight></OrientationWeight>`.
fn weights(n: Node) -> Result<Vec<(String, f64)>, XmlErr> {
    let set = if n.tag_name().name() == "orientation_weights" {
        match elements(n).find(|c| c.tag_name().name() == "OrientationWeightSet") {
            Some(s) => s,
            None if elements(n).next().is_none() => return Ok(Vec::new()),
            None => return Err(err(n, "orientation_weights must hold an <OrientationWeightSet>")),
        }
    } else {
        n
    };
    let mut out: Vec<(String, f64)> = Vec::new();
    for c in elements(set) {
        match c.tag_name().name() {
            "objects" => {
                for w in elements(c) {
                    if w.tag_name().name() != "OrientationWeight" {
                        return Err(err(w, "expected <OrientationWeight>"));
                    }
                    let name = w.attribute("name").unwrap_or("").trim().to_string();
                    if name.is_empty() {
                        return Err(err(w, "OrientationWeight without a name"));
                    }
                    if out.iter().any(|(n, _)| *n == name) {
                        return Err(err(w, format!("IMU '{name}' is weighted twice")));
                    }
                    let mut weight = 1.0;
                    for p in elements(w) {
                        match p.tag_name().name() {
                            "weight" => {
                                weight = parse_f64(text(p))
                                    .filter(|x| x.is_finite() && *x >= 0.0)
                                    .ok_or_else(|| err(p, format!("weight '{}' is not a number >= 0", text(p))))?
                            }
                            _ => return Err(unknown(p, "OrientationWeight")),
                        }
                    }
                    out.push((name, weight));
                }
            }
            "groups" => {}
            _ => return Err(unknown(c, "OrientationWeightSet")),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tool(xml: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(xml).unwrap()
    }

    #[test]
    fn reads_ik_weights_notes_and_rejects_unknown() {
        let x = r#"<IMUInverseKinematicsTool><accuracy>1e-6</accuracy><time_range>1 2</time_range>
            <orientations_file>o.sto</orientations_file><report_errors>false</report_errors>
            <OrientationWeightSet name="orientation_weights"><objects><OrientationWeight name="calcn_r_imu"><weight>0</weight></OrientationWeight></objects></OrientationWeightSet>
            </IMUInverseKinematicsTool>"#;
        let d = tool(x);
        let s = parse_ik(d.root_element(), Path::new("d/s.xml"), Path::new("d")).unwrap();
        assert_eq!(s.orientation_weights, [("calcn_r_imu".to_string(), 0.0)]);
        assert_eq!(s.time_range_s, (1.0, 2.0));
        assert_eq!(s.orientations_file, Path::new("d/o.sto"));
        assert!(!s.report_errors && s.notes[0].contains("fixed accuracy of 1e-4"));
        assert_eq!(s.results_directory, Path::new("d"));
        let d = tool("<IMUInverseKinematicsTool><orientations_file>o.sto</orientations_file><output_motion_file>res/m.sto</output_motion_file></IMUInverseKinematicsTool>");
        let s = parse_ik(d.root_element(), Path::new("d/s.xml"), Path::new("d")).unwrap();
        assert_eq!(s.results_directory, Path::new("d/res"));
        assert!(s.notes.is_empty(), "{:?}", s.notes);
        let d = tool("<IMUInverseKinematicsTool><foo/></IMUInverseKinematicsTool>");
        let e = parse_ik(d.root_element(), Path::new("s.xml"), Path::new(".")).unwrap_err();
        assert!(e.message.contains("<foo>"), "{}", e.message);
        let d = tool("<IMUPlacer><sensor_to_opensim_rotations>1 2</sensor_to_opensim_rotations></IMUPlacer>");
        let e = parse_placer(d.root_element(), Path::new("s.xml"), Path::new(".")).unwrap_err();
        assert!(e.message.contains("expected 3 angles"), "{}", e.message);
    }
}
