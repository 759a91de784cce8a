//! IMU inverse kinematics as OpenSim 4.6's `IMUInverseKinematicsTool` runs it:
//!
//! 1. The orientations are trimmed to `time_range` (rows from the first at or after the start to
//!    the last at or before the end, within SimTK's `SignificantReal`), rotated by
//!    `sensor_to_opensim_rotations` and turned into rotation matrices.
//! 2. Each model physical frame whose name is a data column becomes an orientation sensor
//!    (Simbody `OrientationSensors`), in the model's component order, weighted by
//!    `orientation_weights` (1 for an IMU not listed; weight 0 drops it). Columns naming no model
//!    frame are ignored (a warning; 4.6 ignores them silently).
//! 3. **4.6 quirks, matched:** every translational coordinate is locked at its default value
//!    (4.6 calls `setDefaultLocked(true)` on them before `initSystem`), and the tool's
//!    `accuracy` property is ignored: 4.6 solves at a fixed accuracy of 1e-4 (its
//!    `InverseKinematicsSolver` is built with `setAccuracy(1e-4)`).
//! 4. The first frame is assembled from the model's default pose, each following frame warm
//!    started from the previous solution. A sample that is NaN drops its sensor from that frame
//!    (Simbody skips non-finite observations); a row with no finite sample of any sensor is an
//!    error naming the file, line and row.
//! 5. A free coordinate that moves no sensor of positive weight (e.g. the ankles when the feet
//!    IMUs weigh 0) keeps its default value and is reported. Deviation: 4.6's interior-point
//!    optimizer drifts it toward the middle of its clamped range (its bound barrier), by an amount
//!    that depends on the solver's path; no goal determines it.
//!
//! The problem is solved by the shared IK solver ([`crate::ik`], goal
//! [`crate::ik::OrientationGoal`]), which minimizes Simbody's goal
//! `1/2 sum w_i angle_i^2 / sum w_i` exactly with constraints enforced and clamped coordinates
//! in range.

use super::output::StoTable;
use super::setup::ImuIkSetup;
use super::{rotate_orientations, space_fixed_xyz, ImuError};
use crate::ik::{Goal, IkError, IkOptions, IkProblem, IkReport, OrientationGoal};
use sinew_kinematics::Tree;
use sinew_model::io::orientations::{quat_to_rotation, Orientations};
use sinew_model::io::osim::NamedFrame;
use sinew_model::math::spatial::Mat3;
use sinew_model::model::MotionType;
use sinew_model::Model;
use std::path::{Path, PathBuf};

/// OpenSim 4.6's fixed IMU IK accuracy (`IMUInverseKinematicsTool`: `const double accuracy = 1e-4`).
pub const OPENSIM_IMU_IK_ACCURACY: f64 = 1e-4;

/// SimTK's `SignificantReal` (`eps^(7/8)`), the tolerance of `TimeSeriesTable::trim`.
const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;

/// Results of an IMU IK run.
#[derive(Clone, Debug)]
pub struct ImuIkResult {
    /// Time of each solved frame, s.
    pub time_s: Vec<f64>,
    /// Per frame: every model coordinate (rad or m), in model order.
    pub q: Vec<Vec<f64>>,
    /// Sensors tracked (model frame names), in the solver's order.
    pub sensor_names: Vec<String>,
    /// Per frame, per sensor: the angle between model and measured orientation, rad (NaN where
    /// the sample is missing).
    pub errors_rad: Vec<Vec<f64>>,
    /// Per frame: the solver's report.
    pub reports: Vec<IkReport>,
    /// Free coordinates that no sensor of positive weight depends on (coordinate indices): no
    /// goal determines them, so they keep their default values. (4.6 moves such a coordinate
    /// toward the middle of its clamped range, a side effect of its interior-point optimizer's
    /// bound barrier, by an amount that depends on the solver's path; sinew does not.)
    pub untracked_coordinates: Vec<usize>,
    /// Ignored columns, weights naming no IMU, untracked coordinates, unconverged frames, for the user.
    pub warnings: Vec<String>,
}

