//! Motions straight from lab trials: a `[[motion]]` with `markers = "trial.trc"` (marker IK,
//! optionally weighted by an `<InverseKinematicsTool>` setup `ik_setup`) or `orientations =
//! "imu.sto"` (OpenSense IMU IK, optionally with an `<IMUInverseKinematicsTool>` setup
//! `imu_ik_setup`) is solved here on the study's model (for a `[[subject]]`, that subject's
//! scaled model), and the solution is then used as a motion file's coordinates would be.
//!
//! - Marker IK ([`sinew_analyses::ik::tool::run_inverse_kinematics`]; the trial a `.trc` or a
//!   `.c3d`, read by `sinew_model::io::marker_trial`): without `ik_setup`, every
//!   model marker the trial has is tracked with weight 1 at accuracy 1e-5; with it, its
//!   IKTaskSet (marker weights, coordinate tasks), `accuracy`, `constraint_weight` and
//!   `coordinate_file` apply.
//! - IMU IK ([`sinew_analyses::imu::ik::run`]): the study's model must carry the IMU frames (an
//!   OpenSense calibrated model); without `imu_ik_setup` every IMU column that names a model
//!   frame weighs 1 and the data is taken as already in OpenSim's axes; with it, its
//!   `sensor_to_opensim_rotations` and `orientation_weights` apply. The frames' rotations are read
//!   from the model file (scaling moves frames, it does not rotate them, and orientation goals
//!   use only the rotation).
//! - The model is the study's as compiled: coordinates the study `lock`s are held at their
//!   default values by the IK, as the analyses hold them.
//! - Time: the study's `time_range` decides (a setup's own `time_range` is not used). IK is solved
//!   over that range widened by [`IK_MARGIN_S`] on each side (within the trial), so that the
//!   splined speeds and accelerations at the range's ends do not see the cut; without a
//!   `time_range` the whole trial is solved.

use crate::spec::MotionSpec;
use sinew_analyses::ik::tool::{run_inverse_kinematics, IkSettings};
use sinew_analyses::imu::ik::{run as run_imu_ik, ImuIkOptions};
use sinew_analyses::imu::setup::ImuIkSetup;
use sinew_analyses::motion::MappedMotion;
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::orientations::Orientations;
use sinew_model::io::table::Table;
use sinew_model::math::spatial::Vec3;
use sinew_model::Model;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Time added before and after the motion's `time_range` when solving IK, s.
pub const IK_MARGIN_S: f64 = 0.1;

/// A problem: where in the study file, and what.
pub type Problem = (Range<usize>, String);

/// What kind of trial a motion is solved from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrialKind {
    /// `markers` (+ `ik_setup`): marker IK.
    Markers,
    /// `orientations` (+ `imu_ik_setup`): IMU IK.
    Orientations,
}

impl TrialKind {
    /// The trial's key in the study file.
    pub fn key(self) -> &'static str {
        match self {
            TrialKind::Markers => "markers",
            TrialKind::Orientations => "orientations",
        }
    }

    /// The setup's key in the study file.
    pub fn setup_key(self) -> &'static str {
        match self {
            TrialKind::Markers => "ik_setup",
            TrialKind::Orientations => "imu_ik_setup",
        }
    }
}

/// A motion's trial: its kind, the trial file and the optional setup, as written.
#[derive(Clone, Copy, Debug)]
pub struct TrialSource<'a> {
    /// Marker or IMU trial.
    pub kind: TrialKind,
    /// The trial file (relative to the study file).
    pub trial: &'a Spanned<String>,
    /// The IK setup (relative to the study file).
    pub setup: Option<&'a Spanned<String>>,
}

/// The trial source of a motion, if it names one.
pub fn source(ms: &MotionSpec) -> Option<TrialSource<'_>> {
    match (&ms.markers, &ms.orientations) {
        (Some(m), _) => Some(TrialSource { kind: TrialKind::Markers, trial: m, setup: ms.ik_setup.as_ref() }),
        (None, Some(o)) => Some(TrialSource { kind: TrialKind::Orientations, trial: o, setup: ms.imu_ik_setup.as_ref() }),
        _ => None,
    }
}

/// Checks the motion's source keys: at most one of `file`, `markers`, `orientations`, and each
/// setup only with its trial. Problems at `whole` (the motion's span) or at the key.
pub fn check_keys(ms: &MotionSpec, whole: Range<usize>) -> Vec<Problem> {
    let mut out = Vec::new();
    let given: Vec<&str> = [("file", ms.file.is_some()), ("markers", ms.markers.is_some()), ("orientations", ms.orientations.is_some())]
        .iter()
        .filter(|g| g.1)
        .map(|g| g.0)
        .collect();
    if given.len() > 1 {
        out.push((whole.clone(), format!("motion '{}': give one of file, markers or orientations, not {}", ms.name, given.join(" and "))));
    }
    if let (Some(s), None) = (&ms.ik_setup, &ms.markers) {
        out.push((s.span(), format!("motion '{}': ik_setup needs markers = \"trial.trc\"", ms.name)));
    }
    if let (Some(s), None) = (&ms.imu_ik_setup, &ms.orientations) {
        out.push((s.span(), format!("motion '{}': imu_ik_setup needs orientations = \"imu.sto\"", ms.name)));
    }
    if source(ms).is_some() && (ms.duration_s.is_some() || !ms.coordinate.is_empty()) {
        out.push((whole, format!("motion '{}': a trial motion takes no duration_s or [[motion.coordinate]]", ms.name)));
    }
    out
}

