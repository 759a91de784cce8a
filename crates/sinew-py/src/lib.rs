//! The Python package `sinew`: OpenSim models, the CLI's analyses and design studies from
//! Python, with numpy arrays in and out.
//!
//! A thin layer over the library crates: every function here calls the same library entries
//! as the matching `sinew` subcommand (`crates/sinew-cli/src/cmd/*.rs`) with the same steps, so
//! its numbers are the CLI's bit for bit. Work runs with the Python thread state detached (other
//! Python threads go on), and every library error becomes a [`SinewError`] whose message is the
//! Rust error's, naming the file, line and element.

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use sinew_model::io::osim::{load_osim_with, parse_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::ForceKind;
use std::path::{Path, PathBuf};
use std::sync::Arc;

mod analyses;
mod lab;
mod simulation;
mod study;

pyo3::create_exception!(sinew, SinewError, PyException, "An invalid model, motion, setup or study: the message names the file, line and element.");

/// A library error as a [`SinewError`] (its `Display` text, which names file and line).
pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    SinewError::new_err(e.to_string())
}

/// Issues a Python `UserWarning` (the CLI prints these as `warning: ...`).
pub(crate) fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    let text = std::ffi::CString::new(message.replace('\0', " ")).expect("no NUL left");
    PyErr::warn(py, &category, &text, 1)
}

/// A 1-D float array.
pub(crate) fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 2-D float array from rows (`rows[i]` all of length `ncol`; `(0, ncol)` for no rows).
pub(crate) fn array2<'py>(py: Python<'py>, rows: &[Vec<f64>], ncol: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if rows.is_empty() {
        return PyArray1::<f64>::zeros(py, 0, false).reshape([0, ncol]);
    }
    PyArray2::from_vec2(py, rows).map_err(|e| err(format!("internal: ragged result rows: {e}")))
}

/// A loaded OpenSim model (`.osim`, versions 1.x to 4.x), immutable and shared by every analysis.
#[pyclass(module = "sinew", frozen)]
pub struct Model {
    /// The model.
    pub(crate) inner: Arc<sinew_model::Model>,
    /// The file it was read from (`<string>` or the given name for `from_xml`).
    pub(crate) path: PathBuf,
}

#[pymethods]
impl Model {
    /// Loads an `.osim` file; `muscle_type` reads every muscle as that OpenSim class (e.g.
    /// `Thelen2003Muscle_Deprecated`), as OpenSim's renameType.
    #[staticmethod]
    #[pyo3(signature = (path, muscle_type = None))]
    fn load(py: Python<'_>, path: PathBuf, muscle_type: Option<String>) -> PyResult<Self> {
        let opts = LoadOptions { muscle_type };
        let model = py.detach(|| load_osim_with(&path, &opts)).map_err(err)?;
        Ok(Model { inner: Arc::new(model), path })
    }

    /// Parses the XML text of an `.osim` model; `name` stands for the file in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>", muscle_type = None))]
    fn from_xml(py: Python<'_>, text: String, name: &str, muscle_type: Option<String>) -> PyResult<Self> {
        let opts = LoadOptions { muscle_type };
        let path = PathBuf::from(name);
        let model = py.detach(|| parse_osim_with(&text, &path, &opts)).map_err(err)?;
        Ok(Model { inner: Arc::new(model), path })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The file the model was read from.
    #[getter]
    fn file(&self) -> PathBuf {
        self.path.clone()
    }

    /// Coordinate names, in model order (the columns of `inverse_dynamics`).
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        self.inner.coordinates.iter().map(|c| c.name.clone()).collect()
    }

    /// Body names (ground first).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.inner.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// Joint names, in model order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Muscle names, in force-set order.
    #[getter]
    fn muscle_names(&self) -> Vec<String> {
        self.inner.forces.iter().filter(|f| matches!(f.kind, ForceKind::Muscle { .. })).map(|f| f.name.clone()).collect()
    }

