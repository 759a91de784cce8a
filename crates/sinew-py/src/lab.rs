//! Lab-data tools: `inverse_kinematics`, `scale`, `imu_placer` and `imu_inverse_kinematics`,
//! each the same library calls as its subcommand in `crates/sinew-cli/src/cmd/`
//! (`inverse_kinematics.rs`, `scale.rs`, `imu.rs`), with numpy arrays in the results.

use crate::analyses::{table_result, TableResult};
use crate::{err, warn, Model};
use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use sinew_analyses::ik::tool::{run_inverse_kinematics, IkSettings};
use sinew_analyses::imu::{ik, placer};
use sinew_analyses::scale::{run_scale_tool, ScaleRunOptions};
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::io::trc::MarkerTrajectories;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A model argument: a `sinew.Model`, or a path read as the CLI reads `--model` (`load_osim`).
pub(crate) fn model_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<(Arc<sinew_model::Model>, PathBuf)> {
    if let Ok(m) = arg.cast::<Model>() {
        let m = m.get();
        return Ok((m.inner.clone(), m.path.clone()));
    }
    let path: PathBuf = arg.extract().map_err(|_| pyo3::exceptions::PyTypeError::new_err("model must be a sinew.Model or a path to an .osim file"))?;
    let model = py.detach(|| load_osim(&path)).map_err(err)?;
    Ok((Arc::new(model), path))
}

/// A model wrapped for Python.
fn py_model(model: sinew_model::Model, path: PathBuf) -> Model {
    Model { inner: Arc::new(model), path }
}

/// A marker trial argument: a `.trc`/`.c3d` path, or `(time, positions, names)` with positions
/// in m, frames x markers x 3, NaN where a marker is not seen.
fn markers_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<MarkerTrajectories> {
    if let Ok(t) = arg.cast::<PyTuple>() {
        if t.len() != 3 {
            return Err(pyo3::exceptions::PyTypeError::new_err("a marker tuple is (time, positions frames x markers x 3 in m, names)"));
        }
        let time: PyArrayLike1<'_, f64, AllowTypeChange> = t.get_item(0)?.extract()?;
        let pos: PyArrayLike3<'_, f64, AllowTypeChange> = t.get_item(1)?.extract()?;
        let names: Vec<String> = t.get_item(2)?.extract()?;
        let time = time.as_array().to_vec();
        let p = pos.as_array();
        let (nf, nm, three) = p.dim();
        if nf != time.len() || nm != names.len() || three != 3 {
            return Err(err(format!(
                "<array>: marker positions have shape ({nf}, {nm}, {three}) but there are {} times and {} names; expected (times, names, 3)",
                time.len(),
                names.len()
            )));
        }
        if let Some(r) = time.iter().position(|v| !v.is_finite()) {
            return Err(err(format!("<array>: row {}: time is {}", r + 1, time[r])));
        }
        if let Some(r) = time.windows(2).position(|w| w[1] <= w[0]) {
            return Err(err(format!("<array>: row {}: time {} does not follow {}; times must be strictly increasing", r + 2, time[r + 1], time[r])));
        }
        let positions_m = (0..nf)
            .map(|f| {
                (0..nm)
                    .map(|m| {
                        let v = sinew_model::math::spatial::Vec3::new(p[[f, m, 0]], p[[f, m, 1]], p[[f, m, 2]]);
                        v.iter().all(|x| x.is_finite()).then_some(v)
                    })
                    .collect()
            })
            .collect();
        let rate = if time.len() > 1 { (time.len() - 1) as f64 / (time[time.len() - 1] - time[0]) } else { 0.0 };
        return Ok(MarkerTrajectories {
            path: PathBuf::from("<array>"),
            data_rate_hz: rate,
            units: "m".into(),
            marker_names: names,
            frame: (1..=nf as i64).collect(),
            time_s: time,
            positions_m,
        });
    }
    let path: PathBuf =
        arg.extract().map_err(|_| pyo3::exceptions::PyTypeError::new_err("markers must be a .trc/.c3d path or a (time, positions, names) tuple"))?;
    py.detach(|| sinew_model::io::marker_trial::read_marker_trial(&path)).map_err(err)
}

