//! Tests of the per-frame static-optimization solver against an independent reference (a primal
//! log-barrier Newton method written here), a duality-gap certificate and explicit KKT checks.
#![allow(clippy::needless_range_loop)]

use sinew_analyses::so::solver::{Options, Problem, SolveStatus, Solver};

// ------------------------------------------------------------------------------------------
// Seeded RNG and problem generators.
// ------------------------------------------------------------------------------------------

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    fn below(&mut self, k: usize) -> usize {
        (self.next_u64() % k as u64) as usize
    }
}

#[derive(Clone, Debug)]
struct Case {
    a: Vec<f64>,
    m: usize,
    n: usize,
    b: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    w: Option<Vec<f64>>,
    p: f64,
    /// A strictly interior feasible point (for the barrier reference), if known.
    x_true: Vec<f64>,
}

impl Case {
    fn problem(&self) -> Problem<'_> {
        Problem { a: &self.a, m: self.m, n: self.n, b: &self.b, lower: &self.lo, upper: &self.hi, exponent: self.p, weights: self.w.as_deref() }
    }
    fn weight(&self, i: usize) -> f64 {
        self.w.as_ref().map_or(1.0, |w| w[i])
    }
    fn at(&self, j: usize, i: usize) -> f64 {
        self.a[i * self.m + j]
    }
}

/// Muscle-like matrix: each muscle crosses 1–3 adjacent coordinates with moment arm × F_max /
/// inertia; `dense` couples the rows through a random mass-matrix-like factor.
fn muscle_matrix(rng: &mut Rng, m: usize, n: usize, dense: bool) -> Vec<f64> {
    let mut a = vec![0.0; m * n];
    let inertia: Vec<f64> = (0..m).map(|_| rng.range(0.05, 2.0)).collect();
    for i in 0..n {
        let span = 1 + rng.below(3);
        let start = if i < m { i } else { rng.below(m) };
        let fmax = rng.range(100.0, 3000.0);
        for k in 0..span {
            let j = (start + k) % m;
            let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            a[i * m + j] = sign * rng.range(0.005, 0.06) * fmax / inertia[j];
        }
    }
    if dense {
        let mut c = vec![0.0; m * m];
        for j in 0..m {
            for k in 0..m {
                c[j * m + k] = if j == k { 1.0 } else { rng.range(-0.3, 0.3) };
            }
        }
        let mut out = vec![0.0; m * n];
        for i in 0..n {
            for j in 0..m {
                out[i * m + j] = (0..m).map(|k| c[j * m + k] * a[i * m + k]).sum();
            }
        }
        a = out;
    }
    a
}

/// Random feasible problem: muscles in [0.01, 1], optional unbounded reserves (one per row),
/// `b = A x_true` with an interior `x_true`; `hot` muscles are driven near their upper bound.
fn feasible_case(seed: u64, n: usize, m: usize, p: f64, reserves: bool, dense: bool) -> Case {
    let mut rng = Rng::new(seed);
    let nm = if reserves { n - m } else { n };
    let am = muscle_matrix(&mut rng, m, nm, dense);
    let mut a = am;
    let mut lo = vec![0.01; nm];
    let mut hi = vec![1.0; nm];
    let mut x_true: Vec<f64> = (0..nm).map(|_| if rng.uniform() < 0.1 { rng.range(0.9, 0.99) } else { rng.range(0.02, 0.6) }).collect();
    let mut w = None;
    if reserves {
        let mut ww = vec![1.0; nm];
        for j in 0..m {
            let mut col = vec![0.0; m];
            col[j] = rng.range(1.0, 20.0);
            a.extend_from_slice(&col);
            lo.push(f64::NEG_INFINITY);
            hi.push(f64::INFINITY);
            x_true.push(rng.range(-1.0, 1.0));
            ww.push(rng.range(0.5, 2.0));
        }
        w = Some(ww);
    }
    let mut b = vec![0.0; m];
    for i in 0..n {
        for j in 0..m {
            b[j] += a[i * m + j] * x_true[i];
        }
    }
    Case { a, m, n, b, lo, hi, w, p, x_true }
}