    /// Every force's name (muscles, path springs, actuators), in force-set order.
    #[getter]
    fn force_names(&self) -> Vec<String> {
        self.inner.forces.iter().map(|f| f.name.clone()).collect()
    }

    /// What `sinew inspect` prints, as a dict: bodies, joints, coordinates (SI ranges, locks),
    /// constraints, wrap objects, muscles, other actuators and their counts.
    fn inspect<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        inspect_dict(py, &self.inner, &self.path)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "<sinew.Model '{}' from {}: {} bodies, {} coordinates, {} forces>",
            m.name,
            self.path.display(),
            m.bodies.len(),
            m.coordinates.len(),
            m.forces.len()
        )
    }
}

/// The summary of [`Model::inspect`].
fn inspect_dict<'py>(py: Python<'py>, m: &sinew_model::Model, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    use sinew_model::{Constraint, MotionType, PathPointKind, WrapShape};
    let d = PyDict::new(py);
    d.set_item("name", &m.name)?;
    d.set_item("file", path)?;
    d.set_item("document_version", m.document_version)?;
    d.set_item("gravity_mps2", m.gravity_mps2.as_slice().to_vec())?;
    let body_name = |b: sinew_model::BodyId| m.bodies[b.idx()].name.clone();
    let bodies = PyList::empty(py);
    for b in &m.bodies {
        let e = PyDict::new(py);
        e.set_item("name", &b.name)?;
        e.set_item("mass_kg", b.mass_kg)?;
        e.set_item("mass_center_m", b.mass_center_m.as_slice().to_vec())?;
        bodies.append(e)?;
    }
    d.set_item("bodies", bodies)?;
    let joints = PyList::empty(py);
    for j in &m.joints {
        let e = PyDict::new(py);
        e.set_item("name", &j.name)?;
        e.set_item("type", &j.type_name)?;
        e.set_item("parent", body_name(j.parent))?;
        e.set_item("child", body_name(j.child))?;
        e.set_item("coordinates", j.coord_ids().map(|c| m.coordinates[c.idx()].name.clone()).collect::<Vec<_>>())?;
        joints.append(e)?;
    }
    d.set_item("joints", joints)?;
    let coords = PyList::empty(py);
    for c in &m.coordinates {
        let e = PyDict::new(py);
        e.set_item("name", &c.name)?;
        e.set_item(
            "motion_type",
            match c.motion_type {
                MotionType::Rotational => "rotational",
                MotionType::Translational => "translational",
                MotionType::Coupled => "coupled",
            },
        )?;
        e.set_item("default_value", c.default_value)?;
        e.set_item("range", (c.range[0], c.range[1]))?;
        e.set_item("locked", c.locked)?;
        e.set_item("clamped", c.clamped)?;
        e.set_item("prescribed", c.prescribed_function.is_some())?;
        e.set_item("dependent", c.dependent)?;
        coords.append(e)?;
    }
    d.set_item("coordinates", coords)?;
    let constraints = PyList::empty(py);
    for c in &m.constraints {
        let e = PyDict::new(py);
        match c {
            Constraint::Point { name, body1, body2, .. } => {
                e.set_item("name", name)?;
                e.set_item("kind", "point")?;
                e.set_item("bodies", (body_name(*body1), body_name(*body2)))?;
            }
            Constraint::Weld { name, body1, body2, .. } => {
                e.set_item("name", name)?;
                e.set_item("kind", "weld")?;
                e.set_item("bodies", (body_name(*body1), body_name(*body2)))?;
            }
            Constraint::PointOnLine { name, line_body, follower_body, .. } => {
                e.set_item("name", name)?;
                e.set_item("kind", "point_on_line")?;
                e.set_item("bodies", (body_name(*line_body), body_name(*follower_body)))?;
            }
            Constraint::CoordinateCoupler { name, independent, dependent, .. } => {
                e.set_item("name", name)?;
                e.set_item("kind", "coordinate_coupler")?;
                e.set_item("dependent", &m.coordinates[dependent.idx()].name)?;
                e.set_item("independent", independent.iter().map(|c| m.coordinates[c.idx()].name.clone()).collect::<Vec<_>>())?;
            }
        }
        constraints.append(e)?;
    }
    d.set_item("constraints", constraints)?;
    let wraps = PyList::empty(py);
    for w in &m.wrap_objects {
        let e = PyDict::new(py);
        e.set_item("name", &w.name)?;
        e.set_item("body", body_name(w.body))?;
        match w.shape {
            WrapShape::Cylinder { radius_m, length_m } => {
                e.set_item("shape", "cylinder")?;
                e.set_item("radius_m", radius_m)?;
                e.set_item("length_m", length_m)?;
            }
            WrapShape::Sphere { radius_m } => {
                e.set_item("shape", "sphere")?;
                e.set_item("radius_m", radius_m)?;
            }
            WrapShape::Ellipsoid { dimensions_m } => {
                e.set_item("shape", "ellipsoid")?;
                e.set_item("dimensions_m", dimensions_m.as_slice().to_vec())?;
            }
            WrapShape::Torus { inner_radius_m, outer_radius_m } => {
                e.set_item("shape", "torus")?;
                e.set_item("inner_radius_m", inner_radius_m)?;
                e.set_item("outer_radius_m", outer_radius_m)?;
            }
        }
        e.set_item("active", w.active)?;
        wraps.append(e)?;
    }
    d.set_item("wrap_objects", wraps)?;
    let (muscles, actuators, passive) = (PyList::empty(py), PyList::empty(py), PyList::empty(py));
    for f in &m.forces {
        let e = PyDict::new(py);
        e.set_item("name", &f.name)?;
        e.set_item("type", &f.type_name)?;
        e.set_item("applies_force", f.applies_force)?;
        match &f.kind {
            ForceKind::Muscle { path, params } => {
                e.set_item("max_isometric_force_n", params.max_isometric_force_n)?;
                e.set_item("optimal_fiber_length_m", params.optimal_fiber_length_m)?;
                e.set_item("tendon_slack_length_m", params.tendon_slack_length_m)?;
                e.set_item("path_points", path.points.len())?;
                e.set_item("moving_points", path.points.iter().filter(|p| matches!(p.kind, PathPointKind::Moving { .. })).count())?;
                e.set_item("conditional_points", path.points.iter().filter(|p| matches!(p.kind, PathPointKind::Conditional { .. })).count())?;
                e.set_item("wraps", path.wraps.len())?;
                muscles.append(e)?;
            }
            ForceKind::PathSpring { path, resting_length_m, stiffness_npm, dissipation_spm } => {
                e.set_item("resting_length_m", resting_length_m)?;
                e.set_item("stiffness_npm", stiffness_npm)?;
                e.set_item("dissipation_spm", dissipation_spm)?;
                e.set_item("path_points", path.points.len())?;
                e.set_item("wraps", path.wraps.len())?;
                actuators.append(e)?;
            }
            ForceKind::PathActuator { path, optimal_force_n, .. } => {
                e.set_item("optimal_force_n", optimal_force_n)?;
                e.set_item("path_points", path.points.len())?;
                e.set_item("wraps", path.wraps.len())?;
                actuators.append(e)?;
            }
            ForceKind::CoordinateActuator { coord, optimal_force, .. } => {
                e.set_item("coordinate", &m.coordinates[coord.idx()].name)?;
                e.set_item("optimal_force", optimal_force)?;
                actuators.append(e)?;
            }
            ForceKind::PointActuator(a) => {
                e.set_item("body", body_name(a.body))?;
                e.set_item("optimal_force", a.optimal_force_n)?;
                actuators.append(e)?;
            }
            ForceKind::TorqueActuator(a) => {
                e.set_item("optimal_force", a.optimal_force_nm)?;
                actuators.append(e)?;
            }
            ForceKind::CoordinateLimit(_)
            | ForceKind::Bushing(_)
            | ForceKind::PointToPointSpring(_)
            | ForceKind::HuntCrossley(_)
            | ForceKind::SpringGeneralized(_)
            | ForceKind::ExpressionCoordinate(_)
            | ForceKind::Ligament { .. }
            | ForceKind::Prescribed(_)
            | ForceKind::ExpressionBushing(_)
            | ForceKind::SmoothSphereHalfSpace(_) => passive.append(e)?,
            ForceKind::ClutchedPathSpring { path, params } => {
                e.set_item("stiffness_npm", params.stiffness_npm)?;
                e.set_item("dissipation_spm", params.dissipation_spm)?;
                e.set_item("path_points", path.points.len())?;
                e.set_item("wraps", path.wraps.len())?;
                actuators.append(e)?;
            }
        }
    }
    let counts = PyDict::new(py);
    counts.set_item("bodies", m.bodies.len())?;
    counts.set_item("joints", m.joints.len())?;
    counts.set_item("coordinates", m.coordinates.len())?;
    counts.set_item("unlocked_coordinates", m.coordinates.iter().filter(|c| !c.locked).count())?;
    counts.set_item("constraints", m.constraints.len())?;
    counts.set_item("wrap_objects", m.wrap_objects.len())?;
    counts.set_item("muscles", muscles.len())?;
    counts.set_item("devices_and_actuators", actuators.len())?;
    counts.set_item("passive_forces", passive.len())?;
    counts.set_item("markers", m.markers.len())?;
    d.set_item("muscles", muscles)?;
    d.set_item("devices_and_actuators", actuators)?;
    d.set_item("passive_forces", passive)?;
    d.set_item("counts", counts)?;
    Ok(d)
}

