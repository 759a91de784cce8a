//! Integrators over any first-order system `y' = f(t, y)` (the hybrid ID/FD loop's state):
//! Runge-Kutta-Merson with the same error control as [`crate::integrator`] (Simbody's: RMS
//! norms of the q, u and z groups, u and z relative to `max(1, |v|)`, `adjustStepSize`), and
//! fixed-step classical Runge-Kutta 4 for runs whose cost must be known in advance.

/// A first-order system with Simbody's state grouping `[q (nq), u (nq), z (nz)]`.
pub trait OdeSystem {
    /// Number of q (= u) entries.
    fn nq(&self) -> usize;
    /// Number of auxiliary states.
    fn nz(&self) -> usize;
    /// `ydot = f(t, y)`; an error message if the evaluation failed.
    fn eval(&mut self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), String>;
}

/// Which integrator advances the hybrid state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdeMethod {
    /// Runge-Kutta-Merson at this relative accuracy (Simbody's error control).
    Merson {
        /// Relative accuracy.
        accuracy: f64,
        /// Largest step, s.
        max_step_s: Option<f64>,
    },
    /// Classical RK4 with this step, s (the last step to a report time is shortened).
    FixedRk4 {
        /// Step, s.
        step_s: f64,
    },
}

/// Integrator buffers (sized once for `ny`).
#[derive(Clone, Debug)]
pub struct Ode {
    method: OdeMethod,
    h: f64,
    f0: Vec<f64>,
    fa: Vec<f64>,
    fb: Vec<f64>,
    ysave: Vec<f64>,
    y1: Vec<f64>,
    ytmp: Vec<f64>,
    yerr: Vec<f64>,
    scale: Vec<f64>,
    /// Accepted steps.
    pub steps: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
}

impl Ode {
    /// Buffers for a state of `ny` entries.
    pub fn new(method: OdeMethod, ny: usize) -> Result<Self, String> {
        let h = match method {
            OdeMethod::Merson { accuracy, max_step_s } => {
                if !(accuracy > 0.0 && accuracy.is_finite()) {
                    return Err(format!("accuracy must be positive and finite, got {accuracy}"));
                }
                let h: f64 = 0.01;
                match max_step_s {
                    Some(m) if !(m > 0.0 && m.is_finite()) => return Err(format!("maximum step must be positive and finite, got {m}")),
                    Some(m) => h.min(m),
                    None => h,
                }
            }
            OdeMethod::FixedRk4 { step_s } => {
                if !(step_s > 0.0 && step_s.is_finite()) {
                    return Err(format!("fixed step must be positive and finite, got {step_s}"));
                }
                step_s
            }
        };
        let z = || vec![0.0; ny];
        Ok(Ode { method, h, f0: z(), fa: z(), fb: z(), ysave: z(), y1: z(), ytmp: z(), yerr: z(), scale: z(), steps: 0, evaluations: 0 })
    }