/// Options of [`run`].
#[derive(Clone, Copy, Debug)]
pub struct ImuIkOptions {
    /// Solver accuracy (default: 4.6's fixed 1e-4).
    pub accuracy: f64,
    /// Iteration cap per frame.
    pub max_iterations: usize,
}

impl Default for ImuIkOptions {
    fn default() -> Self {
        ImuIkOptions { accuracy: OPENSIM_IMU_IK_ACCURACY, max_iterations: 500 }
    }
}

/// Rows of `time_s` kept by `TimeSeriesTable::trim(start, end)`; `None` if none.
pub fn trimmed_rows(time_s: &[f64], range_s: (f64, f64)) -> Option<std::ops::Range<usize>> {
    let first = time_s.iter().position(|&t| t >= range_s.0 - SIGNIFICANT_REAL)?;
    let last = time_s.iter().rposition(|&t| t <= range_s.1 + SIGNIFICANT_REAL)?;
    (first <= last).then_some(first..last + 1)
}

/// Runs IMU IK on `model` (the calibrated model, with its named frames from
/// [`sinew_model::io::osim::load_osim_with_frames`]).
pub fn run(model: &Model, frames: &[NamedFrame], setup: &ImuIkSetup, data: &Orientations, options: &ImuIkOptions) -> Result<ImuIkResult, ImuError> {
    let mut warnings = Vec::new();
    let rows = trimmed_rows(&data.time_s, setup.time_range_s).ok_or_else(|| ImuError::Invalid {
        path: data.path.clone(),
        message: format!(
            "no row in time_range {} to {} s of {} (the file covers {} to {} s)",
            setup.time_range_s.0,
            setup.time_range_s.1,
            setup.file.display(),
            data.time_s[0],
            data.time_s[data.time_s.len() - 1]
        ),
    })?;
    let mut data = data.clone();
    rotate_orientations(&mut data, &space_fixed_xyz(&setup.sensor_to_opensim_rad));

    // 4.6 locks every translational coordinate.
    let mut locked = model.clone();
    for c in &mut locked.coordinates {
        if c.motion_type == MotionType::Translational {
            c.locked = true;
        }
    }
    let tree = Tree::new(&locked);
    let weight_of = |name: &str| setup.orientation_weights.iter().find(|(n, _)| n == name).map_or(1.0, |(_, w)| *w);
    for (n, _) in &setup.orientation_weights {
        if data.column_index(n).is_none() {
            warnings.push(format!("{}: orientation_weights names '{n}', which is not a column of {}; ignored", setup.file.display(), data.path.display()));
        }
    }
    let mut sensors: Vec<(usize, OrientationGoal)> = Vec::new();
    for f in frames {
        if let Some(col) = data.column_index(&f.name) {
            if sensors.iter().any(|(c, _)| *c == col) {
                continue;
            }
            let goal = OrientationGoal {
                name: f.name.clone(),
                node: tree.node_of(f.body),
                sensor_in_body: f.in_body.rotation,
                target_in_ground: Mat3::from_element(f64::NAN),
                weight: weight_of(&f.name),
            };
            sensors.push((col, goal));
        }
    }
    for l in &data.labels {
        if !frames.iter().any(|f| f.name == *l) {
            warnings.push(format!("{}: column '{l}' names no frame of the model; it is not tracked (as OpenSim 4.6 ignores it)", data.path.display()));
        }
    }
    if sensors.is_empty() {
        return Err(ImuError::Invalid {
            path: data.path.clone(),
            message: format!(
                "no column names a frame of the model {} (columns: {}); run the IMU Placer first to add the <body>_imu frames",
                model.source.as_deref().unwrap_or(Path::new("")).display(),
                data.labels.join(", ")
            ),
        });
    }
    let cols: Vec<usize> = sensors.iter().map(|(c, _)| *c).collect();
    let sensor_names: Vec<String> = sensors.iter().map(|(_, g)| g.name.clone()).collect();
    let goals: Vec<Goal> = sensors.into_iter().map(|(_, g)| Goal::Orientation(g)).collect();
    let ik_err = |line: usize, source: IkError| ImuError::Invalid { path: data.path.clone(), message: format!("line {line}: {source}") };
    let mut problem = IkProblem::new(
        &locked,
        &tree,
        goals,
        IkOptions { accuracy: options.accuracy, max_iterations: options.max_iterations, constraint_weight: f64::INFINITY },
    )
    .map_err(|e| ik_err(0, e))?;

    let untracked_coordinates: Vec<usize> = problem
        .free_coordinates()
        .iter()
        .copied()
        .filter(|&k| {
            !problem.goals().iter().any(|g| match g {
                Goal::Orientation(o) => o.weight > 0.0 && tree.mobility_moves(k, o.node),
                _ => false,
            })
        })
        .collect();
    for &k in &untracked_coordinates {
        warnings.push(format!(
            "coordinate '{}' moves no IMU of positive weight: it stays at its default value (OpenSim 4.6 drifts such a coordinate toward the middle of its range)",
            locked.coordinates[k].name
        ));
    }
    let mut q = locked.default_q();
    let n = rows.len();
    let mut result = ImuIkResult {
        time_s: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        sensor_names,
        errors_rad: Vec::with_capacity(n),
        reports: Vec::with_capacity(n),
        untracked_coordinates,
        warnings: Vec::new(),
    };
    let mut first = true;
    for row in rows {
        let line = data.lines[row];
        let mut any = false;
        for (g, &col) in problem.goals_mut().iter_mut().zip(&cols) {
            let g = g.as_orientation_mut().expect("orientation goals only");
            g.target_in_ground = match data.quaternions[row][col] {
                Some(qt) => {
                    any |= g.weight > 0.0;
                    quat_to_rotation(&qt)
                }
                None => Mat3::from_element(f64::NAN),
            };
        }
        if !any {
            return Err(ImuError::Data {
                path: data.path.clone(),
                line,
                message: format!("row {} (time {} s): no tracked IMU has a finite orientation (all NaN or weight 0)", row + 1, data.time_s[row]),
            });
        }
        if first {
            // 4.6 assembles at the first time, then tracks that time again.
            problem.solve(&mut q).map_err(|e| ik_err(line, e))?;
            first = false;
        }
        let report = problem.solve(&mut q).map_err(|e| ik_err(line, e))?;
        if !report.converged {
            warnings.push(format!(
                "{}:{line}: row {} (time {} s): IK did not converge in {} iterations",
                data.path.display(),
                row + 1,
                data.time_s[row],
                report.iterations
            ));
        }
        let kin = problem.kinematics();
        let errs: Vec<f64> = problem
            .goals()
            .iter()
            .map(|g| match g {
                Goal::Orientation(o) if o.target_in_ground.iter().all(|v| v.is_finite()) => o.error_vector(kin).norm(),
                _ => f64::NAN,
            })
            .collect();
        result.time_s.push(data.time_s[row]);
        result.q.push(q.clone());
        result.errors_rad.push(errs);
        result.reports.push(report);
    }
    result.warnings = warnings;
    Ok(result)
}

