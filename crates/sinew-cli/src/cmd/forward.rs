//! `sinew forward`: a forward simulation as OpenSim's ForwardTool runs it, writing
//! `<name>_states.sto`; also the ForwardTool arm of `sinew run-tool`.

use super::common::out_dir;
use anyhow::{Context, Result};
use sinew_analyses::setup::ForwardSetup;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::run::{simulate, simulate_scheme, state_at_time, ForwardSpec};
use sinew_simulation::{IntegratorOptions, Scheme, Simulator};
use std::path::{Path, PathBuf};

/// Forward simulation (Runge-Kutta-Merson with Simbody's error control, as OpenSim's ForwardTool).
#[derive(clap::Args)]
#[command(after_help = "Controls: the model's PrescribedControllers, then --controls (a .sto/.mot table with one \
column per actuator, optionally named <actuator>.excitation, or an OpenSim ControlSet .xml of ControlLinear nodes), \
linearly interpolated; actuators without a control get 0. Initial state: --initial-states (every state variable \
by its OpenSim path; the row at --t-initial or the closest earlier one, as OpenSim) or the model's defaults; muscles are then equilibrated unless \
--no-equilibrate. Every accepted step is written, as OpenSim's ForwardTool writes its states.")]
pub struct Args {
    /// The `.osim` model.
    #[arg(long)]
    pub model: PathBuf,
    /// Controls file (`.sto`/`.mot` or ControlSet `.xml`).
    #[arg(long)]
    pub controls: Option<PathBuf>,
    /// Initial states file (`.sto`).
    #[arg(long)]
    pub initial_states: Option<PathBuf>,
    /// Start time, s.
    #[arg(long, default_value_t = 0.0)]
    pub t_initial: f64,
    /// End time, s.
    #[arg(long)]
    pub t_final: f64,
    /// Integrator accuracy (ForwardTool's integrator_error_tolerance).
    #[arg(long, default_value_t = 1e-5)]
    pub accuracy: f64,
    /// Minimum step size, s (default none: steps shrink until they meet the accuracy or
    /// the clock cannot resolve them). A step that cannot meet the accuracy at this size is
    /// an error, unless --accept-inaccurate-steps.
    #[arg(long)]
    pub min_step: Option<f64>,
    /// Accept steps at --min-step that miss the accuracy, as OpenSim (Simbody) does silently;
    /// their count is reported.
    #[arg(long)]
    pub accept_inaccurate_steps: bool,
    /// Maximum step size, s.
    #[arg(long, default_value_t = 1.0)]
    pub max_step: f64,
    /// Step limit.
    #[arg(long, default_value_t = 20000)]
    pub max_steps: usize,
    /// Keep the initial fibre lengths (no muscle equilibration).
    #[arg(long)]
    pub no_equilibrate: bool,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Name of the output files (default: the model's name).
    #[arg(long)]
    pub name: Option<String>,
    /// Decimals written.
    #[arg(long, default_value_t = 8)]
    pub precision: usize,
    /// Integrator: `rkm` (OpenSim's Runge-Kutta-Merson), `ros2` (semi-implicit ROS2,
    /// implicit in the muscle states, error-controlled at --accuracy), `ros2-fixed` and
    /// `rk4` (fixed steps of --step).
    #[arg(long, default_value = "rkm")]
    pub integrator: String,
    /// Fixed step size, s (`ros2-fixed`, `rk4`).
    #[arg(long)]
    pub step: Option<f64>,
}

/// Runs `sinew forward`.
pub fn run(a: Args) -> Result<()> {
    let spec = ForwardSpec {
        t_initial_s: a.t_initial,
        t_final_s: a.t_final,
        integrator: IntegratorOptions {
            accuracy: a.accuracy,
            min_step_s: a.min_step,
            max_step_s: Some(a.max_step),
            max_steps: a.max_steps,
            accept_inaccurate_min_steps: a.accept_inaccurate_steps,
            ..Default::default()
        },
        equilibrate: !a.no_equilibrate,
    };
    let fixed = || a.step.ok_or_else(|| anyhow::anyhow!("--integrator {} needs --step", a.integrator));
    let scheme = match a.integrator.as_str() {
        "rkm" => None,
        "ros2" => Some(Scheme::AdaptiveRos2(spec.integrator)),
        "ros2-fixed" => Some(Scheme::SemiImplicitRos2 { step_s: fixed()? }),
        "rk4" => Some(Scheme::FixedStepRk4 { step_s: fixed()? }),
        other => anyhow::bail!("unknown --integrator '{other}' (rkm, ros2, ros2-fixed, rk4)"),
    };
    let extras = Extras { scheme, ..Extras::default() };
    forward(&a.model, a.controls.as_deref(), a.initial_states.as_deref(), &spec, &a.out, a.name.as_deref(), a.precision, &extras)
}

/// Runs a ForwardTool setup (`sinew run-tool`). As OpenSim, steps at the setup's
/// `minimum_integrator_step_size` that miss the accuracy are accepted (and counted in a warning).
pub fn run_setup(s: &ForwardSetup, out: Option<&Path>) -> Result<()> {
    s.defaults.check_file(&s.model_file)?;
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    let spec = ForwardSpec {
        t_initial_s: s.initial_time_s,
        t_final_s: s.final_time_s,
        integrator: IntegratorOptions {
            accuracy: s.accuracy,
            min_step_s: Some(s.min_step_s),
            max_step_s: Some(s.max_step_s),
            max_steps: s.max_steps,
            accept_inaccurate_min_steps: true,
            ..Default::default()
        },
        equilibrate: s.solve_for_equilibrium,
    };
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| s.results_directory.clone());
    let name = (!s.name.is_empty()).then_some(s.name.as_str());
    let extras = Extras {
        force_set_files: s.force_set_files.clone(),
        replace_force_set: s.replace_force_set,
        external_loads_file: s.external_loads_file.clone(),
        setup_dir: s.file.parent().map(Path::to_path_buf).unwrap_or_default(),
        scheme: None,
    };
    forward(&s.model_file, s.controls_file.as_deref(), s.states_file.as_deref(), &spec, &dir, name, s.output_precision, &extras)
}

