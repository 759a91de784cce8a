//! Straps between a human segment and an exoskeleton segment (seed 003): tri-directional
//! spring-dampers with per-axis stiffness and damping, expressed in the human segment's frame.
//!
//! Relative displacement `d = R_A^T (p_B - p_A) - d_rest` (m, in body A's frame) of the strap
//! point on body B (exoskeleton) from the strap point on body A (human); its rate
//! `d' = R_A^T (v_B - v_A) - w_A x (R_A^T (p_B - p_A))` in A's frame. Force on B
//! `F_B = -R_A (K d + C d')` (N, ground), `-F_B` on A at A's point.

use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::math::spatial::Vec3;

/// One strap, compiled (nodes resolved).
#[derive(Clone, Debug)]
pub struct Strap {
    /// Name (output column prefix).
    pub name: String,
    /// Human segment's node (strap frame).
    pub node_a: NodeId,
    /// Strap point on A, m in A's frame.
    pub point_in_a_m: Vec3,
    /// Exoskeleton segment's node.
    pub node_b: NodeId,
    /// Strap point on B, m in B's frame.
    pub point_in_b_m: Vec3,
    /// Per-axis stiffness along A's x, y, z, N/m.
    pub stiffness_n_per_m: [f64; 3],
    /// Per-axis damping, N s/m.
    pub damping_n_s_per_m: [f64; 3],
    /// Rest displacement, m in A's frame (zero: the points coincide at rest).
    pub rest_m: Vec3,
}

/// A strap's state at one instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct StrapState {
    /// Relative displacement d, m in A's frame.
    pub displacement_m: [f64; 3],
    /// Force on the exoskeleton segment in A's frame, N (`-(K d + C d')`).
    pub force_on_exo_n: [f64; 3],
}

impl Strap {
    /// Evaluates the strap at the current kinematics and adds its generalized forces to `tau`.
    pub fn apply(&self, tree: &Tree, kin: &KinematicsData, tau: &mut [f64]) -> StrapState {
        let (state, l) = self.loads(kin);
        kin.add_point_force(tree, self.node_b, &l.point_b_g, &l.force_on_b_g, tau);
        kin.add_point_force(tree, self.node_a, &l.point_a_g, &(-l.force_on_b_g), tau);
        state
    }

    /// The strap's state and its loads in ground at the current kinematics (no side effect).
    pub fn loads(&self, kin: &KinematicsData) -> (StrapState, StrapLoads) {
        let pa = kin.station_in_ground(self.node_a, &self.point_in_a_m);
        let pb = kin.station_in_ground(self.node_b, &self.point_in_b_m);
        let ra = kin.node_pose[self.node_a.idx()].rotation;
        let va = kin.point_velocity(self.node_a, &pa);
        let vb = kin.point_velocity(self.node_b, &pb);
        let wa = ra.transpose() * kin.node_omega[self.node_a.idx()];
        let rel = ra.transpose() * (pb - pa);
        let d = rel - self.rest_m;
        let ddot = ra.transpose() * (vb - va) - wa.cross(&rel);
        let mut f_local = Vec3::zeros();
        for k in 0..3 {
            f_local[k] = -(self.stiffness_n_per_m[k] * d[k] + self.damping_n_s_per_m[k] * ddot[k]);
        }
        let f = ra * f_local;
        (
            StrapState { displacement_m: [d[0], d[1], d[2]], force_on_exo_n: [f_local[0], f_local[1], f_local[2]] },
            StrapLoads { point_a_g: pa, point_b_g: pb, force_on_b_g: f },
        )
    }
}

/// A strap's loads in ground: `force_on_b_g` on the exoskeleton at `point_b_g`, its opposite on
/// the human segment at `point_a_g`.
#[derive(Clone, Copy, Debug)]
pub struct StrapLoads {
    /// Strap point on the human segment, m in ground.
    pub point_a_g: Vec3,
    /// Strap point on the exoskeleton segment, m in ground.
    pub point_b_g: Vec3,
    /// Force on the exoskeleton segment, N in ground.
    pub force_on_b_g: Vec3,
}
