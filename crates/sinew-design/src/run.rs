//! Running a study: the search strategy asks designs, the engine evaluates each batch in
//! parallel, and every evaluation becomes a row of `results.csv`; the best design is written
//! to `best.toml`. A run can be a shard of a larger one (grid: a fixed partition of the ids;
//! GA/CMA-ES: an independent restart with seed `seed + shard`).

use crate::runner::{DesignResult, Engine};
use crate::search::{cmaes, genetic, grid, shard_of, CmaesSettings, Feasibility, GaSettings, Strategy};
use crate::study::Study;
use std::fmt::Write as _;
use std::path::Path;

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
    /// Index into `rows` of the best design.
    pub best: Option<usize>,
    /// Designs skipped because they fall in an excluded region.
    pub excluded: usize,
    /// Strategy name.
    pub strategy: &'static str,
}


/// True if `x` lies in none of the excluded boxes of `search` (variables in `vars` order).
fn outside_excluded(search: &crate::spec::SearchSpec, vars: &[crate::study::Variable], x: &[f64]) -> bool {
    !search.exclude.iter().any(|ex| ex.iter().all(|(name, [lo, hi])| vars.iter().position(|v| &v.name == name).is_some_and(|i| x[i] >= *lo && x[i] <= *hi)))
}

/// True if `x` lies in none of the study's excluded boxes.
pub fn feasible(study: &Study, x: &[f64]) -> bool {
    outside_excluded(&study.search, &study.variables, x)
}

/// The study's excluded boxes as a strategy feasibility predicate.
fn feasibility(study: &Study) -> Feasibility {
    let (search, vars) = (study.search.clone(), study.variables.clone());
    Box::new(move |x: &[f64]| outside_excluded(&search, &vars, x))
}

/// Runs the search (optionally as shard `shard` of `shards`), reporting progress as designs finish.
pub fn run_study(engine: &Engine, shard: Option<(usize, usize)>, progress: &(dyn Fn(usize, usize) + Sync)) -> StudyRun {
    let study = engine.study;
    let vars = &study.variables;
    let seed = study.search.seed.unwrap_or(0);
    let (si, sn) = shard.unwrap_or((0, 1));
    let mut excluded = 0;
    let strategy: Box<dyn Strategy> = match study.search.kind.as_deref().unwrap_or("grid") {
        "ga" => {
            let s = GaSettings { population: study.search.population.unwrap_or(40), generations: study.search.generations.unwrap_or(30), seed, ..GaSettings::default() }.reseeded(si);
            Box::new(genetic(vars, s).with_feasibility(feasibility(study)))
        }
        "cmaes" => {
            let s = CmaesSettings { max_evaluations: study.search.budget.unwrap_or(400), seed, ..CmaesSettings::default() }.reseeded(si);
            Box::new(cmaes(vars, None, s))
        }
        _ => {
            let g = grid(vars);
            excluded = (0..g.len()).filter(|&id| shard_of(id, si, sn) && !feasible(study, &g.point(id).unwrap())).count();
            Box::new(g.sharded(si, sn).with_feasibility(feasibility(study)))
        }
    };
    let mut strategy = strategy;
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
        let told: Vec<(usize, f64)> = batch.iter().zip(&results).map(|(c, r)| (c.id, r.score)).collect();
        strategy.tell(&told);
        for (c, r) in batch.into_iter().zip(results) {
            rows.push(Row { id: c.id, result: r });
        }
    }
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.result.score.is_finite())
        .min_by(|a, b| a.1.result.score.partial_cmp(&b.1.result.score).unwrap().then(a.1.id.cmp(&b.1.id)))
        .map(|(i, _)| i);
    StudyRun { rows, best, excluded, strategy: name }
}

/// The CSV header of `results.csv`.
pub fn csv_header(engine: &Engine) -> String {
    let study = engine.study;
    let mut h = String::from("design");
    for v in &study.variables {
        write!(h, ",{}", v.name).unwrap();
    }
    h.push_str(",score");
    for m in &engine.motions {
        write!(h, ",{0}_{1},{0}_{1}_baseline,{0}_score,{0}_effort_ratio,{0}_failed_frames", m.name, study.objective.kind).unwrap();
    }
    h
}

/// One CSV line of a design.
pub fn csv_row(engine: &Engine, row: &Row) -> String {
    let study = engine.study;
    let mut s = format!("{}", row.id);
    for v in &row.result.x {
        write!(s, ",{v}").unwrap();
    }
    write!(s, ",{}", row.result.score).unwrap();
    for (mi, m) in engine.motions.iter().enumerate() {
        let e = &row.result.evaluations[mi];
        let k = &study.objective.kind;
        let (val, base) = if k == "weighted" { (row.result.scores[mi], 1.0) } else { (e.metrics.get(k), m.baseline.metrics.get(k)) };
        let er = crate::objective::ratio(e.metrics.effort, m.baseline.metrics.effort);
        write!(s, ",{val},{base},{},{er},{}", row.result.scores[mi], e.failed_frames).unwrap();
    }
    s
}

