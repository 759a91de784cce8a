//! The compiled simulator (immutable, shared) and its per-run buffers.
//!
//! State vector `y = [q, u, z]`: one q and one u per coordinate (model order; for ball and
//! free joints u is the angular velocity in the parent frame, so `q-dot = N(q) u`, as in
//! Simbody with Euler angles), then each muscle's states (`activation`, `fiber_length`).

use crate::controls::Controls;
use crate::error::SimError;
use crate::muscle::MuscleDynamics;
use nalgebra::DMatrix;
use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::force::{apply_state_force, GeneralizedForces};
use sinew_dynamics::inverse::{mass_matrix, mass_matrix_and_bias, solve_symmetric_in_place, DynamicsData};
use sinew_kinematics::mobilizer::MobilizerKind;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::Vec3;
use sinew_model::{CoordId, ForceId, ForceKind, Model, PathPointKind};

/// A muscle with its path and states.
#[derive(Clone, Debug)]
struct MuscleEntry {
    force: ForceId,
    path: usize,
    actuator: usize,
    z: usize,
    dynamics: MuscleDynamics,
}

/// A non-muscle actuator.
#[derive(Clone, Debug)]
enum OtherActuator {
    Coordinate {
        actuator: usize,
        coord: CoordId,
        optimal_force: f64,
    },
    Path {
        actuator: usize,
        path: usize,
        optimal_force_n: f64,
    },
    /// `PointActuator` or `TorqueActuator` (the force element holds the geometry).
    Body {
        actuator: usize,
        force: ForceId,
    },
}

/// A `ClutchedPathSpring`: its path, control and `stretch` state.
#[derive(Clone, Debug)]
struct ClutchEntry {
    force: ForceId,
    /// Compiled path (`usize::MAX` when the force applies nothing: no compiled path).
    path: usize,
    actuator: usize,
    z: usize,
}

/// Compiled model for simulation: immutable, `Send + Sync`, shared by runs.
#[derive(Clone, Debug)]
pub struct Simulator {
    /// The model.
    pub model: Model,
    /// Its multibody tree.
    pub tree: Tree,
    /// Its compiled paths.
    pub paths: PathSet,
    actuator_names: Vec<String>,
    muscles: Vec<MuscleEntry>,
    others: Vec<OtherActuator>,
    passive_paths: Vec<(ForceId, usize)>,
    state_forces: Vec<ForceId>,
    /// BushingForces and the index in z of their `dissipated_energy` state
    /// (`d/dt = sum c_i qdot_i^2` over the bushing's 6 coordinates, as OpenSim 4.6 reports it).
    bushings: Vec<(ForceId, usize)>,
    /// ClutchedPathSprings (their `stretch` z states after the bushings').
    clutches: Vec<ClutchEntry>,
    /// First mobility of each body-fixed XYZ rotation whose u is an angular velocity.
    rotation_blocks: Vec<usize>,
    constrained: bool,
    /// Speeds that are not locked, when locks are the only constraints (`None` otherwise):
    /// their accelerations solve `M_FF u-dot_F = (tau - C)_F` with locked accelerations 0.
    free_speeds: Option<Vec<usize>>,
    /// Prescribed (and not locked) coordinates.
    prescribed: Vec<usize>,
    nz: usize,
    names: Vec<String>,
    name_index: Vec<usize>,
    /// Per compiled path: whether it has a `MovingPathPoint` (always active, so always
    /// among the current points).
    path_moving: Vec<bool>,
}

/// Failure of one derivative evaluation (becomes part of a step report).
#[derive(Clone, Debug)]
pub struct EvalFailure {
    /// What failed, e.g. `muscle 'BIClong': activation is 0`.
    pub message: String,
}

/// Per-run buffers of a [`Simulator`], sized once.
#[derive(Clone, Debug)]
pub struct SimData {
    kin: KinematicsData,
    dyn_data: DynamicsData,
    system: ConstrainedSystem,
    path_data: Vec<PathData>,
    tau: Vec<f64>,
    bias: Vec<f64>,
    controls: Vec<f64>,
    /// Whether the open-loop controls in `controls` may be reused when an evaluation is at
    /// the same time (bitwise) as the last one (set by `run::simulate*`, whose `SimData` sees
    /// one `Controls` only; off by default, since a `SimData` may meet other controls).
    reuse_controls: bool,
    /// Time of the open-loop controls in `controls` (NaN: none).
    controls_time_s: f64,
    chol: DMatrix<f64>,
    chol_free: DMatrix<f64>,
    udot_free: Vec<f64>,
    udot: Vec<f64>,
    act_speed: Vec<f64>,
    mus_len: Vec<f64>,
    /// Path forces gathered per node (moment about the ground origin, force; ground frame),
    /// mapped to generalized forces once per evaluation.
    node_moment: Vec<Vec3>,
    node_force: Vec<Vec3>,
    /// The evaluated state with prescribed coordinates set (empty without them).
    y_prescribed: Vec<f64>,
    /// Known accelerations (locked: 0, prescribed: f''(t)).
    udot_known: Vec<f64>,
    /// Loads of the controls' external loads.
    applied: sinew_dynamics::inverse::AppliedLoads,
    /// Constraint projection buffers (sized once; empty without model constraints).
    proj: Projection,
}

/// Buffers of [`Simulator::project_constraints`].
#[derive(Clone, Debug)]
struct Projection {
    g: DMatrix<f64>,
    a: DMatrix<f64>,
    piv: sinew_model::math::pivoted::PivotedCholesky,
    err: Vec<f64>,
    lam: Vec<f64>,
    col: Vec<f64>,
    du: Vec<f64>,
    dq: Vec<f64>,
}

