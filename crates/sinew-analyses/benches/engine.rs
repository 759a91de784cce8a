//! Engine timings on the OpenSim reference models (arm26 and the thorax-locked
//! thoracoscapular shoulder model), per frame, single thread:
//!
//! * `muscle_analysis_frame/<model>`: kinematics (positions and velocities), every muscle path
//!   (geometry with wrapping, lengthening speed, unit-tension generalized force) and the moment
//!   arms about the MuscleAnalysis coordinates of OpenSim's reference runs, i.e. one frame of
//!   [`run_muscle_analysis`] with [`MomentArmMethod::GeneralizedForce`] (the loop body is
//!   repeated here with the same public calls so a single frame can be timed).
//! * `inverse_dynamics_frame/<model>`: spline evaluation of q, u, u-dot, kinematics and
//!   recursive Newton-Euler, i.e. one frame of `run_inverse_dynamics`.
//! * `static_optimization_frame/<model>`: a whole [`run_static_optimization`] over OpenSim's
//!   window (its setup included) divided by its number of frames; `so_build_frame/<model>`:
//!   [`build_frames`] over that window per frame (target splines, kinematics, paths, mass
//!   matrix, `A` and `b`); `so_solve_frame/<model>`: [`solve_frame`] on one built frame,
//!   warm started from the previous frame.
//! * `model_load/<model>`: `.osim` parse; `model_compile/<model>`: [`Tree::new`] + [`PathSet::new`].
//!
//! The per-frame benchmarks step through the frames of the states file in order (as an
//! analysis does, so the wrap memory carries over), wrapping around at the end.
//!
//! The inputs come from the OpenSim reference folder (`sinew_model::reference`); without it the
//! benchmarks are skipped with a message. `scripts/bench_vs_opensim.py` compares the same
//! quantities with OpenSim 4.6.

use criterion::{criterion_group, criterion_main, Criterion};
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::{map_table, MissingCoordinate, States};
use sinew_analyses::muscle_analysis::{run_muscle_analysis, MomentArmMethod, MuscleAnalysisOptions};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::solver::Solver;
use sinew_analyses::so::{actuators, analysis_rows, build_frames, free_coordinates, run_static_optimization, solve_frame, SoSettings};
use sinew_dynamics::inverse::{inverse_dynamics, DynamicsData};
use sinew_kinematics::constraints::CouplingSolver;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::{ForceKind, Model};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// One benchmark input: a model, the states OpenSim's analysis saw, and the analysis setup.
struct Case {
    /// Short name used in the benchmark ids.
    name: &'static str,
    /// `.osim` file.
    model_file: PathBuf,
    /// Loader options (arm26 needs `Thelen2003Muscle_Deprecated`).
    options: LoadOptions,
    /// `*_states_used.sto` of an OpenSim run.
    states_file: PathBuf,
    /// MuscleAnalysis coordinates of OpenSim's reference run.
    coords: &'static [&'static str],
    /// Analysis window of every analysis (OpenSim's run), s.
    window: (f64, f64),
}

fn cases(r: &Path) -> Vec<Case> {
    vec![
        Case {
            name: "arm26",
            model_file: r.join("arm26/arm26.osim"),
            options: LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) },
            states_file: r.join("arm26/results/muscle_analysis/arm26_states_used.sto"),
            coords: &["r_shoulder_elev", "r_elbow_flex"],
            window: (0.0, 1.0),
        },
        Case {
            name: "thoracoscapular",
            model_file: r.join("thoracoscapular/tsm_thoraxlocked.osim"),
            options: LoadOptions::default(),
            states_file: r.join("thoracoscapular/results/so_nodevice/so_nodevice_states_used.sto"),
            coords: &[
                "clav_prot",
                "clav_elev",
                "scapula_abduction",
                "scapula_elevation",
                "scapula_upward_rot",
                "scapula_winging",
                "plane_elv",
                "shoulder_elv",
                "axial_rot",
            ],
            window: (0.0, 4.0),
        },
    ]
}

/// A loaded case.
struct Loaded {
    model: Model,
    tree: Tree,
    paths: PathSet,
    /// Every row of the states file.
    states: States,
    /// The rows an OpenSim analysis over the window visits.
    frames: Vec<usize>,
    coords: Vec<usize>,
    prepared: PreparedMotion,
}

fn load(c: &Case) -> Loaded {
    let model = load_osim_with(&c.model_file, &c.options).unwrap_or_else(|e| panic!("{}: {e}", c.model_file.display()));
    let table = Table::read(&c.states_file).unwrap();
    let mapped = map_table(&model, &table, &c.states_file).unwrap();
    let states = mapped.states(&model, MissingCoordinate::Zero, &c.states_file).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Default, &c.states_file).unwrap();
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let frames = analysis_rows(&states.time, Some(c.window)).collect();
    let coords = c.coords.iter().map(|n| model.coord_id(n).unwrap_or_else(|| panic!("no coordinate {n}")).idx()).collect();
    Loaded { model, tree, paths, states, frames, coords, prepared }
}