/// Rank-deficient but consistent: `m0` independent rows, then redundant rows (duplicates and
/// linear combinations, like the rows coupled by a constraint), `b = A x_true`.
fn redundant_case(seed: u64, n: usize, m0: usize, m: usize, p: f64) -> (Case, Case) {
    let base = feasible_case(seed, n, m0, p, false, true);
    let mut rng = Rng::new(seed ^ 0xABCD);
    let mut combos = Vec::new();
    for k in 0..m - m0 {
        let mut coef = vec![0.0; m0];
        if k % 2 == 0 {
            coef[rng.below(m0)] = 1.0; // exact duplicate
        } else {
            for c in coef.iter_mut() {
                *c = rng.range(-1.0, 1.0);
            }
        }
        combos.push(coef);
    }
    let mut a = vec![0.0; m * n];
    for i in 0..n {
        for j in 0..m0 {
            a[i * m + j] = base.a[i * m0 + j];
        }
        for (k, coef) in combos.iter().enumerate() {
            a[i * m + m0 + k] = (0..m0).map(|j| coef[j] * base.a[i * m0 + j]).sum();
        }
    }
    let mut b = vec![0.0; m];
    for i in 0..n {
        for j in 0..m {
            b[j] += a[i * m + j] * base.x_true[i];
        }
    }
    let full = Case { a, m, n, b, ..base.clone() };
    (full, base)
}

// ------------------------------------------------------------------------------------------
// Independent reference: feasible-start primal log-barrier Newton method (dense KKT, LU).
// ------------------------------------------------------------------------------------------

fn lu_solve(mat: &mut [f64], dim: usize, rhs: &mut [f64]) {
    for col in 0..dim {
        let mut p = col;
        for r in col + 1..dim {
            if mat[r * dim + col].abs() > mat[p * dim + col].abs() {
                p = r;
            }
        }
        if p != col {
            for j in 0..dim {
                mat.swap(p * dim + j, col * dim + j);
            }
            rhs.swap(p, col);
        }
        let piv = mat[col * dim + col];
        for r in col + 1..dim {
            let f = mat[r * dim + col] / piv;
            if f != 0.0 {
                for j in col..dim {
                    mat[r * dim + j] -= f * mat[col * dim + j];
                }
                rhs[r] -= f * rhs[col];
            }
        }
    }
    for r in (0..dim).rev() {
        let mut s = rhs[r];
        for j in r + 1..dim {
            s -= mat[r * dim + j] * rhs[j];
        }
        rhs[r] = s / mat[r * dim + r];
    }
}

fn effort(case: &Case, x: &[f64]) -> f64 {
    (0..case.n).map(|i| case.weight(i) * x[i].abs().powf(case.p)).sum()
}

fn reference(case: &Case) -> Vec<f64> {
    let (n, m, p) = (case.n, case.m, case.p);
    let mut x = case.x_true.clone();
    let nbar = (0..n).map(|i| case.lo[i].is_finite() as usize + case.hi[i].is_finite() as usize).sum::<usize>();
    let psi = |x: &[f64], t: f64| -> f64 {
        let mut s = t * effort(case, x);
        for i in 0..n {
            if case.lo[i].is_finite() {
                s -= (x[i] - case.lo[i]).ln();
            }
            if case.hi[i].is_finite() {
                s -= (case.hi[i] - x[i]).ln();
            }
        }
        s
    };
    let mut t = 1.0;
    let dim = n + m;
    let mut mat = vec![0.0; dim * dim];
    let mut rhs = vec![0.0; dim];
    loop {
        for _ in 0..200 {
            mat.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..n {
                let (w, xi) = (case.weight(i), x[i]);
                let mut g = t * p * w * xi.signum() * xi.abs().powf(p - 1.0);
                let mut h = t * p * (p - 1.0) * w * xi.abs().powf(p - 2.0).min(1e300);
                if case.lo[i].is_finite() {
                    let d = xi - case.lo[i];
                    g -= 1.0 / d;
                    h += 1.0 / (d * d);
                }
                if case.hi[i].is_finite() {
                    let d = case.hi[i] - xi;
                    g += 1.0 / d;
                    h += 1.0 / (d * d);
                }
                mat[i * dim + i] = h.max(1e-300);
                rhs[i] = -g;
                for j in 0..m {
                    mat[i * dim + n + j] = case.at(j, i);
                    mat[(n + j) * dim + i] = case.at(j, i);
                }
            }
            for j in 0..m {
                rhs[n + j] = 0.0;
            }
            let grad: Vec<f64> = rhs[..n].iter().map(|v| -v).collect();
            lu_solve(&mut mat, dim, &mut rhs);
            let dx = &rhs[..n];
            let dec: f64 = -(0..n).map(|i| grad[i] * dx[i]).sum::<f64>();
            if dec < 1e-20 {
                break;
            }
            let mut s = 1.0f64;
            for i in 0..n {
                if dx[i] < 0.0 && case.lo[i].is_finite() {
                    s = s.min(0.99 * (case.lo[i] - x[i]) / dx[i]);
                }
                if dx[i] > 0.0 && case.hi[i].is_finite() {
                    s = s.min(0.99 * (case.hi[i] - x[i]) / dx[i]);
                }
            }
            let f0 = psi(&x, t);
            loop {
                let xn: Vec<f64> = (0..n).map(|i| x[i] + s * dx[i]).collect();
                if psi(&xn, t) <= f0 - 0.25 * s * dec || s < 1e-12 {
                    x = xn;
                    break;
                }
                s *= 0.5;
            }
            if dec < 1e-14 * (1.0 + f0.abs()) {
                break;
            }
        }
        if (nbar as f64) / t < 1e-13 * effort(case, &x).max(1e-3) {
            break;
        }
        t *= 4.0;
    }
    x
}

