//! (mu/mu_w, lambda)-CMA-ES with box constraints.
//!
//! Standard CMA-ES following N. Hansen, *The CMA Evolution Strategy: A Tutorial* (2016):
//! default `lambda = 4 + floor(3 ln n)`, `mu = floor(lambda / 2)`, positive log-weights
//! `w_i ∝ ln((lambda + 1) / 2) - ln i`, `c_sigma = (mu_eff + 2) / (n + mu_eff + 5)`,
//! `d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma`,
//! `c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)`, `c_1 = 2 / ((n + 1.3)^2 + mu_eff)`,
//! `c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))`, the `h_sigma`
//! stall of the rank-one path, cumulative step-size adaptation, and an eigendecomposition of `C`
//! (nalgebra `SymmetricEigen`) every generation.
//!
//! **Coordinates.** The search runs in normalized coordinates `u ∈ [0, 1]^n` over the *free*
//! variables (`u = (x - lower) / (upper - lower)`); fixed variables (`lower == upper`) are held at
//! their value. `sigma0` is therefore a fraction of the box width, and the mean starts at `x0`
//! (clipped into the box) or at the box centre.
//!
//! **Box handling (repair + penalty).** A sample `u` may leave the unit box. The point that is
//! asked/evaluated is its projection `clip(u)` (so every candidate lies in the box), and the
//! value used for *ranking* is `f(clip(u)) + w ||u - clip(u)||^2`, where the weight
//! `w = 2 Δf / (sigma^2 mean(diag C))` scales the penalty to the current generation's spread of
//! finite objective values `Δf` (inter-quartile range, else range, else 1): a sample one
//! step-length outside the box is penalized by about `2 Δf`. The CMA update uses the unclipped
//! `u`, so the distribution stays unbiased and is pulled back towards the box. [`Strategy::best`]
//! reports the raw objective of the evaluated (clipped) point.
//!
//! **Failures and feasibility.** Non-finite results rank last. With a feasibility predicate
//! ([`Cmaes::with_feasibility`]) an infeasible sample is redrawn up to [`Cmaes::MAX_TRIES`] times;
//! if all draws fail, the sample is not asked and ranks last.
//!
//! **Stopping.** `ask` returns an empty batch once `max_evaluations` candidates have been asked
//! (the last generation may be partial: the samples beyond the budget are not asked and rank
//! last), when the step size collapses (`sigma * sqrt(max eig C) < 1e-12` in normalized
//! coordinates), on a numerical failure of the covariance, or after
//! [`Cmaes::MAX_EMPTY_GENERATIONS`] consecutive generations without a feasible sample.

