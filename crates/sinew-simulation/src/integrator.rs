//! Runge-Kutta-Merson with Simbody's error control (`RungeKuttaMersonIntegrator`, as
//! OpenSim's `Manager` and ForwardTool use it by default).
//!
//! - Stages (Hairer, Nørsett & Wanner I, table 4.1): `f1 = f(t+h/3, y+h/3 f0)`,
//!   `f2 = f(t+h/3, y+h/6 (f0+f1))`, `f3 = f(t+h/2, y+h/8 (f0+3 f2))`,
//!   `y* = y+h/2 (f0-3 f2+4 f3)`, `f4 = f(t+h, y*)`; the 4th-order result
//!   `y1 = y+h/6 (f0+4 f3+f4)` is propagated and `|y1-y*|/5` is the error estimate.
//! - Error norm: the largest of the RMS norms of the q, u and z errors, q weighted by 1
//!   (Simbody's unit weights, mapped through N), u and z relative to their values at the
//!   step start (`min(1, 1/|v|)`), compared with the accuracy.
//! - Step-size control (Simbody's `adjustStepSize`): `h' = 0.9 h (acc/err)^(1/4)`, grown
//!   only by at least 1.2x and at most 5x (not after a step cut short by a report time),
//!   shrunk by at least 0.9x and at most 10x, and not shrunk after a step that met the
//!   accuracy; a step is accepted when the new size is not smaller; first step
//!   `0.1 x` the system timescale (0.1 s), then min/max limits.
//! - Report times are reached exactly (steps are cut short there; Simbody interpolates
//!   instead, which agrees to the accuracy).
//! - A failed step (size below the minimum while the accuracy is not met, or below what the
//!   clock resolves, e.g. after non-finite derivatives) is a [`SimError::StepFailed`] with the
//!   time and state.

use crate::controls::Controls;
use crate::error::SimError;
use crate::step_control::{adjust_step_size, step_end, step_failure, Projection, StepLimits};
use crate::system::{SimData, Simulator};

/// Integrator settings (OpenSim ForwardTool names in brackets).
#[derive(Clone, Copy, Debug)]
pub struct IntegratorOptions {
    /// Relative accuracy [`integrator_error_tolerance`].
    pub accuracy: f64,
    /// Minimum step size, s [`minimum_integrator_step_size`]; `None`: no minimum.
    pub min_step_s: Option<f64>,
    /// Maximum step size, s [`maximum_integrator_step_size`].
    pub max_step_s: Option<f64>,
    /// First step size, s (default: 0.1 x the 0.1 s system timescale, Simbody's choice).
    pub initial_step_s: Option<f64>,
    /// Step limit over a whole run [`maximum_number_of_integrator_steps`].
    pub max_steps: usize,
    /// At the minimum step size and still above the accuracy: fail (default) or accept the
    /// step as Simbody does.
    pub accept_inaccurate_min_steps: bool,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        IntegratorOptions {
            accuracy: 1e-5,
            min_step_s: None,
            max_step_s: None,
            initial_step_s: None,
            max_steps: 10_000_000,
            accept_inaccurate_min_steps: false,
        }
    }
}

/// One accepted step.
#[derive(Clone, Copy, Debug)]
pub struct StepRecord<'a> {
    /// Time after the step, s.
    pub time_s: f64,
    /// State after the step.
    pub y: &'a [f64],
    /// Size of the step, s.
    pub step_s: f64,
}

/// Counters of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps_taken: usize,
    /// Attempted steps (accepted + rejected).
    pub steps_attempted: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
    /// Steps accepted at the minimum step size without meeting the accuracy (only with
    /// [`IntegratorOptions::accept_inaccurate_min_steps`], as Simbody does).
    pub inaccurate_steps: usize,
}

/// The integrator and its buffers (one per run).
#[derive(Clone, Debug)]
pub struct RungeKuttaMerson {
    /// Settings.
    pub options: IntegratorOptions,
    /// Counters.
    pub stats: IntegratorStats,
    h: f64,
    f0: Vec<f64>,
    fa: Vec<f64>,
    fb: Vec<f64>,
    ysave: Vec<f64>,
    y1: Vec<f64>,
    ytmp: Vec<f64>,
    yerr: Vec<f64>,
    scale: Vec<f64>,
    last_failure: Option<String>,
    /// The constraint projection after each accepted step (tolerance = the accuracy).
    pub projection: Projection,
}

/// Simbody's default system timescale, s.
const TIMESCALE_S: f64 = 0.1;

