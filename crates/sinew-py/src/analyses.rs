//! The CLI's analyses: `muscle_analysis`, `inverse_dynamics`, `static_optimization` and
//! `joint_reaction`, each the same library calls in the same order as its subcommand in
//! `crates/sinew-cli/src/cmd/`, with numpy arrays and column names in the results.

use crate::{array1, array2, err, warn, Model, Motion};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sinew_analyses::applied_forces::{ActuatorForces, ModelForces, ModelForcesOptions};
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::motion::{map_table_with, MappedMotion, MissingCoordinate};
use sinew_analyses::muscle_analysis::{run_muscle_analysis, unlocked_coordinates, MomentArmMethod, MuscleAnalysisOptions};
use sinew_analyses::preprocess::{analysis_states, PreparedMotion};
use sinew_analyses::so::{analysis_rows, run_static_optimization, FrameStatus, SoSettings};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::table::Table;
use std::path::PathBuf;
use std::sync::Arc;

/// `(start, end)` as the CLI's `--start/--end`: open-ended where not given, `None` if neither is.
fn range(start: Option<f64>, end: Option<f64>) -> PyResult<Option<(f64, f64)>> {
    let r = match (start, end) {
        (None, None) => return Ok(None),
        (s, e) => (s.unwrap_or(f64::NEG_INFINITY), e.unwrap_or(f64::INFINITY)),
    };
    if r.0.is_nan() || r.1.is_nan() || r.0 > r.1 {
        return Err(err(format!("the time range [{}, {}] is not an ascending pair of times", r.0, r.1)));
    }
    Ok(Some(r))
}

/// Maps a motion argument onto the model (as `ModelMotion::load` of the CLI).
fn mapped(py: Python<'_>, model: &Model, motion: &Bound<'_, PyAny>, ignore_extra_columns: bool) -> PyResult<(Motion, MappedMotion)> {
    let m = Motion::from_arg(py, motion)?;
    let mapped = map_table_with(&model.inner, &m.table, &m.path, ignore_extra_columns).map_err(err)?;
    Ok((m, mapped))
}

/// Reads an ExternalLoads file (relative data files from the working directory, as the CLI).
fn external_loads(py: Python<'_>, model: &sinew_model::Model, path: Option<PathBuf>) -> PyResult<Option<ExternalLoads>> {
    let Some(p) = path else { return Ok(None) };
    let cwd = std::env::current_dir().map_err(|e| err(format!("reading the working directory: {e}")))?;
    py.detach(|| ExternalLoads::load(&p, model, &cwd)).map(Some).map_err(err)
}

/// Comma-separated names or a list of names.
fn names(arg: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(s) = arg.extract::<String>() {
        return Ok(s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect());
    }
    arg.extract()
}

/// MuscleAnalysis results: per frame and muscle, lengths, lengthening speeds and moment arms.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct MuscleAnalysisResult {
    /// Frame times, s (frames).
    time: Py<PyArray1<f64>>,
    /// Muscle names (columns).
    names: Vec<String>,
    /// Muscle-tendon lengths, m (frames x muscles).
    length: Py<PyArray2<f64>>,
    /// Lengthening speeds, m/s (frames x muscles).
    speed: Py<PyArray2<f64>>,
    /// Coordinates of the moment arms.
    coordinates: Vec<String>,
    /// Moment arms, m (coordinates x frames x muscles).
    moment_arm: Py<PyArray3<f64>>,
}

#[pymethods]
impl MuscleAnalysisResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("<sinew.MuscleAnalysisResult: {} frames, {} muscles, {} coordinates>", self.time.bind(py).shape()[0], self.names.len(), self.coordinates.len())
    }
}

