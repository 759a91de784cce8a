//! Joint reaction loads as OpenSim's JointReaction analysis defines them: the spatial force
//! each joint transmits to its child body at the child joint frame origin (or the opposite
//! force at the parent frame origin), from the accelerations that the applied forces produce
//! (constrained forward dynamics), including the joint's own mobility forces.

use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::inverse::{inverse_dynamics, AppliedLoads, DynamicsData};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::{Mat3, Vec3};
use sinew_model::{JointId, Model};

/// Which body of the joint the load acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnBody {
    /// The child body, at the child joint frame origin.
    Child,
    /// The parent body, at the parent joint frame origin.
    Parent,
}

/// Frame the vectors are expressed in.
#[derive(Clone, Debug, PartialEq)]
pub enum ExpressIn {
    /// Ground.
    Ground,
    /// A body's frame.
    Body(sinew_model::BodyId),
    /// The parent (`false`) or child (`true`) joint frame of a joint.
    JointFrame(JointId, bool),
}

/// One requested reaction output.
#[derive(Clone, Debug)]
pub struct ReactionRequest {
    /// Joint.
    pub joint: JointId,
    /// Body the load acts on.
    pub on: OnBody,
    /// Frame of expression.
    pub frame: ExpressIn,
    /// Column prefix `<joint>_on_<body>_in_<frame>`.
    pub label: String,
}

/// Resolves a frame name as OpenSim's `express_in_frame` does: `ground`, `child`, `parent`,
/// a body name, or `<joint>/<body>_offset` for a joint's own offset frames.
pub fn resolve_frame(model: &Model, joint: JointId, name: &str) -> Option<(ExpressIn, String)> {
    let j = &model.joints[joint.idx()];
    let n = name.trim();
    match n {
        "ground" => return Some((ExpressIn::Ground, "ground".into())),
        "child" => return Some((ExpressIn::Body(j.child), model.bodies[j.child.idx()].name.clone())),
        "parent" => return Some((ExpressIn::Body(j.parent), model.bodies[j.parent.idx()].name.clone())),
        _ => {}
    }
    if let Some(b) = model.body_id(n) {
        return Some((if b.0 == 0 { ExpressIn::Ground } else { ExpressIn::Body(b) }, n.to_string()));
    }
    let last = n.rsplit('/').next().unwrap_or(n);
    let jname = n.split('/').find(|s| !s.is_empty()).unwrap_or("");
    if let Some(jid) = model.joint_id(jname) {
        let jj = &model.joints[jid.idx()];
        if last == format!("{}_offset", model.bodies[jj.child.idx()].name) {
            return Some((ExpressIn::JointFrame(jid, true), last.to_string()));
        }
        if last == format!("{}_offset", model.bodies[jj.parent.idx()].name) {
            return Some((ExpressIn::JointFrame(jid, false), last.to_string()));
        }
    }
    None
}

/// The 9 reaction columns per request per frame: force (N), moment (N m), point (m).
pub type ReactionRow = Vec<[f64; 9]>;

/// Per-thread evaluator.
pub struct JointReactionSolver {
    kin: KinematicsData,
    dyn_data: DynamicsData,
    sys: ConstrainedSystem,
    loads: AppliedLoads,
    tau: Vec<f64>,
    udot: Vec<f64>,
    lambda: Vec<f64>,
    scratch: Vec<f64>,
}

impl JointReactionSolver {
    /// Buffers for a model.
    pub fn new(model: &Model, tree: &Tree) -> Self {
        let sys = ConstrainedSystem::new(model, tree);
        let m = sys.rows();
        JointReactionSolver {
            kin: KinematicsData::new(tree),
            dyn_data: DynamicsData::new(tree),
            sys,
            loads: AppliedLoads::new(tree),
            tau: vec![0.0; tree.nu],
            udot: vec![0.0; tree.nu],
            lambda: vec![0.0; m],
            scratch: vec![0.0; tree.nu],
        }
    }

    /// Reactions at (t, q, u) with applied loads filled by `apply` (gravity is always on).
    /// Returns the constrained accelerations used.
    pub fn solve(
        &mut self,
        model: &Model,
        tree: &Tree,
        t: f64,
        q: &[f64],
        u: &[f64],
        apply: &mut dyn FnMut(&KinematicsData, &mut AppliedLoads),
        requests: &[ReactionRequest],
        out: &mut ReactionRow,
    ) -> &[f64] {
        self.kin.update_positions(tree, q);
        self.kin.update_velocities(tree, u);
        self.loads.clear();
        apply(&self.kin, &mut self.loads);
        // Generalized applied force: J^T (body wrenches) + mobility forces.
        self.tau.iter_mut().for_each(|x| *x = 0.0);
        for n in 1..tree.node_count() {
            let w = self.loads.node_wrench[n];
            if w.m != Vec3::zeros() || w.f != Vec3::zeros() {
                self.kin.add_spatial_force(tree, sinew_kinematics::NodeId(n as u32), &w.m, &w.f, &mut self.tau);
            }
        }
        for i in 0..tree.nu {
            self.tau[i] += self.loads.mobility[i];
        }
        self.sys.update(model, tree, &self.kin, q, u, t, &mut self.dyn_data);
        self.sys.accelerations(&self.tau, &mut self.udot);
        self.sys.multipliers(&self.tau, &mut self.lambda);
        self.sys.add_constraint_loads(model, tree, &self.kin, &self.lambda, &mut self.loads);
        inverse_dynamics(tree, &self.kin, q, u, &self.udot, true, Some(&self.loads), &mut self.dyn_data, &mut self.scratch);
        out.clear();
        for r in requests {
            let j = &model.joints[r.joint.idx()];
            let child_node = tree.node_of(j.child);
            let w = self.dyn_data.joint_wrench[child_node.idx()];
            let x_gc = self.kin.node_pose[child_node.idx()];
            let x_gp = self.kin.node_pose[tree.node_of(j.parent).idx()];
            let (point, force, moment) = match r.on {
                OnBody::Child => {
                    let o = x_gc.apply(&j.child_frame.translation_m);
                    (o, w.f, w.moment_about(&o))
                }
                OnBody::Parent => {
                    let o = x_gp.apply(&j.parent_frame.translation_m);
                    (o, -w.f, -w.moment_about(&o))
                }
            };
            let (rot, origin): (Mat3, Vec3) = match &r.frame {
                ExpressIn::Ground => (Mat3::identity(), Vec3::zeros()),
                ExpressIn::Body(b) => {
                    let x = self.kin.node_pose[tree.node_of(*b).idx()];
                    (x.rotation, x.translation_m)
                }
                ExpressIn::JointFrame(jid, child) => {
                    let jj = &model.joints[jid.idx()];
                    let x = if *child {
                        self.kin.node_pose[tree.node_of(jj.child).idx()].compose(&jj.child_frame)
                    } else {
                        self.kin.node_pose[tree.node_of(jj.parent).idx()].compose(&jj.parent_frame)
                    };
                    (x.rotation, x.translation_m)
                }
            };
            let rt = rot.transpose();
            let f = rt * force;
            let m = rt * moment;
            let p = rt * (point - origin);
            out.push([f.x, f.y, f.z, m.x, m.y, m.z, p.x, p.y, p.z]);
        }
        &self.udot
    }
}
