//! `sinew bench`: wall-clock timings of the engine on one model and states file, printed as
//! JSON on stdout, for comparison with OpenSim (`scripts/bench_vs_opensim.py`).
//!
//! Everything runs on the calling thread (sinew's analyses are single-threaded). Each
//! measurement is repeated `--repeats` times after one untimed warm-up run, and the median,
//! minimum and maximum are reported. Timed pieces:
//!
//! * `load`: `.osim` parse into a [`sinew_model::Model`] (OpenSim: `osim.Model(file)`), and
//!   `compile`: [`Tree::new`] + [`PathSet::new`] (the part of OpenSim's `initSystem` sinew has).
//! * `prepare`: reading the states file, mapping it onto the model and forming the per-frame
//!   states (MuscleAnalysis, SO) or the coordinate splines (ID).
//! * `muscle_analysis`: [`run_muscle_analysis`] over the frames in the time range (lengths,
//!   lengthening speeds and moment arms of every muscle about the chosen coordinates).
//! * `inverse_dynamics`: [`run_inverse_dynamics`] over the spline sample times in the range.
//! * `static_optimization`: [`run_static_optimization`] over the range (its own setup,
//!   target splines and actuator compilation included), plus a 1-frame run to separate the
//!   fixed cost from the marginal cost per frame, and its two halves timed apart:
//!   [`build_frames`] (targets, kinematics, paths, mass matrix, `A` and `b` of every frame) and
//!   [`solve_frame`] over the built frames in order (warm started, as in a run).
//!
//! `per_frame_ms` is the run time divided by the number of frames; `end_to_end_per_frame_ms`
//! adds `prepare` (and for SO nothing else is needed), which is what OpenSim's `tool.run()`
//! divided by its frames also includes (besides writing files and logging).

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::{map_table_with, MissingCoordinate, States};
use sinew_analyses::muscle_analysis::{run_muscle_analysis, unlocked_coordinates, MomentArmMethod, MuscleAnalysisOptions};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::solver::Solver;
use sinew_analyses::so::{actuators, analysis_rows, build_frames, free_coordinates, run_static_optimization, solve_frame, SoSettings};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::Model;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The `.osim` model.
    #[arg(long)]
    pub model: PathBuf,
    /// States (`.sto`, e.g. OpenSim's `*_states_used.sto`) or coordinates (`.mot`) file.
    #[arg(long)]
    pub states: PathBuf,
    /// Read every muscle as this OpenSim class (e.g. `Thelen2003Muscle_Deprecated`).
    #[arg(long)]
    pub muscle_type: Option<String>,
    /// Comma-separated coordinates for the MuscleAnalysis moment arms (default: every unlocked coordinate).
    #[arg(long, value_delimiter = ',')]
    pub coords: Vec<String>,
    /// First time of every analysis, s (default: the first row).
    #[arg(long)]
    pub start: Option<f64>,
    /// Last time of every analysis, s (default: the last row).
    #[arg(long)]
    pub end: Option<f64>,
    /// Timed repeats of each measurement (after one untimed warm-up run); the median is reported.
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// MuscleAnalysis moment-arm method: `generalized-force` (OpenSim's) or `length-derivative`.
    #[arg(long, default_value = "generalized-force")]
    pub ma_method: String,
    /// Skip these analyses (comma-separated: `ma`, `id`, `so`).
    #[arg(long, value_delimiter = ',')]
    pub skip: Vec<String>,
}

/// Median of a set of values (NaN for none).
fn median(samples: &[f64]) -> f64 {
    let mut v = samples.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median, minimum and maximum (ms) of a set of durations (s).
fn stats_ms(samples: &[f64]) -> Value {
    let ms: Vec<f64> = samples.iter().map(|s| s * 1e3).collect();
    let min = ms.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    json!({"median": median(&ms), "min": min, "max": max, "samples": ms.len()})
}

/// Runs `f` once untimed, then `repeats` times timed; returns the durations in seconds and the last result.
fn time_repeated<T>(repeats: usize, mut f: impl FnMut() -> T) -> (Vec<f64>, T) {
    let mut last = black_box(f());
    let mut out = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t0 = Instant::now();
        last = black_box(f());
        out.push(t0.elapsed().as_secs_f64());
    }
    (out, last)
}

