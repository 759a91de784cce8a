//! Errors of building a simulator and of running it.

use thiserror::Error;

/// What went wrong in a simulation; a failed step carries its time and state.
#[derive(Debug, Error)]
pub enum SimError {
    /// A force of the model that the simulator cannot evaluate.
    #[error("force '{force}' ({type_name}): {message}")]
    UnsupportedForce {
        /// Force name.
        force: String,
        /// OpenSim class.
        type_name: String,
        /// Why.
        message: String,
    },
    /// A model feature the simulator cannot integrate.
    #[error("{0}")]
    UnsupportedModel(String),
    /// Controls name an actuator the model lacks.
    #[error("{source_name}: control '{name}' names no actuator of the model (actuators: {known})")]
    UnknownActuator {
        /// File or controller the controls came from.
        source_name: String,
        /// The unknown name.
        name: String,
        /// The model's actuators, comma separated.
        known: String,
    },
    /// An initial-states table lacks a state variable.
    #[error("{file}: initial states lack column '{column}' (state variable of the model)")]
    MissingStateColumn {
        /// File.
        file: String,
        /// Missing label.
        column: String,
    },
    /// Bad controls or state input (file, row, what).
    #[error("{file}: {message}")]
    BadInput {
        /// File.
        file: String,
        /// What is wrong (with row / element).
        message: String,
    },
    /// Muscle equilibrium could not be found at the initial state.
    #[error("muscle '{muscle}': no fibre equilibrium at t = {time_s} s: {message}")]
    Equilibrium {
        /// Muscle.
        muscle: String,
        /// Time, s.
        time_s: f64,
        /// Why.
        message: String,
    },
    /// The integrator could not take a step: its size fell below the minimum (or below what
    /// the clock resolves) without meeting the accuracy, or the derivatives were not finite.
    #[error("integration failed at t = {time_s} s: {reason} (step {step_size_s:e} s; worst state '{worst_state}' = {worst_value}); state: {state_summary}")]
    StepFailed {
        /// Time of the last accepted state, s.
        time_s: f64,
        /// Step size tried last, s.
        step_size_s: f64,
        /// Why.
        reason: String,
        /// Name of the state with the largest weighted error (or the first non-finite one).
        worst_state: String,
        /// Its value at the last accepted state.
        worst_value: f64,
        /// The last accepted state, `name=value` pairs.
        state_summary: String,
        /// The last accepted state vector `[q, u, z]`.
        state: Vec<f64>,
    },
    /// The step limit was reached before the final time.
    #[error("integration stopped at t = {time_s} s: {steps} steps taken, the limit (max_steps) before t_final = {t_final_s} s")]
    StepLimit {
        /// Time reached, s.
        time_s: f64,
        /// Steps taken.
        steps: usize,
        /// Requested final time, s.
        t_final_s: f64,
    },
    /// Bad integrator settings.
    #[error("integrator settings: {0}")]
    Settings(String),
}