/// Lengths, speeds and moment arms of every muscle along a motion, as `sinew muscle-analysis`
/// (moment arms about every unlocked coordinate unless `coordinates` names some).
#[pyfunction]
#[pyo3(signature = (model, motion, coordinates = None, length_derivative = false, ignore_extra_columns = false))]
fn muscle_analysis(
    py: Python<'_>,
    model: &Model,
    motion: &Bound<'_, PyAny>,
    coordinates: Option<Vec<String>>,
    length_derivative: bool,
    ignore_extra_columns: bool,
) -> PyResult<MuscleAnalysisResult> {
    let (m, mapped) = mapped(py, model, motion, ignore_extra_columns)?;
    let md = &model.inner;
    let coords = match coordinates {
        None => unlocked_coordinates(md),
        Some(list) => list
            .iter()
            .map(|c| md.coord_id(c).map(|i| i.idx()).ok_or_else(|| err(format!("{}: model '{}' has no coordinate '{c}'", model.path.display(), md.name))))
            .collect::<PyResult<_>>()?,
    };
    let method = if length_derivative { MomentArmMethod::LengthDerivative } else { MomentArmMethod::GeneralizedForce };
    let ma = py
        .detach(|| -> Result<_, String> {
            let states = mapped.states(md, MissingCoordinate::Zero, &m.path).map_err(|e| e.to_string())?;
            let tree = Tree::new(md);
            let paths = PathSet::new(md, &tree);
            Ok(run_muscle_analysis(md, &tree, &paths, &states, &MuscleAnalysisOptions { coords: coords.clone(), method, muscles_only: true }))
        })
        .map_err(err)?;
    let n = ma.names.len();
    let arms: Vec<Vec<Vec<f64>>> = ma.moment_arm_m.iter().map(|rows| if rows.is_empty() { Vec::new() } else { rows.clone() }).collect();
    let moment_arm = if arms.is_empty() || ma.time.is_empty() || n == 0 {
        PyArray1::<f64>::zeros(py, 0, false).reshape([arms.len(), ma.time.len(), n])?
    } else {
        PyArray3::from_vec3(py, &arms).map_err(|e| err(format!("internal: {e}")))?
    };
    Ok(MuscleAnalysisResult {
        time: array1(py, &ma.time).unbind(),
        length: array2(py, &ma.length_m, n)?.unbind(),
        speed: array2(py, &ma.speed_mps, n)?.unbind(),
        coordinates: coords.iter().map(|&c| md.coordinates[c].name.clone()).collect(),
        moment_arm: moment_arm.unbind(),
        names: ma.names,
    })
}

/// A table of values over time with its column names (inverse dynamics, joint reactions).
#[pyclass(module = "sinew", frozen, get_all)]
pub struct TableResult {
    /// What the table holds (`Inverse Dynamics`, `Joint Reaction Loads`).
    kind: String,
    /// Frame times, s (frames).
    time: Py<PyArray1<f64>>,
    /// Column names.
    names: Vec<String>,
    /// Values, frames x columns (SI: N m, N, m).
    values: Py<PyArray2<f64>>,
}

#[pymethods]
impl TableResult {
    /// The column named `name` (frames).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let j = self.names.iter().position(|n| n == name).ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(name.to_string()))?;
        let v = self.values.bind(py);
        v.call_method1("__getitem__", ((pyo3::types::PySlice::full(py), j),))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("<sinew.TableResult '{}': {} frames x {} columns>", self.kind, self.time.bind(py).shape()[0], self.names.len())
    }
}

pub(crate) fn table_result(py: Python<'_>, kind: &str, time: &[f64], names: Vec<String>, rows: &[Vec<f64>]) -> PyResult<TableResult> {
    Ok(TableResult { kind: kind.into(), time: array1(py, time).unbind(), values: array2(py, rows, names.len())?.unbind(), names })
}

