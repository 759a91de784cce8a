//! Hybrid inverse/forward dynamics (seed 003): every coordinate is either prescribed (splined
//! from a motion exactly as static optimization prepares it: `PreparedMotion`'s GCV quintic
//! spline for q and u, the derivative of the quintic spline through the u samples for the
//! target acceleration) or free (integrated).
//!
//! Two modes, chosen by the free set:
//! - **Recruitment** (some coordinate prescribed): per evaluation the constrained dynamics at
//!   (q, u) give `u-dot = u0 + P G x` (u0: known forces: gravity, velocity terms, passive and
//!   state forces, external loads, straps, exoskeleton actuators; G: the SO actuators' unit
//!   generalized forces); the rows of the prescribed coordinates must meet their targets
//!   (`A x = b`, SO's problem restricted to those rows, solved by SO's per-frame solver from the
//!   last evaluation's controls), and the free rows of the same `u-dot` are integrated. Muscles
//!   are SO's (rigid tendon, no activation state). With every coordinate prescribed the motion's
//!   rows are evaluated in order and the result is `sinew static-optimization`'s.
//! - **Forward** (every coordinate free): [`Simulator::derivatives`] with the model's muscle
//!   states and controls, plus the straps' and exoskeleton actuators' generalized forces
//!   through the projected inverse mass matrix. With nothing added it is `sinew forward`.
//!
//! Exoskeleton segments are bodies of the model (joined to ground or to each other); straps
//! ([`strap::Strap`]) tie them to human segments; exoskeleton torque actuators are driven by
//! [`controller::Controller`]s.

pub mod contact;
pub mod controller;
pub mod equivalent_force;
pub mod exo;
pub mod objectives;
pub mod ode;
pub mod reactions;
pub mod strap;

use crate::controls::Controls;
use crate::system::{SimData, Simulator};
use controller::{ControlLaw, Controller, ControllerInputs};
use ode::{Ode, OdeMethod, OdeSystem};
use sinew_analyses::applied_forces::BodyLoad;
use sinew_analyses::motion::assemble_couplers;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::solver::Solver;
use sinew_analyses::so::{actuators, free_coordinates, recorded_rows, solve_frame, Actuator, ActuatorKind, FrameStatus, SoError, SoSettings};
use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::inverse::{AppliedLoads, DynamicsData};
use sinew_kinematics::mobilizer::MobilizerKind;
use sinew_kinematics::path::PathData;
use sinew_kinematics::KinematicsData;
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::spatial::Vec3;
use strap::{Strap, StrapState};

/// Why a hybrid simulation cannot be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum HybridError {
    /// Static optimization's setup failed (muscle laws, splines, undriven coordinates).
    #[error("{0}")]
    So(#[from] SoError),
    /// The forward simulator refused the model.
    #[error("{0}")]
    Sim(#[from] crate::SimError),
    /// A free coordinate name is unknown or constrained.
    #[error("free coordinate '{name}': {message}")]
    FreeCoordinate {
        /// The name given.
        name: String,
        /// Why it cannot be free.
        message: String,
    },
    /// Bad settings (times, integrator).
    #[error("{0}")]
    Settings(String),
    /// The integration failed.
    #[error("integration failed: {0}")]
    Integration(String),
}

/// Muscle recruitment objective for the prescribed coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Recruitment {
    /// OpenSim's SO: `sum a_i^p` subject to the prescribed accelerations.
    OpenSimEffort,
    /// Seed 003: `sum (f_i / f_max,i)^p + w C^T C`, C the generalized residual force on each
    /// prescribed coordinate (N m or N), `w` in 1/(N m)^2. Exact for p = 2 (for other p the
    /// penalty is `w^(p/2) |C|^p`). Muscle variables are `f/f_max`, bounded by the active
    /// force-length-velocity factor; activations are reported.
    ForceRatioWithResidual {
        /// Residual weight w.
        weight: f64,
    },
}

/// What to simulate.
#[derive(Clone, Debug)]
pub struct HybridSpec {
    /// Free coordinate indices (the rest are prescribed by the motion).
    pub free: Vec<usize>,
    /// SO settings (exponent, reserves, external loads, muscle physiology).
    pub so: SoSettings,
    /// Recruitment objective.
    pub recruitment: Recruitment,
    /// Integrator.
    pub method: OdeMethod,
    /// Start and end time, s.
    pub t_initial_s: f64,
    /// End time, s.
    pub t_final_s: f64,
    /// Report every this many seconds from the start; None: at the motion's rows.
    pub report_interval_s: Option<f64>,
}

