//! `sinew static-optimization`: muscle activations and forces that reproduce a motion at
//! least effort, frame by frame, as OpenSim's StaticOptimization poses the problem.

use super::common::{out_dir, write_rows, ModelMotion};
use anyhow::{bail, Result};
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::{analysis_states, PreparedMotion};
use sinew_analyses::so::{run_static_optimization, FrameStatus, SoSettings};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ModelMotion,
    /// Effort exponent p in sum |a|^p (2 as OpenSim; 3 as AnyBody).
    #[arg(long, default_value_t = 2.0)]
    exponent: f64,
    /// `auto`: add a reserve actuator on every free coordinate; `none`: only the model's actuators.
    #[arg(long, default_value = "none")]
    reserves: String,
    /// Optimal force of the reserve actuators (N m or N).
    #[arg(long, default_value_t = 1.0)]
    reserve_optimal_force: f64,
    #[command(flatten)]
    window: super::common::TimeWindow,
    /// OpenSim ExternalLoads XML file (e.g. ground reactions): applied forces, as in OpenSim's SO.
    #[arg(long)]
    external_loads: Option<PathBuf>,
    /// OpenSim ForceSet file of actuators appended to the model (CoordinateActuator,
    /// PointActuator, TorqueActuator: residuals and reserves, as AnalyzeTool's force_set_files).
    #[arg(long)]
    actuators: Vec<PathBuf>,
    /// Muscles as ideal force generators (force = activation * max isometric force), as
    /// OpenSim's `use_muscle_physiology = false`.
    #[arg(long)]
    no_muscle_physiology: bool,
    /// Analyse the first and last frame and every frame whose row index is a multiple of this
    /// (OpenSim's step_interval).
    #[arg(long, default_value_t = 1)]
    step_interval: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Decimals written.
    #[arg(long, default_value_t = 8)]
    precision: usize,
}

/// Runs SO and writes activations, forces and a summary.
pub fn run(a: Args) -> Result<()> {
    let (model, mapped) = a.io.load_with_actuators(&a.actuators)?;
    let external = a.io.external_loads(&a.external_loads, &model)?.map(std::sync::Arc::new);
    let states = analysis_states(&model, &mapped, a.window.lowpass_hz, &a.io.motion)?;
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let reserve = match a.reserves.as_str() {
        "auto" => Some(a.reserve_optimal_force),
        "none" => None,
        other => bail!("--reserves must be auto or none, not '{other}'"),
    };
    if a.exponent.is_nan() || a.exponent < 1.0 {
        bail!("--exponent must be >= 1, is {}", a.exponent);
    }
    let range = a.window.range()?;
    let settings = SoSettings {
        exponent: a.exponent,
        reserve_optimal_force: reserve,
        time_range: range,
        use_muscle_physiology: !a.no_muscle_physiology,
        step_interval: a.step_interval.max(1),
        external_loads: external,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let res = run_static_optimization(&model, &tree, &paths, &states, &settings).map_err(|e| anyhow::anyhow!("{}: {e}", a.io.model.display()))?;
    let dt = t0.elapsed().as_secs_f64();
    out_dir(&a.out)?;
    let act = a.out.join(format!("{}_StaticOptimization_activation.sto", model.name));
    let frc = a.out.join(format!("{}_StaticOptimization_force.sto", model.name));
    write_rows(&act, "Static Optimization", &res.names, &res.time, &res.activation, a.precision)?;
    write_rows(&frc, "Static Optimization", &res.names, &res.time, &res.force, a.precision)?;
    // Reserve check: reserve torque as a fraction of the net joint moment (seed 001).
    let mut reserve_report = Vec::new();
    if reserve.is_some() {
        let prepared = PreparedMotion::new(&model, &mapped, a.window.lowpass_hz, MissingCoordinate::Zero, &a.io.motion)?;
        let id = run_inverse_dynamics(&model, &tree, &prepared, range, None);
        for (k, name) in res.names.iter().enumerate() {
            let Some(cname) = name.strip_prefix("reserve_") else { continue };
            let c = model.coord_id(cname).unwrap().idx();
            let (mut s2, mut peak, mut net_peak, mut n) = (0.0, 0.0f64, 0.0f64, 0);
            for (f, t) in res.time.iter().enumerate() {
                if let Some(i) = id.time.iter().position(|x| (x - t).abs() < 1e-9) {
                    let r = res.force[f][k];
                    s2 += r * r;
                    peak = peak.max(r.abs());
                    net_peak = net_peak.max(id.tau[i][c].abs());
                    n += 1;
                }
            }
            let rms = (s2 / n.max(1) as f64).sqrt();
            reserve_report.push(serde_json::json!({"coordinate": cname, "rms": rms, "peak": peak, "peak_net_moment": net_peak,
                "rms_fraction_of_peak_net": rms / net_peak.max(1e-12), "peak_fraction_of_peak_net": peak / net_peak.max(1e-12)}));
        }
    }
    let failed: Vec<serde_json::Value> = res
        .time
        .iter()
        .zip(&res.status)
        .filter(|(_, s)| **s != FrameStatus::Solved)
        .map(|(t, s)| match s {
            FrameStatus::Infeasible(r) => serde_json::json!({"time": t, "status": "infeasible", "acceleration_miss": r.iter().map(|(c, v)| serde_json::json!({"coordinate": c, "miss": v})).collect::<Vec<_>>()}),
            other => serde_json::json!({"time": t, "status": format!("{other:?}")}),
        })
        .collect();
    let summary = serde_json::json!({
        "model": model.name, "frames": res.time.len(), "exponent": a.exponent,
        "effort_integral": res.effort_integral(), "failed_frames": failed.len(), "failures": failed,
        "reserves": reserve_report, "seconds": dt,
    });
    let sp = a.out.join(format!("{}_StaticOptimization_summary.json", model.name));
    std::fs::write(&sp, serde_json::to_string_pretty(&summary)?)?;
    println!("wrote {}\nwrote {}\nwrote {}", act.display(), frc.display(), sp.display());
    println!(
        "{} frames, {} actuators: effort integral {:.6} (sum |a|^{} dt), {} failed frames, {:.1} us/frame",
        res.time.len(),
        res.names.len(),
        res.effort_integral(),
        a.exponent,
        res.failed_frames(),
        dt * 1e6 / res.time.len().max(1) as f64
    );
    for r in &reserve_report {
        println!(
            "  reserve {}: RMS {:.3}, peak {:.3} ({:.1}% of peak net moment)",
            r["coordinate"].as_str().unwrap(),
            r["rms"],
            r["peak"],
            100.0 * r["peak_fraction_of_peak_net"].as_f64().unwrap()
        );
    }
    for f in &failed {
        println!("  failed frame: {f}");
    }
    if !res.time.is_empty() && failed.len() == res.time.len() {
        bail!("{}: every one of the {} frames failed (first: {}); the outputs hold no solution", a.io.motion.display(), res.time.len(), failed[0]);
    }
    Ok(())
}