/// Inverse kinematics results.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct InverseKinematicsResult {
    /// Coordinates per frame, rad or m (SI; the CLI's `.mot` holds rotations in degrees).
    coordinates: Py<TableResult>,
    /// Per coordinate: true if rotational (written in degrees by the CLI).
    rotational: Vec<bool>,
    /// `total_squared_error` (m^2), `marker_error_RMS` and `marker_error_max` (m) per frame.
    marker_errors: Py<TableResult>,
    /// Model marker locations in ground per frame, m (`<marker>_tx/_ty/_tz`), if asked.
    marker_locations: Option<Py<TableResult>>,
    /// Markers tracked, in trial order.
    marker_names: Vec<String>,
    /// Solver iterations per frame.
    iterations: Vec<usize>,
    /// Warnings (markers ignored, frames not converged), also issued as `UserWarning`.
    warnings: Vec<String>,
}

/// Marker inverse kinematics, as `sinew inverse-kinematics`: `model` (a Model or a path; `None`:
/// the setup's `model_file`), `markers` (`.trc`/`.c3d` path or arrays; `None`: the setup's
/// `marker_file`), an `<InverseKinematicsTool>` `setup` for the tasks, accuracy, time range and
/// coordinate file, and `accuracy` overriding it.
#[pyfunction]
#[pyo3(signature = (model = None, markers = None, setup = None, accuracy = None, report_marker_locations = false))]
fn inverse_kinematics(
    py: Python<'_>,
    model: Option<&Bound<'_, PyAny>>,
    markers: Option<&Bound<'_, PyAny>>,
    setup: Option<PathBuf>,
    accuracy: Option<f64>,
    report_marker_locations: bool,
) -> PyResult<InverseKinematicsResult> {
    let setup = match &setup {
        Some(p) => match py.detach(|| ToolSetup::read(p)).map_err(err)? {
            ToolSetup::InverseKinematics(s) => Some(s),
            _ => return Err(err(format!("{}: not an <InverseKinematicsTool> setup", p.display()))),
        },
        None => None,
    };
    let (md, _path) = match (model.filter(|m| !m.is_none()), setup.as_ref().and_then(|s| s.model_file.clone())) {
        (Some(m), _) => model_arg(py, m)?,
        (None, Some(f)) => model_arg(py, f.into_pyobject(py)?.as_any())?,
        (None, None) => return Err(err("no model: give model")),
    };
    let trial = match (markers.filter(|m| !m.is_none()), setup.as_ref().and_then(|s| s.marker_file.clone())) {
        (Some(m), _) => markers_arg(py, m)?,
        (None, Some(f)) => py.detach(|| sinew_model::io::marker_trial::read_marker_trial(&f)).map_err(err)?,
        (None, None) => return Err(err("no marker trial: give markers")),
    };
    let mut settings = setup
        .as_ref()
        .map(|s| IkSettings {
            tasks: s.tasks.clone(),
            accuracy: s.accuracy,
            constraint_weight: s.constraint_weight,
            time_range_s: s.time_range_s,
            report_marker_locations: s.report_marker_locations,
            setup_file: Some(s.file.clone()),
        })
        .unwrap_or_default();
    if let Some(acc) = accuracy {
        if !(acc > 0.0 && acc.is_finite()) {
            return Err(err(format!("accuracy {acc} must be a positive number")));
        }
        settings.accuracy = acc;
    }
    settings.report_marker_locations |= report_marker_locations;
    let coords = match setup.as_ref().and_then(|s| s.coordinate_file.clone()) {
        Some(f) => Some(py.detach(|| Table::read(&f)).map_err(err)?),
        None => None,
    };
    let run = py.detach(|| run_inverse_kinematics(&md, &trial, coords.as_ref(), &settings)).map_err(err)?;
    for w in &run.warnings {
        warn(py, w)?;
    }
    let coordinates = table_result(py, "Coordinates", &run.time_s, run.coordinate_names.clone(), &run.q)?;
    let error_rows: Vec<Vec<f64>> = run.marker_errors.iter().map(|e| e.to_vec()).collect();
    let error_names = ["total_squared_error", "marker_error_RMS", "marker_error_max"].map(String::from).to_vec();
    let marker_errors = table_result(py, "Model Marker Errors from IK", &run.time_s, error_names, &error_rows)?;
    let marker_locations = if settings.report_marker_locations {
        let names = run.marker_names.iter().flat_map(|n| ["tx", "ty", "tz"].map(|a| format!("{n}_{a}"))).collect();
        let rows: Vec<Vec<f64>> = run.marker_locations_m.iter().map(|f| f.iter().flat_map(|p| [p[0], p[1], p[2]]).collect()).collect();
        Some(Py::new(py, table_result(py, "Model Marker Locations from IK", &run.time_s, names, &rows)?)?)
    } else {
        None
    };
    Ok(InverseKinematicsResult {
        coordinates: Py::new(py, coordinates)?,
        rotational: run.rotational.clone(),
        marker_errors: Py::new(py, marker_errors)?,
        marker_locations,
        marker_names: run.marker_names.clone(),
        iterations: run.frame_iterations.clone(),
        warnings: run.warnings,
    })
}