/// What one constraint projection did.
#[derive(Clone, Copy, Debug, Default)]
pub struct ProjectionReport {
    /// Largest position error before / after (m or rad).
    pub position_error_before: f64,
    /// Largest position error after.
    pub position_error_after: f64,
    /// Largest velocity error `|G u|` before (m/s or rad/s).
    pub velocity_error_before: f64,
    /// Largest velocity error after.
    pub velocity_error_after: f64,
    /// Newton iterations of the position projection.
    pub iterations: usize,
}

impl Simulator {
    /// Compiles a model. Forces without simulated dynamics and
    /// joints whose speeds are not handled are refused with the element's name.
    pub fn new(model: Model) -> Result<Self, SimError> {
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        let mut actuator_names = Vec::new();
        let mut muscles = Vec::new();
        let mut others = Vec::new();
        let mut passive_paths = Vec::new();
        let mut state_forces = Vec::new();
        let mut clutches: Vec<ClutchEntry> = Vec::new();
        let mut nz = 0usize;
        for (i, f) in model.forces.iter().enumerate() {
            let id = ForceId(i as u32);
            let path_of = |id: ForceId| paths.index_of(id);
            match &f.kind {
                ForceKind::Muscle { params, .. } => {
                    let dynamics = MuscleDynamics::new(&f.name, params)?;
                    let actuator = actuator_names.len();
                    actuator_names.push(f.name.clone());
                    if !f.applies_force {
                        // OpenSim keeps its states but applies no force; simulate as such.
                    }
                    let Some(path) = path_of(id) else {
                        // Disabled path forces have no compiled path.
                        let z = nz;
                        nz += dynamics.state_count();
                        muscles.push(MuscleEntry { force: id, path: usize::MAX, actuator, z, dynamics });
                        continue;
                    };
                    let z = nz;
                    nz += dynamics.state_count();
                    muscles.push(MuscleEntry { force: id, path, actuator, z, dynamics });
                }
                ForceKind::CoordinateActuator { coord, optimal_force, .. } => {
                    let actuator = actuator_names.len();
                    actuator_names.push(f.name.clone());
                    if f.applies_force {
                        others.push(OtherActuator::Coordinate { actuator, coord: *coord, optimal_force: *optimal_force });
                    }
                }
                ForceKind::PathActuator { optimal_force_n, .. } => {
                    let actuator = actuator_names.len();
                    actuator_names.push(f.name.clone());
                    if let (true, Some(path)) = (f.applies_force, path_of(id)) {
                        others.push(OtherActuator::Path { actuator, path, optimal_force_n: *optimal_force_n });
                    }
                }
                ForceKind::PointActuator(_) | ForceKind::TorqueActuator(_) => {
                    let actuator = actuator_names.len();
                    actuator_names.push(f.name.clone());
                    if f.applies_force {
                        others.push(OtherActuator::Body { actuator, force: id });
                    }
                }
                ForceKind::ClutchedPathSpring { .. } => {
                    let actuator = actuator_names.len();
                    actuator_names.push(f.name.clone());
                    let path = if f.applies_force { path_of(id).unwrap_or(usize::MAX) } else { usize::MAX };
                    clutches.push(ClutchEntry { force: id, path, actuator, z: 0 });
                }
                ForceKind::PathSpring { .. } | ForceKind::Ligament { .. } => {
                    if let (true, Some(path)) = (f.applies_force, path_of(id)) {
                        passive_paths.push((id, path));
                    }
                }
                k if k.is_state_force() => {
                    if f.applies_force {
                        state_forces.push(id);
                    }
                }
                _ => {
                    if f.applies_force {
                        return Err(SimError::UnsupportedForce { force: f.name.clone(), type_name: f.type_name.clone(), message: "not simulated yet".into() });
                    }
                }
            }
        }
        // BushingForce's dissipated energy (one z each, after the muscles' states).
        let mut bushings = Vec::new();
        for (i, f) in model.forces.iter().enumerate() {
            if matches!(f.kind, ForceKind::Bushing(_)) {
                bushings.push((ForceId(i as u32), nz));
                nz += 1;
            }
        }
        // ClutchedPathSpring stretch (one z each, after the bushings').
        for c in &mut clutches {
            c.z = nz;
            nz += 1;
        }
        // Prescribed coordinates (not locked): q = f(t), u = f'(t), u-dot = f''(t), as Simbody
        // prescribes them on every state it evaluates.
        let prescribed: Vec<usize> =
            model.coordinates.iter().enumerate().filter(|(_, c)| c.prescribed_function.is_some() && !c.locked).map(|(i, _)| i).collect();
        let mut rotation_blocks = Vec::new();
        for m in &tree.mobilizers {
            match m.kind {
                MobilizerKind::Ball | MobilizerKind::Free | MobilizerKind::Ellipsoid { .. } => rotation_blocks.push(m.first_mobility),
                _ => {}
            }
        }
        let known = |c: &sinew_model::Coordinate| c.locked || c.prescribed_function.is_some();
        let constrained = !model.constraints.is_empty() || model.coordinates.iter().any(known);
        let free_speeds = (constrained && model.constraints.is_empty())
            .then(|| model.coordinates.iter().enumerate().filter(|(_, c)| !known(c)).map(|(i, _)| i).collect::<Vec<_>>());
        // State names in OpenSim's order: coordinates (value, speed), then force states.
        let nq = model.coordinates.len();
        let mut names = Vec::new();
        let mut name_index = Vec::new();
        for (i, c) in model.coordinates.iter().enumerate() {
            let joint = &model.joints[c.joint.idx()].name;
            names.push(format!("/jointset/{joint}/{}/value", c.name));
            name_index.push(i);
            names.push(format!("/jointset/{joint}/{}/speed", c.name));
            name_index.push(nq + i);
        }
        for m in &muscles {
            for (k, s) in m.dynamics.state_names().iter().enumerate() {
                names.push(format!("/forceset/{}/{s}", model.forces[m.force.idx()].name));
                name_index.push(2 * nq + m.z + k);
            }
        }
        for &(id, z) in &bushings {
            names.push(format!("/forceset/{}/dissipated_energy", model.forces[id.idx()].name));
            name_index.push(2 * nq + z);
        }
        for c in &clutches {
            names.push(format!("/forceset/{}/stretch", model.forces[c.force.idx()].name));
            name_index.push(2 * nq + c.z);
        }
        let path_moving = paths.paths.iter().map(|cp| cp.points.iter().any(|p| matches!(p.kind, PathPointKind::Moving { .. }))).collect();
        Ok(Simulator {
            path_moving,
            model,
            tree,
            paths,
            actuator_names,
            muscles,
            others,
            passive_paths,
            state_forces,
            bushings,
            clutches,
            rotation_blocks,
            constrained,
            free_speeds,
            prescribed,
            nz,
            names,
            name_index,
        })
    }