/// Time series of a hybrid run (one row per report time: the motion's rows in the window).
#[derive(Clone, Debug, Default)]
pub struct HybridResult {
    /// Times, s.
    pub time_s: Vec<f64>,
    /// Coordinates per time (model order, rad or m).
    pub q: Vec<Vec<f64>>,
    /// Speeds per time.
    pub u: Vec<Vec<f64>>,
    /// Recruited actuator names (recruitment mode) or the model's actuators (forward mode).
    pub actuator_names: Vec<String>,
    /// Activations (controls) per time.
    pub activation: Vec<Vec<f64>>,
    /// Seed 003's residual generalized force per time and prescribed coordinate (N m or N;
    /// empty unless `Recruitment::ForceRatioWithResidual`), and those coordinates.
    pub residual: Vec<Vec<f64>>,
    /// Coordinates of the residual columns.
    pub residual_coords: Vec<usize>,
    /// Recruitment status per time (Solved in forward mode).
    pub status: Vec<FrameStatus>,
    /// Strap names.
    pub strap_names: Vec<String>,
    /// Per time and strap: displacement and force.
    pub straps: Vec<Vec<StrapState>>,
    /// Controller names.
    pub controller_names: Vec<String>,
    /// Per time and controller: torque, N m.
    pub controller_torque_nm: Vec<Vec<f64>>,
    /// Per time and recruited actuator: its force (N, or N m for coordinate actuators), x times
    /// its force per unit control (recruitment mode; empty in forward mode).
    pub actuator_force_n: Vec<Vec<f64>>,
    /// Derivative evaluations.
    pub evaluations: usize,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Where the time went (recruitment mode).
    pub timing: Timing,
}

/// Wall-clock breakdown of a recruitment-mode run, s.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    /// Setup (actuators, target splines, buffers).
    pub setup_s: f64,
    /// Kinematics, muscle paths and the constrained system per evaluation.
    pub kinematics_s: f64,
    /// Known forces, external loads, straps, controllers and SO's columns `A`, `b`.
    pub problem_s: f64,
    /// SO's per-frame solver.
    pub solve_s: f64,
    /// The whole run.
    pub total_s: f64,
}

/// Shared evaluation of straps and controllers into a generalized force.
#[derive(Clone, Debug, Default)]
pub struct Device {
    /// Straps.
    pub straps: Vec<Strap>,
    /// Controllers on exoskeleton torque actuators.
    pub controllers: Vec<Controller>,
}

/// The last evaluation's device outputs.
#[derive(Clone, Debug, Default)]
struct DeviceOut {
    straps: Vec<StrapState>,
    torques: Vec<f64>,
}

impl Device {
    /// Straps and controllers into `tau`, except the assistance controllers: their torque
    /// depends on the recruitment of the same evaluation and is added by
    /// [`Recruiter::evaluate`] (in forward mode there is no recruited human torque: 0).
    fn apply(&self, tree: &sinew_kinematics::Tree, kin: &KinematicsData, q: &[f64], u: &[f64], tau: &mut [f64], out: &mut DeviceOut) {
        for (s, o) in self.straps.iter().zip(out.straps.iter_mut()) {
            *o = s.apply(tree, kin, tau);
        }
        for (c, o) in self.controllers.iter().zip(out.torques.iter_mut()) {
            if let ControlLaw::Assistance { .. } = c.law {
                *o = 0.0;
                continue;
            }
            let x = ControllerInputs { q, u, straps: &out.straps, human_tau_nm: &[] };
            *o = c.torque_nm(&x);
            c.apply(tree, kin, *o, tau);
        }
    }
}

fn rotation_blocks(tree: &sinew_kinematics::Tree) -> Vec<usize> {
    tree.mobilizers
        .iter()
        .filter(|m| matches!(m.kind, MobilizerKind::Ball | MobilizerKind::Free | MobilizerKind::Ellipsoid { .. }))
        .map(|m| m.first_mobility)
        .collect()
}

/// `q-dot = N(q) u` for body-fixed XYZ rotation blocks (as the simulator).
fn qdot_of(blocks: &[usize], q: &[f64], u: &[f64], qdot: &mut [f64]) {
    qdot.copy_from_slice(u);
    for &k in blocks {
        let (sa, ca) = q[k].sin_cos();
        let (sb, cb) = q[k + 1].sin_cos();
        let (w0, w1, w2) = (u[k], u[k + 1], u[k + 2]);
        let bdot = ca * w1 + sa * w2;
        let cdot = (-sa * w1 + ca * w2) / cb;
        qdot[k] = w0 - sb * cdot;
        qdot[k + 1] = bdot;
        qdot[k + 2] = cdot;
    }
}

/// SO's actuators for a hybrid run: SO's reserves (`reserve_optimal_force`) only on the
/// prescribed coordinates. A reserve on a free coordinate (e.g. an exoskeleton joint) would be
/// an unphysical torque the recruitment could use to move the free coordinates.
pub fn recruited_actuators(
    model: &sinew_model::Model,
    paths: &sinew_kinematics::path::PathSet,
    settings: &SoSettings,
    free: &[usize],
) -> Result<Vec<Actuator>, SoError> {
    let mut acts = actuators(model, paths, settings)?;
    acts.retain(|a| match a.kind {
        ActuatorKind::Coordinate { coord, .. } => !(free.contains(&coord) && a.name == format!("reserve_{}", model.coordinates[coord].name)),
        _ => true,
    });
    Ok(acts)
}