/// Output file names as 4.6 forms them: `output_motion_file`'s file name (with `.mot` appended
/// when it has no extension; `ik_<orientations file stem>` when not given) and
/// `<that name as written>_orientationErrors.sto` (4.6 appends to the name including its
/// extension: `walking_motion.sto_orientationErrors.sto`).
pub fn output_names(setup: &ImuIkSetup) -> (String, String) {
    let out = setup.output_motion_file.as_deref().and_then(|o| Path::new(o).file_name()).map(|s| s.to_string_lossy().into_owned());
    let out_name = out.unwrap_or_else(|| format!("ik_{}", setup.orientations_file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()));
    let motion = if out_name.contains('.') { out_name.clone() } else { format!("{out_name}.mot") };
    (motion, format!("{out_name}_orientationErrors.sto"))
}

/// Coordinate indices in OpenSim's component order (joints in set order, each joint's
/// coordinates in its order): the column order of 4.6's IK reporter.
pub fn component_order(model: &Model) -> Vec<usize> {
    let mut order: Vec<usize> = (0..model.coordinates.len()).collect();
    order.sort_by_key(|&k| (model.joints[model.coordinates[k].joint.idx()].set_index, k));
    order
}

/// The motion table as 4.6 writes it: every coordinate in component order, rotational ones in
/// degrees (others, including coupled ones such as Rajagopal's `knee_angle_r_beta`, as they are).
pub fn motion_table(model: &Model, result: &ImuIkResult, name: &str) -> StoTable {
    let order = component_order(model);
    let scale = |k: usize| if model.coordinates[k].motion_type == MotionType::Rotational { 180.0 / std::f64::consts::PI } else { 1.0 };
    StoTable {
        metadata: vec![("inDegrees".into(), "yes".into()), ("name".into(), name.into())],
        labels: order.iter().map(|&k| model.coordinates[k].name.clone()).collect(),
        time_s: result.time_s.clone(),
        rows: result.q.iter().map(|q| order.iter().map(|&k| q[k] * scale(k)).collect()).collect(),
    }
}

