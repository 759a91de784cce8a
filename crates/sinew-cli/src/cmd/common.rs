//! Helpers shared by the subcommands: model and motion loading, table writing.

use anyhow::{Context, Result};
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::motion::{map_table_with, MappedMotion};
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::Model;
use std::path::{Path, PathBuf};

/// Options shared by commands that read a model and a motion.
#[derive(clap::Args, Clone, Debug)]
pub struct ModelMotion {
    /// The `.osim` model.
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates (`.mot`) or states (`.sto`) file.
    #[arg(long)]
    pub motion: PathBuf,
    /// Read every muscle as this OpenSim class (e.g. `Thelen2003Muscle_Deprecated`), as OpenSim's renameType.
    #[arg(long)]
    pub muscle_type: Option<String>,
    /// Ignore motion columns that name no coordinate (by default they are an error).
    #[arg(long)]
    pub ignore_extra_columns: bool,
}

impl ModelMotion {
    /// Loads the model and maps the motion onto it.
    pub fn load(&self) -> Result<(Model, MappedMotion)> {
        self.load_with_actuators(&[])
    }

    /// Loads the model, appends the actuators of ForceSet files (as AnalyzeTool's
    /// `force_set_files`) and maps the motion onto it.
    pub fn load_with_actuators(&self, actuator_files: &[PathBuf]) -> Result<(Model, MappedMotion)> {
        let mut model = load_osim_with(&self.model, &LoadOptions { muscle_type: self.muscle_type.clone() })?;
        sinew_model::io::osim::update_model_forces(&mut model, false, actuator_files)?;
        warn_model(&model);
        let table = Table::read(&self.motion)?;
        let mapped = map_table_with(&model, &table, &self.motion, self.ignore_extra_columns)?;
        Ok((model, mapped))
    }
}

/// Prints the loader's warnings about a model (file and line in each).
pub fn warn_model(model: &Model) {
    let file = model.source.as_deref().map(|p| p.display().to_string()).unwrap_or_default();
    for w in &model.warnings {
        eprintln!("warning: {file}: {w}");
    }
}

impl ModelMotion {
    /// Reads an ExternalLoads file for `model` (its data file relative to the working
    /// directory, then to the XML file) and prints its warnings.
    pub fn external_loads(&self, file: &Option<PathBuf>, model: &Model) -> Result<Option<ExternalLoads>> {
        let Some(p) = file else { return Ok(None) };
        let el = ExternalLoads::load(p, model, &std::env::current_dir().context("reading the working directory")?)?;
        for w in &el.warnings {
            eprintln!("warning: {w}");
        }
        Ok(Some(el))
    }
}

/// Writes rows (`rows[frame][column]`) as an OpenSim Storage file.
pub fn write_rows(path: &Path, name: &str, labels: &[String], time: &[f64], rows: &[Vec<f64>], precision: usize) -> Result<()> {
    let table = Table {
        name: name.to_string(),
        header: Vec::new(),
        in_degrees: false,
        labels: labels.to_vec(),
        time: time.to_vec(),
        columns: (0..labels.len()).map(|j| rows.iter().map(|r| r[j]).collect()).collect(),
    };
    table.write_storage(path, precision).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Creates an output folder.
pub fn out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

/// Filter and time window shared by the analysis commands.
#[derive(clap::Args, Clone, Debug)]
pub struct TimeWindow {
    /// Low-pass cutoff for the coordinates, Hz (3rd-order Butterworth forward and backward, as
    /// OpenSim; not applied to a states file that has speeds).
    #[arg(long)]
    pub lowpass_hz: Option<f64>,
    /// First time, s (the last frame at or before it is the first analysed, as OpenSim).
    #[arg(long)]
    pub start: Option<f64>,
    /// Last time, s.
    #[arg(long)]
    pub end: Option<f64>,
}

impl TimeWindow {
    /// The `[start, end]` range, open-ended where not given; `None` if neither is given. An
    /// empty or NaN window, or a cutoff that is not a positive number, is an error.
    pub fn range(&self) -> anyhow::Result<Option<(f64, f64)>> {
        if let Some(f) = self.lowpass_hz {
            anyhow::ensure!(f.is_finite() && f > 0.0, "--lowpass-hz must be a finite number > 0, got {f}");
        }
        time_window(self.start, self.end)
    }
}

/// `--start`/`--end` as a range (see [`TimeWindow::range`]).
pub fn time_window(start: Option<f64>, end: Option<f64>) -> anyhow::Result<Option<(f64, f64)>> {
    let (s, e) = (start.unwrap_or(f64::NEG_INFINITY), end.unwrap_or(f64::INFINITY));
    anyhow::ensure!(!s.is_nan() && !e.is_nan(), "--start and --end must be numbers");
    anyhow::ensure!(s <= e, "--start {s} is after --end {e}: the time window is empty");
    Ok((start.is_some() || end.is_some()).then_some((s, e)))
}
