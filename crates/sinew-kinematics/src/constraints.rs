//! Velocity-level constraint Jacobians (`G u = 0`) of the model's constraints and of
//! locked or prescribed coordinates, and OpenSim's moment-arm coupling vectors
//! (Simbody `projectU` of a unit speed, primer section 2.5).

use crate::forward::KinematicsData;
use crate::tree::Tree;
use nalgebra::{DMatrix, DVector};
use sinew_model::math::spatial::Vec3;
use sinew_model::{Constraint, Model};

/// Rows of the velocity constraint Jacobian of the model's constraints (not locks), one per
/// scalar equation, for the current pose. `g` is resized to (rows x nu).
pub fn constraint_jacobian(model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], g: &mut DMatrix<f64>) {
    let mut col = vec![0.0; tree.nu];
    constraint_jacobian_with(model, tree, kin, q, g, &mut col);
}

/// [`constraint_jacobian`] with a caller's scratch column (length nu): allocation-free once
/// `g` has its size.
pub fn constraint_jacobian_with(model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], g: &mut DMatrix<f64>, col: &mut [f64]) {
    let rows: usize = model.constraints.iter().map(|c| c.equation_count()).sum();
    if g.nrows() != rows || g.ncols() != tree.nu {
        *g = DMatrix::zeros(rows, tree.nu);
    } else {
        g.fill(0.0);
    }
    let mut r = 0;
    for c in &model.constraints {
        match c {
            Constraint::Point { body1, location1_m, body2, location2_m, .. } => {
                let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                let p1 = kin.station_in_ground(n1, location1_m);
                let p2 = kin.station_in_ground(n2, location2_m);
                for axis in 0..3 {
                    let mut e = Vec3::zeros();
                    e[axis] = 1.0;
                    col.iter_mut().for_each(|x| *x = 0.0);
                    kin.add_point_force(tree, n1, &p1, &e, col);
                    kin.add_point_force(tree, n2, &p2, &(-e), col);
                    for k in 0..tree.nu {
                        g[(r + axis, k)] = col[k];
                    }
                }
                r += 3;
            }
            Constraint::Weld { body1, frame1, body2, frame2, .. } => {
                let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                let p1 = kin.station_in_ground(n1, &frame1.translation_m);
                let p2 = kin.station_in_ground(n2, &frame2.translation_m);
                for axis in 0..3 {
                    let mut e = Vec3::zeros();
                    e[axis] = 1.0;
                    col.iter_mut().for_each(|x| *x = 0.0);
                    kin.add_spatial_force(tree, n1, &e, &Vec3::zeros(), col);
                    kin.add_spatial_force(tree, n2, &(-e), &Vec3::zeros(), col);
                    for k in 0..tree.nu {
                        g[(r + axis, k)] = col[k];
                    }
                    col.iter_mut().for_each(|x| *x = 0.0);
                    kin.add_point_force(tree, n1, &p1, &e, col);
                    kin.add_point_force(tree, n2, &p2, &(-e), col);
                    for k in 0..tree.nu {
                        g[(r + 3 + axis, k)] = col[k];
                    }
                }
                r += 6;
            }
            Constraint::PointOnLine { line_body, direction, follower_body, point_on_follower_m, .. } => {
                let (nl, nf) = (tree.node_of(*line_body), tree.node_of(*follower_body));
                let (p, normals) = point_on_line_geometry(kin, nl, direction, nf, point_on_follower_m);
                for (i, n) in normals.iter().enumerate() {
                    col.iter_mut().for_each(|x| *x = 0.0);
                    kin.add_point_force(tree, nf, &p, n, col);
                    kin.add_point_force(tree, nl, &p, &(-n), col);
                    for k in 0..tree.nu {
                        g[(r + i, k)] = col[k];
                    }
                }
                r += 2;
            }
            Constraint::CoordinateCoupler { independent, dependent, function, scale, .. } => {
                let mut x = [0.0; 6];
                let mut grad = [0.0; 6];
                let n = independent.len().min(6);
                for (i, c) in independent.iter().enumerate().take(6) {
                    x[i] = q[c.idx()];
                }
                function.eval_multi(&x[..n], &mut grad[..n]);
                for (i, c) in independent.iter().enumerate().take(6) {
                    g[(r, c.idx())] += scale * grad[i];
                }
                g[(r, dependent.idx())] -= 1.0;
                r += 1;
            }
        }
    }
}

