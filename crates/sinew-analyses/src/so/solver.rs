//! Per-frame static-optimization solver.
//!
//! One frame of static optimization is the convex program
//!
//! ```text
//! minimize    J(x) = Σ_i w_i |x_i|^p          (p ≥ 1, w_i > 0; OpenSim: w_i = 1, p = 2)
//! subject to  A x = b                         (m equalities, A dense m×n, column-major)
//!             lo_i ≤ x_i ≤ hi_i               (bounds may be ±∞, e.g. reserve actuators)
//! ```
//!
//! [`Solver`] is created once for the largest sizes `(n, m)` and owns every scratch buffer, so
//! [`Solver::solve`] never allocates. The caller passes the previous frame's solution in `x` as the
//! warm start and receives the new solution in the same slice.
//!
//! # Algorithm
//!
//! * **p > 1 — dual Newton.** For a multiplier `λ ∈ R^m` let `c = Aᵀλ`; the Lagrangian
//!   `J(x) − λᵀ(Ax − b)` separates, and each `x_i(c_i)` is the clamp to `[lo_i, hi_i]` of the
//!   stationary point of `w_i|x|^p − c_i x`, a closed form `sign(c)(|c|/(p w))^{1/(p−1)}` (a
//!   division for p = 2, a square root for p = 3). The dual `g(λ) = bᵀλ + Σ_i min_x(...)` is concave
//!   and C¹ with gradient `b − A x(λ)`; it is maximised by Newton steps on the generalized Hessian
//!   `A D Aᵀ` (`D_i = dx_i/dc_i`, zero for clamped variables) with an exact line search on the
//!   one-dimensional concave function along the step (safeguarded Newton/regula-falsi on its
//!   derivative, jumping over flat pieces from breakpoint to breakpoint). The Newton system is
//!   factorised by Cholesky; when a pivot signals dependence (redundant rows of coupled
//!   coordinates, weakly spanned directions) the step is recomputed from a column-pivoted
//!   Householder QR of the factor `(A D^{1/2})ᵀ`, so rank is decided on singular values (ratio
//!   1e-11), not on their squares; directions outside `range(A)` are dropped and directions that
//!   only clamped variables reach are regularised with a small multiple of `Σ a_i a_iᵀ/(2w_i)`.
//!   Stationarity, complementarity and bound feasibility hold by construction at every iterate;
//!   the iteration stops when the equality residual meets the tolerance. Near convergence a
//!   primal Newton correction on the free variables removes the rounding floor of `c = Aᵀλ`
//!   (accepted only if it keeps stationarity to 1e-10). Along every Newton direction an O(n)
//!   Farkas test detects infeasibility.
//! * **p = 1 — linear program.** Solved by a dense bounded-variable revised simplex (two phases,
//!   Dantzig pricing with a switch to Bland's rule on degenerate stalls, periodic refactorisation).
//! * **Infeasible or stalled frames — least squares first.** When the dual diverges (an
//!   infeasibility certificate is found in the line search, or the residual stops decreasing) the
//!   solver computes the bounded least-squares compromise `min ||Ax − b||²` over the box with a
//!   Stark–Parker active-set method (Householder QR on at most `m` free columns). The achievable
//!   right-hand side `b* = A x_ls` is unique; the variables that every least-squares solution holds
//!   at a bound are fixed, and the effort problem is then solved exactly with `b*` in place of `b`
//!   (the lexicographic "least residual, then least effort" solution), to a tolerance capped at
//!   1e-6 of the least-squares residual. If the dual cannot finish that stage (directions spanned
//!   only weakly), a primal active-set method takes over from `x_ls`, which is feasible for it:
//!   null-space Newton steps from the same pivoted QR, ratio test, release of the most negative
//!   bound multiplier. If `b*` equals `b` within the tolerance the frame is reported
//!   [`SolveStatus::Optimal`], otherwise [`SolveStatus::Infeasible`] with the residual `A x − b`
//!   available from [`Solver::residual`].
//!
//! # Example
//!
//! ```
//! use sinew_analyses::so::solver::{Problem, SolveStatus, Solver};
//! // Two coordinates, three muscles: A is column-major 2×3, b the target accelerations.
//! let a = [2.0, 0.0, 1.0, 1.0, 0.0, 3.0];
//! let b = [1.0, 1.5];
//! let (lo, hi) = ([0.01; 3], [1.0; 3]);
//! let mut solver = Solver::new(3, 2); // once, for the largest sizes
//! let mut x = [0.0; 3]; // warm start: the previous frame's solution (zeros: cold)
//! let sol = solver.solve(&Problem::new(&a, 2, 3, &b, &lo, &hi, 2.0), &mut x);
//! assert_eq!(sol.status, SolveStatus::Optimal);
//! assert!(sol.max_equality_residual < 1e-12);
//! assert_eq!(solver.residual().len(), 2); // A x − b per row
//! ```
//!
//! # Warm start
//!
//! With [`Options::warm_start`] (the default) the multipliers are initialised from the incoming
//! `x`: one SQP-style step linearised at `x` (projected on the box) on its free variables, which
//! returns the previous multipliers exactly when the problem has not changed. An all-zero or
//! non-finite `x`, or `warm_start = false`, gives a cold start from the minimum-norm unconstrained
//! solution. The result depends only on `(problem, x, options)`: the solver keeps no state between
//! calls other than scratch memory.
// Dense numerical kernels index several slices with one counter; negated float comparisons
// (`!(x > t)`) deliberately treat NaN as failing the test.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

/// One frame's problem. All slices are borrowed; nothing is copied into the solver except into
/// its preallocated scratch.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The `m × n` equality matrix, **column-major**: entry `(row j, column i)` is `a[i * m + j]`,
    /// so each actuator's column is contiguous. Length `m * n`.
    pub a: &'a [f64],
    /// Number of equality rows (free coordinates).
    pub m: usize,
    /// Number of variables (actuators).
    pub n: usize,
    /// Right-hand side, length `m`.
    pub b: &'a [f64],
    /// Lower bounds, length `n`; `f64::NEG_INFINITY` for none.
    pub lower: &'a [f64],
    /// Upper bounds, length `n`; `f64::INFINITY` for none.
    pub upper: &'a [f64],
    /// The exponent `p ≥ 1` of the effort `Σ w_i |x_i|^p` (OpenSim's `activation_exponent`).
    pub exponent: f64,
    /// Optional per-variable weights `w_i > 0` (length `n`); `None` means all ones.
    pub weights: Option<&'a [f64]>,
}

impl<'a> Problem<'a> {
    /// A problem with unit weights.
    pub fn new(a: &'a [f64], m: usize, n: usize, b: &'a [f64], lower: &'a [f64], upper: &'a [f64], exponent: f64) -> Self {
        Problem { a, m, n, b, lower, upper, exponent, weights: None }
    }
}

/// Outcome of one solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// The KKT conditions hold: `A x = b` within the tolerance, bounds exactly, optimal effort.
    Optimal,
    /// `A x = b` cannot be met within the bounds. `x` is the least-squares compromise (minimum
    /// `||Ax − b||²` within the bounds, then minimum effort among those); see
    /// [`Solver::residual`] for the per-row miss `A x − b`.
    Infeasible,
    /// The iteration budget ran out; `x` is the best iterate found (within bounds, finite).
    MaxIterations,
    /// Sizes mismatch, a non-finite entry in `A`, `b` or the weights, NaN or crossed bounds,
    /// non-positive weights, or an exponent that is not a finite number ≥ 1. `x` is untouched.
    InvalidInput,
}

/// Summary of one solve (the vectors live in the [`Solver`]: [`Solver::residual`],
/// [`Solver::multipliers`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// What happened.
    pub status: SolveStatus,
    /// Total iterations: dual Newton steps, simplex pivots and least-squares active-set steps.
    pub iterations: usize,
    /// The effort `Σ w_i |x_i|^p` at the returned `x` (0 for `InvalidInput`).
    pub objective: f64,
    /// `max_j |(A x − b)_j|` at the returned `x` (`+∞` for `InvalidInput`).
    pub max_equality_residual: f64,
    /// `max_i max(lo_i − x_i, x_i − hi_i, 0)`; zero unless the input was invalid (`+∞` then).
    pub max_bound_violation: f64,
    /// True when the least-squares phase ran (an infeasible frame, or a dual stall).
    pub used_least_squares: bool,
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative equality tolerance: row `j` is met when
    /// `|(Ax − b)_j| ≤ tolerance · (s_j + 1e-3 · max_k s_k)` with `s_j = |b_j| + Σ_i |A_ji x_i|`.
    /// Default `1e-11`.
    pub tolerance: f64,
    /// Iteration budget for each phase (dual Newton, least squares, simplex). Default 500.
    pub max_iterations: usize,
    /// Use the incoming `x` as warm start (default `true`).
    pub warm_start: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { tolerance: 1e-11, max_iterations: 500, warm_start: true }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Lp,
    P2,
    P3,
    General,
}

/// Cap on stationary points of unbounded variables (avoids overflow).
const X_CAP: f64 = 1e150;
/// Relative weight of the structural metric G regularising directions that only clamped
/// variables span.
const REG: f64 = 1e-8;
/// A Cholesky pivot that keeps less than this fraction of its diagonal marks a (possibly)
/// dependent row; the step is then recomputed from a pivoted QR of the factor.
const DEP_TOL: f64 = 1e-13;
/// Rank tolerance on `|R_jj| / |R_00|` of the pivoted QR of `(A D^{1/2})ᵀ`.
const RANK_TOL: f64 = 1e-11;

/// Per-variable data of the separable objective and the (effective) bounds.
struct Vars {
    kind: Kind,
    p: f64,
    q: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    w: Vec<f64>,
    /// P2: 1/(2w); P3: 1/(3w); General: 1/(p w).
    k: Vec<f64>,
    /// General: 1/(p (p−1) w).
    e: Vec<f64>,
    /// Multiplier thresholds `f'(lo)`, `f'(hi)`: x(c) = lo for c ≤ clo, hi for c ≥ chi.
    clo: Vec<f64>,
    chi: Vec<f64>,
    /// Floor on |x| when inverting f'' (p > 2 only).
    floor: f64,
}

impl Vars {
    fn new(n: usize) -> Self {
        Vars {
            kind: Kind::P2,
            p: 2.0,
            q: 1.0,
            lo: vec![0.0; n],
            hi: vec![0.0; n],
            w: vec![1.0; n],
            k: vec![0.0; n],
            e: vec![0.0; n],
            clo: vec![0.0; n],
            chi: vec![0.0; n],
            floor: 1e-12,
        }
    }

