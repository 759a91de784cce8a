//! Simbody's step-size control (`IntegratorRep::adjustStepSize`), shared by every
//! error-controlled integrator of this crate ([`crate::RungeKuttaMerson`],
//! [`crate::hybrid::ode`], the adaptive semi-implicit scheme).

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
