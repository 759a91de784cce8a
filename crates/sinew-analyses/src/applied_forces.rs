//! The forces an analysis applies to the model besides gravity and inertia, filled per frame
//! into [`AppliedLoads`]:
//!
//! - `PathSpring`s and `Ligament`s, from their path length and speed, and the other
//!   state forces (`sinew_dynamics::force`: coordinate limits, bushings, springs, contact);
//! - actuator forces read from a file ([`ActuatorForces`], e.g. a static-optimization force
//!   file), applied as OpenSim's JointReaction `forces_file` does: each actuator found by name
//!   is put in override mode with the value interpolated linearly in time (muscles and path
//!   actuators: tension along the path; `CoordinateActuator`s: generalized force;
//!   `PointActuator`s and `TorqueActuator`s: a force at a body point, a torque pair, [`BodyLoad`]);
//! - `ExternalLoads`.
//!
//! Muscles and actuators without a value from a file apply no force: sinew does not model
//! muscle activation/fibre states, from which OpenSim would compute them.

use crate::external_loads::ExternalLoads;
use sinew_dynamics::force::ligament::path_tension;
use sinew_dynamics::inverse::AppliedLoads;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, NodeId, Tree};
use sinew_model::io::table::Table;
use sinew_model::math::spatial::Vec3;
use sinew_model::{Error, ForceId, ForceKind, Model};
use std::path::{Path, PathBuf};

/// Actuator forces over time from a Storage file (columns named by actuator), as OpenSim's
/// JointReaction `forces_file`.
#[derive(Clone, Debug)]
pub struct ActuatorForces {
    /// The file.
    pub path: PathBuf,
    /// Times of the rows, s.
    time: Vec<f64>,
    /// Per applied actuator: (force, column of the file), in the model's actuator order.
    pub applied: Vec<(ForceId, usize)>,
    /// The first actuator of the model missing from the file, if any. OpenSim's
    /// `JointReaction::record` stops applying file values there (primer section 6), so it and
    /// every later actuator apply no file force.
    pub first_missing: Option<String>,
    columns: Vec<Vec<f64>>,
}

/// True for the force kinds OpenSim lists in `Model::getActuators()`.
fn is_actuator(kind: &ForceKind) -> bool {
    matches!(
        kind,
        ForceKind::Muscle { .. }
            | ForceKind::PathActuator { .. }
            | ForceKind::CoordinateActuator { .. }
            | ForceKind::PointActuator(_)
            | ForceKind::TorqueActuator(_)
    )
}

/// The body load of a `PointActuator` or `TorqueActuator` at the current pose, in ground.
#[derive(Clone, Copy, Debug)]
pub enum BodyLoad {
    /// A force (N) at a ground point (m) on a node.
    Point {
        /// Node the force acts on.
        node: NodeId,
        /// Application point in ground, m.
        point_g: Vec3,
        /// Force in ground, N.
        force_g: Vec3,
    },
    /// A torque (N m, ground) on node A and its opposite on node B.
    Torque {
        /// Node receiving `+torque`.
        node_a: NodeId,
        /// Node receiving `-torque`.
        node_b: NodeId,
        /// Torque on A in ground, N m.
        torque_g: Vec3,
    },
}

impl BodyLoad {
    /// The load of `kind` (a `PointActuator` or `TorqueActuator`; `None` for other kinds)
    /// applying `force` (N or N m, i.e. control * optimal force or an override value).
    #[inline]
    pub fn of(kind: &ForceKind, force: f64, tree: &Tree, kin: &KinematicsData) -> Option<BodyLoad> {
        match kind {
            ForceKind::PointActuator(p) => {
                let node = tree.node_of(p.body);
                let (point_g, force_g) = p.load_in_ground(&kin.node_pose[node.idx()], force);
                Some(BodyLoad::Point { node, point_g, force_g })
            }
            ForceKind::TorqueActuator(t) => {
                let node_a = tree.node_of(t.body_a);
                Some(BodyLoad::Torque { node_a, node_b: tree.node_of(t.body_b), torque_g: t.torque_in_ground(&kin.node_pose[node_a.idx()].rotation, force) })
            }
            _ => None,
        }
    }

    /// Adds the load to `loads` (nothing is added to ground).
    #[inline]
    pub fn add_to(&self, loads: &mut AppliedLoads) {
        match *self {
            BodyLoad::Point { node, point_g, force_g } => {
                if node.0 != 0 {
                    loads.add_point_force(node, &point_g, &force_g);
                }
            }
            BodyLoad::Torque { node_a, node_b, torque_g } => {
                for (n, m) in [(node_a, torque_g), (node_b, -torque_g)] {
                    if n.0 != 0 {
                        loads.node_wrench[n.idx()].m += m;
                    }
                }
            }
        }
    }

