//! `sinew hybrid`: hybrid inverse/forward dynamics (seed 003). Prescribed coordinates follow
//! the motion (splined as static optimization does) and are recruited from the muscles per
//! evaluation; `--free` coordinates (and the exoskeleton's) are integrated under the muscle,
//! strap, controller, contact and gravity forces.

use super::common::{out_dir, write_rows, ModelMotion};
use anyhow::{bail, Context, Result};
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{FrameStatus, SoSettings};
use sinew_simulation::hybrid::exo::{merge_osim_fragment, read_exo};
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    io: ModelMotion,
    /// Free (integrated) coordinates, by name (repeat or comma-separate); the others follow the motion.
    #[arg(long, value_delimiter = ',')]
    free: Vec<String>,
    /// Exoskeleton file (TOML: straps and controllers; see sinew_simulation::hybrid::exo).
    #[arg(long)]
    exo: Option<PathBuf>,
    /// Exoskeleton segments, joints and actuators as an .osim fragment (a Model with a BodySet,
    /// JointSet and optionally ForceSet) merged into the model.
    #[arg(long)]
    exo_bodies: Option<PathBuf>,
    /// Start time, s (default: the motion's first row).
    #[arg(long)]
    t_initial: Option<f64>,
    /// End time, s.
    #[arg(long)]
    t_final: f64,
    /// Runge-Kutta-Merson accuracy.
    #[arg(long, default_value_t = 1e-6)]
    accuracy: f64,
    /// Fixed RK4 step instead, s.
    #[arg(long)]
    fixed_step: Option<f64>,
    /// Effort exponent p.
    #[arg(long, default_value_t = 2.0)]
    exponent: f64,
    /// Seed 003's objective sum (f/fmax)^p + w C^T C with this residual weight w (1/(N m)^2).
    #[arg(long)]
    residual_weight: Option<f64>,
    /// `auto`: a reserve actuator on every prescribed coordinate (optimal force --reserve-optimal-force).
    #[arg(long, default_value = "none")]
    reserves: String,
    /// Optimal force of reserves.
    #[arg(long, default_value_t = 1.0)]
    reserve_optimal_force: f64,
    /// OpenSim ExternalLoads XML (ground reactions).
    #[arg(long)]
    external_loads: Option<PathBuf>,
    /// ForceSet files of actuators appended to the model.
    #[arg(long)]
    actuators: Vec<PathBuf>,
    /// Sweep a controller's gain as a design variable: `NAME=v1,v2,...` (interference gain_m,
    /// assistance fraction, PD kp, profile peak torque); runs in parallel and writes
    /// `<model>_hybrid_sweep.csv` (effort, peak strap forces per axis, peak torques) and the best.
    #[arg(long)]
    sweep: Option<String>,
    /// Joints whose reactions (sinew's JointReaction on every force of the hybrid loop) are
    /// written to `<model>_hybrid_reactions.sto` (comma separated, or `ALL`); none by default.
    #[arg(long)]
    reactions: Option<String>,
    /// Body the reactions act on: `child` or `parent` (one, or one per joint).
    #[arg(long, default_value = "child")]
    reactions_on: String,
    /// Frame the reactions are expressed in: `ground`, `child`, `parent`, a body (one, or one per joint).
    #[arg(long, default_value = "ground")]
    reactions_in: String,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Decimals written.
    #[arg(long, default_value_t = 10)]
    precision: usize,
}

