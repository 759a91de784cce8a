//! `<ScaleTool>` setup files: the GenericModelMaker, ModelScaler and MarkerPlacer settings,
//! with every file resolved relative to the setup's folder (OpenSim's `getPathToSubject`).
//!
//! Elements OpenSim 4.6 reads but that change nothing sinew writes (`height`, `age`, `notes`,
//! the 3.x `output_joint_file`, `output_muscle_file` and `optimizer_algorithm`) are noted; any other unknown element is an
//! error naming the file, line and element.

pub use crate::ik::setup::{CoordinateTaskValue, IkTask};
use crate::setup_xml::{boolean, file_path as file_value, line_of, number, numbers, text, unknown};
use sinew_model::io::osim::xml::{elements, err, set_objects, XmlErr};
use std::path::{Path, PathBuf};

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

/// A parsed `<ScaleTool>` setup.
#[derive(Clone, Debug)]
pub struct ScaleSetup {
    /// The setup file.
    pub file: PathBuf,
    /// Tool name (`name` attribute).
    pub name: String,
    /// The setup's folder: relative files and the outputs are there (OpenSim's path to subject).
    pub dir: PathBuf,
    /// `<mass>`, kg: the total mass of the scaled model if > 0 (default -1: keep).
    pub subject_mass_kg: f64,
    /// GenericModelMaker `model_file`, resolved (`None`: unassigned).
    pub model_file: Option<PathBuf>,
    /// GenericModelMaker `marker_set_file`, resolved: its markers replace the model's markers of the
    /// same name and the others are appended (OpenSim's `Model::updateMarkerSet`).
    pub marker_set_file: Option<PathBuf>,
    /// `<ModelScaler>`, if present.
    pub scaler: Option<ModelScalerSetup>,
    /// `<MarkerPlacer>`, if present.
    pub placer: Option<MarkerPlacerSetup>,
    /// Elements accepted without effect, for the user.
    pub notes: Vec<String>,
}

/// One step of `scaling_order`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalingStep {
    /// `measurements`: factors from marker-pair distances.
    Measurements,
    /// `manualScale`: the ScaleSet's factors.
    ManualScale,
}

/// A `<Measurement>`: marker pairs whose mean distance ratio scales some axes of some bodies.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// Name.
    pub name: String,
    /// `apply`.
    pub apply: bool,
    /// Marker pairs (model and trial marker names) with the line of each `<markers>` element.
    pub pairs: Vec<([String; 2], u32)>,
    /// Bodies and axes (x, y, z) the factor is applied to.
    pub bodies: Vec<BodyScale>,
    /// Line of the `<Measurement>` element.
    pub line: u32,
}

/// A `<BodyScale>` of a measurement.
#[derive(Clone, Debug)]
pub struct BodyScale {
    /// Body name.
    pub body: String,
    /// Axes scaled (x, y, z).
    pub axes: [bool; 3],
    /// Line of the element.
    pub line: u32,
}

/// A `<Scale>` of the manual ScaleSet.
#[derive(Clone, Debug)]
pub struct ManualScale {
    /// `segment`: body name.
    pub segment: String,
    /// `scales` (x, y, z).
    pub factors: [f64; 3],
    /// `apply`.
    pub apply: bool,
    /// Line of the element.
    pub line: u32,
}

/// `<ModelScaler>` settings.
#[derive(Clone, Debug)]
pub struct ModelScalerSetup {
    /// `apply` (default true).
    pub apply: bool,
    /// `scaling_order`.
    pub scaling_order: Vec<ScalingStep>,
    /// `MeasurementSet`, in file order.
    pub measurements: Vec<Measurement>,
    /// `ScaleSet`, in file order.
    pub manual_scales: Vec<ManualScale>,
    /// `marker_file`, resolved.
    pub marker_file: Option<PathBuf>,
    /// `time_range`, s (default -1 -1).
    pub time_range_s: (f64, f64),
    /// `preserve_mass_distribution` (default false).
    pub preserve_mass_distribution: bool,
    /// `output_model_file`, resolved.
    pub output_model_file: Option<PathBuf>,
    /// `output_scale_file`, resolved.
    pub output_scale_file: Option<PathBuf>,
    /// Line of `<ModelScaler>`.
    pub line: u32,
}

