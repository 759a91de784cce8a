//! Real-coded genetic algorithm.
//!
//! * Generation 0 is sampled uniformly in the box.
//! * Parents are chosen by tournament selection (size [`GaSettings::tournament`], with
//!   replacement; ties go to the earlier id).
//! * Pairs are recombined with probability [`GaSettings::crossover_rate`] by bounded simulated
//!   binary crossover (SBX, Deb & Agrawal 1995; distribution index `eta_c`, default 15; each
//!   variable recombined with probability 1/2, children swapped per variable with probability 1/2).
//! * Each variable of each child is mutated with probability [`GaSettings::mutation_rate`] by
//!   bounded polynomial mutation (Deb & Goyal 1996; distribution index `eta_m`, default 20); the
//!   result is clipped to the box.
//! * The best [`GaSettings::elitism`] individuals of a generation survive unchanged into the next
//!   one and are **not** re-evaluated, so generation 0 asks `population` candidates and each later
//!   generation `population - elitism` (total `population + (generations - 1) *
//!   (population - elitism)` evaluations at most).
//! * With a feasibility predicate ([`Ga::with_feasibility`]), an infeasible child is discarded and
//!   regenerated (new parents, new random draws), up to [`Ga::MAX_TRIES`] attempts per child with
//!   the operators and then as many uniform samples; a slot still infeasible after that is left
//!   out of the batch. Infeasible points are therefore never asked.

use super::rng::Rng;
use super::{result_map, score, BestSoFar, Candidate, Feasibility, Strategy, Variable};
use serde::{Deserialize, Serialize};

/// Settings of the genetic algorithm ([`genetic`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GaSettings {
    /// Individuals per generation (0 = nothing is asked).
    pub population: usize,
    /// Number of generations asked, including the initial random one.
    pub generations: usize,
    /// Seed of the random stream (see [`super::restart_seed`] for shards).
    pub seed: u64,
    /// Probability that a selected pair is recombined by SBX (otherwise copied), in `[0, 1]`.
    pub crossover_rate: f64,
    /// Per-variable probability of polynomial mutation, in `[0, 1]` (1/n is a common choice).
    pub mutation_rate: f64,
    /// Tournament size (0 is treated as 1, i.e. uniform random parent choice).
    pub tournament: usize,
    /// Number of best individuals carried over unchanged (at most `population - 1` is used).
    pub elitism: usize,
}

impl Default for GaSettings {
    /// `population 40, generations 30, seed 0, crossover_rate 0.9, mutation_rate 0.2,
    /// tournament 2, elitism 2`.
    fn default() -> Self {
        GaSettings { population: 40, generations: 30, seed: 0, crossover_rate: 0.9, mutation_rate: 0.2, tournament: 2, elitism: 2 }
    }
}

impl GaSettings {
    /// Same settings with the seed of shard `shard` (`seed + shard`, an independent restart).
    pub fn reseeded(&self, shard: usize) -> Self {
        GaSettings { seed: super::restart_seed(self.seed, shard), ..self.clone() }
    }
}

/// Creates a genetic algorithm over `vars` (see the module documentation of the algorithm).
pub fn genetic(vars: &[Variable], settings: GaSettings) -> Ga {
    let (lower, upper): (Vec<f64>, Vec<f64>) = vars.iter().map(Variable::bounds).unzip();
    let clamp01 = |p: f64| if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) };
    let population = settings.population;
    Ga {
        lower,
        upper,
        population,
        generations: settings.generations,
        crossover_rate: clamp01(settings.crossover_rate),
        mutation_rate: clamp01(settings.mutation_rate),
        tournament: settings.tournament.max(1),
        elitism: settings.elitism.min(population.saturating_sub(1)),
        eta_c: 15.0,
        eta_m: 20.0,
        rng: Rng::new(settings.seed),
        feasible: None,
        members: Vec::new(),
        generation: 0,
        pending: Vec::new(),
        pending_elites: Vec::new(),
        next_id: 0,
        evaluations: 0,
        best: BestSoFar::default(),
        settings,
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Member {
    id: usize,
    x: Vec<f64>,
    f: f64,
}

/// Genetic-algorithm strategy created by [`genetic`].
pub struct Ga {
    lower: Vec<f64>,
    upper: Vec<f64>,
    population: usize,
    generations: usize,
    crossover_rate: f64,
    mutation_rate: f64,
    tournament: usize,
    elitism: usize,
    eta_c: f64,
    eta_m: f64,
    rng: Rng,
    feasible: Option<Feasibility>,
    members: Vec<Member>,
    generation: usize,
    pending: Vec<Candidate>,
    pending_elites: Vec<Member>,
    next_id: usize,
    evaluations: usize,
    best: BestSoFar,
    settings: GaSettings,
}

impl std::fmt::Debug for Ga {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ga")
            .field("settings", &self.settings)
            .field("eta_c", &self.eta_c)
            .field("eta_m", &self.eta_m)
            .field("generation", &self.generation)
            .field("evaluations", &self.evaluations)
            .field("has_feasibility", &self.feasible.is_some())
            .field("best", &self.best)
            .finish_non_exhaustive()
    }
}