/// A motion or states table: time (s), values per frame and column, column labels (coordinate
/// names, `<coord>/speed`, or OpenSim state paths), and whether rotational values are in degrees.
#[pyclass(module = "sinew", frozen)]
pub struct Motion {
    /// The table.
    pub(crate) table: Arc<Table>,
    /// The file it came from, or its name (`<array>`) in messages.
    pub(crate) path: PathBuf,
}

/// Checks an in-memory table as the file reader checks a file (finite numbers, strictly
/// increasing time, one column per label); rows are reported 1-based.
fn check_table(t: &Table, path: &Path) -> Result<(), String> {
    let p = path.display();
    if t.labels.iter().any(|l| l.is_empty() || l.contains(['\t', '\n', '\r', ' '])) {
        return Err(format!("{p}: column labels must be non-empty and contain no white space"));
    }
    if let Some(r) = t.time.iter().position(|v| !v.is_finite()) {
        return Err(format!("{p}: row {}: column `time`: value is {}", r + 1, t.time[r]));
    }
    if let Some(r) = t.time.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!("{p}: row {}: column `time`: time {} does not follow {}; times must be strictly increasing", r + 2, t.time[r + 1], t.time[r]));
    }
    for (label, c) in t.labels.iter().zip(&t.columns) {
        if let Some(r) = c.iter().position(|v| !v.is_finite()) {
            return Err(format!("{p}: row {} (time {}): column `{label}`: value is {}", r + 1, t.time[r], c[r]));
        }
    }
    Ok(())
}