// ------------------------------------------------------------------------------------------
// Certificates.
// ------------------------------------------------------------------------------------------

/// min over [lo, hi] of w|x|^p − c x, computed independently of the solver.
fn conj_min(w: f64, p: f64, lo: f64, hi: f64, c: f64) -> f64 {
    let f = |x: f64| if x.is_infinite() { f64::INFINITY } else { w * x.abs().powf(p) - c * x };
    if p == 1.0 {
        let mut best = f(lo).min(f(hi));
        if lo <= 0.0 && hi >= 0.0 {
            best = best.min(0.0);
        }
        if (lo.is_infinite() && c < -w) || (hi.is_infinite() && c > w) {
            return f64::NEG_INFINITY;
        }
        return best;
    }
    let s = c.signum() * (c.abs() / (p * w)).powf(1.0 / (p - 1.0));
    f(s.clamp(lo, hi))
}

#[derive(Debug, Default, Clone, Copy)]
struct Kkt {
    /// max_j |Ax − b|_j / (|b_j| + Σ|A_ji x_i|)
    eq: f64,
    /// max absolute equality residual
    eq_abs: f64,
    bound: f64,
    /// max violation of the sign conditions on ∇J − Aᵀλ, relative to |Aᵀλ| + |∇J|.
    stat: f64,
    /// (J(x) − g(λ)) / max(J, 1e-12)
    gap: f64,
}

fn kkt(case: &Case, x: &[f64], lam: &[f64]) -> Kkt {
    let (n, m, p) = (case.n, case.m, case.p);
    let mut out = Kkt::default();
    for j in 0..m {
        let mut r = -case.b[j];
        let mut s = case.b[j].abs();
        for i in 0..n {
            r += case.at(j, i) * x[i];
            s += (case.at(j, i) * x[i]).abs();
        }
        out.eq_abs = out.eq_abs.max(r.abs());
        out.eq = out.eq.max(r.abs() / s.max(1e-300));
    }
    let mut dual = 0.0;
    for j in 0..m {
        dual += case.b[j] * lam[j];
    }
    for i in 0..n {
        let (lo, hi, w) = (case.lo[i], case.hi[i], case.weight(i));
        out.bound = out.bound.max(lo - x[i]).max(x[i] - hi);
        let c: f64 = (0..m).map(|j| case.at(j, i) * lam[j]).sum();
        let cabs: f64 = (0..m).map(|j| (case.at(j, i) * lam[j]).abs()).sum();
        dual += conj_min(w, p, lo, hi, c);
        if p > 1.0 {
            let g = p * w * x[i].signum() * x[i].abs().powf(p - 1.0);
            let z = g - c;
            let scale = cabs + g.abs() + 1e-300;
            let v = if x[i] > lo && x[i] < hi {
                z.abs()
            } else if x[i] == lo && lo < hi {
                (-z).max(0.0)
            } else if x[i] == hi && lo < hi {
                z.max(0.0)
            } else {
                0.0
            };
            out.stat = out.stat.max(v / scale);
        }
    }
    let primal = effort(case, x);
    out.gap = (primal - dual) / primal.max(1e-12);
    out
}

fn solve(case: &Case, x: &mut [f64]) -> (sinew_analyses::so::solver::Solution, Vec<f64>) {
    let mut s = Solver::new(case.n, case.m);
    let sol = s.solve(&case.problem(), x);
    (sol, s.multipliers().to_vec())
}

// ------------------------------------------------------------------------------------------
// Tests.
// ------------------------------------------------------------------------------------------

