//! Forward kinematics: node poses, per-mobility twists and node velocities in ground.
//!
//! Twists are Plücker pairs `(w, v0)` about the ground origin: a point `p` (in ground)
//! moving with the node has velocity `v0 + w x p`.

use crate::mobilizer::MobilizerState;
use crate::tree::{NodeId, Tree};
use sinew_model::math::spatial::{Transform, Vec3};

/// Per-thread kinematic results for one pose; sized once by [`KinematicsData::new`].
#[derive(Clone, Debug)]
pub struct KinematicsData {
    /// X_G,node for every node.
    pub node_pose: Vec<Transform>,
    /// X_G,F for every mobilizer.
    pub mobilizer_frame: Vec<Transform>,
    /// Pose and velocity map (in F) of every mobilizer.
    pub mobilizer_state: Vec<MobilizerState>,
    /// Angular part of each mobility's unit twist, in ground (rad/s per unit u).
    pub twist_w: Vec<Vec3>,
    /// Linear part (about the ground origin) of each mobility's unit twist, in ground.
    pub twist_v0: Vec<Vec3>,
    /// Angular velocity of each node in ground, rad/s (after [`KinematicsData::update_velocities`]).
    pub node_omega: Vec<Vec3>,
    /// Linear Plücker velocity of each node about the ground origin, m/s.
    pub node_v0: Vec<Vec3>,
}

impl KinematicsData {
    /// Buffers sized for a tree.
    pub fn new(tree: &Tree) -> Self {
        let nn = tree.node_count();
        let nm = tree.mobilizers.len();
        KinematicsData {
            node_pose: vec![Transform::identity(); nn],
            mobilizer_frame: vec![Transform::identity(); nm],
            mobilizer_state: vec![MobilizerState::default(); nm],
            twist_w: vec![Vec3::zeros(); tree.nu],
            twist_v0: vec![Vec3::zeros(); tree.nu],
            node_omega: vec![Vec3::zeros(); nn],
            node_v0: vec![Vec3::zeros(); nn],
        }
    }

    /// Computes node poses and mobility twists for coordinates `q` (rad or m, coordinate order).
    pub fn update_positions(&mut self, tree: &Tree, q: &[f64]) {
        debug_assert_eq!(q.len(), tree.nu);
        for (i, m) in tree.mobilizers.iter().enumerate() {
            let x_gf = self.node_pose[m.parent.idx()].compose(&m.parent_frame);
            let st = m.kind.state(q, m.first_mobility);
            let x_gm = x_gf.compose(&st.x_fm);
            self.node_pose[m.child.idx()] = x_gm.compose(&m.child_in_m);
            let o_m = x_gm.translation_m;
            for k in 0..m.dof {
                let w = x_gf.rotation * st.s_ang[k];
                let v = x_gf.rotation * st.s_lin[k];
                self.twist_w[m.first_mobility + k] = w;
                self.twist_v0[m.first_mobility + k] = v - w.cross(&o_m);
            }
            self.mobilizer_frame[i] = x_gf;
            self.mobilizer_state[i] = st;
        }
    }

    /// Computes node velocities for speeds `u` (after [`Self::update_positions`]).
    pub fn update_velocities(&mut self, tree: &Tree, u: &[f64]) {
        self.node_omega[0] = Vec3::zeros();
        self.node_v0[0] = Vec3::zeros();
        for m in &tree.mobilizers {
            let mut w = self.node_omega[m.parent.idx()];
            let mut v = self.node_v0[m.parent.idx()];
            for k in m.first_mobility..m.first_mobility + m.dof {
                w += self.twist_w[k] * u[k];
                v += self.twist_v0[k] * u[k];
            }
            self.node_omega[m.child.idx()] = w;
            self.node_v0[m.child.idx()] = v;
        }
    }

    /// Ground position of a station given in a node's frame.
    #[inline]
    pub fn station_in_ground(&self, node: NodeId, station: &Vec3) -> Vec3 {
        self.node_pose[node.idx()].apply(station)
    }

    /// Ground velocity of the material point of `node` currently at ground position `p`.
    #[inline]
    pub fn point_velocity(&self, node: NodeId, p: &Vec3) -> Vec3 {
        self.node_v0[node.idx()] + self.node_omega[node.idx()].cross(p)
    }

    /// Adds `J_p^T f` (the generalized force of a ground force `f` applied at ground point `p`
    /// of `node`) into `tau`, for every mobility that moves the node.
    #[inline]
    pub fn add_point_force(&self, tree: &Tree, node: NodeId, p: &Vec3, f: &Vec3, tau: &mut [f64]) {
        let mut n = node;
        while let Some(mi) = tree.node_mobilizer[n.idx()] {
            let m = &tree.mobilizers[mi];
            for k in m.first_mobility..m.first_mobility + m.dof {
                tau[k] += (self.twist_v0[k] + self.twist_w[k].cross(p)).dot(f);
            }
            n = m.parent;
        }
    }

    /// Adds the generalized force of a spatial force (moment `m` about the ground origin,
    /// force `f`, both in ground) acting on `node`.
    #[inline]
    pub fn add_spatial_force(&self, tree: &Tree, node: NodeId, moment_about_origin: &Vec3, f: &Vec3, tau: &mut [f64]) {
        let mut n = node;
        while let Some(mi) = tree.node_mobilizer[n.idx()] {
            let m = &tree.mobilizers[mi];
            for k in m.first_mobility..m.first_mobility + m.dof {
                tau[k] += self.twist_w[k].dot(moment_about_origin) + self.twist_v0[k].dot(f);
            }
            n = m.parent;
        }
    }
}