/// ScaleTool results.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct ScaleResult {
    /// The final model: after the MarkerPlacer if it ran, else after the ModelScaler.
    model: Py<Model>,
    /// The model after the ModelScaler.
    scaled_model: Py<Model>,
    /// Its `.osim` document (what the setup's `output_model_file` gets).
    scaled_xml: String,
    /// After the MarkerPlacer (`None` if absent or off).
    placed_model: Option<Py<Model>>,
    /// Its `.osim` document (the MarkerPlacer's `output_model_file`).
    placed_xml: Option<String>,
    /// Scale factors per body (x, y, z), by body name (`None` without a ModelScaler).
    scale_factors: Option<Py<PyDict>>,
    /// Measurements: name -> scale factor.
    measurements: Option<Py<PyDict>>,
    /// The MarkerPlacer's static pose: coordinate -> value, rad or m (`None` without it).
    static_pose: Option<Py<PyDict>>,
    /// The MarkerPlacer's per-marker squared errors at the static pose, m^2.
    marker_squared_errors: Option<Py<PyDict>>,
    /// Files written (when `out` or `write` is given).
    written: Vec<PathBuf>,
    /// Notes (ignored elements, skipped steps).
    notes: Vec<String>,
}

/// Runs a `<ScaleTool>` setup as `sinew scale`: GenericModelMaker, ModelScaler, MarkerPlacer.
/// Files are written only when `out` (a folder) is given or `write` is true (then where the
/// setup names them, as the CLI without `--out`); `model` replaces the setup's `model_file`;
/// `strict` makes a scale naming no body an error.
#[pyfunction]
#[pyo3(signature = (setup, model = None, out = None, write = false, strict = false))]
fn scale(py: Python<'_>, setup: PathBuf, model: Option<PathBuf>, out: Option<PathBuf>, write: bool, strict: bool) -> PyResult<ScaleResult> {
    let s = match py.detach(|| ToolSetup::read(&setup)).map_err(err)? {
        ToolSetup::Scale(s) => s,
        _ => return Err(err(format!("{}: not a <ScaleTool> setup", setup.display()))),
    };
    let options = ScaleRunOptions { model_file: model, write: write || out.is_some(), out_dir: out, strict, ..Default::default() };
    let o = py.detach(|| run_scale_tool(&s, &options)).map_err(err)?;
    let placed_path = |p: Option<&Path>| p.map(Path::to_path_buf).unwrap_or_else(|| setup.clone());
    let scaled_file = placed_path(s.scaler.as_ref().and_then(|sc| sc.output_model_file.as_deref()));
    let dict_of = |items: Vec<(String, Py<PyAny>)>| -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in items {
            d.set_item(k, v)?;
        }
        Ok(d.unbind())
    };
    let scale_factors = match &o.factors {
        Some(f) => Some(dict_of(
            o.scaled
                .bodies
                .iter()
                .zip(&f.per_body)
                .map(|(b, v)| Ok((b.name.clone(), (v[0], v[1], v[2]).into_pyobject(py)?.into_any().unbind())))
                .collect::<PyResult<_>>()?,
        )?),
        None => None,
    };
    let measurements = match &o.factors {
        Some(f) => {
            Some(dict_of(f.measurements.iter().map(|m| Ok((m.name.clone(), m.factor.into_pyobject(py)?.into_any().unbind()))).collect::<PyResult<_>>()?)?)
        }
        None => None,
    };
    let scaled_model = Py::new(py, py_model(o.scaled.clone(), scaled_file))?;
    let (placed_model, placed_xml, static_pose, marker_squared_errors) = match &o.placed {
        Some((m, text, p)) => {
            let file = placed_path(s.placer.as_ref().and_then(|pl| pl.output_model_file.as_deref()));
            let pose =
                dict_of(m.coordinates.iter().zip(&p.q).map(|(c, v)| Ok((c.name.clone(), v.into_pyobject(py)?.into_any().unbind()))).collect::<PyResult<_>>()?)?;
            let errs =
                dict_of(p.marker_squared_errors.iter().map(|(n, v)| Ok((n.clone(), v.into_pyobject(py)?.into_any().unbind()))).collect::<PyResult<_>>()?)?;
            (Some(Py::new(py, py_model(m.clone(), file))?), Some(text.clone()), Some(pose), Some(errs))
        }
        None => (None, None, None, None),
    };
    Ok(ScaleResult {
        model: placed_model.as_ref().map(|m| m.clone_ref(py)).unwrap_or_else(|| scaled_model.clone_ref(py)),
        scaled_model,
        scaled_xml: o.scaled_text.clone(),
        placed_model,
        placed_xml,
        scale_factors,
        measurements,
        static_pose,
        marker_squared_errors,
        written: o.written.clone(),
        notes: o.notes.clone(),
    })
}