/// Position errors of the model's constraints (not locks), one per row of
/// [`constraint_jacobian`] and with the same sign (so `G du = -err` moves towards zero error):
/// point and weld offsets `p1 - p2` (m, ground), weld orientation `vee(R1 R2^T)` (rad),
/// point-on-line `(p - p_line) . n_i` (m), coupler `scale f(q_ind) - q_dep`. `out` has one
/// entry per row.
pub fn constraint_position_errors(model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], out: &mut [f64]) {
    let mut r = 0;
    for c in &model.constraints {
        match c {
            Constraint::Point { body1, location1_m, body2, location2_m, .. } => {
                let d = kin.station_in_ground(tree.node_of(*body1), location1_m) - kin.station_in_ground(tree.node_of(*body2), location2_m);
                out[r..r + 3].copy_from_slice(d.as_slice());
                r += 3;
            }
            Constraint::Weld { body1, frame1, body2, frame2, .. } => {
                let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                let r1 = kin.node_pose[n1.idx()].rotation * frame1.rotation;
                let r2 = kin.node_pose[n2.idx()].rotation * frame2.rotation;
                let m = r1 * r2.transpose();
                out[r] = 0.5 * (m[(2, 1)] - m[(1, 2)]);
                out[r + 1] = 0.5 * (m[(0, 2)] - m[(2, 0)]);
                out[r + 2] = 0.5 * (m[(1, 0)] - m[(0, 1)]);
                let d = kin.station_in_ground(n1, &frame1.translation_m) - kin.station_in_ground(n2, &frame2.translation_m);
                out[r + 3..r + 6].copy_from_slice(d.as_slice());
                r += 6;
            }
            Constraint::PointOnLine { line_body, direction, point_on_line_m, follower_body, point_on_follower_m, .. } => {
                let (nl, nf) = (tree.node_of(*line_body), tree.node_of(*follower_body));
                let (p, normals) = point_on_line_geometry(kin, nl, direction, nf, point_on_follower_m);
                let p_line = kin.station_in_ground(nl, point_on_line_m);
                for (i, n) in normals.iter().enumerate() {
                    out[r + i] = (p - p_line).dot(n);
                }
                r += 2;
            }
            Constraint::CoordinateCoupler { independent, dependent, function, scale, .. } => {
                let mut x = [0.0; 6];
                let mut grad = [0.0; 6];
                let n = independent.len().min(6);
                for (i, c) in independent.iter().enumerate().take(6) {
                    x[i] = q[c.idx()];
                }
                let v = function.eval_multi(&x[..n], &mut grad[..n]);
                out[r] = scale * v - q[dependent.idx()];
                r += 1;
            }
        }
    }
}

/// Geometry of a `PointOnLine` constraint at the current pose: the follower station in ground
/// and two unit normals of the line in ground (fixed in the line body). The constraint rows are
/// `(v_follower(p) - v_line_body(p)) . n_i = 0`.
pub fn point_on_line_geometry(
    kin: &KinematicsData,
    line_node: crate::NodeId,
    direction: &Vec3,
    follower_node: crate::NodeId,
    point_on_follower: &Vec3,
) -> (Vec3, [Vec3; 2]) {
    let p = kin.station_in_ground(follower_node, point_on_follower);
    let d = kin.node_pose[line_node.idx()].rotation * direction;
    // Any orthonormal pair normal to d gives the same constraint.
    let seed = if d.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    let n0 = d.cross(&seed).normalize();
    let n1 = d.cross(&n0);
    (p, [n0, n1])
}

/// OpenSim's coupling vectors for moment arms: for each coordinate `c` in `coords`, the
/// least-squares projection of the unit speed `e_c` onto the velocity constraints (model
/// constraints plus locked/prescribed coordinates other than `c`), divided by its
/// component `c`. Without constraints this is `e_c`.
pub struct CouplingSolver {
    g: DMatrix<f64>,
    /// Projector onto the velocity-constraint null space for the current pose (with every lock).
    projector: DMatrix<f64>,
}

impl Default for CouplingSolver {
    fn default() -> Self {
        Self::new()
    }
}

