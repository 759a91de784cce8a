//! A whole forward simulation as OpenSim's ForwardTool runs it: from an initial state at
//! `t_initial` to `t_final`, every accepted integrator step recorded.

use crate::controls::Controls;
use crate::error::SimError;
use crate::integrator::{IntegratorOptions, IntegratorStats, RungeKuttaMerson};
use crate::system::Simulator;
use sinew_model::io::table::Table;

/// What to run.
#[derive(Clone, Copy, Debug)]
pub struct ForwardSpec {
    /// Start time, s.
    pub t_initial_s: f64,
    /// End time, s.
    pub t_final_s: f64,
    /// Integrator settings.
    pub integrator: IntegratorOptions,
    /// Equilibrate the muscles at the initial state (ForwardTool's
    /// `solve_for_equilibrium_for_auxiliary_states`).
    pub equilibrate: bool,
}

/// A recorded trajectory: the initial state and the state after every accepted step.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// Times, s.
    pub time_s: Vec<f64>,
    /// States `[q, u, z]`, one per time.
    pub states: Vec<Vec<f64>>,
    /// Integrator counters.
    pub stats: IntegratorStats,
}

/// Runs a forward simulation from `y0` (equilibrated first if the spec says so).
pub fn simulate(sim: &Simulator, controls: &Controls, y0: &[f64], spec: &ForwardSpec) -> Result<Trajectory, SimError> {
    if !(spec.t_final_s.is_finite() && spec.t_initial_s.is_finite() && spec.t_final_s > spec.t_initial_s) {
        return Err(SimError::Settings(format!("final time {} s must be finite and after the initial time {} s", spec.t_final_s, spec.t_initial_s)));
    }
    if y0.len() != sim.ny() {
        return Err(SimError::Settings(format!("initial state has {} values, the model {}", y0.len(), sim.ny())));
    }
    let mut data = sim.data();
    // This run evaluates `controls` only.
    sim.reuse_controls_at_equal_times(&mut data);
    let mut y = y0.to_vec();
    if spec.equilibrate {
        sim.equilibrate_muscles(&mut data, spec.t_initial_s, &mut y)?;
    }
    let mut integ = RungeKuttaMerson::new(sim, spec.integrator)?;
    let mut t = spec.t_initial_s;
    let mut traj = Trajectory { time_s: vec![t], states: vec![y.clone()], stats: IntegratorStats::default() };
    integ.step_to(sim, &mut data, controls, &mut t, &mut y, spec.t_final_s, |r| {
        traj.time_s.push(r.time_s);
        traj.states.push(r.y.to_vec());
    })?;
    traj.stats = integ.stats;
    Ok(traj)
}

/// Runs a forward simulation from `y0` with any [`crate::Scheme`] (the spec's integrator
/// options are ignored); every step recorded, counters in `stats`.
pub fn simulate_scheme(sim: &Simulator, controls: &Controls, y0: &[f64], spec: &ForwardSpec, scheme: crate::Scheme) -> Result<Trajectory, SimError> {
    if !(spec.t_final_s.is_finite() && spec.t_initial_s.is_finite() && spec.t_final_s > spec.t_initial_s) {
        return Err(SimError::Settings(format!("final time {} s must be finite and after the initial time {} s", spec.t_final_s, spec.t_initial_s)));
    }
    if y0.len() != sim.ny() {
        return Err(SimError::Settings(format!("initial state has {} values, the model {}", y0.len(), sim.ny())));
    }
    let mut data = sim.data();
    // This run evaluates `controls` only.
    sim.reuse_controls_at_equal_times(&mut data);
    let mut y = y0.to_vec();
    if spec.equilibrate {
        sim.equilibrate_muscles(&mut data, spec.t_initial_s, &mut y)?;
    }
    let mut stepper = crate::Stepper::new(sim, scheme)?;
    let mut t = spec.t_initial_s;
    let mut traj = Trajectory { time_s: vec![t], states: vec![y.clone()], stats: IntegratorStats::default() };
    stepper.step_to(sim, &mut data, controls, &mut t, &mut y, spec.t_final_s, |ts, ys| {
        traj.time_s.push(ts);
        traj.states.push(ys.to_vec());
    })?;
    traj.stats = match &stepper {
        crate::Stepper::RungeKuttaMerson(i) => i.stats,
        _ => IntegratorStats {
            steps_taken: traj.time_s.len() - 1,
            steps_attempted: traj.time_s.len() - 1,
            evaluations: stepper.evaluations(),
            inaccurate_steps: 0,
        },
    };
    Ok(traj)
}

impl Trajectory {
    /// The states table OpenSim's ForwardTool writes (`<name>_states.sto`): one column per
    /// state variable by its path, in OpenSim's order, radians.
    pub fn states_table(&self, sim: &Simulator, name: &str) -> Table {
        let columns = sim.state_name_index().iter().map(|&i| self.states.iter().map(|y| y[i]).collect()).collect();
        Table {
            name: name.to_string(),
            header: vec![name.to_string(), "version=1".into(), "inDegrees=no".into()],
            in_degrees: false,
            labels: sim.state_names().to_vec(),
            time: self.time_s.clone(),
            columns,
        }
    }
}

/// The initial state for time `t_s` from a states table, as OpenSim's ForwardTool picks it:
/// the row at `t_s`, or else the closest earlier row (no interpolation; the first row if
/// `t_s` precedes the table). Every state variable must have a column.
pub fn state_at_time(sim: &Simulator, table: &Table, t_s: f64, file: &str) -> Result<Vec<f64>, SimError> {
    let n = table.time.len();
    if n == 0 {
        return Err(SimError::BadInput { file: file.to_string(), message: "the table has no rows".into() });
    }
    let k = table.time.partition_point(|&x| x <= t_s);
    sim.state_from_table(table, k.saturating_sub(1), file)
}