/// Runs an `<IMUPlacer>` setup as `sinew imu-placer`: calibrates `<body>_imu` frames from the
/// first row of the calibration orientations and writes the calibrated model (to
/// `output_model`, else the setup's `output_model_file`, else `<model>_calibrated.osim` beside the
/// setup). Returns a dict: `model` (the calibrated Model), `output_model_file`, `heading_deg`,
/// `time`, `frames` (name -> `added`/`updated`), `warnings`.
#[pyfunction]
#[pyo3(signature = (setup, model = None, output_model = None))]
fn imu_placer<'py>(py: Python<'py>, setup: PathBuf, model: Option<PathBuf>, output_model: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    let s = match py.detach(|| ToolSetup::read(&setup)).map_err(err)? {
        ToolSetup::ImuPlacer(s) => s,
        _ => return Err(err(format!("{}: not an <IMUPlacer> setup", setup.display()))),
    };
    let r = py.detach(|| placer::run_setup(&s, model.as_deref(), output_model.as_deref())).map_err(err)?;
    for w in &r.calibration.warnings {
        warn(py, w)?;
    }
    let out = r.output_model_file.clone();
    let calibrated = py.detach(|| load_osim(&out)).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("model", Py::new(py, py_model(calibrated, out.clone()))?)?;
    d.set_item("output_model_file", &out)?;
    d.set_item("heading_deg", r.calibration.heading_rad.map(f64::to_degrees))?;
    d.set_item("time", r.calibration.time_s)?;
    let frames = PyDict::new(py);
    for f in &r.calibration.frames {
        frames.set_item(&f.name, if f.existed { "updated" } else { "added" })?;
    }
    d.set_item("frames", frames)?;
    d.set_item("warnings", PyList::new(py, &r.calibration.warnings)?)?;
    Ok(d)
}