/// Writes `results.csv` (rows sorted by design id) and `best.toml` into `dir`.
pub fn write_results(engine: &Engine, run: &StudyRun, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut rows: Vec<&Row> = run.rows.iter().collect();
    rows.sort_by_key(|r| r.id);
    let mut csv = csv_header(engine);
    csv.push('\n');
    for r in rows {
        csv.push_str(&csv_row(engine, r));
        csv.push('\n');
    }
    std::fs::write(dir.join("results.csv"), csv)?;
    std::fs::write(dir.join("study.toml"), &engine.study.text)?;
    if let Some(b) = run.best {
        std::fs::write(dir.join("best.toml"), best_toml(engine, &run.rows[b]))?;
        write_series(engine, &run.rows[b].result.x, dir)?;
    }
    Ok(())
}

/// Writes `series_<motion>.json`: the per-frame series of the no-device baseline and of the
/// design `x` (controls, device force/length/speed/power, interface forces, joint reaction), for
/// plots and reports; and `interfaces_<motion>.csv` with the forces the design's path devices
/// apply at their attachments, via points and wrap surfaces.
pub fn write_series(engine: &Engine, x: &[f64], dir: &Path) -> std::io::Result<()> {
    let devices = engine.study.devices_at(&engine.tree, x);
    for (mi, m) in engine.motions.iter().enumerate() {
        let base = engine.evaluate_motion(&[], mi, true);
        let best = engine.evaluate_motion(&devices, mi, true);
        let doc = serde_json::json!({
            "motion": m.name,
            "design": x,
            "variables": engine.study.variables.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
            "baseline": base.series,
            "best": best.series,
            "baseline_metrics": base.metrics,
            "best_metrics": best.metrics,
        });
        std::fs::write(dir.join(format!("series_{}.json", m.name)), serde_json::to_string(&doc).map_err(std::io::Error::other)?)?;
        if let Some(se) = best.series.as_ref() {
            if se.interface_names.iter().any(|n| !n.is_empty()) {
                std::fs::write(dir.join(format!("interfaces_{}.csv", m.name)), interfaces_csv(se))?;
            }
        }
    }
    Ok(())
}

/// The device interface forces of a series as CSV: time, then per device and slot (path points,
/// wrap surfaces, cuffs) the ground components and magnitude (N) it applies there.
fn interfaces_csv(se: &crate::runner::Series) -> String {
    let mut s = String::from("time");
    let area = |di: usize, k: usize| se.interface_areas_m2.get(di).and_then(|a| a.get(k)).copied().flatten();
    for (di, names) in se.interface_names.iter().enumerate() {
        for (k, n) in names.iter().enumerate() {
            for c in ["fx", "fy", "fz", "magnitude"] {
                write!(s, ",{}/{n}/{c}_N", se.device_names[di]).unwrap();
            }
            if area(di, k).is_some() {
                write!(s, ",{}/{n}/pressure_kPa", se.device_names[di]).unwrap();
            }
        }
    }
    s.push('\n');
    for (fi, t) in se.time.iter().enumerate() {
        write!(s, "{t}").unwrap();
        for (di, dev) in se.interfaces[fi].iter().enumerate() {
            for (k, f) in dev.iter().enumerate() {
                let mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                // (+ 0.0 writes a negative zero as 0)
                write!(s, ",{},{},{},{mag}", f[0] + 0.0, f[1] + 0.0, f[2] + 0.0).unwrap();
                if let Some(a) = area(di, k) {
                    write!(s, ",{}", mag / a * 1e-3).unwrap();
                }
            }
        }
        s.push('\n');
    }
    s
}

/// `best.toml`: the best design's values and scores, then the study file with every `"$var"`
/// replaced by the best value (a ready-to-run single-design study).
pub fn best_toml(engine: &Engine, row: &Row) -> String {
    let study = engine.study;
    let mut s = String::from("# Best design of the study; the study file follows with the values substituted.\n[best]\n");
    writeln!(s, "design = {}", row.id).unwrap();
    writeln!(s, "score = {}", row.result.score).unwrap();
    for (v, x) in study.variables.iter().zip(&row.result.x) {
        writeln!(s, "{} = {x}", v.name).unwrap();
    }
    for (mi, m) in engine.motions.iter().enumerate() {
        writeln!(s, "{}_score = {}", m.name, row.result.scores[mi]).unwrap();
        writeln!(s, "{}_failed_frames = {}", m.name, row.result.evaluations[mi].failed_frames).unwrap();
    }
    let mut text = study.text.clone();
    for (v, x) in study.variables.iter().zip(&row.result.x) {
        text = text.replace(&format!("\"${}\"", v.name), &format!("{x}"));
    }
    s.push_str("\n# ---- study with the best values ----\n");
    for line in text.lines() {
        writeln!(s, "# {line}").unwrap();
    }
    s
}
