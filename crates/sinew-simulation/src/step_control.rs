//! Simbody's step-size control (`IntegratorRep::adjustStepSize`), shared by every
//! error-controlled integrator of this crate ([`crate::RungeKuttaMerson`],
//! [`crate::hybrid::ode`], the adaptive semi-implicit scheme), the step-end choice and the
//! failed-step error of every integrator.

use crate::error::SimError;
use crate::system::{SimData, Simulator};

/// Limits of a step-size adjustment.
#[derive(Clone, Copy, Debug)]
pub struct StepLimits {
    /// Requested accuracy (error norm to meet).
    pub accuracy: f64,
    /// Minimum step size, s.
    pub min_step_s: Option<f64>,
    /// Maximum step size, s.
    pub max_step_s: Option<f64>,
    /// `1 / (order + 1)` of the error estimate (Merson: 1/4).
    pub exponent: f64,
}

/// New step size after a step of size `cur_s` with error norm `err`; `limited` when the step
/// was cut short by a report time (then it does not grow). Returns `(new_s, accepted)`:
/// `h' = 0.9 h (acc/err)^exponent`, grown only by at least 1.2x and at most 5x, shrunk by at
/// least 0.9x and at most 10x and not after a step that met the accuracy, then the min/max
/// limits; the step is accepted when the new size is not smaller.
pub fn adjust_step_size(cur_s: f64, err: f64, limited: bool, lim: &StepLimits) -> (f64, bool) {
    const SAFETY: f64 = 0.9;
    const MIN_SHRINK: f64 = 0.1;
    const MAX_GROW: f64 = 5.0;
    const HYST_LOW: f64 = 0.9;
    const HYST_HIGH: f64 = 1.2;
    let acc = lim.accuracy;
    let cur = cur_s;
    let mut new = if !err.is_finite() {
        MIN_SHRINK * cur
    } else if err == 0.0 {
        MAX_GROW * cur
    } else {
        SAFETY * cur * (acc / err).powf(lim.exponent)
    };
    if new > cur && (limited || new < HYST_HIGH * cur) {
        new = cur;
    }
    if new < cur {
        if err <= acc {
            new = cur;
        } else {
            new = new.min(HYST_LOW * cur);
        }
    }
    new = new.min(MAX_GROW * cur).max(MIN_SHRINK * cur);
    if let Some(m) = lim.min_step_s {
        new = new.max(m);
    }
    if let Some(m) = lim.max_step_s {
        new = new.min(m);
    }
    (new, new >= cur)
}

/// End time of the next error-controlled step of size `h_s` from `t0` towards `t_target`
/// (Simbody's rule, as `RungeKuttaMerson`, `hybrid::ode` and the adaptive ROS2 use it):
/// `t_target` when it is nearer than `0.95 h` (then the step is `limited`: it does not
/// grow after it) or within `1.001 h` (land on it rather than leave a sliver), else
/// `t0 + h`. Returns `(t1, limited)`.
pub fn step_end(t0: f64, h_s: f64, t_target: f64) -> (f64, bool) {
    if t_target < t0 + 0.95 * h_s {
        (t_target, true)
    } else if t_target > t0 + 1.001 * h_s {
        (t0 + h_s, false)
    } else {
        (t_target, false)
    }
}

/// Size and end time of the next fixed step of `step_s` from `t0` towards `t_target`: the
/// last step is shortened (or stretched by up to 1e-3 of `step_s`, to avoid a sliver) to
/// land on `t_target` exactly. Returns `(h, t1)`.
pub fn fixed_step_end(t0: f64, step_s: f64, t_target: f64) -> (f64, f64) {
    if t_target - t0 <= step_s * 1.001 {
        let h = t_target - t0;
        // A remainder that equals the step exactly ends at `t0 + h` (as before the merge).
        (h, if h == step_s { t0 + h } else { t_target })
    } else {
        (step_s, t0 + step_s)
    }
}

/// The [`SimError::StepFailed`] of a step from `(time_s, y)`: the worst state is `worst`, or
/// else the first non-finite entry of `y` (else the first state); every state is listed by
/// its OpenSim name.
pub fn step_failure(sim: &Simulator, time_s: f64, step_size_s: f64, y: &[f64], reason: String, worst: Option<usize>) -> SimError {
    let worst = worst.or_else(|| y.iter().position(|v| !v.is_finite())).unwrap_or(0);
    let summary = sim.state_names().iter().zip(sim.state_name_index()).map(|(n, &i)| format!("{n}={}", y[i])).collect::<Vec<_>>().join(", ");
    SimError::StepFailed {
        time_s,
        step_size_s,
        reason,
        worst_state: sim.state_name_of(worst).to_string(),
        worst_value: y.get(worst).copied().unwrap_or(f64::NAN),
        state_summary: summary,
        state: y.to_vec(),
    }
}

/// Constraint tolerance of the fixed-step schemes (which have no accuracy): OpenSim's default
/// integrator accuracy, which Simbody also uses as the constraint tolerance.
pub const DEFAULT_CONSTRAINT_TOLERANCE: f64 = 1e-5;

/// Largest constraint errors found after steps, before their projections (models with
/// `<ConstraintSet>` constraints only).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstraintDrift {
    /// Largest position error, m or rad.
    pub position: f64,
    /// Largest velocity error, m/s or rad/s.
    pub velocity: f64,
}

/// The constraint projection after each accepted step of an integrator, as Simbody's
/// `project` ([`Simulator::project_constraints`]); on only for models with `<ConstraintSet>`
/// constraints.
#[derive(Clone, Copy, Debug)]
pub struct Projection {
    /// Whether accepted states are projected (off: the constraints drift with the step's
    /// truncation error; for comparison).
    pub enabled: bool,
    /// Constraint tolerance (Simbody's: the integrator accuracy); set with
    /// [`Projection::set_tolerance`].
    tolerance: f64,
    /// Largest constraint errors found after a step, before its projection.
    pub drift: ConstraintDrift,
}

impl Projection {
    /// The projection of `sim`'s constraints at tolerance `tolerance`.
    pub fn new(sim: &Simulator, tolerance: f64) -> Self {
        Projection { enabled: sim.has_model_constraints(), tolerance, drift: ConstraintDrift::default() }
    }

    /// Constraint tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Sets the constraint tolerance (positive, finite; else [`SimError::Settings`]).
    pub fn set_tolerance(&mut self, tol: f64) -> Result<(), SimError> {
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(SimError::Settings(format!("constraint tolerance must be positive and finite, got {tol}")));
        }
        self.tolerance = tol;
        Ok(())
    }

    /// Projects the accepted state `(t1_s, y)` (when enabled), recording the errors found
    /// before in [`Projection::drift`]; a failed projection is a [`SimError::StepFailed`] at
    /// `t1_s` with step size `step_s`.
    pub fn apply(&mut self, sim: &Simulator, data: &mut SimData, t1_s: f64, step_s: f64, y: &mut [f64]) -> Result<(), SimError> {
        if !self.enabled {
            return Ok(());
        }
        match sim.project_constraints(data, y, self.tolerance) {
            Ok(r) => {
                self.drift.position = self.drift.position.max(r.position_error_before);
                self.drift.velocity = self.drift.velocity.max(r.velocity_error_before);
                Ok(())
            }
            Err(e) => Err(step_failure(sim, t1_s, step_s, y, format!("constraint projection failed: {}", e.message), None)),
        }
    }
}
