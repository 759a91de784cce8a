//! Full-factorial grid search.

use super::{result_map, shard_of, BestSoFar, Candidate, Feasibility, Strategy, Variable};

/// Grid points used for a variable whose [`Variable::steps`] is `None`.
pub const DEFAULT_GRID_STEPS: usize = 11;

/// Values of one variable on the grid, ascending from `lower` to `upper`, endpoints exact.
///
/// `steps = n >= 2` gives `lower + (upper - lower) * i / (n - 1)` for `i = 0..n` (the last one is
/// `upper` exactly); `steps` of 1 or 0 gives `[lower]`; `None` uses [`DEFAULT_GRID_STEPS`]; a fixed
/// variable (`lower == upper`) gives a single value. Swapped bounds are reordered.
///
/// Interior values are rounded to 12 significant digits of the range (see [`snap_to_range`]), so
/// the grid holds the decimal values the user meant (`-0.12`, not `-0.12000000000000001`): the
/// value written to `results.csv` is then exactly the value evaluated, and a row can be
/// re-evaluated to the same score.
pub fn grid_axis(var: &Variable) -> Vec<f64> {
    let (lo, hi) = var.bounds();
    let n = var.steps.unwrap_or(DEFAULT_GRID_STEPS);
    if n <= 1 || hi <= lo {
        return vec![lo];
    }
    let last = (n - 1) as f64;
    (0..n)
        .map(|i| {
            if i == n - 1 {
                hi
            } else if i == 0 {
                lo
            } else {
                snap_to_range(lo + (hi - lo) * (i as f64 / last), hi - lo)
            }
        })
        .collect()
}

/// `x` rounded to 12 significant digits of `width` (the variable's range): at most 5e-13 of the
/// range away from `x`, and free of the last-bit noise of the grid arithmetic.
pub fn snap_to_range(x: f64, width: f64) -> f64 {
    let scale = width.abs().max(x.abs()).max(1e-300);
    let decimals = (11 - scale.log10().floor() as i32).clamp(0, 300) as usize;
    let r: f64 = format!("{x:.decimals$}").parse().unwrap_or(x);
    if r.is_finite() {
        r + 0.0
    } else {
        x
    }
}

/// Number of grid points (product of the axis lengths, saturating at `usize::MAX`); 1 for an empty
/// variable list (the single empty design vector).
pub fn grid_len(vars: &[Variable]) -> usize {
    vars.iter().map(|v| grid_axis(v).len()).fold(1usize, |a, b| a.saturating_mul(b))
}

/// All grid points in lexicographic order with the FIRST variable varying slowest (and the last
/// fastest); point `i` is the candidate with id `i` of [`grid`]. Use with [`shard_of`] to split a
/// grid between processes.
pub fn grid_points(vars: &[Variable]) -> Vec<Vec<f64>> {
    let axes: Vec<Vec<f64>> = vars.iter().map(grid_axis).collect();
    let len = axes.iter().map(Vec::len).fold(1usize, |a, b| a.saturating_mul(b));
    (0..len).map(|id| point_of(&axes, id)).collect()
}

fn point_of(axes: &[Vec<f64>], id: usize) -> Vec<f64> {
    let mut x = vec![0.0; axes.len()];
    let mut rem = id;
    for (k, axis) in axes.iter().enumerate().rev() {
        x[k] = axis[rem % axis.len()];
        rem /= axis.len();
    }
    x
}

/// Full-factorial grid over `vars` (see [`grid_points`] for the order); candidate ids are the grid
/// indices `0..N`, and by default all points are asked in one batch.
pub fn grid(vars: &[Variable]) -> Grid {
    let axes: Vec<Vec<f64>> = vars.iter().map(grid_axis).collect();
    let len = axes.iter().map(Vec::len).fold(1usize, |a, b| a.saturating_mul(b));
    Grid { axes, len, next: 0, batch_size: usize::MAX, shard: 0, shards: 1, feasible: None, batches: 0, best: BestSoFar::default() }
}

