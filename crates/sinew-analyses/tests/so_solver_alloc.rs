//! `Solver::solve` must not allocate: a counting global allocator (per thread) is installed in
//! this dedicated test binary and every code path of the solver is exercised while counting.

use sinew_analyses::so::solver::{Options, Problem, SolveStatus, Solver};
use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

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
}

/// Owned problem data: A (column-major), b, bounds, plus an interior feasible point.
struct Data {
    a: Vec<f64>,
    b: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    m: usize,
    n: usize,
}

fn data(seed: u64, n: usize, m: usize, reserves: bool, redundant: usize, demand: f64) -> Data {
    let mut rng = Rng(seed * 2654435761 + 1);
    let mut a = vec![0.0; m * n];
    for i in 0..n {
        for j in 0..m - redundant {
            if rng.uniform() < 0.4 || j == i % (m - redundant) {
                a[i * m + j] = (rng.uniform() - 0.5) * 200.0;
            }
        }
        for k in 0..redundant {
            a[i * m + m - redundant + k] = a[i * m + k] + 0.5 * a[i * m + k + 1];
        }
    }
    let mut lo = vec![0.01; n];
    let mut hi = vec![1.0; n];
    if reserves {
        for i in n - 3..n {
            lo[i] = f64::NEG_INFINITY;
            hi[i] = f64::INFINITY;
        }
    }
    let mut b = vec![0.0; m];
    for i in 0..n {
        let xi = 0.05 + 0.5 * rng.uniform();
        for j in 0..m {
            b[j] += a[i * m + j] * xi;
        }
    }
    for v in b.iter_mut() {
        *v *= demand;
    }
    Data { a, b, lo, hi, m, n }
}

#[test]
fn solve_does_not_allocate() {
    let cases = [
        data(1, 50, 10, false, 0, 1.0),
        data(2, 100, 15, true, 0, 1.0),
        data(3, 33, 12, false, 4, 1.0),
        data(4, 40, 8, false, 0, 60.0), // infeasible: least-squares branch
        data(5, 20, 5, true, 0, 1.0),
    ];
    let exponents = [2.0, 3.0, 1.0, 2.5, 1.5];
    let weights: Vec<f64> = (0..100).map(|i| 0.5 + (i % 7) as f64 * 0.25).collect();
    let mut solver = Solver::new(100, 15);
    let mut cold = Solver::with_options(100, 15, Options { warm_start: false, ..Options::default() });
    let mut xs: Vec<Vec<f64>> = cases.iter().map(|c| vec![0.0; c.n]).collect();
    let bad_a = vec![f64::NAN; 50 * 10];
    let mut seen = [0usize; 4];

    let before = allocations_on_this_thread();
    for round in 0..20 {
        for (k, c) in cases.iter().enumerate() {
            for (e, &p) in exponents.iter().enumerate() {
                let prob = Problem {
                    a: &c.a,
                    m: c.m,
                    n: c.n,
                    b: &c.b,
                    lower: &c.lo,
                    upper: &c.hi,
                    exponent: p,
                    weights: if (round + e) % 2 == 0 { Some(&weights[..c.n]) } else { None },
                };
                let s = solver.solve(&prob, &mut xs[k]);
                let t = cold.solve(&prob, &mut xs[k]);
                for st in [s.status, t.status] {
                    seen[match st {
                        SolveStatus::Optimal => 0,
                        SolveStatus::Infeasible => 1,
                        SolveStatus::MaxIterations => 2,
                        SolveStatus::InvalidInput => 3,
                    }] += 1;
                }
                let _ = (solver.residual()[0], solver.multipliers()[0]);
            }
        }
        let c = &cases[0];
        let prob = Problem::new(&bad_a, c.m, c.n, &c.b, &c.lo, &c.hi, 2.0);
        seen[3] += (solver.solve(&prob, &mut xs[0]).status == SolveStatus::InvalidInput) as usize;
    }
    let after = allocations_on_this_thread();
    assert_eq!(after - before, 0, "solve() allocated {} times", after - before);
    // The counter does see allocations on this thread.
    let probe = std::hint::black_box(Box::new([1u8; 64]));
    assert!(allocations_on_this_thread() > after && probe.len() == 64);
    assert!(seen[0] > 0 && seen[1] > 0 && seen[3] > 0, "paths exercised: {seen:?}");
    println!("statuses (optimal, infeasible, max-iter, invalid): {seen:?}");
}

/// The per-frame step shared by `run_static_optimization` and the design runner
/// (`FrameSolver::solve`, `FrameSolver::solve_extended`, `FrameSolver::effort`) allocates nothing
/// on solved frames: the project's elbow model over its 301-frame flexion, with one extra column.
#[test]
fn frame_solver_does_not_allocate_per_frame() {
    use sinew_analyses::motion::{map_table, MissingCoordinate};
    use sinew_analyses::so::{actuators, build_frames, FrameSolver, FrameStatus, SoSettings};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/elbow");
    let model = sinew_model::io::osim::load_osim(&dir.join("elbow.osim")).unwrap();
    let tree = sinew_kinematics::Tree::new(&model);
    let paths = sinew_kinematics::path::PathSet::new(&model, &tree);
    let file = dir.join("elbow_flexion.mot");
    let t = sinew_model::io::table::Table::read(&file).unwrap();
    let states = map_table(&model, &t, &file).unwrap().states(&model, MissingCoordinate::Zero, &file).unwrap();
    let settings = SoSettings::default();
    let acts = actuators(&model, &paths, &settings).unwrap();
    let frames = build_frames(&model, &tree, &paths, &states, &acts, &settings).unwrap();
    let mut plain = FrameSolver::new(&model, &acts, 0, settings.exponent);
    let mut extended = FrameSolver::new(&model, &acts, 1, settings.exponent);
    let m = frames[0].b.len();
    let n0 = acts.len();
    let mut effort = 0.0;
    let before = allocations_on_this_thread();
    for fr in &frames {
        assert_eq!(plain.solve(fr, &model), FrameStatus::Solved);
        let st = extended.solve_extended(fr, &model, |a, b| {
            // An extra actuator as strong as the first one, and a small known force.
            for r in 0..m {
                a[n0 * m + r] = a[r];
                b[r] -= 0.01 * a[r];
            }
        });
        assert_eq!(st, FrameStatus::Solved);
        effort += plain.effort() + extended.effort();
    }
    let n = allocations_on_this_thread() - before;
    println!("FrameSolver over {} frames (plain and extended): {n} allocations, effort sum {effort}", frames.len());
    assert_eq!(n, 0);
}

/// The counter this binary's allocation checks rely on sees an allocation on this thread.
#[test]
fn the_counter_counts_this_threads_allocations() {
    let before = allocations_on_this_thread();
    let v = std::hint::black_box(vec![1.0_f64; 16]);
    assert_eq!(allocations_on_this_thread() - before, 1, "{v:?}");
}