use super::rng::Rng;
use super::{result_map, score, BestSoFar, Candidate, Feasibility, Strategy, Variable};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Settings of CMA-ES ([`cmaes`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CmaesSettings {
    /// Offspring per generation `lambda`; `None` = `4 + floor(3 ln n)` (at least 2 is used).
    pub population: Option<usize>,
    /// Initial step size as a fraction of the box width (normalized coordinates); a non-positive
    /// or non-finite value is replaced by 0.3.
    pub sigma0: f64,
    /// Maximum number of candidates asked.
    pub max_evaluations: usize,
    /// Seed of the random stream (see [`super::restart_seed`] for shards).
    pub seed: u64,
}

impl Default for CmaesSettings {
    /// `population None, sigma0 0.3, max_evaluations 1000, seed 0`.
    fn default() -> Self {
        CmaesSettings { population: None, sigma0: 0.3, max_evaluations: 1000, seed: 0 }
    }
}

impl CmaesSettings {
    /// Same settings with the seed of shard `shard` (`seed + shard`, an independent restart).
    pub fn reseeded(&self, shard: usize) -> Self {
        CmaesSettings { seed: super::restart_seed(self.seed, shard), ..self.clone() }
    }
}

/// Why CMA-ES stopped asking.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CmaesStop {
    /// `max_evaluations` candidates were asked.
    Budget,
    /// The step size collapsed below 1e-12 (normalized coordinates): converged.
    SigmaCollapsed,
    /// The covariance matrix or step size became non-finite or not positive definite.
    NumericalFailure,
    /// [`Cmaes::MAX_EMPTY_GENERATIONS`] consecutive generations had no feasible sample.
    NoFeasibleSamples,
    /// There is no free variable; the single point was evaluated once.
    NoFreeVariables,
}

/// Creates a CMA-ES over `vars`, starting at `x0` (original units, clipped into the box) or at the
/// box centre.
///
/// # Panics
/// If `x0` is given with a length different from `vars.len()`.
pub fn cmaes(vars: &[Variable], x0: Option<Vec<f64>>, settings: CmaesSettings) -> Cmaes {
    let (lower, upper): (Vec<f64>, Vec<f64>) = vars.iter().map(Variable::bounds).unzip();
    if let Some(x0) = &x0 {
        assert_eq!(x0.len(), vars.len(), "cmaes: x0 has {} values for {} variables", x0.len(), vars.len());
    }
    let free: Vec<usize> = (0..vars.len()).filter(|&i| upper[i] > lower[i]).collect();
    let n = free.len();
    let nf = n.max(1) as f64;
    let lambda = settings.population.unwrap_or_else(|| 4 + (3.0 * nf.ln()).floor() as usize).max(2);
    let mu = lambda / 2;
    let raw: Vec<f64> = (1..=mu).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln()).collect();
    let sum: f64 = raw.iter().sum();
    let weights = DVector::from_iterator(mu, raw.iter().map(|w| w / sum));
    let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
    let cs = (mueff + 2.0) / (nf + mueff + 5.0);
    let ds = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
    let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
    let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
    let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
    let chin = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
    let mean = DVector::from_iterator(
        n,
        free.iter().map(|&i| match &x0 {
            Some(x0) if x0[i].is_finite() => ((x0[i] - lower[i]) / (upper[i] - lower[i])).clamp(0.0, 1.0),
            _ => 0.5,
        }),
    );
    let sigma = if settings.sigma0.is_finite() && settings.sigma0 > 0.0 { settings.sigma0 } else { 0.3 };
    let template: Vec<f64> = (0..vars.len())
        .map(|i| match &x0 {
            Some(x0) if x0[i].is_finite() => x0[i].clamp(lower[i], upper[i]),
            _ => lower[i],
        })
        .collect();
    Cmaes {
        lower,
        upper,
        free,
        template,
        n,
        lambda,
        mu,
        weights,
        mueff,
        cs,
        ds,
        cc,
        c1,
        cmu,
        chin,
        mean,
        sigma,
        pc: DVector::zeros(n),
        ps: DVector::zeros(n),
        c: DMatrix::identity(n, n),
        b: DMatrix::identity(n, n),
        d: DVector::from_element(n, 1.0),
        inv_sqrt_c: DMatrix::identity(n, n),
        generation: 0,
        evaluations: 0,
        max_evaluations: settings.max_evaluations,
        rng: Rng::new(settings.seed),
        feasible: None,
        pending: Vec::new(),
        candidates: Vec::new(),
        next_id: 0,
        best: BestSoFar::default(),
        stop: None,
        settings,
    }
}

#[derive(Clone, Debug)]
struct Sample {
    /// Step `(u - mean) / sigma` in normalized coordinates (unclipped).
    y: DVector<f64>,
    /// Squared distance of `u` from the unit box.
    dist2: f64,
    /// Asked candidate index in `candidates`, or `None` when not asked.
    asked: Option<usize>,
}

/// CMA-ES strategy created by [`cmaes`].
pub struct Cmaes {
    lower: Vec<f64>,
    upper: Vec<f64>,
    free: Vec<usize>,
    template: Vec<f64>,
    n: usize,
    lambda: usize,
    mu: usize,
    weights: DVector<f64>,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chin: f64,
    mean: DVector<f64>,
    sigma: f64,
    pc: DVector<f64>,
    ps: DVector<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    inv_sqrt_c: DMatrix<f64>,
    generation: usize,
    evaluations: usize,
    max_evaluations: usize,
    rng: Rng,
    feasible: Option<Feasibility>,
    pending: Vec<Sample>,
    candidates: Vec<Candidate>,
    next_id: usize,
    best: BestSoFar,
    stop: Option<CmaesStop>,
    settings: CmaesSettings,
}

impl std::fmt::Debug for Cmaes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cmaes")
            .field("settings", &self.settings)
            .field("n", &self.n)
            .field("lambda", &self.lambda)
            .field("mu", &self.mu)
            .field("generation", &self.generation)
            .field("evaluations", &self.evaluations)
            .field("sigma", &self.sigma)
            .field("stop", &self.stop)
            .field("has_feasibility", &self.feasible.is_some())
            .field("best", &self.best)
            .finish_non_exhaustive()
    }
}

