//! The non-muscle force elements that act from the state alone (q, u, t): their forces on
//! bodies and mobilities, one file per kind. Kinematics (poses and velocities) must be
//! updated for (q, u) before evaluating.

pub mod bushing;
pub mod coordinate_limit;
pub mod expression_bushing;
pub mod expression_coordinate;
pub mod hunt_crossley;
pub mod ligament;
pub mod point_to_point_spring;
pub mod prescribed;
pub mod smooth_sphere_half_space;
pub mod spring_generalized;

use crate::inverse::AppliedLoads;
use crate::spatial::Wrench;
use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{ForceId, ForceKind, Model};

/// Receiver of the loads a force element applies (ground axes).
pub trait ForceSink {
    /// Force `f` at ground point `p` of `node`, N.
    fn point_force(&mut self, node: NodeId, p: &Vec3, f: &Vec3);
    /// Pure moment `m` on `node`, N m.
    fn moment(&mut self, node: NodeId, m: &Vec3);
    /// Generalized force on mobility `k` (N m or N).
    fn mobility_force(&mut self, k: usize, tau: f64);
}

impl ForceSink for AppliedLoads {
    fn point_force(&mut self, node: NodeId, p: &Vec3, f: &Vec3) {
        self.add_point_force(node, p, f);
    }
    fn moment(&mut self, node: NodeId, m: &Vec3) {
        let w = &mut self.node_wrench[node.idx()];
        *w = w.add(&Wrench { m: *m, f: Vec3::zeros() });
    }
    fn mobility_force(&mut self, k: usize, tau: f64) {
        self.mobility[k] += tau;
    }
}

/// A sink that accumulates the generalized forces (`J^T F`) of the loads into `tau`.
pub struct GeneralizedForces<'a> {
    /// Tree of the model.
    pub tree: &'a Tree,
    /// Kinematics at the current pose.
    pub kin: &'a KinematicsData,
    /// Generalized forces, one per mobility (added to).
    pub tau: &'a mut [f64],
}

impl ForceSink for GeneralizedForces<'_> {
    fn point_force(&mut self, node: NodeId, p: &Vec3, f: &Vec3) {
        self.kin.add_point_force(self.tree, node, p, f, self.tau);
    }
    fn moment(&mut self, node: NodeId, m: &Vec3) {
        self.kin.add_spatial_force(self.tree, node, m, &Vec3::zeros(), self.tau);
    }
    fn mobility_force(&mut self, k: usize, tau: f64) {
        self.tau[k] += tau;
    }
}

/// Applies force `id` of the model at time `t` (s) if it is a state force
/// ([`ForceKind::is_state_force`]); returns false (and applies nothing) for any other kind.
/// `kin` must hold (q, u).
pub fn apply_state_force(model: &Model, id: ForceId, t: f64, tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], sink: &mut impl ForceSink) -> bool {
    match &model.forces[id.idx()].kind {
        ForceKind::CoordinateLimit(p) => coordinate_limit::apply(p, q, u, sink),
        ForceKind::Bushing(p) => bushing::apply(p, tree, kin, sink),
        ForceKind::PointToPointSpring(p) => point_to_point_spring::apply(p, tree, kin, sink),
        ForceKind::HuntCrossley(p) => hunt_crossley::apply(p, tree, kin, sink),
        ForceKind::SpringGeneralized(p) => spring_generalized::apply(p, q, u, sink),
        ForceKind::ExpressionCoordinate(p) => expression_coordinate::apply(p, q, u, sink),
        ForceKind::Prescribed(p) => prescribed::apply(p, t, tree, kin, sink),
        ForceKind::ExpressionBushing(p) => expression_bushing::apply(p, tree, kin, sink),
        ForceKind::SmoothSphereHalfSpace(p) => smooth_sphere_half_space::apply(p, tree, kin, sink),
        _ => return false,
    }
    true
}

/// Applies every state force of the model that applies force (`Model::state_forces`) at time `t`, s.
pub fn apply_state_forces(model: &Model, t: f64, tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], sink: &mut impl ForceSink) {
    for id in model.state_forces() {
        apply_state_force(model, id, t, tree, kin, q, u, sink);
    }
}