#[test]
fn feasible_sweeps_match_reference_and_certificates() {
    let sizes = [(50usize, 10usize), (100, 15)];
    let mut worst = Kkt::default();
    let mut worst_dx = 0.0f64;
    let mut worst_obj = f64::NEG_INFINITY;
    let mut count = 0;
    for &(n, m) in &sizes {
        for &p in &[2.0, 3.0] {
            for seed in 0..12u64 {
                let reserves = seed % 3 == 1;
                let dense = seed % 2 == 0;
                let case = feasible_case(1000 * n as u64 + seed, n, m, p, reserves, dense);
                let mut x = vec![0.0; n];
                let (sol, lam) = solve(&case, &mut x);
                assert_eq!(sol.status, SolveStatus::Optimal, "n={n} p={p} seed={seed}: {sol:?}");
                let k = kkt(&case, &x, &lam);
                assert!(k.eq < 1e-10 && k.bound == 0.0, "{k:?}");
                assert!(k.stat < 1e-8, "stationarity {k:?}");
                assert!(k.gap.abs() < 1e-9, "gap {k:?}");
                let xr = reference(&case);
                let (jo, jr) = (effort(&case, &x), effort(&case, &xr));
                // The exact optimum is never worse than the barrier reference.
                assert!(jo <= jr * (1.0 + 1e-10) + 1e-14, "ours {jo} ref {jr}");
                worst_obj = worst_obj.max((jo - jr) / jr);
                let dx = x.iter().zip(&xr).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(dx < 1e-4, "n={n} p={p} seed={seed}: max |x − x_ref| = {dx}");
                worst_dx = worst_dx.max(dx);
                worst.eq = worst.eq.max(k.eq);
                worst.stat = worst.stat.max(k.stat);
                worst.gap = worst.gap.max(k.gap.abs());
                count += 1;
            }
        }
    }
    println!(
        "{count} frames: worst rel eq {:.1e}, stationarity {:.1e}, |gap| {:.1e}, \
         max|x−x_ref| {:.1e}, (J−J_ref)/J_ref ≤ {:.1e}",
        worst.eq, worst.stat, worst.gap, worst_dx, worst_obj
    );
}

#[test]
fn upper_bounds_active() {
    // Demand close to the maximum: many muscles end at their upper bound.
    for &p in &[2.0, 3.0] {
        for seed in 0..5u64 {
            let mut case = feasible_case(77 + seed, 10, 6, p, false, false);
            for i in 0..case.n {
                case.x_true[i] = if i % 3 == 0 { 0.99 } else { 0.95 };
            }
            let mut b = vec![0.0; case.m];
            for i in 0..case.n {
                for j in 0..case.m {
                    b[j] += case.at(j, i) * case.x_true[i];
                }
            }
            case.b = b;
            let mut x = vec![0.0; case.n];
            let (sol, lam) = solve(&case, &mut x);
            assert_eq!(sol.status, SolveStatus::Optimal);
            let at_hi = x.iter().filter(|&&v| v == 1.0).count();
            assert!(at_hi > 0, "expected upper-bound-active muscles");
            let k = kkt(&case, &x, &lam);
            assert!(k.eq < 1e-10 && k.stat < 1e-8 && k.gap.abs() < 1e-9, "{k:?}");
            let xr = reference(&case);
            assert!(effort(&case, &x) <= effort(&case, &xr) * (1.0 + 1e-10));
        }
    }
}

#[test]
fn unbounded_reserves_and_general_exponents() {
    for &p in &[1.5, 2.0, 2.5, 3.0, 4.0] {
        for seed in 0..4u64 {
            let case = feasible_case(500 + seed, 30, 8, p, true, true);
            let mut x = vec![0.0; case.n];
            let (sol, lam) = solve(&case, &mut x);
            assert_eq!(sol.status, SolveStatus::Optimal, "p={p} seed={seed} {sol:?}");
            let k = kkt(&case, &x, &lam);
            assert!(k.eq < 1e-10 && k.stat < 1e-8 && k.gap.abs() < 1e-9, "p={p}: {k:?}");
            let xr = reference(&case);
            assert!(effort(&case, &x) <= effort(&case, &xr) * (1.0 + 1e-9), "p={p}");
        }
    }
    // Reserves only, no bounds at all: closed form x = Aᵀλ/(2w).
    let case = Case {
        a: vec![2.0, 0.0, 0.0, 3.0, 1.0, 1.0],
        m: 2,
        n: 3,
        b: vec![1.0, 2.0],
        lo: vec![f64::NEG_INFINITY; 3],
        hi: vec![f64::INFINITY; 3],
        w: None,
        p: 2.0,
        x_true: vec![0.0; 3],
    };
    let mut x = vec![0.0; 3];
    let (sol, lam) = solve(&case, &mut x);
    assert_eq!(sol.status, SolveStatus::Optimal);
    let k = kkt(&case, &x, &lam);
    assert!(k.eq < 1e-14 && k.gap.abs() < 1e-12, "{k:?}");
}