impl Cmaes {
    /// Draws per sample before an infeasible sample is given up (with a feasibility predicate).
    pub const MAX_TRIES: usize = 100;
    /// Consecutive generations without any feasible sample after which the search stops.
    pub const MAX_EMPTY_GENERATIONS: usize = 100;
    /// Step-size collapse threshold (normalized coordinates).
    pub const SIGMA_MIN: f64 = 1e-12;

    /// Installs a feasibility predicate on the (clipped) design vector: infeasible samples are
    /// redrawn and never asked (see the module documentation).
    pub fn with_feasibility(mut self, feasible: Feasibility) -> Self {
        self.feasible = Some(feasible);
        self
    }

    /// Settings the strategy was created with.
    pub fn settings(&self) -> &CmaesSettings {
        &self.settings
    }

    /// Offspring per generation.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    /// Number of free (non-fixed) variables the search runs over.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// Completed generations.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Candidates asked so far (counted against `max_evaluations`).
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Current step size in normalized coordinates (fraction of the box width).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Current distribution mean in original units, clipped into the box.
    pub fn mean(&self) -> Vec<f64> {
        self.to_x(&self.mean)
    }

    /// Why the search stopped, or `None` while it is running.
    pub fn stop_reason(&self) -> Option<CmaesStop> {
        self.stop
    }

    fn to_x(&self, u: &DVector<f64>) -> Vec<f64> {
        let mut x = self.template.clone();
        for (k, &i) in self.free.iter().enumerate() {
            let v = u[k];
            x[i] = if v.is_nan() || v <= 0.0 {
                self.lower[i]
            } else if v >= 1.0 {
                self.upper[i]
            } else {
                (self.lower[i] + (self.upper[i] - self.lower[i]) * v).min(self.upper[i])
            };
        }
        x
    }

    fn is_feasible(&self, x: &[f64]) -> bool {
        self.feasible.as_ref().is_none_or(|p| p(x))
    }

    /// Draws one sample; returns `(y, dist2, x, feasible)`.
    fn draw(&mut self) -> (DVector<f64>, f64, Vec<f64>, bool) {
        let tries = if self.feasible.is_some() { Self::MAX_TRIES } else { 1 };
        let mut last = None;
        for _ in 0..tries {
            let z = DVector::from_iterator(self.n, (0..self.n).map(|_| self.rng.normal()));
            let y = &self.b * z.component_mul(&self.d);
            let u = &self.mean + &y * self.sigma;
            let dist2: f64 = u.iter().map(|&v| (v - v.clamp(0.0, 1.0)).powi(2)).sum();
            let x = self.to_x(&u);
            if self.is_feasible(&x) {
                return (y, dist2, x, true);
            }
            last = Some((y, dist2, x));
        }
        let (y, dist2, x) = last.expect("at least one draw");
        (y, dist2, x, false)
    }

    /// Samples one generation; returns `true` when at least one candidate is asked.
    fn sample_generation(&mut self) -> bool {
        let remaining = self.max_evaluations - self.evaluations;
        self.pending.clear();
        self.candidates.clear();
        for _ in 0..self.lambda {
            let (y, dist2, x, ok) = self.draw();
            let asked = if ok && self.candidates.len() < remaining {
                self.candidates.push(Candidate { id: self.next_id, x, generation: self.generation });
                self.next_id += 1;
                Some(self.candidates.len() - 1)
            } else {
                None
            };
            self.pending.push(Sample { y, dist2, asked });
        }
        self.evaluations += self.candidates.len();
        !self.candidates.is_empty()
    }

