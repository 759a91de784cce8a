//! `sinew report DIR`: plots (DIR/plots/*.svg, *.png) and a self-contained DIR/report.html
//! of a study's output folder.

use anyhow::{Context, Result};
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The study's output folder (with results.csv, best.toml, study.toml, series_<motion>.json).
    pub dir: PathBuf,
}

/// Writes the plots and the report, printing what was written.
pub fn run(a: Args) -> Result<()> {
    write(&a.dir)
}

/// Writes the report of `dir`; shared with `sinew study`.
pub fn write(dir: &std::path::Path) -> Result<()> {
    let r = sinew_report::write_report(dir).with_context(|| format!("report of {}", dir.display()))?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    println!("wrote {} plots (SVG and PNG) to {}", r.plot_files.len() / 2, dir.join("plots").display());
    println!("wrote {}", r.html.display());
    Ok(())
}