#[test]
fn rank_deficient_consistent_systems() {
    for &p in &[2.0, 3.0] {
        for seed in 0..10u64 {
            // n = 33, m = 12: 8 independent rows + 4 redundant ones.
            let (full, base) = redundant_case(9000 + seed, 33, 8, 12, p);
            let mut x = vec![0.0; full.n];
            let (sol, lam) = solve(&full, &mut x);
            assert_eq!(sol.status, SolveStatus::Optimal, "p={p} seed={seed}: {sol:?}");
            let k = kkt(&full, &x, &lam);
            assert!(k.eq < 1e-10 && k.bound == 0.0, "{k:?}");
            assert!(k.stat < 1e-8 && k.gap.abs() < 1e-9, "{k:?}");
            let xr = reference(&base);
            let dx = x.iter().zip(&xr).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(dx < 1e-4, "max |x − x_ref| = {dx}");
            assert!(effort(&full, &x) <= effort(&base, &xr) * (1.0 + 1e-10));
        }
    }
    // Six rows coupled by one constraint (rank 5 among them), like an AC-joint shoulder.
    let (mut full, _) = redundant_case(4242, 60, 10, 16, 2.0);
    let mut x = vec![0.0; full.n];
    let (sol, _) = solve(&full, &mut x);
    assert_eq!(sol.status, SolveStatus::Optimal);
    // A tiny inconsistency (rounding in b) is still solved to the tolerance.
    full.b[12] *= 1.0 + 1e-14;
    let mut x = vec![0.0; full.n];
    let (sol, _) = solve(&full, &mut x);
    assert!(matches!(sol.status, SolveStatus::Optimal | SolveStatus::Infeasible), "{sol:?}");
    assert!(sol.max_equality_residual < 1e-9, "{sol:?}");
}

/// Least-squares optimality of an infeasible result and effort optimality among the
/// least-squares solutions (with the solver's multipliers for the second stage).
fn check_infeasible(case: &Case, x: &[f64], solver: &Solver, ls_tol: f64) {
    let (n, m) = (case.n, case.m);
    let r: Vec<f64> = (0..m).map(|j| case.b[j] - (0..n).map(|i| case.at(j, i) * x[i]).sum::<f64>()).collect();
    for j in 0..m {
        assert!((solver.residual()[j] + r[j]).abs() <= 1e-9 * (1.0 + r[j].abs()), "residual vector");
    }
    let rn = r.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(rn > 1e-6, "should be infeasible");
    let lam = solver.multipliers();
    for i in 0..n {
        assert!(x[i] >= case.lo[i] && x[i] <= case.hi[i]);
        let col: Vec<f64> = (0..m).map(|j| case.at(j, i)).collect();
        let cn = col.iter().map(|v| v * v).sum::<f64>().sqrt();
        let g: f64 = (0..m).map(|j| col[j] * r[j]).sum();
        let tol = ls_tol * cn * rn;
        if x[i] < case.hi[i] {
            assert!(g <= tol, "LS KKT: var {i} could move up (g={g}, tol={tol})");
        }
        if x[i] > case.lo[i] {
            assert!(g >= -tol, "LS KKT: var {i} could move down (g={g}, tol={tol})");
        }
        if g.abs() <= 1e-10 * cn * rn {
            // Free for the effort stage: stationarity with the multipliers.
            let p = case.p;
            let w = case.weight(i);
            let grad = if p == 1.0 { f64::NAN } else { p * w * x[i].signum() * x[i].abs().powf(p - 1.0) };
            if p > 1.0 {
                let c: f64 = (0..m).map(|j| col[j] * lam[j]).sum();
                let z = grad - c;
                let scale = (0..m).map(|j| (col[j] * lam[j]).abs()).sum::<f64>() + grad.abs() + 1e-300;
                if x[i] > case.lo[i] && x[i] < case.hi[i] {
                    assert!(z.abs() <= 1e-7 * scale, "effort stationarity var {i}: {z} vs {scale}");
                } else if x[i] == case.lo[i] {
                    assert!(z >= -1e-7 * scale);
                } else {
                    assert!(z <= 1e-7 * scale);
                }
            }
        }
    }
}

