//! Constrained forward dynamics: accelerations and constraint multipliers for given
//! applied forces, with the model's constraints and locked coordinates enforced.
//!
//! `M u-dot + C(q, u) = tau + G^T lambda`, `G u-dot = rhs`, where `G` stacks the
//! velocity Jacobians of the model constraints and one row per locked coordinate. The
//! locked and prescribed rows are eliminated (their accelerations are known) and the model
//! constraints solved with multipliers on the free block of `M`; the lock multipliers are then
//! the generalized forces their rows need. Same solution as Simbody's multiplier solve, and
//! numerically robust when `M` mixes a heavy trunk with light shoulder-girdle bones.

use crate::inverse::{inverse_dynamics, mass_matrix, node_accelerations, AppliedLoads, DynamicsData};
use crate::spatial::Motion;
use nalgebra::{DMatrix, DVector};
use sinew_kinematics::constraints::{constraint_jacobian_with, point_on_line_geometry};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::pivoted::PivotedCholesky;
use sinew_model::{Constraint, Model};

/// Per-frame constrained system: mass matrix factor, constraint Jacobian and the operators
/// that map generalized forces to accelerations.
#[derive(Clone, Debug)]
pub struct ConstrainedSystem {
    /// Constraint Jacobian rows (model constraints, then locked coordinates).
    pub g: DMatrix<f64>,
    /// Right-hand side of `G u-dot = rhs` (minus the velocity-product terms).
    pub rhs: DVector<f64>,
    /// Bias `C(q, u)` (Coriolis, centrifugal and gravity forces, with sign as in `M u-dot + C = tau`).
    pub bias: DVector<f64>,
    /// `P = M^-1 - M^-1 G^T (G M^-1 G^T)^+ G M^-1`: maps generalized force to constrained acceleration.
    pub projected_inverse: DMatrix<f64>,
    /// `(G M^-1 G^T)^+ G M^-1`: maps generalized force to minus the multipliers' response.
    pub multiplier_map: DMatrix<f64>,
    /// Acceleration part from `rhs` alone: `M^-1 G^T (G M^-1 G^T)^+ rhs`.
    pub rhs_acceleration: DVector<f64>,
    /// Multipliers from `rhs` alone: `(G M^-1 G^T)^+ rhs`.
    pub rhs_multipliers: DVector<f64>,
    gj: DMatrix<f64>,
    scratch_u: Vec<f64>,
    scratch_tau: Vec<f64>,
    acc: Vec<Motion>,
    /// Solve buffers, sized once (free / known coordinates, `M_FF` and its inverse, ...).
    ws: Workspace,
}

/// Buffers of [`ConstrainedSystem::update`]'s solve, sized once in `new`.
#[derive(Clone, Debug)]
struct Workspace {
    free: Vec<usize>,
    fixed: Vec<usize>,
    col: Vec<f64>,
    udot_known: Vec<f64>,
    m_ff: DMatrix<f64>,
    minv_ff: DMatrix<f64>,
    unit: Vec<f64>,
    g_f: DMatrix<f64>,
    /// `M_FF^-1 G_F^T` (nf x nc).
    y: DMatrix<f64>,
    s: DMatrix<f64>,
    s_inv: DMatrix<f64>,
    piv: PivotedCholesky,
    map_c: DMatrix<f64>,
    p_ff: DMatrix<f64>,
    h: Vec<f64>,
    r_c: Vec<f64>,
    t_c: Vec<f64>,
    a0_f: Vec<f64>,
    mult_c: Vec<f64>,
}

