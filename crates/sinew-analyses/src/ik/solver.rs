//! The IK problem and its box-constrained Levenberg-Marquardt (Gauss-Newton) solver.
//!
//! Bounds (clamped coordinates): coordinates at a bound whose gradient points outward are held;
//! the damped Newton step on the others is taken when it stays in the box. When it would leave
//! the box, the step is computed as L-BFGS-B (Simbody's Assembler optimizer for bounded
//! coordinates) computes its own, with the damped model instead of a limited-memory one: the
//! generalized Cauchy point on the projected gradient path, then the model minimized over the
//! coordinates not at a bound there. Clipping the Newton step instead can pin a coordinate on a
//! bound its gradient pulls it away from (a coupled step pushing it out): from the default pose,
//! Rajagopal's static trial then ended with the left elbow straight at its bound and the arm
//! rotated the other way, objective 5.09e-4 against the 3.249e-4 reached now.

use super::{Goal, GoalGroup, IkError};
use nalgebra::{DMatrix, DVector};
use sinew_kinematics::mobilizer::MobilizerKind;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::cholesky::cholesky_solve_in_place;
use sinew_model::{Constraint, Model};

/// Solver settings.
#[derive(Clone, Copy, Debug)]
pub struct IkOptions {
    /// OpenSim's `accuracy`: the solve stops when no free coordinate changes by more than
    /// `accuracy * 1e-1` (rad or m) in a step, or when the projected gradient of the goal vanishes.
    pub accuracy: f64,
    /// Iteration cap per solve (a frame that hits it is reported unconverged, not an error).
    pub max_iterations: usize,
    /// OpenSim's `constraint_weight`: `Infinity` enforces the model constraints exactly (coupler
    /// dependents eliminated); a finite weight `w` adds Simbody's penalty goal
    /// `w |qerr|^2 / 2` instead, with `qerr = scale f(q_indep) - q_dep` per coupler and the
    /// dependents solved for as free coordinates (weights far above ~1e6 make that problem
    /// ill-conditioned; use `Infinity` to enforce).
    pub constraint_weight: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions { accuracy: 1e-5, max_iterations: 200, constraint_weight: f64::INFINITY }
    }
}

/// Outcome of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkReport {
    /// Iterations taken.
    pub iterations: usize,
    /// True if the stopping test was met before `max_iterations`.
    pub converged: bool,
    /// Simbody's total goal `F(q)` at the solution (see the module doc).
    pub cost: f64,
}

#[derive(Clone, Debug)]
struct Coupler {
    independent: Vec<usize>,
    dependent: usize,
    function: sinew_model::math::function::Function,
    scale: f64,
}

/// An IK problem for one model and one list of goals, with every buffer sized once.
pub struct IkProblem<'m> {
    model: &'m Model,
    tree: &'m Tree,
    goals: Vec<Goal>,
    options: IkOptions,
    /// Free coordinate of each z entry.
    free: Vec<usize>,
    bounds: Vec<[f64; 2]>,
    /// Couplers in evaluation order (independents before dependents), eliminated.
    couplers: Vec<Coupler>,
    /// Couplers penalised (finite constraint weight), with their residual rows from `soft_row0`.
    soft: Vec<Coupler>,
    soft_row0: usize,
    /// Mobilities moving each goal's node (empty for coordinate goals).
    chains: Vec<Vec<usize>>,
    /// First residual row of each goal.
    row0: Vec<usize>,
    /// Residual row blocks (first row, row count, z columns the rows can depend on): one per
    /// goal, then one per penalised coupler. `H = J^T J` and `g = J^T r` are summed over them.
    blocks: Vec<(usize, usize, Vec<usize>)>,
    kin: KinematicsData,
    r: DVector<f64>,
    j_full: DMatrix<f64>,
    /// dq/dz (nq x nz).
    dq_dz: DMatrix<f64>,
    j: DMatrix<f64>,
    h: DMatrix<f64>,
    g: DVector<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    idx: Vec<usize>,
    /// Box step buffers: the damped model matrix, the Cauchy step, the path direction, B times
    /// a vector, the path's breakpoints, the coordinates at a bound, the subspace coordinates.
    bmat: DMatrix<f64>,
    dc: DVector<f64>,
    pdir: DVector<f64>,
    bp: DVector<f64>,
    breaks: Vec<(f64, usize)>,
    at_bound: Vec<bool>,
    idx_sub: Vec<usize>,
    /// Secant estimate of the second-order term `sum r_i grad^2 r_i` (NL2SOL's structured
    /// update), kept across frames: with marker residuals of centimetres Gauss-Newton alone
    /// converges only linearly (step ratio near 0.5 on Hamner running).
    sec: DMatrix<f64>,
    j_prev: DMatrix<f64>,
    g_prev: DVector<f64>,
    s_step: DVector<f64>,
    y_vec: DVector<f64>,
    y_sharp: DVector<f64>,
    tmp: DVector<f64>,
    z: Vec<f64>,
    z_trial: Vec<f64>,
    q_trial: Vec<f64>,
    grad_tmp: Vec<f64>,
    x_tmp: Vec<f64>,
}