/// Grid-search strategy created by [`grid`].
///
/// `ask` does not need the previous batch to be told: with [`Grid::with_batch_size`] the runner
/// may ask several batches ahead. `tell` accepts any grid id (ids outside the grid are ignored).
pub struct Grid {
    axes: Vec<Vec<f64>>,
    len: usize,
    next: usize,
    batch_size: usize,
    shard: usize,
    shards: usize,
    feasible: Option<Feasibility>,
    batches: usize,
    best: BestSoFar,
}

impl std::fmt::Debug for Grid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Grid")
            .field("len", &self.len)
            .field("next", &self.next)
            .field("batch_size", &self.batch_size)
            .field("shard", &(self.shard, self.shards))
            .field("has_feasibility", &self.feasible.is_some())
            .field("best", &self.best)
            .finish()
    }
}

impl Grid {
    /// Splits the grid into batches of at most `n` candidates (`n = 0` is treated as 1).
    pub fn with_batch_size(mut self, n: usize) -> Self {
        self.batch_size = n.max(1);
        self
    }

    /// Restricts the strategy to shard `shard` of `shards` (ids with `id % shards == shard`, see
    /// [`shard_of`]); ids keep their full-grid values. A `shard >= shards` selects nothing.
    pub fn sharded(mut self, shard: usize, shards: usize) -> Self {
        self.shard = shard;
        self.shards = shards.max(1);
        self
    }

    /// Skips grid points for which `feasible(x)` is false (they are never asked; ids of the
    /// remaining points are unchanged, so ids are then not contiguous).
    pub fn with_feasibility(mut self, feasible: Feasibility) -> Self {
        self.feasible = Some(feasible);
        self
    }

    /// Total number of grid points (before sharding and feasibility filtering).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when the grid has no points (never: an empty variable list has one point).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The grid point with id `id`, or `None` when `id >= len()`.
    pub fn point(&self, id: usize) -> Option<Vec<f64>> {
        (id < self.len).then(|| point_of(&self.axes, id))
    }

    /// Values of each variable's axis.
    pub fn axes(&self) -> &[Vec<f64>] {
        &self.axes
    }
}

impl Strategy for Grid {
    fn ask(&mut self) -> Vec<Candidate> {
        let mut out = Vec::new();
        if self.shard >= self.shards {
            return out; // no id belongs to a shard index outside 0..shards
        }
        // First id >= next that belongs to this shard.
        let rem = self.next % self.shards;
        let mut id = if rem <= self.shard { self.next.saturating_add(self.shard - rem) } else { self.next.saturating_add(self.shards - rem + self.shard) };
        while id < self.len && out.len() < self.batch_size {
            let x = point_of(&self.axes, id);
            if self.feasible.as_ref().is_none_or(|p| p(&x)) {
                out.push(Candidate { id, x, generation: self.batches });
            }
            id = id.saturating_add(self.shards);
        }
        self.next = id.min(self.len);
        if !out.is_empty() {
            self.batches += 1;
        }
        debug_assert!(out.iter().all(|c| shard_of(c.id, self.shard, self.shards)));
        out
    }

    fn tell(&mut self, results: &[(usize, f64)]) {
        let map = result_map(results);
        let mut ids: Vec<usize> = map.keys().copied().filter(|&id| id < self.len).collect();
        ids.sort_unstable();
        for id in ids {
            let x = point_of(&self.axes, id);
            self.best.offer(id, &x, map[&id]);
        }
    }

    fn best(&self) -> Option<(usize, Vec<f64>, f64)> {
        self.best.get()
    }

    fn name(&self) -> &'static str {
        "grid"
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::run;
    use super::*;

    fn vars21() -> Vec<Variable> {
        vec![Variable::new("a", -1.0, 1.0).with_steps(21), Variable::new("b", 0.1, 0.7).with_steps(21)]
    }

