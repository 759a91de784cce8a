//! Simulations: `forward`, `metabolics` and `hybrid`, each the same library calls as its
//! subcommand in `crates/sinew-cli/src/cmd/` (`forward.rs`, `metabolics.rs`, `hybrid.rs`), with
//! numpy arrays in the results.

use crate::analyses::{table_result, TableResult};
use crate::lab::model_arg;
use crate::{err, warn, Motion};
use pyo3::prelude::*;
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{FrameStatus, SoSettings};
use sinew_simulation::hybrid::exo::{merge_osim_fragment, read_exo};
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use sinew_simulation::metabolics::states::evaluate_states;
use sinew_simulation::metabolics::ProbeSet;
use sinew_simulation::run::{simulate, state_at_time, ForwardSpec};
use sinew_simulation::{IntegratorOptions, Simulator};
use std::path::PathBuf;

/// A forward simulation as `sinew forward` (OpenSim's ForwardTool: Runge-Kutta-Merson with
/// Simbody's error control) from `t_initial` to `t_final` (s): the model's PrescribedControllers
/// then `controls` (a `.sto`/`.mot` or ControlSet `.xml` file), initial states from
/// `initial_states` (a states file or Motion, the row at `t_initial` or the closest earlier) or the
/// model's defaults, muscles equilibrated unless `equilibrate=False`. Returns the states table
/// (every accepted step; columns by OpenSim state path).
#[pyfunction]
#[pyo3(signature = (model, t_final, controls = None, initial_states = None, t_initial = 0.0, accuracy = 1e-5, min_step = None, accept_inaccurate_steps = false, max_step = 1.0, max_steps = 20000, equilibrate = true))]
#[allow(clippy::too_many_arguments)]
fn forward(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    t_final: f64,
    controls: Option<PathBuf>,
    initial_states: Option<&Bound<'_, PyAny>>,
    t_initial: f64,
    accuracy: f64,
    min_step: Option<f64>,
    accept_inaccurate_steps: bool,
    max_step: f64,
    max_steps: usize,
    equilibrate: bool,
) -> PyResult<TableResult> {
    let spec = ForwardSpec {
        t_initial_s: t_initial,
        t_final_s: t_final,
        integrator: IntegratorOptions {
            accuracy,
            min_step_s: min_step,
            max_step_s: Some(max_step),
            max_steps,
            accept_inaccurate_min_steps: accept_inaccurate_steps,
            ..Default::default()
        },
        equilibrate,
    };
    let (md, model_path) = model_arg(py, model)?;
    let states = initial_states.filter(|s| !s.is_none()).map(|s| Motion::from_arg(py, s)).transpose()?;
    let model_name = md.name.clone();
    let traj = py
        .detach(|| -> Result<_, String> {
            let sim = Simulator::new((*md).clone()).map_err(|e| format!("{}: {e}", model_path.display()))?;
            let mut c = sim.zero_controls();
            c.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), &model_path).map_err(|e| e.to_string())?;
            if let Some(f) = &controls {
                c.add_file(sim.actuator_names(), f).map_err(|e| e.to_string())?;
            }
            let y0 = match &states {
                Some(m) => state_at_time(&sim, &m.table, spec.t_initial_s, &m.path.display().to_string()).map_err(|e| e.to_string())?,
                None => sim.default_state(),
            };
            let traj = simulate(&sim, &c, &y0, &spec).map_err(|e| e.to_string())?;
            Ok((traj.states_table(&sim, &model_name), traj.stats.inaccurate_steps))
        })
        .map_err(err)?;
    let (table, inaccurate) = traj;
    if inaccurate > 0 {
        warn(
            py,
            &format!(
                "{inaccurate} steps at the minimum step size {:e} s did not meet the accuracy {:e} (accepted, as OpenSim does)",
                spec.integrator.min_step_s.unwrap_or(0.0),
                spec.integrator.accuracy
            ),
        )?;
    }
    let rows: Vec<Vec<f64>> = (0..table.time.len()).map(|r| table.columns.iter().map(|c| c[r]).collect()).collect();
    table_result(py, "States", &table.time, table.labels, &rows)
}

