//! `sinew scale SETUP.xml [--out DIR]`: runs an OpenSim ScaleTool setup (GenericModelMaker,
//! ModelScaler, MarkerPlacer) and writes the files the setup names (scaled model, scale set,
//! placed model, static-pose motion, marker set), as OpenSim 4.6 would.

use anyhow::{bail, Result};
use sinew_analyses::scale::{run_scale_tool, ScaleRunOptions, ScaleSetup};
use sinew_analyses::setup::ToolSetup;
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
#[command(after_help = "Paths in the setup are relative to the setup file's folder, as OpenSim resolves them; \
the outputs go there too unless --out is given. The scaled models are the generic model's own document with \
only the changed numbers rewritten.")]
pub struct Args {
    /// The setup file (`<ScaleTool>`).
    pub setup: PathBuf,
    /// Write the outputs into this folder (file names as the setup gives them).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Generic model to use instead of the setup's `model_file` (e.g. when it is Unassigned).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// A body scale or manual scale naming no body of the model is an error (default: a warning, as OpenSim ignores it).
    #[arg(long)]
    pub strict: bool,
}

/// Runs the setup file.
pub fn run(a: Args) -> Result<()> {
    match ToolSetup::read(&a.setup)? {
        ToolSetup::Scale(s) => run_setup(&s, a.out, a.model, a.strict),
        _ => bail!("{}: not a <ScaleTool> setup (use `sinew run-tool` for other tools)", a.setup.display()),
    }
}

/// Runs a parsed ScaleTool setup and prints what it wrote (also used by `run-tool`).
pub fn run_setup(s: &ScaleSetup, out: Option<PathBuf>, model: Option<PathBuf>, strict: bool) -> Result<()> {
    let outcome = run_scale_tool(s, &ScaleRunOptions { model_file: model, out_dir: out, write: true, strict, ..Default::default() })?;
    for n in &outcome.notes {
        eprintln!("note: {n}");
    }
    if let Some(f) = &outcome.factors {
        for m in &f.measurements {
            eprintln!("measurement '{}': scale factor {:.6} ({} pairs)", m.name, m.factor, m.pairs.len());
        }
    }
    if let Some(r) = &outcome.report {
        if r.mass_factor != 1.0 {
            eprintln!("masses scaled by {:.6} to the subject mass {} kg", r.mass_factor, s.subject_mass_kg);
        }
    }
    if let Some((_, _, p)) = &outcome.placed {
        let n = p.marker_squared_errors.len().max(1) as f64;
        let rms = (p.marker_squared_errors.iter().map(|e| e.1).sum::<f64>() / n).sqrt();
        let (worst, max) = p.marker_squared_errors.iter().fold(("", 0.0f64), |a, e| if e.1 > a.1 { (e.0.as_str(), e.1) } else { a });
        eprintln!(
            "static pose at t = {} s: marker error RMS {rms:.6} m, max {:.6} m ({worst}); IK {} iterations{}",
            p.time_s,
            max.sqrt(),
            p.iterations,
            if p.converged { "" } else { ", NOT converged" }
        );
    }
    for w in &outcome.written {
        println!("wrote {}", w.display());
    }
    Ok(())
}