    /// Number of coordinates (= speeds).
    pub fn nq(&self) -> usize {
        self.model.coordinates.len()
    }

    /// Length of the state vector `[q, u, z]`.
    pub fn ny(&self) -> usize {
        2 * self.nq() + self.nz
    }

    /// Number of auxiliary (muscle) states.
    pub fn nz(&self) -> usize {
        self.nz
    }

    /// Actuator names, in the order controls are indexed.
    pub fn actuator_names(&self) -> &[String] {
        &self.actuator_names
    }

    /// State variable names as OpenSim writes them (`/jointset/<joint>/<coord>/value`, ...,
    /// `/forceset/<muscle>/activation`), in OpenSim's order.
    pub fn state_names(&self) -> &[String] {
        &self.names
    }

    /// Index into `y` of each entry of [`Self::state_names`].
    pub fn state_name_index(&self) -> &[usize] {
        &self.name_index
    }

    /// Name of the state at index `i` of `y`.
    pub fn state_name_of(&self, i: usize) -> &str {
        self.name_index.iter().position(|&k| k == i).map(|p| self.names[p].as_str()).unwrap_or("?")
    }

    /// Maximum fibre speed `l_o v_max` (m/s) of actuator `i` if it is a muscle.
    pub fn actuator_max_speed_mps(&self, i: usize) -> Option<f64> {
        let m = self.muscles.iter().find(|m| m.actuator == i)?;
        match &self.model.forces[m.force.idx()].kind {
            ForceKind::Muscle { params, .. } => Some(params.optimal_fiber_length_m * params.max_contraction_velocity),
            _ => None,
        }
    }

    /// Zero controls for this simulator.
    pub fn zero_controls(&self) -> Controls {
        Controls::zero(self.actuator_names.len())
    }

    /// Per-run buffers.
    pub fn data(&self) -> SimData {
        let nu = self.tree.nu;
        SimData {
            kin: KinematicsData::new(&self.tree),
            dyn_data: DynamicsData::new(&self.tree),
            system: ConstrainedSystem::new(&self.model, &self.tree),
            path_data: self.paths.paths.iter().map(|p| PathData::new(p, nu)).collect(),
            tau: vec![0.0; nu],
            bias: vec![0.0; nu],
            controls: vec![0.0; self.actuator_names.len()],
            reuse_controls: false,
            controls_time_s: f64::NAN,
            chol: DMatrix::zeros(nu, nu),
            chol_free: {
                let nf = self.free_speeds.as_ref().map_or(0, |f| f.len());
                DMatrix::zeros(nf, nf)
            },
            udot_free: vec![0.0; self.free_speeds.as_ref().map_or(0, |f| f.len())],
            udot: vec![0.0; nu],
            act_speed: vec![f64::NAN; self.actuator_names.len()],
            mus_len: vec![0.0; self.muscles.len()],
            node_moment: vec![Vec3::zeros(); self.tree.node_count()],
            node_force: vec![Vec3::zeros(); self.tree.node_count()],
            y_prescribed: if self.prescribed.is_empty() { Vec::new() } else { vec![0.0; self.ny()] },
            udot_known: vec![0.0; nu],
            applied: sinew_dynamics::inverse::AppliedLoads::new(&self.tree),
            proj: {
                let nc: usize = self.model.constraints.iter().map(|c| c.equation_count()).sum();
                Projection {
                    g: DMatrix::zeros(nc, nu),
                    a: DMatrix::zeros(nc, nc),
                    piv: sinew_model::math::pivoted::PivotedCholesky::new(nc),
                    err: vec![0.0; nc],
                    lam: vec![0.0; nc],
                    col: vec![0.0; nu],
                    du: vec![0.0; nu],
                    dq: vec![0.0; nu],
                }
            },
        }
    }

    /// Lets `data` reuse its open-loop control values when an evaluation is at the same
    /// time as the previous one. Only for a `SimData` that is evaluated with one `Controls`
    /// (as `run::simulate` does); off by default.
    pub fn reuse_controls_at_equal_times(&self, data: &mut SimData) {
        data.reuse_controls = true;
        data.controls_time_s = f64::NAN;
    }

    /// Whether the model has constraints of its own (`<ConstraintSet>`, not only locks).
    pub fn has_model_constraints(&self) -> bool {
        !self.model.constraints.is_empty()
    }