    /// Ranks the pending generation by penalized value and updates the distribution.
    fn update(&mut self, raw: &[f64]) {
        let n = self.n as f64;
        // Penalty weight from the spread of the finite objective values.
        let mut finite: Vec<f64> = raw.iter().copied().filter(|f| f.is_finite()).collect();
        finite.sort_by(f64::total_cmp);
        let spread = if finite.is_empty() {
            1.0
        } else {
            let m = finite.len() - 1;
            let iqr = finite[3 * m / 4] - finite[m / 4];
            let range = finite[m] - finite[0];
            if iqr > 0.0 {
                iqr
            } else if range > 0.0 {
                range
            } else {
                1.0
            }
        };
        let mean_diag = self.c.diagonal().mean();
        let mut w = 2.0 * spread / (self.sigma * self.sigma * mean_diag);
        if !(w.is_finite() && w > 0.0) {
            w = 1.0;
        }
        let ranked: Vec<f64> = raw.iter().zip(&self.pending).map(|(&f, s)| if f.is_finite() { f + w * s.dist2 } else { f64::INFINITY }).collect();
        let mut order: Vec<usize> = (0..self.lambda).collect();
        order.sort_by(|&a, &b| ranked[a].total_cmp(&ranked[b]).then(a.cmp(&b)));

        let mut y_w = DVector::zeros(self.n);
        for (k, &i) in order[..self.mu].iter().enumerate() {
            y_w.axpy(self.weights[k], &self.pending[i].y, 1.0);
        }
        self.mean.axpy(self.sigma, &y_w, 1.0);

        let cs = self.cs;
        self.ps = &self.ps * (1.0 - cs) + (&self.inv_sqrt_c * &y_w) * (cs * (2.0 - cs) * self.mueff).sqrt();
        let ps_norm = self.ps.norm();
        let gen = (self.generation + 1) as f64;
        let hsig_lhs = ps_norm / (1.0 - (1.0 - cs).powf(2.0 * gen)).sqrt() / self.chin;
        let hsig = if hsig_lhs < 1.4 + 2.0 / (n + 1.0) { 1.0 } else { 0.0 };
        let cc = self.cc;
        self.pc = &self.pc * (1.0 - cc) + &y_w * (hsig * (cc * (2.0 - cc) * self.mueff).sqrt());
        let delta_h = (1.0 - hsig) * cc * (2.0 - cc);

        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (k, &i) in order[..self.mu].iter().enumerate() {
            let y = &self.pending[i].y;
            rank_mu.ger(self.weights[k], y, y, 1.0);
        }
        let (c1, cmu) = (self.c1, self.cmu);
        let mut c = &self.c * (1.0 - c1 - cmu + c1 * delta_h);
        c.ger(c1, &self.pc, &self.pc, 1.0);
        c += rank_mu * cmu;
        self.c = (&c + c.transpose()) * 0.5;

        let exponent = ((cs / self.ds) * (ps_norm / self.chin - 1.0)).min(1.0);
        self.sigma *= exponent.exp();
        self.generation += 1;

        if !self.decompose() || !self.sigma.is_finite() {
            self.stop = Some(CmaesStop::NumericalFailure);
        } else if self.sigma < Self::SIGMA_MIN || self.sigma * self.d.max() < Self::SIGMA_MIN {
            self.stop = Some(CmaesStop::SigmaCollapsed);
        }
    }

    /// Eigendecomposition of `C` (condition number capped at 1e14); `false` on failure.
    fn decompose(&mut self) -> bool {
        if self.c.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let eig = SymmetricEigen::new(self.c.clone());
        let mut ev = eig.eigenvalues;
        if ev.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let max = ev.max();
        if max <= 0.0 {
            return false;
        }
        let min = ev.min();
        let floor = max * 1e-14;
        if min < floor {
            let add = floor - min;
            ev.add_scalar_mut(add);
            for i in 0..self.n {
                self.c[(i, i)] += add;
            }
        }
        self.d = ev.map(f64::sqrt);
        self.b = eig.eigenvectors;
        let inv_d = DMatrix::from_diagonal(&self.d.map(|v| 1.0 / v));
        self.inv_sqrt_c = &self.b * inv_d * self.b.transpose();
        true
    }
}

impl Strategy for Cmaes {
    fn ask(&mut self) -> Vec<Candidate> {
        if !self.pending.is_empty() {
            return self.candidates.clone();
        }
        if self.stop.is_some() {
            return Vec::new();
        }
        if self.n == 0 {
            // Nothing to optimize: evaluate the single point once.
            if self.max_evaluations == 0 || self.evaluations > 0 {
                self.stop = Some(if self.max_evaluations == 0 { CmaesStop::Budget } else { CmaesStop::NoFreeVariables });
                return Vec::new();
            }
            let x = self.template.clone();
            if !self.is_feasible(&x) {
                self.stop = Some(CmaesStop::NoFeasibleSamples);
                return Vec::new();
            }
            self.candidates = vec![Candidate { id: self.next_id, x, generation: 0 }];
            self.next_id += 1;
            self.evaluations = 1;
            self.pending = vec![Sample { y: DVector::zeros(0), dist2: 0.0, asked: Some(0) }];
            return self.candidates.clone();
        }
        let mut empty = 0;
        loop {
            if self.evaluations >= self.max_evaluations {
                self.stop = Some(CmaesStop::Budget);
                return Vec::new();
            }
            if self.sample_generation() {
                return self.candidates.clone();
            }
            // No feasible sample at all: rank-neutral update, then try again.
            empty += 1;
            let raw = vec![f64::INFINITY; self.lambda];
            self.update(&raw);
            self.pending.clear();
            if empty >= Self::MAX_EMPTY_GENERATIONS && self.stop.is_none() {
                self.stop = Some(CmaesStop::NoFeasibleSamples);
            }
            if self.stop.is_some() {
                return Vec::new();
            }
        }
    }