impl Motion {
    /// A motion from arrays: `values[frame, column]` belongs to `labels[column]`.
    fn from_arrays(time: &[f64], values: numpy::ndarray::ArrayView2<'_, f64>, labels: Vec<String>, in_degrees: bool, name: &str) -> PyResult<Motion> {
        let path = PathBuf::from(name);
        let (rows, cols) = values.dim();
        if rows != time.len() || cols != labels.len() {
            return Err(err(format!(
                "{name}: values have shape ({rows}, {cols}) but there are {} times and {} labels; expected (times, labels)",
                time.len(),
                labels.len()
            )));
        }
        let columns = (0..cols).map(|j| values.column(j).to_vec()).collect();
        let table = Table { name: name.to_string(), header: Vec::new(), in_degrees, labels, time: time.to_vec(), columns };
        check_table(&table, &path).map_err(err)?;
        Ok(Motion { table: Arc::new(table), path })
    }

    /// Reads a `.mot`/`.sto` file.
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Motion> {
        let table = py.detach(|| Table::read(&path)).map_err(err)?;
        Ok(Motion { table: Arc::new(table), path })
    }

    /// A motion argument: a `Motion`, a `(time, values, labels[, in_degrees])` tuple or a file path.
    pub(crate) fn from_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Motion> {
        if let Ok(m) = arg.cast::<Motion>() {
            let m = m.get();
            return Ok(Motion { table: m.table.clone(), path: m.path.clone() });
        }
        if let Ok(t) = arg.cast::<PyTuple>() {
            if !(3..=4).contains(&t.len()) {
                return Err(pyo3::exceptions::PyTypeError::new_err("a motion tuple is (time, values, labels) or (time, values, labels, in_degrees)"));
            }
            let time: PyArrayLike1<'_, f64, AllowTypeChange> = t.get_item(0)?.extract()?;
            let values: PyArrayLike2<'_, f64, AllowTypeChange> = t.get_item(1)?.extract()?;
            let labels: Vec<String> = t.get_item(2)?.extract()?;
            let in_degrees = if t.len() == 4 { t.get_item(3)?.extract()? } else { false };
            let time = time.as_array().to_vec();
            return Motion::from_arrays(&time, values.as_array(), labels, in_degrees, "<array>");
        }
        let path: PathBuf = arg.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("motion must be a sinew.Motion, a (time, values, labels[, in_degrees]) tuple or a file path")
        })?;
        Motion::read(py, path)
    }
}

