//! OpenSim 4.6's `InverseKinematicsTool::run` on loaded data: marker and coordinate references
//! from the task set, the frames of the time range, a warm-started solve per frame, and the
//! per-frame marker errors and model marker locations; writers for its three output files.
//!
//! As 4.6 does:
//! - with at least one applied `IKMarkerTask`, only the markers of applied tasks are tracked (with
//!   their weights); with none, every marker of the trial, weight 1;
//! - trial markers the model lacks are ignored (sinew adds a warning naming file and markers), as
//!   are tasks naming markers absent from the trial (warning naming setup, lines and file);
//! - a frame in which no tracked marker is observed keeps the previous pose (warning; in 4.6
//!   Simbody's goal would divide 0 by a zero weight sum);
//! - a marker missing (NaN) in a frame is dropped from that frame's goal, and its error is
//!   reported as 0 (Simbody's `findCurrentMarkerErrorSquared`), while the RMS still divides by
//!   the number of markers in use;
//! - coordinate tasks: `default_value` targets the model default, `manual_value` the task's value,
//!   `from_file` a natural quintic spline (OpenSim's `GCVSplineSet(5, ..)` without smoothing) of
//!   `coordinate_file`'s column (rotational columns converted from degrees if the file says so);
//!   a task on a locked coordinate locks it exactly and is dropped; a task on a coordinate that
//!   is free to satisfy constraints is dropped;
//! - frames from the row nearest `max(start, first time)` to the row nearest `min(end, last
//!   time)`; the first frame starts from the model's default pose, every later one from the
//!   previous solution.

use super::{CoordinateGoal, CoordinateTaskValue, Goal, IkError, IkOptions, IkProblem, IkTask, MarkerGoal};
use sinew_kinematics::Tree;
use sinew_model::io::table::Table;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::spatial::Vec3;
use sinew_model::{Model, MotionType};
use std::io::Write;
use std::path::{Path, PathBuf};

/// What to solve (the setup's settings, or the CLI's defaults).
#[derive(Clone, Debug)]
pub struct IkSettings {
    /// The `IKTaskSet`.
    pub tasks: Vec<IkTask>,
    /// `accuracy`.
    pub accuracy: f64,
    /// `constraint_weight` as read; the tool enforces the constraints whatever its value, as 4.6's
    /// results do (see `run_inverse_kinematics`).
    pub constraint_weight: f64,
    /// `time_range`, s.
    pub time_range_s: (f64, f64),
    /// Record model marker locations per frame.
    pub report_marker_locations: bool,
    /// The setup file (messages), if any.
    pub setup_file: Option<PathBuf>,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            tasks: Vec::new(),
            accuracy: 1e-5,
            constraint_weight: f64::INFINITY,
            time_range_s: (f64::NEG_INFINITY, f64::INFINITY),
            report_marker_locations: false,
            setup_file: None,
        }
    }
}

/// Result of an IK run.
#[derive(Clone, Debug)]
pub struct IkRun {
    /// Model coordinate names (motion columns).
    pub coordinate_names: Vec<String>,
    /// Motion type of each coordinate (rotational columns are written in degrees).
    pub rotational: Vec<bool>,
    /// Frame times, s.
    pub time_s: Vec<f64>,
    /// Coordinates per frame, rad or m.
    pub q: Vec<Vec<f64>>,
    /// Markers in use, in trial order.
    pub marker_names: Vec<String>,
    /// Per frame: total squared error (m^2), RMS error (m), max error (m).
    pub marker_errors: Vec<[f64; 3]>,
    /// Per frame (if asked): model marker locations in ground, m, in `marker_names` order.
    pub marker_locations_m: Vec<Vec<Vec3>>,
    /// Warnings (markers ignored, frames not converged).
    pub warnings: Vec<String>,
    /// Wall time of each frame's solve, s (for benchmarks; not part of any output file).
    pub frame_seconds: Vec<f64>,
    /// Solver iterations of each frame.
    pub frame_iterations: Vec<usize>,
}