/// IMU inverse kinematics results.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct ImuInverseKinematicsResult {
    /// Every model coordinate per frame, rad or m (SI).
    coordinates: Py<TableResult>,
    /// Orientation error per frame and sensor, rad (NaN where the sample is missing).
    orientation_errors: Py<TableResult>,
    /// Sensors tracked (model frame names).
    sensor_names: Vec<String>,
    /// Files written (motion, then orientation errors if the setup reports them).
    written: Vec<PathBuf>,
    /// Warnings, also issued as `UserWarning`.
    warnings: Vec<String>,
}

/// Runs an `<IMUInverseKinematicsTool>` setup as `sinew imu-ik`: `model` (the calibrated model
/// file) replaces the setup's, `out` its results_directory (the files are written there, as the
/// CLI does); `accuracy` replaces OpenSim 4.6's fixed 1e-4.
#[pyfunction]
#[pyo3(signature = (setup, model = None, out = None, accuracy = None))]
fn imu_inverse_kinematics(
    py: Python<'_>,
    setup: PathBuf,
    model: Option<PathBuf>,
    out: Option<PathBuf>,
    accuracy: Option<f64>,
) -> PyResult<ImuInverseKinematicsResult> {
    let s = match py.detach(|| ToolSetup::read(&setup)).map_err(err)? {
        ToolSetup::ImuInverseKinematics(s) => s,
        _ => return Err(err(format!("{}: not an <IMUInverseKinematicsTool> setup", setup.display()))),
    };
    let mut options = ik::ImuIkOptions::default();
    if let Some(acc) = accuracy {
        if !(acc > 0.0 && acc.is_finite()) {
            return Err(err(format!("accuracy {acc} must be a positive number")));
        }
        options.accuracy = acc;
    }
    let r = py.detach(|| ik::run_setup(&s, model.as_deref(), out.as_deref(), &options)).map_err(err)?;
    for w in &r.result.warnings {
        warn(py, w)?;
    }
    let (md, _) = model_arg(py, r.model_file.clone().into_pyobject(py)?.as_any())?;
    let names = md.coordinates.iter().map(|c| c.name.clone()).collect();
    let res = &r.result;
    Ok(ImuInverseKinematicsResult {
        coordinates: Py::new(py, table_result(py, "Coordinates", &res.time_s, names, &res.q)?)?,
        orientation_errors: Py::new(py, table_result(py, "Orientation Errors", &res.time_s, res.sensor_names.clone(), &res.errors_rad)?)?,
        sensor_names: res.sensor_names.clone(),
        written: r.written.clone(),
        warnings: res.warnings.clone(),
    })
}

/// A table as a [`TableResult`] (rows from its columns).
fn table_of(py: Python<'_>, kind: &str, t: &Table) -> PyResult<TableResult> {
    let rows: Vec<Vec<f64>> = (0..t.time.len()).map(|r| t.columns.iter().map(|c| c[r]).collect()).collect();
    table_result(py, kind, &t.time, t.labels.clone(), &rows)
}