    /// f'(x) = p w sign(x) |x|^{p−1}.
    #[inline]
    fn deriv(&self, i: usize, x: f64) -> f64 {
        let w = self.w[i];
        match self.kind {
            Kind::P2 => 2.0 * w * x,
            Kind::P3 => 3.0 * w * x * x.abs(),
            Kind::General => self.p * w * x.signum() * x.abs().powf(self.p - 1.0),
            Kind::Lp => w * x.signum(),
        }
    }

    /// 1/f''(x), with |x| floored for p > 2.
    #[inline]
    fn inv_second(&self, i: usize, x: f64) -> f64 {
        match self.kind {
            Kind::P2 => self.k[i],
            Kind::P3 => self.k[i] / (2.0 * x.abs().max(self.floor)),
            Kind::General => {
                let ax = if self.p > 2.0 { x.abs().max(self.floor) } else { x.abs() };
                ax.powf(2.0 - self.p) * self.e[i]
            }
            Kind::Lp => 0.0,
        }
    }

    /// Unclamped stationary point of w|x|^p − c x.
    #[inline]
    fn stat(&self, i: usize, c: f64) -> f64 {
        match self.kind {
            Kind::P2 => (c * self.k[i]).clamp(-X_CAP, X_CAP),
            Kind::P3 => c.signum() * (c.abs() * self.k[i]).sqrt().min(X_CAP),
            Kind::General => c.signum() * (c.abs() * self.k[i]).powf(self.q).min(X_CAP),
            Kind::Lp => 0.0,
        }
    }

    /// x_i(c).
    #[inline]
    fn x_of(&self, i: usize, c: f64) -> f64 {
        if c <= self.clo[i] {
            self.lo[i]
        } else if c >= self.chi[i] {
            self.hi[i]
        } else {
            self.stat(i, c).clamp(self.lo[i], self.hi[i])
        }
    }

    /// (x_i(c), dx_i/dc).
    #[inline]
    fn xd_of(&self, i: usize, c: f64) -> (f64, f64) {
        if c <= self.clo[i] {
            (self.lo[i], 0.0)
        } else if c >= self.chi[i] {
            (self.hi[i], 0.0)
        } else {
            let s = self.stat(i, c).clamp(self.lo[i], self.hi[i]);
            (s, self.inv_second(i, s))
        }
    }

    /// Recompute the thresholds of variable i (after a bound change).
    fn thresholds(&mut self, i: usize) {
        self.clo[i] = self.deriv(i, self.lo[i]);
        self.chi[i] = self.deriv(i, self.hi[i]);
    }

    fn effort(&self, n: usize, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            let ax = x[i].abs();
            s += self.w[i]
                * match self.kind {
                    Kind::Lp => ax,
                    Kind::P2 => ax * ax,
                    Kind::P3 => ax * ax * ax,
                    Kind::General => ax.powf(self.p),
                };
        }
        s
    }
}

/// Result of a dual Newton run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    Converged,
    /// A Farkas certificate was found: the equalities cannot be met within the bounds.
    Infeasible,
    /// No progress (slow convergence, divergence, or numerical trouble).
    Stalled,
    MaxIterations,
}

/// Result of the exact line search.
enum Step {
    /// Step length.
    Length(f64),
    /// The dual increases without bound along the direction.
    Unbounded,
}

/// LP column bookkeeping state.
const AT_LO: u8 = 0;
const AT_HI: u8 = 1;
const BASIC: u8 = 2;
/// BVLS: non-basic at a value strictly between its (infinite) bounds.
const NB_FREE: u8 = 3;

/// Allocation-free per-frame solver; create once with [`Solver::new`] for the largest sizes.
pub struct Solver {
    nmax: usize,
    mmax: usize,
    options: Options,
    vars: Vars,
    // m-sized
    b: Vec<f64>,
    lam: Vec<f64>,
    lam_prev: Vec<f64>,
    dir: Vec<f64>,
    r: Vec<f64>,
    scale: Vec<f64>,
    resid_out: Vec<f64>,
    rdiag: Vec<f64>,
    mwork: Vec<f64>,
    mwork2: Vec<f64>,
    // m*m
    h: Vec<f64>,
    mm2: Vec<f64>,
    g: Vec<f64>,
    gl: Vec<f64>,
    g_ready: bool,
    g_drops: usize,
    g_trace: f64,
    g_rank: usize,
    ew: Vec<f64>,
    qbt: Vec<f64>,
    qperm: Vec<usize>,
    qnorm: Vec<f64>,
    qrd: Vec<f64>,
    qy: Vec<f64>,
    // n-sized
    c: Vec<f64>,
    v: Vec<f64>,
    dd: Vec<f64>,
    x: Vec<f64>,
    xbest: Vec<f64>,
    nwork: Vec<f64>,
    state: Vec<u8>,
    blocked: Vec<bool>,
    basis: Vec<usize>,
    // LP (2n + m columns)
    lp_var: Vec<usize>,
    lp_sign: Vec<f64>,
    lp_l: Vec<f64>,
    lp_u: Vec<f64>,
    lp_cost: Vec<f64>,
    lp_y: Vec<f64>,
    lp_state: Vec<u8>,
    lp_skip: Vec<bool>,
    lp_ncs: usize,
    mlast: usize,
    nlast: usize,
    /// Absolute cap on the per-row equality tolerance (least-squares second stage).
    eq_cap: f64,
    /// The caller's precomputed structural metric of this solve's problem (see
    /// [`StructuralFactor`]), used by the first `ensure_g` while the bounds are the problem's.
    factor: Option<std::sync::Arc<StructuralFactor>>,
}

/// The structural metric `G = Σ_{i not fixed} a_i a_iᵀ / (2 w_i)` of one problem, its Cholesky
/// factor and the rank of its pivoted QR, exactly as [`Solver::solve`] forms them (the solver's
/// buffers after that step, bit for bit). They depend only on `A`, the bounds and the weights,
/// not on `b` or the warm start, so a caller that solves the same `A` with many right-hand sides
/// (a design study: one frame, many designs) builds them once with
/// [`Solver::structural_factor`] and passes them to [`Solver::solve_with_factor`]; the results
/// are bit-identical to [`Solver::solve`]'s.
///
/// Only what later steps read is kept: the weights `ew`, the Cholesky factor `gl` and the
/// scalars. `G` itself and the QR buffers are scratch after `ensure_g` (every later reader
/// rewrites them first: `load_factor`, then `qr_pivoted`), so they are not restored.
#[derive(Clone, Debug)]
pub struct StructuralFactor {
    n: usize,
    m: usize,
    g_drops: usize,
    g_trace: f64,
    g_rank: usize,
    ew: Vec<f64>,
    gl: Vec<f64>,
}

impl Solver {
    /// A solver for problems with at most `n` variables and `m` equalities, default options.
    pub fn new(n: usize, m: usize) -> Self {
        Self::with_options(n, m, Options::default())
    }

    /// A solver with explicit options.
    pub fn with_options(n: usize, m: usize, options: Options) -> Self {
        let nc = 2 * n + m;
        Solver {
            nmax: n,
            mmax: m,
            options,
            vars: Vars::new(n),
            b: vec![0.0; m],
            lam: vec![0.0; m],
            lam_prev: vec![0.0; m],
            dir: vec![0.0; m],
            r: vec![0.0; m],
            scale: vec![0.0; m],
            resid_out: vec![0.0; m],
            rdiag: vec![0.0; m],
            mwork: vec![0.0; m],
            mwork2: vec![0.0; m],
            h: vec![0.0; m * m],
            mm2: vec![0.0; m * m.max(1)],
            g: vec![0.0; m * m],
            gl: vec![0.0; m * m],
            g_ready: false,
            g_drops: 0,
            g_trace: 0.0,
            g_rank: 0,
            ew: vec![0.0; n],
            qbt: vec![0.0; n * m],
            qperm: vec![0; m],
            qnorm: vec![0.0; m],
            qrd: vec![0.0; m],
            qy: vec![0.0; n],
            c: vec![0.0; n],
            v: vec![0.0; n],
            dd: vec![0.0; n],
            x: vec![0.0; n],
            xbest: vec![0.0; n],
            nwork: vec![0.0; n],
            state: vec![0; n],
            blocked: vec![false; n],
            basis: vec![0; m.max(1)],
            lp_var: vec![0; nc],
            lp_sign: vec![0.0; nc],
            lp_l: vec![0.0; nc],
            lp_u: vec![0.0; nc],
            lp_cost: vec![0.0; nc],
            lp_y: vec![0.0; nc],
            lp_state: vec![0; nc],
            lp_skip: vec![false; nc],
            lp_ncs: 0,
            mlast: 0,
            nlast: 0,
            eq_cap: f64::INFINITY,
            factor: None,
        }
    }

    /// The structural metric of `problem` (see [`StructuralFactor`]); `None` for an invalid
    /// problem or a linear one (p = 1, which does not use it).
    pub fn structural_factor(&mut self, problem: &Problem) -> Option<StructuralFactor> {
        let x = vec![0.0; problem.n];
        if !self.valid(problem, &x) || problem.exponent == 1.0 {
            return None;
        }
        let (n, m) = (problem.n, problem.m);
        self.factor = None;
        self.setup(problem);
        self.ensure_g(problem.a, n, m);
        Some(StructuralFactor {
            n,
            m,
            g_drops: self.g_drops,
            g_trace: self.g_trace,
            g_rank: self.g_rank,
            ew: self.ew[..n].to_vec(),
            gl: self.gl[..m * m].to_vec(),
        })
    }