impl Ga {
    /// Attempts per child slot with the genetic operators (and again with uniform sampling)
    /// before the slot is dropped when a feasibility predicate rejects every attempt.
    pub const MAX_TRIES: usize = 100;

    /// Installs a feasibility predicate: candidates with `feasible(x) == false` are resampled
    /// deterministically and never asked (see the module documentation).
    pub fn with_feasibility(mut self, feasible: Feasibility) -> Self {
        self.feasible = Some(feasible);
        self
    }

    /// Sets the SBX and polynomial-mutation distribution indices (defaults 15 and 20; larger
    /// values keep children closer to their parents, which sharpens the final convergence, e.g.
    /// `(20, 100)`). Non-positive values are ignored.
    pub fn with_distribution_indices(mut self, eta_c: f64, eta_m: f64) -> Self {
        if eta_c > 0.0 {
            self.eta_c = eta_c;
        }
        if eta_m > 0.0 {
            self.eta_m = eta_m;
        }
        self
    }

    /// Settings the strategy was created with.
    pub fn settings(&self) -> &GaSettings {
        &self.settings
    }

    /// Index of the next generation to be asked (equals the number of completed generations).
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Number of candidates evaluated (told) so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Current population as `(id, x, f)` with non-finite results reported as `+inf`.
    pub fn population(&self) -> Vec<(usize, Vec<f64>, f64)> {
        self.members.iter().map(|m| (m.id, m.x.clone(), m.f)).collect()
    }

    fn is_feasible(&self, x: &[f64]) -> bool {
        self.feasible.as_ref().is_none_or(|p| p(x))
    }

    fn uniform_point(&mut self) -> Vec<f64> {
        (0..self.lower.len()).map(|i| self.rng.range(self.lower[i], self.upper[i])).collect()
    }

    fn tournament_pick(&mut self) -> usize {
        let mut winner = self.rng.below(self.members.len());
        for _ in 1..self.tournament {
            let c = self.rng.below(self.members.len());
            let (a, b) = (&self.members[c], &self.members[winner]);
            if a.f < b.f || (a.f == b.f && a.id < b.id) {
                winner = c;
            }
        }
        winner
    }

    /// Bounded SBX on one pair (NSGA-II formulation).
    fn sbx(&mut self, p1: &[f64], p2: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut c1 = p1.to_vec();
        let mut c2 = p2.to_vec();
        let eta = self.eta_c;
        for i in 0..p1.len() {
            let (yl, yu) = (self.lower[i], self.upper[i]);
            if yu <= yl || self.rng.uniform() > 0.5 || (p1[i] - p2[i]).abs() <= 1e-14 * (yu - yl) {
                continue;
            }
            let (y1, y2) = if p1[i] < p2[i] { (p1[i], p2[i]) } else { (p2[i], p1[i]) };
            let r = self.rng.uniform();
            let betaq = |beta: f64| {
                let alpha = 2.0 - beta.powf(-(eta + 1.0));
                if r <= 1.0 / alpha {
                    (r * alpha).powf(1.0 / (eta + 1.0))
                } else {
                    (1.0 / (2.0 - r * alpha)).powf(1.0 / (eta + 1.0))
                }
            };
            let d = y2 - y1;
            let b1 = betaq(1.0 + 2.0 * (y1 - yl) / d);
            let b2 = betaq(1.0 + 2.0 * (yu - y2) / d);
            let a = (0.5 * ((y1 + y2) - b1 * d)).clamp(yl, yu);
            let b = (0.5 * ((y1 + y2) + b2 * d)).clamp(yl, yu);
            if self.rng.uniform() < 0.5 {
                c1[i] = b;
                c2[i] = a;
            } else {
                c1[i] = a;
                c2[i] = b;
            }
        }
        (c1, c2)
    }

