//! Semi-implicit fixed-step scheme for studies: the two-stage Rosenbrock W-method ROS2
//! (Verwer, Spee, Blom & Hundsdorfer 1999), implicit in the muscle states only.
//!
//! With `W = I - γ h J` (`γ = 1 + 1/√2`) and `J` the block-diagonal muscle-state Jacobian
//! `d z-dot / d z` (per muscle, from [`Simulator::muscle_state_jacobian`]; zero for `q` and `u`,
//! which stay explicit):
//!
//! - `W k1 = f(t, y)`, `W k2 = f(t + h, y + h k1) - 2 k1`, `y' = y + h (3 k1 + k2) / 2`.
//!
//! ROS2 is of order 2 for any matrix `J` (a W-method), so the approximate Jacobian costs no
//! order; the implicit part damps the stiff fibre-length modes of compliant tendons, which
//! limit explicit schemes (RK4, Runge-Kutta-Merson) to steps near 1e-4 s. Two derivative
//! evaluations per step plus one muscle-law evaluation per muscle state (no path geometry).
//! No error control: measure the error of a step size against a Runge-Kutta-Merson run
//! (`tests/semi_implicit.rs`); a non-finite state is a [`SimError::StepFailed`]. Models with
//! constraints are projected onto them after every accepted step, as Simbody does.

use crate::controls::Controls;
use crate::error::SimError;
use crate::integrator::IntegratorOptions;
use crate::step_control::{adjust_step_size, fixed_step_end, step_end, step_failure, Projection, StepLimits, DEFAULT_CONSTRAINT_TOLERANCE};
use crate::system::{SimData, Simulator};

const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

/// ROS2 with the muscle states implicit, and its buffers (one per run).
#[derive(Clone, Debug)]
pub struct SemiImplicitRos2 {
    /// Step size, s.
    pub step_s: f64,
    /// Steps taken.
    pub steps_taken: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
    f: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    ytmp: Vec<f64>,
    jac: Vec<[f64; 4]>,
    /// `d z-dot / d q` (`nz x nq`).
    jzq: Vec<f64>,
    /// Inverse of each muscle's block of `W` (row-major 2x2).
    winv: Vec<[f64; 4]>,
    /// Error control (adaptive steps) or `None` (fixed steps of `step_s`).
    control: Option<IntegratorOptions>,
    f0: Vec<f64>,
    /// Rejected steps (adaptive only).
    pub steps_rejected: usize,
    /// The constraint projection after each step (tolerance
    /// [`DEFAULT_CONSTRAINT_TOLERANCE`]; the accuracy when adaptive).
    pub projection: Projection,
}

impl SemiImplicitRos2 {
    /// A scheme with step `step_s` (positive, finite) for a simulator's state size.
    pub fn new(sim: &Simulator, step_s: f64) -> Result<Self, SimError> {
        if !(step_s > 0.0 && step_s.is_finite()) {
            return Err(SimError::Settings(format!("semi-implicit step size must be positive and finite, got {step_s}")));
        }
        let ny = sim.ny();
        let nm = sim.muscle_count();
        Ok(SemiImplicitRos2 {
            step_s,
            steps_taken: 0,
            evaluations: 0,
            f: vec![0.0; ny],
            k1: vec![0.0; ny],
            k2: vec![0.0; ny],
            ytmp: vec![0.0; ny],
            jac: vec![[0.0; 4]; nm],
            jzq: vec![0.0; sim.nz() * sim.nq()],
            winv: vec![[0.0; 4]; nm],
            control: None,
            f0: vec![0.0; ny],
            steps_rejected: 0,
            projection: Projection::new(sim, DEFAULT_CONSTRAINT_TOLERANCE),
        })
    }

    /// The same scheme with error control: the embedded first-order solution `y + h k1`
    /// (linearly implicit Euler) estimates the error, normed as Simbody does (RMS of the q,
    /// u and z groups, u and z relative to `max(1, |v|)`), and the step size follows
    /// [`crate::step_control::adjust_step_size`] with exponent 1/2. `options.accuracy`,
    /// `min_step_s`, `max_step_s`, `initial_step_s` (default 1e-3 s) and `max_steps` apply;
    /// a step that cannot meet the accuracy at the minimum size is a failed step.
    pub fn adaptive(sim: &Simulator, options: IntegratorOptions) -> Result<Self, SimError> {
        // Validates the settings as Runge-Kutta-Merson does.
        crate::integrator::RungeKuttaMerson::new(sim, options)?;
        let mut me = Self::new(sim, options.initial_step_s.unwrap_or(1e-3))?;
        if let Some(m) = options.min_step_s {
            me.step_s = me.step_s.max(m);
        }
        if let Some(m) = options.max_step_s {
            me.step_s = me.step_s.min(m);
        }
        me.control = Some(options);
        me.projection.set_tolerance(options.accuracy)?;
        Ok(me)
    }