    /// [`Solver::solve`] with the problem's structural metric precomputed by
    /// [`Solver::structural_factor`] on the same `A`, bounds and weights (the caller's
    /// guarantee; a factor of other sizes is ignored). Bit-identical results, without forming
    /// and factoring `G` (a Gram product, a Cholesky and a pivoted QR) in the solve.
    pub fn solve_with_factor(&mut self, problem: &Problem, x: &mut [f64], factor: Option<&std::sync::Arc<StructuralFactor>>) -> Solution {
        self.factor = factor.filter(|f| f.n == problem.n && f.m == problem.m).cloned();
        let sol = self.solve_inner(problem, x);
        self.factor = None;
        sol
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// Mutable access to the options.
    pub fn options_mut(&mut self) -> &mut Options {
        &mut self.options
    }

    /// Capacity `(n, m)` this solver was created for.
    pub fn capacity(&self) -> (usize, usize) {
        (self.nmax, self.mmax)
    }

    /// The residual `A x − b` of the last solve (length = that problem's `m`). For an
    /// [`SolveStatus::Infeasible`] frame it tells which rows (coordinates) miss, and by how much.
    pub fn residual(&self) -> &[f64] {
        &self.resid_out[..self.last_m()]
    }

    /// The equality multipliers `λ` of the last solve: `∇J(x) − Aᵀλ` lies in the normal cone of
    /// the box at `x`. For an infeasible frame they belong to the effort problem with the
    /// achievable right-hand side `A x`.
    pub fn multipliers(&self) -> &[f64] {
        &self.lam[..self.last_m()]
    }

    fn last_m(&self) -> usize {
        self.mlast
    }
}

// ---------------------------------------------------------------------------------------------
// Small dense kernels (column-major A, row-major m×m work matrices).
// ---------------------------------------------------------------------------------------------

/// `out = Aᵀ y`.
#[inline]
fn at_mul(a: &[f64], m: usize, n: usize, y: &[f64], out: &mut [f64]) {
    for i in 0..n {
        let col = &a[i * m..i * m + m];
        let mut s = 0.0;
        for j in 0..m {
            s += col[j] * y[j];
        }
        out[i] = s;
    }
}

/// `r = b − A x` and `scale_j = |b_j| + Σ_i |A_ji x_i|`.
fn residual(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64], r: &mut [f64], scale: &mut [f64]) {
    r[..m].copy_from_slice(&b[..m]);
    for j in 0..m {
        scale[j] = b[j].abs();
    }
    for i in 0..n {
        let xi = x[i];
        if xi == 0.0 {
            continue;
        }
        let col = &a[i * m..i * m + m];
        for j in 0..m {
            let t = col[j] * xi;
            r[j] -= t;
            scale[j] += t.abs();
        }
    }
}

/// Lower triangle (row-major) of `H = Σ_i d_i a_i a_iᵀ`.
fn form_h(a: &[f64], m: usize, n: usize, d: &[f64], h: &mut [f64]) {
    h[..m * m].fill(0.0);
    for i in 0..n {
        let di = d[i];
        if di == 0.0 {
            continue;
        }
        let col = &a[i * m..i * m + m];
        for j in 0..m {
            let f = di * col[j];
            if f == 0.0 {
                continue;
            }
            let row = &mut h[j * m..j * m + j + 1];
            for (hk, &ak) in row.iter_mut().zip(&col[..=j]) {
                *hk += f * ak;
            }
        }
    }
}

/// In-place rank-revealing Cholesky factorisation (lower, row-major). A pivot that keeps less
/// than `DEP_TOL` of its own diagonal (a row dependent on the previous ones), or is below 1e-14 of the
/// largest diagonal, is dropped: `L_jj = ∞` with a zero column below, so [`chol_solve`] returns a
/// zero in that component (a basic solution of the singular system). Returns the number dropped.
fn cholesky(h: &mut [f64], m: usize) -> usize {
    let mut maxd = 0.0f64;
    for j in 0..m {
        maxd = maxd.max(h[j * m + j]);
    }
    let tiny = 1e-14 * maxd;
    let mut dropped = 0;
    for j in 0..m {
        let hjj = h[j * m + j];
        for k in 0..=j {
            let mut s = h[j * m + k];
            for l in 0..k {
                s -= h[j * m + l] * h[k * m + l];
            }
            if k == j {
                if s > DEP_TOL * hjj && s > tiny && s.is_finite() {
                    h[j * m + j] = s.sqrt();
                } else {
                    h[j * m + j] = f64::INFINITY;
                    dropped += 1;
                }
            } else {
                h[j * m + k] = s / h[k * m + k];
            }
        }
    }
    dropped
}

/// Column-pivoted Householder QR of the `k × m` matrix `bt` (column-major, column `j` at
/// `bt[j*k..j*k+k]`), in compact form: `R_ij = bt[j*k + i]` for `i < j`, `R_jj = rd[j]`, and the
/// Householder vector of step `j` in `bt[j*k + j..j*k + k]`. `perm[j]` is the original column at
/// position `j`. Returns the numerical rank: the factorisation stops at
/// `|R_jj| ≤ RANK_TOL · |R_00|`. Rank is decided on the factor, not on `B Bᵀ`, so directions
/// with a singular-value ratio down to `RANK_TOL` are kept.
fn qr_pivoted(bt: &mut [f64], k: usize, m: usize, perm: &mut [usize], norms: &mut [f64], rd: &mut [f64]) -> usize {
    for (j, p) in perm[..m].iter_mut().enumerate() {
        *p = j;
    }
    let mut r00 = 0.0f64;
    for j in 0..m.min(k) {
        let mut piv = j;
        let mut best = -1.0f64;
        for p in j..m {
            let nn: f64 = bt[p * k + j..p * k + k].iter().map(|v| v * v).sum();
            norms[p] = nn;
            if nn > best {
                best = nn;
                piv = p;
            }
        }
        if piv != j {
            for i in 0..k {
                bt.swap(j * k + i, piv * k + i);
            }
            perm.swap(j, piv);
        }
        let nrm = norms[piv].sqrt();
        if j == 0 {
            r00 = nrm;
        }
        if !(nrm > RANK_TOL * r00 && nrm > 0.0 && nrm.is_finite()) {
            return j;
        }
        let (left, right) = bt.split_at_mut((j + 1) * k);
        let v = &mut left[j * k + j..j * k + k];
        let alpha = if v[0] > 0.0 { -nrm } else { nrm };
        v[0] -= alpha;
        let vn2: f64 = v.iter().map(|t| t * t).sum();
        if vn2 > 0.0 {
            for q in 0..m - j - 1 {
                let col = &mut right[q * k + j..q * k + k];
                let f = 2.0 * dot(v, col) / vn2;
                for (cl, vl) in col.iter_mut().zip(v.iter()) {
                    *cl -= f * vl;
                }
            }
        }
        rd[j] = alpha;
    }
    m.min(k)
}

/// Apply the first `rank` Householder reflectors of [`qr_pivoted`] to `y` (length `k`):
/// `y ← Qᵀ y` (`transpose`) or `y ← Q y`.
fn qr_apply(bt: &[f64], k: usize, rank: usize, y: &mut [f64], transpose: bool) {
    for s in 0..rank {
        let j = if transpose { s } else { rank - 1 - s };
        let v = &bt[j * k + j..j * k + k];
        let vn2: f64 = v.iter().map(|t| t * t).sum();
        if vn2 > 0.0 {
            let yj = &mut y[j..k];
            let f = 2.0 * dot(v, yj) / vn2;
            for (yl, vl) in yj.iter_mut().zip(v.iter()) {
                *yl -= f * vl;
            }
        }
    }
}

/// Basic solution of `(B Bᵀ) d = r` from [`qr_pivoted`] of `Bᵀ`: `Rᵀ R y = Pᵀ r` on the leading
/// `rank` block, zero elsewhere.
#[allow(clippy::too_many_arguments)]
fn qr_solve(bt: &[f64], rd: &[f64], k: usize, m: usize, rank: usize, perm: &[usize], r: &[f64], d: &mut [f64], z: &mut [f64]) {
    for j in 0..rank {
        let mut s = r[perm[j]];
        for i in 0..j {
            s -= bt[j * k + i] * z[i];
        }
        z[j] = s / rd[j];
    }
    for j in (0..rank).rev() {
        let mut s = z[j];
        for q in j + 1..rank {
            s -= bt[q * k + j] * z[q];
        }
        z[j] = s / rd[j];
    }
    d[..m].fill(0.0);
    for j in 0..rank {
        d[perm[j]] = z[j];
    }
}

/// Solve `L Lᵀ x = rhs` in place.
fn chol_solve(l: &[f64], m: usize, x: &mut [f64]) {
    for j in 0..m {
        let mut s = x[j];
        for k in 0..j {
            s -= l[j * m + k] * x[k];
        }
        x[j] = s / l[j * m + j];
    }
    for j in (0..m).rev() {
        let mut s = x[j];
        for k in j + 1..m {
            s -= l[k * m + j] * x[k];
        }
        x[j] = s / l[j * m + j];
    }
}

#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