/// Net joint moments and forces along a motion, as `sinew inverse-dynamics` (OpenSim's
/// InverseDynamicsTool: muscles excluded, constraints ignored; gravity, inertia, PathSprings and
/// the ExternalLoads file's forces included; optional low-pass filter of the coordinates, Hz).
#[pyfunction]
#[pyo3(signature = (model, motion, external_loads = None, lowpass_hz = None, start = None, end = None, ignore_extra_columns = false))]
#[allow(clippy::too_many_arguments)]
fn inverse_dynamics(
    py: Python<'_>,
    model: &Model,
    motion: &Bound<'_, PyAny>,
    external_loads: Option<PathBuf>,
    lowpass_hz: Option<f64>,
    start: Option<f64>,
    end: Option<f64>,
    ignore_extra_columns: bool,
) -> PyResult<TableResult> {
    let (m, mapped) = mapped(py, model, motion, ignore_extra_columns)?;
    let md = &model.inner;
    let range = range(start, end)?;
    let prepared = py.detach(|| PreparedMotion::new(md, &mapped, lowpass_hz, MissingCoordinate::Default, &m.path)).map_err(err)?;
    let external = external_loads_checked(py, md, external_loads, &prepared.times_in(range))?;
    let id = py.detach(|| {
        let tree = Tree::new(md);
        let paths = PathSet::new(md, &tree);
        let mut forces =
            ModelForces::new(md, &tree, &paths, ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: external.as_ref() });
        if forces.is_empty() {
            run_inverse_dynamics(md, &tree, &prepared, range, None)
        } else {
            let mut f = |t: f64, kin: &sinew_kinematics::KinematicsData, q: &[f64], u: &[f64], loads: &mut sinew_dynamics::inverse::AppliedLoads| {
                forces.apply(t, kin, q, u, loads)
            };
            run_inverse_dynamics(md, &tree, &prepared, range, Some(&mut f))
        }
    });
    table_result(py, "Inverse Dynamics", &id.time, id.labels, &id.tau)
}

/// Reads the ExternalLoads file and warns as the CLI does about its warnings and the range
/// of `times` it does not cover.
fn external_loads_checked(py: Python<'_>, model: &sinew_model::Model, path: Option<PathBuf>, times: &[f64]) -> PyResult<Option<ExternalLoads>> {
    let external = external_loads(py, model, path)?;
    if let (Some(el), Some(first), Some(last)) = (&external, times.first(), times.last()) {
        for w in el.warnings.iter().cloned().chain(el.range_warning(*first, *last)) {
            warn(py, &w)?;
        }
    }
    Ok(external)
}

/// Static optimization results: activations and forces per frame and actuator.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct StaticOptimizationResult {
    /// Frame times, s (frames).
    time: Py<PyArray1<f64>>,
    /// Actuator names (columns): muscles, model actuators, then `reserve_<coordinate>`.
    names: Vec<String>,
    /// Activations / controls (frames x actuators).
    activation: Py<PyArray2<f64>>,
    /// Forces, N or N m (frames x actuators).
    force: Py<PyArray2<f64>>,
    /// Per frame: `solved`, `infeasible`, `not_converged` or `invalid_input`.
    status: Vec<String>,
    /// Per failed frame: a dict with `time`, `status` and, when infeasible, `acceleration_miss`
    /// (coordinate -> missing acceleration, rad/s^2 or m/s^2).
    failures: Py<PyList>,
    /// Objective `sum |a|^p` per frame (frames).
    objective: Py<PyArray1<f64>>,
    /// `∫ sum |a|^p dt` by the trapezoid rule.
    effort_integral: f64,
    /// Number of frames not solved.
    failed_frames: usize,
    /// Control bounds (actuators x 2).
    bounds: Py<PyArray2<f64>>,
    /// Effort exponent p.
    exponent: f64,
}

#[pymethods]
impl StaticOptimizationResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<sinew.StaticOptimizationResult: {} frames, {} actuators, effort integral {:.6}, {} failed frames>",
            self.time.bind(py).shape()[0],
            self.names.len(),
            self.effort_integral,
            self.failed_frames
        )
    }
}

/// The `reserves` argument: `None`/`False`/`"none"` adds none; `True`/`"auto"` a reserve of
/// `reserve_optimal_force` on every free coordinate (the CLI's `--reserves auto`).
fn reserves(arg: Option<&Bound<'_, PyAny>>, optimal_force: f64) -> PyResult<Option<f64>> {
    let Some(a) = arg.filter(|a| !a.is_none()) else {
        return Ok(None);
    };
    if let Ok(b) = a.extract::<bool>() {
        return Ok(b.then_some(optimal_force));
    }
    match a.extract::<String>()?.as_str() {
        "auto" => Ok(Some(optimal_force)),
        "none" => Ok(None),
        other => Err(err(format!("reserves must be 'auto' or 'none' (or True/False/None), not '{other}'"))),
    }
}