    /// Adds the generalized force `J^T` of the load to `tau` (length nu).
    #[inline]
    pub fn add_generalized(&self, tree: &Tree, kin: &KinematicsData, tau: &mut [f64]) {
        match *self {
            BodyLoad::Point { node, point_g, force_g } => kin.add_spatial_force(tree, node, &point_g.cross(&force_g), &force_g, tau),
            BodyLoad::Torque { node_a, node_b, torque_g } => {
                kin.add_spatial_force(tree, node_a, &torque_g, &Vec3::zeros(), tau);
                kin.add_spatial_force(tree, node_b, &-torque_g, &Vec3::zeros(), tau);
            }
        }
    }
}

impl ActuatorForces {
    /// Reads a forces file and matches its columns to the model's actuators (force-set order).
    pub fn read(model: &Model, path: &Path) -> Result<ActuatorForces, Error> {
        let table = Table::read(path)?;
        Self::from_table(model, &table, path)
    }

    /// Matches a table's columns to the model's actuators (force-set order), stopping at the
    /// first actuator without a column.
    pub fn from_table(model: &Model, table: &Table, path: &Path) -> Result<ActuatorForces, Error> {
        if table.time.is_empty() {
            return Err(Error::Motion { path: path.to_path_buf(), message: "the forces file has no rows".into() });
        }
        let mut applied = Vec::new();
        let mut first_missing = None;
        for (i, f) in model.forces.iter().enumerate() {
            if !is_actuator(&f.kind) {
                continue;
            }
            match table.column_index(&f.name) {
                Some(c) => applied.push((ForceId(i as u32), c)),
                None => {
                    first_missing = Some(f.name.clone());
                    break;
                }
            }
        }
        if let (true, Some(m)) = (applied.is_empty(), &first_missing) {
            return Err(Error::Motion {
                path: path.to_path_buf(),
                message: format!(
                    "the forces file has no column for actuator '{m}' (the first actuator of model '{}'), so no actuator force could be applied",
                    model.name
                ),
            });
        }
        Ok(ActuatorForces { path: path.to_path_buf(), time: table.time.clone(), applied, first_missing, columns: table.columns.clone() })
    }

    /// Value of file column `col` at time `t` by OpenSim's `Storage::getDataAtTime`: linear
    /// between the rows around t (the last row at or before t and the next), extrapolating with
    /// the first or last interval outside the data.
    pub fn value_at(&self, t: f64, col: usize) -> f64 {
        let time = &self.time;
        let n = time.len();
        let y = &self.columns[col];
        if n == 1 {
            return y[0];
        }
        // findIndex: last row with time <= t (0 if t is before the first row).
        let i = time.partition_point(|x| *x <= t).saturating_sub(1);
        let (i1, i2) = if i + 1 == n { (n - 2, n - 1) } else { (i, i + 1) };
        let den = time[i2] - time[i1];
        let pct = if den < f64::EPSILON { 0.0 } else { (t - time[i1]) / den };
        if pct == 0.0 {
            y[i1]
        } else {
            y[i1] + pct * (y[i2] - y[i1])
        }
    }

    /// First and last time of the file, s.
    pub fn time_range_s(&self) -> (f64, f64) {
        (self.time[0], self.time[self.time.len() - 1])
    }
}

/// What [`ModelForces`] applies.
#[derive(Clone, Copy, Debug, Default)]
pub struct ModelForcesOptions<'a> {
    /// Apply the passive forces that follow from the state: `PathSpring` tensions and the
    /// state forces of `sinew_dynamics::force` (CoordinateLimitForce, BushingForce,
    /// PointToPointSpring, HuntCrossleyForce). OpenSim applies every non-excluded force.
    pub path_springs: bool,
    /// Actuator values from a file.
    pub actuator_forces: Option<&'a ActuatorForces>,
    /// External loads.
    pub external_loads: Option<&'a ExternalLoads>,
}

/// Per-thread applier of the model's forces; sized once.
pub struct ModelForces<'a> {
    model: &'a Model,
    tree: &'a Tree,
    paths: &'a PathSet,
    options: ModelForcesOptions<'a>,
    data: Vec<PathData>,
    /// Per path: apply it as a passive path force (`PathSpring`, `Ligament`).
    spring: Vec<bool>,
    /// Per path: index into `options.actuator_forces.applied`.
    path_override: Vec<Option<usize>>,
    /// Coordinate actuators overridden: (coordinate index, index into `applied`).
    coord_override: Vec<(usize, usize)>,
    /// Point and torque actuators overridden: (force, index into `applied`).
    body_override: Vec<(ForceId, usize)>,
}