/// Recruitment-mode system: prescribed coordinates from the motion, free ones integrated.
pub struct Recruiter<'a> {
    hm: &'a HybridModel,
    motion: &'a PreparedMotion,
    /// Target spline (derivative = SO's target acceleration) per coordinate, None if constant.
    targets: Vec<Option<DataSpline>>,
    settings: &'a SoSettings,
    device: &'a Device,
    acts: Vec<Actuator>,
    /// Acceleration rows (prescribed, unconstrained coordinates).
    rows: Vec<usize>,
    free: Vec<usize>,
    blocks: Vec<usize>,
    recruitment: Recruitment,
    kin: KinematicsData,
    dd: DynamicsData,
    sys: ConstrainedSystem,
    pdata: Vec<PathData>,
    loads: AppliedLoads,
    q: Vec<f64>,
    u: Vec<f64>,
    qd: Vec<f64>,
    gen: Vec<f64>,
    gen_dev: Vec<f64>,
    udot0: Vec<f64>,
    /// Full-acceleration columns (nu per variable).
    cols: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    x: Vec<f64>,
    /// Force per unit variable (reported activations = x scaled back).
    per_var: Vec<f64>,
    fpa: Vec<f64>,
    solver: Solver,
    status: FrameStatus,
    dev_out: DeviceOut,
    assist: AssistBuffers,
    timing: Timing,
}

/// Buffers of the assistance fixed point (sized once; empty without assistance controllers).
struct AssistBuffers {
    /// Controller index of each assistance law.
    ids: Vec<usize>,
    /// Their torques, N m (kept between evaluations as the next start).
    tau: Vec<f64>,
    /// Per assistance law, the projected inverse's column of its actuated coordinate (nu each).
    cols: Vec<f64>,
    /// `b` without the assistance torques.
    b0: Vec<f64>,
    /// The laws' torques `clamp(fraction * tau_human)` of the current solution and a perturbed one.
    f: Vec<f64>,
    fp: Vec<f64>,
    /// Newton matrix `I - dF/dtau` (k x k, row-major) and step.
    jac: Vec<f64>,
    step: Vec<f64>,
    /// Recruited variables saved around the perturbed solves.
    x_save: Vec<f64>,
}

impl<'a> Recruiter<'a> {
    /// Compiles the recruitment problem for `free` coordinates.
    pub fn new(
        hm: &'a HybridModel,
        motion: &'a PreparedMotion,
        settings: &'a SoSettings,
        device: &'a Device,
        free: &[usize],
        recruitment: Recruitment,
    ) -> Result<Self, HybridError> {
        let (model, tree) = (&hm.model, &hm.tree);
        let acts = recruited_actuators(model, &hm.paths, settings, free)?;
        let nu = tree.nu;
        let mut is_free = vec![false; nu];
        for &c in free {
            is_free[c] = true;
        }
        let rows: Vec<usize> = free_coordinates(model).into_iter().filter(|c| !is_free[*c]).collect();
        drop(is_free);
        // Target splines: natural quintic through the u samples at the motion's times (SO's).
        let mut targets = Vec::with_capacity(nu);
        let states = motion.states(model);
        for c in 0..nu {
            let col: Vec<f64> = states.u.iter().map(|u| u[c]).collect();
            if col.iter().all(|v| *v == col[0]) {
                targets.push(None);
            } else {
                targets.push(Some(DataSpline::natural_quintic(&states.time, &col).map_err(|source| SoError::TargetSpline { speed: c, source })?));
            }
        }
        let (m, n0) = (rows.len(), acts.len());
        let extra = match recruitment {
            Recruitment::OpenSimEffort => 0,
            Recruitment::ForceRatioWithResidual { .. } => 2 * m,
        };
        let n = n0 + extra;
        let mut lower: Vec<f64> = acts.iter().map(|a| a.bounds[0]).collect();
        let mut upper: Vec<f64> = acts.iter().map(|a| a.bounds[1]).collect();
        lower.extend(std::iter::repeat_n(0.0, extra));
        upper.extend(std::iter::repeat_n(f64::INFINITY, extra));
        let blocks = rotation_blocks(tree);
        Ok(Recruiter {
            hm,
            motion,
            targets,
            settings,
            device,
            acts,
            rows,
            free: free.to_vec(),
            blocks,
            recruitment,
            kin: KinematicsData::new(tree),
            dd: DynamicsData::new(tree),
            sys: ConstrainedSystem::new(model, tree),
            pdata: hm.paths.paths.iter().map(|p| PathData::new(p, nu)).collect(),
            loads: AppliedLoads::new(tree),
            q: vec![0.0; nu],
            u: vec![0.0; nu],
            qd: vec![0.0; nu],
            gen: vec![0.0; nu],
            gen_dev: vec![0.0; nu],
            udot0: vec![0.0; nu],
            cols: vec![0.0; nu * n],
            a: vec![0.0; m * n],
            b: vec![0.0; m],
            lower,
            upper,
            x: vec![0.0; n],
            per_var: vec![0.0; n],
            fpa: vec![0.0; n0],
            solver: Solver::new(n, m),
            status: FrameStatus::Solved,
            dev_out: DeviceOut { straps: vec![StrapState::default(); device.straps.len()], torques: vec![0.0; device.controllers.len()] },
            assist: {
                let ids: Vec<usize> =
                    device.controllers.iter().enumerate().filter(|(_, c)| matches!(c.law, ControlLaw::Assistance { .. })).map(|(k, _)| k).collect();
                let k = ids.len();
                AssistBuffers {
                    tau: vec![0.0; k],
                    cols: vec![0.0; k * nu],
                    b0: vec![0.0; if k > 0 { m } else { 0 }],
                    f: vec![0.0; k],
                    fp: vec![0.0; k],
                    jac: vec![0.0; k * k],
                    step: vec![0.0; k],
                    x_save: vec![0.0; if k > 0 { n } else { 0 }],
                    ids,
                }
            },
            timing: Timing::default(),
        })
    }