#[pymethods]
impl Motion {
    /// A motion from arrays: `time` (frames), `values` (frames x columns), `labels` (columns).
    #[new]
    #[pyo3(signature = (time, values, labels, in_degrees = false, name = "<array>"))]
    fn new(
        time: PyArrayLike1<'_, f64, AllowTypeChange>,
        values: PyArrayLike2<'_, f64, AllowTypeChange>,
        labels: Vec<String>,
        in_degrees: bool,
        name: &str,
    ) -> PyResult<Self> {
        let t = time.as_array().to_vec();
        Motion::from_arrays(&t, values.as_array(), labels, in_degrees, name)
    }

    /// Reads a `.mot`/`.sto` file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Motion::read(py, path)
    }

    /// Frame times, s.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.table.time)
    }

    /// Values, frames x columns (as in the file: degrees where `in_degrees`).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = &self.table;
        let rows: Vec<Vec<f64>> = (0..t.time.len()).map(|r| t.columns.iter().map(|c| c[r]).collect()).collect();
        array2(py, &rows, t.labels.len())
    }

    /// Column labels.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.table.labels.clone()
    }

    /// True if rotational values are in degrees.
    #[getter]
    fn in_degrees(&self) -> bool {
        self.table.in_degrees
    }

    /// The file, or `<array>`.
    #[getter]
    fn file(&self) -> PathBuf {
        self.path.clone()
    }

    fn __repr__(&self) -> String {
        format!("<sinew.Motion {}: {} frames x {} columns>", self.path.display(), self.table.time.len(), self.table.labels.len())
    }
}

/// The module.
#[pymodule]
#[pyo3(name = "sinew")]
fn sinew_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SinewError", m.py().get_type::<SinewError>())?;
    m.add_class::<Model>()?;
    m.add_class::<Motion>()?;
    analyses::register(m)?;
    study::register(m)?;
    lab::register(m)?;
    simulation::register(m)?;
    Ok(())
}