/// The per-frame states of a mapped states file, as `sinew muscle-analysis` and the SO
/// conformance tests form them (speeds from the file's `/speed` columns where present).
fn states_of(model: &Model, path: &Path) -> Result<States> {
    let table = Table::read(path)?;
    let mapped = map_table_with(model, &table, path, true)?;
    Ok(mapped.states(model, MissingCoordinate::Zero, path)?)
}

/// The frames of `states` an OpenSim analysis visits for `[start, end]` (from the last row at
/// or before the start to the last row at or before the end, as static optimization does).
fn window(states: &States, range: Option<(f64, f64)>) -> States {
    let rows = analysis_rows(&states.time, range);
    States { time: states.time[rows.clone()].to_vec(), q: states.q[rows.clone()].to_vec(), u: states.u[rows].to_vec() }
}

/// Times the engine and prints the JSON report.
pub fn run(a: Args) -> Result<()> {
    if a.repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let method = match a.ma_method.as_str() {
        "generalized-force" => MomentArmMethod::GeneralizedForce,
        "length-derivative" => MomentArmMethod::LengthDerivative,
        other => bail!("--ma-method must be generalized-force or length-derivative, not '{other}'"),
    };
    for s in &a.skip {
        if !["ma", "id", "so"].contains(&s.as_str()) {
            bail!("--skip takes ma, id and so, not '{s}'");
        }
    }
    let skip = |k: &str| a.skip.iter().any(|s| s == k);
    let opts = LoadOptions { muscle_type: a.muscle_type.clone() };
    let range = super::common::time_window(a.start, a.end)?;
    let r = a.repeats;

    // Model load and compile. Loading is cheap, so it gets more repeats.
    let load_repeats = r.max(15);
    let (load_s, model) = time_repeated(load_repeats, || load_osim_with(&a.model, &opts));
    let model = model?;
    let (compile_s, (tree, paths)) = time_repeated(load_repeats, || {
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        (tree, paths)
    });
    let n_muscles = paths.force.iter().filter(|f| matches!(model.forces[f.idx()].kind, sinew_model::ForceKind::Muscle { .. })).count();

    let (prep_s, prepared) = time_repeated(r, || states_of(&model, &a.states));
    let all_states = prepared?;
    let mut report = json!({
        "model": model.name,
        "model_file": a.model.file_name().map(|s| s.to_string_lossy().to_string()),
        "states_file": a.states.file_name().map(|s| s.to_string_lossy().to_string()),
        "threads": 1,
        "repeats": r,
        "statistic": "median of repeats after one warm-up run",
        "nq": model.nq(),
        "muscles": n_muscles,
        "paths": paths.paths.len(),
        "load_ms": stats_ms(&load_s),
        "compile_ms": stats_ms(&compile_s),
        "prepare_states_ms": stats_ms(&prep_s),
    });
    let prep_med = median(&prep_s);

    if !skip("ma") {
        let coords: Vec<usize> = if a.coords.is_empty() {
            unlocked_coordinates(&model)
        } else {
            a.coords
                .iter()
                .map(|c| model.coord_id(c).map(|i| i.idx()).with_context(|| format!("model '{}' has no coordinate '{c}'", model.name)))
                .collect::<Result<_>>()?
        };
        let states = window(&all_states, range);
        if states.is_empty() {
            bail!("no frame of {} lies in the time range", a.states.display());
        }
        let ma_opts = MuscleAnalysisOptions { coords: coords.clone(), method, muscles_only: true };
        let (s, _) = time_repeated(r, || run_muscle_analysis(&model, &tree, &paths, &states, &ma_opts));
        let n = states.len() as f64;
        let per: Vec<f64> = s.iter().map(|x| x / n).collect();
        report["muscle_analysis"] = json!({
            "frames": states.len(),
            "muscles": n_muscles,
            "coordinates": coords.iter().map(|c| model.coordinates[*c].name.clone()).collect::<Vec<_>>(),
            "method": a.ma_method,
            "run_ms": stats_ms(&s),
            "per_frame_ms": stats_ms(&per),
            "end_to_end_per_frame_ms": (median(&s) + prep_med) * 1e3 / n,
        });
    }

    if !skip("id") {
        let (ps, prepared) = time_repeated(r, || {
            let table = Table::read(&a.states)?;
            let mapped = map_table_with(&model, &table, &a.states, true)?;
            anyhow::Ok(PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Default, &a.states)?)
        });
        let prepared = prepared?;
        let (s, res) = time_repeated(r, || run_inverse_dynamics(&model, &tree, &prepared, range, None));
        let n = res.time.len().max(1) as f64;
        let per: Vec<f64> = s.iter().map(|x| x / n).collect();
        report["inverse_dynamics"] = json!({
            "frames": res.time.len(),
            "prepare_ms": stats_ms(&ps),
            "run_ms": stats_ms(&s),
            "per_frame_ms": stats_ms(&per),
            "end_to_end_per_frame_ms": (median(&s) + median(&ps)) * 1e3 / n,
        });
    }

    if !skip("so") {
        let settings = SoSettings { time_range: range, ..Default::default() };
        let (s, res) = time_repeated(r, || run_static_optimization(&model, &tree, &paths, &all_states, &settings));
        let res = res.map_err(|e| anyhow::anyhow!("{}: {e}", a.model.display()))?;
        let n = res.time.len();
        // One-frame run at the first frame of the range: the fixed cost of a run.
        let t_first = res.time.first().copied().unwrap_or(0.0);
        let one = SoSettings { time_range: Some((t_first, t_first)), ..Default::default() };
        let (s1, _) = time_repeated(r, || run_static_optimization(&model, &tree, &paths, &all_states, &one));
        // The two halves of a run: building every frame's problem (targets, kinematics, paths,
        // mass matrix, A and b) and solving them in sequence (warm started, as in a run).
        let acts = actuators(&model, &paths, &settings).map_err(|e| anyhow::anyhow!(e))?;
        let free = free_coordinates(&model);
        let (sb, frames) = time_repeated(r, || build_frames(&model, &tree, &paths, &all_states, &acts, &settings));
        let frames = frames.map_err(|e| anyhow::anyhow!(e))?;
        let lower: Vec<f64> = acts.iter().map(|a| a.bounds[0]).collect();
        let upper: Vec<f64> = acts.iter().map(|a| a.bounds[1]).collect();
        let (ss, _) = time_repeated(r, || {
            let mut solver = Solver::new(acts.len(), free.len());
            let mut x = vec![0.0; acts.len()];
            for fr in &frames {
                black_box(solve_frame(&mut solver, &fr.a, &fr.b, free.len(), &lower, &upper, settings.exponent, &free, &model, fr.valid, &mut x));
            }
        });
        let nf = n.max(1) as f64;
        let per: Vec<f64> = s.iter().map(|x| x / nf).collect();
        let marginal = if n > 1 { (median(&s) - median(&s1)) * 1e3 / (n - 1) as f64 } else { f64::NAN };
        report["static_optimization"] = json!({
            "frames": n,
            "actuators": res.names.len(),
            "failed_frames": res.failed_frames(),
            "effort_integral": res.effort_integral(),
            "run_ms": stats_ms(&s),
            "one_frame_run_ms": stats_ms(&s1),
            "per_frame_ms": stats_ms(&per),
            "marginal_per_frame_ms": marginal,
            "build_per_frame_ms": median(&sb) * 1e3 / nf,
            "solve_per_frame_ms": median(&ss) * 1e3 / nf,
            "end_to_end_per_frame_ms": (median(&s) + prep_med) * 1e3 / nf,
        });
    }
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