impl CouplingSolver {
    /// New solver.
    pub fn new() -> Self {
        CouplingSolver { g: DMatrix::zeros(0, 0), projector: DMatrix::zeros(0, 0) }
    }

    /// Coupling vectors of several coordinates at one pose (`out[i]` for `coords[i]`): the
    /// projector is built once per pose and shared by every unlocked coordinate.
    pub fn coupling_many(&mut self, model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], coords: &[usize], out: &mut [Vec<f64>]) {
        let nu = tree.nu;
        if model.constraints.is_empty() {
            for (o, &c) in out.iter_mut().zip(coords) {
                o.iter_mut().for_each(|x| *x = 0.0);
                o[c] = 1.0;
            }
            return;
        }
        let is_locked = |i: usize| model.coordinates[i].locked || model.coordinates[i].prescribed_function.is_some();
        if coords.iter().any(|&c| !is_locked(c)) {
            constraint_jacobian(model, tree, kin, q, &mut self.g);
            let locks: Vec<usize> = (0..nu).filter(|&i| is_locked(i)).collect();
            let m = self.g.nrows() + locks.len();
            let mut g = DMatrix::zeros(m, nu);
            g.view_mut((0, 0), (self.g.nrows(), nu)).copy_from(&self.g);
            for (k, l) in locks.iter().enumerate() {
                g[(self.g.nrows() + k, *l)] = 1.0;
            }
            let ggt = &g * g.transpose();
            let svd = ggt.svd(true, true);
            let pinv = svd.pseudo_inverse(1e-12).unwrap_or_else(|_| DMatrix::zeros(m, m));
            self.projector = DMatrix::identity(nu, nu) - g.transpose() * pinv * &g;
        }
        for (o, &c) in out.iter_mut().zip(coords) {
            if is_locked(c) {
                self.coupling(model, tree, kin, q, c, o);
                continue;
            }
            let uc = self.projector[(c, c)];
            for k in 0..nu {
                o[k] = if uc.abs() > 1e-300 { self.projector[(k, c)] / uc } else { 0.0 };
            }
        }
    }

    /// Coupling vector of coordinate `c` (length nu) into `out`.
    pub fn coupling(&mut self, model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], c: usize, out: &mut [f64]) {
        let locks: Vec<usize> =
            model.coordinates.iter().enumerate().filter(|(i, co)| *i != c && (co.locked || co.prescribed_function.is_some())).map(|(i, _)| i).collect();
        self.coupling_with_locks(model, tree, kin, q, c, &locks, out);
    }

    /// Coupling vector of coordinate `c` with the model constraints plus the speeds `locks` held
    /// at zero (the caller's lock set; `c` itself must not be in it). Returns `false` (and a zero
    /// vector) when they leave `c` no motion (projected `u_c` below 1e-10: OpenSim's 0/0).
    #[allow(clippy::too_many_arguments)]
    pub fn coupling_with_locks(&mut self, model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], c: usize, locks: &[usize], out: &mut [f64]) -> bool {
        out.iter_mut().for_each(|x| *x = 0.0);
        out[c] = 1.0;
        // Locks of other coordinates alone leave the unit speed of `c` as it is.
        if model.constraints.is_empty() {
            return true;
        }
        constraint_jacobian(model, tree, kin, q, &mut self.g);
        let nu = tree.nu;
        let m = self.g.nrows() + locks.len();
        let mut g = DMatrix::zeros(m, nu);
        g.view_mut((0, 0), (self.g.nrows(), nu)).copy_from(&self.g);
        for (k, l) in locks.iter().enumerate() {
            g[(self.g.nrows() + k, *l)] = 1.0;
        }
        let u0 = DVector::from_element(nu, 0.0).map(|_| 0.0);
        let mut u0 = u0;
        u0[c] = 1.0;
        let ggt = &g * g.transpose();
        let rhs = &g * &u0;
        let lambda = ggt.svd(true, true).solve(&rhs, 1e-12).unwrap_or_else(|_| DVector::zeros(m));
        let u = u0 - g.transpose() * lambda;
        // The unit speed projected: a u_c below OpenSim's projection tolerance is no motion.
        let moves = u[c].abs() > 1e-10;
        for k in 0..nu {
            out[k] = if moves { u[k] / u[c] } else { 0.0 };
        }
        moves
    }
}