/// Runs the hybrid simulation and writes its time series.
pub fn run(a: Args) -> Result<()> {
    let (model, mapped) = match &a.exo_bodies {
        None => a.io.load_with_actuators(&a.actuators)?,
        Some(frag) => {
            let read = |p: &PathBuf| std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()));
            let text = merge_osim_fragment(&read(&a.io.model)?, &a.io.model, &read(frag)?, frag)?;
            let opts = sinew_model::io::osim::LoadOptions { muscle_type: a.io.muscle_type.clone() };
            let mut model = sinew_model::io::osim::parse_osim_with(&text, &a.io.model, &opts)
                .with_context(|| format!("{} with the fragment {}", a.io.model.display(), frag.display()))?;
            sinew_model::io::osim::update_model_forces(&mut model, false, &a.actuators)?;
            super::common::warn_model(&model);
            let table = sinew_model::io::table::Table::read(&a.io.motion)?;
            let mapped = sinew_analyses::motion::map_table_with(&model, &table, &a.io.motion, a.io.ignore_extra_columns)?;
            (model, mapped)
        }
    };
    let external = a.io.external_loads(&a.external_loads, &model)?.map(std::sync::Arc::new);
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Zero, &a.io.motion)?;
    let mut free = Vec::new();
    for n in &a.free {
        let Some(c) = model.coord_id(n) else { bail!("--free: no coordinate '{n}' in {}", a.io.model.display()) };
        free.push(c.idx());
    }
    let mut model = model;
    sinew_simulation::hybrid::contact::add_ground(&mut model, a.exo.as_deref(), Some(&prepared))?;
    let sim = HybridModel::new(model);
    let device = match &a.exo {
        Some(p) => read_exo(p, &sim.model, &sim.tree)?,
        None => Device::default(),
    };
    let reserve = match a.reserves.as_str() {
        "auto" => Some(a.reserve_optimal_force),
        "none" => None,
        other => bail!("--reserves must be auto or none, not '{other}'"),
    };
    if a.exponent.is_nan() || a.exponent < 1.0 {
        bail!("--exponent must be >= 1, is {}", a.exponent);
    }
    let recruitment = match a.residual_weight {
        Some(w) if w > 0.0 && w.is_finite() => Recruitment::ForceRatioWithResidual { weight: w },
        Some(w) => bail!("--residual-weight must be positive and finite, is {w}"),
        None => Recruitment::OpenSimEffort,
    };
    let method = match a.fixed_step {
        Some(h) => OdeMethod::FixedRk4 { step_s: h },
        None => OdeMethod::Merson { accuracy: a.accuracy, max_step_s: None },
    };
    let t0 = a.t_initial.unwrap_or(prepared.time.first().copied().unwrap_or(0.0));
    let spec = HybridSpec {
        free,
        so: SoSettings { exponent: a.exponent, reserve_optimal_force: reserve, external_loads: external, ..Default::default() },
        recruitment,
        method,
        t_initial_s: t0,
        t_final_s: a.t_final,
        report_interval_s: None,
    };
    if let Some(sw) = &a.sweep {
        return sweep(&a, sw, &sim, &prepared, &spec, &device);
    }
    let clock = std::time::Instant::now();
    let res =
        run_hybrid(&sim, Some(&prepared), &spec, &device, &sinew_simulation::Controls::zero(0), None).with_context(|| a.io.model.display().to_string())?;
    let dt = clock.elapsed().as_secs_f64();
    out_dir(&a.out)?;
    let name = &sim.model.name;
    let mut labels = Vec::new();
    for c in &sim.model.coordinates {
        labels.push(format!("{}/value", c.name));
    }
    for c in &sim.model.coordinates {
        labels.push(format!("{}/speed", c.name));
    }
    let states: Vec<Vec<f64>> = res.q.iter().zip(&res.u).map(|(q, u)| q.iter().chain(u).copied().collect()).collect();
    let files = [
        (format!("{name}_hybrid_states.sto"), labels, states),
        (format!("{name}_hybrid_activation.sto"), res.actuator_names.clone(), res.activation.clone()),
        (
            format!("{name}_hybrid_straps.sto"),
            res.strap_names.iter().flat_map(|s| ["fx", "fy", "fz", "dx", "dy", "dz"].map(|k| format!("{s}_{k}"))).collect(),
            res.straps
                .iter()
                .map(|row| row.iter().flat_map(|s| s.force_on_exo_n.iter().chain(&s.displacement_m).copied().collect::<Vec<_>>()).collect())
                .collect(),
        ),
        (format!("{name}_hybrid_controller_torques.sto"), res.controller_names.clone(), res.controller_torque_nm.clone()),
    ];
    for (f, labels, rows) in &files {
        let p = a.out.join(f);
        write_rows(&p, "Hybrid", labels, &res.time_s, rows, a.precision)?;
        println!("wrote {}", p.display());
    }
    if let Some(j) = &a.reactions {
        let list = |s: &str| s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect::<Vec<_>>();
        let req = sinew_analyses::joint_reaction_analysis::reaction_requests(&sim.model, &list(j), &list(&a.reactions_on), &list(&a.reactions_in))
            .map_err(|e| anyhow::anyhow!("--reactions: {}: {e}", a.io.model.display()))?;
        let jr =
            sinew_simulation::hybrid::reactions::hybrid_joint_reactions(&sim, &spec, &device, &res, &req).with_context(|| a.io.model.display().to_string())?;
        let p = a.out.join(format!("{name}_hybrid_reactions.sto"));
        super::joint_reaction::write_reactions(&p, &jr, a.precision)?;
        println!("wrote {}", p.display());
    }
    let failed = res.status.iter().filter(|s| **s != FrameStatus::Solved).count();
    println!(
        "{} report times, {} actuators, {} straps, {} controllers: {} steps, {} evaluations, {} frames not solved, {:.3} s",
        res.time_s.len(),
        res.actuator_names.len(),
        res.strap_names.len(),
        res.controller_names.len(),
        res.steps,
        res.evaluations,
        failed,
        dt
    );
    let tm = &res.timing;
    if tm.total_s > 0.0 {
        let other = tm.total_s - tm.setup_s - tm.kinematics_s - tm.problem_s - tm.solve_s;
        println!(
            "breakdown: setup {:.3} s, kinematics+paths+mass matrix {:.3} s, forces+SO columns {:.3} s, SO solve {:.3} s, integrator and output {:.3} s; {:.1} us per evaluation",
            tm.setup_s,
            tm.kinematics_s,
            tm.problem_s,
            tm.solve_s,
            other,
            1e6 * (tm.total_s - tm.setup_s) / res.evaluations.max(1) as f64
        );
    }
    Ok(())
}

