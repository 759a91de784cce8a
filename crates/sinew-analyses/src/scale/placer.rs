//! OpenSim 4.6's MarkerPlacer: IK on the averaged static pose, then every non-fixed model marker
//! moved onto its measured position (expressed in its body). The IK is the `ik` module's solver
//! ([`crate::ik::IkProblem`]) with the placer's own rules:
//! - `time_range` is clamped to the trial's first and last time;
//! - the IK target of each trial marker is the mean of its positions at the times in
//!   `[t0, t1]` (`TimeSeriesTable::averageRow`; a marker missing in one of those rows is dropped
//!   from the IK);
//! - the position markers are moved to is `MarkerData::averageFrames` over `findFrameRange(t0,
//!   t1)`, missing samples skipped (a marker never seen keeps its location, with a note);
//! - model markers the trial lacks are deleted (`deleteUnusedMarkers`);
//! - marker weights: the weight of an applied `IKMarkerTask`, otherwise 1 (MarkersReference's
//!   default weight: a marker without a task, or whose task is not applied, still counts);
//! - coordinate tasks: `default_value` (the coordinate's default), `manual_value`;
//!   `from_file` is not supported;
//! - the IK starts from the default pose. 4.6's placer leaves AssemblySolver's accuracy at
//!   1e-4, which stops its IK up to 6e-3 rad from the optimum on the shipped setups; sinew
//!   solves to [`PlacerOptions::accuracy`] (default 1e-9).

use super::setup::{CoordinateTaskValue, IkTask, MarkerPlacerSetup};
use super::ScaleError;
use crate::ik::{CoordinateGoal, Goal, IkOptions, IkProblem, MarkerGoal};
use sinew_kinematics::Tree;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::math::spatial::{Transform, Vec3};
use sinew_model::model::Model;
use std::collections::HashMap;
use std::path::Path;

/// Options of [`place_markers`].
#[derive(Clone, Copy, Debug)]
pub struct PlacerOptions {
    /// IK accuracy (see [`IkOptions::accuracy`]).
    pub accuracy: f64,
    /// IK iteration cap.
    pub max_iterations: usize,
}

impl Default for PlacerOptions {
    fn default() -> Self {
        PlacerOptions { accuracy: 1e-9, max_iterations: 10000 }
    }
}

/// What the placer found.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The static pose (coordinate order, rad or m).
    pub q: Vec<f64>,
    /// Time of the static pose (the clamped start of `time_range`), s.
    pub time_s: f64,
    /// The IK objective at the pose (Simbody's assembler goal).
    pub cost: f64,
    /// Per IK marker: name, squared error at the solution, m^2.
    pub marker_squared_errors: Vec<(String, f64)>,
    /// IK iterations and convergence.
    pub iterations: usize,
    /// True if the IK met its stopping test.
    pub converged: bool,
    /// Notes (markers deleted or not moved).
    pub notes: Vec<String>,
}

/// The averaged static trial: the clamped time range, the IK target and the averaged position
/// of every trial marker (NaN where none).
struct StaticTrial {
    t0: f64,
    target: Vec<Vec3>,
    pose: Vec<Vec3>,
}