    /// Largest position error of the model's constraints at `y` (m or rad; 0 without them).
    pub fn constraint_position_error(&self, data: &mut SimData, y: &[f64]) -> f64 {
        let nq = self.nq();
        if data.proj.err.is_empty() {
            return 0.0;
        }
        data.kin.update_positions(&self.tree, &y[..nq]);
        sinew_kinematics::constraints::constraint_position_errors(&self.model, &self.tree, &data.kin, &y[..nq], &mut data.proj.err);
        data.proj.err.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// Projects `y` onto the model's constraint manifold as Simbody's `project` does after an
    /// accepted step: positions by least-squares Newton steps `du = -G^T (G G^T)^-1 err`,
    /// `dq = N(q) du` (locked and prescribed coordinates held), until the RMS position error is
    /// at most `1e-3 tol` (at most 10 iterations; `tol` is the integrator accuracy, Simbody's
    /// default constraint tolerance), then speeds by `u -= G^T (G G^T)^-1 G u`. Nothing is
    /// done when the RMS error is already below `1e-3 tol`. Allocation-free; redundant
    /// constraints go through a pivoted factor. Err if the error grows (a singular pose).
    pub fn project_constraints(&self, data: &mut SimData, y: &mut [f64], tol: f64) -> Result<ProjectionReport, EvalFailure> {
        let nq = self.nq();
        let nc = data.proj.err.len();
        let mut rep = ProjectionReport::default();
        if nc == 0 {
            return Ok(rep);
        }
        let target = 1e-3 * tol;
        let rms = |e: &[f64]| (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
        let known = |i: usize| self.model.coordinates[i].locked || self.model.coordinates[i].prescribed_function.is_some();
        for it in 0..=10 {
            let (q, _) = y.split_at_mut(nq);
            data.kin.update_positions(&self.tree, q);
            sinew_kinematics::constraints::constraint_position_errors(&self.model, &self.tree, &data.kin, q, &mut data.proj.err);
            let e_max = data.proj.err.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if !e_max.is_finite() {
                return Err(EvalFailure { message: "constraint position errors are not finite".into() });
            }
            if it == 0 {
                rep.position_error_before = e_max;
            }
            rep.position_error_after = e_max;
            if rms(&data.proj.err) <= target {
                break;
            }
            if it == 10 {
                return Err(EvalFailure { message: format!("constraint projection did not converge (largest error {e_max:e})") });
            }
            rep.iterations += 1;
            self.projection_step(data, q, known);
            // du = -G^T lam, dq = N(q) du.
            let p = &mut data.proj;
            for j in 0..self.tree.nu {
                let mut v = 0.0;
                for r in 0..nc {
                    v += p.g[(r, j)] * p.lam[r];
                }
                p.du[j] = -v;
            }
            self.map_n(q, &p.du, &mut p.dq);
            for j in 0..nq {
                q[j] += p.dq[j];
            }
        }
        // Speeds: remove G u (the model's constraints are homogeneous in u).
        let (q, rest) = y.split_at_mut(nq);
        let u = &mut rest[..nq];
        data.kin.update_positions(&self.tree, q);
        sinew_kinematics::constraints::constraint_jacobian_with(&self.model, &self.tree, &data.kin, q, &mut data.proj.g, &mut data.proj.col);
        let p = &mut data.proj;
        for j in 0..nq {
            if known(j) {
                for r in 0..nc {
                    p.g[(r, j)] = 0.0;
                }
            }
        }
        for r in 0..nc {
            let mut v = 0.0;
            for j in 0..nq {
                v += p.g[(r, j)] * u[j];
            }
            p.err[r] = v;
        }
        rep.velocity_error_before = p.err.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if rms(&p.err) > target {
            gram(&p.g, &mut p.a);
            p.piv.factor(&p.a, 1e-12);
            p.lam.copy_from_slice(&p.err);
            p.piv.solve(&mut p.lam);
            for j in 0..nq {
                let mut v = 0.0;
                for r in 0..nc {
                    v += p.g[(r, j)] * p.lam[r];
                }
                u[j] -= v;
            }
            for r in 0..nc {
                let mut v = 0.0;
                for j in 0..nq {
                    v += p.g[(r, j)] * u[j];
                }
                p.err[r] = v;
            }
        }
        rep.velocity_error_after = p.err.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Ok(rep)
    }

    /// `lam = (G G^T)^-1 err` at `q` (G with the known coordinates' columns zeroed).
    fn projection_step(&self, data: &mut SimData, q: &[f64], known: impl Fn(usize) -> bool) {
        let nc = data.proj.err.len();
        sinew_kinematics::constraints::constraint_jacobian_with(&self.model, &self.tree, &data.kin, q, &mut data.proj.g, &mut data.proj.col);
        let p = &mut data.proj;
        for j in 0..q.len() {
            if known(j) {
                for r in 0..nc {
                    p.g[(r, j)] = 0.0;
                }
            }
        }
        gram(&p.g, &mut p.a);
        p.piv.factor(&p.a, 1e-12);
        p.lam.copy_from_slice(&p.err);
        p.piv.solve(&mut p.lam);
    }

    /// `dq = N(q) du` (the q-dot of speeds `du`).
    fn map_n(&self, q: &[f64], du: &[f64], dq: &mut [f64]) {
        dq.copy_from_slice(du);
        for &k in &self.rotation_blocks {
            let (sa, ca) = q[k].sin_cos();
            let (sb, cb) = q[k + 1].sin_cos();
            let (w1, w2) = (du[k + 1], du[k + 2]);
            let cdot = (-sa * w1 + ca * w2) / cb;
            dq[k] = du[k] - sb * cdot;
            dq[k + 1] = ca * w1 + sa * w2;
            dq[k + 2] = cdot;
        }
    }

    /// The model's default state: default coordinate values and speeds (locked coordinates
    /// at rest), muscles at their default activation and optimal fibre length.
    pub fn default_state(&self) -> Vec<f64> {
        let nq = self.nq();
        let mut y = vec![0.0; self.ny()];
        for (i, c) in self.model.coordinates.iter().enumerate() {
            y[i] = c.default_value;
            y[nq + i] = if c.locked { 0.0 } else { c.default_speed };
        }
        for m in &self.muscles {
            m.dynamics.default_state(&mut y[2 * nq + m.z..]);
        }
        for c in &self.clutches {
            if let ForceKind::ClutchedPathSpring { params, .. } = &self.model.forces[c.force.idx()].kind {
                y[2 * nq + c.z] = params.initial_stretch_m;
            }
        }
        y
    }

    /// Sets every muscle's fibre length to equilibrium with its tendon at the state's pose,
    /// speeds and activation (OpenSim's `Model::equilibrateMuscles`; the MTU lengthening speed
    /// enters Thelen2003 muscles' equilibrium, [`MuscleDynamics::equilibrate_moving`]).
    pub fn equilibrate_muscles(&self, data: &mut SimData, t_s: f64, y: &mut [f64]) -> Result<(), SimError> {
        let nq = self.nq();
        let (q, rest) = y.split_at_mut(nq);
        let (u, z) = rest.split_at_mut(nq);
        data.kin.update_positions(&self.tree, q);
        let moving = u.iter().any(|v| *v != 0.0);
        if moving {
            data.kin.update_velocities(&self.tree, u);
        }
        for m in &self.muscles {
            if m.path == usize::MAX {
                continue;
            }
            let pd = &mut data.path_data[m.path];
            pd.compute_geometry(&self.model, &self.paths.paths[m.path], &data.kin, q);
            let speed = if moving {
                pd.compute_speed(&self.model, &self.paths.paths[m.path], &data.kin, q, u);
                pd.lengthening_speed_mps
            } else {
                0.0
            };
            m.dynamics.equilibrate_moving(&mut z[m.z..m.z + m.dynamics.state_count()], pd.length_m, speed).map_err(|message| SimError::Equilibrium {
                muscle: self.model.forces[m.force.idx()].name.clone(),
                time_s: t_s,
                message,
            })?;
        }
        Ok(())
    }

    /// State derivative `ydot = f(t, y)` with controls `controls`: forces of the state
    /// elements, actuators and muscles, gravity, the model's constraints and locks.
    /// Allocation-free for models without constraints or locked coordinates.
    pub fn derivatives(&self, data: &mut SimData, controls: &Controls, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), EvalFailure> {
        if self.prescribed.is_empty() {
            return self.derivatives_at(data, controls, t_s, y, ydot);
        }
        // Evaluate at the state with the prescribed coordinates set (buffer taken out of
        // `data` for the call and put back, so nothing allocates).
        let mut yp = std::mem::take(&mut data.y_prescribed);
        yp.copy_from_slice(y);
        self.prescribe(t_s, &mut yp);
        let r = self.derivatives_at(data, controls, t_s, &yp, ydot);
        data.y_prescribed = yp;
        r
    }

    /// Whether the model has prescribed coordinates.
    pub fn has_prescribed(&self) -> bool {
        !self.prescribed.is_empty()
    }

    /// Sets the prescribed coordinates' values and speeds in `y` to `f(t)` and `f'(t)`
    /// (Simbody's `prescribeQ` / `prescribeU`).
    pub fn prescribe(&self, t_s: f64, y: &mut [f64]) {
        let nq = self.nq();
        for &i in &self.prescribed {
            if let Some(f) = &self.model.coordinates[i].prescribed_function {
                let v = f.eval(t_s);
                y[i] = v.value;
                y[nq + i] = v.d1;
            }
        }
    }

    fn derivatives_at(&self, data: &mut SimData, controls: &Controls, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), EvalFailure> {
        let nq = self.nq();
        let (q, rest) = y.split_at(nq);
        let (u, z) = rest.split_at(nq);
        let (qdot, rest_dot) = ydot.split_at_mut(nq);
        let (udot, zdot) = rest_dot.split_at_mut(nq);
        data.kin.update_positions(&self.tree, q);
        data.kin.update_velocities(&self.tree, u);
        // Muscle path lengths (and speeds where a tendon law or a feedback law needs them).
        let feedback = !controls.feedback.is_empty();
        for (k, m) in self.muscles.iter().enumerate() {
            if m.path == usize::MAX {
                continue;
            }
            let pd = &mut data.path_data[m.path];
            let cp = &self.paths.paths[m.path];
            pd.compute_geometry(&self.model, cp, &data.kin, q);
            data.mus_len[k] = pd.length_m;
            if feedback || m.dynamics.needs_speed() {
                pd.compute_speed(&self.model, cp, &data.kin, q, u);
                data.act_speed[m.actuator] = pd.lengthening_speed_mps;
            }
        }
        // Open-loop controls depend on the time only: within a Runge-Kutta-Merson step two
        // stages share t0 + h/3, and the next step's first evaluation is at the last stage's
        // t0 + h (bit-identical reuse; feedback adds to them, so not with feedback).
        if !(data.reuse_controls && !feedback && data.controls_time_s.to_bits() == t_s.to_bits()) {
            controls.evaluate(t_s, &mut data.controls);
            data.controls_time_s = if feedback { f64::NAN } else { t_s };
        }
        if feedback {
            controls.add_feedback(&crate::controls::FeedbackInputs { time_s: t_s, q, u, lengthening_speed_mps: &data.act_speed }, &mut data.controls);
        }
        data.tau.iter_mut().for_each(|x| *x = 0.0);
        data.node_moment.iter_mut().for_each(|x| *x = Vec3::zeros());
        data.node_force.iter_mut().for_each(|x| *x = Vec3::zeros());
        {
            let mut sink = GeneralizedForces { tree: &self.tree, kin: &data.kin, tau: &mut data.tau };
            for &id in &self.state_forces {
                apply_state_force(&self.model, id, t_s, &self.tree, &data.kin, q, u, &mut sink);
            }
        }
        if !controls.external.is_empty() {
            data.applied.clear();
            for e in &controls.external {
                e.apply(t_s, &self.tree, &data.kin, &mut data.applied);
            }
            for (n, w) in data.applied.node_wrench.iter().enumerate() {
                data.node_moment[n] += w.m;
                data.node_force[n] += w.f;
            }
            for (t, m) in data.tau.iter_mut().zip(&data.applied.mobility) {
                *t += m;
            }
        }
        for a in &self.others {
            match *a {
                OtherActuator::Coordinate { actuator, coord, optimal_force } => data.tau[coord.idx()] += data.controls[actuator] * optimal_force,
                OtherActuator::Path { actuator, path, optimal_force_n } => {
                    let tension = data.controls[actuator] * optimal_force_n;
                    data.path_data[path].compute_geometry(&self.model, &self.paths.paths[path], &data.kin, q);
                    add_path_tension(self, data, path, q, tension);
                }
                OtherActuator::Body { actuator, force } => {
                    let c = data.controls[actuator];
                    match &self.model.forces[force.idx()].kind {
                        ForceKind::PointActuator(p) => {
                            let node = self.tree.node_of(p.body);
                            let (point, f) = p.load_in_ground(&data.kin.node_pose[node.idx()], c * p.optimal_force_n);
                            data.node_force[node.idx()] += f;
                            data.node_moment[node.idx()] += point.cross(&f);
                        }
                        ForceKind::TorqueActuator(ta) => {
                            let (na, nb) = (self.tree.node_of(ta.body_a), self.tree.node_of(ta.body_b));
                            let torque = ta.torque_in_ground(&data.kin.node_pose[na.idx()].rotation, c * ta.optimal_force_nm);
                            data.node_moment[na.idx()] += torque;
                            data.node_moment[nb.idx()] -= torque;
                        }
                        _ => {}
                    }
                }
            }
        }
        for &(id, path) in &self.passive_paths {
            let pd = &mut data.path_data[path];
            let cp = &self.paths.paths[path];
            pd.compute_geometry(&self.model, cp, &data.kin, q);
            pd.compute_speed(&self.model, cp, &data.kin, q, u);
            let tension =
                sinew_dynamics::force::ligament::path_tension(&self.model.forces[id.idx()].kind, pd.length_m, pd.lengthening_speed_mps).unwrap_or(0.0);
            add_path_tension(self, data, path, q, tension);
        }
        for (k, m) in self.muscles.iter().enumerate() {
            let ns = m.dynamics.state_count();
            let zs = &z[m.z..m.z + ns];
            let zd = &mut zdot[m.z..m.z + ns];
            // OpenSim: a muscle that applies no force has zero state derivatives.
            if !self.model.forces[m.force.idx()].applies_force || m.path == usize::MAX {
                zd.iter_mut().for_each(|v| *v = 0.0);
                continue;
            }
            let excitation = data.controls[m.actuator];
            let speed = if m.dynamics.needs_speed() { data.act_speed[m.actuator] } else { 0.0 };
            let length = data.mus_len[k];
            let tension = m
                .dynamics
                .evaluate(zs, length, speed, excitation, zd)
                .map_err(|msg| EvalFailure { message: format!("muscle '{}': {msg}", self.model.forces[m.force.idx()].name) })?;
            add_path_tension(self, data, m.path, q, tension);
        }
        // ClutchedPathSprings: tension from the stretch state, the clamped clutch control and
        // the path's lengthening speed; the stretch follows the path while engaged, else
        // relaxes (OpenSim 4.6's law, `sinew_model::model::clutched_path_spring`). Disabled
        // springs keep their state with a zero derivative.
        for c in &self.clutches {
            let ForceKind::ClutchedPathSpring { params, .. } = &self.model.forces[c.force.idx()].kind else { continue };
            if c.path == usize::MAX {
                zdot[c.z] = 0.0;
                continue;
            }
            let pd = &mut data.path_data[c.path];
            let cp = &self.paths.paths[c.path];
            pd.compute_geometry(&self.model, cp, &data.kin, q);
            pd.compute_speed(&self.model, cp, &data.kin, q, u);
            let (stretch, control, speed) = (z[c.z], data.controls[c.actuator], pd.lengthening_speed_mps);
            zdot[c.z] = params.stretch_rate_mps(stretch, control, speed);
            add_path_tension(self, data, c.path, q, params.tension_n(stretch, control, speed));
        }
        // Dissipated energy of the bushings: the damping power sum c_i qdot_i^2 over the
        // bushing's 6 coordinates (OpenSim 4.6's column; Simbody's LinearBushing doubles it).
        for &(id, zi) in &self.bushings {
            let f = &self.model.forces[id.idx()];
            zdot[zi] = match &f.kind {
                ForceKind::Bushing(p) if f.applies_force => {
                    let (_, _, theta_dot, delta_dot) = sinew_dynamics::force::bushing::deflection(p, &self.tree, &data.kin);
                    let c_rot = p.rotational_damping.component_mul(&theta_dot).dot(&theta_dot);
                    let c_tr = p.translational_damping.component_mul(&delta_dot).dot(&delta_dot);
                    c_rot + c_tr
                }
                _ => 0.0,
            };
        }
        // Path forces gathered per node: one pass down the tree (mobilizer i moves node i + 1;
        // parents come first) gives every mobility the spatial force of its subtree.
        for (mi, m) in self.tree.mobilizers.iter().enumerate().rev() {
            let child = mi + 1;
            let (mo, fo) = (data.node_moment[child], data.node_force[child]);
            for k in m.first_mobility..m.first_mobility + m.dof {
                data.tau[k] += data.kin.twist_w[k].dot(&mo) + data.kin.twist_v0[k].dot(&fo);
            }
            let parent = m.parent.idx();
            data.node_moment[parent] += mo;
            data.node_force[parent] += fo;
        }
        // Accelerations.
        if let Some(free) = &self.free_speeds {
            // Locked and prescribed coordinates only: their accelerations are known (0, f''(t))
            // and the free block of the equations of motion gives the rest,
            // M_FF u-dot_F = (tau - C)_F - M_FK u-dot_K (allocation-free, no multipliers).
            mass_matrix_and_bias(&self.tree, &data.kin, q, u, &mut data.dyn_data, &mut data.bias);
            data.udot_known.iter_mut().for_each(|v| *v = 0.0);
            for &k in &self.prescribed {
                if let Some(f) = &self.model.coordinates[k].prescribed_function {
                    data.udot_known[k] = f.eval(t_s).d2;
                }
            }
            for (i, &fi) in free.iter().enumerate() {
                let mut known_force = 0.0;
                for &k in &self.prescribed {
                    known_force += data.dyn_data.mass[(fi, k)] * data.udot_known[k];
                }
                data.udot_free[i] = data.tau[fi] - data.bias[fi] - known_force;
                for (j, &fj) in free.iter().enumerate() {
                    data.chol_free[(i, j)] = data.dyn_data.mass[(fi, fj)];
                }
            }
            if !solve_symmetric_in_place(&mut data.chol_free, &mut data.udot_free) {
                return Err(EvalFailure { message: "mass matrix of the unlocked coordinates is not positive definite".into() });
            }
            udot.copy_from_slice(&data.udot_known);
            for (i, &fi) in free.iter().enumerate() {
                udot[fi] = data.udot_free[i];
            }
        } else if self.constrained {
            if !data.system.update(&self.model, &self.tree, &data.kin, q, u, t_s, &mut data.dyn_data) {
                return Err(EvalFailure { message: "singular mass matrix".into() });
            }
            data.system.accelerations(&data.tau, udot);
        } else {
            mass_matrix_and_bias(&self.tree, &data.kin, q, u, &mut data.dyn_data, &mut data.bias);
            for i in 0..nq {
                data.udot[i] = data.tau[i] - data.bias[i];
            }
            data.chol.copy_from(&data.dyn_data.mass);
            if !solve_symmetric_in_place(&mut data.chol, &mut data.udot) {
                return Err(EvalFailure { message: "mass matrix is not positive definite".into() });
            }
            udot.copy_from_slice(&data.udot);
        }
        // q-dot = N(q) u.
        qdot.copy_from_slice(u);
        for &k in &self.rotation_blocks {
            let (sa, ca) = q[k].sin_cos();
            let (sb, cb) = q[k + 1].sin_cos();
            let (w0, w1, w2) = (u[k], u[k + 1], u[k + 2]);
            // w = [ex, Rx(a) ey, Rx(a) Ry(b) ez] q-dot for body-fixed X-Y-Z angles.
            let bdot = ca * w1 + sa * w2;
            let cdot = (-sa * w1 + ca * w2) / cb;
            qdot[k] = w0 - sb * cdot;
            qdot[k + 1] = bdot;
            qdot[k + 2] = cdot;
        }
        if let Some(i) = ydot.iter().position(|v| !v.is_finite()) {
            return Err(EvalFailure { message: format!("derivative of '{}' is not finite", self.state_name_of(i)) });
        }
        Ok(())
    }

    /// Number of muscles with states (the blocks of [`Self::muscle_state_jacobian`]).
    pub fn muscle_count(&self) -> usize {
        self.muscles.len()
    }

    /// Index in `y` of muscle `k`'s first state and its number of states (0 to 2).
    pub fn muscle_state_block(&self, k: usize) -> (usize, usize) {
        let m = &self.muscles[k];
        (2 * self.nq() + m.z, m.dynamics.state_count())
    }

    /// Per-muscle blocks of the state Jacobian `d z-dot_k / d z_k` (row-major 2x2, the first
    /// `ns x ns` entries used; 1/s) at state `y`, with path lengths, speeds and controls held
    /// at the values of the last [`Self::derivatives`] call, which must have been at `y` and
    /// given `ydot`. Each muscle's states drive only its own derivatives at fixed `q, u`, so
    /// these blocks are the whole `d z-dot / d z`. Forward differences of the muscle laws
    /// (no path evaluation); a muscle whose law fails at the perturbed state gets a zero block.
    ///
    /// `jzq` (`nz x nq`, row-major by muscle state) receives `d z-dot / d q`: the law's
    /// derivative with respect to the path length times `dL/dq` (the path's unit generalized
    /// force, negated; exact for coordinates whose speed is their q-dot).
    pub fn muscle_state_jacobian(&self, data: &mut SimData, y: &[f64], ydot: &[f64], jac: &mut [[f64; 4]], jzq: &mut [f64]) {
        let nq = self.nq();
        let z = &y[2 * nq..];
        let zdot = &ydot[2 * nq..];
        for (k, m) in self.muscles.iter().enumerate() {
            let ns = m.dynamics.state_count();
            jac[k] = [0.0; 4];
            if ns == 0 || m.path == usize::MAX || !self.model.forces[m.force.idx()].applies_force {
                continue;
            }
            let excitation = data.controls[m.actuator];
            let speed = if m.dynamics.needs_speed() { data.act_speed[m.actuator] } else { 0.0 };
            let length = data.mus_len[k];
            let mut zp = [0.0; 2];
            let mut fp = [0.0; 2];
            zp[..ns].copy_from_slice(&z[m.z..m.z + ns]);
            for i in 0..ns {
                jzq[(m.z + i) * nq..(m.z + i + 1) * nq].iter_mut().for_each(|v| *v = 0.0);
            }
            // d z-dot / d L, then along dL/dq.
            let dl = 1.5e-8 * length.abs().max(1e-2);
            if m.dynamics.evaluate(&zp[..ns], length + dl, speed, excitation, &mut fp[..ns]).is_ok() {
                let pd = &mut data.path_data[m.path];
                pd.compute_forces(&self.model, &self.tree, &self.paths.paths[m.path], &data.kin, &y[..nq]);
                for i in 0..ns {
                    let dzdl = (fp[i] - zdot[m.z + i]) / dl;
                    if !dzdl.is_finite() || dzdl == 0.0 {
                        continue;
                    }
                    for (j, g) in pd.unit_generalized_force.iter().enumerate().take(nq) {
                        jzq[(m.z + i) * nq + j] = -dzdl * g;
                    }
                }
            }
            for j in 0..ns {
                let v = zp[j];
                let dv = 1.5e-8 * v.abs().max(1e-2);
                zp[j] = v + dv;
                let ok = m.dynamics.evaluate(&zp[..ns], length, speed, excitation, &mut fp[..ns]).is_ok();
                zp[j] = v;
                for i in 0..ns {
                    let d = if ok { (fp[i] - zdot[m.z + i]) / dv } else { 0.0 };
                    jac[k][2 * i + j] = if d.is_finite() { d } else { 0.0 };
                }
            }
        }
    }

    /// Mechanical energy (J) of state `y`: kinetic `u^T M u / 2` plus gravitational
    /// potential `-sum m g . c` (body mass centres in ground, relative to the ground origin).
    pub fn mechanical_energy(&self, data: &mut SimData, y: &[f64]) -> f64 {
        let nq = self.nq();
        let (q, u) = (&y[..nq], &y[nq..2 * nq]);
        data.kin.update_positions(&self.tree, q);
        mass_matrix(&self.tree, &data.kin, q, &mut data.dyn_data);
        let m = &data.dyn_data.mass;
        let mut ke = 0.0;
        for i in 0..nq {
            for j in 0..nq {
                ke += 0.5 * u[i] * m[(i, j)] * u[j];
            }
        }
        let mut pe = 0.0;
        for n in 1..self.tree.node_count() {
            let nm = &self.tree.node_mass[n];
            if nm.mass_kg > 0.0 {
                let c = data.kin.node_pose[n].apply(&nm.com_m);
                pe -= nm.mass_kg * self.tree.gravity.dot(&c);
            }
        }
        ke + pe
    }
}

/// `a = G G^T` (rows of `g`).
fn gram(g: &DMatrix<f64>, a: &mut DMatrix<f64>) {
    let (nc, nu) = (g.nrows(), g.ncols());
    for i in 0..nc {
        for j in 0..=i {
            let mut v = 0.0;
            for k in 0..nu {
                v += g[(i, k)] * g[(j, k)];
            }
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
}

fn add_path_tension(sim: &Simulator, data: &mut SimData, path: usize, q: &[f64], tension: f64) {
    let pd = &mut data.path_data[path];
    let cp = &sim.paths.paths[path];
    // Geometry was computed for this q by the caller. A path with a moving point (its
    // coordinate gets a mobility force) goes through the path's unit generalized forces.
    // (Moving points are always active, so this is "a current point is moving".)
    if sim.path_moving[path] {
        pd.compute_forces(&sim.model, &sim.tree, cp, &data.kin, q);
        for (t, g) in data.tau.iter_mut().zip(&pd.unit_generalized_force) {
            *t += tension * g;
        }
        return;
    }
    // Each segment between points on different nodes pulls both ends towards each other
    // (the directions of the cached ground locations, applied at the points, as
    // `PathData::compute_forces`).
    for i in 0..pd.current.len().saturating_sub(1) {
        let (a, b) = (&pd.current[i], &pd.current[i + 1]);
        if a.node == b.node {
            continue;
        }
        let d = b.cached_ground - a.cached_ground;
        let n = d.norm();
        if !(n > 0.0) {
            continue;
        }
        let f = d * (tension / n);
        data.node_force[a.node.idx()] += f;
        data.node_moment[a.node.idx()] += a.in_ground.cross(&f);
        data.node_force[b.node.idx()] -= f;
        data.node_moment[b.node.idx()] -= b.in_ground.cross(&f);
    }
}

impl Simulator {
    /// The pre-4.0 label of state `i` of `y` (OpenSim 3.x states files, e.g. CMC's): `<coord>`,
    /// `<coord>_u`, `<muscle>.activation`, `<muscle>.fiber_length`.
    fn legacy_state_label(&self, i: usize) -> Option<String> {
        let nq = self.nq();
        if i < nq {
            return Some(self.model.coordinates[i].name.clone());
        }
        if i < 2 * nq {
            return Some(format!("{}_u", self.model.coordinates[i - nq].name));
        }
        let zi = i - 2 * nq;
        let m = self.muscles.iter().find(|m| zi >= m.z && zi < m.z + m.dynamics.state_count())?;
        Some(format!("{}.{}", self.model.forces[m.force.idx()].name, m.dynamics.state_names()[zi - m.z]))
    }

    /// The state in row `row` of a states table (`.sto` as OpenSim's ForwardTool writes and
    /// reads them: one column per state variable by its path; rotational values and speeds in
    /// degrees when the header says `inDegrees=yes`; pre-4.0 labels such as `knee_angle_r_u` and
    /// `soleus_r.activation` are accepted). Every state variable must have a column; a missing
    /// one is named.
    pub fn state_from_table(&self, table: &sinew_model::io::table::Table, row: usize, file: &str) -> Result<Vec<f64>, SimError> {
        if row >= table.time.len() {
            return Err(SimError::BadInput { file: file.to_string(), message: format!("no row {} (the table has {} rows)", row + 1, table.time.len()) });
        }
        let nq = self.nq();
        let mut y = vec![0.0; self.ny()];
        for (name, &i) in self.names.iter().zip(&self.name_index) {
            let Some(col) = table.column(name).or_else(|| self.legacy_state_label(i).and_then(|l| table.column(&l))) else {
                return Err(SimError::MissingStateColumn { file: file.to_string(), column: name.clone() });
            };
            let mut v = col[row];
            if !v.is_finite() {
                return Err(SimError::BadInput { file: file.to_string(), message: format!("row {}: column '{name}' is not finite", row + 1) });
            }
            if table.in_degrees && i < 2 * nq {
                let c = &self.model.coordinates[i % nq];
                if c.motion_type == sinew_model::MotionType::Rotational {
                    v = v.to_radians();
                }
            }
            y[i] = v;
        }
        Ok(y)
    }
}