#[inline]
fn col_norm(a: &[f64], m: usize, i: usize) -> f64 {
    a[i * m..i * m + m].iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Least squares `min ||A_cols z − rhs||` by Householder QR. On success the first `cols.len()`
/// entries of `rhs` hold `z`. Returns false when the columns are (numerically) dependent.
fn ls_qr(a: &[f64], m: usize, cols: &[usize], qr: &mut [f64], rdiag: &mut [f64], rhs: &mut [f64]) -> bool {
    let k = cols.len();
    let mut cmax = 0.0f64;
    for (jj, &i) in cols.iter().enumerate() {
        qr[jj * m..jj * m + m].copy_from_slice(&a[i * m..i * m + m]);
        cmax = cmax.max(col_norm(a, m, i));
    }
    if k > m {
        return false;
    }
    for j in 0..k {
        let (left, right) = qr.split_at_mut((j + 1) * m);
        let v = &mut left[j * m + j..j * m + m];
        let norm = v.iter().map(|t| t * t).sum::<f64>().sqrt();
        if !(norm > 1e-12 * cmax) {
            return false;
        }
        let alpha = if v[0] > 0.0 { -norm } else { norm };
        v[0] -= alpha;
        let vn2: f64 = v.iter().map(|t| t * t).sum();
        for jj in 0..k - j - 1 {
            let cj = &mut right[jj * m + j..jj * m + m];
            let f = 2.0 * dot(v, cj) / vn2;
            for (cl, vl) in cj.iter_mut().zip(v.iter()) {
                *cl -= f * vl;
            }
        }
        let rj = &mut rhs[j..m];
        let f = 2.0 * dot(v, rj) / vn2;
        for (cl, vl) in rj.iter_mut().zip(v.iter()) {
            *cl -= f * vl;
        }
        rdiag[j] = alpha;
    }
    for j in (0..k).rev() {
        let mut s = rhs[j];
        for jj in j + 1..k {
            s -= qr[jj * m + j] * rhs[jj];
        }
        rhs[j] = s / rdiag[j];
    }
    true
}

/// Whether every row meets the tolerance `tol · (s_j + 1e-3 max s)`, capped at `cap` (but never
/// below the rounding level of the row).
fn rows_converged(r: &[f64], scale: &[f64], m: usize, tol: f64, cap: f64) -> bool {
    let smax = scale[..m].iter().fold(0.0f64, |a, &b| a.max(b));
    (0..m).all(|j| {
        let t = (tol * (scale[j] + 1e-3 * smax)).min(cap).max(64.0 * f64::EPSILON * scale[j]);
        r[j].abs() <= t
    })
}

/// Relative residual measure used for progress tracking.
fn rows_measure(r: &[f64], scale: &[f64], m: usize) -> f64 {
    let smax = scale[..m].iter().fold(0.0f64, |a, &b| a.max(b));
    let mut worst = 0.0f64;
    for j in 0..m {
        let d = scale[j] + 1e-3 * smax;
        let v = if d > 0.0 {
            r[j].abs() / d
        } else if r[j] == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        worst = worst.max(v);
    }
    worst
}

/// Iterations without halving the residual before a dual Newton run is declared stalled.
const STALL_WINDOW: usize = 20;
/// Maximum function evaluations of one line search.
const LS_MAX: usize = 100;

impl Solver {
    /// Solve one frame. `x` (length `problem.n`) is the warm start on entry (typically the
    /// previous frame's solution) and the solution on exit. Never allocates, never panics on
    /// finite or non-finite data, and never writes NaN into `x`.
    pub fn solve(&mut self, problem: &Problem, x: &mut [f64]) -> Solution {
        self.factor = None;
        self.solve_inner(problem, x)
    }

    fn solve_inner(&mut self, problem: &Problem, x: &mut [f64]) -> Solution {
        if !self.valid(problem, x) {
            self.mlast = 0;
            return Solution {
                status: SolveStatus::InvalidInput,
                iterations: 0,
                objective: 0.0,
                max_equality_residual: f64::INFINITY,
                max_bound_violation: f64::INFINITY,
                used_least_squares: false,
            };
        }
        let (n, m, a) = (problem.n, problem.m, problem.a);
        self.mlast = m;
        self.nlast = n;
        self.setup(problem);
        let opts = self.options;
        let warm = opts.warm_start && x.iter().all(|v| v.is_finite()) && x.iter().any(|&v| v != 0.0);
        let mut iters = 0usize;
        let mut used_ls = false;
        self.lam[..m].fill(0.0);

        let status = if self.vars.kind == Kind::Lp {
            self.solve_lp_frame(a, n, m, &mut iters, &mut used_ls)
        } else {
            for i in 0..n {
                let x0 = if warm { x[i] } else { 0.0 };
                self.x[i] = x0.clamp(self.vars.lo[i], self.vars.hi[i]);
            }
            self.init_dual(a, n, m, warm);
            match self.newton(a, n, m, opts.max_iterations, &mut iters) {
                Outcome::Converged => SolveStatus::Optimal,
                _ => {
                    used_ls = true;
                    self.least_squares_branch(a, n, m, &mut iters, false)
                }
            }
        };

        // Report against the caller's data (the least-squares branch may have changed b/bounds).
        for i in 0..n {
            let v = self.x[i];
            x[i] = if v.is_finite() { v } else { 0.0f64.clamp(problem.lower[i], problem.upper[i]) };
        }
        // `self.r = b − A x` is current for the returned x unless b was replaced (least-squares
        // branch) or x was restored/sanitised.
        if used_ls || self.vars.kind == Kind::Lp || self.x[..n] != x[..n] {
            residual(a, m, n, problem.b, x, &mut self.r, &mut self.scale);
        }
        let mut max_eq = 0.0f64;
        for j in 0..m {
            self.resid_out[j] = -self.r[j];
            max_eq = max_eq.max(self.r[j].abs());
        }
        for v in self.lam[..m].iter_mut() {
            if !v.is_finite() {
                *v = 0.0;
            }
        }
        let mut viol = 0.0f64;
        for i in 0..n {
            viol = viol.max(problem.lower[i] - x[i]).max(x[i] - problem.upper[i]);
        }
        Solution {
            status,
            iterations: iters,
            objective: self.vars.effort(n, x),
            max_equality_residual: max_eq,
            max_bound_violation: viol,
            used_least_squares: used_ls,
        }
    }

    fn valid(&self, p: &Problem, x: &[f64]) -> bool {
        let (n, m) = (p.n, p.m);
        if n > self.nmax || m > self.mmax {
            return false;
        }
        if p.a.len() != m * n || p.b.len() != m || p.lower.len() != n || p.upper.len() != n {
            return false;
        }
        if x.len() != n {
            return false;
        }
        if !(p.exponent.is_finite() && p.exponent >= 1.0) {
            return false;
        }
        // Σ v·0 is NaN iff some entry is ±∞ or NaN (and it vectorises, unlike `all`).
        let probe = |s: &[f64]| s.iter().fold(0.0f64, |acc, &v| acc + v * 0.0);
        if probe(p.a).is_nan() || probe(p.b).is_nan() {
            return false;
        }
        for i in 0..n {
            let (lo, hi) = (p.lower[i], p.upper[i]);
            if lo.is_nan() || hi.is_nan() || lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
                return false;
            }
        }
        if let Some(w) = p.weights {
            if w.len() != n || !w.iter().all(|&v| v.is_finite() && v > 0.0) {
                return false;
            }
        }
        true
    }

    fn setup(&mut self, p: &Problem) {
        let e = p.exponent;
        let vars = &mut self.vars;
        vars.kind = if e == 1.0 {
            Kind::Lp
        } else if e == 2.0 {
            Kind::P2
        } else if e == 3.0 {
            Kind::P3
        } else {
            Kind::General
        };
        vars.p = e;
        vars.q = if e > 1.0 { 1.0 / (e - 1.0) } else { 0.0 };
        vars.floor = 1e-12;
        for i in 0..p.n {
            let w = p.weights.map_or(1.0, |w| w[i]);
            vars.w[i] = w;
            vars.lo[i] = p.lower[i];
            vars.hi[i] = p.upper[i];
            vars.k[i] = match vars.kind {
                Kind::P2 => 0.5 / w,
                Kind::P3 => 1.0 / (3.0 * w),
                _ => 1.0 / (e * w),
            };
            vars.e[i] = if e > 1.0 { 1.0 / (e * (e - 1.0) * w) } else { 0.0 };
            vars.thresholds(i);
        }
        self.b[..p.m].copy_from_slice(p.b);
        self.g_ready = false;
        self.eq_cap = f64::INFINITY;
    }

    /// Floor for |x| in 1/f'' (p > 2), relative to the current iterate.
    fn update_floor(&mut self, n: usize) {
        let xm = self.x[..n].iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        self.vars.floor = (1e-9 * xm).max(1e-15);
    }

    /// The structural metric `G = Σ_{i not fixed} a_i a_iᵀ / (2 w_i)` and its factor (formed at
    /// most once per solve and bound set).
    fn ensure_g(&mut self, a: &[f64], n: usize, m: usize) {
        if self.g_ready {
            return;
        }
        // The caller's factor of this problem (valid while the bounds are the problem's: a
        // bound change drops it, see `least_squares_branch`).
        if let Some(f) = self.factor.take() {
            self.ew[..n].copy_from_slice(&f.ew);
            self.gl[..m * m].copy_from_slice(&f.gl);
            self.g_drops = f.g_drops;
            self.g_trace = f.g_trace;
            self.g_rank = f.g_rank;
            self.g_ready = true;
            return;
        }
        for i in 0..n {
            self.ew[i] = if self.vars.lo[i] < self.vars.hi[i] { 0.5 / self.vars.w[i] } else { 0.0 };
        }
        form_h(a, m, n, &self.ew, &mut self.g);
        self.g_trace = (0..m).map(|j| self.g[j * m + j]).sum();
        self.gl[..m * m].copy_from_slice(&self.g[..m * m]);
        self.g_drops = cholesky(&mut self.gl, m);
        let k = self.load_factor(a, n, m, 0.0, 1.0);
        self.g_rank = qr_pivoted(&mut self.qbt, k, m, &mut self.qperm, &mut self.qnorm, &mut self.qrd);
        self.g_ready = true;
    }

    /// Rows `sqrt(ω_i) a_iᵀ` of `Bᵀ` into `qbt` for `ω_i = α D_i + β e_i > 0`; returns the
    /// number of rows.
    fn load_factor(&mut self, a: &[f64], n: usize, m: usize, alpha: f64, beta: f64) -> usize {
        let k = (0..n).filter(|&i| alpha * self.dd[i] + beta * self.ew[i] > 0.0).count();
        let mut row = 0;
        for i in 0..n {
            let om = alpha * self.dd[i] + beta * self.ew[i];
            if om > 0.0 {
                let s = om.sqrt();
                for j in 0..m {
                    self.qbt[j * k + row] = s * a[i * m + j];
                }
                row += 1;
            }
        }
        k
    }

    /// Initial multipliers. Warm: one SQP step linearised at `self.x` on its free variables (exact
    /// for an unchanged problem); falls back to the cold start when its free variables do not
    /// span what the whole problem spans. Cold: the minimum-norm unconstrained solution
    /// `λ = G⁻¹ (b − A x_fixed)` (the exact all-free SQP step for p = 2), then for p ≠ 2 one
    /// all-free SQP step at that point projected on the box.
    fn init_dual(&mut self, a: &[f64], n: usize, m: usize, warm: bool) {
        if m == 0 {
            return;
        }
        if warm && self.sqp_init(a, n, m, false) {
            return;
        }
        self.ensure_g(a, n, m);
        self.lam[..m].copy_from_slice(&self.b[..m]);
        for i in 0..n {
            if self.vars.lo[i] == self.vars.hi[i] {
                let xi = self.vars.lo[i];
                for j in 0..m {
                    self.lam[j] -= a[i * m + j] * xi;
                }
            }
        }
        chol_solve(&self.gl, m, &mut self.lam);
        if !self.lam[..m].iter().all(|v| v.is_finite()) {
            self.lam[..m].fill(0.0);
        }
        if self.vars.kind == Kind::P2 {
            return;
        }
        at_mul(a, m, n, &self.lam, &mut self.c);
        for i in 0..n {
            let (lo, hi) = (self.vars.lo[i], self.vars.hi[i]);
            self.x[i] = if lo < hi { (self.c[i] * self.ew[i]).clamp(lo, hi) } else { lo };
        }
        self.sqp_init(a, n, m, true);
    }

    /// λ from `(A D Aᵀ) λ = b − A x + A D ∇J(x)`, D = 1/J'' on the free variables (all
    /// non-fixed ones when `all_free`). Returns false (λ untouched) if, in the warm mode, the
    /// free variables span less than the problem, or the result is not finite.
    fn sqp_init(&mut self, a: &[f64], n: usize, m: usize, all_free: bool) -> bool {
        self.update_floor(n);
        let vars = &self.vars;
        for i in 0..n {
            let (lo, hi, xi) = (vars.lo[i], vars.hi[i], self.x[i]);
            let free = if all_free { lo < hi } else { lo < xi && xi < hi };
            if free {
                let d = vars.inv_second(i, xi);
                self.dd[i] = d;
                self.nwork[i] = d * vars.deriv(i, xi);
            } else {
                self.dd[i] = 0.0;
                self.nwork[i] = 0.0;
            }
        }
        // rhs = b − A (x − D∇J) in one pass.
        for i in 0..n {
            self.nwork[i] = self.x[i] - self.nwork[i];
        }
        residual(a, m, n, &self.b, &self.nwork, &mut self.mwork, &mut self.scale);
        form_h(a, m, n, &self.dd, &mut self.h);
        let drops = cholesky(&mut self.h, m);
        if !all_free && drops > 0 {
            self.ensure_g(a, n, m);
            if drops > self.g_drops {
                return false;
            }
        }
        chol_solve(&self.h, m, &mut self.mwork);
        if !self.mwork[..m].iter().all(|v| v.is_finite()) {
            return false;
        }
        self.lam[..m].copy_from_slice(&self.mwork[..m]);
        true
    }

    /// `c = Aᵀλ`, `x = x(c)`, `r = b − A x`.
    fn refresh(&mut self, a: &[f64], n: usize, m: usize) {
        at_mul(a, m, n, &self.lam, &mut self.c);
        for i in 0..n {
            self.x[i] = self.vars.x_of(i, self.c[i]);
        }
        residual(a, m, n, &self.b, &self.x, &mut self.r, &mut self.scale);
    }

    fn converged(&self, m: usize) -> bool {
        rows_converged(&self.r, &self.scale, m, self.options.tolerance, self.eq_cap)
    }

    /// Dual Newton iterations from the current `self.lam`. On exit `self.x = x(λ)` and
    /// `self.r = b − A x`.
    fn newton(&mut self, a: &[f64], n: usize, m: usize, budget: usize, iters: &mut usize) -> Outcome {
        self.refresh(a, n, m);
        let mut best = rows_measure(&self.r, &self.scale, m);
        let mut since_best = 0usize;
        for _ in 0..budget {
            if self.converged(m) {
                return Outcome::Converged;
            }
            *iters += 1;
            self.update_floor(n);
            for i in 0..n {
                self.dd[i] = self.vars.xd_of(i, self.c[i]).1;
            }
            form_h(a, m, n, &self.dd, &mut self.h);
            self.mm2[..m * m].copy_from_slice(&self.h[..m * m]);
            let drops = cholesky(&mut self.h, m);
            if drops == 0 {
                self.dir[..m].copy_from_slice(&self.r[..m]);
                chol_solve(&self.h, m, &mut self.dir);
            } else {
                // Dependent or weak directions: decide the rank on the factor (A D^{1/2})ᵀ by a
                // pivoted QR. If the free variables span less than the problem (directions only
                // clamped variables reach), add a small multiple of the structural metric;
                // directions outside range(A) stay dropped.
                self.ensure_g(a, n, m);
                let mut k = self.load_factor(a, n, m, 1.0, 0.0);
                let mut rank = qr_pivoted(&mut self.qbt, k, m, &mut self.qperm, &mut self.qnorm, &mut self.qrd);
                if rank < self.g_rank {
                    let tr: f64 = (0..m).map(|j| self.mm2[j * m + j]).sum();
                    let mut mu = if tr > 0.0 && self.g_trace > 0.0 { REG * tr / self.g_trace } else { 1.0 };
                    // Grow the regularisation until it restores the structural rank (a weak
                    // direction can stay below the rank tolerance at the smallest weight).
                    for _ in 0..4 {
                        k = self.load_factor(a, n, m, 1.0, mu);
                        rank = qr_pivoted(&mut self.qbt, k, m, &mut self.qperm, &mut self.qnorm, &mut self.qrd);
                        if rank >= self.g_rank {
                            break;
                        }
                        mu *= 1e3;
                    }
                }
                qr_solve(&self.qbt, &self.qrd, k, m, rank, &self.qperm, &self.r, &mut self.dir, &mut self.mwork);
            }
            let mut g0 = dot(&self.dir[..m], &self.r[..m]);
            if !(g0.is_finite() && g0 > 0.0) {
                self.dir[..m].copy_from_slice(&self.r[..m]);
                g0 = dot(&self.r[..m], &self.r[..m]);
            }
            if !(g0 > 0.0) {
                return Outcome::Stalled;
            }
            at_mul(a, m, n, &self.dir, &mut self.v);
            // Close to convergence the residual of x(λ) is limited by rounding in c = Aᵀλ; a
            // primal Newton correction x + D Aᵀd on the free variables removes that floor.
            if rows_measure(&self.r, &self.scale, m) <= 1e-5 && self.polish(a, n, m) {
                return Outcome::Converged;
            }
            if self.certifies_infeasible(n, g0) {
                return Outcome::Infeasible;
            }
            let t = match self.line_search(n, g0) {
                Step::Length(t) => t,
                Step::Unbounded => return Outcome::Infeasible,
            };
            self.lam_prev[..m].copy_from_slice(&self.lam[..m]);
            for j in 0..m {
                self.lam[j] += t * self.dir[j];
            }
            if !self.lam[..m].iter().all(|v| v.is_finite()) {
                self.lam[..m].copy_from_slice(&self.lam_prev[..m]);
                self.refresh(a, n, m);
                return Outcome::Stalled;
            }
            self.refresh(a, n, m);
            if !self.c[..n].iter().all(|v| v.is_finite()) || !self.r[..m].iter().all(|v| v.is_finite()) {
                self.lam[..m].copy_from_slice(&self.lam_prev[..m]);
                self.refresh(a, n, m);
                return Outcome::Stalled;
            }
            let meas = rows_measure(&self.r, &self.scale, m);
            if meas < 0.5 * best {
                best = meas;
                since_best = 0;
            } else {
                since_best += 1;
                if since_best >= STALL_WINDOW {
                    return Outcome::Stalled;
                }
            }
        }
        if self.converged(m) {
            Outcome::Converged
        } else {
            Outcome::MaxIterations
        }
    }

    /// Try `x' = x + D ∘ (Aᵀd)`, `λ' = λ + d` (the Newton step taken in the primal variables).
    /// Accepted (returns true) when `x'` stays strictly inside the box on the free variables,
    /// keeps stationarity to 1e-10 and meets the tolerance; otherwise nothing changes.
    fn polish(&mut self, a: &[f64], n: usize, m: usize) -> bool {
        for i in 0..n {
            let d = self.dd[i];
            let xi = self.x[i];
            self.nwork[i] = xi;
            if d > 0.0 {
                let xn = xi + d * self.v[i];
                if !(xn > self.vars.lo[i] && xn < self.vars.hi[i]) {
                    return false;
                }
                // Stationarity at x' against c' = c + v (second-order error for p ≠ 2).
                let cn = self.c[i] + self.v[i];
                let g = self.vars.deriv(i, xn);
                if (g - cn).abs() > 1e-10 * (g.abs() + cn.abs()) {
                    return false;
                }
                self.nwork[i] = xn;
            }
        }
        residual(a, m, n, &self.b, &self.nwork, &mut self.mwork, &mut self.mwork2);
        if !rows_converged(&self.mwork, &self.mwork2, m, self.options.tolerance, self.eq_cap) {
            return false;
        }
        self.x[..n].copy_from_slice(&self.nwork[..n]);
        self.r[..m].copy_from_slice(&self.mwork[..m]);
        self.scale[..m].copy_from_slice(&self.mwork2[..m]);
        for j in 0..m {
            self.lam[j] += self.dir[j];
        }
        true
    }

    /// Farkas test along the Newton direction: `lim_{t→∞} φ'(t) = dᵀb − Σ_i σ_i(v_i) > 0`
    /// (σ_i the support function of the box) proves that no x in the box meets `A x = b`.
    fn certifies_infeasible(&self, n: usize, g0: f64) -> bool {
        let (mut s, mut noise) = (0.0, 0.0);
        for i in 0..n {
            let vi = self.v[i];
            if vi == 0.0 {
                continue;
            }
            let xinf = if vi > 0.0 { self.vars.hi[i] } else { self.vars.lo[i] };
            if !xinf.is_finite() {
                return false;
            }
            s += vi * (xinf - self.x[i]);
            noise += (vi * xinf).abs() + (vi * self.x[i]).abs();
        }
        let lim = g0 - s;
        lim > 1e-9 * g0.max(0.0) + 64.0 * f64::EPSILON * noise
    }

    /// φ'(t), -φ''(t), the rounding noise of φ'(t), and whether a moving variable is free.
    #[inline]
    fn ls_eval(&self, n: usize, t: f64, g0: f64) -> (f64, f64, f64, bool) {
        let (mut s, mut h, mut noise, mut any_free) = (0.0, 0.0, 0.0, false);
        for i in 0..n {
            let vi = self.v[i];
            if vi == 0.0 {
                continue;
            }
            let ct = self.c[i] + t * vi;
            let (xt, dt) = self.vars.xd_of(i, ct);
            s += vi * (xt - self.x[i]);
            h += vi * vi * dt;
            noise += (vi * xt).abs() + (vi * self.x[i]).abs();
            if ct > self.vars.clo[i] && ct < self.vars.chi[i] {
                any_free = true;
            }
        }
        (g0 - s, h, 4.0 * f64::EPSILON * noise, any_free)
    }

    /// Smallest breakpoint `≥ t` where a saturated, moving variable becomes free.
    fn next_break(&self, n: usize, t: f64) -> Option<f64> {
        let mut best = f64::INFINITY;
        for i in 0..n {
            let vi = self.v[i];
            if vi == 0.0 || self.vars.lo[i] == self.vars.hi[i] {
                continue;
            }
            let ct = self.c[i] + t * vi;
            let tb = if vi > 0.0 && ct <= self.vars.clo[i] {
                (self.vars.clo[i] - self.c[i]) / vi
            } else if vi < 0.0 && ct >= self.vars.chi[i] {
                (self.vars.chi[i] - self.c[i]) / vi
            } else {
                continue;
            };
            if tb.is_finite() && tb >= t && tb < best {
                best = tb;
            }
        }
        if best.is_finite() {
            Some(best)
        } else {
            None
        }
    }

    /// Exact line search: the root of the non-increasing φ'(t) = dᵀ(b − A x(λ + t d)).
    fn line_search(&self, n: usize, g0: f64) -> Step {
        let (mut tl, mut gl) = (0.0f64, g0);
        let (mut tr, mut gr) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut t = 1.0f64;
        let mut same_side = 0i32;
        for _ in 0..LS_MAX {
            let (g, h, noise, any_free) = self.ls_eval(n, t, g0);
            if g.abs() <= (1e-13 * g0).max(noise) {
                return Step::Length(t);
            }
            if g > 0.0 {
                tl = t;
                gl = g;
                same_side = if same_side >= 0 { same_side + 1 } else { 1 };
            } else {
                tr = t;
                gr = g;
                same_side = if same_side <= 0 { same_side - 1 } else { -1 };
            }
            let newton = if h > 0.0 { t + g / h } else { f64::NAN };
            let tn;
            if tr.is_finite() {
                if tr - tl <= 1e-15 * tr {
                    break;
                }
                if newton > tl && newton < tr && same_side.abs() < 3 {
                    tn = newton;
                } else {
                    let sec = tl + (tr - tl) * gl / (gl - gr);
                    tn = if sec > tl && sec < tr && same_side.abs() < 4 { sec } else { 0.5 * (tl + tr) };
                    if same_side.abs() >= 4 {
                        same_side = 0;
                    }
                }
            } else if newton > t {
                tn = newton;
            } else if any_free {
                tn = 2.0 * t;
            } else {
                match self.next_break(n, t) {
                    Some(tb) => tn = tb * (1.0 + 1e-12) + f64::MIN_POSITIVE,
                    None => return Step::Unbounded,
                }
            }
            if !(tn < 1e200) {
                return Step::Unbounded;
            }
            t = tn;
        }
        Step::Length(if tl > 0.0 { tl } else { 0.5 * tr.min(1.0) })
    }

    // -----------------------------------------------------------------------------------------
    // Bounded least squares (Stark–Parker) and the lexicographic second stage.
    // -----------------------------------------------------------------------------------------

    /// `min ||A x − b||²` over the box, starting from `self.x`. On exit `self.x` is the
    /// least-squares point, `self.r = b − A x`, `self.state` the final variable states.
    fn bvls(&mut self, a: &[f64], n: usize, m: usize, iters: &mut usize) {
        for i in 0..n {
            let (lo, hi, xi) = (self.vars.lo[i], self.vars.hi[i], self.x[i]);
            self.blocked[i] = false;
            let (st, val) = if lo == hi {
                (AT_LO, lo)
            } else if lo.is_finite() && hi.is_finite() {
                if xi - lo <= hi - xi {
                    (AT_LO, lo)
                } else {
                    (AT_HI, hi)
                }
            } else if lo.is_finite() {
                (AT_LO, lo)
            } else if hi.is_finite() {
                (AT_HI, hi)
            } else {
                (NB_FREE, if xi.is_finite() { xi } else { 0.0 })
            };
            self.state[i] = st;
            self.x[i] = val;
        }
        let mut nb = 0usize;
        let budget = self.options.max_iterations.max(3 * (n + m) + 10);
        let (mut best_rn, mut stale) = (f64::INFINITY, 0usize);
        for _ in 0..budget {
            residual(a, m, n, &self.b, &self.x, &mut self.r, &mut self.scale);
            if self.converged(m) || nb >= m {
                break;
            }
            let rn = dot(&self.r[..m], &self.r[..m]).sqrt();
            // No decrease of ||r|| for a while: at the optimum up to rounding.
            if rn < best_rn * (1.0 - 1e-12) {
                best_rn = rn;
                stale = 0;
            } else {
                stale += 1;
                if stale > 2 * m + 4 {
                    break;
                }
            }
            // Pricing threshold above the rounding noise of r = b − A x.
            let noise = 64.0 * f64::EPSILON * dot(&self.scale[..m], &self.scale[..m]).sqrt();
            let thresh = 1e-11 * rn + noise;
            at_mul(a, m, n, &self.r, &mut self.c);
            let mut enter = usize::MAX;
            let mut best = 0.0f64;
            for i in 0..n {
                if self.blocked[i] || self.vars.lo[i] == self.vars.hi[i] {
                    continue;
                }
                let g = self.c[i];
                let viol = match self.state[i] {
                    AT_LO => g,
                    AT_HI => -g,
                    NB_FREE => g.abs(),
                    _ => continue,
                };
                let cn = col_norm(a, m, i);
                if cn == 0.0 {
                    continue;
                }
                let score = viol / cn;
                if score > thresh && score > best {
                    best = score;
                    enter = i;
                }
            }
            if enter == usize::MAX {
                break;
            }
            *iters += 1;
            self.basis[nb] = enter;
            let entered_from = self.state[enter];
            self.state[enter] = BASIC;
            nb += 1;
            let mut moved = false;
            for _inner in 0..=m {
                // target = b − Σ_nonbasic a_i x_i
                self.mwork[..m].copy_from_slice(&self.b[..m]);
                for i in 0..n {
                    if self.state[i] != BASIC && self.x[i] != 0.0 {
                        let xi = self.x[i];
                        for j in 0..m {
                            self.mwork[j] -= a[i * m + j] * xi;
                        }
                    }
                }
                if !ls_qr(a, m, &self.basis[..nb], &mut self.mm2, &mut self.rdiag, &mut self.mwork) {
                    // Dependent: undo the last entry.
                    nb -= 1;
                    let i = self.basis[nb];
                    self.state[i] = if i == enter { entered_from } else { AT_LO };
                    self.blocked[i] = true;
                    break;
                }
                let mut alpha = 1.0f64;
                let mut leave = usize::MAX;
                for k in 0..nb {
                    let i = self.basis[k];
                    let (z, xi) = (self.mwork[k], self.x[i]);
                    let ak = if z < self.vars.lo[i] {
                        (self.vars.lo[i] - xi) / (z - xi)
                    } else if z > self.vars.hi[i] {
                        (self.vars.hi[i] - xi) / (z - xi)
                    } else {
                        continue;
                    };
                    let ak = if ak.is_finite() { ak.max(0.0) } else { 0.0 };
                    if ak < alpha {
                        alpha = ak;
                        leave = k;
                    }
                }
                if leave == usize::MAX {
                    for k in 0..nb {
                        self.x[self.basis[k]] = self.mwork[k];
                    }
                    moved = true;
                    break;
                }
                if alpha > 0.0 {
                    moved = true;
                }
                for k in 0..nb {
                    let i = self.basis[k];
                    let xi = self.x[i] + alpha * (self.mwork[k] - self.x[i]);
                    self.x[i] = xi.clamp(self.vars.lo[i], self.vars.hi[i]);
                }
                // Remove the blocking variable (and any other basic variable now at a bound
                // it was heading past).
                let mut k = 0;
                while k < nb {
                    let i = self.basis[k];
                    let z = self.mwork[k];
                    let hit_lo = z < self.vars.lo[i] && self.x[i] <= self.vars.lo[i];
                    let hit_hi = z > self.vars.hi[i] && self.x[i] >= self.vars.hi[i];
                    let is_leave = k == leave;
                    if is_leave || hit_lo || hit_hi {
                        if is_leave {
                            leave = usize::MAX;
                        }
                        if z < self.vars.lo[i] {
                            self.x[i] = self.vars.lo[i];
                            self.state[i] = AT_LO;
                        } else {
                            self.x[i] = self.vars.hi[i];
                            self.state[i] = AT_HI;
                        }
                        if i == enter && alpha == 0.0 {
                            self.blocked[i] = true;
                        }
                        nb -= 1;
                        self.basis[k] = self.basis[nb];
                        self.mwork[k] = self.mwork[nb];
                        if leave == nb {
                            leave = k;
                        }
                    } else {
                        k += 1;
                    }
                }
            }
            if moved {
                for i in 0..n {
                    if i != enter || self.state[i] == BASIC {
                        self.blocked[i] = false;
                    }
                }
            }
        }
        residual(a, m, n, &self.b, &self.x, &mut self.r, &mut self.scale);
    }

    /// Infeasible or stalled frame: bounded least squares, then the exact effort problem with
    /// the achievable right-hand side. `lp` selects the simplex for the second stage.
    fn least_squares_branch(&mut self, a: &[f64], n: usize, m: usize, iters: &mut usize, lp: bool) -> SolveStatus {
        self.bvls(a, n, m, iters);
        let feasible = self.converged(m);
        self.xbest[..n].copy_from_slice(&self.x[..n]);
        if !feasible {
            at_mul(a, m, n, &self.r, &mut self.c);
            let rn = dot(&self.r[..m], &self.r[..m]).sqrt();
            for i in 0..n {
                let (lo, hi) = (self.vars.lo[i], self.vars.hi[i]);
                if lo == hi {
                    continue;
                }
                let g = self.c[i];
                let tol = 1e-9 * col_norm(a, m, i) * rn;
                let fix = (self.x[i] == lo && g < -tol) || (self.x[i] == hi && g > tol);
                if fix {
                    self.vars.lo[i] = self.x[i];
                    self.vars.hi[i] = self.x[i];
                    self.vars.thresholds(i);
                    self.g_ready = false;
                    self.factor = None;
                }
            }
            // Keep the miss of the effort stage far below the least-squares residual, so the
            // least-squares optimality survives it.
            self.eq_cap = 1e-6 * self.r[..m].iter().fold(0.0f64, |s, v| s.max(v.abs()));
            // Achievable right-hand side b* = A x_ls.
            self.b[..m].fill(0.0);
            for i in 0..n {
                let xi = self.x[i];
                if xi != 0.0 {
                    for j in 0..m {
                        self.b[j] += a[i * m + j] * xi;
                    }
                }
            }
        }
        let done = if lp {
            self.lp(a, n, m, iters) == LpOutcome::Optimal
        } else {
            // The least-squares point is a poor effort warm start for the dual (its unbounded
            // variables are arbitrary): start the dual cold; if it fails (weakly spanned
            // directions), fall back to the primal active-set method from x_ls, which is
            // feasible for this stage.
            self.init_dual(a, n, m, false);
            self.newton(a, n, m, self.options.max_iterations, iters) == Outcome::Converged || {
                self.x[..n].copy_from_slice(&self.xbest[..n]);
                self.primal_active_set(a, n, m, iters)
            }
        };
        if done {
            if feasible {
                SolveStatus::Optimal
            } else {
                SolveStatus::Infeasible
            }
        } else {
            if lp {
                self.x[..n].copy_from_slice(&self.xbest[..n]);
            }
            SolveStatus::MaxIterations
        }
    }

    /// Primal active-set method for the effort problem from a point `self.x` that meets the
    /// bounds and `A x = self.b`: Newton steps in the null space of the free columns (weighted
    /// least squares for the multipliers through the pivoted QR of `(A_F D^{1/2})ᵀ`), a ratio
    /// test against the bounds, and release of the bound with the most negative multiplier.
    /// Every iterate stays feasible and the effort never increases. Returns true at a KKT point
    /// (`self.lam` then holds the multipliers).
    fn primal_active_set(&mut self, a: &[f64], n: usize, m: usize, iters: &mut usize) -> bool {
        for i in 0..n {
            let (lo, hi, xi) = (self.vars.lo[i], self.vars.hi[i], self.x[i]);
            self.state[i] = if lo == hi || xi <= lo {
                AT_LO
            } else if xi >= hi {
                AT_HI
            } else {
                BASIC
            };
        }
        let budget = self.options.max_iterations.max(4 * n + 20);
        for _ in 0..budget {
            *iters += 1;
            self.update_floor(n);
            let mut any_free = false;
            for i in 0..n {
                let xi = self.x[i];
                self.nwork[i] = self.vars.deriv(i, xi);
                self.dd[i] = if self.state[i] == BASIC { self.vars.inv_second(i, xi) } else { 0.0 };
                any_free |= self.dd[i] > 0.0;
            }
            // Restore A x = b (rounding drift) by the minimum-D⁻¹-norm correction, then
            // μ = argmin ||D^{1/2}(∇J − Aᵀμ)|| and the null-space step δ = −D^{1/2} e from the
            // orthogonal residual e (Householder QR of (A_F D^{1/2})ᵀ, not normal equations).
            self.lam[..m].fill(0.0);
            self.v[..n].fill(0.0);
            if any_free && m > 0 {
                let k = self.load_factor(a, n, m, 1.0, 0.0);
                let rank = qr_pivoted(&mut self.qbt, k, m, &mut self.qperm, &mut self.qnorm, &mut self.qrd);
                residual(a, m, n, &self.b, &self.x, &mut self.r, &mut self.scale);
                if !self.converged(m) {
                    // w = Q [R⁻ᵀ Pᵀ r; 0], Δx = D^{1/2} w.
                    self.qy[..k].fill(0.0);
                    for j in 0..rank {
                        let mut t = self.r[self.qperm[j]];
                        for i in 0..j {
                            t -= self.qbt[j * k + i] * self.qy[i];
                        }
                        self.qy[j] = t / self.qrd[j];
                    }
                    qr_apply(&self.qbt, k, rank, &mut self.qy, false);
                    let mut row = 0;
                    for i in 0..n {
                        if self.dd[i] > 0.0 {
                            let xn = self.x[i] + self.dd[i].sqrt() * self.qy[row];
                            self.x[i] = xn.clamp(self.vars.lo[i], self.vars.hi[i]);
                            self.nwork[i] = self.vars.deriv(i, self.x[i]);
                            row += 1;
                        }
                    }
                }
                let mut row = 0;
                for i in 0..n {
                    if self.dd[i] > 0.0 {
                        self.qy[row] = self.dd[i].sqrt() * self.nwork[i];
                        row += 1;
                    }
                }
                qr_apply(&self.qbt, k, rank, &mut self.qy, true);
                // μ from R μ' = (Qᵀy)[..rank].
                for j in (0..rank).rev() {
                    let mut t = self.qy[j];
                    for q in j + 1..rank {
                        t -= self.qbt[q * k + j] * self.mwork[q];
                    }
                    self.mwork[j] = t / self.qrd[j];
                }
                for j in 0..rank {
                    self.lam[self.qperm[j]] = self.mwork[j];
                }
                self.qy[..rank].fill(0.0);
                qr_apply(&self.qbt, k, rank, &mut self.qy, false);
                let mut row = 0;
                for i in 0..n {
                    if self.dd[i] > 0.0 {
                        self.v[i] = -self.dd[i].sqrt() * self.qy[row];
                        row += 1;
                    }
                }
            }
            at_mul(a, m, n, &self.lam, &mut self.c);
            // Stationarity measure of the free variables.
            let (mut stat, mut step) = (0.0f64, 0.0f64);
            for i in 0..n {
                let z = self.nwork[i] - self.c[i];
                if self.dd[i] > 0.0 {
                    stat = stat.max(z.abs() / (self.nwork[i].abs() + self.c[i].abs() + f64::MIN_POSITIVE));
                    step = step.max(self.v[i].abs());
                }
            }
            if stat <= 1e-11 || step == 0.0 {
                // Stationary on the working set: release the most violated bound, if any.
                let mut worst = 1e-10;
                let mut release = usize::MAX;
                for i in 0..n {
                    if self.state[i] == BASIC || self.vars.lo[i] == self.vars.hi[i] {
                        continue;
                    }
                    let z = self.nwork[i] - self.c[i];
                    let viol = if self.state[i] == AT_LO { -z } else { z };
                    let rel = viol / (self.nwork[i].abs() + self.c[i].abs() + f64::MIN_POSITIVE);
                    if rel > worst {
                        worst = rel;
                        release = i;
                    }
                }
                if release == usize::MAX {
                    return true;
                }
                self.state[release] = BASIC;
                continue;
            }
            // Ratio test, then the exact minimiser of the effort along the step (p ≠ 2).
            let mut amax = f64::INFINITY;
            let mut block = usize::MAX;
            for i in 0..n {
                let d = self.v[i];
                let t = if d < 0.0 {
                    (self.vars.lo[i] - self.x[i]) / d
                } else if d > 0.0 {
                    (self.vars.hi[i] - self.x[i]) / d
                } else {
                    continue;
                };
                if t < amax {
                    amax = t;
                    block = i;
                }
            }
            let mut alpha = 1.0f64;
            if self.vars.kind != Kind::P2 {
                // φ'(α) = Σ f'(x + α δ) δ is increasing; safeguarded Newton/bisection on [0, hi].
                let (mut lo_a, mut hi_a) = (0.0f64, amax.min(1e3));
                alpha = 1.0f64.min(hi_a);
                for _ in 0..60 {
                    let (mut g, mut h) = (0.0, 0.0);
                    for i in 0..n {
                        let d = self.v[i];
                        if d != 0.0 {
                            let xi = self.x[i] + alpha * d;
                            g += self.vars.deriv(i, xi) * d;
                            let is = self.vars.inv_second(i, xi);
                            if is > 0.0 {
                                h += d * d / is;
                            }
                        }
                    }
                    if g > 0.0 {
                        hi_a = alpha;
                    } else {
                        lo_a = alpha;
                    }
                    if g.abs() <= 1e-14 * h.max(f64::MIN_POSITIVE) * alpha.max(1.0) || hi_a - lo_a <= 1e-15 * hi_a {
                        break;
                    }
                    let nt = if h > 0.0 { alpha - g / h } else { f64::NAN };
                    alpha = if nt > lo_a && nt < hi_a { nt } else { 0.5 * (lo_a + hi_a) };
                }
            }
            let blocked = amax <= alpha;
            if blocked {
                alpha = amax;
            }
            for i in 0..n {
                if self.v[i] != 0.0 {
                    self.x[i] = (self.x[i] + alpha * self.v[i]).clamp(self.vars.lo[i], self.vars.hi[i]);
                }
            }
            if blocked && block != usize::MAX {
                let i = block;
                if self.v[i] < 0.0 {
                    self.x[i] = self.vars.lo[i];
                    self.state[i] = AT_LO;
                } else {
                    self.x[i] = self.vars.hi[i];
                    self.state[i] = AT_HI;
                }
            }
        }
        false
    }
}