/// Errors of an IK run.
#[derive(Debug, thiserror::Error)]
pub enum IkToolError {
    /// The trial has no rows.
    #[error("{file}: the marker trial has no frames")]
    EmptyTrial {
        /// The trial.
        file: PathBuf,
    },
    /// No tracked marker is in the model.
    #[error("{file}: none of the trial's tracked markers is a marker of the model")]
    NoMarkersInCommon {
        /// The trial.
        file: PathBuf,
    },
    /// The time range selects no frame.
    #[error("{file}: time range {start}..{end} s does not overlap the trial ({first}..{last} s)")]
    TimeRangeOutside {
        /// The trial.
        file: PathBuf,
        /// Requested start, s.
        start: f64,
        /// Requested end, s.
        end: f64,
        /// First trial time, s.
        first: f64,
        /// Last trial time, s.
        last: f64,
    },
    /// A coordinate task names no model coordinate.
    #[error("{setup}:{line}: IKCoordinateTask '{name}': the model has no such coordinate")]
    UnknownCoordinate {
        /// Setup file.
        setup: String,
        /// Line.
        line: u32,
        /// Coordinate.
        name: String,
    },
    /// A `from_file` task without data.
    #[error("{setup}:{line}: IKCoordinateTask '{name}' is from_file but {reason}")]
    CoordinateData {
        /// Setup file.
        setup: String,
        /// Line.
        line: u32,
        /// Coordinate.
        name: String,
        /// What is missing.
        reason: String,
    },
    /// The solver refused the problem or a frame.
    #[error("{file}: {source}")]
    Solver {
        /// The trial.
        file: PathBuf,
        /// Cause.
        source: IkError,
    },
    /// Frame solve failure.
    #[error("{file}: frame {frame} (t = {time_s} s): {source}")]
    Frame {
        /// The trial.
        file: PathBuf,
        /// Trial row (0-based).
        frame: usize,
        /// Time, s.
        time_s: f64,
        /// Cause.
        source: IkError,
    },
}

enum CoordTarget {
    Constant(f64),
    Spline(DataSpline),
}