impl<'m> IkProblem<'m> {
    /// Builds the problem: classifies coordinates (free, held, coupler-dependent), checks joints,
    /// constraints and goals against the model, and sizes all buffers.
    pub fn new(model: &'m Model, tree: &'m Tree, goals: Vec<Goal>, options: IkOptions) -> Result<Self, IkError> {
        let nq = tree.nu;
        for m in &tree.mobilizers {
            if matches!(m.kind, MobilizerKind::Ball | MobilizerKind::Free | MobilizerKind::Ellipsoid { .. }) && m.dof > 0 {
                let c = &model.coordinates[m.first_mobility];
                let j = &model.joints[c.joint.idx()];
                return Err(IkError::UnsupportedJoint { joint: j.name.clone(), kind: j.type_name.clone() });
            }
        }
        let mut raw = Vec::new();
        for c in &model.constraints {
            match c {
                Constraint::CoordinateCoupler { independent, dependent, function, scale, .. } => {
                    raw.push(Coupler {
                        independent: independent.iter().map(|c| c.idx()).collect(),
                        dependent: dependent.idx(),
                        function: function.clone(),
                        scale: *scale,
                    });
                }
                Constraint::Point { name, .. } => return Err(IkError::UnsupportedConstraint { name: name.clone(), kind: "PointConstraint" }),
                Constraint::Weld { name, .. } => return Err(IkError::UnsupportedConstraint { name: name.clone(), kind: "WeldConstraint" }),
                Constraint::PointOnLine { name, .. } => return Err(IkError::UnsupportedConstraint { name: name.clone(), kind: "PointOnLineConstraint" }),
            }
        }
        let soft = if options.constraint_weight.is_finite() { std::mem::take(&mut raw) } else { Vec::new() };
        let mut is_dep = vec![false; nq];
        for c in &raw {
            if is_dep[c.dependent] {
                return Err(IkError::DoublyDependent { coordinate: model.coordinates[c.dependent].name.clone() });
            }
            is_dep[c.dependent] = true;
        }
        // Order couplers so that each one's independents are resolved first.
        let mut resolved: Vec<bool> = (0..nq).map(|k| !is_dep[k]).collect();
        let mut couplers = Vec::with_capacity(raw.len());
        let mut pending: Vec<Coupler> = raw;
        while !pending.is_empty() {
            let before = pending.len();
            let mut rest = Vec::new();
            for c in pending {
                if c.independent.iter().all(|&i| resolved[i]) {
                    resolved[c.dependent] = true;
                    couplers.push(c);
                } else {
                    rest.push(c);
                }
            }
            if rest.len() == before {
                return Err(IkError::CouplerCycle { coordinate: model.coordinates[rest[0].dependent].name.clone() });
            }
            pending = rest;
        }
        let mut free = Vec::new();
        let mut bounds = Vec::new();
        for (k, c) in model.coordinates.iter().enumerate() {
            if is_dep[k] || c.locked || c.prescribed_function.is_some() {
                continue;
            }
            free.push(k);
            bounds.push(if c.clamped { [c.range[0].min(c.range[1]), c.range[0].max(c.range[1])] } else { [f64::NEG_INFINITY, f64::INFINITY] });
        }
        let mut chains = Vec::with_capacity(goals.len());
        let mut row0 = Vec::with_capacity(goals.len());
        let mut nrows = 0;
        for (index, goal) in goals.iter().enumerate() {
            let bad = |reason: String| IkError::BadGoal { index, name: goal.name().to_string(), reason };
            if !(goal.weight() >= 0.0) || !goal.weight().is_finite() {
                return Err(bad(format!("weight {} is not a finite non-negative number", goal.weight())));
            }
            let node = match goal {
                Goal::Marker(g) => Some(g.node),
                Goal::Orientation(g) => Some(g.node),
                Goal::Coordinate(g) => {
                    if g.coordinate.idx() >= nq {
                        return Err(bad("coordinate index out of range".into()));
                    }
                    None
                }
            };
            let chain = match node {
                Some(n) if n.idx() >= tree.node_count() => return Err(bad("node index out of range".into())),
                Some(n) => (0..nq).filter(|&k| tree.mobility_moves(k, n)).collect(),
                None => Vec::new(),
            };
            chains.push(chain);
            row0.push(nrows);
            nrows += goal.rows();
        }
        let soft_row0 = nrows;
        nrows += soft.len();
        let nz = free.len();
        // z columns each coordinate can depend on (free: itself; eliminated dependents: those of
        // their independents; held: none).
        let mut zdeps: Vec<Vec<usize>> = vec![Vec::new(); nq];
        for (zi, &k) in free.iter().enumerate() {
            zdeps[k].push(zi);
        }
        for c in &couplers {
            let mut d: Vec<usize> = c.independent.iter().flat_map(|&i| zdeps[i].clone()).collect();
            d.sort_unstable();
            d.dedup();
            zdeps[c.dependent] = d;
        }
        let union = |coords: &mut dyn Iterator<Item = usize>| -> Vec<usize> {
            let mut d: Vec<usize> = coords.flat_map(|k| zdeps[k].iter().copied()).collect();
            d.sort_unstable();
            d.dedup();
            d
        };
        let mut blocks = Vec::with_capacity(goals.len() + soft.len());
        for (gi, goal) in goals.iter().enumerate() {
            let cols = match goal {
                Goal::Coordinate(c) => union(&mut std::iter::once(c.coordinate.idx())),
                _ => union(&mut chains[gi].iter().copied()),
            };
            blocks.push((row0[gi], goal.rows(), cols));
        }
        for (i, c) in soft.iter().enumerate() {
            blocks.push((soft_row0 + i, 1, union(&mut c.independent.iter().copied().chain(std::iter::once(c.dependent)))));
        }
        let max_args = couplers.iter().chain(&soft).map(|c| c.independent.len()).max().unwrap_or(0);
        let mut dq_dz = DMatrix::zeros(nq, nz);
        for (zi, &k) in free.iter().enumerate() {
            dq_dz[(k, zi)] = 1.0;
        }
        Ok(IkProblem {
            model,
            tree,
            goals,
            options,
            free,
            bounds,
            couplers,
            soft,
            soft_row0,
            chains,
            row0,
            blocks,
            kin: KinematicsData::new(tree),
            r: DVector::zeros(nrows),
            j_full: DMatrix::zeros(nrows, nq),
            dq_dz,
            j: DMatrix::zeros(nrows, nz),
            h: DMatrix::zeros(nz, nz),
            g: DVector::zeros(nz),
            a: DMatrix::zeros(nz, nz),
            b: DVector::zeros(nz),
            idx: Vec::with_capacity(nz),
            bmat: DMatrix::zeros(nz, nz),
            dc: DVector::zeros(nz),
            pdir: DVector::zeros(nz),
            bp: DVector::zeros(nz),
            breaks: Vec::with_capacity(nz),
            at_bound: vec![false; nz],
            idx_sub: Vec::with_capacity(nz),
            sec: DMatrix::zeros(nz, nz),
            j_prev: DMatrix::zeros(nrows, nz),
            g_prev: DVector::zeros(nz),
            s_step: DVector::zeros(nz),
            y_vec: DVector::zeros(nz),
            y_sharp: DVector::zeros(nz),
            tmp: DVector::zeros(nz),
            z: vec![0.0; nz],
            z_trial: vec![0.0; nz],
            q_trial: vec![0.0; nq],
            grad_tmp: vec![0.0; max_args],
            x_tmp: vec![0.0; max_args],
        })
    }