impl<'a> ModelForces<'a> {
    /// Buffers for a model.
    pub fn new(model: &'a Model, tree: &'a Tree, paths: &'a PathSet, options: ModelForcesOptions<'a>) -> Self {
        let np = paths.paths.len();
        let mut spring = vec![false; np];
        let mut path_override = vec![None; np];
        let mut coord_override = Vec::new();
        let mut body_override = Vec::new();
        for (pi, f) in paths.force.iter().enumerate() {
            spring[pi] = options.path_springs && matches!(model.forces[f.idx()].kind, ForceKind::PathSpring { .. } | ForceKind::Ligament { .. });
        }
        if let Some(af) = options.actuator_forces {
            for (k, (fid, _)) in af.applied.iter().enumerate() {
                let f = &model.forces[fid.idx()];
                if !f.applies_force {
                    continue;
                }
                match &f.kind {
                    ForceKind::CoordinateActuator { coord, .. } => coord_override.push((coord.idx(), k)),
                    ForceKind::PointActuator(_) | ForceKind::TorqueActuator(_) => body_override.push((*fid, k)),
                    _ => {
                        if let Some(pi) = paths.index_of(*fid) {
                            path_override[pi] = Some(k);
                        }
                    }
                }
            }
        }
        let data = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
        ModelForces { model, tree, paths, options, data, spring, path_override, coord_override, body_override }
    }

    /// True if nothing would ever be applied.
    pub fn is_empty(&self) -> bool {
        let state_forces = self.options.path_springs && self.model.state_forces().next().is_some();
        !state_forces
            && !self.spring.iter().any(|s| *s)
            && self.path_override.iter().all(|o| o.is_none())
            && self.coord_override.is_empty()
            && self.body_override.is_empty()
            && self.options.external_loads.is_none()
    }

    /// Adds the forces at time `t` and state (q, u) to `loads` (kinematics updated for q and u).
    pub fn apply(&mut self, t: f64, kin: &KinematicsData, q: &[f64], u: &[f64], loads: &mut AppliedLoads) {
        let (model, tree) = (self.model, self.tree);
        for (pi, p) in self.paths.paths.iter().enumerate() {
            let tension = if self.spring[pi] {
                let d = &mut self.data[pi];
                d.compute_geometry(model, p, kin, q);
                d.compute_speed(model, p, kin, q, u);
                path_tension(&model.forces[self.paths.force[pi].idx()].kind, d.length_m, d.lengthening_speed_mps).unwrap_or(0.0)
            } else if let (Some(k), Some(af)) = (self.path_override[pi], self.options.actuator_forces) {
                self.data[pi].compute_geometry(model, p, kin, q);
                af.value_at(t, af.applied[k].1)
            } else {
                continue;
            };
            let d = &mut self.data[pi];
            d.compute_forces(model, tree, p, kin, q);
            for f in &d.unit_forces {
                if f.force.iter().all(|x| x.is_finite()) {
                    loads.add_point_force(f.node, &f.point, &(f.force * tension));
                }
            }
            for (c, v) in &d.unit_mobility_forces {
                loads.mobility[*c] += v * tension;
            }
        }
        if self.options.path_springs {
            sinew_dynamics::force::apply_state_forces(model, t, tree, kin, q, u, loads);
        }
        if let Some(af) = self.options.actuator_forces {
            for &(c, k) in &self.coord_override {
                loads.mobility[c] += af.value_at(t, af.applied[k].1);
            }
            for &(fid, k) in &self.body_override {
                if let Some(l) = BodyLoad::of(&model.forces[fid.idx()].kind, af.value_at(t, af.applied[k].1), tree, kin) {
                    l.add_to(loads);
                }
            }
        }
        if let Some(el) = self.options.external_loads {
            el.apply(t, tree, kin, loads);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_interpolation_as_storage() {
        let table = Table {
            name: "f".into(),
            header: vec![],
            in_degrees: false,
            labels: vec!["a".into()],
            time: vec![0.0, 1.0, 3.0],
            columns: vec![vec![1.0, 3.0, 7.0]],
        };
        let af = ActuatorForces { path: "f.sto".into(), time: table.time.clone(), applied: vec![], first_missing: None, columns: table.columns.clone() };
        assert_eq!(af.value_at(0.5, 0), 2.0);
        assert_eq!(af.value_at(1.0, 0), 3.0);
        assert_eq!(af.value_at(2.0, 0), 5.0);
        assert_eq!(af.value_at(4.0, 0), 9.0); // last interval extrapolated
        assert_eq!(af.value_at(-1.0, 0), -1.0); // first interval extrapolated
    }
}