/// Runs IK on a trial: see the module doc for OpenSim's rules.
pub fn run_inverse_kinematics(
    model: &Model,
    markers: &MarkerTrajectories,
    coordinate_data: Option<&Table>,
    settings: &IkSettings,
) -> Result<IkRun, IkToolError> {
    let file = markers.path.clone();
    let setup = settings.setup_file.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "(no setup)".into());
    if markers.time_s.is_empty() {
        return Err(IkToolError::EmptyTrial { file });
    }
    let mut warnings = Vec::new();
    let tree = Tree::new(model);
    // Marker weights from the applied marker tasks.
    let marker_tasks: Vec<(&str, f64, u32)> = settings
        .tasks
        .iter()
        .filter_map(|t| match t {
            IkTask::Marker { name, apply: true, weight, line } => Some((name.as_str(), *weight, *line)),
            _ => None,
        })
        .collect();
    let absent: Vec<String> = marker_tasks.iter().filter(|t| markers.marker_index(t.0).is_none()).map(|t| format!("'{}' (line {})", t.0, t.2)).collect();
    if !absent.is_empty() {
        warnings.push(format!("{setup}: IKMarkerTask(s) naming markers that {} does not have, ignored: {}", file.display(), absent.join(", ")));
    }
    let mut not_in_model = Vec::new();
    let mut goals = Vec::new();
    let mut marker_cols = Vec::new();
    let mut marker_names = Vec::new();
    for (col, name) in markers.marker_names.iter().enumerate() {
        let weight = if marker_tasks.is_empty() {
            1.0
        } else {
            match marker_tasks.iter().find(|t| t.0 == name) {
                Some(t) => t.1,
                None => continue,
            }
        };
        let Some(mk) = model.markers.iter().find(|m| &m.name == name) else {
            not_in_model.push(format!("'{name}'"));
            continue;
        };
        goals.push(Goal::Marker(MarkerGoal {
            name: name.clone(),
            node: tree.node_of(mk.body),
            station_m: mk.location_m,
            target_in_ground_m: Vec3::zeros(),
            weight,
        }));
        marker_cols.push(col);
        marker_names.push(name.clone());
    }
    if !not_in_model.is_empty() {
        warnings.push(format!("{}: marker(s) the model does not have, ignored: {}", file.display(), not_in_model.join(", ")));
    }
    if goals.is_empty() {
        return Err(IkToolError::NoMarkersInCommon { file });
    }
    let nm = goals.len();
    // Coordinate tasks.
    let mut q0 = model.default_q();
    let mut coord_targets = Vec::new();
    for t in &settings.tasks {
        let IkTask::Coordinate { name, apply: true, weight, value, line } = t else { continue };
        let Some(cid) = model.coord_id(name) else {
            return Err(IkToolError::UnknownCoordinate { setup: setup.clone(), line: *line, name: name.clone() });
        };
        let c = &model.coordinates[cid.idx()];
        let target = match value {
            CoordinateTaskValue::Default => CoordTarget::Constant(c.default_value),
            CoordinateTaskValue::Manual(v) => CoordTarget::Constant(*v),
            CoordinateTaskValue::FromFile => {
                let bad = |reason: String| IkToolError::CoordinateData { setup: setup.clone(), line: *line, name: name.clone(), reason };
                let table = coordinate_data.ok_or_else(|| bad("no coordinate_file is given".into()))?;
                let col = table.column(name).ok_or_else(|| bad(format!("the coordinate file has no column '{name}'")))?;
                let k = if table.in_degrees && c.motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
                let y: Vec<f64> = col.iter().map(|v| v * k).collect();
                CoordTarget::Spline(DataSpline::natural_quintic(&table.time, &y).map_err(|e| bad(format!("its column cannot be splined: {e}")))?)
            }
        };
        if c.locked {
            continue;
        }
        if c.free_to_satisfy_constraints {
            continue;
        }
        coord_targets.push((goals.len(), target));
        goals.push(Goal::Coordinate(CoordinateGoal { name: name.clone(), coordinate: cid, target: 0.0, weight: *weight }));
    }
    // Locked coordinates are held exactly whether or not a task names them (4.6 lockQ's those with
    // a task; the others stay at their default through the lock constraint, which 4.6's solution
    // satisfies exactly: leg39's locked pelvis_tilt is 0 in every frame).
    // 4.6 quirk: a finite constraint_weight does not soften the constraints in what the tool writes:
    // leg39's setup has constraint_weight 20, yet 4.6's motion satisfies its five
    // CoordinateCouplerConstraints to 1e-11 (a weight-20 penalty would leave errors near 2e-5).
    // So the tool always enforces them; `IkOptions::constraint_weight` keeps the penalty form for
    // library users.
    let options = IkOptions { accuracy: settings.accuracy, max_iterations: 500, constraint_weight: f64::INFINITY };
    let mut problem = IkProblem::new(model, &tree, goals, options).map_err(|source| IkToolError::Solver { file: file.clone(), source })?;
    // Frames.
    let (t_first, t_last) = (markers.time_s[0], *markers.time_s.last().unwrap());
    let start = t_first.max(settings.time_range_s.0);
    let end = t_last.min(settings.time_range_s.1);
    if !(end >= start) {
        return Err(IkToolError::TimeRangeOutside { file, start: settings.time_range_s.0, end: settings.time_range_s.1, first: t_first, last: t_last });
    }
    let (i0, i1) = (nearest_row(&markers.time_s, start), nearest_row(&markers.time_s, end));
    let n = i1 + 1 - i0;
    let mut run = IkRun {
        coordinate_names: model.coordinates.iter().map(|c| c.name.clone()).collect(),
        rotational: model.coordinates.iter().map(|c| c.motion_type == MotionType::Rotational).collect(),
        time_s: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        marker_names,
        marker_errors: Vec::with_capacity(n),
        marker_locations_m: Vec::new(),
        warnings,
        frame_seconds: Vec::with_capacity(n),
        frame_iterations: Vec::with_capacity(n),
    };
    let (mut unconverged, mut blind) = (Vec::new(), Vec::new());
    for row in i0..=i1 {
        let t = markers.time_s[row];
        for (g, &col) in problem.goals_mut()[..nm].iter_mut().zip(&marker_cols) {
            let m = g.as_marker_mut().expect("marker goals first");
            m.target_in_ground_m = markers.positions_m[row][col].unwrap_or_else(|| Vec3::repeat(f64::NAN));
        }
        for (gi, target) in &coord_targets {
            let v = match target {
                CoordTarget::Constant(v) => *v,
                CoordTarget::Spline(s) => s.eval(t, 0),
            };
            problem.goals_mut()[*gi].as_coordinate_mut().expect("coordinate goal").target = v;
        }
        if problem.active_marker_count() == 0 {
            blind.push(t);
        }
        let clock = std::time::Instant::now();
        let rep = problem.solve(&mut q0).map_err(|source| IkToolError::Frame { file: file.clone(), frame: row, time_s: t, source })?;
        run.frame_seconds.push(clock.elapsed().as_secs_f64());
        run.frame_iterations.push(rep.iterations);
        if !rep.converged {
            unconverged.push(t);
        }
        let kin = problem.kinematics();
        let (mut total, mut max) = (0.0f64, 0.0f64);
        let mut locs = Vec::new();
        for g in &problem.goals()[..nm] {
            let m = g.as_marker().expect("marker goal");
            let p = m.location_in_ground(kin);
            let e2 = if m.target_in_ground_m.iter().all(|v| v.is_finite()) { (p - m.target_in_ground_m).norm_squared() } else { 0.0 };
            total += e2;
            max = max.max(e2);
            if settings.report_marker_locations {
                locs.push(p);
            }
        }
        run.marker_errors.push([total, (total / nm as f64).sqrt(), max.sqrt()]);
        if settings.report_marker_locations {
            run.marker_locations_m.push(locs);
        }
        run.time_s.push(t);
        run.q.push(q0.clone());
    }
    if !blind.is_empty() {
        run.warnings.push(format!(
            "{}: {} frame(s) with no tracked marker observed keep the previous frame's pose (first at t = {} s)",
            file.display(),
            blind.len(),
            blind[0]
        ));
    }
    if !unconverged.is_empty() {
        run.warnings.push(format!(
            "{}: {} frame(s) stopped at the iteration cap before reaching accuracy {} (first at t = {} s)",
            file.display(),
            unconverged.len(),
            settings.accuracy,
            unconverged[0]
        ));
    }
    Ok(run)
}