    /// Coordinates of the last evaluation (prescribed from the motion, free from the state).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Speeds of the last evaluation.
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// Recruited actuator names.
    pub fn names(&self) -> Vec<String> {
        self.acts.iter().map(|a| a.name.clone()).collect()
    }

    /// The state `[q_free, u_free]` of the motion at time t.
    pub fn initial_state(&self, t_s: f64) -> Vec<f64> {
        let nf = self.free.len();
        let mut y = vec![0.0; 2 * nf];
        for (k, &c) in self.free.iter().enumerate() {
            y[k] = self.motion.coords[c].eval(t_s, 0);
            y[nf + k] = self.motion.coords[c].eval(t_s, 1);
        }
        y
    }

    /// Full q and u at t for the free state y (prescribed from the motion).
    fn assemble(&mut self, t_s: f64, y: &[f64]) {
        let nf = self.free.len();
        for (c, curve) in self.motion.coords.iter().enumerate() {
            self.q[c] = curve.eval(t_s, 0);
            self.u[c] = curve.eval(t_s, 1);
        }
        for (k, &c) in self.free.iter().enumerate() {
            self.q[c] = y[k];
            self.u[c] = y[nf + k];
        }
        assemble_couplers(&self.hm.model, &mut self.q, &mut self.u);
    }

    /// Residual generalized forces of the last evaluation (seed 003's C), one per prescribed row.
    pub fn residuals(&self, out: &mut Vec<f64>) {
        out.clear();
        if let Recruitment::ForceRatioWithResidual { weight } = self.recruitment {
            let n0 = self.acts.len();
            let s = 1.0 / weight.sqrt();
            for r in 0..self.rows.len() {
                out.push((self.x[n0 + 2 * r] - self.x[n0 + 2 * r + 1]) * s);
            }
        }
    }

