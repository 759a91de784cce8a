//! Static optimization as OpenSim's `StaticOptimization` analysis poses it (primer section 4):
//! per frame, activations `x` minimizing `sum |x_i|^p` such that the constrained forward
//! dynamics with actuator forces `x_i * fOpt_i` reproduce the target accelerations of the
//! free coordinates, within the actuators' control bounds.

use super::frame_solver::FrameSolver;
use super::solver::{Problem, SolveStatus, Solver};
use crate::applied_forces::BodyLoad;
use crate::external_loads::ExternalLoads;
use crate::motion::States;
use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::inverse::AppliedLoads;
use sinew_dynamics::inverse::DynamicsData;
use sinew_dynamics::muscle::CompiledMuscle;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::data_spline::{DataSpline, SplineError};
use sinew_model::math::spatial::Vec3;
use sinew_model::{ForceKind, Model, MuscleParamError};
use std::sync::Arc;

/// Why static optimization cannot be set up for a model and motion.
#[derive(Debug, thiserror::Error)]
pub enum SoError {
    /// A muscle's parameters cannot be compiled into a force law.
    #[error("muscle '{muscle}': {source}")]
    Muscle {
        /// Name of the muscle.
        muscle: String,
        /// What is wrong with its parameters.
        source: MuscleParamError,
    },
    /// The spline through a generalized speed (for its target acceleration) cannot be fitted.
    #[error("{source}")]
    TargetSpline {
        /// Index of the generalized speed (coordinate).
        speed: usize,
        /// Why the fit failed.
        source: SplineError,
    },
    /// Fewer actuators than free coordinates.
    #[error("{actuators} actuators cannot drive {free} free coordinates")]
    TooFewActuators {
        /// Number of actuators.
        actuators: usize,
        /// Number of free coordinates.
        free: usize,
    },
    /// Free coordinates that no actuator can accelerate.
    #[error("no actuator can drive the free coordinate(s) {} (every muscle path moves with them as a whole), so static optimization cannot reproduce their accelerations; lock them in the model or add reserve actuators (--reserves auto)", .coordinates.join(", "))]
    Undriven {
        /// Names of the undriven coordinates.
        coordinates: Vec<String>,
    },
}

/// What an SO variable drives.
#[derive(Clone, Debug)]
pub enum ActuatorKind {
    /// A muscle (index into the path set); force = x * fOpt(L, L-dot).
    Muscle {
        /// Path index in the [`PathSet`].
        path: usize,
        /// Compiled force law.
        law: Box<CompiledMuscle>,
        /// Maximum isometric force, N (fOpt when `use_muscle_physiology` is false).
        max_isometric_force_n: f64,
    },
    /// A path actuator (cable); tension = x * optimal force.
    Path {
        /// Path index.
        path: usize,
        /// Optimal force, N.
        optimal_force_n: f64,
    },
    /// A coordinate actuator or reserve; generalized force = x * optimal force.
    Coordinate {
        /// Coordinate index.
        coord: usize,
        /// Optimal force (N m or N).
        optimal_force: f64,
    },
    /// A `PointActuator` or `TorqueActuator` (the model force): force or torque = x * optimal force.
    Body {
        /// The force in the model.
        force: sinew_model::ForceId,
        /// Optimal force (N or N m).
        optimal_force: f64,
    },
}

/// One SO variable.
#[derive(Clone, Debug)]
pub struct Actuator {
    /// Column label (force name).
    pub name: String,
    /// Kind.
    pub kind: ActuatorKind,
    /// Control bounds.
    pub bounds: [f64; 2],
}

/// Settings of a static optimization.
#[derive(Clone, Debug)]
pub struct SoSettings {
    /// Effort exponent p (OpenSim `activation_exponent`, default 2).
    pub exponent: f64,
    /// Add a reserve `CoordinateActuator` with this optimal force on every free coordinate.
    pub reserve_optimal_force: Option<f64>,
    /// Time window; frames outside are skipped.
    pub time_range: Option<(f64, f64)>,
    /// Keep each frame's equality system `(A, b)` in the result (for checks and debugging).
    pub record_problems: bool,
    /// OpenSim's `use_muscle_physiology` (default true): muscle force per activation from the
    /// active force-length-velocity law; false: `max_isometric_force` (an ideal force generator).
    pub use_muscle_physiology: bool,
    /// OpenSim's `step_interval` (default 1): analyse the first and last frame of the range and
    /// those whose absolute row index is a multiple of it ([`recorded_rows`]).
    pub step_interval: usize,
    /// External loads (ground reactions): applied forces of the constant term `b`.
    pub external_loads: Option<Arc<ExternalLoads>>,
}