/// `<MarkerPlacer>` settings.
#[derive(Clone, Debug)]
pub struct MarkerPlacerSetup {
    /// `apply` (default true).
    pub apply: bool,
    /// `IKTaskSet`, in file order.
    pub tasks: Vec<IkTask>,
    /// `marker_file`, resolved.
    pub marker_file: Option<PathBuf>,
    /// `coordinate_file`, resolved.
    pub coordinate_file: Option<PathBuf>,
    /// `time_range`, s (default -1 -1).
    pub time_range_s: (f64, f64),
    /// `output_motion_file`, resolved.
    pub output_motion_file: Option<PathBuf>,
    /// `output_model_file`, resolved.
    pub output_model_file: Option<PathBuf>,
    /// `output_marker_file`, resolved.
    pub output_marker_file: Option<PathBuf>,
    /// `max_marker_movement` in the trial's units (negative: no limit).
    pub max_marker_movement: f64,
    /// Line of `<MarkerPlacer>`.
    pub line: u32,
}

fn time_range(n: Node) -> Result<(f64, f64), XmlErr> {
    let v = numbers(n, 2)?;
    Ok((v[0], v[1]))
}

impl ScaleSetup {
    /// Parses a `<ScaleTool>` element of the setup file `path` (relative files against `dir`).
    pub fn parse_tool(tool: Node, path: &Path, dir: &Path) -> Result<ScaleSetup, XmlErr> {
        let mut s = ScaleSetup {
            file: path.to_path_buf(),
            name: tool.attribute("name").unwrap_or("").to_string(),
            dir: dir.to_path_buf(),
            subject_mass_kg: -1.0,
            model_file: None,
            marker_set_file: None,
            scaler: None,
            placer: None,
            notes: Vec::new(),
        };
        for c in elements(tool) {
            match c.tag_name().name() {
                "mass" => s.subject_mass_kg = number(c)?,
                "height" | "age" | "notes" => {}
                "GenericModelMaker" => {
                    for g in elements(c) {
                        match g.tag_name().name() {
                            "model_file" => s.model_file = file_value(dir, g),
                            "marker_set_file" => s.marker_set_file = file_value(dir, g),
                            _ => return Err(unknown(g, "GenericModelMaker")),
                        }
                    }
                }
                "ModelScaler" => s.scaler = Some(parse_scaler(c, dir, path, &mut s.notes)?),
                "MarkerPlacer" => s.placer = Some(parse_placer(c, dir, path, &mut s.notes)?),
                _ => return Err(unknown(c, "ScaleTool")),
            }
        }
        Ok(s)
    }
}

fn note_old(c: Node, path: &Path, notes: &mut Vec<String>) {
    notes.push(format!("{}:{}: <{}> is a 3.x option OpenSim 4.6 ignores", path.display(), line_of(c), c.tag_name().name()));
}

fn parse_scaler(n: Node, dir: &Path, path: &Path, notes: &mut Vec<String>) -> Result<ModelScalerSetup, XmlErr> {
    let mut s = ModelScalerSetup {
        apply: true,
        scaling_order: Vec::new(),
        measurements: Vec::new(),
        manual_scales: Vec::new(),
        marker_file: None,
        time_range_s: (-1.0, -1.0),
        preserve_mass_distribution: false,
        output_model_file: None,
        output_scale_file: None,
        line: line_of(n),
    };
    for c in elements(n) {
        match c.tag_name().name() {
            "apply" => s.apply = boolean(c)?,
            "scaling_order" => {
                s.scaling_order = text(c)
                    .split_whitespace()
                    .map(|w| match w {
                        "measurements" => Ok(ScalingStep::Measurements),
                        "manualScale" => Ok(ScalingStep::ManualScale),
                        o => Err(err(c, format!("unrecognized scaling step '{o}' (expecting 'measurements' or 'manualScale')"))),
                    })
                    .collect::<Result<_, _>>()?
            }
            "MeasurementSet" => {
                for m in set_objects(c) {
                    if m.tag_name().name() != "Measurement" {
                        return Err(unknown(m, "MeasurementSet"));
                    }
                    s.measurements.push(parse_measurement(m)?);
                }
            }
            "ScaleSet" => {
                for m in set_objects(c) {
                    if m.tag_name().name() != "Scale" {
                        return Err(unknown(m, "ScaleSet"));
                    }
                    s.manual_scales.push(parse_scale(m)?);
                }
            }
            "marker_file" => s.marker_file = file_value(dir, c),
            "time_range" => s.time_range_s = time_range(c)?,
            "preserve_mass_distribution" => s.preserve_mass_distribution = boolean(c)?,
            "output_model_file" => s.output_model_file = file_value(dir, c),
            "output_scale_file" => s.output_scale_file = file_value(dir, c),
            "output_joint_file" | "output_muscle_file" => note_old(c, path, notes),
            _ => return Err(unknown(c, "ModelScaler")),
        }
    }
    Ok(s)
}