/// Every metabolic probe of the model's `<ProbeSet>` on each row of `states` (a states file or
/// Motion, columns by OpenSim path or pre-4.0 names), as `sinew metabolics` (OpenSim's
/// ProbeReporter), with the excitations of `controls` (a file or Motion; none: 0). Reads the
/// ProbeSet from the model's file. Returns the probe table, W.
#[pyfunction]
#[pyo3(signature = (model, states, controls = None))]
fn metabolics(py: Python<'_>, model: &Bound<'_, PyAny>, states: &Bound<'_, PyAny>, controls: Option<&Bound<'_, PyAny>>) -> PyResult<TableResult> {
    let (md, path) = model_arg(py, model)?;
    let text = std::fs::read_to_string(&path).map_err(|e| err(format!("reading {}: {e}", path.display())))?;
    let probes = ProbeSet::from_osim(&text, &path.display().to_string(), &md).map_err(err)?;
    if probes.probes.is_empty() {
        return Err(err(format!("{}: the model has no enabled probe in its <ProbeSet>", path.display())));
    }
    let states = Motion::from_arg(py, states)?;
    let controls = controls.filter(|c| !c.is_none()).map(|c| Motion::from_arg(py, c)).transpose()?;
    let table = py
        .detach(|| {
            let c = controls.as_ref().map(|m| (m.table.as_ref(), m.path.display().to_string()));
            evaluate_states(&md, &probes, &states.table, &states.path.display().to_string(), c.as_ref().map(|(t, f)| (*t, f.as_str())))
        })
        .map_err(err)?;
    table_result(py, "ModelProbes", &table.time_s, table.labels, &table.rows)
}

/// Hybrid simulation results: per report time.
#[pyclass(module = "sinew", frozen, get_all)]
pub struct HybridResult {
    /// Coordinates then speeds (`<coord>/value`, `<coord>/speed`), rad, m, rad/s, m/s.
    states: Py<TableResult>,
    /// Actuator activations / controls.
    activation: Py<TableResult>,
    /// Per strap: force on the exoskeleton (N, ground) and displacement (m): `<strap>_fx..dz`.
    straps: Py<TableResult>,
    /// Controller torques, N m.
    controller_torques: Py<TableResult>,
    /// Per report time: `solved`, `infeasible`, `not_converged` or `invalid_input`.
    status: Vec<String>,
    /// Integrator steps.
    steps: usize,
    /// Derivative evaluations.
    evaluations: usize,
}