#[test]
fn infeasible_frames_report_least_squares_residual() {
    // Analytic case: one coordinate, two muscles with max accelerations 3 and 2; demand 10.
    // Least squares puts both at the upper bound; the miss is 10 − 5 = 5 on row 0. Row 1 is
    // reachable with the third muscle.
    let case =
        Case { a: vec![3.0, 0.0, 2.0, 0.0, 0.0, 4.0], m: 2, n: 3, b: vec![10.0, 1.0], lo: vec![0.01; 3], hi: vec![1.0; 3], w: None, p: 2.0, x_true: vec![] };
    let mut solver = Solver::new(3, 2);
    let mut x = vec![0.0; 3];
    let sol = solver.solve(&case.problem(), &mut x);
    assert_eq!(sol.status, SolveStatus::Infeasible);
    assert!(sol.used_least_squares);
    assert_eq!(&x[..2], &[1.0, 1.0]);
    assert!((x[2] - 0.25).abs() < 1e-14);
    assert!((solver.residual()[0] + 5.0).abs() < 1e-12 && solver.residual()[1].abs() < 1e-12);
    assert!((sol.max_equality_residual - 5.0).abs() < 1e-12);

    // Random: demand well beyond capacity on some rows, no reserves.
    for &p in &[1.0, 2.0, 3.0] {
        for seed in 0..10u64 {
            let mut case = feasible_case(3100 + seed, 40, 8, p, false, seed % 2 == 0);
            // Beyond the row's capacity Σ_i |A_ji| (every muscle at its upper bound).
            let cap = |case: &Case, j: usize| (0..case.n).map(|i| case.at(j, i).abs()).sum::<f64>();
            let j = seed as usize % case.m;
            case.b[j] = 1.5 * cap(&case, j);
            if seed % 3 == 0 {
                let k = (j + 3) % case.m;
                case.b[k] = -2.0 * cap(&case, k);
            }
            let mut solver = Solver::new(case.n, case.m);
            let mut x = vec![0.0; case.n];
            let sol = solver.solve(&case.problem(), &mut x);
            assert_eq!(sol.status, SolveStatus::Infeasible, "p={p} seed={seed} {sol:?}");
            check_infeasible(&case, &x, &solver, 1e-8);
        }
    }
    // A row no actuator acts on.
    let mut case = feasible_case(31, 20, 5, 2.0, false, false);
    for i in 0..case.n {
        case.a[i * case.m + 2] = 0.0;
    }
    case.b[2] = 7.0;
    let mut solver = Solver::new(case.n, case.m);
    let mut x = vec![0.0; case.n];
    let sol = solver.solve(&case.problem(), &mut x);
    assert_eq!(sol.status, SolveStatus::Infeasible);
    assert!((solver.residual()[2] + 7.0).abs() < 1e-12);
    for j in [0, 1, 3, 4] {
        assert!(solver.residual()[j].abs() < 1e-8, "{:?}", solver.residual());
    }
}

/// Like a constrained shoulder (thoracoscapular model): 9 rows of rank 6 plus a weakly spanned
/// 7th direction (singular-value ratio 1e-7). Consistent targets solve; a target pushed along the
/// weak direction needs activations far outside the box, so the frame is infeasible and must come
/// back as the least-squares compromise with its effort minimised.
#[test]
fn weakly_spanned_direction_shoulder_like() {
    for seed in 0..6u64 {
        let (n, m) = (33, 9);
        let base = feasible_case(8800 + seed, n, 6, 2.0, false, true);
        let mut rng = Rng::new(seed + 17);
        let mut a = vec![0.0; m * n];
        let weak: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        for i in 0..n {
            let r = &base.a[i * 6..i * 6 + 6];
            a[i * m..i * m + 6].copy_from_slice(r);
            a[i * m + 6] = r[0] + r[1];
            a[i * m + 7] = r[2] - r[3] + 1e-7 * 300.0 * weak[i];
            a[i * m + 8] = 0.5 * r[4] + r[5];
        }
        let am = nalgebra::DMatrix::from_column_slice(m, n, &a);
        let svd = am.clone().svd(true, false);
        let u = svd.u.unwrap();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&p, &q| svd.singular_values[q].partial_cmp(&svd.singular_values[p]).unwrap());
        let (s0, s6) = (svd.singular_values[order[0]], svd.singular_values[order[6]]);
        assert!(s6 / s0 > 1e-10 && s6 / s0 < 1e-6, "weak direction ratio {}", s6 / s0);
        let mut b = vec![0.0; m];
        for i in 0..n {
            for j in 0..m {
                b[j] += a[i * m + j] * base.x_true[i];
            }
        }
        let mut case = Case { a, m, n, b: b.clone(), ..base.clone() };
        let mut x = vec![0.0; n];
        let (sol, lam) = solve(&case, &mut x);
        assert_eq!(sol.status, SolveStatus::Optimal, "consistent seed={seed}: {sol:?}");
        let k = kkt(&case, &x, &lam);
        assert!(k.eq < 1e-9 && k.stat < 1e-8, "{k:?}");
        // Push along the weak left singular vector.
        let bscale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for j in 0..m {
            case.b[j] = b[j] + 1e-5 * bscale * u[(j, order[6])];
        }
        let mut solver = Solver::new(n, m);
        let mut x = vec![0.0; n];
        let sol = solver.solve(&case.problem(), &mut x);
        assert_eq!(sol.status, SolveStatus::Infeasible, "pushed seed={seed}: {sol:?}");
        check_infeasible(&case, &x, &solver, 1e-6);
    }
}