impl Default for SoSettings {
    fn default() -> Self {
        SoSettings {
            exponent: 2.0,
            reserve_optimal_force: None,
            time_range: None,
            record_problems: false,
            use_muscle_physiology: true,
            step_interval: 1,
            external_loads: None,
        }
    }
}

/// Per-frame outcome.
#[derive(Clone, Debug, PartialEq)]
pub enum FrameStatus {
    /// Solved to the KKT tolerance.
    Solved,
    /// The torques cannot be met within the bounds: per free coordinate, the missing
    /// acceleration (rad/s^2 or m/s^2) of the least-squares compromise.
    Infeasible(Vec<(String, f64)>),
    /// The solver ran out of iterations.
    NotConverged,
    /// Non-finite input (e.g. a degenerate pose).
    InvalidInput,
}

impl FrameStatus {
    /// The status's name without its details, as the Python package and the CSVs spell it:
    /// `solved`, `infeasible`, `not_converged` or `invalid_input`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            FrameStatus::Solved => "solved",
            FrameStatus::Infeasible(_) => "infeasible",
            FrameStatus::NotConverged => "not_converged",
            FrameStatus::InvalidInput => "invalid_input",
        }
    }
}

/// Results of a static optimization.
#[derive(Clone, Debug)]
pub struct SoResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Actuator names (columns).
    pub names: Vec<String>,
    /// Activation (control) per frame and actuator.
    pub activation: Vec<Vec<f64>>,
    /// Force per frame and actuator (N or N m).
    pub force: Vec<Vec<f64>>,
    /// Status per frame.
    pub status: Vec<FrameStatus>,
    /// Objective `sum |x|^p` per frame.
    pub objective: Vec<f64>,
    /// Free coordinates (those with an acceleration target).
    pub free_coords: Vec<usize>,
    /// Control bounds per actuator.
    pub bounds: Vec<[f64; 2]>,
    /// Per frame (if `record_problems`): `A` (column-major, free coordinates x actuators) and `b`
    /// such that the accelerations match their targets iff `A x = b`.
    pub problems: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per frame: the largest component (rad/s^2 or m/s^2) of the target accelerations that
    /// violates the kinematic constraints and was projected out (0 without constraints).
    pub target_inconsistency: Vec<f64>,
}

impl SoResult {
    /// Effort integral `∫ sum |x_i|^p dt` by the trapezoid rule.
    pub fn effort_integral(&self) -> f64 {
        self.time.windows(2).zip(self.objective.windows(2)).map(|(t, o)| 0.5 * (t[1] - t[0]) * (o[0] + o[1])).sum()
    }
    /// True if actuator `k` is at (within 1e-9 of) one of its bounds at frame `f`.
    pub fn at_bound(&self, f: usize, k: usize) -> bool {
        let x = self.activation[f][k];
        (x - self.bounds[k][0]).abs() < 1e-9 || (x - self.bounds[k][1]).abs() < 1e-9
    }
    /// Number of frames not solved.
    pub fn failed_frames(&self) -> usize {
        self.status.iter().filter(|s| **s != FrameStatus::Solved).count()
    }
}

/// Coordinates with an acceleration target: not locked, prescribed, coupler-dependent or
/// free to satisfy constraints (OpenSim's `_accelerationIndices`).
pub fn free_coordinates(model: &Model) -> Vec<usize> {
    model.coordinates.iter().enumerate().filter(|(_, c)| !c.is_constrained()).map(|(i, _)| i).collect()
}