    #[test]
    fn order_count_and_exact_endpoints() {
        let vars = vars21();
        let pts = grid_points(&vars);
        assert_eq!(pts.len(), 441);
        assert_eq!(grid_len(&vars), 441);
        assert_eq!(pts[0], vec![-1.0, 0.1]);
        assert_eq!(pts[20], vec![-1.0, 0.7]);
        assert_eq!(pts[440], vec![1.0, 0.7]);
        assert_eq!(pts[21][0], -1.0 + 2.0 * (1.0 / 20.0)); // first variable slowest
        assert_eq!(pts[21][1], 0.1);
        assert_eq!(pts[10 * 21 + 10][0], 0.0);
        for (i, p) in pts.iter().enumerate() {
            let a = grid_axis(&vars[0])[i / 21];
            let b = grid_axis(&vars[1])[i % 21];
            assert_eq!(p, &vec![a, b]);
        }
        // Lexicographic order.
        for w in pts.windows(2) {
            assert!(w[0][0] < w[1][0] || (w[0][0] == w[1][0] && w[0][1] < w[1][1]));
        }
    }

    #[test]
    fn one_batch_with_ids_in_grid_order() {
        let vars = vars21();
        let mut g = grid(&vars);
        let batch = g.ask();
        assert_eq!(batch.len(), 441);
        let pts = grid_points(&vars);
        for (i, c) in batch.iter().enumerate() {
            assert_eq!(c.id, i);
            assert_eq!(c.x, pts[i]);
            assert_eq!(c.generation, 0);
        }
        assert!(g.ask().is_empty());
        let results: Vec<(usize, f64)> = batch.iter().map(|c| (c.id, (c.x[0] - 0.3).powi(2) + (c.x[1] - 0.4).powi(2))).collect();
        g.tell(&results);
        let (id, x, f) = g.best().unwrap();
        assert_eq!(x, pts[id]);
        assert!((x[0] - 0.3).abs() < 1e-12 && (x[1] - 0.4).abs() < 1e-12 && f < 1e-20);
        assert_eq!(g.name(), "grid");
    }

    #[test]
    fn special_steps() {
        let vars = vec![
            Variable::new("one", 2.0, 5.0).with_steps(1),
            Variable::new("fixed", 3.0, 3.0).with_steps(7),
            Variable::new("default", 0.0, 1.0),
            Variable::new("swapped", 1.0, 0.0).with_steps(2),
        ];
        assert_eq!(grid_axis(&vars[0]), vec![2.0]);
        assert_eq!(grid_axis(&vars[1]), vec![3.0]);
        assert_eq!(grid_axis(&vars[2]).len(), DEFAULT_GRID_STEPS);
        assert_eq!(grid_axis(&vars[3]), vec![0.0, 1.0]);
        assert_eq!(grid_len(&vars), 2 * DEFAULT_GRID_STEPS);
        assert_eq!(grid_points(&[]), vec![Vec::<f64>::new()]);
    }

    #[test]
    fn shards_and_batches_cover_grid_exactly_once() {
        let vars = vec![Variable::new("a", 0.0, 1.0).with_steps(5), Variable::new("b", 0.0, 1.0).with_steps(7)];
        let shards = 4;
        let mut seen = vec![0usize; 35];
        for s in 0..shards {
            let mut g = grid(&vars).sharded(s, shards).with_batch_size(3);
            loop {
                let b = g.ask();
                if b.is_empty() {
                    break;
                }
                assert!(b.len() <= 3);
                for c in b {
                    assert!(shard_of(c.id, s, shards));
                    assert_eq!(Some(c.x), g.point(c.id));
                    seen[c.id] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }

    #[test]
    fn feasibility_and_nan_results() {
        let vars = vars21();
        let mut g = grid(&vars).with_feasibility(Box::new(|x| x[0] + x[1] <= 0.5));
        let (asked, best) = run(&mut g, |x| if x[0] < 0.0 { f64::NAN } else { x[0] + x[1] });
        assert!(!asked.is_empty() && asked.len() < 441);
        assert!(asked.iter().all(|c| c.x[0] + c.x[1] <= 0.5));
        let (_, x, f) = best.unwrap();
        assert_eq!(x, vec![0.0, 0.1]);
        assert!((f - 0.1).abs() < 1e-15);
        // All failures: no best, no panic.
        let mut g = grid(&vars);
        let (_, best) = run(&mut g, |_| f64::NAN);
        assert!(best.is_none());
    }
}
