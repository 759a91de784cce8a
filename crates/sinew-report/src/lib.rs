//! Plots and a self-contained HTML report of a design study's output folder (`results.csv`,
//! `best.toml`, `study.toml`, `series_<motion>.json`, as written by `sinew study`).
//!
//! [`write_report`] draws every plot as SVG and PNG into `DIR/plots/` and writes `DIR/report.html`,
//! which inlines the SVGs and CSS (no network; the only script is the inlined 3-D viewer of
//! [`viewer`], when the folder holds view frames). This crate reads files only: it
//! does not depend on the engine crates.

pub mod contact;
pub mod contour;
pub mod data;
pub mod emg;
pub mod figure;
pub mod html;
pub mod hybrid;
pub mod metabolic;
pub mod plots;
pub mod subjects;
pub mod viewer;

use std::path::{Path, PathBuf};

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Reading or writing a file or folder failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// An input file of the output folder is malformed.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line where known).
        message: String,
    },
    /// `results.csv` text is malformed (see [`data::Results::parse`]).
    #[error("{0}")]
    Invalid(String),
    /// A plot could not be drawn.
    #[error("drawing {name}: {message}")]
    Draw {
        /// The plot file.
        name: String,
        /// The backend's message.
        message: String,
    },
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, ReportError>;

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io { path: path.to_path_buf(), source }
}

/// What [`write_report`] wrote.
#[derive(Clone, Debug)]
pub struct Report {
    /// `DIR/report.html`.
    pub html: PathBuf,
    /// The plot files (`DIR/plots/*.svg` and `*.png`).
    pub plot_files: Vec<PathBuf>,
    /// Plots or inputs that could not be used (the report notes them too).
    pub warnings: Vec<String>,
}

/// Draws the plots of the study output in `dir` into `dir/plots/` and writes `dir/report.html`.
pub fn write_report(dir: &Path) -> Result<Report> {
    if hybrid::is_hybrid_output(dir) {
        return hybrid::write_hybrid_report(dir);
    }
    let out = data::StudyOutput::load(dir)?;
    let plots_dir = dir.join("plots");
    std::fs::create_dir_all(&plots_dir).map_err(io_err(&plots_dir))?;
    let (mut plots, mut warnings) = plots::make_plots(&out, &plots_dir);
    match emg::emg_plot(dir, &plots_dir) {
        Some(Ok(p)) => plots.push(p),
        Some(Err(w)) => warnings.push(w),
        None => {}
    }
    match metabolic::metabolic_plot(&out, &plots_dir) {
        Some(Ok(p)) => plots.push(p),
        Some(Err(w)) => warnings.push(w),
        None => {}
    }
    for r in emg::study_emg_plots(&out, &plots_dir) {
        match r {
            Ok(p) => plots.push(p),
            Err(w) => warnings.push(w),
        }
    }
    if out.series.is_empty() {
        warnings.push("no series_<motion>.json files: time-series plots are missing".into());
    }
    let html = html::report_html(&out, &plots, &warnings);
    let path = dir.join("report.html");
    std::fs::write(&path, html).map_err(io_err(&path))?;
    let plot_files = plots.iter().flat_map(|p| [plots_dir.join(format!("{}.svg", p.name)), plots_dir.join(format!("{}.png", p.name))]).collect();
    Ok(Report { html: path, plot_files, warnings })
}
