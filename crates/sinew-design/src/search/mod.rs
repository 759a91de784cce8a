//! Design-space search strategies: full-factorial grid, real-coded genetic algorithm and CMA-ES.
//!
//! This module is self-contained (it depends on nothing else in sinew) and is driven through the
//! ask-tell [`Strategy`] trait, so the study runner owns evaluation and may evaluate each batch in
//! parallel:
//!
//! ```
//! use sinew_design::search::{cmaes, CmaesSettings, Strategy, Variable};
//! let vars = vec![Variable::new("stiffness", 0.0, 10.0), Variable::new("slack", -1.0, 1.0)];
//! let settings = CmaesSettings { max_evaluations: 400, ..CmaesSettings::default() };
//! let mut s = cmaes(&vars, None, settings);
//! loop {
//!     let batch = s.ask();
//!     if batch.is_empty() { break; }
//!     // Evaluate in any order / in parallel; report (id, f) pairs.
//!     let results: Vec<(usize, f64)> = batch
//!         .iter()
//!         .map(|c| (c.id, (c.x[0] - 3.0).powi(2) + (c.x[1] - 0.5).powi(2)))
//!         .collect();
//!     s.tell(&results);
//! }
//! let (_id, x, f) = s.best().unwrap();
//! assert!(f < 1e-6 && (x[0] - 3.0).abs() < 1e-3);
//! ```
//!
//! # Conventions
//!
//! * The objective is **minimized**. A non-finite result (`NaN`, `+inf`, `-inf`) marks a failed or
//!   infeasible evaluation and is treated as the worst possible value (`+inf`); it never panics.
//! * Candidate ids are unique within one strategy instance and increase with the order in which
//!   candidates are asked (grid ids are the grid index; see [`grid`]).
//! * [`Strategy::tell`] matches results to the pending batch **by id**, so the order of the
//!   results does not matter; a pending candidate with no reported result counts as failed, and
//!   ids that are not pending are ignored. Calling `ask` again before `tell` returns the same
//!   pending batch again (GA, CMA-ES).
//! * Every strategy is fully deterministic for a given seed: the sequence of asked candidates and
//!   the best point depend only on the settings, the seed and the reported values — never on the
//!   thread count or on the order in which results are reported.
//!
//! # Sharding
//!
//! * **Grid:** shard `s` of `S` evaluates the grid ids with `id % S == s` ([`shard_of`],
//!   [`Grid::sharded`]); the union of all shards is the full grid, without overlap.
//! * **GA / CMA-ES:** a shard is an *independent restart* using the seed `seed + shard`
//!   (wrapping), see [`restart_seed`], [`GaSettings::reseeded`] and [`CmaesSettings::reseeded`].
//!   The runner merges shards by taking the best result over all of them.
#![warn(missing_docs)]

mod cmaes;
mod ga;
mod grid;
pub mod rng;

pub use cmaes::{cmaes, Cmaes, CmaesSettings, CmaesStop};
pub use ga::{genetic, Ga, GaSettings};
pub use grid::{grid, grid_axis, grid_len, grid_points, Grid, DEFAULT_GRID_STEPS};

use serde::{Deserialize, Serialize};

/// A real design variable with a closed box range `[lower, upper]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// Name of the variable (for reports; not interpreted by the strategies).
    pub name: String,
    /// Lower bound (inclusive).
    pub lower: f64,
    /// Upper bound (inclusive). `lower == upper` fixes the variable.
    pub upper: f64,
    /// Number of grid points for [`grid`], endpoints included: `n >= 2` gives `n` equally spaced
    /// values from `lower` to `upper` exactly; `1` (or `0`) gives just `lower`; `None` uses
    /// [`DEFAULT_GRID_STEPS`]. A fixed variable (`lower == upper`) always has one point.
    /// Ignored by the GA and CMA-ES, which treat the variable as continuous.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
}

impl Variable {
    /// A continuous variable on `[lower, upper]` with no explicit grid resolution.
    pub fn new(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Variable { name: name.into(), lower, upper, steps: None }
    }

