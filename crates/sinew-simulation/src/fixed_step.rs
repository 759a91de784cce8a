//! Fixed-step classical Runge-Kutta (RK4) for studies: four derivative evaluations per step,
//! no error estimate, no rejected steps. Cheaper than [`crate::RungeKuttaMerson`] (five
//! evaluations per attempt, plus rejections) when the step can be chosen once for a family
//! of runs (design sweeps, optimizations), at the price of an error that is not controlled:
//! measure it against a Runge-Kutta-Merson run of the same model before relying on it
//! (`tests/fixed_step.rs` prints the error of several step sizes for arm26 and Tug_of_War;
//! DEVELOPERS.md, "Simulation", lists them). Explicit: a step above the stability limit of the
//! stiffest state (compliant tendons, contact) diverges, which is reported as a failed step.
//! Models with constraints are projected onto them after every step, as Simbody does
//! ([`FixedStepRk4::projection`]).

use crate::controls::Controls;
use crate::error::SimError;
use crate::step_control::{fixed_step_end, step_failure, Projection, DEFAULT_CONSTRAINT_TOLERANCE};
use crate::system::{SimData, Simulator};

/// Fixed-step RK4 and its buffers (one per run).
#[derive(Clone, Debug)]
pub struct FixedStepRk4 {
    /// Step size, s.
    pub step_s: f64,
    /// Steps taken.
    pub steps_taken: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    ytmp: Vec<f64>,
    /// The constraint projection after each step (tolerance [`DEFAULT_CONSTRAINT_TOLERANCE`]
    /// unless set).
    pub projection: Projection,
}

impl FixedStepRk4 {
    /// An integrator with step `step_s` (positive, finite) for a simulator's state size.
    pub fn new(sim: &Simulator, step_s: f64) -> Result<Self, SimError> {
        if !(step_s > 0.0 && step_s.is_finite()) {
            return Err(SimError::Settings(format!("fixed step size must be positive and finite, got {step_s}")));
        }
        let ny = sim.ny();
        Ok(FixedStepRk4 {
            step_s,
            steps_taken: 0,
            evaluations: 0,
            k1: vec![0.0; ny],
            k2: vec![0.0; ny],
            k3: vec![0.0; ny],
            k4: vec![0.0; ny],
            ytmp: vec![0.0; ny],
            projection: Projection::new(sim, DEFAULT_CONSTRAINT_TOLERANCE),
        })
    }

    /// Advances `(t, y)` to exactly `t_target` in steps of `step_s` (the last one shortened to
    /// land on `t_target`), calling `on_step(t, y)` after each. A non-finite state or a failed
    /// derivative evaluation is a [`SimError::StepFailed`] with the time and the last state.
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
        let ny = y.len();
        if sim.has_prescribed() {
            sim.prescribe(*t, y);
        }
        while *t < t_target {
            let t0 = *t;
            // Land on the target exactly; avoid a sliver step below 1e-3 of the step size.
            let (h, t1) = fixed_step_end(t0, self.step_s, t_target);
            let fail = |me: &Self, reason: String, y: &[f64]| step_failure(sim, t0, me.step_s, y, reason, None);
            self.evaluations += 4;
            let r = (|| {
                sim.derivatives(data, controls, t0, y, &mut self.k1)?;
                for i in 0..ny {
                    self.ytmp[i] = y[i] + 0.5 * h * self.k1[i];
                }
                sim.derivatives(data, controls, t0 + 0.5 * h, &self.ytmp, &mut self.k2)?;
                for i in 0..ny {
                    self.ytmp[i] = y[i] + 0.5 * h * self.k2[i];
                }
                sim.derivatives(data, controls, t0 + 0.5 * h, &self.ytmp, &mut self.k3)?;
                for i in 0..ny {
                    self.ytmp[i] = y[i] + h * self.k3[i];
                }
                sim.derivatives(data, controls, t0 + h, &self.ytmp, &mut self.k4)
            })();
            if let Err(e) = r {
                return Err(fail(self, format!("fixed step of {h} s: {}", e.message), y));
            }
            for i in 0..ny {
                self.ytmp[i] = y[i] + (h / 6.0) * (self.k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
            }
            if let Some(i) = self.ytmp.iter().position(|v| !v.is_finite()) {
                return Err(fail(
                    self,
                    format!("fixed step of {h} s: '{}' is not finite after the step (step above the stability limit?)", sim.state_name_of(i)),
                    y,
                ));
            }
            y.copy_from_slice(&self.ytmp);
            *t = t1;
            if sim.has_prescribed() {
                sim.prescribe(*t, y);
            }
            self.projection.apply(sim, data, t1, self.step_s, y)?;
            self.steps_taken += 1;
            on_step(*t, y);
        }
        Ok(())
    }
}