fn parse_measurement(m: Node) -> Result<Measurement, XmlErr> {
    let mut out = Measurement { name: m.attribute("name").unwrap_or("").to_string(), apply: true, pairs: Vec::new(), bodies: Vec::new(), line: line_of(m) };
    for c in elements(m) {
        match c.tag_name().name() {
            "apply" => out.apply = boolean(c)?,
            "MarkerPairSet" => {
                for p in set_objects(c) {
                    if p.tag_name().name() != "MarkerPair" {
                        return Err(unknown(p, "MarkerPairSet"));
                    }
                    let mk = elements(p).find(|e| e.tag_name().name() == "markers").ok_or_else(|| err(p, "a <MarkerPair> without <markers>"))?;
                    let names: Vec<&str> = text(mk).split_whitespace().collect();
                    let [a, b] = names.as_slice() else {
                        return Err(err(mk, format!("<markers> must name two markers, names {}", names.len())));
                    };
                    out.pairs.push(([a.to_string(), b.to_string()], line_of(mk)));
                }
            }
            "BodyScaleSet" => {
                for b in set_objects(c) {
                    if b.tag_name().name() != "BodyScale" {
                        return Err(unknown(b, "BodyScaleSet"));
                    }
                    let mut axes = [false; 3];
                    for a in elements(b) {
                        if a.tag_name().name() != "axes" {
                            return Err(unknown(a, "BodyScale"));
                        }
                        for w in text(a).split_whitespace() {
                            match w {
                                "x" | "X" => axes[0] = true,
                                "y" | "Y" => axes[1] = true,
                                "z" | "Z" => axes[2] = true,
                                o => return Err(err(a, format!("axis '{o}' is not X, Y or Z"))),
                            }
                        }
                    }
                    out.bodies.push(BodyScale { body: b.attribute("name").unwrap_or("").to_string(), axes, line: line_of(b) });
                }
            }
            _ => return Err(unknown(c, "Measurement")),
        }
    }
    Ok(out)
}

fn parse_scale(m: Node) -> Result<ManualScale, XmlErr> {
    let mut s = ManualScale { segment: String::new(), factors: [1.0; 3], apply: true, line: line_of(m) };
    for c in elements(m) {
        match c.tag_name().name() {
            "scales" => {
                let v = numbers(c, 3)?;
                s.factors = [v[0], v[1], v[2]];
            }
            "segment" => s.segment = text(c).to_string(),
            "apply" => s.apply = boolean(c)?,
            _ => return Err(unknown(c, "Scale")),
        }
    }
    Ok(s)
}

fn parse_placer(n: Node, dir: &Path, path: &Path, notes: &mut Vec<String>) -> Result<MarkerPlacerSetup, XmlErr> {
    let mut s = MarkerPlacerSetup {
        apply: true,
        tasks: Vec::new(),
        marker_file: None,
        coordinate_file: None,
        time_range_s: (-1.0, -1.0),
        output_motion_file: None,
        output_model_file: None,
        output_marker_file: None,
        max_marker_movement: -1.0,
        line: line_of(n),
    };
    for c in elements(n) {
        match c.tag_name().name() {
            "apply" => s.apply = boolean(c)?,
            "IKTaskSet" => {
                for t in set_objects(c) {
                    s.tasks.push(crate::ik::setup::parse_task(t)?);
                }
            }
            "marker_file" => s.marker_file = file_value(dir, c),
            "coordinate_file" => s.coordinate_file = file_value(dir, c),
            "time_range" => s.time_range_s = time_range(c)?,
            "output_motion_file" => s.output_motion_file = file_value(dir, c),
            "output_model_file" => s.output_model_file = file_value(dir, c),
            "output_marker_file" => s.output_marker_file = file_value(dir, c),
            "max_marker_movement" => s.max_marker_movement = number(c)?,
            "output_joint_file" | "output_muscle_file" | "optimizer_algorithm" => note_old(c, path, notes),
            _ => return Err(unknown(c, "MarkerPlacer")),
        }
    }
    Ok(s)
}