impl RungeKuttaMerson {
    /// An integrator for a simulator's state size; checks the settings.
    pub fn new(sim: &Simulator, options: IntegratorOptions) -> Result<Self, SimError> {
        if !(options.accuracy > 0.0 && options.accuracy.is_finite()) {
            return Err(SimError::Settings(format!("accuracy must be positive and finite, got {}", options.accuracy)));
        }
        for (name, v) in [("minimum step", options.min_step_s), ("maximum step", options.max_step_s), ("initial step", options.initial_step_s)] {
            if let Some(v) = v {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(SimError::Settings(format!("{name} size must be positive and finite, got {v}")));
                }
            }
        }
        if let (Some(a), Some(b)) = (options.min_step_s, options.max_step_s) {
            if a > b {
                return Err(SimError::Settings(format!("minimum step size {a} s exceeds the maximum {b} s")));
            }
        }
        let mut h = options.initial_step_s.unwrap_or(TIMESCALE_S / 10.0);
        if let Some(m) = options.min_step_s {
            h = h.max(m);
        }
        if let Some(m) = options.max_step_s {
            h = h.min(m);
        }
        let ny = sim.ny();
        Ok(RungeKuttaMerson {
            options,
            stats: IntegratorStats::default(),
            h,
            f0: vec![0.0; ny],
            fa: vec![0.0; ny],
            fb: vec![0.0; ny],
            ysave: vec![0.0; ny],
            y1: vec![0.0; ny],
            ytmp: vec![0.0; ny],
            yerr: vec![0.0; ny],
            scale: vec![0.0; ny],
            last_failure: None,
            projection: Projection::new(sim, options.accuracy),
        })
    }

    /// The integrator without the constraint projection after each accepted step (the
    /// constraints then drift at the accuracy; for comparison).
    pub fn without_projection(mut self) -> Self {
        self.projection.enabled = false;
        self
    }

    /// Step size the next step will try, s.
    pub fn next_step_s(&self) -> f64 {
        self.h
    }

    /// Advances `(t, y)` to exactly `t_target`, calling `on_step` after every accepted step.
    /// The step size carries over between calls (call it once per report time, as OpenSim's
    /// `Manager::integrate`).
    pub fn step_to(
        &mut self,
        sim: &Simulator,
        data: &mut SimData,
        controls: &Controls,
        t: &mut f64,
        y: &mut [f64],
        t_target: f64,
        mut on_step: impl FnMut(StepRecord),
    ) -> Result<(), SimError> {
        let nq = sim.nq();
        let ny = y.len();
        if sim.has_prescribed() {
            sim.prescribe(*t, y);
        }
        while *t < t_target {
            if self.stats.steps_taken >= self.options.max_steps {
                return Err(SimError::StepLimit { time_s: *t, steps: self.stats.steps_taken, t_final_s: t_target });
            }
            let t0 = *t;
            self.stats.evaluations += 1;
            if let Err(e) = sim.derivatives(data, controls, t0, y, &mut self.f0) {
                return Err(self.failure(sim, t0, y, format!("derivatives at the accepted state failed: {}", e.message), None));
            }
            // Frozen error scaling: 1 for q, min(1, 1/|v|) for u and z.
            for i in 0..ny {
                self.scale[i] = if i < nq {
                    1.0
                } else {
                    let v = y[i].abs();
                    if v > 1.0 {
                        1.0 / v
                    } else {
                        1.0
                    }
                };
            }
            loop {
                let (t1, limited) = step_end(t0, self.h, t_target);
                if !(t1 > t0) {
                    let why = match &self.last_failure {
                        Some(m) => format!(" (the last attempts failed: {m})"),
                        None => String::new(),
                    };
                    return Err(self.failure(sim, t0, y, format!("step size underflow: cannot advance time past {t0} s{why}"), None));
                }
                let h = t1 - t0;
                self.stats.steps_attempted += 1;
                let ok = self.attempt(sim, data, controls, t0, y, h);
                let (err, worst) = if ok { self.error_norm(nq, ny, sim.nz()) } else { (f64::INFINITY, None) };
                let accuracy = self.options.accuracy;
                let at_min = self.options.min_step_s.map(|m| h <= m * (1.0 + 1e-12)).unwrap_or(false);
                if at_min && !(err <= accuracy) && !self.options.accept_inaccurate_min_steps {
                    let reason = if err.is_finite() {
                        format!("cannot meet accuracy {accuracy:e} at the minimum step size (error norm {err:e})")
                    } else {
                        "derivatives not finite (or a force failed) at the minimum step size".to_string()
                    };
                    return Err(self.failure(sim, t0, y, reason, worst));
                }
                if std::env::var("SINEW_INTEG_DEBUG").is_ok() && h < 1e-10 {
                    eprintln!("t0 {t0} h {h:e} err {err:e} worst {:?} {}", worst, worst.map(|w| sim.state_name_of(w)).unwrap_or(""));
                }
                let success = self.adjust_step(err, limited);
                if success && at_min && !(err <= accuracy) {
                    self.stats.inaccurate_steps += 1;
                }
                if success {
                    if !err.is_finite() {
                        // Only reachable when accepting inaccurate minimum steps.
                        return Err(self.failure(sim, t0, y, "derivatives not finite at the minimum step size".into(), worst));
                    }
                    self.last_failure = None;
                    y.copy_from_slice(&self.y1);
                    // Simbody projects every accepted state onto the constraint manifold
                    // (constraint tolerance = the accuracy).
                    self.projection.apply(sim, data, t1, self.h, y)?;
                    *t = t1;
                    self.stats.steps_taken += 1;
                    on_step(StepRecord { time_s: t1, y, step_s: h });
                    break;
                }
            }
        }
        Ok(())
    }

    /// One Merson step of size `h` from `(t0, y0)` with `f0` known; false if a stage failed.
    fn attempt(&mut self, sim: &Simulator, data: &mut SimData, controls: &Controls, t0: f64, y0: &[f64], h: f64) -> bool {
        match self.stages(sim, data, controls, t0, y0, h) {
            Ok(true) => true,
            Ok(false) => {
                if self.last_failure.is_none() {
                    self.last_failure = Some("the new state is not finite".into());
                }
                false
            }
            Err(e) => {
                self.last_failure = Some(e.message);
                false
            }
        }
    }

    fn stages(&mut self, sim: &Simulator, data: &mut SimData, controls: &Controls, t0: f64, y0: &[f64], h: f64) -> Result<bool, crate::system::EvalFailure> {
        let ny = y0.len();
        let f0 = &self.f0;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 3.0) * f0[i];
        }
        self.stats.evaluations += 4;
        sim.derivatives(data, controls, t0 + h / 3.0, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 6.0) * (f0[i] + self.fa[i]);
        }
        sim.derivatives(data, controls, t0 + h / 3.0, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 8.0) * (f0[i] + 3.0 * self.fa[i]);
        }
        sim.derivatives(data, controls, t0 + h / 2.0, &self.ytmp, &mut self.fb)?;
        for i in 0..ny {
            self.ysave[i] = y0[i] + (h / 2.0) * (f0[i] - 3.0 * self.fa[i] + 4.0 * self.fb[i]);
        }
        sim.derivatives(data, controls, t0 + h, &self.ysave, &mut self.fa)?;
        for i in 0..ny {
            self.y1[i] = y0[i] + (h / 6.0) * (f0[i] + 4.0 * self.fb[i] + self.fa[i]);
        }
        if sim.has_prescribed() {
            // Both candidates carry the prescribed values (no error on those states).
            sim.prescribe(t0 + h, &mut self.y1);
            sim.prescribe(t0 + h, &mut self.ysave);
        }
        for i in 0..ny {
            self.yerr[i] = 0.2 * (self.y1[i] - self.ysave[i]).abs();
        }
        Ok(self.y1.iter().all(|v| v.is_finite()))
    }

    /// Simbody's error norm: max over the q, u, z groups of the weighted RMS; and the index
    /// of the worst weighted error.
    fn error_norm(&self, nq: usize, ny: usize, nz: usize) -> (f64, Option<usize>) {
        let groups = [(0, nq), (nq, 2 * nq), (2 * nq, 2 * nq + nz)];
        let mut norm = 0.0f64;
        let mut worst = None;
        let mut worst_v = -1.0;
        for (a, b) in groups {
            if b <= a {
                continue;
            }
            let mut s = 0.0;
            for i in a..b.min(ny) {
                let w = self.yerr[i] * self.scale[i];
                s += w * w;
                if w > worst_v {
                    worst_v = w;
                    worst = Some(i);
                }
            }
            let rms = (s / (b - a) as f64).sqrt();
            if !(rms <= norm) {
                norm = rms;
            }
        }
        (norm, worst)
    }

    /// Simbody's `adjustStepSize` ([`crate::step_control::adjust_step_size`]); returns true
    /// if the step is accepted.
    fn adjust_step(&mut self, err: f64, limited: bool) -> bool {
        let lim = StepLimits { accuracy: self.options.accuracy, min_step_s: self.options.min_step_s, max_step_s: self.options.max_step_s, exponent: 0.25 };
        let (new, success) = adjust_step_size(self.h, err, limited, &lim);
        self.h = new;
        success
    }

    fn failure(&self, sim: &Simulator, t: f64, y: &[f64], reason: String, worst: Option<usize>) -> SimError {
        step_failure(sim, t, self.h, y, reason, worst)
    }
}