    /// Advances `(t, y)` to exactly `t_target`.
    pub fn step_to(&mut self, sys: &mut impl OdeSystem, t: &mut f64, y: &mut [f64], t_target: f64) -> Result<(), String> {
        let nq = sys.nq();
        let ny = y.len();
        while *t < t_target {
            let t0 = *t;
            self.evaluations += 1;
            sys.eval(t0, y, &mut self.f0).map_err(|e| format!("t = {t0} s: {e}"))?;
            match self.method {
                OdeMethod::FixedRk4 { .. } => {
                    let t1 = if t_target < t0 + 1.001 * self.h { t_target } else { t0 + self.h };
                    self.rk4(sys, t0, y, t1 - t0).map_err(|e| format!("t = {t0} s: {e}"))?;
                    y.copy_from_slice(&self.y1);
                    *t = t1;
                    self.steps += 1;
                }
                OdeMethod::Merson { accuracy, max_step_s } => {
                    for i in 0..ny {
                        let v = y[i].abs();
                        self.scale[i] = if i >= nq && v > 1.0 { 1.0 / v } else { 1.0 };
                    }
                    loop {
                        let (t1, limited) = crate::step_control::step_end(t0, self.h, t_target);
                        if !(t1 > t0) {
                            return Err(format!("step size underflow at t = {t0} s"));
                        }
                        let h = t1 - t0;
                        let ok = matches!(self.merson(sys, t0, y, h), Ok(true));
                        let err = if ok { self.error_norm(nq, ny, sys.nz()) } else { f64::INFINITY };
                        if self.adjust(err, limited, accuracy, max_step_s) {
                            y.copy_from_slice(&self.y1);
                            *t = t1;
                            self.steps += 1;
                            break;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn rk4(&mut self, sys: &mut impl OdeSystem, t0: f64, y0: &[f64], h: f64) -> Result<(), String> {
        let ny = y0.len();
        self.evaluations += 3;
        // y1 accumulates the weighted sum.
        for i in 0..ny {
            self.y1[i] = self.f0[i];
            self.ytmp[i] = y0[i] + 0.5 * h * self.f0[i];
        }
        sys.eval(t0 + 0.5 * h, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.y1[i] += 2.0 * self.fa[i];
            self.ytmp[i] = y0[i] + 0.5 * h * self.fa[i];
        }
        sys.eval(t0 + 0.5 * h, &self.ytmp, &mut self.fb)?;
        for i in 0..ny {
            self.y1[i] += 2.0 * self.fb[i];
            self.ytmp[i] = y0[i] + h * self.fb[i];
        }
        sys.eval(t0 + h, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.y1[i] = y0[i] + h / 6.0 * (self.y1[i] + self.fa[i]);
        }
        if self.y1.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err("state not finite".into())
        }
    }

    /// Merson stages, as [`crate::integrator::RungeKuttaMerson`] orders them.
    fn merson(&mut self, sys: &mut impl OdeSystem, t0: f64, y0: &[f64], h: f64) -> Result<bool, String> {
        let ny = y0.len();
        let f0 = &self.f0;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 3.0) * f0[i];
        }
        self.evaluations += 4;
        sys.eval(t0 + h / 3.0, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 6.0) * (f0[i] + self.fa[i]);
        }
        sys.eval(t0 + h / 3.0, &self.ytmp, &mut self.fa)?;
        for i in 0..ny {
            self.ytmp[i] = y0[i] + (h / 8.0) * (f0[i] + 3.0 * self.fa[i]);
        }
        sys.eval(t0 + h / 2.0, &self.ytmp, &mut self.fb)?;
        for i in 0..ny {
            self.ysave[i] = y0[i] + (h / 2.0) * (f0[i] - 3.0 * self.fa[i] + 4.0 * self.fb[i]);
        }
        sys.eval(t0 + h, &self.ysave, &mut self.fa)?;
        for i in 0..ny {
            self.y1[i] = y0[i] + (h / 6.0) * (f0[i] + 4.0 * self.fb[i] + self.fa[i]);
            self.yerr[i] = 0.2 * (self.y1[i] - self.ysave[i]).abs();
        }
        Ok(self.y1.iter().all(|v| v.is_finite()))
    }

    fn error_norm(&self, nq: usize, ny: usize, nz: usize) -> f64 {
        let mut norm = 0.0f64;
        for (a, b) in [(0, nq), (nq, 2 * nq), (2 * nq, 2 * nq + nz)] {
            if b <= a {
                continue;
            }
            let mut s = 0.0;
            for i in a..b.min(ny) {
                let w = self.yerr[i] * self.scale[i];
                s += w * w;
            }
            let rms = (s / (b - a) as f64).sqrt();
            if !(rms <= norm) {
                norm = rms;
            }
        }
        norm
    }

    fn adjust(&mut self, err: f64, limited: bool, acc: f64, max_step_s: Option<f64>) -> bool {
        let lim = crate::step_control::StepLimits { accuracy: acc, min_step_s: None, max_step_s, exponent: 0.25 };
        let (new, ok) = crate::step_control::adjust_step_size(self.h, err, limited, &lim);
        self.h = new;
        ok
    }
}
