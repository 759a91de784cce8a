//! `sinew inverse-dynamics`: net joint moments and forces, as OpenSim's InverseDynamicsTool.

use super::common::{write_rows, ModelMotion};
use anyhow::{Context, Result};
use sinew_analyses::applied_forces::{ModelForces, ModelForcesOptions};
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use std::path::PathBuf;

/// Net generalized forces `tau = M(q) q'' + C(q, q') - gravity - applied` along a motion, as
/// OpenSim's InverseDynamicsTool computes them with `forces_to_exclude = Muscles`.
///
/// Kinematic constraints are ignored, as in OpenSim's ID tool: the dependent coordinate of a
/// coupler gets its own generalized force and closed loops are cut. Muscles are excluded;
/// gravity, the bodies' inertia, PathSprings and the external loads of `--external-loads`
/// (an OpenSim ExternalLoads XML file) are included. q, q' and q'' come from one natural
/// quintic spline per coordinate, after the optional low-pass filter.
#[derive(clap::Args)]
#[command(after_help = "Kinematic constraints are ignored, as in OpenSim's ID tool: the dependent \
coordinate of a coupler gets its own generalized force and closed loops are cut. Muscles are excluded; gravity, \
the bodies' inertia, PathSprings and the loads of --external-loads (an OpenSim ExternalLoads XML file) are \
included.")]
pub struct Args {
    #[command(flatten)]
    io: ModelMotion,
    #[command(flatten)]
    window: super::common::TimeWindow,
    /// OpenSim ExternalLoads XML file (ExternalForce objects and their .mot data file, not filtered).
    #[arg(long)]
    external_loads: Option<PathBuf>,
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
    let prepared = PreparedMotion::new(&model, &mapped, a.window.lowpass_hz, MissingCoordinate::Default, &a.io.motion)?;
    let tree = Tree::new(&model);
    let range = a.window.range()?;
    let external = match &a.external_loads {
        Some(p) => Some(ExternalLoads::load(p, &model, &std::env::current_dir().context("reading the working directory")?)?),
        None => None,
    };
    let times = prepared.times_in(range);
    if let (Some(el), Some(first), Some(last)) = (&external, times.first(), times.last()) {
        for w in el.warnings.iter().cloned().chain(el.range_warning(*first, *last)) {
            eprintln!("warning: {w}");
        }
    }
    let paths = PathSet::new(&model, &tree);
    let mut forces =
        ModelForces::new(&model, &tree, &paths, ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: external.as_ref() });
    let t0 = std::time::Instant::now();
    let id = if forces.is_empty() {
        run_inverse_dynamics(&model, &tree, &prepared, range, None)
    } else {
        let mut f = |t: f64, kin: &sinew_kinematics::KinematicsData, q: &[f64], u: &[f64], loads: &mut sinew_dynamics::inverse::AppliedLoads| {
            forces.apply(t, kin, q, u, loads)
        };
        run_inverse_dynamics(&model, &tree, &prepared, range, Some(&mut f))
    };
    let dt = t0.elapsed().as_secs_f64();
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    }
    write_rows(&a.out, "Inverse Dynamics", &id.labels, &id.time, &id.tau, a.precision)?;
    println!("wrote {} ({} frames, {:.1} us/frame)", a.out.display(), id.time.len(), dt * 1e6 / id.time.len().max(1) as f64);
    Ok(())
}