impl ConstrainedSystem {
    /// Buffers for a model.
    pub fn new(model: &Model, tree: &Tree) -> Self {
        let nu = tree.nu;
        let m = model.constraints.iter().map(|c| c.equation_count()).sum::<usize>()
            + model.coordinates.iter().filter(|c| c.locked || c.prescribed_function.is_some()).count();
        ConstrainedSystem {
            g: DMatrix::zeros(m, nu),
            rhs: DVector::zeros(m),
            bias: DVector::zeros(nu),
            projected_inverse: DMatrix::zeros(nu, nu),
            multiplier_map: DMatrix::zeros(m, nu),
            rhs_acceleration: DVector::zeros(nu),
            rhs_multipliers: DVector::zeros(m),
            gj: DMatrix::zeros(model.constraints.iter().map(|c| c.equation_count()).sum::<usize>(), nu),
            scratch_u: vec![0.0; nu],
            scratch_tau: vec![0.0; nu],
            acc: vec![Motion::zero(); tree.node_count()],
            ws: {
                let known = |c: &sinew_model::Coordinate| c.locked || c.prescribed_function.is_some();
                let free: Vec<usize> = (0..nu).filter(|&i| !model.coordinates.get(i).is_some_and(known)).collect();
                let fixed: Vec<usize> = (0..nu).filter(|&i| model.coordinates.get(i).is_some_and(known)).collect();
                let nc: usize = model.constraints.iter().map(|c| c.equation_count()).sum();
                let nf = free.len();
                Workspace {
                    free,
                    fixed,
                    col: vec![0.0; nu],
                    udot_known: vec![0.0; nu],
                    m_ff: DMatrix::zeros(nf, nf),
                    minv_ff: DMatrix::zeros(nf, nf),
                    unit: vec![0.0; nf],
                    g_f: DMatrix::zeros(nc, nf),
                    y: DMatrix::zeros(nf, nc),
                    s: DMatrix::zeros(nc, nc),
                    s_inv: DMatrix::zeros(nc, nc),
                    piv: PivotedCholesky::new(nc),
                    map_c: DMatrix::zeros(nc, nf),
                    p_ff: DMatrix::zeros(nf, nf),
                    h: vec![0.0; nf],
                    r_c: vec![0.0; nc],
                    t_c: vec![0.0; nc],
                    a0_f: vec![0.0; nf],
                    mult_c: vec![0.0; nc],
                }
            },
        }
    }

    /// Number of constraint rows.
    pub fn rows(&self) -> usize {
        self.g.nrows()
    }