    fn tell(&mut self, results: &[(usize, f64)]) {
        if self.pending.is_empty() {
            return;
        }
        let map = result_map(results);
        let raw: Vec<f64> = self
            .pending
            .iter()
            .map(|s| match s.asked {
                Some(k) => score(map.get(&self.candidates[k].id).copied().unwrap_or(f64::NAN)),
                None => f64::INFINITY,
            })
            .collect();
        for (s, &f) in self.pending.iter().zip(&raw) {
            if let Some(k) = s.asked {
                let c = &self.candidates[k];
                self.best.offer(c.id, &c.x, f);
            }
        }
        if self.n > 0 {
            self.update(&raw);
        }
        self.pending.clear();
        self.candidates.clear();
    }

    fn best(&self) -> Option<(usize, Vec<f64>, f64)> {
        self.best.get()
    }

    fn name(&self) -> &'static str {
        "cmaes"
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::run;
    use super::*;

    fn cube(n: usize, lo: f64, hi: f64) -> Vec<Variable> {
        (0..n).map(|i| Variable::new(format!("x{i}"), lo, hi)).collect()
    }

    fn ellipsoid(x: &[f64]) -> f64 {
        let c = [1.0, -2.0, 0.5, 3.0, -1.5];
        let n = x.len();
        x.iter().enumerate().map(|(i, &v)| 10f64.powf(4.0 * i as f64 / (n - 1) as f64) * (v - c[i]).powi(2)).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2)
    }

    fn settings(max_evaluations: usize, seed: u64) -> CmaesSettings {
        CmaesSettings { max_evaluations, seed, ..CmaesSettings::default() }
    }

    #[test]
    fn shifted_ellipsoid_5d() {
        for seed in 0..5 {
            let mut es = cmaes(&cube(5, -5.0, 5.0), None, settings(3000, seed));
            let (asked, best) = run(&mut es, ellipsoid);
            let (_, x, f) = best.unwrap();
            assert!(f < 1e-8, "seed {seed}: f = {f} after {} evaluations, x = {x:?}", asked.len());
            assert!(asked.len() <= 3000);
        }
    }

    #[test]
    fn rosenbrock_2d() {
        for seed in 0..5 {
            let mut es = cmaes(&cube(2, -2.0, 2.0), Some(vec![-1.0, 1.5]), settings(2000, seed));
            let (asked, best) = run(&mut es, rosenbrock);
            let (_, x, f) = best.unwrap();
            assert!(f < 1e-6, "seed {seed}: f = {f} after {} evaluations, x = {x:?}", asked.len());
        }
    }

    #[test]
    fn optimum_outside_the_box_lands_on_the_boundary() {
        let mut es = cmaes(&cube(2, -5.0, 5.0), None, settings(2000, 1));
        let (asked, best) = run(&mut es, |x| (x[0] - 7.0).powi(2) + (x[1] + 1.0).powi(2));
        assert!(asked.iter().all(|c| c.x.iter().all(|v| (-5.0..=5.0).contains(v))));
        let (_, x, f) = best.unwrap();
        assert_eq!(x[0], 5.0);
        assert!((x[1] + 1.0).abs() < 1e-5 && (f - 4.0).abs() < 1e-9, "x = {x:?}, f = {f}");
    }

    #[test]
    fn deterministic_for_a_seed() {
        let vars = cube(3, -1.0, 1.0);
        let f = |x: &[f64]| x.iter().map(|v| (v - 0.2).powi(2)).sum::<f64>();
        let (a, ba) = run(&mut cmaes(&vars, None, settings(300, 4)), f);
        let (b, bb) = run(&mut cmaes(&vars, None, settings(300, 4)), f);
        assert_eq!(a.len(), 300);
        assert_eq!(a, b);
        assert_eq!(ba, bb);
        let (c, _) = run(&mut cmaes(&vars, None, settings(300, 5)), f);
        assert_ne!(a, c);
        assert_eq!(settings(300, 4).reseeded(2).seed, 6);
    }

    #[test]
    fn budget_and_stop_reasons() {
        let mut es = cmaes(&cube(2, 0.0, 1.0), None, settings(10, 0));
        assert_eq!(es.lambda(), 6);
        let (asked, _) = run(&mut es, |x| x[0] + x[1]);
        assert_eq!(asked.len(), 10); // one full generation of 6 and a partial one of 4
        assert_eq!(es.stop_reason(), Some(CmaesStop::Budget));
        // Converges and stops on sigma collapse well before a huge budget.
        let mut es = cmaes(&cube(2, -1.0, 1.0), None, settings(1_000_000, 0));
        let (asked, best) = run(&mut es, |x| x[0].abs() + x[1].abs());
        assert_eq!(es.stop_reason(), Some(CmaesStop::SigmaCollapsed));
        assert!(asked.len() < 100_000 && best.unwrap().2 < 1e-9);
        // Fixed variables are kept; no free variable evaluates the point once.
        let vars = vec![Variable::new("a", 1.0, 1.0), Variable::new("b", 2.0, 2.0)];
        let mut es = cmaes(&vars, None, settings(100, 0));
        let (asked, best) = run(&mut es, |x| x[0] + x[1]);
        assert_eq!(asked.len(), 1);
        assert_eq!(best.unwrap().1, vec![1.0, 2.0]);
        assert_eq!(es.stop_reason(), Some(CmaesStop::NoFreeVariables));
        let vars = vec![Variable::new("a", 1.0, 1.0), Variable::new("b", -1.0, 1.0)];
        let (asked, best) = run(&mut cmaes(&vars, None, settings(500, 0)), |x| (x[1] - 0.25).powi(2));
        assert!(asked.iter().all(|c| c.x[0] == 1.0));
        assert!((best.unwrap().1[1] - 0.25).abs() < 1e-6);
    }

    #[test]
    fn nan_results_are_worst_without_panic() {
        let vars = cube(2, -2.0, 2.0);
        let f = |x: &[f64]| {
            if x[0] > 0.5 {
                f64::NAN
            } else {
                (x[0] - 1.0).powi(2) + x[1] * x[1]
            }
        };
        let (_, best) = run(&mut cmaes(&vars, None, settings(1500, 3)), f);
        let (_, x, v) = best.unwrap();
        assert!(x[0] <= 0.5 && (v - 0.25).abs() < 1e-4, "x = {x:?}, f = {v}");
        let mut es = cmaes(&vars, None, settings(200, 3));
        let (asked, best) = run(&mut es, |_| f64::NAN);
        assert!(best.is_none());
        assert!(!asked.is_empty());
        // Missing results count as failures; ask before tell repeats the batch.
        let mut es = cmaes(&vars, None, settings(50, 3));
        let a = es.ask();
        assert_eq!(a, es.ask());
        es.tell(&[(a[1].id, 1.0)]);
        assert_eq!(es.best().unwrap().0, a[1].id);
        assert!(es.ask().iter().all(|c| c.id >= a.len() && c.generation == 1));
    }

    #[test]
    fn feasibility_respected() {
        let vars = cube(2, -2.0, 2.0);
        let feasible = |x: &[f64]| x[0] + x[1] >= 1.0;
        let mut es = cmaes(&vars, Some(vec![1.5, 1.5]), settings(2000, 7)).with_feasibility(Box::new(feasible));
        let (asked, best) = run(&mut es, |x| x[0] * x[0] + x[1] * x[1]);
        assert!(!asked.is_empty());
        assert!(asked.iter().all(|c| feasible(&c.x)));
        let (_, x, f) = best.unwrap();
        assert!((f - 0.5).abs() < 1e-3, "x = {x:?}, f = {f}");
        let mut es = cmaes(&vars, None, settings(100, 0)).with_feasibility(Box::new(|_| false));
        assert!(es.ask().is_empty());
        assert_eq!(es.stop_reason(), Some(CmaesStop::NoFeasibleSamples));
    }
}