/// The actuators of a model (muscles, path actuators, coordinate actuators that apply force),
/// plus reserves if requested.
pub fn actuators(model: &Model, paths: &PathSet, settings: &SoSettings) -> Result<Vec<Actuator>, SoError> {
    let mut out = Vec::new();
    for (fi, f) in model.forces.iter().enumerate() {
        if !f.applies_force {
            continue;
        }
        let fid = sinew_model::ForceId(fi as u32);
        match &f.kind {
            ForceKind::Muscle { params, .. } => {
                let law = CompiledMuscle::try_new(params, Default::default()).map_err(|source| SoError::Muscle { muscle: f.name.clone(), source })?;
                out.push(Actuator {
                    name: f.name.clone(),
                    kind: ActuatorKind::Muscle { path: paths.index_of(fid).unwrap(), law: Box::new(law), max_isometric_force_n: params.max_isometric_force_n },
                    bounds: params.control_range,
                });
            }
            ForceKind::PathActuator { optimal_force_n, control_range, .. } => out.push(Actuator {
                name: f.name.clone(),
                kind: ActuatorKind::Path { path: paths.index_of(fid).unwrap(), optimal_force_n: *optimal_force_n },
                bounds: *control_range,
            }),
            ForceKind::CoordinateActuator { coord, optimal_force, control_range } => out.push(Actuator {
                name: f.name.clone(),
                kind: ActuatorKind::Coordinate { coord: coord.idx(), optimal_force: *optimal_force },
                bounds: *control_range,
            }),
            ForceKind::PointActuator(p) => {
                out.push(Actuator { name: f.name.clone(), kind: ActuatorKind::Body { force: fid, optimal_force: p.optimal_force_n }, bounds: p.control_range })
            }
            ForceKind::TorqueActuator(t) => {
                out.push(Actuator { name: f.name.clone(), kind: ActuatorKind::Body { force: fid, optimal_force: t.optimal_force_nm }, bounds: t.control_range })
            }
            ForceKind::PathSpring { .. } => {}
            ForceKind::CoordinateLimit(_) | ForceKind::Bushing(_) | ForceKind::PointToPointSpring(_) | ForceKind::HuntCrossley(_) => {}
            ForceKind::SpringGeneralized(_)
            | ForceKind::ExpressionCoordinate(_)
            | ForceKind::Ligament { .. }
            | ForceKind::Prescribed(_)
            | ForceKind::ExpressionBushing(_) => {}
            ForceKind::SmoothSphereHalfSpace(_) => {}
            // Its tension needs the `stretch` state of a forward simulation: not an SO actuator.
            ForceKind::ClutchedPathSpring { .. } => {}
        }
    }
    if let Some(fr) = settings.reserve_optimal_force {
        for c in free_coordinates(model) {
            out.push(Actuator {
                name: format!("reserve_{}", model.coordinates[c].name),
                kind: ActuatorKind::Coordinate { coord: c, optimal_force: fr },
                bounds: [f64::NEG_INFINITY, f64::INFINITY],
            });
        }
    }
    Ok(out)
}

/// Target accelerations per frame: the derivative of a natural quintic spline through the
/// speed samples (OpenSim builds it over every stored row, padded rows included).
pub fn target_accelerations(states: &States) -> Result<Vec<Vec<f64>>, SoError> {
    let rows: Vec<usize> = (0..states.len()).collect();
    target_accelerations_at(states, &rows)
}

/// [`target_accelerations`] evaluated only at `rows` (the other rows stay zero): the splines
/// are fitted over every row as there (bit-identical values), but evaluated where a frame is
/// analysed.
pub fn target_accelerations_at(states: &States, rows: &[usize]) -> Result<Vec<Vec<f64>>, SoError> {
    let n = states.len();
    let nu = states.u.first().map_or(0, |u| u.len());
    let mut out = vec![vec![0.0; nu]; n];
    // Constant speeds have zero target acceleration (the spline of a constant); the other
    // columns are fitted together (shared factorisations, bit-identical to one by one).
    let cols: Vec<(usize, Vec<f64>)> =
        (0..nu).map(|c| (c, states.u.iter().map(|u| u[c]).collect::<Vec<f64>>())).filter(|(_, col)| col.iter().any(|v| *v != col[0])).collect();
    let refs: Vec<&[f64]> = cols.iter().map(|(_, col)| col.as_slice()).collect();
    let splines = DataSpline::natural_quintic_columns(&states.time, &refs).map_err(|e| SoError::TargetSpline { speed: cols[e.column].0, source: e.source })?;
    for ((c, _), s) in cols.iter().zip(&splines) {
        for &r in rows {
            out[r][*c] = s.eval(states.time[r], 1);
        }
    }
    Ok(out)
}