    /// The goals (in the order given to [`IkProblem::new`]).
    pub fn goals(&self) -> &[Goal] {
        &self.goals
    }

    /// The goals, to update targets and weights between frames (the goal kinds and their
    /// bodies must not change).
    pub fn goals_mut(&mut self) -> &mut [Goal] {
        &mut self.goals
    }

    /// Solver settings.
    pub fn options_mut(&mut self) -> &mut IkOptions {
        &mut self.options
    }

    /// Kinematics at the last evaluated pose (the solution after [`IkProblem::solve`]).
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kin
    }

    /// Model coordinates the solver moves (coordinate indices).
    pub fn free_coordinates(&self) -> &[usize] {
        &self.free
    }

    /// Number of marker goals active in the current frame.
    pub fn active_marker_count(&self) -> usize {
        self.goals.iter().filter(|g| g.group() == GoalGroup::Markers && g.active()).count()
    }

    /// Squared distance (m^2) between model marker and target for marker goal `i` at the last
    /// evaluated pose; `None` if goal `i` is not a marker or is inactive in this frame.
    pub fn marker_squared_error(&self, i: usize) -> Option<f64> {
        let g = self.goals.get(i)?;
        if !g.active() {
            return None;
        }
        let m = g.as_marker()?;
        Some((m.location_in_ground(&self.kin) - m.target_in_ground_m).norm_squared())
    }

    /// Sets the dependent coordinates of `q` from the couplers (q_dep = scale * f(q_indep)).
    pub fn apply_couplers(&mut self, q: &mut [f64]) {
        for c in &self.couplers {
            let n = c.independent.len();
            for (i, &k) in c.independent.iter().enumerate() {
                self.x_tmp[i] = q[k];
            }
            q[c.dependent] = c.scale * c.function.eval_multi(&self.x_tmp[..n], &mut self.grad_tmp[..n]);
        }
    }

    /// Evaluates residuals (and the reduced Jacobian if `jac`) at `q`; returns the cost.
    fn evaluate(&mut self, q: &[f64], jac: bool) -> f64 {
        self.kin.update_positions(self.tree, q);
        let (mut w_markers, mut w_orient) = (0.0, 0.0);
        for g in &self.goals {
            if g.active() {
                match g.group() {
                    GoalGroup::Markers => w_markers += g.weight(),
                    GoalGroup::Orientations => w_orient += g.weight(),
                    GoalGroup::Single => {}
                }
            }
        }
        if jac {
            self.j_full.fill(0.0);
        }
        self.r.fill(0.0);
        for (gi, goal) in self.goals.iter().enumerate() {
            if !goal.active() {
                continue;
            }
            let row = self.row0[gi];
            let rows = goal.rows();
            let r = &mut self.r.as_mut_slice()[row..row + rows];
            match goal {
                Goal::Marker(m) => {
                    let s = (m.weight / w_markers).sqrt();
                    if jac {
                        m.fill(&self.kin, s, &self.chains[gi], r, &mut self.j_full, row);
                    } else {
                        let e = m.location_in_ground(&self.kin) - m.target_in_ground_m;
                        for a in 0..3 {
                            r[a] = s * e[a];
                        }
                    }
                }
                Goal::Orientation(o) => {
                    let s = (o.weight / w_orient).sqrt();
                    if jac {
                        o.fill(&self.kin, s, &self.chains[gi], r, &mut self.j_full, row);
                    } else {
                        let e = o.error_vector(&self.kin);
                        for a in 0..3 {
                            r[a] = s * e[a];
                        }
                    }
                }
                Goal::Coordinate(c) => {
                    let s = c.weight.sqrt();
                    let k = c.coordinate.idx();
                    r[0] = s * (q[k] - c.target);
                    if jac {
                        self.j_full[(row, k)] = s;
                    }
                }
            }
        }
        if !self.soft.is_empty() {
            let sw = self.options.constraint_weight.sqrt();
            for (i, c) in self.soft.iter().enumerate() {
                let n = c.independent.len();
                for (a, &k) in c.independent.iter().enumerate() {
                    self.x_tmp[a] = q[k];
                }
                let f = c.function.eval_multi(&self.x_tmp[..n], &mut self.grad_tmp[..n]);
                let row = self.soft_row0 + i;
                self.r[row] = sw * (c.scale * f - q[c.dependent]);
                if jac {
                    for (a, &k) in c.independent.iter().enumerate() {
                        self.j_full[(row, k)] += sw * c.scale * self.grad_tmp[a];
                    }
                    self.j_full[(row, c.dependent)] -= sw;
                }
            }
        }
        if jac {
            // Chain rule through the couplers: rows of dq/dz for dependent coordinates.
            for c in &self.couplers {
                let n = c.independent.len();
                for (i, &k) in c.independent.iter().enumerate() {
                    self.x_tmp[i] = q[k];
                }
                c.function.eval_multi(&self.x_tmp[..n], &mut self.grad_tmp[..n]);
                for zi in 0..self.free.len() {
                    let mut v = 0.0;
                    for (i, &k) in c.independent.iter().enumerate() {
                        v += c.scale * self.grad_tmp[i] * self.dq_dz[(k, zi)];
                    }
                    self.dq_dz[(c.dependent, zi)] = v;
                }
            }
            // j = j_full * dq_dz, using its structure (identity on free coordinates, coupler
            // rows for dependents); nalgebra's gemm would allocate packing buffers.
            let rows = self.j.nrows();
            for (zi, &k) in self.free.iter().enumerate() {
                for row in 0..rows {
                    self.j[(row, zi)] = self.j_full[(row, k)];
                }
                for c in &self.couplers {
                    let d = self.dq_dz[(c.dependent, zi)];
                    if d != 0.0 {
                        for row in 0..rows {
                            self.j[(row, zi)] += d * self.j_full[(row, c.dependent)];
                        }
                    }
                }
            }
        }
        0.5 * self.r.norm_squared()
    }

    /// NL2SOL's structured secant update of `sec` after an accepted step `s_step` (Dennis, Gay
    /// and Welsch 1981): `y = g - g_prev`, `y# = g - J_prev^T r`, sized by
    /// `min(1, |s.y#| / s.S s)`, then the symmetric rank-two correction making `(S + dS) s = y#`.
    fn secant_update(&mut self) {
        self.y_vec.copy_from(&self.g);
        self.y_vec -= &self.g_prev;
        self.y_sharp.gemv_tr(-1.0, &self.j_prev, &self.r, 0.0);
        self.y_sharp += &self.g;
        let ys = self.y_vec.dot(&self.s_step);
        if !(ys > 1e-14 * self.y_vec.norm() * self.s_step.norm()) {
            return;
        }
        self.tmp.gemv(1.0, &self.sec, &self.s_step, 0.0);
        let s_s_s = self.s_step.dot(&self.tmp);
        if s_s_s > 0.0 {
            let tau = (self.s_step.dot(&self.y_sharp).abs() / s_s_s).min(1.0);
            self.sec *= tau;
            self.tmp *= tau;
        }
        // tmp <- w = y# - S s
        self.tmp.neg_mut();
        self.tmp += &self.y_sharp;
        let ws = self.tmp.dot(&self.s_step);
        let nz = self.free.len();
        for a in 0..nz {
            for b in 0..nz {
                self.sec[(a, b)] += (self.tmp[a] * self.y_vec[b] + self.y_vec[a] * self.tmp[b]) / ys - ws * self.y_vec[a] * self.y_vec[b] / (ys * ys);
            }
        }
        if self.sec.iter().any(|v| !v.is_finite()) {
            self.sec.fill(0.0);
        }
    }

    /// `h = J^T J` and `g = J^T r`, summed block by block over the columns each block touches
    /// (a marker depends on the coordinates of its chain only).
    fn normal_equations(&mut self) {
        self.h.fill(0.0);
        self.g.fill(0.0);
        for (row0, rows, cols) in &self.blocks {
            for row in *row0..*row0 + *rows {
                let r = self.r[row];
                if r == 0.0 && cols.iter().all(|&a| self.j[(row, a)] == 0.0) {
                    continue;
                }
                for (ia, &a) in cols.iter().enumerate() {
                    let ja = self.j[(row, a)];
                    if ja == 0.0 {
                        continue;
                    }
                    self.g[a] += ja * r;
                    for &b in &cols[ia..] {
                        self.h[(a, b)] += ja * self.j[(row, b)];
                    }
                }
            }
        }
        let nz = self.free.len();
        for a in 0..nz {
            for b in a + 1..nz {
                self.h[(b, a)] = self.h[(a, b)];
            }
        }
    }

    /// The damped Newton step on the coordinates not held at a bound (`idx`), into `z_trial`:
    /// `Some(true)` if it stays in the box (then it is the step), `Some(false)` if it would leave
    /// it (then [`IkProblem::box_step`] computes the step instead of clipping this one), `None` if
    /// the model is not positive definite.
    fn newton_step(&mut self, lambda: f64) -> Option<bool> {
        let n = self.idx.len();
        for (a, &ia) in self.idx.iter().enumerate() {
            for (bb, &ib) in self.idx.iter().enumerate() {
                self.a[(a, bb)] = self.h[(ia, ib)] + self.sec[(ia, ib)];
            }
            self.a[(a, a)] += lambda * (self.h[(ia, ia)] + 1e-12);
            self.b[a] = -self.g[ia];
        }
        if !cholesky_solve_in_place(&mut self.a, &mut self.b.as_mut_slice()[..n]) {
            return None;
        }
        self.z_trial.copy_from_slice(&self.z);
        for (a, &ia) in self.idx.iter().enumerate() {
            let [lo, hi] = self.bounds[ia];
            let v = self.z[ia] + self.b[a];
            if !(v >= lo && v <= hi) {
                return Some(false);
            }
            self.z_trial[ia] = v;
        }
        Some(true)
    }

    /// The step of one damped iteration within the box when the Newton step would leave it, into `z_trial`, for the quadratic model
    /// `m(d) = g.d + d.B d / 2` with `B = H + S + lambda (diag H + 1e-12)`, as L-BFGS-B (Simbody's
    /// Assembler optimizer for bounded coordinates) takes it: the generalized Cauchy point (the
    /// first minimum of `m` along the projected steepest-descent path `P(z - t g)`), then `m`
    /// minimized over the coordinates not at a bound there (the others held), the result
    /// projected onto the box (or, if that loses model descent, cut back to the box along the
    /// segment from the Cauchy point). A coordinate at its bound whose gradient points inward is
    /// therefore moved inward first, instead of having a coupled Newton step clipped back onto
    /// the bound. False if the subspace model is not positive definite.
    fn box_step(&mut self, lambda: f64) -> bool {
        let nz = self.free.len();
        for a in 0..nz {
            for b in 0..nz {
                self.bmat[(a, b)] = self.h[(a, b)] + self.sec[(a, b)];
            }
            self.bmat[(a, a)] += lambda * (self.h[(a, a)] + 1e-12);
        }
        // Breakpoints of the projected gradient path.
        self.breaks.clear();
        for zi in 0..nz {
            let [lo, hi] = self.bounds[zi];
            let gi = self.g[zi];
            let t = if gi > 0.0 {
                (self.z[zi] - lo) / gi
            } else if gi < 0.0 {
                (self.z[zi] - hi) / gi
            } else {
                f64::INFINITY
            };
            self.at_bound[zi] = t <= 0.0;
            self.pdir[zi] = if t <= 0.0 { 0.0 } else { -gi };
            self.dc[zi] = 0.0;
            if t > 0.0 && t.is_finite() {
                self.breaks.push((t, zi));
            }
        }
        self.breaks.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut t_prev = 0.0;
        let mut next = 0;
        loop {
            // f' = g.p + d.B p and f'' = p.B p on the current segment.
            self.bp.gemv(1.0, &self.bmat, &self.pdir, 0.0);
            let fp = self.g.dot(&self.pdir) + self.dc.dot(&self.bp);
            let fpp = self.pdir.dot(&self.bp);
            if fp >= 0.0 {
                break;
            }
            let t_next = if next < self.breaks.len() { self.breaks[next].0 } else { f64::INFINITY };
            if fpp > 0.0 && t_prev - fp / fpp < t_next {
                self.dc.axpy(-fp / fpp, &self.pdir, 1.0);
                break;
            }
            if !t_next.is_finite() {
                return false;
            }
            self.dc.axpy(t_next - t_prev, &self.pdir, 1.0);
            t_prev = t_next;
            while next < self.breaks.len() && self.breaks[next].0 <= t_next {
                let zi = self.breaks[next].1;
                let [lo, hi] = self.bounds[zi];
                self.dc[zi] = if self.pdir[zi] < 0.0 { lo } else { hi } - self.z[zi];
                self.pdir[zi] = 0.0;
                self.at_bound[zi] = true;
                next += 1;
            }
        }
        // Subspace minimization over the coordinates free at the Cauchy point.
        self.idx_sub.clear();
        for zi in 0..nz {
            if !self.at_bound[zi] {
                self.idx_sub.push(zi);
            }
        }
        let n = self.idx_sub.len();
        self.bp.gemv(1.0, &self.bmat, &self.dc, 0.0);
        for (a, &ia) in self.idx_sub.iter().enumerate() {
            for (b, &ib) in self.idx_sub.iter().enumerate() {
                self.a[(a, b)] = self.bmat[(ia, ib)];
            }
            // Gradient of m at the Cauchy point, with the free part of d_c moved to the unknowns.
            self.b[a] = -(self.g[ia] + self.bp[ia]);
        }
        if !cholesky_solve_in_place(&mut self.a, &mut self.b.as_mut_slice()[..n]) {
            return false;
        }
        // Candidate d = d_c + delta on the free coordinates; projected onto the box.
        self.pdir.copy_from(&self.dc);
        for (a, &ia) in self.idx_sub.iter().enumerate() {
            self.pdir[ia] += self.b[a];
        }
        let model = |d: &DVector<f64>, bmat: &DMatrix<f64>, g: &DVector<f64>, tmp: &mut DVector<f64>| {
            tmp.gemv(1.0, bmat, d, 0.0);
            g.dot(d) + 0.5 * d.dot(tmp)
        };
        for zi in 0..nz {
            let [lo, hi] = self.bounds[zi];
            self.z_trial[zi] = (self.z[zi] + self.pdir[zi]).clamp(lo, hi);
            self.pdir[zi] = self.z_trial[zi] - self.z[zi];
        }
        let m_proj = model(&self.pdir, &self.bmat, &self.g, &mut self.bp);
        let m_c = model(&self.dc, &self.bmat, &self.g, &mut self.bp);
        if !(m_proj <= m_c) {
            // Cut back: the largest alpha in [0, 1] keeping d_c + alpha delta in the box.
            let mut alpha: f64 = 1.0;
            for (a, &ia) in self.idx_sub.iter().enumerate() {
                let [lo, hi] = self.bounds[ia];
                let x = self.z[ia] + self.dc[ia];
                let db = self.b[a];
                if db > 0.0 && x + db > hi {
                    alpha = alpha.min((hi - x) / db);
                } else if db < 0.0 && x + db < lo {
                    alpha = alpha.min((lo - x) / db);
                }
            }
            let alpha = alpha.max(0.0);
            for zi in 0..nz {
                self.z_trial[zi] = self.z[zi] + self.dc[zi];
            }
            for (a, &ia) in self.idx_sub.iter().enumerate() {
                let [lo, hi] = self.bounds[ia];
                self.z_trial[ia] = (self.z_trial[ia] + alpha * self.b[a]).clamp(lo, hi);
            }
        }
        true
    }

    /// Solves from `q` (coordinate order, rad or m; held coordinates keep their values) and
    /// leaves the solution in `q`. Does not allocate.
    pub fn solve(&mut self, q: &mut [f64]) -> Result<IkReport, IkError> {
        let nq = self.tree.nu;
        if q.len() != nq {
            return Err(IkError::WrongQLength { expected: nq, got: q.len() });
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(IkError::NonFiniteQ { coordinate: self.model.coordinates[k].name.clone() });
        }
        let nz = self.free.len();
        for zi in 0..nz {
            let [lo, hi] = self.bounds[zi];
            self.z[zi] = q[self.free[zi]].clamp(lo, hi);
            q[self.free[zi]] = self.z[zi];
        }
        self.apply_couplers(q);
        let mut cost = self.evaluate(q, true);
        if !cost.is_finite() {
            return Err(IkError::NonFiniteCost);
        }
        let step_tol = self.options.accuracy * 0.1;
        let mut lambda = 1e-8;
        let mut converged = nz == 0;
        let mut it = 0;
        let mut have_prev = false;
        while !converged && it < self.options.max_iterations {
            it += 1;
            self.normal_equations();
            if have_prev {
                self.secant_update();
            }
            // Active bounds: at a bound with the gradient pushing outward.
            self.idx.clear();
            let mut pg: f64 = 0.0;
            for zi in 0..nz {
                let [lo, hi] = self.bounds[zi];
                let gi = self.g[zi];
                if (self.z[zi] <= lo && gi > 0.0) || (self.z[zi] >= hi && gi < 0.0) {
                    continue;
                }
                self.idx.push(zi);
                pg = pg.max(gi.abs());
            }
            if pg <= 1e-15 * (1.0 + cost) {
                converged = true;
                break;
            }
            let mut accepted = false;
            let mut step: f64 = 0.0;
            self.j_prev.copy_from(&self.j);
            self.g_prev.copy_from(&self.g);
            while lambda < 1e12 {
                let ok = match self.newton_step(lambda) {
                    Some(true) => true,
                    Some(false) => self.box_step(lambda),
                    None => false,
                };
                if !ok {
                    if self.sec.iter().any(|v| *v != 0.0) {
                        // The secant term made the model indefinite: back to Gauss-Newton.
                        self.sec.fill(0.0);
                    } else {
                        lambda = (lambda * 10.0).max(1e-6);
                    }
                    continue;
                }
                self.q_trial.copy_from_slice(q);
                for zi in 0..nz {
                    self.q_trial[self.free[zi]] = self.z_trial[zi];
                }
                let mut qt = std::mem::take(&mut self.q_trial);
                self.apply_couplers(&mut qt);
                let trial = self.evaluate(&qt, true);
                step = (0..nz).map(|zi| (self.z_trial[zi] - self.z[zi]).abs()).fold(0.0, f64::max);
                if trial.is_finite() && trial <= cost {
                    for zi in 0..nz {
                        self.s_step[zi] = self.z_trial[zi] - self.z[zi];
                    }
                    have_prev = true;
                    q.copy_from_slice(&qt);
                    self.q_trial = qt;
                    std::mem::swap(&mut self.z, &mut self.z_trial);
                    cost = trial;
                    lambda = (lambda * 0.1).max(1e-12);
                    accepted = true;
                    break;
                }
                self.q_trial = qt;
                lambda *= 10.0;
                if step <= step_tol * 1e-3 {
                    break;
                }
            }
            if !accepted {
                // No descent possible at this precision: restore the pose's kinematics.
                self.evaluate(q, true);
                converged = true;
                break;
            }
            if step <= step_tol {
                converged = true;
            }
        }
        Ok(IkReport { iterations: it, converged, cost })
    }
}