/// One MuscleAnalysis frame (the body of `run_muscle_analysis`'s loop, generalized-force method).
struct MaFrame {
    kin: KinematicsData,
    coupling: CouplingSolver,
    cvec: Vec<Vec<f64>>,
    sel: Vec<usize>,
    data: Vec<PathData>,
    out: Vec<f64>,
}

impl MaFrame {
    fn new(l: &Loaded) -> Self {
        let sel: Vec<usize> = (0..l.paths.paths.len()).filter(|&i| matches!(l.model.forces[l.paths.force[i].idx()].kind, ForceKind::Muscle { .. })).collect();
        let data = sel.iter().map(|&i| PathData::new(&l.paths.paths[i], l.tree.nu)).collect();
        MaFrame {
            kin: KinematicsData::new(&l.tree),
            coupling: CouplingSolver::new(),
            cvec: vec![vec![0.0; l.tree.nu]; l.coords.len()],
            out: vec![0.0; sel.len() * (l.coords.len() + 2)],
            sel,
            data,
        }
    }

    fn run(&mut self, l: &Loaded, f: usize) {
        let (model, tree) = (&l.model, &l.tree);
        let (q, u) = (&l.states.q[f], &l.states.u[f]);
        self.kin.update_positions(tree, q);
        self.kin.update_velocities(tree, u);
        for (ci, &c) in l.coords.iter().enumerate() {
            self.coupling.coupling(model, tree, &self.kin, q, c, &mut self.cvec[ci]);
        }
        let nk = self.sel.len();
        for (k, &pi) in self.sel.iter().enumerate() {
            let p = &l.paths.paths[pi];
            let d = &mut self.data[k];
            d.compute_geometry(model, p, &self.kin, q);
            d.compute_speed(model, p, &self.kin, q, u);
            d.compute_forces(model, tree, p, &self.kin, q);
            self.out[k] = d.length_m;
            self.out[nk + k] = d.lengthening_speed_mps;
            for ci in 0..l.coords.len() {
                self.out[(2 + ci) * nk + k] = self.cvec[ci].iter().zip(&d.unit_generalized_force).map(|(a, b)| a * b).sum();
            }
        }
    }
}

/// One inverse-dynamics frame (the body of `run_inverse_dynamics`'s loop, no external loads).
struct IdFrame {
    kin: KinematicsData,
    dd: DynamicsData,
    q: Vec<f64>,
    u: Vec<f64>,
    udot: Vec<f64>,
    tau: Vec<f64>,
}

impl IdFrame {
    fn new(l: &Loaded) -> Self {
        let nu = l.tree.nu;
        IdFrame {
            kin: KinematicsData::new(&l.tree),
            dd: DynamicsData::new(&l.tree),
            q: vec![0.0; nu],
            u: vec![0.0; nu],
            udot: vec![0.0; nu],
            tau: vec![0.0; nu],
        }
    }

    fn run(&mut self, l: &Loaded, t: f64) {
        l.prepared.state_at(t, &mut self.q, &mut self.u, &mut self.udot);
        self.kin.update_positions(&l.tree, &self.q);
        self.kin.update_velocities(&l.tree, &self.u);
        inverse_dynamics(&l.tree, &self.kin, &self.q, &self.u, &self.udot, true, None, &mut self.dd, &mut self.tau);
    }
}