    /// `k = W^-1 k` in place: identity on q and u; the muscle rows of `W` are
    /// `-γ h J_zq` on q and `I - γ h J_zz` on z (block lower-triangular).
    fn solve(&self, sim: &Simulator, h: f64, k: &mut [f64]) {
        let nq = sim.nq();
        let c = GAMMA * h;
        let (kq, rest) = k.split_at_mut(2 * nq);
        let kz = &mut rest[..];
        for (zi, v) in kz.iter_mut().enumerate() {
            let row = &self.jzq[zi * nq..(zi + 1) * nq];
            let mut s = 0.0;
            for j in 0..nq {
                s += row[j] * kq[j];
            }
            *v += c * s;
        }
        for (m, w) in self.winv.iter().enumerate() {
            let (i0, ns) = sim.muscle_state_block(m);
            match ns {
                1 => k[i0] *= w[0],
                2 => {
                    let (a, b) = (k[i0], k[i0 + 1]);
                    k[i0] = w[0] * a + w[1] * b;
                    k[i0 + 1] = w[2] * a + w[3] * b;
                }
                _ => {}
            }
        }
    }

    /// Inverts each muscle's block of `W = I - γ h J`; false if one is singular.
    fn factor(&mut self, sim: &Simulator, h: f64) -> bool {
        let c = GAMMA * h;
        for m in 0..self.jac.len() {
            let (_, ns) = sim.muscle_state_block(m);
            let j = &self.jac[m];
            match ns {
                1 => {
                    let d = 1.0 - c * j[0];
                    if !(d.abs() > 1e-300) {
                        return false;
                    }
                    self.winv[m] = [1.0 / d, 0.0, 0.0, 0.0];
                }
                2 => {
                    let (a, b, cc, d) = (1.0 - c * j[0], -c * j[1], -c * j[2], 1.0 - c * j[3]);
                    let det = a * d - b * cc;
                    if !(det.abs() > 1e-300) || !det.is_finite() {
                        return false;
                    }
                    self.winv[m] = [d / det, -b / det, -cc / det, a / det];
                }
                _ => {}
            }
        }
        true
    }

    /// `f0 = f(t0, y)` and the muscle-state Jacobian there.
    fn start(&mut self, sim: &Simulator, data: &mut SimData, controls: &Controls, t0: f64, y: &[f64]) -> Result<(), String> {
        self.evaluations += 1;
        sim.derivatives(data, controls, t0, y, &mut self.f0).map_err(|e| e.message)?;
        sim.muscle_state_jacobian(data, y, &self.f0, &mut self.jac, &mut self.jzq);
        Ok(())
    }

    /// One ROS2 step of size `h` from `(t0, y0)` (after [`Self::start`]) into `ytmp`; error estimate `h (k1 + k2) / 2`
    /// into `k1`. Err with the reason if an evaluation failed or the result is not finite.
    fn attempt(&mut self, sim: &Simulator, data: &mut SimData, controls: &Controls, t0: f64, y: &[f64], h: f64) -> Result<(), String> {
        let ny = y.len();
        if !self.factor(sim, h) {
            return Err("a muscle's iteration matrix I - γ h J is singular".into());
        }
        self.k1.copy_from_slice(&self.f0);
        let mut k1 = std::mem::take(&mut self.k1);
        self.solve(sim, h, &mut k1);
        self.k1 = k1;
        for i in 0..ny {
            self.ytmp[i] = y[i] + h * self.k1[i];
        }
        self.evaluations += 1;
        sim.derivatives(data, controls, t0 + h, &self.ytmp, &mut self.f).map_err(|e| e.message)?;
        for i in 0..ny {
            self.k2[i] = self.f[i] - 2.0 * self.k1[i];
        }
        let mut k2 = std::mem::take(&mut self.k2);
        self.solve(sim, h, &mut k2);
        self.k2 = k2;
        for i in 0..ny {
            self.ytmp[i] = y[i] + h * (1.5 * self.k1[i] + 0.5 * self.k2[i]);
            self.k1[i] = 0.5 * h * (self.k1[i] + self.k2[i]);
        }
        if let Some(i) = self.ytmp.iter().position(|v| !v.is_finite()) {
            return Err(format!("'{}' is not finite after the step", sim.state_name_of(i)));
        }
        Ok(())
    }