/// Diagnoses free coordinates that no actuator can move (before solving).
/// A path acts on mobility `k` only if `k` moves some of its points but not others.
pub fn undriven_coordinates(model: &Model, tree: &Tree, paths: &PathSet, acts: &[Actuator]) -> Vec<usize> {
    let mut driven = vec![false; tree.nu];
    for a in acts {
        match &a.kind {
            ActuatorKind::Coordinate { coord, .. } => driven[*coord] = true,
            ActuatorKind::Body { force, .. } => {
                // A body load drives the mobilities that move one of its bodies but not the other.
                let (a, b) = match &model.forces[force.idx()].kind {
                    ForceKind::PointActuator(p) => (tree.node_of(p.body), sinew_kinematics::NodeId(0)),
                    ForceKind::TorqueActuator(t) => (tree.node_of(t.body_a), tree.node_of(t.body_b)),
                    _ => continue,
                };
                for (k, d) in driven.iter_mut().enumerate() {
                    if tree.mobility_moves(k, a) != tree.mobility_moves(k, b) {
                        *d = true;
                    }
                }
            }
            ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } => {
                // A path drives every mobility between its first and last body.
                for p in &paths.paths[*path].points {
                    for k in 0..tree.nu {
                        if tree.mobility_moves(k, p.node) != tree.mobility_moves(k, paths.paths[*path].points[0].node) {
                            driven[k] = true;
                        }
                    }
                }
            }
        }
    }
    free_coordinates(model).into_iter().filter(|c| !driven[*c]).collect()
}

/// Rows an OpenSim analysis visits for a time range: from the last row at or before the initial
/// time (the first row if none) to the last row at or before the final time (`Storage::findIndex`).
pub fn analysis_rows(time: &[f64], range: Option<(f64, f64)>) -> std::ops::Range<usize> {
    let Some((t0, t1)) = range else { return 0..time.len() };
    let find = |t: f64| time.iter().rposition(|x| *x <= t).unwrap_or(0);
    if time.is_empty() {
        return 0..0;
    }
    let (a, b) = (find(t0), find(t1));
    a..(b + 1).max(a)
}

/// The rows an AnalyzeTool analysis with `step_interval` records within the range: the first
/// and last row of [`analysis_rows`] (`begin` and `end`) and every row between whose absolute
/// index in the states is a multiple of `step_interval` (`Analysis::proceed`; primer part 2 §4.6).
pub fn recorded_rows(time: &[f64], range: Option<(f64, f64)>, step_interval: usize) -> Vec<usize> {
    let rows = analysis_rows(time, range);
    let (first, last) = (rows.start, rows.end.saturating_sub(1));
    let n = step_interval.max(1);
    rows.filter(|&i| i == first || i == last || i % n == 0).collect()
}

/// One frame's static-optimization problem, built once per motion and reusable across designs:
/// `A x = b` over the free coordinates, with `P_free` to add further known forces or actuators.
#[derive(Clone, Debug)]
pub struct SoFrame {
    /// Time, s.
    pub time: f64,
    /// Row index into the states.
    pub row: usize,
    /// `A` (column-major, m x n): free-coordinate acceleration per unit control of each actuator.
    pub a: Vec<f64>,
    /// `b` (m): target minus the acceleration of all known forces (gravity, velocity terms, springs).
    pub b: Vec<f64>,
    /// Rows of the projected inverse `P` for the free coordinates (row-major, m x nu): the
    /// free-coordinate acceleration of any extra generalized force `f` is `P_free f`.
    pub p_free: Vec<f64>,
    /// Force per unit control of each actuator (fOpt for muscles, optimal force otherwise).
    pub force_per_control: Vec<f64>,
    /// Largest target component inconsistent with the kinematic constraints (projected out).
    pub target_inconsistency: f64,
    /// False if the mass matrix was singular at this frame.
    pub valid: bool,
}

