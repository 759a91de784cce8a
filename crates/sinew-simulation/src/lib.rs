//! sinew layer 4b: forward simulation above the dynamics layer.
//!
//! A [`Simulator`] is compiled once from a model (tree, paths, the state layout, muscle
//! state dynamics, the actuators' order) and is immutable; each run owns a [`SimData`]
//! (kinematics, dynamics and path buffers, sized once) and a state vector
//! `y = [q, u, z]` (coordinates, speeds, then the muscles' activations and fibre lengths,
//! as Simbody orders them). [`integrator::RungeKuttaMerson`] advances the state with
//! Simbody's error control so trajectories compare with OpenSim's `Manager` / ForwardTool.

pub mod controls;
pub mod error;
pub mod fixed_step;
pub mod hybrid;
pub mod integrator;
pub mod metabolics;
pub mod muscle;
pub mod run;
pub mod scheme;
pub mod semi_implicit;
pub mod step_control;
pub mod system;

pub use controls::Controls;
pub use error::SimError;
pub use fixed_step::FixedStepRk4;
pub use integrator::{IntegratorOptions, RungeKuttaMerson, StepRecord};
pub use scheme::{Scheme, Stepper};
pub use semi_implicit::SemiImplicitRos2;
pub use system::{SimData, Simulator};