/// Muscle activations and forces at least effort per frame, as `sinew static-optimization`
/// (OpenSim's StaticOptimization; `exponent` p of `sum |a|^p`, optional reserve actuators,
/// low-pass filter in Hz and time window in s).
#[pyfunction]
#[pyo3(signature = (model, motion, exponent = 2.0, reserves = None, reserve_optimal_force = 1.0, lowpass_hz = None, start = None, end = None, ignore_extra_columns = false))]
#[allow(clippy::too_many_arguments)]
fn static_optimization(
    py: Python<'_>,
    model: &Model,
    motion: &Bound<'_, PyAny>,
    exponent: f64,
    reserves: Option<&Bound<'_, PyAny>>,
    reserve_optimal_force: f64,
    lowpass_hz: Option<f64>,
    start: Option<f64>,
    end: Option<f64>,
    ignore_extra_columns: bool,
) -> PyResult<StaticOptimizationResult> {
    let reserve = self::reserves(reserves, reserve_optimal_force)?;
    if !(1.0..f64::INFINITY).contains(&exponent) {
        return Err(err(format!("exponent must be a finite number >= 1, is {exponent}")));
    }
    let (m, mapped) = mapped(py, model, motion, ignore_extra_columns)?;
    let md = &model.inner;
    let settings = SoSettings { exponent, reserve_optimal_force: reserve, time_range: range(start, end)?, ..Default::default() };
    let res = py
        .detach(|| -> Result<_, String> {
            let states = analysis_states(md, &mapped, lowpass_hz, &m.path).map_err(|e| e.to_string())?;
            let tree = Tree::new(md);
            let paths = PathSet::new(md, &tree);
            run_static_optimization(md, &tree, &paths, &states, &settings).map_err(|e| format!("{}: {e}", model.path.display()))
        })
        .map_err(err)?;
    let failures = PyList::empty(py);
    for (t, s) in res.time.iter().zip(&res.status) {
        let d = PyDict::new(py);
        d.set_item("time", t)?;
        if *s == FrameStatus::Solved {
            continue;
        }
        d.set_item("status", s.kind_name())?;
        if let FrameStatus::Infeasible(miss) = s {
            let m = PyDict::new(py);
            for (c, v) in miss {
                m.set_item(c, v)?;
            }
            d.set_item("acceleration_miss", m)?;
        }
        failures.append(d)?;
    }
    let status = res.status.iter().map(FrameStatus::kind_name).map(String::from).collect();
    let n = res.names.len();
    let bounds: Vec<Vec<f64>> = res.bounds.iter().map(|b| b.to_vec()).collect();
    Ok(StaticOptimizationResult {
        time: array1(py, &res.time).unbind(),
        activation: array2(py, &res.activation, n)?.unbind(),
        force: array2(py, &res.force, n)?.unbind(),
        status,
        failures: failures.unbind(),
        objective: array1(py, &res.objective).unbind(),
        effort_integral: res.effort_integral(),
        failed_frames: res.failed_frames(),
        bounds: array2(py, &bounds, 2)?.unbind(),
        exponent,
        names: res.names,
    })
}

/// The `forces` argument of `joint_reaction`: a file path, a `Motion` / tuple of actuator
/// forces, or a `StaticOptimizationResult` (its forces).
fn actuator_forces(py: Python<'_>, model: &sinew_model::Model, arg: &Bound<'_, PyAny>) -> PyResult<ActuatorForces> {
    let (table, path): (Arc<Table>, PathBuf) = if let Ok(so) = arg.cast::<StaticOptimizationResult>() {
        let so = so.get();
        let time: Vec<f64> = so.time.bind(py).to_vec().map_err(err)?;
        let force = so.force.bind(py).readonly();
        let f = force.as_array();
        let columns = (0..so.names.len()).map(|j| f.column(j).to_vec()).collect();
        let t = Table { name: "Static Optimization".into(), header: Vec::new(), in_degrees: false, labels: so.names.clone(), time, columns };
        (Arc::new(t), PathBuf::from("<StaticOptimizationResult>"))
    } else {
        let m = Motion::from_arg(py, arg)?;
        (m.table, m.path)
    };
    ActuatorForces::from_table(model, &table, &path).map_err(err)
}