    /// Activations of the last evaluation (one per recruited actuator).
    pub fn activations(&self, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = match self.recruitment {
                Recruitment::OpenSimEffort => self.x[j],
                Recruitment::ForceRatioWithResidual { .. } => {
                    if self.fpa[j] != 0.0 {
                        self.x[j] * self.per_var[j] / self.fpa[j]
                    } else {
                        0.0
                    }
                }
            };
        }
    }

    /// Evaluates at (t, y): recruitment, then the free accelerations into `ydot`.
    pub fn evaluate(&mut self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), String> {
        let clock = std::time::Instant::now();
        self.assemble(t_s, y);
        let (model, tree, paths) = (&self.hm.model, &self.hm.tree, &self.hm.paths);
        let nu = tree.nu;
        let (q, u) = (&self.q, &self.u);
        self.kin.update_positions(tree, q);
        self.kin.update_velocities(tree, u);
        for (pi, p) in paths.paths.iter().enumerate() {
            let d = &mut self.pdata[pi];
            d.compute_geometry(model, p, &self.kin, q);
            d.compute_speed(model, p, &self.kin, q, u);
            d.compute_forces(model, tree, p, &self.kin, q);
        }
        let valid = self.sys.update(model, tree, &self.kin, q, u, t_s, &mut self.dd);
        let t_kin = clock.elapsed().as_secs_f64();
        let gen = &mut self.gen;
        gen.iter_mut().for_each(|v| *v = 0.0);
        for (pi, fid) in paths.force.iter().enumerate() {
            let d = &self.pdata[pi];
            if let Some(tension) = sinew_dynamics::force::ligament::path_tension(&model.forces[fid.idx()].kind, d.length_m, d.lengthening_speed_mps) {
                for k in 0..nu {
                    gen[k] += tension * d.unit_generalized_force[k];
                }
            }
        }
        sinew_dynamics::force::apply_state_forces(
            model,
            t_s,
            tree,
            &self.kin,
            q,
            u,
            &mut sinew_dynamics::force::GeneralizedForces { tree, kin: &self.kin, tau: gen },
        );
        if let Some(el) = &self.settings.external_loads {
            self.loads.clear();
            el.apply(t_s, tree, &self.kin, &mut self.loads);
            for (n, w) in self.loads.node_wrench.iter().enumerate().skip(1) {
                if w.m != Vec3::zeros() || w.f != Vec3::zeros() {
                    self.kin.add_spatial_force(tree, sinew_kinematics::NodeId(n as u32), &w.m, &w.f, gen);
                }
            }
            for (g, m) in gen.iter_mut().zip(&self.loads.mobility) {
                *g += m;
            }
        }
        if !self.device.straps.is_empty() || !self.device.controllers.is_empty() {
            self.gen_dev.iter_mut().for_each(|v| *v = 0.0);
            self.device.apply(tree, &self.kin, q, u, &mut self.gen_dev, &mut self.dev_out);
            for (g, d) in gen.iter_mut().zip(&self.gen_dev) {
                *g += d;
            }
        }
        self.sys.accelerations(gen, &mut self.udot0);
        let m = self.rows.len();
        let n0 = self.acts.len();
        let force_ratio = matches!(self.recruitment, Recruitment::ForceRatioWithResidual { .. });
        for (j, a) in self.acts.iter().enumerate() {
            gen.iter_mut().for_each(|v| *v = 0.0);
            let per = match &a.kind {
                ActuatorKind::Muscle { path, law, max_isometric_force_n } => {
                    let d = &self.pdata[*path];
                    let fpa = if self.settings.use_muscle_physiology {
                        law.active_force_per_activation(d.length_m, d.lengthening_speed_mps)
                    } else {
                        *max_isometric_force_n
                    };
                    self.fpa[j] = fpa;
                    let per = if force_ratio { *max_isometric_force_n } else { fpa };
                    if force_ratio {
                        self.upper[j] = a.bounds[1] * fpa / max_isometric_force_n;
                        self.lower[j] = a.bounds[0] * fpa / max_isometric_force_n;
                    }
                    for k in 0..nu {
                        gen[k] = per * d.unit_generalized_force[k];
                    }
                    per
                }
                ActuatorKind::Path { path, optimal_force_n } => {
                    for k in 0..nu {
                        gen[k] = optimal_force_n * self.pdata[*path].unit_generalized_force[k];
                    }
                    self.fpa[j] = *optimal_force_n;
                    *optimal_force_n
                }
                ActuatorKind::Coordinate { coord, optimal_force } => {
                    gen[*coord] = *optimal_force;
                    self.fpa[j] = *optimal_force;
                    *optimal_force
                }
                ActuatorKind::Body { force, optimal_force } => {
                    if let Some(l) = BodyLoad::of(&model.forces[force.idx()].kind, *optimal_force, tree, &self.kin) {
                        l.add_generalized(tree, &self.kin, gen);
                    }
                    self.fpa[j] = *optimal_force;
                    *optimal_force
                }
            };
            self.per_var[j] = per;
            let col = &mut self.cols[j * nu..(j + 1) * nu];
            for (c, out) in col.iter_mut().enumerate() {
                *out = (0..nu).map(|k| self.sys.projected_inverse[(c, k)] * gen[k]).sum();
            }
        }
        if let Recruitment::ForceRatioWithResidual { weight } = self.recruitment {
            // Residual generalized forces +C and -C on each prescribed coordinate, scaled so
            // that the variable's square is w C^2.
            let s = 1.0 / weight.sqrt();
            for (r, &c) in self.rows.iter().enumerate() {
                for (sign, j) in [(1.0, n0 + 2 * r), (-1.0, n0 + 2 * r + 1)] {
                    self.per_var[j] = sign * s;
                    let col = &mut self.cols[j * nu..(j + 1) * nu];
                    for (i, out) in col.iter_mut().enumerate() {
                        *out = sign * s * self.sys.projected_inverse[(i, c)];
                    }
                }
            }
        }
        let n = self.x.len();
        for j in 0..n {
            for (r, &c) in self.rows.iter().enumerate() {
                self.a[j * m + r] = self.cols[j * nu + c];
            }
        }
        for (r, &c) in self.rows.iter().enumerate() {
            let target = self.targets[c].as_ref().map_or(0.0, |s| s.eval(t_s, 1));
            self.b[r] = target - self.udot0[c];
        }
        let t_problem = clock.elapsed().as_secs_f64();
        if self.assist.ids.is_empty() {
            if m > 0 {
                self.status =
                    solve_frame(&mut self.solver, &self.a, &self.b, m, &self.lower, &self.upper, self.settings.exponent, &self.rows, model, valid, &mut self.x);
            }
        } else {
            self.solve_with_assistance(valid);
        }
        let t_solve = clock.elapsed().as_secs_f64();
        self.timing.kinematics_s += t_kin;
        self.timing.problem_s += t_problem - t_kin;
        self.timing.solve_s += t_solve - t_problem;
        // Full accelerations and the human joint torques (for assistance controllers).
        let udot = &mut self.qd;
        udot.copy_from_slice(&self.udot0);
        for j in 0..n {
            let xj = self.x[j];
            if xj != 0.0 {
                for (o, cval) in udot.iter_mut().zip(&self.cols[j * nu..(j + 1) * nu]) {
                    *o += xj * cval;
                }
            }
        }
        for (k, &id) in self.assist.ids.iter().enumerate() {
            let tau = self.assist.tau[k];
            self.dev_out.torques[id] = tau;
            for (o, e) in udot.iter_mut().zip(&self.assist.cols[k * nu..(k + 1) * nu]) {
                *o += tau * e;
            }
        }
        let nf = self.free.len();
        for (k, &c) in self.free.iter().enumerate() {
            ydot[nf + k] = self.qd[c];
        }
        if !self.blocks.is_empty() {
            let mut qdot = std::mem::take(&mut self.gen);
            qdot_of(&self.blocks, &self.q, &self.u, &mut qdot);
            for (k, &c) in self.free.iter().enumerate() {
                ydot[k] = qdot[c];
            }
            self.gen = qdot;
        } else {
            for (k, &c) in self.free.iter().enumerate() {
                ydot[k] = self.u[c];
            }
        }
        if let Some(i) = ydot.iter().position(|v| !v.is_finite()) {
            return Err(format!("derivative {i} is not finite"));
        }
        Ok(())
    }
}

