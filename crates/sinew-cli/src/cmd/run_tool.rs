//! `sinew run-tool SETUP.xml`: runs an OpenSim InverseDynamicsTool or AnalyzeTool setup
//! (StaticOptimization, JointReaction, MuscleAnalysis) and writes the result files OpenSim
//! would write, under the names OpenSim gives them.

use super::common::out_dir;
use super::joint_reaction::write_reactions;
use anyhow::{anyhow, bail, Context, Result};
use sinew_analyses::analyze_tool::{analyze_external_loads, analyze_model, analyze_states, so_settings};
use sinew_analyses::applied_forces::{ActuatorForces, ModelForces, ModelForcesOptions};
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::motion::{map_table_with, MissingCoordinate, States};
use sinew_analyses::muscle_analysis::{all_coordinates, run_muscle_analysis, MomentArmMethod, MuscleAnalysisOptions};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::setup::{result_path, AnalysisSetup, AnalyzeSetup, InverseDynamicsSetup, ToolSetup, TypeDefaults};
use sinew_analyses::so::{analysis_rows, recorded_rows, run_static_optimization, FrameStatus};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::{ForceKind, Model};
use std::path::{Path, PathBuf};

/// Arguments.
#[derive(clap::Args)]
#[command(after_help = "Paths in the setup are relative to the setup file's folder, as OpenSim resolves them. \
Supported: InverseDynamicsTool (forces_to_exclude = Muscles, external_loads_file, time_range, \
lowpass_cutoff_frequency_for_coordinates; kinematic constraints are ignored as in OpenSim's ID tool) and \
AnalyzeTool with StaticOptimization, JointReaction and MuscleAnalysis (Length and MomentArm files, locked \
coordinates included), with external_loads_file (ground reactions), force_set_files and replace_force_set \
(CoordinateActuator, PointActuator, TorqueActuator residuals and reserves), step_interval (first and last frame, \
and every row whose index is a multiple of it) and use_muscle_physiology. Elements OpenSim 4.6 ignores \
(input_directory, a <defaults> block no object depends on) are noted. Any other option or analysis is an error \
naming the element and line. Also OpenSense's IMUPlacer and IMUInverseKinematicsTool (see `sinew imu-placer --help` \
and `sinew imu-ik --help`; --model names the model when the setup leaves model_file empty).")]
pub struct Args {
    /// The setup file (`<InverseDynamicsTool>` or `<AnalyzeTool>`).
    pub setup: PathBuf,
    /// Write the results here instead of the setup's `results_directory`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The model, for setups that leave model_file empty (IMUPlacer, IMUInverseKinematicsTool, ScaleTool); overrides it.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Read every muscle as this OpenSim class (e.g. `Thelen2003Muscle_Deprecated`), as OpenSim's renameType.
    #[arg(long)]
    pub muscle_type: Option<String>,
}

/// Runs the setup.
pub fn run(a: Args) -> Result<()> {
    let setup = ToolSetup::read(&a.setup)?;
    match setup {
        ToolSetup::InverseDynamics(s) => run_id(&s, &a),
        ToolSetup::Analyze(s) => run_analyze(&s, &a),
        ToolSetup::Scale(s) => super::scale::run_setup(&s, a.out.clone(), a.model.clone(), false),
        ToolSetup::InverseKinematics(s) => super::inverse_kinematics::run_setup(&s, a.out.as_deref()),
        ToolSetup::ImuPlacer(s) => {
            super::imu::placer_setup(&s, a.model.as_deref(), a.out.as_ref().map(|d| d.join(placer_output_name(&s, a.model.as_deref()))).as_deref())
        }
        ToolSetup::ImuInverseKinematics(s) => super::imu::ik_setup(&s, a.model.as_deref(), a.out.as_deref(), None),
        ToolSetup::Forward(s) => super::forward::run_setup(&s, a.out.as_deref()),
    }
}

/// File name of an IMUPlacer's calibrated model (placed into `--out` when given).
fn placer_output_name(s: &sinew_analyses::imu::setup::ImuPlacerSetup, model: Option<&Path>) -> PathBuf {
    let model = model.map(Path::to_path_buf).or_else(|| s.model_file.clone()).unwrap_or_default();
    let out = s.output_model_file.clone().unwrap_or_else(|| sinew_analyses::imu::placer::default_output_model(s, &model));
    PathBuf::from(out.file_name().unwrap_or_default())
}

/// Loads the setup's model, after checking that the setup's `<defaults>` would change none of its objects.
fn load_model(path: &Path, defaults: &TypeDefaults, a: &Args) -> Result<Model> {
    check_defaults(path, defaults)?;
    let model = load_osim_with(path, &LoadOptions { muscle_type: a.muscle_type.clone() })?;
    super::common::warn_model(&model);
    Ok(model)
}

/// Checks that the setup's `<defaults>` would change none of the objects of `path`, and notes them.
fn check_defaults(path: &Path, defaults: &TypeDefaults) -> Result<()> {
    defaults.check_file(path)?;
    if let Some(n) = defaults.note() {
        eprintln!("note: {n}");
    }
    Ok(())
}

fn setup_dir(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn external_loads(file: &Option<PathBuf>, model: &Model, setup_file: &Path) -> Result<Option<ExternalLoads>> {
    let Some(p) = file else { return Ok(None) };
    let el = ExternalLoads::load(p, model, &setup_dir(setup_file))?;
    for w in &el.warnings {
        eprintln!("warning: {w}");
    }
    Ok(Some(el))
}

fn storage_table(name: &str, description: &[&str], labels: &[String], time: &[f64], rows: &[Vec<f64>]) -> Table {
    let mut header = vec![name.to_string()];
    header.extend(description.iter().map(|s| s.to_string()));
    Table {
        name: name.to_string(),
        header,
        in_degrees: false,
        labels: labels.to_vec(),
        time: time.to_vec(),
        columns: (0..labels.len()).map(|j| rows.iter().map(|r| r[j]).collect()).collect(),
    }
}

fn write_table(path: &Path, name: &str, description: &[&str], labels: &[String], time: &[f64], rows: &[Vec<f64>], precision: usize) -> Result<()> {
    storage_table(name, description, labels, time, rows).write_storage(path, precision).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

fn run_id(s: &InverseDynamicsSetup, a: &Args) -> Result<()> {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    let model = load_model(&s.model_file, &s.defaults, a)?;
    if !s.exclude_muscles && model.muscles().next().is_some() {
        bail!(
            "{}:{}: {}: forces_to_exclude does not list Muscles: OpenSim would apply muscle forces from default muscle states, which sinew does not model; exclude them with <forces_to_exclude>Muscles</forces_to_exclude>",
            s.file.display(),
            s.forces_to_exclude_at.0,
            s.forces_to_exclude_at.1
        );
    }
    let table = Table::read(&s.coordinates_file)?;
    let mapped = map_table_with(&model, &table, &s.coordinates_file, true)?;
    let prepared = PreparedMotion::new(&model, &mapped, s.lowpass_hz, MissingCoordinate::Default, &s.coordinates_file)?;
    // InverseDynamicsTool: start = max(first, t0), end = min(last, t1), then the rows from the
    // last one at or before start to the last one at or before end (Storage::findIndex).
    let (first, last) = (prepared.time[0], prepared.time[prepared.time.len() - 1]);
    let rows = analysis_rows(&prepared.time, Some((first.max(s.time_range_s.0), last.min(s.time_range_s.1))));
    if rows.is_empty() {
        bail!("{}: no frame of {} in time_range", s.file.display(), s.coordinates_file.display());
    }
    let range = (prepared.time[rows.start], prepared.time[rows.end - 1]);
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let external = external_loads(&s.external_loads_file, &model, &s.file)?;
    if let Some(w) = external.as_ref().and_then(|e| e.range_warning(range.0, range.1)) {
        eprintln!("warning: {w}");
    }
    let mut forces =
        ModelForces::new(&model, &tree, &paths, ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: external.as_ref() });
    let id = if forces.is_empty() {
        run_inverse_dynamics(&model, &tree, &prepared, Some(range), None)
    } else {
        let mut f = |t: f64, kin: &KinematicsData, q: &[f64], u: &[f64], loads: &mut sinew_dynamics::inverse::AppliedLoads| forces.apply(t, kin, q, u, loads);
        run_inverse_dynamics(&model, &tree, &prepared, Some(range), Some(&mut f))
    };
    let dir = a.out.clone().unwrap_or_else(|| s.results_directory.clone());
    out_dir(&dir)?;
    write_table(&result_path(&dir, &s.output_gen_force_file), "Inverse Dynamics Generalized Forces", &[], &id.labels, &id.time, &id.tau, 8)?;
    Ok(())
}

const SO_ACTIVATION_DESCRIPTION: &[&str] = &["This file contains static optimization results.", ""];
const FORCES_DESCRIPTION: &[&str] = &[
    "",
    "This file contains the forces exerted on a model during a simulation.",
    "",
    "A force is a generalized force, meaning that it can be either a force (N) or a torque (Nm).",
    "",
    "Units are S.I. units (second, meters, Newtons, ...)",
    "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).",
    "",
];
const MA_DESCRIPTION: &[&str] = &[
    "",
    "This analysis gathers basic information about muscles during a simulation (e.g., forces, tendon lengths, moment arms, etc).",
    "Units are S.I. units (second, meters, Newtons, ...)",
    "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).",
    "",
];

fn run_analyze(s: &AnalyzeSetup, a: &Args) -> Result<()> {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    check_defaults(&s.model_file, &s.defaults)?;
    for f in &s.force_set_files {
        // The setup's templates fill properties the force-set files' actuators omit, too.
        check_defaults(f, &s.defaults)?;
    }
    let model = analyze_model(s, &LoadOptions { muscle_type: a.muscle_type.clone() })?;
    super::common::warn_model(&model);
    let states = analyze_states(&model, s)?;
    let rows = analysis_rows(&states.time, Some(s.time_range_s));
    if rows.is_empty() {
        bail!("{}: no state frame in initial_time..final_time", s.file.display());
    }
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let external = analyze_external_loads(s, &model)?.map(std::sync::Arc::new);
    for w in external.iter().flat_map(|e| &e.warnings) {
        eprintln!("warning: {w}");
    }
    if let Some(w) = external.as_ref().and_then(|e| e.range_warning(states.time[rows.start], states.time[rows.end - 1])) {
        eprintln!("warning: {w}");
    }
    let dir = a.out.clone().unwrap_or_else(|| s.results_directory.clone());
    out_dir(&dir)?;
    let prec = s.output_precision;
    for an in &s.analyses {
        let prefix = format!("{}_{}", s.name, an.name());
        match an {
            AnalysisSetup::StaticOptimization { .. } => {
                let settings = so_settings(s, an, external.clone()).expect("a StaticOptimization analysis");
                let res = run_static_optimization(&model, &tree, &paths, &states, &settings).map_err(|e| anyhow!("{}: {e}", s.model_file.display()))?;
                report_failed_frames(&res);
                write_table(
                    &result_path(&dir, &format!("{prefix}_activation")),
                    "Static Optimization",
                    SO_ACTIVATION_DESCRIPTION,
                    &res.names,
                    &res.time,
                    &res.activation,
                    prec,
                )?;
                // OpenSim's force reporter also records every ExternalForce (its data at each time).
                let (mut labels, mut rows) = (res.names.clone(), res.force.clone());
                if let Some(el) = &external {
                    labels.extend(el.forces.iter().flat_map(|f| f.record_labels(&model)));
                    let mut kin = KinematicsData::new(&tree);
                    for (row, f) in rows.iter_mut().zip(recorded_rows(&states.time, settings.time_range, settings.step_interval)) {
                        kin.update_positions(&tree, &states.q[f]);
                        for ef in &el.forces {
                            ef.record_values(states.time[f], &tree, &kin, row);
                        }
                    }
                }
                write_table(&result_path(&dir, &format!("{prefix}_force")), "ModelForces", FORCES_DESCRIPTION, &labels, &res.time, &rows, prec)?;
            }
            AnalysisSetup::JointReaction { forces_file, joint_names, apply_on_bodies, express_in_frame, step_interval, .. } => {
                let forces = match forces_file {
                    Some(p) => Some(ActuatorForces::read(&model, p)?),
                    None => None,
                };
                if let Some(m) = forces.as_ref().and_then(|f| f.first_missing.as_ref()) {
                    eprintln!("warning: {}: no column for actuator '{m}': it and every later actuator apply no force", forces_file.as_ref().unwrap().display());
                }
                let requests = reaction_requests(&model, joint_names, apply_on_bodies, express_in_frame)
                    .map_err(|e| anyhow!("{}: analysis '{}': {e}", s.file.display(), an.name()))?;
                let jr_rows = recorded_rows(&states.time, Some(s.time_range_s), *step_interval);
                let res = run_joint_reaction(
                    &model,
                    &tree,
                    &paths,
                    &states,
                    jr_rows.into_iter(),
                    &requests,
                    JointReactionInputs { actuator_forces: forces.as_ref(), external_loads: external.as_deref() },
                );
                let p = result_path(&dir, &format!("{prefix}_ReactionLoads"));
                write_reactions(&p, &res, prec)?;
                println!("wrote {}", p.display());
            }
            AnalysisSetup::MuscleAnalysis { muscle_list, coordinate_list, compute_moments, lists_at, .. } => {
                let lists = MaLists { muscles: muscle_list, coordinates: coordinate_list, at: lists_at };
                run_ma(&model, &tree, &paths, &states, rows.clone(), &lists, *compute_moments, &dir, &prefix, prec, &s.file)?;
            }
        }
    }
    Ok(())
}

/// Prints every frame static optimization did not solve, with the acceleration it misses per
/// coordinate for an infeasible frame.
pub fn report_failed_frames(res: &sinew_analyses::so::SoResult) {
    for (t, st) in res.time.iter().zip(&res.status) {
        match st {
            FrameStatus::Solved => {}
            FrameStatus::Infeasible(miss) => {
                let worst = miss.iter().filter(|(_, v)| v.abs() > 1e-9).map(|(c, v)| format!("{c} {v:.3e}")).collect::<Vec<_>>();
                eprintln!(
                    "warning: static optimization frame t = {t}: infeasible within the control bounds; acceleration missed (rad/s^2 or m/s^2): {}",
                    worst.join(", ")
                );
            }
            other => eprintln!("warning: static optimization frame t = {t}: {other:?}"),
        }
    }
}

/// A MuscleAnalysis' `muscle_list` and `moment_arm_coordinate_list`, with where they are in the setup.
struct MaLists<'a> {
    muscles: &'a [String],
    coordinates: &'a [String],
    at: &'a [(u32, String); 2],
}

#[allow(clippy::too_many_arguments)]
fn run_ma(
    model: &Model,
    tree: &Tree,
    paths: &PathSet,
    states: &States,
    rows: std::ops::Range<usize>,
    lists: &MaLists,
    compute_moments: bool,
    dir: &Path,
    prefix: &str,
    prec: usize,
    file: &Path,
) -> Result<()> {
    let (muscle_list, coordinate_list) = (lists.muscles, lists.coordinates);
    let where_ = |k: usize| format!("{}:{}: {}", file.display(), lists.at[k].0, lists.at[k].1);
    let is_all = |l: &[String]| l.is_empty() || (l.len() == 1 && l[0].eq_ignore_ascii_case("all"));
    let coords: Vec<usize> = if !compute_moments {
        Vec::new()
    } else if is_all(coordinate_list) {
        all_coordinates(model)
    } else {
        coordinate_list
            .iter()
            .map(|c| {
                model
                    .coord_id(c)
                    .map(|i| i.idx())
                    .ok_or_else(|| anyhow!("{}: moment_arm_coordinate_list names '{c}', which is not a coordinate of model '{}'", where_(1), model.name))
            })
            .collect::<Result<_>>()?
    };
    let sub = States { time: states.time[rows.clone()].to_vec(), q: states.q[rows.clone()].to_vec(), u: states.u[rows].to_vec() };
    let ma = run_muscle_analysis(
        model,
        tree,
        paths,
        &sub,
        &MuscleAnalysisOptions { coords: coords.clone(), method: MomentArmMethod::GeneralizedForce, muscles_only: true },
    );
    let cols: Vec<usize> = if is_all(muscle_list) {
        (0..ma.names.len()).collect()
    } else {
        muscle_list
            .iter()
            .map(|m| {
                ma.names.iter().position(|n| n == m).ok_or_else(|| {
                    let why = if matches!(model.force_id(m).map(|f| &model.forces[f.idx()].kind), Some(ForceKind::Muscle { .. })) {
                        "a muscle that applies no force"
                    } else {
                        "not a muscle"
                    };
                    anyhow!("{}: muscle_list names '{m}', {why} of model '{}'", where_(0), model.name)
                })
            })
            .collect::<Result<_>>()?
    };
    let labels: Vec<String> = cols.iter().map(|&k| ma.names[k].clone()).collect();
    let pick = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> { rows.iter().map(|r| cols.iter().map(|&k| r[k]).collect()).collect() };
    write_table(&result_path(dir, &format!("{prefix}_Length")), "Length", MA_DESCRIPTION, &labels, &ma.time, &pick(&ma.length_m), prec)?;
    for (ci, &c) in coords.iter().enumerate() {
        let q = format!("MomentArm_{}", model.coordinates[c].name);
        // NaN where the constraints leave the coordinate no motion, as OpenSim writes it.
        let p = result_path(dir, &format!("{prefix}_{q}"));
        storage_table(&q, MA_DESCRIPTION, &labels, &ma.time, &pick(&ma.moment_arm_m[ci]))
            .write_storage_allowing_nan(&p, prec)
            .with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    eprintln!(
        "note: {}: MuscleAnalysis '{prefix}': only the kinematic files (Length{}) are written; fibre, tendon, force, moment and power quantities need muscle states, which sinew does not model",
        file.display(),
        if coords.is_empty() { "" } else { ", MomentArm_<coordinate>" }
    );
    Ok(())
}