#[test]
fn linear_objective_p1() {
    for seed in 0..20u64 {
        let (n, m) = if seed % 2 == 0 { (50, 10) } else { (30, 8) };
        let case = feasible_case(7000 + seed, n, m, 1.0, seed % 4 == 1, seed % 3 == 0);
        let mut x = vec![0.0; n];
        let (sol, lam) = solve(&case, &mut x);
        assert_eq!(sol.status, SolveStatus::Optimal, "seed={seed} {sol:?}");
        let k = kkt(&case, &x, &lam);
        assert!(k.eq < 1e-10 && k.bound == 0.0, "{k:?}");
        assert!(k.gap.abs() < 1e-9, "LP duality gap {k:?}");
    }
    // Rank-deficient LP.
    let (full, _) = redundant_case(123, 33, 8, 12, 1.0);
    let mut x = vec![0.0; full.n];
    let (sol, lam) = solve(&full, &mut x);
    assert_eq!(sol.status, SolveStatus::Optimal);
    let k = kkt(&full, &x, &lam);
    assert!(k.eq < 1e-10 && k.gap.abs() < 1e-9, "{k:?}");
}

#[test]
fn warm_start_reduces_iterations() {
    for &p in &[2.0, 3.0] {
        // A slowly moving motion: A and b drift smoothly frame to frame.
        let c0 = feasible_case(42, 50, 10, p, false, true);
        let c1 = feasible_case(43, 50, 10, p, false, true);
        let mut solver = Solver::new(50, 10);
        let mut cold = Solver::with_options(50, 10, Options { warm_start: false, ..Options::default() });
        let mut x = vec![0.0; 50];
        let (mut it_warm, mut it_cold) = (0, 0);
        for f in 0..100 {
            let s = 0.5 * (1.0 - (f as f64 * 0.05).cos());
            let mut case = c0.clone();
            for (v, w) in case.a.iter_mut().zip(&c1.a) {
                *v += 0.05 * s * (w - *v);
            }
            for (v, w) in case.b.iter_mut().zip(&c1.b) {
                *v += 0.3 * s * (w - *v);
            }
            let sol = solver.solve(&case.problem(), &mut x);
            assert_eq!(sol.status, SolveStatus::Optimal);
            let mut xc = vec![0.0; 50];
            let solc = cold.solve(&case.problem(), &mut xc);
            assert_eq!(solc.status, SolveStatus::Optimal);
            let dx = x.iter().zip(&xc).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(dx < 1e-8, "warm and cold disagree by {dx}");
            if f > 0 {
                it_warm += sol.iterations;
                it_cold += solc.iterations;
            }
        }
        println!("p={p}: iterations over 99 frames: warm {it_warm}, cold {it_cold}");
        assert!(it_warm < it_cold, "warm {it_warm} vs cold {it_cold}");
        // Re-solving the identical problem from its own solution takes no Newton step.
        let mut xs = x.clone();
        let case = c0.clone();
        solver.solve(&case.problem(), &mut xs);
        let again = solver.solve(&case.problem(), &mut xs);
        assert!(again.iterations <= 1, "{again:?}");
    }
}

#[test]
fn invalid_inputs() {
    let case = feasible_case(5, 12, 4, 2.0, false, false);
    let mut solver = Solver::new(12, 4);
    let check = |solver: &mut Solver, c: &Case| {
        let mut x = vec![0.5; c.n];
        let sol = solver.solve(&c.problem(), &mut x);
        assert_eq!(sol.status, SolveStatus::InvalidInput);
        assert!(x.iter().all(|&v| v == 0.5), "x must be untouched");
        assert!(!sol.objective.is_nan() && !sol.max_equality_residual.is_nan());
    };
    let mut c = case.clone();
    c.a[3] = f64::NAN;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.b[1] = f64::INFINITY;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.lo[2] = 2.0;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.hi[2] = f64::NAN;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.p = 0.5;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.p = f64::NAN;
    check(&mut solver, &c);
    let mut c = case.clone();
    c.w = Some(vec![0.0; 12]);
    check(&mut solver, &c);
    let mut c = case.clone();
    c.b.pop();
    check(&mut solver, &c);
    // Larger than the solver's capacity.
    let big = feasible_case(6, 20, 4, 2.0, false, false);
    let mut x = vec![0.0; 20];
    assert_eq!(solver.solve(&big.problem(), &mut x).status, SolveStatus::InvalidInput);
    // A NaN warm start is ignored (cold start), not an error.
    let mut x = vec![f64::NAN; 12];
    assert_eq!(solver.solve(&case.problem(), &mut x).status, SolveStatus::Optimal);
    // Smaller problems than the capacity are fine.
    let small = feasible_case(7, 8, 3, 3.0, false, false);
    let mut x = vec![0.0; 8];
    assert_eq!(solver.solve(&small.problem(), &mut x).status, SolveStatus::Optimal);
    assert_eq!(solver.residual().len(), 3);
}