    /// Builds the system at (q, u) and time `t` (for prescribed coordinates).
    /// Returns false if the mass matrix is singular.
    pub fn update(&mut self, model: &Model, tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], t: f64, dyn_data: &mut DynamicsData) -> bool {
        let nu = tree.nu;
        mass_matrix(tree, kin, q, dyn_data);
        // Bias forces C(q, u) including gravity.
        self.scratch_u.iter_mut().for_each(|x| *x = 0.0);
        inverse_dynamics(tree, kin, q, u, &self.scratch_u, true, None, dyn_data, &mut self.scratch_tau);
        for i in 0..nu {
            self.bias[i] = self.scratch_tau[i];
        }
        // Constraint rows and right-hand sides.
        constraint_jacobian_with(model, tree, kin, q, &mut self.gj, &mut self.ws.col);
        let nc = self.gj.nrows();
        self.g.fill(0.0);
        self.g.view_mut((0, 0), (nc, nu)).copy_from(&self.gj);
        // Velocity-product terms of the model constraints: node accelerations with u-dot = 0.
        node_accelerations(tree, kin, q, u, &self.scratch_u, &mut self.acc);
        let mut r = 0;
        for c in &model.constraints {
            match c {
                Constraint::Point { body1, location1_m, body2, location2_m, .. } => {
                    let a1 = point_bias(tree, kin, &self.acc, tree.node_of(*body1), location1_m);
                    let a2 = point_bias(tree, kin, &self.acc, tree.node_of(*body2), location2_m);
                    for k in 0..3 {
                        self.rhs[r + k] = -(a1[k] - a2[k]);
                    }
                    r += 3;
                }
                Constraint::Weld { body1, frame1, body2, frame2, .. } => {
                    let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                    // Angular: alpha1 - alpha2 = 0 ; the bias of relative angular acceleration.
                    let w1 = self.acc[n1.idx()].w;
                    let w2 = self.acc[n2.idx()].w;
                    let a1 = point_bias(tree, kin, &self.acc, n1, &frame1.translation_m);
                    let a2 = point_bias(tree, kin, &self.acc, n2, &frame2.translation_m);
                    for k in 0..3 {
                        self.rhs[r + k] = -(w1[k] - w2[k]);
                        self.rhs[r + 3 + k] = -(a1[k] - a2[k]);
                    }
                    r += 6;
                }
                Constraint::PointOnLine { line_body, direction, follower_body, point_on_follower_m, .. } => {
                    let (nl, nf) = (tree.node_of(*line_body), tree.node_of(*follower_body));
                    let (p, normals) = point_on_line_geometry(kin, nl, direction, nf, point_on_follower_m);
                    // d/dt[(v_F(p) - v_L(p)) . n] at u-dot = 0: (a_F - a_L) . n + 2 dv . (w_L x n),
                    // the line body's material point at p accelerating as a station of it.
                    let a_f = point_bias(tree, kin, &self.acc, nf, point_on_follower_m);
                    let a_l = point_bias(tree, kin, &self.acc, nl, &kin.node_pose[nl.idx()].apply_inverse(&p));
                    let w_l = kin.node_omega[nl.idx()];
                    let dv = kin.point_velocity(nf, &p) - kin.point_velocity(nl, &p);
                    for (i, n) in normals.iter().enumerate() {
                        self.rhs[r + i] = -((a_f - a_l).dot(n) + 2.0 * dv.dot(&w_l.cross(n)));
                    }
                    r += 2;
                }
                Constraint::CoordinateCoupler { independent, function, scale, .. } => {
                    let mut v = 0.0;
                    if independent.len() == 1 {
                        let i = independent[0].idx();
                        v = scale * function.eval(q[i]).d2 * u[i] * u[i];
                    }
                    self.rhs[r] = -v;
                    r += 1;
                }
            }
        }
        for (i, c) in model.coordinates.iter().enumerate() {
            if c.locked || c.prescribed_function.is_some() {
                self.g[(r, i)] = 1.0;
                self.rhs[r] = match (&c.prescribed_function, c.locked) {
                    (Some(f), false) => f.eval(t).d2,
                    _ => 0.0,
                };
                r += 1;
            }
        }
        self.solve_operators(model, dyn_data)
    }

    /// Builds `P`, the multiplier map and the `rhs` parts. Locked and prescribed coordinates are
    /// eliminated (their accelerations are known), and the model constraints are solved with
    /// multipliers on the remaining block `M_FF`: forming `G M^-1 G^T` with lock rows over the
    /// whole `M^-1` lost up to 1e-3 relative on the thoracoscapular model (a 25 kg thorax beside
    /// a clavicle and scapula of ~1e-4 kg m^2), and let locked coordinates drift.
    ///
    /// Allocation-free: `S = G_F M_FF^-1 G_F^T` is solved by a pivoted Cholesky factor
    /// ([`PivotedCholesky`]; redundant rows get zero multipliers, the accelerations are the
    /// same as with a pseudo-inverse), every block lives in buffers sized at `new`.
    fn solve_operators(&mut self, _model: &Model, dyn_data: &DynamicsData) -> bool {
        let nc = self.gj.nrows();
        let w = &mut self.ws;
        let (nf, nk) = (w.free.len(), w.fixed.len());
        // Known accelerations of the locked / prescribed coordinates (rows nc.. of rhs).
        w.udot_known.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..nk {
            w.udot_known[w.fixed[k]] = self.rhs[nc + k];
        }
        let mass = &dyn_data.mass;
        for j in 0..nf {
            for i in 0..nf {
                w.m_ff[(i, j)] = mass[(w.free[i], w.free[j])];
            }
        }
        // M_FF^-1 column by column (the factor stays in m_ff's lower triangle).
        for j in 0..nf {
            w.unit.iter_mut().for_each(|v| *v = 0.0);
            w.unit[j] = 1.0;
            if j == 0 {
                if !sinew_model::math::cholesky::cholesky_solve_in_place(&mut w.m_ff, &mut w.unit) {
                    return false;
                }
            } else {
                sinew_model::math::cholesky::cholesky_solve_factored(&w.m_ff, &mut w.unit);
            }
            for i in 0..nf {
                w.minv_ff[(i, j)] = w.unit[i];
            }
        }
        // h = -M_FL u-dot_L: the force the known accelerations need on the free block.
        for i in 0..nf {
            let mut v = 0.0;
            for &l in &w.fixed {
                v += mass[(w.free[i], l)] * w.udot_known[l];
            }
            w.h[i] = -v;
        }
        for r in 0..nc {
            for j in 0..nf {
                w.g_f[(r, j)] = self.gj[(r, w.free[j])];
            }
            let mut v = self.rhs[r];
            for &l in &w.fixed {
                v -= self.gj[(r, l)] * w.udot_known[l];
            }
            w.r_c[r] = v;
        }
        // Y = M_FF^-1 G_F^T, S = G_F Y.
        for c in 0..nc {
            for i in 0..nf {
                let mut v = 0.0;
                for k in 0..nf {
                    v += w.minv_ff[(i, k)] * w.g_f[(c, k)];
                }
                w.y[(i, c)] = v;
            }
        }
        for b in 0..nc {
            for a in 0..nc {
                let mut v = 0.0;
                for k in 0..nf {
                    v += w.g_f[(a, k)] * w.y[(k, b)];
                }
                w.s[(a, b)] = v;
            }
        }
        for b in 0..nc {
            for a in 0..b {
                let v = 0.5 * (w.s[(a, b)] + w.s[(b, a)]);
                w.s[(a, b)] = v;
                w.s[(b, a)] = v;
            }
        }
        // S^g (a generalized inverse) column by column.
        if nc > 0 {
            w.piv.factor(&w.s, 1e-12);
            for j in 0..nc {
                w.t_c.iter_mut().for_each(|v| *v = 0.0);
                w.t_c[j] = 1.0;
                w.piv.solve(&mut w.t_c);
                for i in 0..nc {
                    w.s_inv[(i, j)] = w.t_c[i];
                }
            }
        }
        // map_c = S^g Y^T (nc x nf), P_FF = M_FF^-1 - Y map_c.
        for j in 0..nf {
            for r in 0..nc {
                let mut v = 0.0;
                for k in 0..nc {
                    v += w.s_inv[(r, k)] * w.y[(j, k)];
                }
                w.map_c[(r, j)] = v;
            }
        }
        for j in 0..nf {
            for i in 0..nf {
                let mut v = w.minv_ff[(i, j)];
                for k in 0..nc {
                    v -= w.y[(i, k)] * w.map_c[(k, j)];
                }
                w.p_ff[(i, j)] = v;
            }
        }
        // t = S^g r_c; a0_F = P_FF h + Y t; mult_c = S^g (r_c - Y^T h).
        for r in 0..nc {
            let mut v = 0.0;
            for k in 0..nc {
                v += w.s_inv[(r, k)] * w.r_c[k];
            }
            w.t_c[r] = v;
        }
        for i in 0..nf {
            let mut v = 0.0;
            for k in 0..nf {
                v += w.p_ff[(i, k)] * w.h[k];
            }
            for k in 0..nc {
                v += w.y[(i, k)] * w.t_c[k];
            }
            w.a0_f[i] = v;
        }
        for r in 0..nc {
            let mut v = 0.0;
            for k in 0..nc {
                let mut yh = 0.0;
                for i in 0..nf {
                    yh += w.y[(i, k)] * w.h[i];
                }
                v += w.s_inv[(r, k)] * (w.r_c[k] - yh);
            }
            w.mult_c[r] = v;
        }
        self.projected_inverse.fill(0.0);
        self.multiplier_map.fill(0.0);
        for i in 0..w.udot_known.len() {
            self.rhs_acceleration[i] = w.udot_known[i];
        }
        for (i, &fi) in w.free.iter().enumerate() {
            self.rhs_acceleration[fi] = w.a0_f[i];
            for (j, &fj) in w.free.iter().enumerate() {
                self.projected_inverse[(fi, fj)] = w.p_ff[(i, j)];
            }
        }
        for r in 0..nc {
            self.rhs_multipliers[r] = w.mult_c[r];
            for (j, &fj) in w.free.iter().enumerate() {
                self.multiplier_map[(r, fj)] = w.map_c[(r, j)];
            }
        }
        // Lock multipliers: the generalized force row l of M u-dot + C - tau - G_c^T lambda_c.
        for (k, &l) in w.fixed.iter().enumerate() {
            let row = nc + k;
            let mut c0 = w.fixed.iter().map(|&j| mass[(l, j)] * w.udot_known[j]).sum::<f64>();
            for (i, &fi) in w.free.iter().enumerate() {
                c0 += mass[(l, fi)] * w.a0_f[i];
            }
            for r in 0..nc {
                c0 -= self.gj[(r, l)] * w.mult_c[r];
            }
            self.rhs_multipliers[row] = c0;
            for j in 0..nf {
                let mut coef = 0.0;
                for (i, &fi) in w.free.iter().enumerate() {
                    coef += mass[(l, fi)] * w.p_ff[(i, j)];
                }
                for r in 0..nc {
                    coef += self.gj[(r, l)] * w.map_c[(r, j)];
                }
                self.multiplier_map[(row, w.free[j])] = -coef;
            }
            self.multiplier_map[(row, l)] = 1.0;
        }
        true
    }

    /// Constrained accelerations for applied generalized forces `tau` (not including the bias):
    /// `u-dot = P (tau - C) + M^-1 G^T S^+ rhs`.
    pub fn accelerations(&self, tau: &[f64], udot: &mut [f64]) {
        let nu = udot.len();
        for i in 0..nu {
            let mut s = self.rhs_acceleration[i];
            for j in 0..nu {
                s += self.projected_inverse[(i, j)] * (tau[j] - self.bias[j]);
            }
            udot[i] = s;
        }
    }

    /// Multipliers for applied generalized forces `tau`: `lambda = S^+ (rhs - G M^-1 (tau - C))`,
    /// so that the constraint generalized force is `G^T lambda`.
    pub fn multipliers(&self, tau: &[f64], lambda: &mut [f64]) {
        let nu = tau.len();
        for r in 0..lambda.len() {
            let mut s = self.rhs_multipliers[r];
            for j in 0..nu {
                s -= self.multiplier_map[(r, j)] * (tau[j] - self.bias[j]);
            }
            lambda[r] = s;
        }
    }

    /// Adds the body wrenches of the model-constraint multipliers `lambda` to `loads`
    /// (locked-coordinate multipliers act on their mobility and are added there).
    pub fn add_constraint_loads(&self, model: &Model, tree: &Tree, kin: &KinematicsData, lambda: &[f64], loads: &mut AppliedLoads) {
        let mut r = 0;
        for c in &model.constraints {
            match c {
                Constraint::Point { body1, location1_m, body2, location2_m, .. } => {
                    let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                    let f = sinew_model::math::spatial::Vec3::new(lambda[r], lambda[r + 1], lambda[r + 2]);
                    loads.add_point_force(n1, &kin.station_in_ground(n1, location1_m), &f);
                    loads.add_point_force(n2, &kin.station_in_ground(n2, location2_m), &(-f));
                    r += 3;
                }
                Constraint::Weld { body1, frame1, body2, frame2, .. } => {
                    let (n1, n2) = (tree.node_of(*body1), tree.node_of(*body2));
                    let m = sinew_model::math::spatial::Vec3::new(lambda[r], lambda[r + 1], lambda[r + 2]);
                    let f = sinew_model::math::spatial::Vec3::new(lambda[r + 3], lambda[r + 4], lambda[r + 5]);
                    let w1 = &mut loads.node_wrench[n1.idx()];
                    w1.m += m;
                    let w2 = &mut loads.node_wrench[n2.idx()];
                    w2.m -= m;
                    loads.add_point_force(n1, &kin.station_in_ground(n1, &frame1.translation_m), &f);
                    loads.add_point_force(n2, &kin.station_in_ground(n2, &frame2.translation_m), &(-f));
                    r += 6;
                }
                Constraint::PointOnLine { line_body, direction, follower_body, point_on_follower_m, .. } => {
                    let (nl, nf) = (tree.node_of(*line_body), tree.node_of(*follower_body));
                    let (p, normals) = point_on_line_geometry(kin, nl, direction, nf, point_on_follower_m);
                    let f = normals[0] * lambda[r] + normals[1] * lambda[r + 1];
                    loads.add_point_force(nf, &p, &f);
                    loads.add_point_force(nl, &p, &(-f));
                    r += 2;
                }
                Constraint::CoordinateCoupler { independent, dependent, .. } => {
                    // G row = [scale f', -1]: generalized forces on the coordinates.
                    let row = r;
                    for c in independent {
                        loads.mobility[c.idx()] += self.g[(row, c.idx())] * lambda[row];
                    }
                    loads.mobility[dependent.idx()] += self.g[(row, dependent.idx())] * lambda[row];
                    r += 1;
                }
            }
        }
        for (i, c) in model.coordinates.iter().enumerate() {
            if c.locked || c.prescribed_function.is_some() {
                loads.mobility[i] += lambda[r];
                r += 1;
            }
        }
    }
}

/// Classical acceleration of the station `p_in_node` of `node` given spatial accelerations `acc`.
fn point_bias(
    _tree: &Tree,
    kin: &KinematicsData,
    acc: &[Motion],
    node: sinew_kinematics::NodeId,
    p_in_node: &sinew_model::math::spatial::Vec3,
) -> sinew_model::math::spatial::Vec3 {
    let p = kin.station_in_ground(node, p_in_node);
    let a = &acc[node.idx()];
    let w = kin.node_omega[node.idx()];
    let v0 = kin.node_v0[node.idx()];
    a.v + a.w.cross(&p) + w.cross(&(v0 + w.cross(&p)))
}
