//! `sinew study FILE.toml --out DIR [--shard I/N]`: evaluate a device design study (or one shard
//! of it); `sinew study merge SHARD_DIR... --out DIR` joins shards; `sinew study slurm FILE.toml`
//! prints a Slurm driver script (job array + dependent merge job).

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use sinew_design::merge::ShardInfo;
use sinew_design::output::{objective_baselines, write_results};
use sinew_design::run::{on_boundary, run_study};
use sinew_design::runner::Engine;
use sinew_design::study::{Limits, Study};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments. `sinew study FILE --out DIR` runs a study; the subcommands `merge` and `slurm`
/// (recognized only as the first word after `study`) handle sharded runs.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// The study file (TOML; see examples/).
    #[arg(required = true)]
    pub file: Option<PathBuf>,
    /// Output folder for results.csv, best.toml, series_<motion>.json, study.toml and shard.json.
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
    /// Evaluate shard I of N (`I/N`, 0-based); defaults to SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Do not write plots and report.html (see `sinew report`).
    #[arg(long)]
    pub no_report: bool,
    /// Accept a study of up to N design-frames (designs x frames; default 10^8; `[study] max_design_frames` in the file wins).
    #[arg(long)]
    pub max_design_frames: Option<u64>,
    /// Accept generated motions of up to N frames (default 10^6; `[study] max_motion_frames` in the file wins).
    #[arg(long)]
    pub max_motion_frames: Option<u64>,
}

/// Subcommands of `sinew study`.
#[derive(clap::Subcommand)]
pub enum StudyCommand {
    /// Merge the output folders of shards 0..N of one study into the output of a single run.
    Merge(super::study_merge::MergeArgs),
    /// Print a driver script that submits the study as a Slurm job array plus a dependent merge job.
    Slurm(super::study_merge::SlurmArgs),
}

fn parse_shard(a: &Args) -> Result<Option<(usize, usize)>> {
    let spec = match (&a.shard, std::env::var("SLURM_ARRAY_TASK_ID"), std::env::var("SLURM_ARRAY_TASK_COUNT")) {
        (Some(s), _, _) => s.clone(),
        (None, Ok(i), Ok(n)) => format!("{i}/{n}"),
        _ => return Ok(None),
    };
    let (i, n) = spec.split_once('/').with_context(|| format!("--shard must be I/N, got '{spec}'"))?;
    let (i, n): (usize, usize) =
        (i.trim().parse().with_context(|| format!("shard index '{i}'"))?, n.trim().parse().with_context(|| format!("shard count '{n}'"))?);
    if n == 0 || i >= n {
        bail!("shard {i}/{n} is out of range: the index must be in 0..{n}");
    }
    Ok(Some((i, n)))
}

/// Runs the study.
pub fn run(a: Args) -> Result<()> {
    match a.command {
        Some(StudyCommand::Merge(m)) => return super::study_merge::merge(m),
        Some(StudyCommand::Slurm(s)) => return super::study_merge::slurm(s),
        None => {}
    }
    let shard = parse_shard(&a)?;
    let (Some(file), Some(out)) = (a.file.clone(), a.out.clone()) else {
        bail!("usage: sinew study FILE.toml --out DIR");
    };
    if let Some(t) = a.threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().ok();
    }
    let defaults = Limits::default();
    let limits = Limits {
        max_design_frames: a.max_design_frames.unwrap_or(defaults.max_design_frames),
        max_motion_frames: a.max_motion_frames.unwrap_or(defaults.max_motion_frames),
    };
    let text = std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?;
    if sinew_design::hybrid_study::is_hybrid_study(&text) {
        return run_hybrid_study(&file, &text, &out);
    }
    let studies = Study::load_subjects_with(&file, limits).map_err(|e| anyhow::anyhow!("invalid study file:\n{e}"))?;
    let many = studies.len() > 1 || studies.iter().any(|s| s.subject.is_some());
    let study_name = studies.first().map(|s| s.name.clone()).unwrap_or_default();
    for s in &studies {
        for w in &s.warnings {
            eprintln!("warning: {}{w}", s.subject.as_ref().map(|n| format!("subject '{n}': ")).unwrap_or_default());
        }
    }
    let mut scores = Vec::new();
    for study in studies {
        match study.subject.clone() {
            // One output folder per subject.
            Some(name) if many => {
                println!("subject '{name}':");
                let rows = run_one(study, &out.join(&name), shard, &a)?;
                scores.push((name, rows));
            }
            _ => {
                run_one(study, &out, shard, &a)?;
            }
        }
    }
    if many {
        let path = out.join("subjects.csv");
        let mut buf = Vec::new();
        sinew_design::output::write_subjects_csv(&scores, &mut buf)?;
        std::fs::write(&path, buf).with_context(|| format!("writing {}", path.display()))?;
        match sinew_design::subject::robust_design(&scores) {
            Some((id, s, worst)) => println!("robust design over {} subjects: {id} (worst score {s:.6}, on subject '{worst}')", scores.len()),
            None => println!("no design solved every frame of every subject"),
        }
        println!("wrote {}", path.display());
        if !a.no_report {
            let html = sinew_report::subjects::write_subjects_report(&out, &study_name)?;
            println!("wrote {}", html.display());
        }
    }
    Ok(())
}