    /// Sets the number of grid points (see [`Variable::steps`]).
    pub fn with_steps(mut self, steps: usize) -> Self {
        self.steps = Some(steps);
        self
    }

    /// Ordered bounds `(min, max)`: the strategies tolerate swapped bounds by using these.
    pub fn bounds(&self) -> (f64, f64) {
        if self.lower <= self.upper {
            (self.lower, self.upper)
        } else {
            (self.upper, self.lower)
        }
    }

    /// Width of the box, `max - min` (0 for a fixed variable).
    pub fn width(&self) -> f64 {
        let (lo, hi) = self.bounds();
        hi - lo
    }

    /// `true` when the variable is fixed (`lower == upper`).
    pub fn is_fixed(&self) -> bool {
        self.width() <= 0.0
    }

    /// Clamps `v` into the box.
    pub fn clip(&self, v: f64) -> f64 {
        let (lo, hi) = self.bounds();
        v.clamp(lo, hi)
    }

    /// Checks that the bounds are finite and ordered and that `steps`, if given, is at least 1.
    pub fn validate(&self) -> Result<(), VariableError> {
        if !self.lower.is_finite() || !self.upper.is_finite() {
            return Err(VariableError::NotFinite(self.name.clone()));
        }
        if self.lower > self.upper {
            return Err(VariableError::Swapped { name: self.name.clone(), lower: self.lower, upper: self.upper });
        }
        if self.steps == Some(0) {
            return Err(VariableError::NoSteps(self.name.clone()));
        }
        Ok(())
    }
}

/// A design variable that the strategies cannot use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VariableError {
    /// A bound is NaN or infinite.
    #[error("variable '{0}': bounds must be finite")]
    NotFinite(String),
    /// `lower > upper`.
    #[error("variable '{name}': lower bound {lower} exceeds upper bound {upper}")]
    Swapped {
        /// Variable.
        name: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// `steps = 0`.
    #[error("variable '{0}': steps must be at least 1")]
    NoSteps(String),
    /// Two variables share a name.
    #[error("variable '{0}' is defined twice")]
    Duplicate(String),
}

/// Checks every variable ([`Variable::validate`]) and that names are unique.
pub fn validate(vars: &[Variable]) -> Result<(), VariableError> {
    for (i, v) in vars.iter().enumerate() {
        v.validate()?;
        if vars[..i].iter().any(|w| w.name == v.name) {
            return Err(VariableError::Duplicate(v.name.clone()));
        }
    }
    Ok(())
}

/// A point to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Unique id within the strategy; report the result under this id.
    pub id: usize,
    /// Design vector, one value per variable, always inside the box.
    pub x: Vec<f64>,
    /// Generation (GA, CMA-ES) or batch number (grid) the candidate belongs to.
    pub generation: usize,
}

/// Ask-tell interface of a search strategy.
pub trait Strategy: Send {
    /// Next batch to evaluate (empty when finished or budget exhausted).
    fn ask(&mut self) -> Vec<Candidate>;
    /// Results for the last batch, as `(id, f)` pairs, normally in the same order as asked
    /// (matching is by id, so any order works); `f` is the objective to MINIMIZE, and a
    /// non-finite `f` (NaN/inf = infeasible/failed) is treated as the worst value.
    fn tell(&mut self, results: &[(usize, f64)]);
    /// Best evaluated point so far as `(id, x, f)`; `None` until a finite result was told.
    /// Ties keep the earliest id.
    fn best(&self) -> Option<(usize, Vec<f64>, f64)>;
    /// Short name of the strategy (`"grid"`, `"genetic"`, `"cmaes"`).
    fn name(&self) -> &'static str;
}

/// Deterministic round-robin partition of grid ids: `true` when `id` belongs to shard `shard`
/// of `shards` (`id % shards == shard`). `shards == 0` is treated as a single shard.
pub fn shard_of(id: usize, shard: usize, shards: usize) -> bool {
    let shards = shards.max(1);
    id % shards == shard
}

/// Seed of shard `shard` for stochastic strategies (GA, CMA-ES): shards are independent
/// restarts with seed `seed + shard` (wrapping addition).
pub fn restart_seed(seed: u64, shard: usize) -> u64 {
    seed.wrapping_add(shard as u64)
}