fn existing(dir: &Path, s: &Spanned<String>, ms: &MotionSpec, key: &str) -> Result<PathBuf, Problem> {
    let p = dir.join(s.get_ref());
    if p.is_file() {
        Ok(p)
    } else {
        Err((s.span(), format!("motion '{}': {key} file {} does not exist", ms.name, p.display())))
    }
}

/// A problem if the motion's `time_range` misses the trial's times (named as the user wrote it,
/// before the IK margin).
fn check_overlap(times: &[f64], range: Option<(f64, f64)>, trial: &Path) -> Result<(), String> {
    let (Some((a, b)), Some(&first), Some(&last)) = (range, times.first(), times.last()) else { return Ok(()) };
    if b < first || a > last {
        return Err(format!("time_range [{a}, {b}] s does not overlap {} ({first} to {last} s)", trial.display()));
    }
    Ok(())
}

fn ik_range(range: Option<(f64, f64)>) -> (f64, f64) {
    range.map_or((f64::NEG_INFINITY, f64::INFINITY), |(a, b)| (a - IK_MARGIN_S, b + IK_MARGIN_S))
}

/// Solves the motion's trial on `model` (read from `model_file`, for the IMU frames); returns
/// the coordinates over time and the solver's warnings.
pub fn solve(model: &Model, model_file: &Path, dir: &Path, ms: &MotionSpec, range: Option<(f64, f64)>) -> Result<(MappedMotion, Vec<String>), Problem> {
    let TrialSource { kind, trial, setup } = source(ms).expect("a trial motion");
    let at = |s: &Spanned<String>, e: String| (s.span(), format!("motion '{}': {e}", ms.name));
    let trial_path = existing(dir, trial, ms, kind.key())?;
    let setup_path = setup.map(|s| existing(dir, s, ms, kind.setup_key()).map(|p| (s, p))).transpose()?;
    let read_setup = |s: &Spanned<String>, p: &Path| ToolSetup::read(p).map_err(|e| at(s, e.to_string()));
    let (time, q, names, warnings) = if kind == TrialKind::Markers {
        let markers = sinew_model::io::marker_trial::read_marker_trial(&trial_path).map_err(|e| at(trial, e.to_string()))?;
        check_overlap(&markers.time_s, range, &trial_path).map_err(|e| at(trial, e))?;
        let mut settings = IkSettings::default();
        let mut coordinate_data = None;
        if let Some((s, p)) = &setup_path {
            let ToolSetup::InverseKinematics(ik) = read_setup(s, p)? else {
                return Err(at(s, format!("{} is not an <InverseKinematicsTool> setup", p.display())));
            };
            settings.tasks = ik.tasks.clone();
            settings.accuracy = ik.accuracy;
            settings.constraint_weight = ik.constraint_weight;
            settings.setup_file = Some(ik.file.clone());
            if let Some(c) = &ik.coordinate_file {
                coordinate_data = Some(Table::read(c).map_err(|e| at(s, e.to_string()))?);
            }
        }
        settings.time_range_s = ik_range(range);
        let run = run_inverse_kinematics(model, &markers, coordinate_data.as_ref(), &settings).map_err(|e| at(trial, e.to_string()))?;
        (run.time_s, run.q, run.coordinate_names, run.warnings)
    } else {
        let data = Orientations::read(&trial_path).map_err(|e| at(trial, e.to_string()))?;
        check_overlap(&data.time_s, range, &trial_path).map_err(|e| at(trial, e))?;
        let mut imu = match &setup_path {
            Some((s, p)) => {
                let ToolSetup::ImuInverseKinematics(imu) = read_setup(s, p)? else {
                    return Err(at(s, format!("{} is not an <IMUInverseKinematicsTool> setup", p.display())));
                };
                imu
            }
            None => ImuIkSetup {
                file: trial_path.clone(),
                model_file: None,
                results_directory: dir.to_path_buf(),
                time_range_s: (f64::NEG_INFINITY, f64::INFINITY),
                output_motion_file: None,
                report_errors: false,
                sensor_to_opensim_rad: Vec3::zeros(),
                orientations_file: trial_path.clone(),
                orientation_weights: Vec::new(),
                notes: Vec::new(),
            },
        };
        imu.time_range_s = ik_range(range);
        let (_, frames) = sinew_model::io::osim::load_osim_with_frames(model_file).map_err(|e| at(trial, format!("model {}: {e}", model_file.display())))?;
        let result = run_imu_ik(model, &frames, &imu, &data, &ImuIkOptions::default()).map_err(|e| at(trial, e.to_string()))?;
        let names = model.coordinates.iter().map(|c| c.name.clone()).collect();
        (result.time_s, result.q, names, result.warnings)
    };
    if time.len() < 2 {
        return Err(at(trial, format!("{} frame(s) of {} in the time range: a motion needs at least 2", time.len(), trial_path.display())));
    }
    let mut values: Vec<Option<Vec<f64>>> = vec![None; model.nq()];
    for (col, name) in names.iter().enumerate() {
        if let Some(c) = model.coord_id(name) {
            values[c.idx()] = Some(q.iter().map(|row| row[col]).collect());
        }
    }
    let warnings = warnings.into_iter().map(|w| format!("motion '{}': {w}", ms.name)).collect();
    Ok((MappedMotion { time, values, speeds: vec![None; model.nq()] }, warnings))
}