// ---------------------------------------------------------------------------------------------
// p = 1: dense bounded-variable revised simplex.
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LpOutcome {
    Optimal,
    Infeasible,
    IterationLimit,
}

/// Column `k` of the LP (structural `σ a_i` or artificial `s_j e_j`) into `out`.
#[inline]
fn lp_col(a: &[f64], m: usize, ncs: usize, var: &[usize], sign: &[f64], k: usize, out: &mut [f64]) {
    if k < ncs {
        let i = var[k];
        let s = sign[k];
        for j in 0..m {
            out[j] = s * a[i * m + j];
        }
    } else {
        out[..m].fill(0.0);
        out[k - ncs] = sign[k];
    }
}

/// Pivots between refactorisations of the basis inverse.
const REFACTOR_EVERY: usize = 40;

impl Solver {
    fn solve_lp_frame(&mut self, a: &[f64], n: usize, m: usize, iters: &mut usize, used_ls: &mut bool) -> SolveStatus {
        match self.lp(a, n, m, iters) {
            LpOutcome::Optimal => SolveStatus::Optimal,
            LpOutcome::IterationLimit => SolveStatus::MaxIterations,
            LpOutcome::Infeasible => {
                *used_ls = true;
                self.least_squares_branch(a, n, m, iters, true)
            }
        }
    }