/// The orientation errors table as 4.6 writes it (rad, one column per sensor).
pub fn errors_table(result: &ImuIkResult) -> StoTable {
    StoTable {
        metadata: vec![("name".into(), "OrientationErrors".into())],
        labels: result.sensor_names.clone(),
        time_s: result.time_s.clone(),
        rows: result.errors_rad.clone(),
    }
}

/// Writes the motion (and, with `report_errors`, the orientation errors) into the setup's
/// `results_directory`, creating it (4.6 creates it too); returns the files written.
pub fn write_outputs(model: &Model, setup: &ImuIkSetup, result: &ImuIkResult) -> Result<Vec<PathBuf>, ImuError> {
    let dir = &setup.results_directory;
    std::fs::create_dir_all(dir).map_err(|source| ImuError::Write { path: dir.clone(), source })?;
    let (motion, errors) = output_names(setup);
    let mut written = Vec::new();
    let mut tables = vec![(dir.join(&motion), motion_table(model, result, &motion))];
    if setup.report_errors {
        tables.push((dir.join(errors), errors_table(result)));
    }
    for (path, t) in tables {
        let mut buf = Vec::new();
        t.write(&mut buf).map_err(|source| ImuError::Write { path: path.clone(), source })?;
        std::fs::write(&path, buf).map_err(|source| ImuError::Write { path: path.clone(), source })?;
        written.push(path);
    }
    Ok(written)
}

/// What [`run_setup`] did.
#[derive(Clone, Debug)]
pub struct ImuIkRun {
    /// The results.
    pub result: ImuIkResult,
    /// The model used.
    pub model_file: PathBuf,
    /// Files written (motion, then orientation errors if reported).
    pub written: Vec<PathBuf>,
}

/// Runs an `<IMUInverseKinematicsTool>` setup on `model_file` (or the setup's), writing into
/// `results_directory` (or the setup's).
pub fn run_setup(setup: &ImuIkSetup, model_file: Option<&Path>, results_directory: Option<&Path>, options: &ImuIkOptions) -> Result<ImuIkRun, ImuError> {
    let model_file = model_file.map(Path::to_path_buf).or_else(|| setup.model_file.clone()).ok_or_else(|| ImuError::Invalid {
        path: setup.file.clone(),
        message: "<IMUInverseKinematicsTool> has no model_file (OpenSim's tutorial sets it from a script): name the calibrated model".into(),
    })?;
    let (model, frames) = sinew_model::io::osim::load_osim_with_frames(&model_file)?;
    let data = Orientations::read(&setup.orientations_file)?;
    let result = run(&model, &frames, setup, &data, options)?;
    let mut s = setup.clone();
    if let Some(d) = results_directory {
        s.results_directory = d.to_path_buf();
    }
    let written = write_outputs(&model, &s, &result)?;
    Ok(ImuIkRun { result, model_file, written })
}