/// EMG envelopes from raw channels, as `sinew emg` (without its comparison with activations):
/// `emg` a `.sto`/`.mot`, `.csv`, `.anc` or `.c3d` file; `recipe` `seed001` or `rajagopal`,
/// `band_pass` (lo, hi) Hz and `low_pass` Hz overriding its stages (zero-phase Butterworth as
/// scipy's filtfilt), `delay` s moving the envelope later, `mvc` a `channel,value` file, else
/// `normalize` `peak` or `none`; `channels` (names or comma-separated; default: the channels of
/// `map`, a `channel,muscle[;muscle]` file whose muscles `model` must have, else all). Returns the envelopes at
/// the EMG samples, or at the frames of `motion` (a file) when given.
#[pyfunction]
#[pyo3(signature = (emg, channels = None, recipe = "seed001", band_pass = None, band_pass_order = 2, no_band_pass = false, low_pass = None, low_pass_order = 2, remove_mean = false, delay = 0.0, mvc = None, normalize = "peak", motion = None, map = None, model = None))]
#[allow(clippy::too_many_arguments)]
fn emg(
    py: Python<'_>,
    emg: PathBuf,
    channels: Option<&Bound<'_, PyAny>>,
    recipe: &str,
    band_pass: Option<(f64, f64)>,
    band_pass_order: usize,
    no_band_pass: bool,
    low_pass: Option<f64>,
    low_pass_order: usize,
    remove_mean: bool,
    delay: f64,
    mvc: Option<PathBuf>,
    normalize: &str,
    motion: Option<PathBuf>,
    map: Option<PathBuf>,
    model: Option<PathBuf>,
) -> PyResult<TableResult> {
    use sinew_analyses::emg::{process, read_mvc, read_signals, EmgRecipe, Normalization, Stage};
    use sinew_model::math::butterworth::FilterBand;
    let mut r = EmgRecipe::named(recipe).ok_or_else(|| err(format!("unknown recipe `{recipe}` (known: {})", EmgRecipe::NAMES.join(", "))))?;
    if let Some((lo, hi)) = band_pass {
        r.band_pass = Some(Stage { order: band_pass_order, band: FilterBand::BandPass(lo, hi) });
    }
    if no_band_pass {
        r.band_pass = None;
    }
    if let Some(f) = low_pass {
        r.low_pass = Some(Stage { order: low_pass_order, band: FilterBand::LowPass(f) });
    }
    r.remove_mean = remove_mean;
    r.delay_s = delay;
    let norm = match (&mvc, normalize) {
        (Some(p), _) => read_mvc(p).map_err(err)?,
        (None, "peak") => Normalization::Peak,
        (None, "none") => Normalization::None,
        (None, other) => return Err(err(format!("unknown normalize `{other}` (peak or none)"))),
    };
    let channels: Option<Vec<String>> = match channels.filter(|c| !c.is_none()) {
        Some(c) => Some(match c.extract::<String>() {
            Ok(s) => s.split(',').map(str::trim).filter(|x| !x.is_empty()).map(String::from).collect(),
            Err(_) => c.extract()?,
        }),
        None => None,
    };
    let t = py
        .detach(|| -> Result<Table, String> {
            use sinew_analyses::emg::compare::MuscleMap;
            let map = map.as_deref().map(MuscleMap::read).transpose().map_err(|e| e.to_string())?;
            if let (Some(m), Some(model_path)) = (&map, &model) {
                let md = load_osim(model_path).map_err(|e| e.to_string())?;
                let muscles: Vec<String> =
                    md.forces.iter().filter(|f| matches!(f.kind, sinew_model::ForceKind::Muscle { .. })).map(|f| f.name.clone()).collect();
                m.check_muscles(&muscles, model_path).map_err(|e| e.to_string())?;
            }
            let signals = read_signals(&emg).map_err(|e| e.to_string())?;
            let channels = match (&channels, &map) {
                (Some(c), _) => c.clone(),
                (None, Some(m)) => m.channels(),
                (None, None) => signals.labels.clone(),
            };
            let signals = signals.select(&channels).map_err(|e| e.to_string())?;
            let env = process(&signals, &r, &norm).map_err(|e| e.to_string())?;
            match &motion {
                Some(m) => {
                    let times = Table::read(m).map_err(|e| e.to_string())?;
                    Ok(env.resample(&times.time, m).map_err(|e| e.to_string())?.to_table("EMG envelopes"))
                }
                None => Ok(env.to_table("EMG envelopes")),
            }
        })
        .map_err(err)?;
    table_of(py, "EMG envelopes", &t)
}