    /// Bounded polynomial mutation, in place, clipped to the box.
    fn mutate(&mut self, x: &mut [f64]) {
        let eta = self.eta_m;
        let pow = 1.0 / (eta + 1.0);
        for (i, xi) in x.iter_mut().enumerate() {
            let (yl, yu) = (self.lower[i], self.upper[i]);
            if yu <= yl || !self.rng.bernoulli(self.mutation_rate) {
                continue;
            }
            let y = *xi;
            let d1 = (y - yl) / (yu - yl);
            let d2 = (yu - y) / (yu - yl);
            let r = self.rng.uniform();
            let deltaq = if r < 0.5 {
                let v = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1).powf(eta + 1.0);
                v.powf(pow) - 1.0
            } else {
                let v = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2).powf(eta + 1.0);
                1.0 - v.powf(pow)
            };
            *xi = (y + deltaq * (yu - yl)).clamp(yl, yu);
        }
    }

    /// Produces the elites and the new (feasible) design vectors of the next generation.
    fn breed(&mut self) -> (Vec<Member>, Vec<Vec<f64>>) {
        let mut out = Vec::with_capacity(self.population);
        if self.members.is_empty() {
            let limit = self.population.saturating_mul(Self::MAX_TRIES);
            let mut failures = 0;
            while out.len() < self.population && failures < limit {
                let x = self.uniform_point();
                if self.is_feasible(&x) {
                    out.push(x);
                } else {
                    failures += 1;
                }
            }
            return (Vec::new(), out);
        }
        let mut order: Vec<usize> = (0..self.members.len()).collect();
        order.sort_by(|&a, &b| {
            let (ma, mb) = (&self.members[a], &self.members[b]);
            ma.f.total_cmp(&mb.f).then(ma.id.cmp(&mb.id))
        });
        let k = self.elitism.min(self.members.len());
        let elites: Vec<Member> = order[..k].iter().map(|&i| self.members[i].clone()).collect();
        let count = self.population - k;
        let limit = count.saturating_mul(Self::MAX_TRIES);
        let mut failures = 0;
        while out.len() < count && failures < limit {
            let i1 = self.tournament_pick();
            let i2 = self.tournament_pick();
            let (p1, p2) = (self.members[i1].x.clone(), self.members[i2].x.clone());
            let (mut c1, mut c2) = if self.rng.bernoulli(self.crossover_rate) { self.sbx(&p1, &p2) } else { (p1, p2) };
            self.mutate(&mut c1);
            self.mutate(&mut c2);
            for c in [c1, c2] {
                if out.len() < count {
                    if self.is_feasible(&c) {
                        out.push(c);
                    } else {
                        failures += 1;
                    }
                }
            }
        }
        let mut failures = 0;
        while out.len() < count && failures < limit {
            let x = self.uniform_point();
            if self.is_feasible(&x) {
                out.push(x);
            } else {
                failures += 1;
            }
        }
        (elites, out)
    }
}

impl Strategy for Ga {
    fn ask(&mut self) -> Vec<Candidate> {
        if !self.pending.is_empty() {
            return self.pending.clone();
        }
        while self.generation < self.generations && self.population > 0 {
            let (elites, xs) = self.breed();
            if xs.is_empty() {
                // Every attempt was infeasible: keep the population and move on.
                self.generation += 1;
                continue;
            }
            let generation = self.generation;
            self.pending = xs.into_iter().enumerate().map(|(k, x)| Candidate { id: self.next_id + k, x, generation }).collect();
            self.next_id += self.pending.len();
            self.pending_elites = elites;
            return self.pending.clone();
        }
        Vec::new()
    }

    fn tell(&mut self, results: &[(usize, f64)]) {
        if self.pending.is_empty() {
            return;
        }
        let map = result_map(results);
        let mut members = std::mem::take(&mut self.pending_elites);
        for c in std::mem::take(&mut self.pending) {
            let f = score(map.get(&c.id).copied().unwrap_or(f64::NAN));
            self.best.offer(c.id, &c.x, f);
            members.push(Member { id: c.id, x: c.x, f });
            self.evaluations += 1;
        }
        self.members = members;
        self.generation += 1;
    }

    fn best(&self) -> Option<(usize, Vec<f64>, f64)> {
        self.best.get()
    }

    fn name(&self) -> &'static str {
        "genetic"
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::run;
    use super::*;

    fn box2(lo: f64, hi: f64) -> Vec<Variable> {
        vec![Variable::new("x", lo, hi), Variable::new("y", lo, hi)]
    }