impl Recruiter<'_> {
    /// The recruited human actuators' generalized force on coordinate `c` (muscles and path
    /// actuators along their paths, coordinate actuators other than SO's reserves), N m or N.
    fn human_torque(&self, c: usize) -> f64 {
        let mut tau = 0.0;
        for (j, a) in self.acts.iter().enumerate() {
            let f = self.x[j] * self.per_var[j];
            match a.kind {
                ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } => tau += f * self.pdata[path].unit_generalized_force[c],
                ActuatorKind::Coordinate { coord, .. } if coord == c && !a.name.starts_with("reserve_") => tau += f,
                _ => {}
            }
        }
        tau
    }

    /// Solves the recruitment at assistance torques `tau` (known generalized forces on their
    /// actuated coordinates), then evaluates each law: `out[k] = clamp(fraction * tau_human)`.
    fn solve_at(&mut self, valid: bool, which: Which) {
        let (m, nu) = (self.rows.len(), self.hm.tree.nu);
        let tau: &[f64] = match which {
            Which::Current => &self.assist.tau,
            Which::Perturbed => &self.assist.step,
        };
        for (r, &c) in self.rows.iter().enumerate() {
            let mut b = self.assist.b0[r];
            for (k, t) in tau.iter().enumerate() {
                b -= t * self.assist.cols[k * nu + c];
            }
            self.b[r] = b;
        }
        if m > 0 {
            self.status = solve_frame(
                &mut self.solver,
                &self.a,
                &self.b,
                m,
                &self.lower,
                &self.upper,
                self.settings.exponent,
                &self.rows,
                &self.hm.model,
                valid,
                &mut self.x,
            );
        }
        for k in 0..self.assist.ids.len() {
            let c = &self.device.controllers[self.assist.ids[k]];
            let ControlLaw::Assistance { coord, fraction } = c.law else { unreachable!("assistance ids hold assistance laws") };
            let v = (fraction * self.human_torque(coord)).clamp(-c.max_torque_nm, c.max_torque_nm);
            match which {
                Which::Current => self.assist.f[k] = v,
                Which::Perturbed => self.assist.fp[k] = v,
            }
        }
    }

    /// Assistance without lag. Each law's torque is `tau_a = clamp(fraction * tau_human)` with
    /// tau_human the recruited human torque on its coordinate at THIS evaluation. The
    /// recruitment treats `tau_a` as a known force (the controller measures the human; the
    /// recruitment does not steer through it), so the evaluation is the fixed point
    /// `tau_a = F(tau_a)`, F = the laws applied to the recruitment solved with `tau_a` known.
    /// With the active set fixed, F is affine (an exact equality-constrained least-squares
    /// solve), so Newton's method with a finite-difference Jacobian (one extra solve per law)
    /// converges in one step; it stops when `|F - tau| <= 1e-12 (1 + |tau|)` (at most 20
    /// iterations). On the human coordinate itself, with one muscle group and no limit, this is
    /// `tau_a = fraction / (1 + fraction) tau_required`.
    fn solve_with_assistance(&mut self, valid: bool) {
        let (m, nu, k) = (self.rows.len(), self.hm.tree.nu, self.assist.ids.len());
        self.assist.b0.copy_from_slice(&self.b[..m]);
        for (i, &id) in self.assist.ids.iter().enumerate() {
            let a = self.device.controllers[id].actuated_coord;
            for c in 0..nu {
                self.assist.cols[i * nu + c] = self.sys.projected_inverse[(c, a)];
            }
        }
        for _ in 0..20 {
            self.solve_at(valid, Which::Current);
            let scale = 1.0 + self.assist.tau.iter().fold(0.0f64, |s, t| s.max(t.abs()));
            if self.assist.tau.iter().zip(&self.assist.f).all(|(t, f)| (f - t).abs() <= 1e-12 * scale) {
                return;
            }
            // Jacobian of F by forward differences about tau; x restored afterwards.
            self.assist.x_save.copy_from_slice(&self.x);
            let status = self.status.clone();
            for j in 0..k {
                let h = 1e-4 * (1.0 + self.assist.tau[j].abs());
                self.assist.step.copy_from_slice(&self.assist.tau);
                self.assist.step[j] += h;
                self.solve_at(valid, Which::Perturbed);
                for i in 0..k {
                    let d = (self.assist.fp[i] - self.assist.f[i]) / h;
                    self.assist.jac[i * k + j] = if i == j { 1.0 } else { 0.0 } - d;
                }
                self.x.copy_from_slice(&self.assist.x_save);
            }
            self.status = status;
            // (I - J) step = F - tau.
            for i in 0..k {
                self.assist.step[i] = self.assist.f[i] - self.assist.tau[i];
            }
            if !solve_small(&mut self.assist.jac, &mut self.assist.step, k) {
                // Singular: fall back to the plain fixed-point update.
                for i in 0..k {
                    self.assist.step[i] = self.assist.f[i] - self.assist.tau[i];
                }
            }
            for i in 0..k {
                self.assist.tau[i] += self.assist.step[i];
            }
        }
        self.solve_at(valid, Which::Current);
    }
}

/// Which assistance torques [`Recruiter::solve_at`] applies.
#[derive(Clone, Copy)]
enum Which {
    Current,
    Perturbed,
}