/// `--sweep NAME=v1,v2,...`: one hybrid run per gain value of controller NAME.
fn sweep(a: &Args, sw: &str, hm: &HybridModel, motion: &PreparedMotion, spec: &HybridSpec, device: &Device) -> Result<()> {
    use rayon::prelude::*;
    use sinew_simulation::hybrid::objectives::Objectives;
    let Some((name, values)) = sw.split_once('=') else { bail!("--sweep must be NAME=v1,v2,..., not '{sw}'") };
    let Some(ci) = device.controllers.iter().position(|c| c.name == name) else {
        bail!("--sweep: no controller '{name}' in {}", a.exo.as_ref().map_or("(no --exo file)".into(), |p| p.display().to_string()))
    };
    let mut gains = Vec::new();
    for v in values.split(',') {
        match v.trim().parse::<f64>() {
            Ok(g) if g.is_finite() => gains.push(g),
            _ => bail!("--sweep: '{v}' is not a finite number"),
        }
    }
    let runs: Vec<Result<Objectives>> = gains
        .par_iter()
        .map(|g| {
            let mut d = device.clone();
            d.controllers[ci].set_gain(*g);
            let r = run_hybrid(hm, Some(motion), spec, &d, &sinew_simulation::Controls::zero(0), None)?;
            Ok(Objectives::of(&r))
        })
        .collect();
    out_dir(&a.out)?;
    let mut header = vec!["gain".to_string(), "effort_integral".to_string()];
    for s in &device.straps {
        header.extend(["fx", "fy", "fz"].map(|k| format!("{}_peak_{k}_n", s.name)));
    }
    for c in &device.controllers {
        header.push(format!("{}_peak_torque_nm", c.name));
    }
    let mut text = header.join(",") + "\n";
    let mut best: Option<(f64, f64)> = None;
    for (g, r) in gains.iter().zip(runs) {
        let o = r?;
        let mut row = vec![format!("{g}"), format!("{:.10e}", o.effort_integral)];
        row.extend(o.peak_strap_force_n.iter().flat_map(|f| f.map(|v| format!("{v:.10e}"))));
        row.extend(o.peak_controller_torque_nm.iter().map(|v| format!("{v:.10e}")));
        text += &(row.join(",") + "\n");
        if best.is_none_or(|(_, e)| o.effort_integral < e) {
            best = Some((*g, o.effort_integral));
        }
    }
    let p = a.out.join(format!("{}_hybrid_sweep.csv", hm.model.name));
    std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    println!("wrote {}", p.display());
    if let Some((g, e)) = best {
        println!("{} gains of '{name}': least effort {e:.6} at gain {g}", gains.len());
    }
    Ok(())
}