    fn sphere(c: [f64; 2]) -> impl Fn(&[f64]) -> f64 {
        move |x: &[f64]| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)
    }

    fn settings(seed: u64) -> GaSettings {
        GaSettings { seed, ..GaSettings::default() }
    }

    #[test]
    fn sphere_2d_within_1e_2() {
        // Default settings: 30 generations of 40 on a shifted sphere in a box of width 10.
        let c = [1.3, -2.1];
        for seed in 0..20 {
            let mut ga = genetic(&box2(-5.0, 5.0), settings(seed));
            let (asked, best) = run(&mut ga, sphere(c));
            assert_eq!(asked.len(), 40 + 29 * 38);
            assert_eq!(asked.last().unwrap().generation, 29);
            let (_, x, f) = best.unwrap();
            let dist = ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)).sqrt();
            assert!(f < 1e-2 && dist < 5e-2, "seed {seed}: x = {x:?}, f = {f}, dist = {dist}");
            assert!(asked.iter().all(|c| c.x.iter().all(|v| (-5.0..=5.0).contains(v))));
        }
        // Sharper mutation (eta_m = 100) and tournament 3: the point itself within 1e-2.
        for seed in 0..20 {
            let s = GaSettings { tournament: 3, mutation_rate: 0.5, ..settings(seed) };
            let mut ga = genetic(&box2(-5.0, 5.0), s).with_distribution_indices(20.0, 100.0);
            let (_, best) = run(&mut ga, sphere(c));
            let (_, x, _) = best.unwrap();
            let dist = ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)).sqrt();
            assert!(dist < 1e-2, "seed {seed}: x = {x:?}, dist = {dist}");
        }
    }

    #[test]
    fn deterministic_for_a_seed() {
        let f = sphere([0.5, 0.5]);
        let (a, ba) = run(&mut genetic(&box2(-1.0, 2.0), settings(9)), &f);
        let (b, bb) = run(&mut genetic(&box2(-1.0, 2.0), settings(9)), &f);
        assert_eq!(a, b);
        assert_eq!(ba, bb);
        let (c, _) = run(&mut genetic(&box2(-1.0, 2.0), settings(10)), &f);
        assert_ne!(a, c);
        let r = settings(9).reseeded(3);
        assert_eq!(r.seed, 12);
    }

    #[test]
    fn feasibility_respected() {
        let feasible = |x: &[f64]| x[0] * x[0] + x[1] * x[1] >= 1.0 && x[0] + x[1] <= 1.5;
        let mut ga = genetic(&box2(-2.0, 2.0), settings(3)).with_feasibility(Box::new(feasible));
        // Unconstrained optimum (0, 0) is infeasible; the constrained one is on the unit circle.
        let (asked, best) = run(&mut ga, sphere([0.0, 0.0]));
        assert!(!asked.is_empty());
        assert!(asked.iter().all(|c| feasible(&c.x)));
        let (_, x, f) = best.unwrap();
        assert!(feasible(&x) && (f - 1.0).abs() < 1e-2, "x = {x:?}, f = {f}");
    }

    #[test]
    fn never_feasible_asks_nothing() {
        let mut ga = genetic(&box2(0.0, 1.0), GaSettings { population: 5, generations: 3, ..settings(0) }).with_feasibility(Box::new(|_| false));
        assert!(ga.ask().is_empty());
        assert!(ga.best().is_none());
    }

    #[test]
    fn nan_results_are_worst_without_panic() {
        // NaN on half the box, inf and -inf elsewhere near the optimum: the GA must avoid them.
        let f = |x: &[f64]| {
            if x[0] < 0.0 {
                f64::NAN
            } else if x[1] > 1.0 {
                f64::NEG_INFINITY
            } else {
                (x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2)
            }
        };
        let (_, best) = run(&mut genetic(&box2(-2.0, 2.0), settings(5)), f);
        let (_, x, v) = best.unwrap();
        assert!(x[0] >= 0.0 && x[1] <= 1.0 && v < 1e-3, "x = {x:?}");
        // All NaN: runs to completion, no best.
        let (asked, best) = run(&mut genetic(&box2(-2.0, 2.0), settings(5)), |_| f64::NAN);
        assert_eq!(asked.len(), 40 + 29 * 38);
        assert!(best.is_none());
    }

    #[test]
    fn ask_twice_and_partial_results() {
        let mut ga = genetic(&box2(0.0, 1.0), GaSettings { population: 6, generations: 2, ..settings(1) });
        let a = ga.ask();
        assert_eq!(a, ga.ask());
        // Only half the results reported; the rest count as failures.
        let half: Vec<(usize, f64)> = a.iter().take(3).map(|c| (c.id, c.x[0])).collect();
        ga.tell(&half);
        assert_eq!(ga.evaluations(), 6);
        assert_eq!(ga.population().iter().filter(|m| m.2.is_infinite()).count(), 3);
        let b = ga.ask();
        assert_eq!(b.len(), 4);
        assert!(b.iter().all(|c| c.id >= 6 && c.generation == 1));
        ga.tell(&[(999, 0.0)]);
        assert!(ga.ask().is_empty());
        assert_eq!(ga.name(), "genetic");
    }

    #[test]
    fn fixed_variable_stays_fixed() {
        let vars = vec![Variable::new("x", -1.0, 1.0), Variable::new("k", 2.5, 2.5)];
        let (asked, _) = run(&mut genetic(&vars, settings(2)), |x| x[0] * x[0]);
        assert!(asked.iter().all(|c| c.x[1] == 2.5));
    }
}