/// Solves the k x k system `a x = b` (row-major `a`) in place, `b` becoming `x` (Gaussian
/// elimination, partial pivoting); false if singular.
pub(crate) fn solve_small(a: &mut [f64], b: &mut [f64], k: usize) -> bool {
    for col in 0..k {
        let p = (col..k).max_by(|&i, &j| a[i * k + col].abs().total_cmp(&a[j * k + col].abs())).unwrap_or(col);
        if !(a[p * k + col].abs() > 1e-300) {
            return false;
        }
        if p != col {
            for c in 0..k {
                a.swap(p * k + c, col * k + c);
            }
            b.swap(p, col);
        }
        for r in col + 1..k {
            let f = a[r * k + col] / a[col * k + col];
            for c in col..k {
                a[r * k + c] -= f * a[col * k + c];
            }
            b[r] -= f * b[col];
        }
    }
    for r in (0..k).rev() {
        let mut v = b[r];
        for c in r + 1..k {
            v -= a[r * k + c] * b[c];
        }
        b[r] = v / a[r * k + r];
    }
    true
}

impl OdeSystem for Recruiter<'_> {
    fn nq(&self) -> usize {
        self.free.len()
    }
    fn nz(&self) -> usize {
        0
    }
    fn eval(&mut self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), String> {
        self.evaluate(t_s, y, ydot)
    }
}

/// Forward-mode system: the simulator's derivatives plus device forces.
pub struct ForwardWithDevice<'a> {
    sim: &'a Simulator,
    controls: &'a Controls,
    device: &'a Device,
    data: SimData,
    kin: KinematicsData,
    dd: DynamicsData,
    sys: ConstrainedSystem,
    tau: Vec<f64>,
    zero: Vec<f64>,
    acc: Vec<f64>,
    acc0: Vec<f64>,
    dev_out: DeviceOut,
}

impl<'a> ForwardWithDevice<'a> {
    /// Buffers for a run.
    pub fn new(sim: &'a Simulator, controls: &'a Controls, device: &'a Device) -> Self {
        let nu = sim.tree.nu;
        ForwardWithDevice {
            sim,
            controls,
            device,
            data: sim.data(),
            kin: KinematicsData::new(&sim.tree),
            dd: DynamicsData::new(&sim.tree),
            sys: ConstrainedSystem::new(&sim.model, &sim.tree),
            tau: vec![0.0; nu],
            zero: vec![0.0; nu],
            acc: vec![0.0; nu],
            acc0: vec![0.0; nu],
            dev_out: DeviceOut { straps: vec![StrapState::default(); device.straps.len()], torques: vec![0.0; device.controllers.len()] },
        }
    }
}

impl OdeSystem for ForwardWithDevice<'_> {
    fn nq(&self) -> usize {
        self.sim.nq()
    }
    fn nz(&self) -> usize {
        self.sim.nz()
    }
    fn eval(&mut self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), String> {
        self.sim.derivatives(&mut self.data, self.controls, t_s, y, ydot).map_err(|e| e.message)?;
        if self.device.straps.is_empty() && self.device.controllers.is_empty() {
            return Ok(());
        }
        let nq = self.sim.nq();
        let (q, u) = (&y[..nq], &y[nq..2 * nq]);
        let tree = &self.sim.tree;
        self.kin.update_positions(tree, q);
        self.kin.update_velocities(tree, u);
        self.tau.iter_mut().for_each(|v| *v = 0.0);
        self.device.apply(tree, &self.kin, q, u, &mut self.tau, &mut self.dev_out);
        if !self.sys.update(&self.sim.model, tree, &self.kin, q, u, t_s, &mut self.dd) {
            return Err("singular mass matrix".into());
        }
        // P tau = accelerations(tau) - accelerations(0).
        self.sys.accelerations(&self.tau, &mut self.acc);
        self.sys.accelerations(&self.zero, &mut self.acc0);
        for i in 0..nq {
            ydot[nq + i] += self.acc[i] - self.acc0[i];
        }
        Ok(())
    }
}

/// A model compiled for hybrid runs: tree and paths (recruitment) and, if the model can be
/// simulated forward, its [`Simulator`] (forward mode).
pub struct HybridModel {
    /// The model.
    pub model: sinew_model::Model,
    /// Its tree.
    pub tree: sinew_kinematics::Tree,
    /// Its paths.
    pub paths: sinew_kinematics::path::PathSet,
    /// The forward simulator, or why the model cannot be simulated forward.
    pub simulator: Result<Simulator, String>,
}

impl HybridModel {
    /// Compiles a model (a model the forward simulator refuses still runs in recruitment mode).
    pub fn new(model: sinew_model::Model) -> Self {
        let tree = sinew_kinematics::Tree::new(&model);
        let paths = sinew_kinematics::path::PathSet::new(&model, &tree);
        let simulator = Simulator::new(model.clone()).map_err(|e| e.to_string());
        HybridModel { model, tree, paths, simulator }
    }
}

