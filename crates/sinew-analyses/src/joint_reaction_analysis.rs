//! The JointReaction analysis as OpenSim's AnalyzeTool runs it: reaction requests from
//! `joint_names` / `apply_on_bodies` / `express_in_frame`, then per state frame the model's
//! forces (path springs, actuator forces from a `forces_file`, external loads) and the
//! constrained forward dynamics they produce, and the mobilizer reactions
//! ([`crate::joint_reaction`]).

use crate::applied_forces::{ActuatorForces, ModelForces, ModelForcesOptions};
use crate::external_loads::ExternalLoads;
use crate::joint_reaction::{resolve_frame, JointReactionSolver, OnBody, ReactionRequest};
use crate::motion::States;
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::Model;

/// Column suffixes of one reaction, in order.
pub const REACTION_SUFFIXES: [&str; 9] = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"];

/// Why the reaction requests of a JointReaction analysis cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum ReactionRequestError {
    /// A per-joint list (`apply_on_bodies`, `express_in_frame`) has the wrong length.
    #[error("{property} has {entries} entries; it must have 1 or one per joint ({joints})")]
    ListLength {
        /// The property, e.g. `apply_on_bodies`.
        property: &'static str,
        /// Entries given.
        entries: usize,
        /// Number of joints requested.
        joints: usize,
    },
    /// A requested joint is not in the model.
    #[error("model '{model}' has no joint '{joint}' (joints: {})", .known.join(", "))]
    UnknownJoint {
        /// Model name.
        model: String,
        /// The joint asked for.
        joint: String,
        /// The model's joints.
        known: Vec<String>,
    },
    /// An `apply_on_bodies` entry other than `child` or `parent`.
    #[error("apply_on_bodies must be 'child' or 'parent', not '{on}'")]
    OnBody {
        /// The entry (lower case).
        on: String,
    },
    /// An `express_in_frame` entry that names no frame.
    #[error("express_in_frame '{frame}' for joint '{joint}' is neither ground, child, parent, a body of model '{model}' nor one of the joint's frames")]
    UnknownFrame {
        /// The entry (trimmed).
        frame: String,
        /// The joint it is for.
        joint: String,
        /// Model name.
        model: String,
    },
}

/// Builds the reaction requests as `JointReaction::setupReactionList` does: `joints` is
/// `["ALL"]` (any case; every joint in JointSet order, as OpenSim) or joint names; `on` and `frames` hold
/// one entry for all joints or one per joint (`child`/`parent`; `ground`, `child`, `parent`,
/// a body name or a joint frame path such as `pin1/rod1_offset`).
///
/// Unlike OpenSim, which warns and skips an unknown joint name, an unknown joint or frame
/// is an error.
pub fn reaction_requests(model: &Model, joints: &[String], on: &[String], frames: &[String]) -> Result<Vec<ReactionRequest>, ReactionRequestError> {
    let joints: Vec<String> = if joints.is_empty() || (joints.len() == 1 && joints[0].eq_ignore_ascii_case("all")) {
        let mut set: Vec<&sinew_model::Joint> = model.joints.iter().collect();
        set.sort_by_key(|j| j.set_index);
        set.iter().map(|j| j.name.clone()).collect()
    } else {
        joints.to_vec()
    };
    let pick = |list: &[String], i: usize, default: &str, property: &'static str| -> Result<String, ReactionRequestError> {
        match list.len() {
            0 => Ok(default.to_string()),
            1 => Ok(list[0].clone()),
            n if n == joints.len() => Ok(list[i].clone()),
            entries => Err(ReactionRequestError::ListLength { property, entries, joints: joints.len() }),
        }
    };
    let mut out = Vec::with_capacity(joints.len());
    for (i, jname) in joints.iter().enumerate() {
        let jname = jname.trim();
        let jid = model.joint_id(jname).ok_or_else(|| ReactionRequestError::UnknownJoint {
            model: model.name.clone(),
            joint: jname.to_string(),
            known: model.joints.iter().map(|j| j.name.clone()).collect(),
        })?;
        let j = &model.joints[jid.idx()];
        let on_name = pick(on, i, "child", "apply_on_bodies")?.trim().to_ascii_lowercase();
        let (on_body, body) = match on_name.as_str() {
            "child" => (OnBody::Child, j.child),
            "parent" => (OnBody::Parent, j.parent),
            other => return Err(ReactionRequestError::OnBody { on: other.to_string() }),
        };
        let frame_name = pick(frames, i, "ground", "express_in_frame")?;
        let (frame, fname) = resolve_frame(model, jid, &frame_name).ok_or_else(|| ReactionRequestError::UnknownFrame {
            frame: frame_name.trim().to_string(),
            joint: jname.to_string(),
            model: model.name.clone(),
        })?;
        out.push(ReactionRequest { joint: jid, on: on_body, frame, label: format!("{jname}_on_{}_in_{fname}", model.bodies[body.idx()].name) });
    }
    Ok(out)
}

/// Column labels of the requests (`<label>_fx` ... `_pz`).
pub fn reaction_labels(requests: &[ReactionRequest]) -> Vec<String> {
    requests.iter().flat_map(|r| REACTION_SUFFIXES.iter().map(move |s| format!("{}_{s}", r.label))).collect()
}

/// Results of [`run_joint_reaction`].
#[derive(Clone, Debug)]
pub struct JointReactionResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Column labels.
    pub labels: Vec<String>,
    /// Per frame: 9 values per request (N, N m, m).
    pub rows: Vec<Vec<f64>>,
}

/// Inputs of [`run_joint_reaction`] besides the model and states.
#[derive(Clone, Copy, Debug, Default)]
pub struct JointReactionInputs<'a> {
    /// Actuator forces (`forces_file`).
    pub actuator_forces: Option<&'a ActuatorForces>,
    /// External loads.
    pub external_loads: Option<&'a ExternalLoads>,
}

/// Computes the requested reactions at the state frames `rows` (indices into `states`, e.g. a
/// range or [`crate::so::recorded_rows`]).
pub fn run_joint_reaction(
    model: &Model,
    tree: &Tree,
    paths: &PathSet,
    states: &States,
    rows: impl ExactSizeIterator<Item = usize>,
    requests: &[ReactionRequest],
    inputs: JointReactionInputs,
) -> JointReactionResult {
    let mut solver = JointReactionSolver::new(model, tree);
    let mut forces = ModelForces::new(
        model,
        tree,
        paths,
        ModelForcesOptions { path_springs: true, actuator_forces: inputs.actuator_forces, external_loads: inputs.external_loads },
    );
    let mut row = Vec::with_capacity(requests.len());
    let mut out = JointReactionResult { time: Vec::with_capacity(rows.len()), labels: reaction_labels(requests), rows: Vec::with_capacity(rows.len()) };
    for f in rows {
        let (t, q, u) = (states.time[f], &states.q[f], &states.u[f]);
        let mut apply = |kin: &sinew_kinematics::KinematicsData, loads: &mut sinew_dynamics::inverse::AppliedLoads| forces.apply(t, kin, q, u, loads);
        solver.solve(model, tree, t, q, u, &mut apply, requests, &mut row);
        out.time.push(t);
        out.rows.push(row.iter().flat_map(|r| r.iter().copied()).collect());
    }
    out
}