fn bench(c: &mut Criterion) {
    let r = sinew_model::reference::opensim_reference();
    let cases = cases(&r);
    let loaded: Vec<Loaded> = cases.iter().map(load).collect();

    // Sanity (outside the timing): the per-frame MuscleAnalysis bench computes what
    // run_muscle_analysis does.
    for l in &loaded {
        let f = l.frames[l.frames.len() / 2];
        let one = States { time: vec![l.states.time[f]], q: vec![l.states.q[f].clone()], u: vec![l.states.u[f].clone()] };
        let ma = run_muscle_analysis(
            &l.model,
            &l.tree,
            &l.paths,
            &one,
            &MuscleAnalysisOptions { coords: l.coords.clone(), method: MomentArmMethod::GeneralizedForce, muscles_only: true },
        );
        let mut fr = MaFrame::new(l);
        fr.run(l, f);
        let nk = fr.sel.len();
        for k in 0..nk {
            assert!((fr.out[k] - ma.length_m[0][k]).abs() < 1e-12, "length mismatch in the MuscleAnalysis frame bench");
            for ci in 0..l.coords.len() {
                assert!((fr.out[(2 + ci) * nk + k] - ma.moment_arm_m[ci][0][k]).abs() < 1e-12, "moment-arm mismatch in the MuscleAnalysis frame bench");
            }
        }
        let id = run_inverse_dynamics(&l.model, &l.tree, &l.prepared, Some((l.states.time[f], l.states.time[f])), None);
        let mut idf = IdFrame::new(l);
        idf.run(l, id.time[0]);
        assert!(idf.tau.iter().zip(&id.tau[0]).all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs())), "ID frame bench mismatch");
    }

    {
        let mut g = c.benchmark_group("muscle_analysis_frame");
        for (case, l) in cases.iter().zip(&loaded) {
            let mut fr = MaFrame::new(l);
            let mut i = 0usize;
            g.bench_function(case.name, |b| {
                b.iter(|| {
                    i = (i + 1) % l.frames.len();
                    fr.run(l, l.frames[i]);
                    black_box(&fr.out);
                })
            });
        }
        g.finish();
    }
    {
        let mut g = c.benchmark_group("inverse_dynamics_frame");
        for (case, l) in cases.iter().zip(&loaded) {
            let mut fr = IdFrame::new(l);
            let times: Vec<f64> = l.frames.iter().map(|&f| l.states.time[f]).collect();
            let mut i = 0usize;
            g.bench_function(case.name, |b| {
                b.iter(|| {
                    i = (i + 1) % times.len();
                    fr.run(l, times[i]);
                    black_box(&fr.tau);
                })
            });
        }
        g.finish();
    }
    {
        let mut g = c.benchmark_group("static_optimization_frame");
        // A whole thoracoscapular run takes ~0.2 s; give the run-based groups time for 20 samples.
        g.measurement_time(Duration::from_secs(3));
        for (case, l) in cases.iter().zip(&loaded) {
            let settings = SoSettings { time_range: Some(case.window), ..Default::default() };
            let frames = run_static_optimization(&l.model, &l.tree, &l.paths, &l.states, &settings).unwrap().time.len();
            g.bench_function(case.name, |b| {
                // One criterion iteration = one frame: run whole windows and charge each
                // iteration the measured time per frame.
                b.iter_custom(|iters| {
                    let runs = (iters as usize).div_ceil(frames).max(1);
                    let t0 = Instant::now();
                    for _ in 0..runs {
                        black_box(run_static_optimization(&l.model, &l.tree, &l.paths, &l.states, &settings).unwrap());
                    }
                    let per_frame = t0.elapsed().as_secs_f64() / (runs * frames) as f64;
                    Duration::from_secs_f64(per_frame * iters as f64)
                })
            });
        }
        g.finish();
        // The two halves: building one frame's problem (build_frames over the window, divided by
        // its frames; includes the target splines), and solving one built frame (warm started
        // from the previous frame, stepping through the window in order).
        let mut g = c.benchmark_group("so_build_frame");
        g.measurement_time(Duration::from_secs(3));
        for (case, l) in cases.iter().zip(&loaded) {
            let settings = SoSettings { time_range: Some(case.window), ..Default::default() };
            let acts = actuators(&l.model, &l.paths, &settings).unwrap();
            let frames = build_frames(&l.model, &l.tree, &l.paths, &l.states, &acts, &settings).unwrap().len();
            g.bench_function(case.name, |b| {
                b.iter_custom(|iters| {
                    let runs = (iters as usize).div_ceil(frames).max(1);
                    let t0 = Instant::now();
                    for _ in 0..runs {
                        black_box(build_frames(&l.model, &l.tree, &l.paths, &l.states, &acts, &settings).unwrap());
                    }
                    Duration::from_secs_f64(t0.elapsed().as_secs_f64() / (runs * frames) as f64 * iters as f64)
                })
            });
        }
        g.finish();
        let mut g = c.benchmark_group("so_solve_frame");
        for (case, l) in cases.iter().zip(&loaded) {
            let settings = SoSettings { time_range: Some(case.window), ..Default::default() };
            let acts = actuators(&l.model, &l.paths, &settings).unwrap();
            let free = free_coordinates(&l.model);
            let frames = build_frames(&l.model, &l.tree, &l.paths, &l.states, &acts, &settings).unwrap();
            let lower: Vec<f64> = acts.iter().map(|a| a.bounds[0]).collect();
            let upper: Vec<f64> = acts.iter().map(|a| a.bounds[1]).collect();
            let mut solver = Solver::new(acts.len(), free.len());
            let mut x = vec![0.0; acts.len()];
            let mut i = 0usize;
            g.bench_function(case.name, |b| {
                b.iter(|| {
                    i = (i + 1) % frames.len();
                    let fr = &frames[i];
                    black_box(solve_frame(&mut solver, &fr.a, &fr.b, free.len(), &lower, &upper, settings.exponent, &free, &l.model, fr.valid, &mut x))
                })
            });
        }
        g.finish();
    }
    {
        let mut g = c.benchmark_group("model_load");
        for case in &cases {
            g.bench_function(case.name, |b| b.iter(|| black_box(load_osim_with(&case.model_file, &case.options).unwrap())));
        }
        g.finish();
        let mut g = c.benchmark_group("model_compile");
        for (case, l) in cases.iter().zip(&loaded) {
            g.bench_function(case.name, |b| {
                b.iter(|| {
                    let tree = Tree::new(&l.model);
                    black_box(PathSet::new(&l.model, &tree))
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