/// A feasibility predicate on a design vector (`true` = feasible).
pub type Feasibility = Box<dyn Fn(&[f64]) -> bool + Send>;

/// Objective value used for ranking: non-finite values become `+inf` (worst).
pub(crate) fn score(f: f64) -> f64 {
    if f.is_finite() {
        f
    } else {
        f64::INFINITY
    }
}

/// Best-so-far tracker shared by the strategies (finite values only; ties keep the first).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BestSoFar {
    best: Option<(usize, Vec<f64>, f64)>,
}

impl BestSoFar {
    pub(crate) fn offer(&mut self, id: usize, x: &[f64], f: f64) {
        if !f.is_finite() {
            return;
        }
        let better = match &self.best {
            None => true,
            Some((bid, _, bf)) => f < *bf || (f == *bf && id < *bid),
        };
        if better {
            self.best = Some((id, x.to_vec(), f));
        }
    }

    pub(crate) fn get(&self) -> Option<(usize, Vec<f64>, f64)> {
        self.best.clone()
    }
}

/// Looks up results by id; the first occurrence of an id wins.
pub(crate) fn result_map(results: &[(usize, f64)]) -> std::collections::HashMap<usize, f64> {
    let mut map = std::collections::HashMap::with_capacity(results.len());
    for &(id, f) in results {
        map.entry(id).or_insert(f);
    }
    map
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;

    type Best = Option<(usize, Vec<f64>, f64)>;

    /// Runs a strategy to completion on `f`, returning every asked candidate and the best.
    pub fn run(s: &mut dyn Strategy, f: impl Fn(&[f64]) -> f64) -> (Vec<Candidate>, Best) {
        let mut all = Vec::new();
        for _ in 0..1_000_000 {
            let batch = s.ask();
            if batch.is_empty() {
                break;
            }
            // Report in reverse order to check that matching is by id.
            let results: Vec<(usize, f64)> = batch.iter().rev().map(|c| (c.id, f(&c.x))).collect();
            s.tell(&results);
            all.extend(batch);
        }
        (all, s.best())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_ids() {
        let shards = 3;
        for id in 0..100 {
            let owners: Vec<usize> = (0..shards).filter(|&s| shard_of(id, s, shards)).collect();
            assert_eq!(owners, vec![id % shards]);
        }
        assert!(shard_of(5, 0, 0));
        assert_eq!(restart_seed(10, 3), 13);
        assert_eq!(restart_seed(u64::MAX, 1), 0);
    }

    #[test]
    fn variable_validation() {
        assert!(Variable::new("a", 0.0, 1.0).validate().is_ok());
        assert!(Variable::new("a", 1.0, 0.0).validate().is_err());
        assert!(Variable::new("a", f64::NAN, 0.0).validate().is_err());
        assert!(Variable::new("a", 0.0, 1.0).with_steps(0).validate().is_err());
        let dup = [Variable::new("a", 0.0, 1.0), Variable::new("a", 0.0, 2.0)];
        assert!(validate(&dup).is_err());
        assert_eq!(Variable::new("a", 2.0, -1.0).bounds(), (-1.0, 2.0));
    }

    #[test]
    fn best_tracker_ignores_non_finite_and_keeps_first_tie() {
        let mut b = BestSoFar::default();
        b.offer(0, &[0.0], f64::NAN);
        b.offer(1, &[1.0], f64::NEG_INFINITY);
        assert!(b.get().is_none());
        b.offer(3, &[3.0], 2.0);
        b.offer(2, &[2.0], 2.0);
        b.offer(4, &[4.0], 2.0);
        assert_eq!(b.get().unwrap().0, 2);
    }

    #[test]
    fn variable_serde_roundtrip_is_derivable() {
        fn assert_serde<T: Serialize + for<'de> Deserialize<'de>>() {}
        assert_serde::<Variable>();
        assert_serde::<Candidate>();
        assert_serde::<GaSettings>();
        assert_serde::<CmaesSettings>();
    }
}
