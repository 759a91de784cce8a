//! Static-optimization solver timings: µs per frame, cold and warm started, for the sizes of
//! the survey benchmark (n = 50 muscles / m = 10 coordinates and n = 100 / m = 15), p = 2 and 3.
//!
//! Each benchmark cycles through 200 frames of a smooth synthetic motion: A = moment arm ×
//! F_max / inertia with every muscle crossing 1–3 coordinates (the survey's setup; "dense"
//! additionally couples the rows through a mass-matrix-like factor), bounds [0.01, 1], and
//! b = A x_true with x_true moving smoothly. "warm" passes the previous frame's solution.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sinew_analyses::so::solver::{Options, Problem, SolveStatus, Solver};
use std::hint::black_box;
use std::time::Duration;

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
}

fn muscle_matrix(rng: &mut Rng, m: usize, n: usize, dense: bool) -> Vec<f64> {
    let mut a = vec![0.0; m * n];
    let inertia: Vec<f64> = (0..m).map(|_| rng.range(0.05, 2.0)).collect();
    for i in 0..n {
        let span = 1 + (rng.uniform() * 3.0) as usize;
        let start = if i < m { i } else { (rng.uniform() * m as f64) as usize % m };
        let fmax = rng.range(100.0, 3000.0);
        for k in 0..span {
            let j = (start + k) % m;
            let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            a[i * m + j] = sign * rng.range(0.005, 0.06) * fmax / inertia[j];
        }
    }
    if dense {
        let c: Vec<f64> = (0..m * m).map(|k| if k / m == k % m { 1.0 } else { rng.range(-0.3, 0.3) }).collect();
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

struct Frames {
    n: usize,
    m: usize,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn frames(seed: u64, n: usize, m: usize, dense: bool, count: usize) -> Frames {
    let mut rng = Rng(seed * 0x9E37_79B9_7F4A_7C15 + 1);
    let a0 = muscle_matrix(&mut rng, m, n, dense);
    let a1: Vec<f64> = a0.iter().map(|v| v * rng.range(0.7, 1.3)).collect();
    let x0: Vec<f64> = (0..n).map(|_| rng.range(0.02, 0.5)).collect();
    let x1: Vec<f64> = (0..n).map(|_| rng.range(0.02, 0.5)).collect();
    let (mut aa, mut bb) = (Vec::new(), Vec::new());
    for f in 0..count {
        let s = 0.5 - 0.5 * (f as f64 * 2.0 * std::f64::consts::PI / count as f64).cos();
        let a: Vec<f64> = a0.iter().zip(&a1).map(|(p, q)| p + s * (q - p)).collect();
        let x: Vec<f64> = x0.iter().zip(&x1).map(|(p, q)| p + s * (q - p)).collect();
        let mut b = vec![0.0; m];
        for i in 0..n {
            for j in 0..m {
                b[j] += a[i * m + j] * x[i];
            }
        }
        aa.push(a);
        bb.push(b);
    }
    Frames { n, m, a: aa, b: bb, lo: vec![0.01; n], hi: vec![1.0; n] }
}

fn bench(c: &mut Criterion) {
    for &(n, m) in &[(50usize, 10usize), (100, 15)] {
        for &dense in &[false, true] {
            let fr = frames(7 + n as u64, n, m, dense, 200);
            let mut group = c.benchmark_group(format!("so_solver/{}/n{n}_m{m}", if dense { "dense" } else { "sparse" }));
            for &p in &[2.0f64, 3.0] {
                for &warm in &[false, true] {
                    let opts = Options { warm_start: warm, ..Options::default() };
                    let mut solver = Solver::with_options(n, m, opts);
                    let mut x = vec![0.0; n];
                    // Every frame must solve (outside the timing).
                    for f in 0..fr.a.len() {
                        let prob = Problem::new(&fr.a[f], m, n, &fr.b[f], &fr.lo, &fr.hi, p);
                        assert_eq!(solver.solve(&prob, &mut x).status, SolveStatus::Optimal);
                    }
                    let mut f = 0usize;
                    let id = BenchmarkId::new(format!("p{p}"), if warm { "warm" } else { "cold" });
                    group.bench_function(id, |bch| {
                        bch.iter(|| {
                            f = (f + 1) % fr.a.len();
                            let prob = Problem::new(&fr.a[f], fr.m, fr.n, &fr.b[f], &fr.lo, &fr.hi, p);
                            black_box(solver.solve(black_box(&prob), &mut x))
                        })
                    });
                }
            }
            group.finish();
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(40)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