/// Row whose time is nearest `t` (the later on a tie), as 4.6's `getNearestRowIndexForTime`.
fn nearest_row(times: &[f64], t: f64) -> usize {
    let i = times.partition_point(|&x| x < t);
    if i == 0 {
        0
    } else if i >= times.len() {
        times.len() - 1
    } else if times[i] - t <= t - times[i - 1] {
        i
    } else {
        i - 1
    }
}

const MOT_DESCRIPTION: &str = "\nUnits are S.I. units (second, meters, Newtons, ...)\nIf the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).\n\n";

fn header(w: &mut dyn Write, name: &str, rows: usize, cols: usize, in_degrees: bool, description: &str) -> std::io::Result<()> {
    write!(w, "{name}\nversion=1\nnRows={rows}\nnColumns={cols}\ninDegrees={}\n{description}endheader\n", if in_degrees { "yes" } else { "no" })
}

fn number(w: &mut dyn Write, v: f64) -> std::io::Result<()> {
    write!(w, "\t{v:>16.8}")
}

/// Writes the motion as OpenSim's Kinematics reporter prints it (`Coordinates`, degrees for
/// rotational coordinates, 8 decimals).
pub fn write_motion(run: &IkRun, w: &mut dyn Write) -> std::io::Result<()> {
    header(w, "Coordinates", run.time_s.len(), run.coordinate_names.len() + 1, true, MOT_DESCRIPTION)?;
    write!(w, "time")?;
    for n in &run.coordinate_names {
        write!(w, "\t{n}")?;
    }
    writeln!(w)?;
    for (t, q) in run.time_s.iter().zip(&run.q) {
        write!(w, "{t:>16.8}")?;
        for (v, rot) in q.iter().zip(&run.rotational) {
            number(w, if *rot { v.to_degrees() } else { *v })?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes `<name>_ik_marker_errors.sto` (`Model Marker Errors from IK`).
pub fn write_marker_errors(run: &IkRun, w: &mut dyn Write) -> std::io::Result<()> {
    header(w, "Model Marker Errors from IK", run.time_s.len(), 4, false, "")?;
    writeln!(w, "time\ttotal_squared_error\tmarker_error_RMS\tmarker_error_max")?;
    for (t, e) in run.time_s.iter().zip(&run.marker_errors) {
        write!(w, "{t:>16.8}")?;
        for v in e {
            number(w, *v)?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes `<name>_ik_model_marker_locations.sto` (`Model Marker Locations from IK`, m).
pub fn write_marker_locations(run: &IkRun, w: &mut dyn Write) -> std::io::Result<()> {
    header(w, "Model Marker Locations from IK", run.marker_locations_m.len(), 3 * run.marker_names.len() + 1, false, "")?;
    write!(w, "time")?;
    for n in &run.marker_names {
        write!(w, "\t{n}_tx\t{n}_ty\t{n}_tz")?;
    }
    writeln!(w)?;
    for (t, locs) in run.time_s.iter().zip(&run.marker_locations_m) {
        write!(w, "{t:>16.8}")?;
        for p in locs {
            for a in 0..3 {
                number(w, p[a])?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

/// File names of the outputs in `dir` for tool name `name`.
pub fn output_paths(dir: &Path, name: &str) -> (PathBuf, PathBuf) {
    (dir.join(format!("{name}_ik_marker_errors.sto")), dir.join(format!("{name}_ik_model_marker_locations.sto")))
}

#[cfg(test)]
mod tests {
    #[test]
    fn nearest_row_takes_the_later_row_on_a_tie() {
        let t = [0.0, 0.1, 0.2, 0.3];
        assert_eq!(super::nearest_row(&t, -1.0), 0);
        assert_eq!(super::nearest_row(&t, 0.14), 1);
        assert_eq!(super::nearest_row(&t, 0.16), 2);
        assert_eq!(super::nearest_row(&[0.0, 1.0], 0.5), 1);
        assert_eq!(super::nearest_row(&t, 7.0), 3);
    }
}
