//! OpenSim 4.6's ScaleTool: the GenericModelMaker (generic model plus marker set), the
//! ModelScaler ([`scaler`]) and the MarkerPlacer ([`placer`]), with the scaled model written by
//! patching the generic model's document ([`sinew_model::io::osim::patch`]).
//!
//! Deviations from 4.6, on purpose: a measurement naming a marker that the model or the static
//! trial lacks and a marker without a position (NaN) inside the averaged time range are errors
//! (4.6 warns and skips the whole measurement); a body scale or manual scale naming no body is
//! a note naming the file and line (4.6 ignores it silently), an error with
//! [`ScaleRunOptions::strict`]; the scale-set file is written with full precision (4.6 prints 6
//! significant digits).

pub mod placer;
pub mod scaler;
pub mod setup;

pub use placer::{place_markers, place_markers_at_pose, place_markers_from, Placement, PlacerOptions};
pub use scaler::{compute_scale_factors, scale_model, MeasurementResult, ScaleFactors, ScaleReport};
pub use setup::{BodyScale, CoordinateTaskValue, IkTask, ManualScale, MarkerPlacerSetup, Measurement, ModelScalerSetup, ScaleSetup, ScalingStep};

use sinew_model::io::osim::marker_set::{marker_fixed_flags, read_marker_set_file, update_marker_set};
use sinew_model::io::osim::patch::{fmt_number, patch_osim_with, PatchOptions};
use sinew_model::io::trc::{MarkerTrajectories, TrcError};
use sinew_model::model::Model;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Errors of the ScaleTool.
#[derive(Debug, thiserror::Error)]
pub enum ScaleError {
    /// A model, marker-set or setup file is invalid.
    #[error(transparent)]
    Model(#[from] sinew_model::Error),
    /// The static trial is invalid.
    #[error(transparent)]
    Trial(#[from] TrcError),
    /// An element of the setup does not fit the model or the trial.
    #[error("{path}:{line}: {element}: {message}")]
    Setup {
        /// Setup file.
        path: PathBuf,
        /// 1-based line of the element.
        line: u32,
        /// The element, e.g. `<Measurement name="torso">`.
        element: String,
        /// What is wrong (naming the trial file and row where it is at fault).
        message: String,
    },
    /// Something OpenSim 4.6 scales that sinew does not.
    #[error("{0}")]
    Unsupported(String),
    /// An output file could not be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// The generic model after the GenericModelMaker: the model, its document text, the `fixed`
/// flag of every marker.
#[derive(Clone, Debug)]
pub struct GenericModel {
    /// The model with the marker set applied.
    pub model: Model,
    /// The model file.
    pub path: PathBuf,
    /// The model file's text (the document the outputs patch).
    pub text: String,
    /// `fixed` per marker name.
    pub marker_fixed: HashMap<String, bool>,
}

/// OpenSim's GenericModelMaker: loads `model_file` and applies `marker_set_file`.
pub fn make_generic_model(model_file: &Path, marker_set_file: Option<&Path>) -> Result<GenericModel, ScaleError> {
    let text = std::fs::read_to_string(model_file).map_err(|source| sinew_model::Error::Io { path: model_file.to_path_buf(), source })?;
    let mut model = sinew_model::io::osim::parse_osim(&text, model_file)?;
    let mut marker_fixed = marker_fixed_flags(&text, model_file)?;
    if let Some(ms) = marker_set_file {
        let entries = read_marker_set_file(ms, &model)?;
        update_marker_set(&mut model, &mut marker_fixed, &entries);
    }
    Ok(GenericModel { model, path: model_file.to_path_buf(), text, marker_fixed })
}

/// Options of [`run_scale_tool`].
#[derive(Clone, Debug, Default)]
pub struct ScaleRunOptions {
    /// Generic model used instead of the setup's `model_file`.
    pub model_file: Option<PathBuf>,
    /// Folder for the output files (default: where the setup puts them, its own folder).
    pub out_dir: Option<PathBuf>,
    /// Write the output files (otherwise only compute).
    pub write: bool,
    /// A body or manual scale naming no body is an error (default: a note, as 4.6 ignores it).
    pub strict: bool,
    /// MarkerPlacer settings.
    pub placer: PlacerOptions,
}

/// Everything a ScaleTool run produced.
#[derive(Clone, Debug)]
pub struct ScaleOutcome {
    /// The generic model (marker set applied).
    pub generic: GenericModel,
    /// Scale factors (`None` if the ModelScaler is absent or off).
    pub factors: Option<ScaleFactors>,
    /// Mass and path-length details of the scaling.
    pub report: Option<ScaleReport>,
    /// The model after the ModelScaler.
    pub scaled: Model,
    /// Its document.
    pub scaled_text: String,
    /// After the MarkerPlacer (if present and applied): the model, its document, the placement.
    pub placed: Option<(Model, String, Placement)>,
    /// Files written, in order.
    pub written: Vec<PathBuf>,
    /// Notes for the user (ignored elements, skipped steps).
    pub notes: Vec<String>,
}

fn output_path(file: &Path, out_dir: Option<&Path>) -> PathBuf {
    match (out_dir, file.file_name()) {
        (Some(d), Some(n)) => d.join(n),
        _ => file.to_path_buf(),
    }
}

fn write(path: &Path, text: &str, written: &mut Vec<PathBuf>) -> Result<(), ScaleError> {
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|source| ScaleError::Write { path: d.to_path_buf(), source })?;
    }
    std::fs::write(path, text).map_err(|source| ScaleError::Write { path: path.to_path_buf(), source })?;
    written.push(path.to_path_buf());
    Ok(())
}

/// The scale-set document OpenSim writes (`output_scale_file`): one `<Scale>` per physical
/// frame, ground and bodies with their factors, then the joints' offset frames (factors 1, as
/// in 4.6, which lists every PhysicalFrame); numbers at full precision.
pub fn scale_set_xml(model: &Model, factors: &ScaleFactors, offset_frames: &[String]) -> String {
    let mut out =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40600\">\n\t<ScaleSet name=\"ScaleSet\">\n\t\t<objects>\n");
    let one = sinew_model::math::spatial::Vec3::repeat(1.0);
    let entries = model.bodies.iter().enumerate().map(|(i, b)| (b.name.as_str(), factors.per_body[i])).chain(offset_frames.iter().map(|n| (n.as_str(), one)));
    for (name, s) in entries {
        out.push_str(&format!(
            "\t\t\t<Scale>\n\t\t\t\t<scales> {} {} {}</scales>\n\t\t\t\t<segment>{name}</segment>\n\t\t\t\t<apply>true</apply>\n\t\t\t</Scale>\n",
            fmt_number(s[0]),
            fmt_number(s[1]),
            fmt_number(s[2])
        ));
    }
    out.push_str("\t\t</objects>\n\t\t<groups />\n\t</ScaleSet>\n</OpenSimDocument>\n");
    out
}