/// Runs a hybrid simulation over the motion's rows within `[t_initial, t_final]`.
/// `controls` drive the model's actuators in forward mode (every coordinate free);
/// `y0` is the forward-mode initial state (None: the simulator's default state, equilibrated).
pub fn run_hybrid(
    hm: &HybridModel,
    motion: Option<&PreparedMotion>,
    spec: &HybridSpec,
    device: &Device,
    controls: &Controls,
    y0: Option<&[f64]>,
) -> Result<HybridResult, HybridError> {
    if !(spec.t_initial_s.is_finite() && spec.t_final_s.is_finite() && spec.t_final_s >= spec.t_initial_s) {
        return Err(HybridError::Settings(format!("times {} .. {} s must be finite and increasing", spec.t_initial_s, spec.t_final_s)));
    }
    let model = &hm.model;
    let mut free = spec.free.clone();
    free.sort_unstable();
    free.dedup();
    let unconstrained = free_coordinates(model);
    for &c in &free {
        if c >= model.nq() {
            return Err(HybridError::FreeCoordinate { name: format!("#{c}"), message: "no such coordinate".into() });
        }
        if !unconstrained.contains(&c) {
            return Err(HybridError::FreeCoordinate {
                name: model.coordinates[c].name.clone(),
                message: "is locked, prescribed or coupled in the model".into(),
            });
        }
    }
    let mut res = HybridResult {
        strap_names: device.straps.iter().map(|s| s.name.clone()).collect(),
        controller_names: device.controllers.iter().map(|c| c.name.clone()).collect(),
        ..Default::default()
    };
    let report: Vec<f64> = match (spec.report_interval_s, motion) {
        (Some(dt), _) => {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(HybridError::Settings(format!("report interval must be positive and finite, got {dt}")));
            }
            let n = ((spec.t_final_s - spec.t_initial_s) / dt + 1e-9).floor() as usize;
            (0..=n).map(|k| spec.t_initial_s + k as f64 * dt).collect()
        }
        (None, Some(m)) => {
            recorded_rows(&m.time, Some((spec.t_initial_s, spec.t_final_s)), spec.so.step_interval.max(1)).into_iter().map(|r| m.time[r]).collect()
        }
        (None, None) => return Err(HybridError::Settings("without a motion a report interval is needed".into())),
    };
    let nu = hm.tree.nu;
    if free.len() == model.nq() {
        // Forward mode.
        let sim =
            hm.simulator.as_ref().map_err(|e| HybridError::Settings(format!("every coordinate is free, but the model cannot be simulated forward: {e}")))?;
        let mut sys = ForwardWithDevice::new(sim, controls, device);
        let mut y = match y0 {
            Some(y) => y.to_vec(),
            None => {
                let mut y = sim.default_state();
                let mut d = sim.data();
                sim.equilibrate_muscles(&mut d, spec.t_initial_s, &mut y)?;
                y
            }
        };
        let mut ode = Ode::new(spec.method, y.len()).map_err(HybridError::Settings)?;
        let mut ydot = vec![0.0; y.len()];
        res.actuator_names = sim.actuator_names().to_vec();
        let mut ctl = vec![0.0; res.actuator_names.len()];
        let mut t = spec.t_initial_s;
        let times: Vec<f64> = std::iter::once(spec.t_initial_s).chain(report.iter().copied().filter(|&r| r > spec.t_initial_s)).collect();
        for &tr in &times {
            ode.step_to(&mut sys, &mut t, &mut y, tr).map_err(HybridError::Integration)?;
            sys.eval(t, &y, &mut ydot).map_err(HybridError::Integration)?;
            controls.evaluate(t, &mut ctl);
            res.time_s.push(t);
            res.q.push(y[..nu].to_vec());
            res.u.push(y[nu..2 * nu].to_vec());
            res.activation.push(ctl.clone());
            res.status.push(FrameStatus::Solved);
            res.straps.push(sys.dev_out.straps.clone());
            res.controller_torque_nm.push(sys.dev_out.torques.clone());
        }
        res.evaluations = ode.evaluations;
        res.steps = ode.steps;
        return Ok(res);
    }
    let Some(motion) = motion else {
        return Err(HybridError::Settings("prescribed coordinates need a motion".into()));
    };
    let clock = std::time::Instant::now();
    let mut rec = Recruiter::new(hm, motion, &spec.so, device, &free, spec.recruitment)?;
    let setup_s = clock.elapsed().as_secs_f64();
    res.actuator_names = rec.names();
    if matches!(spec.recruitment, Recruitment::ForceRatioWithResidual { .. }) {
        res.residual_coords = rec.rows.clone();
    }
    let t_start = report.first().copied().unwrap_or(spec.t_initial_s);
    let mut y = rec.initial_state(t_start);
    let mut ydot = vec![0.0; y.len()];
    let mut ode = Ode::new(spec.method, y.len()).map_err(HybridError::Settings)?;
    let mut t = t_start;
    let mut act = vec![0.0; res.actuator_names.len()];
    for &tr in &report {
        if !free.is_empty() {
            ode.step_to(&mut rec, &mut t, &mut y, tr).map_err(HybridError::Integration)?;
        }
        t = tr;
        rec.evaluate(t, &y, &mut ydot).map_err(HybridError::Integration)?;
        rec.activations(&mut act);
        let mut c = Vec::new();
        rec.residuals(&mut c);
        if !c.is_empty() {
            res.residual.push(c);
        }
        res.time_s.push(t);
        res.q.push(rec.q.clone());
        res.u.push(rec.u.clone());
        res.activation.push(act.clone());
        res.status.push(rec.status.clone());
        res.straps.push(rec.dev_out.straps.clone());
        res.controller_torque_nm.push(rec.dev_out.torques.clone());
        res.actuator_force_n.push(rec.actuator_forces());
    }
    res.evaluations = ode.evaluations + report.len();
    res.steps = ode.steps;
    res.timing = Timing { setup_s, total_s: clock.elapsed().as_secs_f64(), ..rec.timing };
    Ok(res)
}