/// Builds the per-frame problems for the frames of `states` within the time range.
pub fn build_frames(model: &Model, tree: &Tree, paths: &PathSet, states: &States, acts: &[Actuator], settings: &SoSettings) -> Result<Vec<SoFrame>, SoError> {
    let free = free_coordinates(model);
    if acts.len() < free.len() {
        return Err(SoError::TooFewActuators { actuators: acts.len(), free: free.len() });
    }
    let undriven = undriven_coordinates(model, tree, paths, acts);
    if !undriven.is_empty() {
        return Err(SoError::Undriven { coordinates: undriven.iter().map(|c| model.coordinates[*c].name.clone()).collect() });
    }
    let rows = recorded_rows(&states.time, settings.time_range, settings.step_interval);
    let targets = target_accelerations_at(states, &rows)?;
    let (n, m, nu) = (acts.len(), free.len(), tree.nu);
    let mut kin = KinematicsData::new(tree);
    let mut dd = DynamicsData::new(tree);
    let mut sys = ConstrainedSystem::new(model, tree);
    let mut pdata: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, nu)).collect();
    let mut gen = vec![0.0; nu];
    let mut udot = vec![0.0; nu];
    let mut loads = AppliedLoads::new(tree);
    // Per actuator: the bits of the last (length, lengthening speed) a muscle's force per
    // activation was computed at, and that force. The law is a pure function of the two, and
    // paths that only cross still joints repeat them bitwise from frame to frame.
    let mut last_force: Vec<Option<(u64, u64, f64)>> = vec![None; n];
    let mut out = Vec::new();
    for f in rows {
        let t = states.time[f];
        let (q, u) = (&states.q[f], &states.u[f]);
        kin.update_positions(tree, q);
        kin.update_velocities(tree, u);
        for (pi, p) in paths.paths.iter().enumerate() {
            let d = &mut pdata[pi];
            d.compute_geometry(model, p, &kin, q);
            d.compute_speed(model, p, &kin, q, u);
            d.compute_forces(model, tree, p, &kin, q);
        }
        let valid = sys.update(model, tree, &kin, q, u, t, &mut dd);
        // Known forces (path springs) enter the constant term.
        gen.iter_mut().for_each(|v| *v = 0.0);
        for (pi, fid) in paths.force.iter().enumerate() {
            let d = &pdata[pi];
            if let Some(tension) = sinew_dynamics::force::ligament::path_tension(&model.forces[fid.idx()].kind, d.length_m, d.lengthening_speed_mps) {
                for k in 0..nu {
                    gen[k] += tension * d.unit_generalized_force[k];
                }
            }
        }
        // The other passive state forces (coordinate limits, bushings, springs, contact).
        sinew_dynamics::force::apply_state_forces(model, t, tree, &kin, q, u, &mut sinew_dynamics::force::GeneralizedForces { tree, kin: &kin, tau: &mut gen });
        // External loads (ground reactions) are applied forces too.
        if let Some(el) = &settings.external_loads {
            loads.clear();
            el.apply(t, tree, &kin, &mut loads);
            for (n, w) in loads.node_wrench.iter().enumerate().skip(1) {
                if w.m != Vec3::zeros() || w.f != Vec3::zeros() {
                    kin.add_spatial_force(tree, sinew_kinematics::NodeId(n as u32), &w.m, &w.f, &mut gen);
                }
            }
            for (g, m) in gen.iter_mut().zip(&loads.mobility) {
                *g += m;
            }
        }
        sys.accelerations(&gen, &mut udot);
        let mut fr = SoFrame {
            time: t,
            row: f,
            a: vec![0.0; m * n],
            b: free.iter().map(|&c| targets[f][c] - udot[c]).collect(),
            p_free: free.iter().flat_map(|&c| (0..nu).map(move |k| (c, k))).map(|(c, k)| sys.projected_inverse[(c, k)]).collect(),
            force_per_control: vec![0.0; n],
            target_inconsistency: 0.0,
            valid,
        };
        for (j, a) in acts.iter().enumerate() {
            gen.iter_mut().for_each(|v| *v = 0.0);
            match &a.kind {
                ActuatorKind::Muscle { path, law, max_isometric_force_n } => {
                    let d = &pdata[*path];
                    fr.force_per_control[j] = if settings.use_muscle_physiology {
                        let key = (d.length_m.to_bits(), d.lengthening_speed_mps.to_bits());
                        match last_force[j] {
                            Some((l, v, force)) if (l, v) == key => force,
                            _ => {
                                let force = law.active_force_per_activation(d.length_m, d.lengthening_speed_mps);
                                last_force[j] = Some((key.0, key.1, force));
                                force
                            }
                        }
                    } else {
                        *max_isometric_force_n
                    };
                    for k in 0..nu {
                        gen[k] = fr.force_per_control[j] * d.unit_generalized_force[k];
                    }
                }
                ActuatorKind::Path { path, optimal_force_n } => {
                    fr.force_per_control[j] = *optimal_force_n;
                    for k in 0..nu {
                        gen[k] = optimal_force_n * pdata[*path].unit_generalized_force[k];
                    }
                }
                ActuatorKind::Coordinate { coord, optimal_force } => {
                    fr.force_per_control[j] = *optimal_force;
                    gen[*coord] = *optimal_force;
                }
                ActuatorKind::Body { force, optimal_force } => {
                    fr.force_per_control[j] = *optimal_force;
                    if let Some(l) = BodyLoad::of(&model.forces[force.idx()].kind, *optimal_force, tree, &kin) {
                        l.add_generalized(tree, &kin, &mut gen);
                    }
                }
            }
            for r in 0..m {
                let row = &fr.p_free[r * nu..(r + 1) * nu];
                fr.a[j * m + r] = row.iter().zip(&gen).map(|(p, g)| p * g).sum();
            }
        }
        // With kinematic constraints, the targets (splined independently per coordinate) can be
        // slightly inconsistent with them: no actuation reaches the part of b outside the range
        // of A. Project it out and report its size instead of calling the frame infeasible.
        if !model.constraints.is_empty() {
            fr.target_inconsistency = project_onto_range(&fr.a, m, n, &mut fr.b);
        }
        out.push(fr);
    }
    Ok(out)
}