    /// Column `k` of the LP (structural `σ a_i` or artificial `s_j e_j`) dotted with `y`, and
    /// the sum of the absolute products (for rounding-aware tolerances).
    #[inline]
    fn lp_col_dot(&self, a: &[f64], m: usize, k: usize, y: &[f64]) -> (f64, f64) {
        if k < self.lp_ncs {
            let i = self.lp_var[k];
            let col = &a[i * m..i * m + m];
            let (mut s, mut t) = (0.0, 0.0);
            for j in 0..m {
                let p = col[j] * y[j];
                s += p;
                t += p.abs();
            }
            (self.lp_sign[k] * s, t)
        } else {
            let p = self.lp_sign[k] * y[k - self.lp_ncs];
            (p, p.abs())
        }
    }

    /// Two-phase simplex for `min Σ w|x|` with the current `self.b` and bounds. On success
    /// `self.x` holds the solution and `self.lam` the multipliers.
    fn lp(&mut self, a: &[f64], n: usize, m: usize, iters: &mut usize) -> LpOutcome {
        // Structural columns y ≥ l ≥ 0 with x = Σ σ y.
        let mut k = 0usize;
        for i in 0..n {
            let (lo, hi, w) = (self.vars.lo[i], self.vars.hi[i], self.vars.w[i]);
            let mut push = |s: &mut Solver, sign: f64, l: f64, u: f64| {
                s.lp_var[k] = i;
                s.lp_sign[k] = sign;
                s.lp_l[k] = l;
                s.lp_u[k] = u;
                s.lp_cost[k] = w;
                s.lp_y[k] = l;
                s.lp_state[k] = AT_LO;
                k += 1;
            };
            if lo >= 0.0 {
                push(self, 1.0, lo, hi);
            } else if hi <= 0.0 {
                push(self, -1.0, -hi, -lo);
            } else {
                push(self, 1.0, 0.0, hi);
                push(self, -1.0, 0.0, -lo);
            }
        }
        let ncs = k;
        self.lp_ncs = ncs;
        // Artificials absorb b − N y_N.
        self.mwork[..m].copy_from_slice(&self.b[..m]);
        for kk in 0..ncs {
            let y = self.lp_y[kk];
            if y != 0.0 {
                let i = self.lp_var[kk];
                let s = self.lp_sign[kk] * y;
                for j in 0..m {
                    self.mwork[j] -= s * a[i * m + j];
                }
            }
        }
        self.h[..m * m].fill(0.0);
        for j in 0..m {
            let kk = ncs + j;
            let t = self.mwork[j];
            let s = if t < 0.0 { -1.0 } else { 1.0 };
            self.lp_var[kk] = usize::MAX;
            self.lp_sign[kk] = s;
            self.lp_l[kk] = 0.0;
            self.lp_u[kk] = f64::INFINITY;
            self.lp_y[kk] = t.abs();
            self.lp_state[kk] = BASIC;
            self.basis[j] = kk;
            self.h[j * m + j] = s;
        }
        let ncol = ncs + m;
        let budget = self.options.max_iterations.max(20 * (ncol + m));
        // Phase 1.
        for kk in 0..ncol {
            self.lp_cost[kk] = if kk < ncs { 0.0 } else { 1.0 };
        }
        if !self.simplex(a, m, ncol, iters, budget) {
            self.lp_extract(n);
            return LpOutcome::IterationLimit;
        }
        self.lp_refactor(a, m, ncol);
        self.lp_extract(n);
        residual(a, m, n, &self.b, &self.x, &mut self.r, &mut self.scale);
        if !self.converged(m) {
            return LpOutcome::Infeasible;
        }
        // Phase 2: artificials fixed at zero.
        for kk in ncs..ncol {
            self.lp_u[kk] = 0.0;
            self.lp_y[kk] = 0.0;
            self.lp_cost[kk] = 0.0;
        }
        for kk in 0..ncs {
            self.lp_cost[kk] = self.vars.w[self.lp_var[kk]];
        }
        self.lp_refactor(a, m, ncol);
        let ok = self.simplex(a, m, ncol, iters, budget);
        self.lp_refactor(a, m, ncol);
        // Clamp basic values onto their bounds (rounding) and extract.
        for j in 0..m {
            let kk = self.basis[j];
            self.lp_y[kk] = self.lp_y[kk].clamp(self.lp_l[kk], self.lp_u[kk]);
        }
        self.lp_extract(n);
        self.lp_duals(a, m);
        if ok {
            LpOutcome::Optimal
        } else {
            LpOutcome::IterationLimit
        }
    }