/// Runs one compiled study (one subject) into `out`; returns each design's (id, score, failed frames).
fn run_one(study: Study, out: &std::path::Path, shard: Option<(usize, usize)>, a: &Args) -> Result<Vec<(usize, f64, usize)>> {
    let out = out.to_path_buf();
    let t0 = std::time::Instant::now();
    let engine = Engine::new(study)?;
    let study = engine.study.clone();
    let prep = t0.elapsed().as_secs_f64();
    let objective = study.objective.kind.name();
    for (m, (_, base)) in engine.motions.iter().zip(objective_baselines(&engine)) {
        println!("motion '{}': {} frames, no-device {objective} {base:.6}, {} failed frames", m.name, m.frames.len(), m.baseline.failed_frames);
    }
    // A bar on a terminal; a progress line every few seconds otherwise (logs, pipes, batch jobs).
    let terminal = std::io::stdout().is_terminal();
    let bar = if terminal { ProgressBar::new(0) } else { ProgressBar::hidden() };
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} designs, {per_sec}, ETA {eta}").unwrap());
    let t1 = std::time::Instant::now();
    // Seconds between progress lines (SINEW_PROGRESS_INTERVAL_S, default 5).
    let interval = std::env::var("SINEW_PROGRESS_INTERVAL_S").ok().and_then(|v| v.parse::<f64>().ok()).filter(|v| *v >= 0.0).unwrap_or(5.0);
    // (time of the last line, most designs done so far: workers report out of order)
    let last_line = std::sync::Mutex::new((std::time::Instant::now(), 0usize));
    let run = run_study(&engine, shard, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if !terminal {
            let mut last = last_line.lock().unwrap();
            last.1 = last.1.max(done);
            if last.0.elapsed().as_secs_f64() >= interval {
                last.0 = std::time::Instant::now();
                let dt = t1.elapsed().as_secs_f64();
                println!("progress: {}/{total} designs in {dt:.0} s ({:.1} designs/s)", last.1, last.1 as f64 / dt.max(1e-9));
            }
        }
    });
    bar.finish_and_clear();
    let dt = t1.elapsed().as_secs_f64();
    write_results(&engine, &run, &out)?;
    ShardInfo::of_run(&engine, &run, shard).write(&out).with_context(|| format!("writing {}", out.join(sinew_design::merge::SHARD_FILE).display()))?;
    println!(
        "{} designs ({} search{}, {} excluded) in {:.2} s ({:.1} designs/s; caches built in {:.2} s)",
        run.rows.len(),
        run.strategy,
        shard.map(|(i, n)| format!(", shard {i}/{n}")).unwrap_or_default(),
        run.excluded,
        dt,
        run.rows.len() as f64 / dt.max(1e-9),
        prep
    );
    println!("wrote {}", out.join("results.csv").display());
    let Some(b) = run.best else {
        let failed = run.rows.iter().filter(|r| r.result.failed_frames() > 0).count();
        bail!(
            "no design solved every frame ({failed} of {} designs have failed frames; see the failed_frames columns of {}): the devices as specified cannot be evaluated (check their points, values and the loads)",
            run.rows.len(),
            out.join("results.csv").display()
        );
    };
    let r = &run.rows[b].result;
    let vars: Vec<String> = study.variables.iter().enumerate().map(|(i, v)| format!("{} = {}", v.name, sinew_design::output::design_value(r.x[i]))).collect();
    let unit = if study.objective.ratio { " (ratio to no device)" } else { "" };
    println!("best design {}: {} -> {objective} = {:.6}{unit}", run.rows[b].id, vars.join(", "), r.score);
    for (name, x) in on_boundary(&study, &r.x) {
        eprintln!("warning: the best design has {name} = {x} on the bound of its range: the optimum may lie outside it (widen the range to check)");
    }
    println!("wrote {}", out.join("best.toml").display());
    if !a.no_report {
        // The results are written: a failed report is a warning, not a failed study.
        if let Err(e) = super::report::write(&out) {
            eprintln!("warning: {e:#}");
        }
    }
    Ok(run.rows.iter().map(|r| (r.id, r.result.score, r.result.failed_frames())).collect())
}

/// `[study] evaluation = "hybrid"`: one hybrid run per grid point, in parallel; writes results.csv.
fn run_hybrid_study(file: &std::path::Path, text: &str, out: &std::path::Path) -> Result<()> {
    let study = sinew_design::hybrid_study::HybridStudy::from_toml_str(text, file).map_err(|e| anyhow::anyhow!("invalid study file:\n{e}"))?;
    let clock = std::time::Instant::now();
    let (designs, path) = study.run_to(out).with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {}", path.display());
    let failed = designs.iter().filter(|d| d.objectives.is_err()).count();
    let best = designs.iter().filter(|d| d.objectives.is_ok()).min_by(|a, b| a.score.total_cmp(&b.score));
    match best {
        Some(d) => println!(
            "{} hybrid designs ({failed} failed) in {:.2} s: best {} (score {:.6}) at {}",
            designs.len(),
            clock.elapsed().as_secs_f64(),
            d.id,
            d.score,
            study.variables.iter().zip(&d.x).map(|(v, x)| format!("{} = {x}", v.name)).collect::<Vec<_>>().join(", ")
        ),
        None => println!("{} hybrid designs, all failed (see results.csv)", designs.len()),
    }
    Ok(())
}