/// Relative singular-value cutoff below which a direction of `A` counts as unreachable.
///
/// With a closed chain (the thoracoscapular AC joint) `A` is rank deficient: measured over the
/// 401 frames of the thorax-locked flexion, the three constrained directions have singular
/// values <= 1e-14 of the largest, while the smallest reachable one goes down to 6.5e-7 (a
/// scapula direction only weak muscles reach). 1e-10 separates the two by four decades either way;
/// the target part removed along the unreachable directions is then <= 7e-9 rad/s^2 (the splined
/// targets are consistent with the constraint) and is reported per frame.
pub const UNREACHABLE_RELATIVE_SINGULAR_VALUE: f64 = 1e-10;

/// Replaces `b` by its projection onto the column space of `A` (m x n, column-major), ignoring
/// directions with singular values below [`UNREACHABLE_RELATIVE_SINGULAR_VALUE`] times the
/// largest; returns the largest removed component.
pub fn project_onto_range(a: &[f64], m: usize, n: usize, b: &mut [f64]) -> f64 {
    RangeProjector::new(a, m, n).project(b, &mut ProjectorWork::new(m))
}

/// The projection of [`project_onto_range`] for one fixed `A`, built once (QR + SVD) and applied
/// to many right-hand sides `b` (a design study re-solves the same frame for every design);
/// [`project_onto_range`] is the one-shot form.
#[derive(Clone, Debug)]
pub struct RangeProjector {
    /// The reachable left singular vectors of `A` (m x k), in the SVD's order.
    basis: nalgebra::DMatrix<f64>,
}

/// Per-thread buffers of [`RangeProjector::project`] (m each), so projecting allocates nothing.
#[derive(Clone, Debug)]
pub struct ProjectorWork {
    bv: nalgebra::DVector<f64>,
    proj: nalgebra::DVector<f64>,
}

impl ProjectorWork {
    /// Buffers for `m` free coordinates.
    pub fn new(m: usize) -> ProjectorWork {
        ProjectorWork { bv: nalgebra::DVector::zeros(m), proj: nalgebra::DVector::zeros(m) }
    }
}

impl RangeProjector {
    /// Factors `A` (m x n, column-major) once.
    pub fn new(a: &[f64], m: usize, n: usize) -> RangeProjector {
        let svd = if n > m {
            let at = nalgebra::DMatrix::from_fn(n, m, |i, j| a[i * m + j]);
            at.qr().r().transpose().svd(true, false)
        } else {
            nalgebra::DMatrix::from_column_slice(m, n, a).svd(true, false)
        };
        let u = svd.u.as_ref().expect("U requested");
        let tol = UNREACHABLE_RELATIVE_SINGULAR_VALUE * svd.singular_values.max().max(1e-300);
        let kept: Vec<usize> = svd.singular_values.iter().enumerate().filter(|(_, sv)| **sv > tol).map(|(i, _)| i).collect();
        RangeProjector { basis: nalgebra::DMatrix::from_fn(m, kept.len(), |r, k| u[(r, kept[k])]) }
    }

