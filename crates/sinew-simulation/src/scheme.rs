//! The integrator choice: one enum arm per scheme, one stepper per run.

use crate::controls::Controls;
use crate::error::SimError;
use crate::fixed_step::FixedStepRk4;
use crate::integrator::{IntegratorOptions, RungeKuttaMerson};
use crate::semi_implicit::SemiImplicitRos2;
use crate::step_control::ConstraintDrift;
use crate::system::{SimData, Simulator};

/// Which integrator advances a run.
#[derive(Clone, Copy, Debug)]
pub enum Scheme {
    /// OpenSim's default: Runge-Kutta-Merson with Simbody's error control.
    RungeKuttaMerson(IntegratorOptions),
    /// Classical RK4 with a fixed step, s.
    FixedStepRk4 {
        /// Step size, s.
        step_s: f64,
    },
    /// ROS2 Rosenbrock W-method, implicit in the muscle states, fixed step, s.
    SemiImplicitRos2 {
        /// Step size, s.
        step_s: f64,
    },
    /// The same ROS2 with error control (accuracy, min/max/initial step, step limit).
    AdaptiveRos2(IntegratorOptions),
}

/// A scheme's integrator with its buffers.
#[derive(Clone, Debug)]
pub enum Stepper {
    /// See [`Scheme::RungeKuttaMerson`].
    RungeKuttaMerson(RungeKuttaMerson),
    /// See [`Scheme::FixedStepRk4`].
    FixedStepRk4(FixedStepRk4),
    /// See [`Scheme::SemiImplicitRos2`].
    SemiImplicitRos2(SemiImplicitRos2),
}

impl Stepper {
    /// The integrator of `scheme` for `sim`; bad settings are [`SimError::Settings`].
    pub fn new(sim: &Simulator, scheme: Scheme) -> Result<Self, SimError> {
        Ok(match scheme {
            Scheme::RungeKuttaMerson(o) => Stepper::RungeKuttaMerson(RungeKuttaMerson::new(sim, o)?),
            Scheme::FixedStepRk4 { step_s } => Stepper::FixedStepRk4(FixedStepRk4::new(sim, step_s)?),
            Scheme::SemiImplicitRos2 { step_s } => Stepper::SemiImplicitRos2(SemiImplicitRos2::new(sim, step_s)?),
            Scheme::AdaptiveRos2(o) => Stepper::SemiImplicitRos2(SemiImplicitRos2::adaptive(sim, o)?),
        })
    }

    /// Advances `(t, y)` to exactly `t_target`, calling `on_step(t, y)` after every step.
    pub fn step_to(
        &mut self,
        sim: &Simulator,
        data: &mut SimData,
        controls: &Controls,
        t: &mut f64,
        y: &mut [f64],
        t_target: f64,
        mut on_step: impl FnMut(f64, &[f64]),
    ) -> Result<(), SimError> {
        match self {
            Stepper::RungeKuttaMerson(i) => i.step_to(sim, data, controls, t, y, t_target, |r| on_step(r.time_s, r.y)),
            Stepper::FixedStepRk4(i) => i.step_to(sim, data, controls, t, y, t_target, on_step),
            Stepper::SemiImplicitRos2(i) => i.step_to(sim, data, controls, t, y, t_target, on_step),
        }
    }

    /// Largest constraint errors found after a step, before its projection.
    pub fn constraint_drift(&self) -> ConstraintDrift {
        match self {
            Stepper::RungeKuttaMerson(i) => i.projection.drift,
            Stepper::FixedStepRk4(i) => i.projection.drift,
            Stepper::SemiImplicitRos2(i) => i.projection.drift,
        }
    }

    /// Derivative evaluations so far.
    pub fn evaluations(&self) -> usize {
        match self {
            Stepper::RungeKuttaMerson(i) => i.stats.evaluations,
            Stepper::FixedStepRk4(i) => i.evaluations,
            Stepper::SemiImplicitRos2(i) => i.evaluations,
        }
    }
}