    /// `self.x` from the LP columns, clamped onto the bounds.
    fn lp_extract(&mut self, n: usize) {
        self.x[..n].fill(0.0);
        for kk in 0..self.lp_ncs {
            self.x[self.lp_var[kk]] += self.lp_sign[kk] * self.lp_y[kk];
        }
        for i in 0..n {
            self.x[i] = self.x[i].clamp(self.vars.lo[i], self.vars.hi[i]);
        }
    }

    /// `π = c_Bᵀ B⁻¹` into `self.lam`.
    fn lp_duals(&mut self, _a: &[f64], m: usize) {
        for j in 0..m {
            let mut s = 0.0;
            for i in 0..m {
                s += self.lp_cost[self.basis[i]] * self.h[i * m + j];
            }
            self.lam[j] = s;
        }
    }

    /// Recompute `B⁻¹` (Gauss–Jordan, partial pivoting) and the basic values.
    fn lp_refactor(&mut self, a: &[f64], m: usize, ncol: usize) -> bool {
        // mm2 = B (row-major), h = I.
        for i in 0..m {
            let kk = self.basis[i];
            if kk < self.lp_ncs {
                let v = self.lp_var[kk];
                let s = self.lp_sign[kk];
                for j in 0..m {
                    self.mm2[j * m + i] = s * a[v * m + j];
                }
            } else {
                for j in 0..m {
                    self.mm2[j * m + i] = 0.0;
                }
                self.mm2[(kk - self.lp_ncs) * m + i] = self.lp_sign[kk];
            }
        }
        self.h[..m * m].fill(0.0);
        for j in 0..m {
            self.h[j * m + j] = 1.0;
        }
        for col in 0..m {
            let mut p = col;
            let mut pv = self.mm2[col * m + col].abs();
            for r in col + 1..m {
                let t = self.mm2[r * m + col].abs();
                if t > pv {
                    pv = t;
                    p = r;
                }
            }
            if !(pv > 1e-300) {
                return false;
            }
            if p != col {
                for j in 0..m {
                    self.mm2.swap(p * m + j, col * m + j);
                    self.h.swap(p * m + j, col * m + j);
                }
            }
            let inv = 1.0 / self.mm2[col * m + col];
            for j in 0..m {
                self.mm2[col * m + j] *= inv;
                self.h[col * m + j] *= inv;
            }
            for r in 0..m {
                if r == col {
                    continue;
                }
                let f = self.mm2[r * m + col];
                if f != 0.0 {
                    for j in 0..m {
                        self.mm2[r * m + j] -= f * self.mm2[col * m + j];
                        self.h[r * m + j] -= f * self.h[col * m + j];
                    }
                }
            }
        }
        // Basic values: y_B = B⁻¹ (b − N y_N), with two refinement steps.
        for pass in 0..3 {
            self.mwork[..m].copy_from_slice(&self.b[..m]);
            for kk in 0..ncol {
                if self.lp_state[kk] == BASIC && pass == 0 {
                    continue;
                }
                let y = self.lp_y[kk];
                if y != 0.0 {
                    lp_col(a, m, self.lp_ncs, &self.lp_var, &self.lp_sign, kk, &mut self.rdiag);
                    for j in 0..m {
                        self.mwork[j] -= y * self.rdiag[j];
                    }
                }
            }
            for i in 0..m {
                let mut s = 0.0;
                for j in 0..m {
                    s += self.h[i * m + j] * self.mwork[j];
                }
                let kk = self.basis[i];
                if pass == 0 {
                    self.lp_y[kk] = s;
                } else {
                    self.lp_y[kk] += s;
                }
            }
        }
        true
    }