    /// Simbody's error norm of the estimate in `k1`, scaled by the step-start state `y`.
    fn error_norm(&self, sim: &Simulator, y: &[f64]) -> f64 {
        let nq = sim.nq();
        let ny = y.len();
        let mut norm = 0.0f64;
        for (a, b) in [(0, nq), (nq, 2 * nq), (2 * nq, ny)] {
            if b <= a {
                continue;
            }
            let mut s = 0.0;
            for i in a..b {
                let sc = if i >= nq && y[i].abs() > 1.0 { 1.0 / y[i].abs() } else { 1.0 };
                let w = self.k1[i] * sc;
                s += w * w;
            }
            let rms = (s / (b - a) as f64).sqrt();
            if !(rms <= norm) {
                norm = rms;
            }
        }
        norm
    }

    /// Advances `(t, y)` to exactly `t_target`, calling `on_step(t, y)` after each accepted
    /// step: steps of `step_s` (the last one shortened to land on `t_target`), or with
    /// [`Self::adaptive`] error-controlled steps. A non-finite state, a failed derivative
    /// evaluation or an unmet accuracy at the minimum step is a [`SimError::StepFailed`] with
    /// the time and the last state.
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
        if sim.has_prescribed() {
            sim.prescribe(*t, y);
        }
        while *t < t_target {
            let t0 = *t;
            let fail = |me: &Self, reason: String, y: &[f64]| step_failure(sim, t0, me.step_s, y, reason, None);
            if let Err(m) = self.start(sim, data, controls, t0, y) {
                return Err(fail(self, format!("derivatives at the accepted state failed: {m}"), y));
            }
            let Some(opts) = self.control else {
                let (h, t1) = fixed_step_end(t0, self.step_s, t_target);
                if let Err(m) = self.attempt(sim, data, controls, t0, y, h) {
                    return Err(fail(self, format!("semi-implicit step of {h} s: {m}"), y));
                }
                y.copy_from_slice(&self.ytmp);
                *t = t1;
                if sim.has_prescribed() {
                    sim.prescribe(*t, y);
                }
                self.projection.apply(sim, data, t1, self.step_s, y)?;
                self.steps_taken += 1;
                on_step(*t, y);
                continue;
            };
            if self.steps_taken >= opts.max_steps {
                return Err(SimError::StepLimit { time_s: t0, steps: self.steps_taken, t_final_s: t_target });
            }
            let lim = StepLimits { accuracy: opts.accuracy, min_step_s: opts.min_step_s, max_step_s: opts.max_step_s, exponent: 0.5 };
            loop {
                let (t1, limited) = step_end(t0, self.step_s, t_target);
                if !(t1 > t0) {
                    return Err(fail(self, format!("step size underflow: cannot advance time past {t0} s"), y));
                }
                let h = t1 - t0;
                let r = self.attempt(sim, data, controls, t0, y, h);
                let err = if r.is_ok() { self.error_norm(sim, y) } else { f64::INFINITY };
                let at_min = opts.min_step_s.map(|m| h <= m * (1.0 + 1e-12)).unwrap_or(false);
                if at_min && !(err <= opts.accuracy) {
                    let why = r.err().unwrap_or_else(|| format!("cannot meet accuracy {:e} at the minimum step size (error norm {err:e})", opts.accuracy));
                    return Err(fail(self, why, y));
                }
                let (new, ok) = adjust_step_size(self.step_s, err, limited, &lim);
                self.step_s = new;
                if ok && err.is_finite() {
                    y.copy_from_slice(&self.ytmp);
                    *t = t1;
                    if sim.has_prescribed() {
                        sim.prescribe(*t, y);
                    }
                    self.projection.apply(sim, data, t1, self.step_s, y)?;
                    self.steps_taken += 1;
                    on_step(*t, y);
                    break;
                }
                self.steps_rejected += 1;
            }
        }
        Ok(())
    }
}
