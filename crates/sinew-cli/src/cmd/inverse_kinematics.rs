//! `sinew inverse-kinematics`: marker inverse kinematics as OpenSim 4.6's InverseKinematicsTool
//! (the `.mot`, `<name>_ik_marker_errors.sto` and, if asked, `<name>_ik_model_marker_locations.sto`).
//! Also runs `<InverseKinematicsTool>` setups for `sinew run-tool`.

use super::common::out_dir;
use anyhow::{anyhow, bail, Context, Result};
use sinew_analyses::ik::tool::{output_paths, run_inverse_kinematics, write_marker_errors, write_marker_locations, write_motion, IkRun, IkSettings};
use sinew_analyses::ik::InverseKinematicsSetup;
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};

/// Arguments.
#[derive(clap::Args)]
#[command(after_help = "Without --setup every marker of the trial that the model has is tracked with weight 1, \
at accuracy 1e-5 with constraints enforced, over the whole trial. With --setup (an <InverseKinematicsTool> file) its \
IKTaskSet, accuracy, constraint_weight, time_range, report_marker_locations and coordinate_file apply; --model and \
--markers replace its model_file and marker_file.")]
pub struct Args {
    /// The model (.osim).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The marker trial (.trc, or .c3d: its markers, units from POINT:UNITS).
    #[arg(long)]
    pub markers: Option<PathBuf>,
    /// An InverseKinematicsTool setup file.
    #[arg(long)]
    pub setup: Option<PathBuf>,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Solver accuracy (overrides the setup's).
    #[arg(long)]
    pub accuracy: Option<f64>,
    /// Also write the model marker locations.
    #[arg(long)]
    pub report_marker_locations: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let setup = match &a.setup {
        Some(p) => match ToolSetup::read(p)? {
            ToolSetup::InverseKinematics(s) => Some(s),
            _ => bail!("{}: not an <InverseKinematicsTool> setup", p.display()),
        },
        None => None,
    };
    let model_file = a.model.clone().or_else(|| setup.as_ref().and_then(|s| s.model_file.clone())).ok_or_else(|| anyhow!("no model: give --model"))?;
    let marker_file =
        a.markers.clone().or_else(|| setup.as_ref().and_then(|s| s.marker_file.clone())).ok_or_else(|| anyhow!("no marker trial: give --markers"))?;
    let mut settings = setup.as_ref().map(settings_of).unwrap_or_default();
    if let Some(acc) = a.accuracy {
        if !(acc > 0.0 && acc.is_finite()) {
            bail!("--accuracy {acc} must be a positive number");
        }
        settings.accuracy = acc;
    }
    settings.report_marker_locations |= a.report_marker_locations;
    let stem = marker_file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "trial".into());
    let name = setup.as_ref().map(|s| s.name.clone()).filter(|n| !n.is_empty()).unwrap_or_else(|| stem.clone());
    let motion_name = setup
        .as_ref()
        .and_then(|s| s.output_motion_file.as_ref())
        .and_then(|p| p.file_name())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(format!("{stem}_ik.mot")));
    let coords = setup.as_ref().and_then(|s| s.coordinate_file.clone());
    let report_errors = setup.as_ref().is_none_or(|s| s.report_errors);
    let run = solve(&model_file, &marker_file, coords.as_deref(), &settings)?;
    write_all(&run, &a.out.join(motion_name), &a.out, &name, report_errors, settings.report_marker_locations)
}

/// Runs an `<InverseKinematicsTool>` setup (`sinew run-tool`): the motion to its
/// `output_motion_file`, errors and locations to `results_directory` (or all to `out`). Unlike
/// 4.6, which writes the motion before it creates `results_directory`, sinew creates the folders.
pub fn run_setup(s: &InverseKinematicsSetup, out: Option<&Path>) -> Result<()> {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    let model = s.model_file.as_ref().ok_or_else(|| anyhow!("{}: no model_file given", s.file.display()))?;
    let markers = s.marker_file.as_ref().ok_or_else(|| anyhow!("{}: no marker_file given", s.file.display()))?;
    let settings = settings_of(s);
    let run = solve(model, markers, s.coordinate_file.as_deref(), &settings)?;
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| s.results_directory.clone());
    let motion = match (&s.output_motion_file, out) {
        (Some(p), Some(o)) => o.join(p.file_name().unwrap_or_default()),
        (Some(p), None) => p.clone(),
        (None, _) => dir.join(format!("{}_ik.mot", s.name)),
    };
    write_all(&run, &motion, &dir, &s.name, s.report_errors, s.report_marker_locations)
}

fn settings_of(s: &InverseKinematicsSetup) -> IkSettings {
    IkSettings {
        tasks: s.tasks.clone(),
        accuracy: s.accuracy,
        constraint_weight: s.constraint_weight,
        time_range_s: s.time_range_s,
        report_marker_locations: s.report_marker_locations,
        setup_file: Some(s.file.clone()),
    }
}

fn solve(model_file: &Path, marker_file: &Path, coordinate_file: Option<&Path>, settings: &IkSettings) -> Result<IkRun> {
    let model = load_osim(model_file)?;
    super::common::warn_model(&model);
    let markers = sinew_model::io::marker_trial::read_marker_trial(marker_file)?;
    let coords = coordinate_file.map(Table::read).transpose()?;
    let run = run_inverse_kinematics(&model, &markers, coords.as_ref(), settings)?;
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    let mut t = run.frame_seconds.clone();
    t.sort_by(f64::total_cmp);
    if !t.is_empty() {
        eprintln!(
            "solved {} frames in {:.6} s (median {:.6} ms per frame, {} iterations per frame on average)",
            t.len(),
            t.iter().sum::<f64>(),
            1e3 * t[t.len() / 2],
            run.frame_iterations.iter().sum::<usize>() as f64 / t.len() as f64
        );
    }
    Ok(run)
}

fn write_all(run: &IkRun, motion: &Path, dir: &Path, name: &str, errors: bool, locations: bool) -> Result<()> {
    if let Some(parent) = motion.parent().filter(|p| !p.as_os_str().is_empty()) {
        out_dir(parent)?;
    }
    out_dir(dir)?;
    let write = |path: &Path, f: &dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()>| -> Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?);
        f(&mut w).and_then(|_| std::io::Write::flush(&mut w)).with_context(|| format!("writing {}", path.display()))
    };
    write(motion, &|w| write_motion(run, w))?;
    let (err_path, loc_path) = output_paths(dir, name);
    if errors {
        write(&err_path, &|w| write_marker_errors(run, w))?;
    }
    if locations {
        write(&loc_path, &|w| write_marker_locations(run, w))?;
    }
    Ok(())
}
