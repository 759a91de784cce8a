//! Joint reactions of a hybrid run, as sinew's JointReaction analysis
//! (`sinew_analyses::joint_reaction`) defines them: at each report time, the spatial force a
//! joint transmits to its child (at the child joint frame origin) or to its parent, from the
//! constrained forward dynamics of every force the hybrid loop applied at that time:
//! gravity, the model's passive and state forces (PathSprings, ligaments, coordinate limits,
//! bushings, contact), the external loads, the recruited actuators (muscles and path
//! actuators as tensions along their paths, coordinate actuators and reserves as generalized
//! forces, point and torque actuators as body loads), the straps (a point force on the
//! exoskeleton segment and its opposite on the human segment) and the controllers' torques
//! (generalized forces on their exoskeleton coordinates).
//!
//! With every coordinate prescribed this is `sinew joint-reaction` on the static-optimization
//! forces of the same input (`tests/hybrid_reactions.rs`). With free coordinates the
//! accelerations the solver finds are the hybrid loop's (the recruited forces meet the
//! prescribed targets, the free rows are the integrated ones) as long as recruitment solved.
//! Forces the loop applies that are not listed above (e.g. contact elements added to the loop
//! itself rather than to the model) are not included.

use super::{Device, HybridError, HybridModel, HybridResult, HybridSpec};
use sinew_analyses::applied_forces::{BodyLoad, ModelForces, ModelForcesOptions};
use sinew_analyses::joint_reaction::{JointReactionSolver, ReactionRequest, ReactionRow};
use sinew_analyses::joint_reaction_analysis::{reaction_labels, JointReactionResult};
use sinew_analyses::so::ActuatorKind;
use sinew_dynamics::inverse::AppliedLoads;
use sinew_kinematics::path::PathData;
use sinew_kinematics::KinematicsData;

/// The requested reactions at every report time of `res` (a recruitment-mode run of `spec` with
/// `device`): 9 columns per request (force N, moment N m, point m, in the request's frame).
pub fn hybrid_joint_reactions(
    hm: &HybridModel,
    spec: &HybridSpec,
    device: &Device,
    res: &HybridResult,
    requests: &[ReactionRequest],
) -> Result<JointReactionResult, HybridError> {
    let (model, tree, paths) = (&hm.model, &hm.tree, &hm.paths);
    if res.actuator_force_n.len() != res.time_s.len() {
        return Err(HybridError::Settings(
            "joint reactions need the recruited actuator forces: a run with some coordinate prescribed (every coordinate free is forward mode)".into(),
        ));
    }
    let mut free = spec.free.clone();
    free.sort_unstable();
    free.dedup();
    let acts = super::recruited_actuators(model, paths, &spec.so, &free)?;
    if acts.len() != res.actuator_names.len() || acts.iter().zip(&res.actuator_names).any(|(a, n)| a.name != *n) {
        return Err(HybridError::Settings("joint reactions: the run's actuators are not this model's and settings'".into()));
    }
    if res.straps.iter().any(|r| r.len() != device.straps.len()) || res.controller_torque_nm.iter().any(|r| r.len() != device.controllers.len()) {
        return Err(HybridError::Settings("joint reactions: the run's straps or controllers are not this device's".into()));
    }
    let mut solver = JointReactionSolver::new(model, tree);
    let mut forces = ModelForces::new(
        model,
        tree,
        paths,
        ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: spec.so.external_loads.as_deref() },
    );
    let mut pdata: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
    let mut row: ReactionRow = Vec::with_capacity(requests.len());
    let mut out =
        JointReactionResult { time: Vec::with_capacity(res.time_s.len()), labels: reaction_labels(requests), rows: Vec::with_capacity(res.time_s.len()) };
    for i in 0..res.time_s.len() {
        let (t, q, u) = (res.time_s[i], &res.q[i], &res.u[i]);
        let f_act = &res.actuator_force_n[i];
        let torques = &res.controller_torque_nm[i];
        let mut apply = |kin: &KinematicsData, loads: &mut AppliedLoads| {
            forces.apply(t, kin, q, u, loads);
            for (a, &f) in acts.iter().zip(f_act) {
                if f == 0.0 {
                    continue;
                }
                match &a.kind {
                    ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } => {
                        let d = &mut pdata[*path];
                        d.compute_geometry(model, &paths.paths[*path], kin, q);
                        d.compute_forces(model, tree, &paths.paths[*path], kin, q);
                        for uf in &d.unit_forces {
                            if uf.force.iter().all(|x| x.is_finite()) {
                                loads.add_point_force(uf.node, &uf.point, &(uf.force * f));
                            }
                        }
                        for (c, v) in &d.unit_mobility_forces {
                            loads.mobility[*c] += v * f;
                        }
                    }
                    ActuatorKind::Coordinate { coord, .. } => loads.mobility[*coord] += f,
                    ActuatorKind::Body { force, .. } => {
                        if let Some(l) = BodyLoad::of(&model.forces[force.idx()].kind, f, tree, kin) {
                            l.add_to(loads);
                        }
                    }
                }
            }
            for s in &device.straps {
                let (_, l) = s.loads(kin);
                if s.node_b.0 != 0 {
                    loads.add_point_force(s.node_b, &l.point_b_g, &l.force_on_b_g);
                }
                if s.node_a.0 != 0 {
                    loads.add_point_force(s.node_a, &l.point_a_g, &(-l.force_on_b_g));
                }
            }
            for (c, &tq) in device.controllers.iter().zip(torques) {
                loads.mobility[c.actuated_coord] += tq;
            }
        };
        solver.solve(model, tree, t, q, u, &mut apply, requests, &mut row);
        out.time.push(t);
        out.rows.push(row.iter().flat_map(|r| r.iter().copied()).collect());
    }
    Ok(out)
}

/// Per request, the largest force magnitude `|(fx, fy, fz)|` over the run's report times, N.
pub fn peak_reaction_force_n(r: &JointReactionResult) -> Vec<f64> {
    let n = r.labels.len() / 9;
    (0..n).map(|k| r.rows.iter().map(|row| (row[9 * k].powi(2) + row[9 * k + 1].powi(2) + row[9 * k + 2].powi(2)).sqrt()).fold(0.0, f64::max)).collect()
}

impl super::Recruiter<'_> {
    /// The recruited actuators' forces of the last evaluation (N, or N m): x times the force
    /// per unit variable, in [`super::Recruiter::names`] order.
    pub fn actuator_forces(&self) -> Vec<f64> {
        (0..self.acts.len()).map(|j| self.x[j] * self.per_var[j]).collect()
    }
}