/// Compares EMG envelopes with simulated activations as `sinew emg --activations` does:
/// `envelopes` the `TableResult` of [`emg`] at the EMG samples, `activations` a file or Motion
/// (e.g. a static-optimization `_activation.sto`), `map` a `channel,muscle[;muscle]` file
/// (default: channel names are muscle names), onsets at `onset_threshold` of each signal's peak.
/// Returns a dict: `comparison` (per pair: channel, muscle, frames, pearson_r, rms_difference,
/// emg_onset_s, activation_onset_s, onset_difference_s; `None` where undefined) and `pairs` (the
/// series at the activation frames: `emg:<channel>:<muscle>`, `activation:<muscle>`).
#[pyfunction]
#[pyo3(signature = (envelopes, activations, map = None, onset_threshold = 0.25))]
fn emg_comparison<'py>(
    py: Python<'py>,
    envelopes: &Bound<'py, TableResult>,
    activations: &Bound<'py, PyAny>,
    map: Option<PathBuf>,
    onset_threshold: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use sinew_analyses::emg::compare::{compare, paired_series, MuscleMap};
    let e = envelopes.as_any();
    let time: Vec<f64> = e.getattr("time")?.extract()?;
    let labels: Vec<String> = e.getattr("names")?.extract()?;
    let values: numpy::PyReadonlyArray2<'_, f64> = e.getattr("values")?.extract()?;
    let v = values.as_array();
    let env = sinew_analyses::emg::Envelopes {
        path: PathBuf::from("<envelopes>"),
        time_s: time,
        columns: (0..labels.len()).map(|j| v.column(j).to_vec()).collect(),
        labels,
    };
    let act = crate::Motion::from_arg(py, activations)?;
    let map = match &map {
        Some(p) => py.detach(|| MuscleMap::read(p)).map_err(err)?,
        None => MuscleMap::identity(&env.labels),
    };
    let rows = py.detach(|| compare(&env, &act.table, &act.path, &map, onset_threshold)).map_err(err)?;
    let list = PyList::empty(py);
    for r in &rows {
        let d = PyDict::new(py);
        d.set_item("channel", &r.channel)?;
        d.set_item("muscle", &r.muscle)?;
        d.set_item("frames", r.frames)?;
        d.set_item("pearson_r", r.pearson_r)?;
        d.set_item("rms_difference", r.rms_difference)?;
        d.set_item("emg_onset_s", r.emg_onset_s)?;
        d.set_item("activation_onset_s", r.activation_onset_s)?;
        d.set_item("onset_difference_s", r.onset_difference_s())?;
        list.append(d)?;
    }
    let (times, pairs) = paired_series(&env, &act.table, &map);
    let names = pairs.iter().flat_map(|p| [format!("emg:{}:{}", p.channel, p.muscle), format!("activation:{}", p.muscle)]).collect();
    let rows: Vec<Vec<f64>> = (0..times.len()).map(|k| pairs.iter().flat_map(|p| [p.emg[k], p.activation[k]]).collect()).collect();
    let out = PyDict::new(py);
    out.set_item("comparison", list)?;
    out.set_item("pairs", Py::new(py, table_result(py, "EMG vs activation", &times, names, &rows)?)?)?;
    Ok(out)
}

/// Adds the lab-data tools to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<InverseKinematicsResult>()?;
    m.add_class::<ScaleResult>()?;
    m.add_class::<ImuInverseKinematicsResult>()?;
    m.add_function(wrap_pyfunction!(inverse_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(scale, m)?)?;
    m.add_function(wrap_pyfunction!(imu_placer, m)?)?;
    m.add_function(wrap_pyfunction!(imu_inverse_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(emg, m)?)?;
    m.add_function(wrap_pyfunction!(emg_comparison, m)?)?;
    Ok(())
}