fn static_trial(setup: &MarkerPlacerSetup, setup_file: &Path, trial: &MarkerTrajectories) -> Result<StaticTrial, ScaleError> {
    let at = |line: u32, element: &str, message: String| ScaleError::Setup { path: setup_file.to_path_buf(), line, element: element.to_string(), message };
    let file = trial.path.display().to_string();
    let times = &trial.time_s;
    let (first, last) = (times[0], times[times.len() - 1]);
    let t0 = setup.time_range_s.0.max(first);
    let t1 = setup.time_range_s.1.min(last);
    if !(t1 > t0) {
        return Err(at(
            setup.line,
            "<MarkerPlacer>",
            format!("time_range {} .. {} s leaves no interval of the static trial {file} ({first} .. {last} s)", setup.time_range_s.0, setup.time_range_s.1),
        ));
    }
    let nm = trial.marker_names.len();
    // IK target: averageRow over [t0, t1]; the markers' new places: averageFrames.
    let rows: Vec<usize> = (0..times.len()).filter(|&i| times[i] >= t0 && times[i] <= t1).collect();
    let (i0, i1) = super::scaler::find_frame_range(times, t0, t1);
    let mut target = vec![Vec3::repeat(f64::NAN); nm];
    let mut pose = vec![Vec3::repeat(f64::NAN); nm];
    let unit = match trial.units.as_str() {
        "mm" => 1e-3,
        "cm" => 1e-2,
        _ => 1.0,
    };
    for k in 0..nm {
        let mut sum = Vec3::zeros();
        let mut ok = true;
        for &i in &rows {
            match trial.positions_m[i][k] {
                Some(p) => sum += p,
                None => ok = false,
            }
        }
        if ok && !rows.is_empty() {
            target[k] = sum / rows.len() as f64;
        }
        let seen: Vec<Vec3> = (i0..=i1).filter_map(|i| trial.positions_m[i][k]).collect();
        if !seen.is_empty() {
            pose[k] = seen.iter().sum::<Vec3>() / seen.len() as f64;
        }
        if setup.max_marker_movement > 0.0 && !seen.is_empty() {
            for a in 0..3 {
                let (lo, hi) = seen.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[a]), h.max(p[a])));
                if hi - lo > setup.max_marker_movement * unit {
                    return Err(at(
                        setup.line,
                        "<max_marker_movement>",
                        format!(
                            "marker '{}' of {file} moves {} {} along axis {a} between {t0} and {t1} s, more than max_marker_movement {}",
                            trial.marker_names[k],
                            (hi - lo) / unit,
                            trial.units,
                            setup.max_marker_movement
                        ),
                    ));
                }
            }
        }
    }
    Ok(StaticTrial { t0, target, pose })
}

/// Deletes the model markers the trial lacks (`deleteUnusedMarkers`); a note if any.
fn delete_unused_markers(model: &mut Model, trial: &MarkerTrajectories, notes: &mut Vec<String>) {
    let before = model.markers.len();
    model.markers.retain(|m| trial.marker_index(&m.name).is_some());
    if model.markers.len() < before {
        notes.push(format!(
            "{} model markers that {} does not have were deleted (as OpenSim's MarkerPlacer does)",
            before - model.markers.len(),
            trial.path.display()
        ));
    }
}

fn goals(
    model: &Model,
    tree: &Tree,
    setup: &MarkerPlacerSetup,
    setup_file: &Path,
    trial: &MarkerTrajectories,
    st: &StaticTrial,
) -> Result<Vec<Goal>, ScaleError> {
    let at = |line: u32, element: &str, message: String| ScaleError::Setup { path: setup_file.to_path_buf(), line, element: element.to_string(), message };
    let weights: HashMap<&str, f64> = setup
        .tasks
        .iter()
        .filter_map(|t| match t {
            IkTask::Marker { name, apply: true, weight, .. } => Some((name.as_str(), *weight)),
            _ => None,
        })
        .collect();
    let mut goals = Vec::new();
    for (k, name) in trial.marker_names.iter().enumerate() {
        let Some(mk) = model.markers.iter().find(|m| &m.name == name) else { continue };
        goals.push(Goal::Marker(MarkerGoal {
            name: name.clone(),
            node: tree.node_of(mk.body),
            station_m: mk.location_m,
            target_in_ground_m: st.target[k],
            weight: weights.get(name.as_str()).copied().unwrap_or(1.0),
        }));
    }
    if goals.is_empty() {
        return Err(at(setup.line, "<MarkerPlacer>", format!("no marker of {} is a marker of model '{}'", trial.path.display(), model.name)));
    }
    for t in &setup.tasks {
        let IkTask::Coordinate { name, apply: true, weight, value: target, line } = t else { continue };
        let element = format!("<IKCoordinateTask name=\"{name}\">");
        let c = model.coord_id(name).ok_or_else(|| at(*line, &element, format!("model '{}' has no coordinate '{name}'", model.name)))?;
        let value = match target {
            CoordinateTaskValue::Default => model.coordinates[c.idx()].default_value,
            CoordinateTaskValue::Manual(v) => *v,
            CoordinateTaskValue::FromFile => return Err(at(*line, &element, "value_type from_file is not supported by sinew's MarkerPlacer".into())),
        };
        goals.push(Goal::Coordinate(CoordinateGoal { name: name.clone(), coordinate: c, target: value, weight: *weight }));
    }
    Ok(goals)
}

