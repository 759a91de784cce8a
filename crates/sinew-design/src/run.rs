//! Running a study: the search strategy asks designs, the engine evaluates each batch in
//! parallel, and every evaluation becomes a row of the results. A run can be a shard of a
//! larger one (grid: a fixed partition of the ids; GA/CMA-ES: an independent restart with seed
//! `seed + shard`). Writing the results is [`crate::output`]'s job.

use crate::runner::{DesignResult, Engine};
use crate::search::{cmaes, genetic, grid, shard_of, CmaesSettings, Feasibility, GaSettings, Strategy};
use crate::spec::SearchKind;
use crate::study::Study;

/// One evaluated design.
#[derive(Clone, Debug)]
pub struct Row {
    /// Candidate id (grid index for grids).
    pub id: usize,
    /// Result.
    pub result: DesignResult,
}

/// The outcome of a run.
pub struct StudyRun {
    /// Evaluated designs, in evaluation order (grids: ascending id).
    pub rows: Vec<Row>,
    /// Index into `rows` of the best design: the lowest finite score among the designs that
    /// solved every frame (`None` if no design did).
    pub best: Option<usize>,
    /// Designs skipped because they fall in an excluded region.
    pub excluded: usize,
    /// Strategy name.
    pub strategy: &'static str,
}

/// True if `x` lies in none of the study's excluded boxes.
pub fn feasible(study: &Study, x: &[f64]) -> bool {
    study.search.feasible(x)
}

/// The study's excluded boxes as a strategy feasibility predicate.
fn feasibility(study: &Study) -> Feasibility {
    let search = study.search.clone();
    Box::new(move |x: &[f64]| search.feasible(x))
}

/// Runs the search (optionally as shard `shard` of `shards`), reporting progress as designs finish.
pub fn run_study(engine: &Engine, shard: Option<(usize, usize)>, progress: &(dyn Fn(usize, usize) + Sync)) -> StudyRun {
    let study = &*engine.study;
    let vars = &study.variables;
    let s = &study.search;
    let (si, sn) = shard.unwrap_or((0, 1));
    let mut excluded = 0;
    let mut strategy: Box<dyn Strategy> = match s.kind {
        SearchKind::Ga => {
            let g = GaSettings { population: s.population, generations: s.generations, seed: s.seed, ..GaSettings::default() }.reseeded(si);
            Box::new(genetic(vars, g).with_feasibility(feasibility(study)))
        }
        SearchKind::Cmaes => {
            let c = CmaesSettings { max_evaluations: s.budget, seed: s.seed, ..CmaesSettings::default() }.reseeded(si);
            Box::new(cmaes(vars, None, c))
        }
        SearchKind::Grid => {
            let g = grid(vars);
            if !s.exclude.is_empty() {
                excluded = (0..g.len()).filter(|&id| shard_of(id, si, sn) && !feasible(study, &g.point(id).unwrap())).count();
            }
            Box::new(g.sharded(si, sn).with_feasibility(feasibility(study)))
        }
    };
    let name = strategy.name();
    let mut rows: Vec<Row> = Vec::new();
    let done = std::sync::atomic::AtomicUsize::new(0);
    loop {
        let batch = strategy.ask();
        if batch.is_empty() {
            break;
        }
        let xs: Vec<Vec<f64>> = batch.iter().map(|c| c.x.clone()).collect();
        let total = rows.len() + xs.len();
        let results = engine.evaluate_all(&xs, &|k| {
            let d = done.fetch_add(k, std::sync::atomic::Ordering::Relaxed) + k;
            progress(d, total);
        });
        // A design with failed frames is told as failed: the strategies never steer toward it.
        let told: Vec<(usize, f64)> = batch.iter().zip(&results).map(|(c, r)| (c.id, if r.failed_frames() == 0 { r.score } else { f64::INFINITY })).collect();
        strategy.tell(&told);
        for (c, r) in batch.into_iter().zip(results) {
            rows.push(Row { id: c.id, result: r });
        }
    }
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.result.eligible())
        .min_by(|a, b| a.1.result.score.partial_cmp(&b.1.result.score).unwrap().then(a.1.id.cmp(&b.1.id)))
        .map(|(i, _)| i);
    StudyRun { rows, best, excluded, strategy: name }
}

/// The variables of `x` that sit on a bound of their range (grid or continuous search): the
/// optimum may lie beyond it. Fixed variables (lower = upper) are not reported.
pub fn on_boundary(study: &Study, x: &[f64]) -> Vec<(String, f64)> {
    study
        .variables
        .iter()
        .zip(x)
        .filter(|(v, _)| v.upper > v.lower)
        .filter(|(v, xi)| {
            let tol = 1e-9 * (v.upper - v.lower);
            (**xi - v.lower).abs() <= tol || (v.upper - **xi).abs() <= tol
        })
        .map(|(v, xi)| (v.name.clone(), *xi))
        .collect()
}