/// The loads each joint transmits along a motion, as `sinew joint-reaction` (OpenSim's
/// JointReaction): `forces` are the actuator forces applied (a forces `.sto`, a Motion or a
/// `StaticOptimizationResult`); `joints` (`"ALL"` or names), `on` (`child`/`parent`) and
/// `in_frame` (`ground`, `child`, `parent`, a body or joint frame) as comma-separated strings or lists.
#[pyfunction]
#[pyo3(signature = (model, motion, forces = None, joints = None, on = None, in_frame = None, external_loads = None, lowpass_hz = None, start = None, end = None, ignore_extra_columns = false))]
#[allow(clippy::too_many_arguments)]
fn joint_reaction(
    py: Python<'_>,
    model: &Model,
    motion: &Bound<'_, PyAny>,
    forces: Option<&Bound<'_, PyAny>>,
    joints: Option<&Bound<'_, PyAny>>,
    on: Option<&Bound<'_, PyAny>>,
    in_frame: Option<&Bound<'_, PyAny>>,
    external_loads: Option<PathBuf>,
    lowpass_hz: Option<f64>,
    start: Option<f64>,
    end: Option<f64>,
    ignore_extra_columns: bool,
) -> PyResult<TableResult> {
    let list = |a: Option<&Bound<'_, PyAny>>, default: &str| a.map(names).unwrap_or_else(|| Ok(vec![default.to_string()]));
    let (joints, on, in_frame) = (list(joints, "ALL")?, list(on, "child")?, list(in_frame, "ground")?);
    let (m, mapped) = mapped(py, model, motion, ignore_extra_columns)?;
    let md = &model.inner;
    let states = py.detach(|| analysis_states(md, &mapped, lowpass_hz, &m.path)).map_err(err)?;
    let requests = reaction_requests(md, &joints, &on, &in_frame).map_err(|e| err(format!("{}: {e}", model.path.display())))?;
    let forces = forces.filter(|f| !f.is_none()).map(|f| actuator_forces(py, md, f)).transpose()?;
    if let Some(f) = &forces {
        if let Some(missing) = &f.first_missing {
            warn(
                py,
                &format!(
                    "{}: no column for actuator '{missing}': it and every later actuator of the model apply no force (OpenSim's JointReaction stops there too)",
                    f.path.display()
                ),
            )?;
        }
    }
    let rows = analysis_rows(&states.time, range(start, end)?);
    if rows.is_empty() {
        return Err(err(format!("{}: no frame in the requested time range", m.path.display())));
    }
    let (t0, t1) = (states.time[rows.start], states.time[rows.end - 1]);
    let external = external_loads_checked(py, md, external_loads, &[t0, t1])?;
    if let Some(f) = &forces {
        let (a0, a1) = f.time_range_s();
        if t0 < a0 - 1e-9 || t1 > a1 + 1e-9 {
            warn(
                py,
                &format!(
                    "{}: the analysis spans {t0} to {t1} s but the forces cover {a0} to {a1} s; values outside are extrapolated linearly, as OpenSim does",
                    f.path.display()
                ),
            )?;
        }
    }
    let res = py.detach(|| {
        let tree = Tree::new(md);
        let paths = PathSet::new(md, &tree);
        run_joint_reaction(
            md,
            &tree,
            &paths,
            &states,
            rows,
            &requests,
            JointReactionInputs { actuator_forces: forces.as_ref(), external_loads: external.as_ref() },
        )
    });
    table_result(py, "Joint Reaction Loads", &res.time, res.labels, &res.rows)
}

/// Adds the analyses to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MuscleAnalysisResult>()?;
    m.add_class::<TableResult>()?;
    m.add_class::<StaticOptimizationResult>()?;
    m.add_function(wrap_pyfunction!(muscle_analysis, m)?)?;
    m.add_function(wrap_pyfunction!(inverse_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(static_optimization, m)?)?;
    m.add_function(wrap_pyfunction!(joint_reaction, m)?)?;
    Ok(())
}