fn move_markers(
    model: &mut Model,
    fixed: &HashMap<String, bool>,
    trial: &MarkerTrajectories,
    st: &StaticTrial,
    poses: &[Transform],
    tree: &Tree,
    notes: &mut Vec<String>,
) {
    for m in model.markers.iter_mut() {
        if fixed.get(&m.name).copied().unwrap_or(false) {
            continue;
        }
        let k = trial.marker_index(&m.name).expect("kept markers are in the trial");
        if st.pose[k].iter().any(|v| v.is_nan()) {
            notes.push(format!("marker '{}' has no position in {} in the time range: not moved", m.name, trial.path.display()));
            continue;
        }
        m.location_m = poses[tree.node_of(m.body).idx()].apply_inverse(&st.pose[k]);
    }
}

/// Runs the MarkerPlacer on `model` (already scaled); `fixed` gives each marker's `fixed` flag.
pub fn place_markers(
    model: &mut Model,
    fixed: &HashMap<String, bool>,
    setup: &MarkerPlacerSetup,
    setup_file: &Path,
    trial: &MarkerTrajectories,
    options: &PlacerOptions,
) -> Result<Placement, ScaleError> {
    let q0 = model.default_q();
    place_markers_from(model, fixed, setup, setup_file, trial, options, &q0)
}

/// [`place_markers`] with its IK started from the pose `q0` (coordinate order) instead of the
/// default pose (e.g. to check that another solver's static pose is, or is not, a minimum).
pub fn place_markers_from(
    model: &mut Model,
    fixed: &HashMap<String, bool>,
    setup: &MarkerPlacerSetup,
    setup_file: &Path,
    trial: &MarkerTrajectories,
    options: &PlacerOptions,
    q0: &[f64],
) -> Result<Placement, ScaleError> {
    let at = |message: String| ScaleError::Setup { path: setup_file.to_path_buf(), line: setup.line, element: "<MarkerPlacer>".into(), message };
    let st = static_trial(setup, setup_file, trial)?;
    let mut notes = Vec::new();
    delete_unused_markers(model, trial, &mut notes);
    let tree = Tree::new(model);
    let goals = goals(model, &tree, setup, setup_file, trial, &st)?;
    let mut problem =
        IkProblem::new(model, &tree, goals, IkOptions { accuracy: options.accuracy, max_iterations: options.max_iterations, ..Default::default() })
            .map_err(|e| at(e.to_string()))?;
    let mut q = q0.to_vec();
    let report = problem.solve(&mut q).map_err(|e| at(format!("static pose at t = {} s: {e}", st.t0)))?;
    let marker_squared_errors = problem
        .goals()
        .iter()
        .enumerate()
        .filter_map(|(i, g)| g.as_marker().and_then(|m| problem.marker_squared_error(i).map(|e| (m.name.clone(), e))))
        .collect();
    let poses: Vec<Transform> = problem.kinematics().node_pose.clone();
    drop(problem);
    move_markers(model, fixed, trial, &st, &poses, &tree, &mut notes);
    Ok(Placement { q, time_s: st.t0, cost: report.cost, marker_squared_errors, iterations: report.iterations, converged: report.converged, notes })
}