#[test]
fn edge_cases() {
    // No equalities: each variable goes to the point of its box closest to zero.
    let lo = [0.01, -2.0, f64::NEG_INFINITY, -3.0];
    let hi = [1.0, 2.0, -0.5, -1.0];
    for &p in &[1.0, 2.0, 3.0] {
        let prob = Problem::new(&[], 0, 4, &[], &lo, &hi, p);
        let mut s = Solver::new(4, 0);
        let mut x = vec![0.3; 4];
        let sol = s.solve(&prob, &mut x);
        assert_eq!(sol.status, SolveStatus::Optimal);
        assert_eq!(x, vec![0.01, 0.0, -0.5, -1.0]);
    }
    // Fixed variables (lo == hi) and a problem determined by them.
    let a = [1.0, 1.0, 1.0];
    let prob = Problem::new(&a, 1, 3, &[1.5], &[0.5, 0.0, 0.0], &[0.5, 1.0, 1.0], 2.0);
    let mut s = Solver::new(3, 1);
    let mut x = vec![0.0; 3];
    let sol = s.solve(&prob, &mut x);
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!((x[0] - 0.5).abs() == 0.0 && (x[1] - 0.5).abs() < 1e-15 && (x[2] - 0.5).abs() < 1e-15);
    // Exactly at the edge of feasibility (every muscle at its upper bound).
    let prob = Problem::new(&a, 1, 3, &[3.0], &[0.0; 3], &[1.0; 3], 3.0);
    let mut x = vec![0.0; 3];
    let sol = s.solve(&prob, &mut x);
    assert!(matches!(sol.status, SolveStatus::Optimal), "{sol:?}");
    assert!(sol.max_equality_residual < 1e-12);
}

/// Random hostile frames: entries spanning 1e-8…1e8, weights 1e-3…1e3, infinite, fixed and
/// crossing-zero bounds, every exponent family, mostly infeasible. The solver must never panic,
/// never return NaN, and keep every bound. `SO_SEED` / `SO_TRIALS` widen the sweep.
#[test]
fn never_nan_on_hostile_inputs() {
    let seed: u64 = std::env::var("SO_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(99);
    let trials: usize = std::env::var("SO_TRIALS").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let mut rng = Rng::new(seed);
    let mut solver = Solver::new(40, 10);
    let mut stats = std::collections::BTreeMap::new();
    for trial in 0..trials {
        let n = 1 + rng.below(40);
        let m = rng.below(11);
        let mag = 10f64.powf(rng.range(-8.0, 8.0));
        let a: Vec<f64> = (0..m * n).map(|_| if rng.uniform() < 0.3 { 0.0 } else { mag * rng.range(-1.0, 1.0) }).collect();
        let b: Vec<f64> = (0..m).map(|_| mag * rng.range(-5.0, 5.0) * 10f64.powf(rng.range(-3.0, 3.0))).collect();
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        for _ in 0..n {
            let u = rng.uniform();
            let (l, h) = if u < 0.15 {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else if u < 0.25 {
                (rng.range(-1.0, 0.5), f64::INFINITY)
            } else if u < 0.3 {
                let v = rng.range(-1.0, 1.0);
                (v, v)
            } else {
                let l = rng.range(-1.0, 0.5);
                (l, l + rng.range(0.0, 2.0))
            };
            lo.push(l);
            hi.push(h);
        }
        let p = [1.0, 2.0, 3.0, 1.7, 2.5][trial % 5];
        let weights: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.range(-3.0, 3.0))).collect();
        let prob = Problem { a: &a, m, n, b: &b, lower: &lo, upper: &hi, exponent: p, weights: if trial % 2 == 0 { Some(&weights) } else { None } };
        let mut x: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
        let sol = solver.solve(&prob, &mut x);
        *stats.entry(format!("{:?}", sol.status)).or_insert(0usize) += 1;
        assert_ne!(sol.status, SolveStatus::InvalidInput);
        assert!(x.iter().all(|v| v.is_finite()), "trial {trial}: {sol:?}");
        for i in 0..n {
            assert!(x[i] >= lo[i] && x[i] <= hi[i], "trial {trial} bounds");
        }
        assert!(sol.objective.is_finite() && sol.max_equality_residual.is_finite(), "trial {trial}");
        assert!(solver.residual().iter().all(|v| v.is_finite()));
        assert!(solver.multipliers().iter().all(|v| v.is_finite()), "trial {trial} p={p} n={n} m={m} {sol:?} {:?}", solver.multipliers());
        if sol.status == SolveStatus::Optimal {
            let scale: f64 =
                b.iter().map(|v| v.abs()).fold(0.0, f64::max) + (0..m).map(|j| (0..n).map(|i| (a[i * m + j] * x[i]).abs()).sum::<f64>()).fold(0.0, f64::max);
            assert!(sol.max_equality_residual <= 1e-9 * scale.max(1e-300), "trial {trial}: {sol:?}");
        }
    }
    println!("hostile statuses: {stats:?}");
}
