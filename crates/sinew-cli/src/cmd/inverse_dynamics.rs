//! `sinew inverse-dynamics`: net joint moments and forces, as OpenSim's InverseDynamicsTool.

use super::common::{write_rows, ModelMotion};
use anyhow::{Context, Result};
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_kinematics::Tree;
use std::path::PathBuf;

/// Arguments. Like OpenSim's ID tool, kinematic constraints are ignored (the dependent
/// coordinate of a coupler gets its own generalized force, loops are cut) and muscles
/// are excluded; gravity and the bodies' inertia are included.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ModelMotion,
    /// Low-pass cutoff for the coordinates, Hz (3rd-order Butterworth forward and backward, as OpenSim).
    #[arg(long)]
    lowpass_hz: Option<f64>,
    /// First time, s.
    #[arg(long)]
    start: Option<f64>,
    /// Last time, s.
    #[arg(long)]
    end: Option<f64>,
    /// Output `.sto` file (`<coordinate>_moment` / `_force` columns).
    #[arg(long)]
    out: PathBuf,
    /// Decimals written.
    #[arg(long, default_value_t = 8)]
    precision: usize,
}

/// Runs ID and writes the file.
pub fn run(a: Args) -> Result<()> {
    let (model, mapped) = a.io.load()?;
    let prepared = PreparedMotion::new(&model, &mapped, a.lowpass_hz, MissingCoordinate::Default, &a.io.motion)?;
    let tree = Tree::new(&model);
    let range = match (a.start, a.end) {
        (None, None) => None,
        (s, e) => Some((s.unwrap_or(f64::NEG_INFINITY), e.unwrap_or(f64::INFINITY))),
    };
    let t0 = std::time::Instant::now();
    let id = run_inverse_dynamics(&model, &tree, &prepared, range, None);
    let dt = t0.elapsed().as_secs_f64();
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    }
    write_rows(&a.out, "Inverse Dynamics", &id.labels, &id.time, &id.tau, a.precision)?;
    println!("wrote {} ({} frames, {:.1} us/frame)", a.out.display(), id.time.len(), dt * 1e6 / id.time.len().max(1) as f64);
    Ok(())
}