/// The placer's steps with a given static pose `q` instead of its IK (for checking the marker
/// moves against another solver's pose): markers the trial lacks deleted, non-fixed markers
/// moved; returns the IK objective at `q` (Simbody's assembler goal, see [`crate::ik`]).
pub fn place_markers_at_pose(
    model: &mut Model,
    fixed: &HashMap<String, bool>,
    setup: &MarkerPlacerSetup,
    setup_file: &Path,
    trial: &MarkerTrajectories,
    q: &[f64],
) -> Result<f64, ScaleError> {
    let at = |message: String| ScaleError::Setup { path: setup_file.to_path_buf(), line: setup.line, element: "<MarkerPlacer>".into(), message };
    let st = static_trial(setup, setup_file, trial)?;
    let mut notes = Vec::new();
    delete_unused_markers(model, trial, &mut notes);
    let tree = Tree::new(model);
    let goals = goals(model, &tree, setup, setup_file, trial, &st)?;
    let mut problem = IkProblem::new(model, &tree, goals, IkOptions { max_iterations: 0, ..Default::default() }).map_err(|e| at(e.to_string()))?;
    let mut qq = q.to_vec();
    let report = problem.solve(&mut qq).map_err(|e| at(e.to_string()))?;
    if qq.iter().zip(q).any(|(a, b)| a != b) {
        return Err(at("the given pose is outside a coordinate's range or violates a coupler constraint".into()));
    }
    let poses: Vec<Transform> = problem.kinematics().node_pose.clone();
    drop(problem);
    move_markers(model, fixed, trial, &st, &poses, &tree, &mut notes);
    Ok(report.cost)
}

/// The static pose as OpenSim's placer writes it (`output_motion_file`): one row at the pose's
/// time, each coordinate's value and speed (0) under its state path, `inDegrees=no`. (4.6 also
/// writes the muscles' states; sinew writes the coordinates only.)
pub fn write_static_motion(model: &Model, placement: &Placement, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let nq = model.coordinates.len();
    writeln!(w, "static pose\nversion=1\nnRows=1\nnColumns={}\ninDegrees=no\nendheader", 1 + 2 * nq)?;
    let mut header = String::from("time");
    let mut row = format!("{:?}", placement.time_s);
    for (i, c) in model.coordinates.iter().enumerate() {
        let j = &model.joints[c.joint.idx()].name;
        header.push_str(&format!("\t/jointset/{j}/{}/value\t/jointset/{j}/{}/speed", c.name, c.name));
        row.push_str(&format!("\t{:?}\t0", placement.q[i]));
    }
    writeln!(w, "{header}\n{row}")
}

/// A `<MarkerSet>` document of the model's markers (`output_marker_file`).
pub fn marker_set_xml(model: &Model, fixed: &HashMap<String, bool>) -> String {
    let mut out =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40600\">\n\t<MarkerSet name=\"markerset\">\n\t\t<objects>\n");
    for m in &model.markers {
        let frame = if m.body.0 == 0 { "/ground".to_string() } else { format!("/bodyset/{}", model.bodies[m.body.idx()].name) };
        out.push_str(&format!(
            "\t\t\t<Marker name=\"{}\">\n\t\t\t\t<socket_parent_frame>{frame}</socket_parent_frame>\n\t\t\t\t<location>{:?} {:?} {:?}</location>\n\t\t\t\t<fixed>{}</fixed>\n\t\t\t</Marker>\n",
            m.name,
            m.location_m[0],
            m.location_m[1],
            m.location_m[2],
            fixed.get(&m.name).copied().unwrap_or(false)
        ));
    }
    out.push_str("\t\t</objects>\n\t\t<groups />\n\t</MarkerSet>\n</OpenSimDocument>\n");
    out
}