/// ForwardTool inputs beyond the model, controls and states.
#[derive(Default)]
struct Extras {
    force_set_files: Vec<std::path::PathBuf>,
    replace_force_set: bool,
    external_loads_file: Option<std::path::PathBuf>,
    setup_dir: std::path::PathBuf,
    /// Another integrator than Runge-Kutta-Merson (`sinew forward --integrator`).
    scheme: Option<Scheme>,
}

/// OpenSim's `ExternalLoads` as a load of the simulation, keeping the data (the splines'
/// values) of the last time it was evaluated at: Runge-Kutta-Merson evaluates two stages at
/// `t0 + h/3` and starts the next step at the last stage's time, so about 2 of 5 evaluations
/// repeat a time. The same time gives the same data, bit for bit.
#[derive(Debug)]
struct ExternalLoadsAsLoad {
    loads: sinew_analyses::external_loads::ExternalLoads,
    /// The time (s) and the data (`ExternalLoads::data_into`) of the last evaluation; NaN
    /// before the first.
    last: std::sync::Mutex<(f64, Vec<sinew_model::math::spatial::Vec3>)>,
}

impl ExternalLoadsAsLoad {
    fn new(loads: sinew_analyses::external_loads::ExternalLoads) -> Self {
        let data = vec![sinew_model::math::spatial::Vec3::zeros(); loads.data_len()];
        ExternalLoadsAsLoad { loads, last: std::sync::Mutex::new((f64::NAN, data)) }
    }
}

impl sinew_simulation::controls::ExternalLoad for ExternalLoadsAsLoad {
    fn apply(&self, t_s: f64, tree: &sinew_kinematics::Tree, kin: &sinew_kinematics::KinematicsData, loads: &mut sinew_dynamics::inverse::AppliedLoads) {
        // Another thread evaluating at the same moment: compute directly (same values).
        let Ok(mut last) = self.last.try_lock() else {
            return self.loads.apply(t_s, tree, kin, loads);
        };
        let (t_last, data) = &mut *last;
        if t_last.to_bits() != t_s.to_bits() {
            self.loads.data_into(t_s, data);
            *t_last = t_s;
        }
        self.loads.apply_data(data, tree, kin, loads);
    }
}

fn forward(
    model_path: &Path,
    controls_file: Option<&Path>,
    states: Option<&Path>,
    spec: &ForwardSpec,
    out: &Path,
    name: Option<&str>,
    precision: usize,
    extras: &Extras,
) -> Result<()> {
    let mut model = load_osim(model_path)?;
    if !extras.force_set_files.is_empty() {
        sinew_model::io::osim::update_model_forces(&mut model, extras.replace_force_set, &extras.force_set_files)?;
    }
    let external = match &extras.external_loads_file {
        Some(f) => Some(sinew_analyses::external_loads::ExternalLoads::load(f, &model, &extras.setup_dir)?),
        None => None,
    };
    super::common::warn_model(&model);
    let model_name = model.name.clone();
    let sim = Simulator::new(model).with_context(|| format!("{}", model_path.display()))?;
    let mut controls = sim.zero_controls();
    controls.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), model_path)?;
    if let Some(f) = controls_file {
        controls.add_file(sim.actuator_names(), f)?;
    }
    if let Some(e) = external {
        controls.external.push(std::sync::Arc::new(ExternalLoadsAsLoad::new(e)));
    }
    let y0 = match states {
        Some(f) => {
            let t = Table::read(f)?;
            state_at_time(&sim, &t, spec.t_initial_s, &f.display().to_string())?
        }
        None => sim.default_state(),
    };
    let t0 = std::time::Instant::now();
    let traj = match extras.scheme {
        Some(scheme) => simulate_scheme(&sim, &controls, &y0, spec, scheme)?,
        None => simulate(&sim, &controls, &y0, spec)?,
    };
    let dt = t0.elapsed().as_secs_f64();
    if traj.stats.inaccurate_steps > 0 {
        eprintln!(
            "warning: {} steps at the minimum step size {:e} s did not meet the accuracy {:e} (accepted, as OpenSim does)",
            traj.stats.inaccurate_steps,
            spec.integrator.min_step_s.unwrap_or(0.0),
            spec.integrator.accuracy
        );
    }
    out_dir(out)?;
    let name = name.map(str::to_string).unwrap_or(model_name);
    let path = out.join(format!("{name}_states.sto"));
    traj.states_table(&sim, &name).write_storage(&path, precision)?;
    let sim_time = spec.t_final_s - spec.t_initial_s;
    println!(
        "wrote {} ({} steps, {} derivative evaluations, {:.6} s wall for {:.3} s simulated: {:.1}x real time)",
        path.display(),
        traj.stats.steps_taken,
        traj.stats.evaluations,
        dt,
        sim_time,
        sim_time / dt.max(1e-12)
    );
    Ok(())
}