/// Hybrid inverse/forward dynamics as `sinew hybrid`: coordinates not in `free` follow `motion`
/// (recruited from the muscles per evaluation), `free` ones (and the exoskeleton's) are
/// integrated from `t_initial` (default: the motion's first time) to `t_final` (s). `exo` is the
/// exoskeleton TOML (straps, controllers, contact), `actuators` ForceSet files appended to the
/// model, `external_loads` an ExternalLoads file; `fixed_step` (s) uses RK4 instead of Merson at
/// `accuracy`; `residual_weight` selects seed 003's force-ratio objective; `exo_bodies` an `.osim`
/// fragment (BodySet, JointSet, ForceSet) merged into the model file's text, read with `muscle_type`.
#[pyfunction]
#[pyo3(signature = (model, motion, t_final, free = Vec::new(), exo = None, t_initial = None, accuracy = 1e-6, fixed_step = None, exponent = 2.0, residual_weight = None, reserves = None, reserve_optimal_force = 1.0, external_loads = None, actuators = Vec::new(), ignore_extra_columns = false, exo_bodies = None, muscle_type = None))]
#[allow(clippy::too_many_arguments)]
fn hybrid(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    motion: &Bound<'_, PyAny>,
    t_final: f64,
    free: Vec<String>,
    exo: Option<PathBuf>,
    t_initial: Option<f64>,
    accuracy: f64,
    fixed_step: Option<f64>,
    exponent: f64,
    residual_weight: Option<f64>,
    reserves: Option<&str>,
    reserve_optimal_force: f64,
    external_loads: Option<PathBuf>,
    actuators: Vec<PathBuf>,
    ignore_extra_columns: bool,
    exo_bodies: Option<PathBuf>,
    muscle_type: Option<String>,
) -> PyResult<HybridResult> {
    let (mut model, model_path) = match &exo_bodies {
        None => {
            let (md, model_path) = model_arg(py, model)?;
            ((*md).clone(), model_path)
        }
        Some(frag) => {
            // As the CLI: the model file's text with the fragment merged, read with `muscle_type`.
            let model_path: PathBuf = match model.cast::<crate::Model>() {
                Ok(m) => m.get().path.clone(),
                Err(_) => model.extract()?,
            };
            let read = |p: &PathBuf| std::fs::read_to_string(p).map_err(|e| err(format!("reading {}: {e}", p.display())));
            let text = merge_osim_fragment(&read(&model_path)?, &model_path, &read(frag)?, frag).map_err(err)?;
            let opts = sinew_model::io::osim::LoadOptions { muscle_type };
            let m = sinew_model::io::osim::parse_osim_with(&text, &model_path, &opts)
                .map_err(|e| err(format!("{} with the fragment {}: {e}", model_path.display(), frag.display())))?;
            (m, model_path)
        }
    };
    sinew_model::io::osim::update_model_forces(&mut model, false, &actuators).map_err(err)?;
    let m = Motion::from_arg(py, motion)?;
    let mapped = map_table_with(&model, &m.table, &m.path, ignore_extra_columns).map_err(err)?;
    let external = match &external_loads {
        Some(p) => {
            let cwd = std::env::current_dir().map_err(|e| err(format!("reading the working directory: {e}")))?;
            let el = py.detach(|| ExternalLoads::load(p, &model, &cwd)).map_err(err)?;
            for w in &el.warnings {
                warn(py, w)?;
            }
            Some(std::sync::Arc::new(el))
        }
        None => None,
    };
    let prepared = py.detach(|| PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Zero, &m.path)).map_err(err)?;
    let mut free_ids = Vec::new();
    for n in &free {
        let Some(c) = model.coord_id(n) else { return Err(err(format!("free: no coordinate '{n}' in {}", model_path.display()))) };
        free_ids.push(c.idx());
    }
    sinew_simulation::hybrid::contact::add_ground(&mut model, exo.as_deref(), Some(&prepared)).map_err(err)?;
    let sim = HybridModel::new(model);
    let device = match &exo {
        Some(p) => read_exo(p, &sim.model, &sim.tree).map_err(err)?,
        None => Device::default(),
    };
    let reserve = match reserves.unwrap_or("none") {
        "auto" => Some(reserve_optimal_force),
        "none" => None,
        other => return Err(err(format!("reserves must be 'auto' or 'none', not '{other}'"))),
    };
    if exponent.is_nan() || exponent < 1.0 {
        return Err(err(format!("exponent must be >= 1, is {exponent}")));
    }
    let recruitment = match residual_weight {
        Some(w) if w > 0.0 && w.is_finite() => Recruitment::ForceRatioWithResidual { weight: w },
        Some(w) => return Err(err(format!("residual_weight must be positive and finite, is {w}"))),
        None => Recruitment::OpenSimEffort,
    };
    let method = match fixed_step {
        Some(h) => OdeMethod::FixedRk4 { step_s: h },
        None => OdeMethod::Merson { accuracy, max_step_s: None },
    };
    let t0 = t_initial.unwrap_or(prepared.time.first().copied().unwrap_or(0.0));
    let spec = HybridSpec {
        free: free_ids,
        so: SoSettings { exponent, reserve_optimal_force: reserve, external_loads: external, ..Default::default() },
        recruitment,
        method,
        t_initial_s: t0,
        t_final_s: t_final,
        report_interval_s: None,
    };
    let res = py
        .detach(|| run_hybrid(&sim, Some(&prepared), &spec, &device, &sinew_simulation::Controls::zero(0), None))
        .map_err(|e| err(format!("{}: {e}", model_path.display())))?;
    let mut labels: Vec<String> = sim.model.coordinates.iter().map(|c| format!("{}/value", c.name)).collect();
    labels.extend(sim.model.coordinates.iter().map(|c| format!("{}/speed", c.name)));
    let states: Vec<Vec<f64>> = res.q.iter().zip(&res.u).map(|(q, u)| q.iter().chain(u).copied().collect()).collect();
    let strap_labels = res.strap_names.iter().flat_map(|s| ["fx", "fy", "fz", "dx", "dy", "dz"].map(|k| format!("{s}_{k}"))).collect();
    let strap_rows: Vec<Vec<f64>> =
        res.straps.iter().map(|row| row.iter().flat_map(|s| s.force_on_exo_n.iter().chain(&s.displacement_m).copied().collect::<Vec<_>>()).collect()).collect();
    let status = res.status.iter().map(FrameStatus::kind_name).map(String::from).collect();
    Ok(HybridResult {
        states: Py::new(py, table_result(py, "Hybrid states", &res.time_s, labels, &states)?)?,
        activation: Py::new(py, table_result(py, "Hybrid activation", &res.time_s, res.actuator_names.clone(), &res.activation)?)?,
        straps: Py::new(py, table_result(py, "Hybrid straps", &res.time_s, strap_labels, &strap_rows)?)?,
        controller_torques: Py::new(py, table_result(py, "Hybrid controller torques", &res.time_s, res.controller_names.clone(), &res.controller_torque_nm)?)?,
        status,
        steps: res.steps,
        evaluations: res.evaluations,
    })
}

/// Adds the simulations to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<HybridResult>()?;
    m.add_function(wrap_pyfunction!(forward, m)?)?;
    m.add_function(wrap_pyfunction!(metabolics, m)?)?;
    m.add_function(wrap_pyfunction!(hybrid, m)?)?;
    Ok(())
}
