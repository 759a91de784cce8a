//! The per-frame step of static optimization, shared by [`super::run_static_optimization`] and
//! the design runner: one [`FrameSolver`] per thread owns the convex solver, the control bounds,
//! the controls (warm started from frame to frame) and a copy of `(A, b)` that callers may extend
//! with further actuator columns and known forces before solving. Nothing allocates per frame
//! (except the per-coordinate residuals of an infeasible frame).

use super::solver::{Problem, Solver, StructuralFactor};
use super::static_optimization::{free_coordinates, solve_frame, solve_frame_factored, Actuator, FrameStatus, SoFrame};
use sinew_model::Model;
use std::sync::Arc;

/// Solves the SO problems of a sequence of frames for `n0` model actuators plus `extra`
/// further columns (controls >= 0, e.g. devices' tensions).
pub struct FrameSolver {
    solver: Solver,
    /// Free coordinates (rows of `A`).
    free: Vec<usize>,
    /// Controls: warm start on entry to each frame, solution on exit (model actuators, then extras).
    x: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `A` (column-major, m x (n0 + extra)) and `b` (m) of [`FrameSolver::solve_extended`].
    a: Vec<f64>,
    b: Vec<f64>,
    /// Model actuators (columns of `SoFrame::a`).
    n0: usize,
    exponent: f64,
}

impl FrameSolver {
    /// Buffers for the model's SO actuators `acts` plus `extra` columns bounded to [0, inf),
    /// effort exponent `exponent`.
    pub fn new(model: &Model, acts: &[Actuator], extra: usize, exponent: f64) -> FrameSolver {
        let free = free_coordinates(model);
        let (n, m) = (acts.len() + extra, free.len());
        let mut lower: Vec<f64> = acts.iter().map(|a| a.bounds[0]).collect();
        let mut upper: Vec<f64> = acts.iter().map(|a| a.bounds[1]).collect();
        lower.extend(std::iter::repeat_n(0.0, extra));
        upper.extend(std::iter::repeat_n(f64::INFINITY, extra));
        FrameSolver { solver: Solver::new(n, m), free, x: vec![0.0; n], lower, upper, a: vec![0.0; m * n], b: vec![0.0; m], n0: acts.len(), exponent }
    }

    /// Controls of the last solved frame (model actuators, then extra columns).
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Number of extra columns.
    pub fn extra(&self) -> usize {
        self.x.len() - self.n0
    }

    /// Restarts the warm start from zero controls (a new motion).
    pub fn reset(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Solves frame `fr` as built (no extra columns; `x` warm starts from the previous frame).
    pub fn solve(&mut self, fr: &SoFrame, model: &Model) -> FrameStatus {
        let m = self.free.len();
        solve_frame(&mut self.solver, &fr.a, &fr.b, m, &self.lower, &self.upper, self.exponent, &self.free, model, fr.valid, &mut self.x)
    }

    /// Solves frame `fr` extended by `extend`, which receives `A` (column-major, m x (n0 + extra):
    /// `fr.a` in the first n0 columns, the extra columns to be filled) and `b` (a copy of `fr.b`),
    /// and adds its columns and known forces.
    pub fn solve_extended(&mut self, fr: &SoFrame, model: &Model, extend: impl FnOnce(&mut [f64], &mut [f64])) -> FrameStatus {
        let m = self.free.len();
        self.a[..fr.a.len()].copy_from_slice(&fr.a);
        self.b.copy_from_slice(&fr.b);
        extend(&mut self.a, &mut self.b);
        solve_frame(&mut self.solver, &self.a, &self.b, m, &self.lower, &self.upper, self.exponent, &self.free, model, fr.valid, &mut self.x)
    }

    /// The structural factor (see [`StructuralFactor`]) of frame `fr`'s own `A` with this
    /// solver's bounds, for [`FrameSolver::solve_extended_factored`]; `None` when the solver has
    /// extra columns (the extended `A` differs per design) or the frame is not solvable.
    pub fn structural_factor(&mut self, fr: &SoFrame) -> Option<StructuralFactor> {
        if self.extra() > 0 || !fr.valid {
            return None;
        }
        let m = self.free.len();
        let n = self.x.len();
        self.solver.structural_factor(&Problem::new(&fr.a, m, n, &fr.b, &self.lower, &self.upper, self.exponent))
    }

    /// [`FrameSolver::solve_extended`] with the structural factor of `fr`'s `A` from
    /// [`FrameSolver::structural_factor`] (used only without extra columns, where `extend`
    /// changes `b` alone); bit-identical results.
    pub fn solve_extended_factored(
        &mut self,
        fr: &SoFrame,
        model: &Model,
        factor: Option<&Arc<StructuralFactor>>,
        extend: impl FnOnce(&mut [f64], &mut [f64]),
    ) -> FrameStatus {
        let m = self.free.len();
        self.a[..fr.a.len()].copy_from_slice(&fr.a);
        self.b.copy_from_slice(&fr.b);
        extend(&mut self.a, &mut self.b);
        let factor = if self.extra() == 0 { factor } else { None };
        solve_frame_factored(&mut self.solver, &self.a, &self.b, m, &self.lower, &self.upper, self.exponent, &self.free, model, fr.valid, &mut self.x, factor)
    }

    /// Solves frame `fr`'s own `A` (no extra columns; `self.extra()` must be 0, else the frame is
    /// solved as [`FrameSolver::solve_extended_factored`] with untouched extra columns) with a copy
    /// of `fr.b` changed by `rhs` (known forces), and the structural factor of `fr`'s `A` from
    /// [`FrameSolver::structural_factor`]. `A` is not copied. Bit-identical to
    /// [`FrameSolver::solve_extended`] with the same changes to `b`.
    pub fn solve_rhs_factored(&mut self, fr: &SoFrame, model: &Model, factor: Option<&Arc<StructuralFactor>>, rhs: impl FnOnce(&mut [f64])) -> FrameStatus {
        if self.extra() > 0 {
            return self.solve_extended_factored(fr, model, factor, |_, b| rhs(b));
        }
        let m = self.free.len();
        self.b.copy_from_slice(&fr.b);
        rhs(&mut self.b);
        solve_frame_factored(&mut self.solver, &fr.a, &self.b, m, &self.lower, &self.upper, self.exponent, &self.free, model, fr.valid, &mut self.x, factor)
    }

    /// The SO objective `sum |x_i|^p` of the last solved frame.
    pub fn effort(&self) -> f64 {
        self.x.iter().map(|v| v.abs().powf(self.exponent)).sum()
    }
}
