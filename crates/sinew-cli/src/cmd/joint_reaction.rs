//! `sinew joint-reaction`: the loads each joint transmits, as OpenSim's JointReaction analysis.

use super::common::{out_dir, ModelMotion};
use anyhow::{anyhow, Context, Result};
use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs, JointReactionResult};
use sinew_analyses::preprocess::analysis_states;
use sinew_analyses::so::recorded_rows;
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};

/// Arguments.
#[derive(clap::Args)]
#[command(after_help = "The accelerations are those the applied forces produce (constrained forward dynamics, \
as OpenSim): gravity, PathSprings, the actuator forces of --forces and the loads of --external-loads. \
Actuators without a value in --forces apply no force (sinew does not model muscle states). The reaction \
includes the joint's own mobility forces (Simbody's convention).")]
pub struct Args {
    #[command(flatten)]
    io: ModelMotion,
    /// Actuator forces over time (e.g. a static-optimization `*_force.sto`): each actuator found by
    /// name applies its value interpolated linearly in time (muscles and path actuators: tension
    /// along the path; CoordinateActuators: generalized force), up to the first actuator missing
    /// from the file, as OpenSim's JointReaction `forces_file`.
    #[arg(long)]
    forces: Option<PathBuf>,
    /// Joints (comma separated, in model order) or `ALL`.
    #[arg(long, default_value = "ALL")]
    joints: String,
    /// Body the reaction acts on: `child` or `parent` (one, or one per joint, comma separated).
    #[arg(long, default_value = "child")]
    on: String,
    /// Frame the vectors are expressed in: `ground`, `child`, `parent`, a body name or a joint
    /// frame such as `pin1/rod1_offset` (one, or one per joint, comma separated).
    #[arg(long = "in", default_value = "ground")]
    in_frame: String,
    /// OpenSim ExternalLoads XML file.
    #[arg(long)]
    external_loads: Option<PathBuf>,
    /// OpenSim ForceSet file of actuators appended to the model (CoordinateActuator,
    /// PointActuator, TorqueActuator), whose values --forces may then give.
    #[arg(long)]
    actuators: Vec<PathBuf>,
    /// Analyse the first and last frame and every frame whose row index is a multiple of this
    /// (OpenSim's step_interval).
    #[arg(long, default_value_t = 1)]
    step_interval: usize,
    #[command(flatten)]
    window: super::common::TimeWindow,
    /// Output folder; the file is `<model>_JointReaction_ReactionLoads.sto`.
    #[arg(long)]
    out: PathBuf,
    /// Decimals written.
    #[arg(long, default_value_t = 8)]
    precision: usize,
}

fn split(s: &str) -> Vec<String> {
    s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect()
}

/// Writes a JointReaction result as OpenSim's `Storage` "Joint Reaction Loads".
pub fn write_reactions(path: &Path, res: &JointReactionResult, precision: usize) -> Result<()> {
    let name = "Joint Reaction Loads".to_string();
    let header = vec![
        name.clone(),
        String::new(),
        "This file contains the reaction forces and moments".into(),
        "applied to the specified body of a joint pair and expressed  in the specified reference frame.".into(),
        String::new(),
        "Units are S.I. units (seconds, meters, Newtons, ...)".into(),
    ];
    let table = Table {
        name,
        header,
        in_degrees: false,
        labels: res.labels.clone(),
        time: res.time.clone(),
        columns: (0..res.labels.len()).map(|j| res.rows.iter().map(|r| r[j]).collect()).collect(),
    };
    table.write_storage(path, precision).with_context(|| format!("writing {}", path.display()))
}

/// Runs the analysis and writes the file.
pub fn run(a: Args) -> Result<()> {
    let (model, mapped) = a.io.load_with_actuators(&a.actuators)?;
    let states = analysis_states(&model, &mapped, a.window.lowpass_hz, &a.io.motion)?;
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let requests = reaction_requests(&model, &split(&a.joints), &split(&a.on), &split(&a.in_frame)).map_err(|e| anyhow!("{}: {e}", a.io.model.display()))?;
    let forces = match &a.forces {
        Some(p) => Some(ActuatorForces::read(&model, p)?),
        None => None,
    };
    if let Some(f) = &forces {
        if let Some(m) = &f.first_missing {
            eprintln!(
                "warning: {}: no column for actuator '{m}': it and every later actuator of the model apply no force (OpenSim's JointReaction stops there too; OpenSim 4.6 then even ignores the whole file)",
                f.path.display()
            );
        }
    }
    let external = a.io.external_loads(&a.external_loads, &model)?;
    let range = a.window.range()?;
    let rows = recorded_rows(&states.time, range, a.step_interval);
    let (Some(&first), Some(&last)) = (rows.first(), rows.last()) else {
        return Err(anyhow!("{}: no frame in the requested time range", a.io.motion.display()));
    };
    let (t0, t1) = (states.time[first], states.time[last]);
    if let Some(el) = &external {
        if let Some(w) = el.range_warning(t0, t1) {
            eprintln!("warning: {w}");
        }
    }
    if let Some(f) = &forces {
        let (a0, a1) = f.time_range_s();
        if t0 < a0 - 1e-9 || t1 > a1 + 1e-9 {
            eprintln!(
                "warning: {}: the analysis spans {t0} to {t1} s but the forces cover {a0} to {a1} s; values outside are extrapolated linearly, as OpenSim does",
                f.path.display()
            );
        }
    }
    let clock = std::time::Instant::now();
    let res = run_joint_reaction(
        &model,
        &tree,
        &paths,
        &states,
        rows.into_iter(),
        &requests,
        JointReactionInputs { actuator_forces: forces.as_ref(), external_loads: external.as_ref() },
    );
    let dt = clock.elapsed().as_secs_f64();
    out_dir(&a.out)?;
    let path = a.out.join(format!("{}_JointReaction_ReactionLoads.sto", model.name));
    write_reactions(&path, &res, a.precision)?;
    println!("wrote {} ({} frames x {} reactions, {:.1} us/frame)", path.display(), res.time.len(), requests.len(), dt * 1e6 / res.time.len().max(1) as f64);
    Ok(())
}