    /// Replaces `b` by its projection onto the range of `A`; returns the largest removed component.
    pub fn project(&self, b: &mut [f64], work: &mut ProjectorWork) -> f64 {
        work.bv.copy_from_slice(b);
        work.proj.fill(0.0);
        for col in self.basis.column_iter() {
            let d = col.dot(&work.bv);
            for (p, c) in work.proj.iter_mut().zip(col.iter()) {
                *p += c * d;
            }
        }
        let mut worst = 0.0f64;
        for (bi, pi) in b.iter_mut().zip(work.proj.iter()) {
            worst = worst.max((*bi - pi).abs());
            *bi = *pi;
        }
        worst
    }
}

/// Solves one frame: `x` is the warm start on entry and the controls on exit.
pub fn solve_frame(
    solver: &mut Solver,
    a: &[f64],
    b: &[f64],
    m: usize,
    lower: &[f64],
    upper: &[f64],
    exponent: f64,
    free: &[usize],
    model: &Model,
    valid: bool,
    x: &mut [f64],
) -> FrameStatus {
    solve_frame_factored(solver, a, b, m, lower, upper, exponent, free, model, valid, x, None)
}

/// [`solve_frame`] with `A`'s structural metric precomputed for these bounds (see
/// [`crate::so::solver::StructuralFactor`]); bit-identical results.
#[allow(clippy::too_many_arguments)]
pub fn solve_frame_factored(
    solver: &mut Solver,
    a: &[f64],
    b: &[f64],
    m: usize,
    lower: &[f64],
    upper: &[f64],
    exponent: f64,
    free: &[usize],
    model: &Model,
    valid: bool,
    x: &mut [f64],
    factor: Option<&std::sync::Arc<crate::so::solver::StructuralFactor>>,
) -> FrameStatus {
    let n = lower.len();
    let prob = Problem::new(a, m, n, b, lower, upper, exponent);
    let sol = if valid { Some(solver.solve_with_factor(&prob, x, factor)) } else { None };
    let status = match sol.map(|s| s.status) {
        Some(SolveStatus::Optimal) => FrameStatus::Solved,
        Some(SolveStatus::Infeasible) => {
            FrameStatus::Infeasible(free.iter().zip(solver.residual()).map(|(c, r)| (model.coordinates[*c].name.clone(), *r)).collect())
        }
        Some(SolveStatus::MaxIterations) => FrameStatus::NotConverged,
        Some(SolveStatus::InvalidInput) | None => FrameStatus::InvalidInput,
    };
    if status == FrameStatus::InvalidInput {
        x.iter_mut().for_each(|v| *v = 0.0);
    }
    status
}

/// Runs static optimization over every frame of `states` within the time range.
pub fn run_static_optimization(model: &Model, tree: &Tree, paths: &PathSet, states: &States, settings: &SoSettings) -> Result<SoResult, SoError> {
    let acts = actuators(model, paths, settings)?;
    let free = free_coordinates(model);
    let frames = build_frames(model, tree, paths, states, &acts, settings)?;
    let mut fs = FrameSolver::new(model, &acts, 0, settings.exponent);
    let mut res = SoResult {
        time: Vec::new(),
        names: acts.iter().map(|a| a.name.clone()).collect(),
        activation: Vec::new(),
        force: Vec::new(),
        status: Vec::new(),
        objective: Vec::new(),
        free_coords: free,
        bounds: acts.iter().map(|a| a.bounds).collect(),
        problems: Vec::new(),
        target_inconsistency: Vec::new(),
    };
    for fr in &frames {
        let status = fs.solve(fr, model);
        let x = fs.x();
        if settings.record_problems {
            res.problems.push((fr.a.clone(), fr.b.clone()));
        }
        res.target_inconsistency.push(fr.target_inconsistency);
        res.time.push(fr.time);
        res.objective.push(fs.effort());
        res.force.push(x.iter().zip(&fr.force_per_control).map(|(a, f)| a * f).collect());
        res.activation.push(x.to_vec());
        res.status.push(status);
    }
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_interval_records_first_last_and_multiples_of_the_absolute_row() {
        let time: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        // Rows 7 ..= 24: begin (7), every absolute multiple of 5 between, end (24).
        assert_eq!(recorded_rows(&time, Some((0.75, 2.45)), 5), vec![7, 10, 15, 20, 24]);
        assert_eq!(recorded_rows(&time, Some((0.75, 1.05)), 1), vec![7, 8, 9, 10]);
        assert_eq!(recorded_rows(&time, None, 10), vec![0, 10, 20, 29]);
    }
}