    /// Simplex iterations with the current costs. Returns false on the iteration limit.
    fn simplex(&mut self, a: &[f64], m: usize, ncol: usize, iters: &mut usize, budget: usize) -> bool {
        let cmax = self.lp_cost[..ncol].iter().fold(0.0f64, |s, &c| s.max(c.abs()));
        let dtol = 1e-11 * cmax.max(f64::MIN_POSITIVE);
        let mut degenerate = 0usize;
        let mut since_refactor = 0usize;
        self.lp_skip[..ncol].fill(false);
        for _ in 0..budget {
            if since_refactor >= REFACTOR_EVERY {
                self.lp_refactor(a, m, ncol);
                since_refactor = 0;
            }
            self.lp_duals(a, m);
            let bland = degenerate > 2 * m + 5;
            let mut q = usize::MAX;
            let mut best = 0.0f64;
            for kk in 0..ncol {
                let st = self.lp_state[kk];
                if st == BASIC || self.lp_l[kk] == self.lp_u[kk] {
                    continue;
                }
                if self.lp_skip[kk] {
                    continue;
                }
                let (pa, pabs) = self.lp_col_dot(a, m, kk, &self.lam);
                let d = self.lp_cost[kk] - pa;
                let dtol = dtol + 1e-12 * pabs;
                let score = if st == AT_LO && d < -dtol {
                    -d
                } else if st == AT_HI && d > dtol {
                    d
                } else {
                    continue;
                };
                if bland {
                    q = kk;
                    break;
                }
                if score > best {
                    best = score;
                    q = kk;
                }
            }
            if q == usize::MAX {
                return true;
            }
            *iters += 1;
            let dirn = if self.lp_state[q] == AT_LO { 1.0 } else { -1.0 };
            // alpha = B⁻¹ a_q into mwork2
            lp_col(a, m, self.lp_ncs, &self.lp_var, &self.lp_sign, q, &mut self.rdiag);
            let mut amax = 0.0f64;
            for i in 0..m {
                let mut s = 0.0;
                for j in 0..m {
                    s += self.h[i * m + j] * self.rdiag[j];
                }
                self.mwork2[i] = s;
                amax = amax.max(s.abs());
            }
            let ptol = 1e-9 * amax;
            let mut theta = self.lp_u[q] - self.lp_l[q];
            let mut leave = usize::MAX;
            let mut leave_up = false;
            for i in 0..m {
                let ai = self.mwork2[i];
                if ai.abs() <= ptol {
                    continue;
                }
                let bk = self.basis[i];
                let delta = dirn * ai;
                let (ratio, up) = if delta > 0.0 { ((self.lp_y[bk] - self.lp_l[bk]) / delta, false) } else { ((self.lp_u[bk] - self.lp_y[bk]) / -delta, true) };
                let ratio = ratio.max(0.0);
                let tie = 1e-12 * theta.abs().min(1e300);
                if ratio < theta - tie || (ratio <= theta + tie && leave != usize::MAX && ai.abs() > self.mwork2[leave].abs()) {
                    theta = ratio;
                    leave = i;
                    leave_up = up;
                }
            }
            if !theta.is_finite() {
                // Only rounding can make the (bounded) LP look unbounded: drop the column until
                // the next pivot.
                self.lp_skip[q] = true;
                continue;
            }
            degenerate = if theta <= 1e-14 { degenerate + 1 } else { 0 };
            self.lp_y[q] += dirn * theta;
            for i in 0..m {
                let bk = self.basis[i];
                self.lp_y[bk] -= dirn * theta * self.mwork2[i];
            }
            if leave == usize::MAX {
                // Bound flip.
                if dirn > 0.0 {
                    self.lp_state[q] = AT_HI;
                    self.lp_y[q] = self.lp_u[q];
                } else {
                    self.lp_state[q] = AT_LO;
                    self.lp_y[q] = self.lp_l[q];
                }
                continue;
            }
            let bo = self.basis[leave];
            if leave_up {
                self.lp_y[bo] = self.lp_u[bo];
                self.lp_state[bo] = AT_HI;
            } else {
                self.lp_y[bo] = self.lp_l[bo];
                self.lp_state[bo] = AT_LO;
            }
            self.basis[leave] = q;
            self.lp_state[q] = BASIC;
            self.lp_skip[..ncol].fill(false);
            // Update B⁻¹.
            let piv = self.mwork2[leave];
            for j in 0..m {
                self.h[leave * m + j] /= piv;
            }
            for i in 0..m {
                if i == leave {
                    continue;
                }
                let f = self.mwork2[i];
                if f != 0.0 {
                    for j in 0..m {
                        self.h[i * m + j] -= f * self.h[leave * m + j];
                    }
                }
            }
            since_refactor += 1;
        }
        false
    }
}