/// Names of the joints' PhysicalOffsetFrames in JointSet order (the order 4.6 lists them).
fn joint_offset_frames(text: &str) -> Vec<String> {
    let text = sinew_model::io::osim::xml::legalize_tag_names(text);
    let Ok(doc) = sinew_model::io::osim::xml::parse_document(&text) else { return Vec::new() };
    let mut out = Vec::new();
    for js in doc.descendants().filter(|n| n.has_tag_name("JointSet")) {
        for f in js.descendants().filter(|n| n.has_tag_name("PhysicalOffsetFrame")) {
            out.push(f.attribute("name").unwrap_or("").to_string());
        }
    }
    out
}

/// Runs a ScaleTool setup: GenericModelMaker, then the ModelScaler if present and `apply`.
pub fn run_scale_tool(setup: &ScaleSetup, options: &ScaleRunOptions) -> Result<ScaleOutcome, ScaleError> {
    let model_file = options.model_file.clone().or_else(|| setup.model_file.clone()).ok_or_else(|| ScaleError::Setup {
        path: setup.file.clone(),
        line: 1,
        element: "<GenericModelMaker>".into(),
        message: "model_file is not set (Unassigned): give the generic model".into(),
    })?;
    let generic = make_generic_model(&model_file, setup.marker_set_file.as_deref())?;
    let mut notes = setup.notes.clone();
    let mut written = Vec::new();
    let mut scaled = generic.model.clone();
    let (mut factors, mut report) = (None, None);
    match setup.scaler.as_ref().filter(|s| s.apply) {
        Some(sc) => {
            let trial = match (&sc.marker_file, sc.scaling_order.contains(&ScalingStep::Measurements) && sc.measurements.iter().any(|m| m.apply)) {
                (Some(f), true) => Some(MarkerTrajectories::read(f)?),
                _ => None,
            };
            let f = compute_scale_factors(&generic.model, sc, &setup.file, trial.as_ref(), options.strict, &mut notes)?;
            report = Some(scale_model(&mut scaled, &f, sc.preserve_mass_distribution, setup.subject_mass_kg)?);
            factors = Some(f);
        }
        None => notes.push("the ModelScaler is absent or off (apply false): the model is not scaled".into()),
    }
    let scaled_text = patch_osim_with(&generic.text, &generic.path, &scaled, &PatchOptions { marker_fixed: generic.marker_fixed.clone() })?;
    if options.write {
        if let (Some(sc), Some(f)) = (setup.scaler.as_ref(), factors.as_ref()) {
            if let Some(p) = &sc.output_model_file {
                write(&output_path(p, options.out_dir.as_deref()), &scaled_text, &mut written)?;
            }
            if let Some(p) = &sc.output_scale_file {
                write(&output_path(p, options.out_dir.as_deref()), &scale_set_xml(&scaled, f, &joint_offset_frames(&generic.text)), &mut written)?;
            }
        }
    }
    let mut placed = None;
    match setup.placer.as_ref().filter(|p| p.apply) {
        Some(pl) => {
            let file = pl.marker_file.as_ref().ok_or_else(|| ScaleError::Setup {
                path: setup.file.clone(),
                line: pl.line,
                element: "<MarkerPlacer>".into(),
                message: "marker_file is not set".into(),
            })?;
            let trial = MarkerTrajectories::read(file)?;
            let mut model = scaled.clone();
            let placement = place_markers(&mut model, &generic.marker_fixed, pl, &setup.file, &trial, &options.placer)?;
            notes.extend(placement.notes.iter().cloned());
            let text = patch_osim_with(&generic.text, &generic.path, &model, &PatchOptions { marker_fixed: generic.marker_fixed.clone() })?;
            if options.write {
                if let Some(p) = &pl.output_model_file {
                    write(&output_path(p, options.out_dir.as_deref()), &text, &mut written)?;
                }
                if let Some(p) = &pl.output_marker_file {
                    write(&output_path(p, options.out_dir.as_deref()), &placer::marker_set_xml(&model, &generic.marker_fixed), &mut written)?;
                }
                if let Some(p) = &pl.output_motion_file {
                    let mut buf = Vec::new();
                    placer::write_static_motion(&model, &placement, &mut buf).expect("in-memory write");
                    write(&output_path(p, options.out_dir.as_deref()), &String::from_utf8_lossy(&buf), &mut written)?;
                }
            }
            placed = Some((model, text, placement));
        }
        None => notes.push("the MarkerPlacer is absent or off (apply false): no markers are moved".into()),
    }
    Ok(ScaleOutcome { generic, factors, report, scaled, scaled_text, placed, written, notes })
}
