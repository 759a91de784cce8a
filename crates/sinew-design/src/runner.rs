//! Evaluating designs: per-motion caches of everything that does not depend on the design
//! (states, SO problems, their range projectors, inverse dynamics, gravity torques,
//! kinematics), and per-design evaluation that only adds the devices' forces and actuators and
//! re-solves each frame. Designs are evaluated in parallel (rayon); the engine is shared
//! read-only and each worker owns one [`Workspace`] (rayon `map_init`), so results do not depend
//! on the thread count.

use crate::device::{Device, DeviceFrame, DeviceScratch, FrameContext, InterfaceSlot};
use crate::objective::{integrate, Metrics};
use crate::study::Study;
use rayon::prelude::*;
use sinew_analyses::applied_forces::{ModelForces, ModelForcesOptions};
use sinew_analyses::joint_reaction::{ExpressIn, JointReactionSolver, OnBody, ReactionRequest};
use sinew_analyses::so::solver::StructuralFactor;
use sinew_analyses::so::{
    actuators, build_frames, free_coordinates, Actuator, ActuatorKind, FrameSolver, FrameStatus, ProjectorWork, RangeProjector, SoError, SoFrame, SoSettings,
};
use sinew_dynamics::inverse::{inverse_dynamics, AppliedLoads, DynamicsData};
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::Vec3;
use std::sync::Arc;

/// Why the engine could not be prepared.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The model's actuators cannot be set up (e.g. a muscle without a force law).
    #[error("{file}: {source}")]
    Actuators {
        /// Study file.
        file: String,
        /// The analysis' error.
        source: SoError,
    },
    /// A motion's SO problems or targets cannot be built (e.g. no actuator drives a free coordinate).
    #[error("{file}: motion '{motion}': {source}")]
    Motion {
        /// Study file.
        file: String,
        /// Motion name.
        motion: String,
        /// The analysis' error.
        source: SoError,
    },
    /// The model cannot perform a motion without any device: every frame of its no-device
    /// baseline fails, so no design can be scored against it.
    #[error("{file}: motion '{motion}': every one of its {frames} frames fails without any device (no baseline to score designs against; check the model, the loads and the motion)")]
    BaselineFailed {
        /// Study file.
        file: String,
        /// Motion name.
        motion: String,
        /// Frames.
        frames: usize,
    },
}

/// Everything about one motion that no design changes.
pub struct MotionCache {
    /// Motion name.
    pub name: String,
    /// SO problems per frame.
    pub frames: Vec<SoFrame>,
    /// Per frame, the projector onto the range of its `A` (constrained models only): a design
    /// that adds no SO control keeps `A`, so the factorization is shared by every design.
    pub projectors: Vec<Option<RangeProjector>>,
    /// Per frame, the structural factor of its SO problem (the Gram matrix of `A`, its Cholesky
    /// and pivoted-QR rank; see `sinew_analyses::so::solver::StructuralFactor`): a design that
    /// adds no SO control keeps `A` and the bounds, so the solver takes it from here instead of
    /// forming it again (bit-identical results).
    pub structural: Vec<Option<Arc<StructuralFactor>>>,
    /// Kinematics per frame.
    pub kin: Vec<KinematicsData>,
    /// Net ID generalized forces per frame (passive forces and external loads applied as known
    /// forces, as OpenSim's InverseDynamicsTool).
    pub id_tau: Vec<Vec<f64>>,
    /// Gravity-holding generalized forces per frame (passive state forces at zero speed
    /// applied as known forces; no external loads).
    pub gravity_tau: Vec<Vec<f64>>,
    /// Per frame, the loads every design shares: passive forces of the model (path springs,
    /// ligaments, state forces) at (q, u) and the motion's external loads, as OpenSim's
    /// InverseDynamicsTool and JointReaction apply them; `None` if the model and motion have none.
    pub known_loads: Option<Vec<AppliedLoads>>,
    /// Muscle lengthening speed per frame and actuator (0 for non-muscles), m/s.
    pub actuator_speed: Vec<Vec<f64>>,
    /// Path length per frame and actuator (0 for non-path actuators), m.
    pub actuator_length: Vec<Vec<f64>>,
    /// The no-device result.
    pub baseline: Evaluation,
}

/// One design on one motion.
#[derive(Clone, Debug, Default)]
pub struct Evaluation {
    /// Metrics.
    pub metrics: Metrics,
    /// Frames not solved.
    pub failed_frames: usize,
    /// Per-frame series, when requested.
    pub series: Option<Series>,
}

/// Time series of one design on one motion (for plots and reports).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Series {
    /// Time, s.
    pub time: Vec<f64>,
    /// Controls per frame (actuators, then SO-controlled devices).
    pub controls: Vec<Vec<f64>>,
    /// Control names.
    pub control_names: Vec<String>,
    /// Device force, length, speed and power per frame and device.
    pub device: Vec<Vec<[f64; 4]>>,
    /// Device names.
    pub device_names: Vec<String>,
    /// Joint reaction force (x, y, z) per frame, if an objective needs it.
    pub reaction: Vec<[f64; 3]>,
    /// Per device, the names of its interface slots (path points, then wrap surfaces; empty for
    /// devices without a path), as in [`Engine::interface_slots`].
    pub interface_names: Vec<Vec<String>>,
    /// Force (ground x, y, z, N) each path device applies at each interface slot, per frame and device.
    pub interfaces: Vec<Vec<Vec<[f64; 3]>>>,
    /// Per device and slot, the contact area (m^2) if the study gives one.
    pub interface_areas_m2: Vec<Vec<Option<f64>>>,
    /// Per frame, device and slot, the normal force (N, pressing on the limb along the exo
    /// cuff's inward normal) of contact-cuff nodes; empty per device without contact nodes and
    /// empty altogether for designs without contact cuffs. Where present, a slot's pressure is
    /// normal force / area and its shear the rest of the force.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub interface_normals_n: Vec<Vec<Vec<f64>>>,
    /// Names of the model's muscles (columns of `metabolic_rate_w`).
    pub metabolic_muscle_names: Vec<String>,
    /// Metabolic rate (W) per frame and model muscle (the study's Umberger2010 probe on the SO
    /// activations with rigid tendons).
    pub metabolic_rate_w: Vec<Vec<f64>>,
    /// Total metabolic rate (W, basal included if the probe has it) per frame.
    pub metabolic_total_w: Vec<f64>,
    /// Metabolic energy per model muscle over the motion, J.
    pub metabolic_energy_j: Vec<f64>,
}

/// The study prepared for evaluation; owns (shares) the compiled study.
pub struct Engine {
    /// The study.
    pub study: Arc<Study>,
    /// Tree.
    pub tree: Tree,
    /// Model paths.
    pub paths: PathSet,
    /// The model's SO actuators.
    pub actuators: Vec<Actuator>,
    /// Free coordinates.
    pub free: Vec<usize>,
    /// Per-motion caches.
    pub motions: Vec<MotionCache>,
    reaction: Option<ReactionRequest>,
    /// Interface slots per study device.
    slots: Vec<Vec<InterfaceSlot>>,
    /// Per SO actuator, its index among the model's muscles (metabolic samples), if a muscle.
    model_muscle: Vec<Option<usize>>,
    /// Whether the objective needs the metabolic energy.
    needs_metabolics: bool,
}

/// Per-worker buffers for evaluating designs, sized once for the study's devices.
pub struct Workspace {
    /// The frame solver (controls warm started from frame to frame, the extended `A` and `b`).
    fs: FrameSolver,
    gen: Vec<f64>,
    column: Vec<f64>,
    projector: ProjectorWork,
    /// Per-frame sums (time, effort, muscle effort, device force^2, max activation, muscle
    /// power, device power, reaction^2).
    per_frame: [Vec<f64>; 9],
    /// Device outputs and force per unit control of SO-controlled devices at the current frame.
    dframes: Vec<DeviceFrame>,
    fpc_extra: Vec<f64>,
    /// Metabolic samples and rates (W) per model muscle at the current frame.
    met_samples: Vec<sinew_simulation::metabolics::MuscleSample>,
    met_rates: Vec<f64>,
    /// Joint reaction solver, its output row and model path buffers.
    jr: Option<(JointReactionSolver, Vec<[f64; 9]>, Vec<PathData>)>,
    /// Per study device and motion (`device * motions + motion`), the per-frame path results of
    /// the last geometry evaluated (see [`PathMemo`]).
    path_memo: Vec<PathMemo>,
    /// Whether repeated path geometries are replayed from `path_memo` (default true).
    replay_paths: bool,
    /// Whether the SO solves take the motion cache's structural factors (default true).
    structural_factors: bool,
    /// Motions whose device paths were replayed (not recomputed) in this workspace.
    path_replays: usize,
}

/// The per-frame results of one device path over one motion, kept by a worker so that the next
/// design with the same path geometry (e.g. a grid point that changes only a rest length or a
/// stiffness) copies them instead of recomputing the wrapping. Only the results are copied
/// (`PathData::copy_results_from`): a replayed motion replays every frame, so the wrap memory
/// and the path builder's scratch are never read.
///
/// Exact: a device path's results at a frame are a pure function of its compiled geometry
/// (points, wraps), the frame's kinematics and the wrap memory carried from the motion's
/// earlier frames, which itself starts empty at every motion and depends only on the same
/// inputs. The key is the motion and the compiled path's `Debug` text (shortest round-trip
/// form of every number, so equal text means bitwise-equal geometry); a replayed motion is
/// bit-identical to a computed one (`tests/path_replay.rs`).
#[derive(Default)]
struct PathMemo {
    key: Option<(usize, String)>,
    frames: Vec<PathData>,
}

impl PathMemo {
    /// Key of device `d`'s path on motion `mi` (`None` for devices without a path).
    fn key_of(d: &Device, mi: usize) -> Option<(usize, String)> {
        d.path().map(|p| (mi, format!("{p:?}")))
    }
}

impl Workspace {
    /// Turns the replay of repeated device path geometries on or off for this worker (on by
    /// default; results are the same either way, see [`PathMemo`]).
    pub fn set_replay_paths(&mut self, on: bool) {
        self.replay_paths = on;
        self.path_memo.clear();
    }

    /// Turns the use of the motion cache's per-frame SO structural factors on or off for this
    /// worker (on by default; results are the same either way).
    pub fn set_structural_factors(&mut self, on: bool) {
        self.structural_factors = on;
    }

    /// Number of (design, motion) evaluations in this workspace whose device paths were
    /// replayed from an earlier design with the same path geometry.
    pub fn path_replays(&self) -> usize {
        self.path_replays
    }
}

/// Per-design buffers that depend on the bound devices (their paths).
struct DeviceBuffers {
    scratch: Vec<DeviceScratch>,
    iface: Vec<Vec<Vec3>>,
}

impl Engine {
    /// Builds the caches (and the no-device baselines) for every motion.
    pub fn new(study: impl Into<Arc<Study>>) -> Result<Engine, EngineError> {
        let study: Arc<Study> = study.into();
        let model = &study.model;
        let file = study.file.display().to_string();
        let tree = Tree::new(model);
        let paths = PathSet::new(model, &tree);
        let settings = SoSettings { exponent: study.exponent, reserve_optimal_force: study.reserve_optimal_force, ..Default::default() };
        let acts = actuators(model, &paths, &settings).map_err(|source| EngineError::Actuators { file: file.clone(), source })?;
        let free = free_coordinates(model);
        let reaction = study.objective.joint.as_ref().map(|(jid, frame)| {
            let (f, fname) = sinew_analyses::joint_reaction::resolve_frame(model, *jid, frame).unwrap_or((ExpressIn::Ground, "ground".into()));
            ReactionRequest { joint: *jid, on: OnBody::Child, frame: f, label: format!("{}_in_{fname}", model.joints[jid.idx()].name) }
        });
        let slots = study.devices.iter().map(|d| d.kind().interface_slots()).collect();
        let model_muscle = acts
            .iter()
            .map(|a| match a.kind {
                ActuatorKind::Muscle { .. } => study.metabolics.muscles.iter().position(|m| *m == a.name),
                _ => None,
            })
            .collect();
        let needs_metabolics = study.objective.terms.iter().any(|(m, _)| *m == crate::spec::Metric::MetabolicEnergy);
        let mut engine =
            Engine { study: study.clone(), tree, paths, actuators: acts, free, motions: Vec::new(), reaction, slots, model_muscle, needs_metabolics };
        for m in &study.motions {
            let cache = engine.motion_cache(m, &settings).map_err(|source| EngineError::Motion { file: file.clone(), motion: m.name.clone(), source })?;
            engine.motions.push(cache);
        }
        let mut ws = engine.workspace_for(0);
        for mi in 0..engine.motions.len() {
            let base = engine.evaluate_motion_in(&mut ws, &[], mi, true);
            let frames = engine.motions[mi].frames.len();
            if frames > 0 && base.failed_frames == frames {
                return Err(EngineError::BaselineFailed { file, motion: engine.motions[mi].name.clone(), frames });
            }
            engine.motions[mi].baseline = base;
        }
        Ok(engine)
    }

    /// States, SO problems and projectors, kinematics, ID and gravity torques and muscle
    /// speeds of one motion.
    fn motion_cache(&self, m: &crate::study::StudyMotion, settings: &SoSettings) -> Result<MotionCache, SoError> {
        let model = &self.study.model;
        let settings = SoSettings { time_range: m.time_range, external_loads: m.external_loads.clone(), ..settings.clone() };
        let frames = build_frames(model, &self.tree, &self.paths, &m.states, &self.actuators, &settings)?;
        let nu = self.tree.nu;
        let (n0, nm) = (self.actuators.len(), self.free.len());
        let constrained = !model.constraints.is_empty();
        let projectors = frames.iter().map(|fr| constrained.then(|| RangeProjector::new(&fr.a, nm, n0))).collect();
        let mut fs = FrameSolver::new(model, &self.actuators, 0, self.study.exponent);
        let structural = frames.iter().map(|fr| fs.structural_factor(fr).map(Arc::new)).collect();
        let mut kin_all = Vec::with_capacity(frames.len());
        let mut id_tau = Vec::with_capacity(frames.len());
        let mut gravity_tau = Vec::with_capacity(frames.len());
        let mut speeds = Vec::with_capacity(frames.len());
        let mut lengths = Vec::with_capacity(frames.len());
        let targets = sinew_analyses::so::target_accelerations(&m.states)?;
        let mut dd = DynamicsData::new(&self.tree);
        let mut pdata: Vec<PathData> = self.paths.paths.iter().map(|p| PathData::new(p, nu)).collect();
        let zero = vec![0.0; nu];
        let options = ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: m.external_loads.as_deref() };
        let mut known = ModelForces::new(model, &self.tree, &self.paths, options);
        let mut passive = ModelForces::new(model, &self.tree, &self.paths, ModelForcesOptions { external_loads: None, ..options });
        let mut known_all = (!known.is_empty()).then(|| Vec::with_capacity(frames.len()));
        let mut held = AppliedLoads::new(&self.tree);
        for fr in &frames {
            let (q, u) = (&m.states.q[fr.row], &m.states.u[fr.row]);
            let mut kin = KinematicsData::new(&self.tree);
            kin.update_positions(&self.tree, q);
            kin.update_velocities(&self.tree, u);
            let mut tau = vec![0.0; nu];
            let loads = known_all.as_mut().map(|all: &mut Vec<AppliedLoads>| {
                let mut l = AppliedLoads::new(&self.tree);
                known.apply(fr.time, &kin, q, u, &mut l);
                all.push(l);
                &all[all.len() - 1]
            });
            inverse_dynamics(&self.tree, &kin, q, u, &targets[fr.row], true, loads, &mut dd, &mut tau);
            id_tau.push(tau);
            let mut k0 = kin.clone();
            k0.update_velocities(&self.tree, &zero);
            let mut g = vec![0.0; nu];
            let held = (!passive.is_empty()).then(|| {
                held.clear();
                passive.apply(fr.time, &k0, q, &zero, &mut held);
                &held
            });
            inverse_dynamics(&self.tree, &k0, q, &zero, &zero, true, held, &mut dd, &mut g);
            gravity_tau.push(g);
            let mut sp = vec![0.0; n0];
            let mut len = vec![0.0; n0];
            for (j, a) in self.actuators.iter().enumerate() {
                if let ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } = &a.kind {
                    let d = &mut pdata[*path];
                    d.compute_geometry(model, &self.paths.paths[*path], &kin, q);
                    d.compute_speed(model, &self.paths.paths[*path], &kin, q, u);
                    sp[j] = d.lengthening_speed_mps;
                    len[j] = d.length_m;
                }
            }
            speeds.push(sp);
            lengths.push(len);
            kin_all.push(kin);
        }
        Ok(MotionCache {
            name: m.name.clone(),
            frames,
            projectors,
            structural,
            kin: kin_all,
            id_tau,
            gravity_tau,
            known_loads: known_all,
            actuator_speed: speeds,
            actuator_length: lengths,
            baseline: Evaluation::default(),
        })
    }

    /// Number of SO controls the study's devices add.
    fn extra_controls(&self) -> usize {
        // Every design binds the same kinds, so the count does not depend on `x`.
        let lower: Vec<f64> = self.study.variables.iter().map(|v| v.lower).collect();
        self.study.devices_at(&self.tree, &lower).iter().map(|d| d.controls()).sum()
    }

    /// A worker's buffers for designs of this study.
    pub fn workspace(&self) -> Workspace {
        self.workspace_for(self.extra_controls())
    }

    fn workspace_for(&self, extra: usize) -> Workspace {
        let m = self.free.len();
        let nf = self.motions.iter().map(|c| c.frames.len()).max().unwrap_or(0);
        let model = &self.study.model;
        let nu = self.tree.nu;
        Workspace {
            fs: FrameSolver::new(model, &self.actuators, extra, self.study.exponent),
            gen: vec![0.0; nu],
            column: vec![0.0; nu],
            projector: ProjectorWork::new(m),
            per_frame: std::array::from_fn(|_| Vec::with_capacity(nf)),
            dframes: Vec::new(),
            fpc_extra: vec![0.0; extra],
            met_samples: vec![Default::default(); self.study.metabolics.muscles.len()],
            met_rates: vec![0.0; self.study.metabolics.muscles.len()],
            jr: self
                .reaction
                .as_ref()
                .map(|_| (JointReactionSolver::new(model, &self.tree), Vec::new(), self.paths.paths.iter().map(|p| PathData::new(p, nu)).collect())),
            path_memo: Vec::new(),
            replay_paths: true,
            structural_factors: true,
            path_replays: 0,
        }
    }

    /// Evaluates a set of devices on motion `mi` (with fresh buffers).
    pub fn evaluate_motion(&self, devices: &[Device], mi: usize, with_series: bool) -> Evaluation {
        let extra = devices.iter().map(|d| d.controls()).sum();
        let mut ws = self.workspace_for(extra);
        self.evaluate_motion_in(&mut ws, devices, mi, with_series)
    }

    /// Evaluates a set of devices on motion `mi` in a worker's buffers.
    pub fn evaluate_motion_in(&self, ws: &mut Workspace, devices: &[Device], mi: usize, with_series: bool) -> Evaluation {
        if crate::contact::has_contact(devices) {
            return crate::contact::runner_evaluation(self, devices, mi, with_series);
        }
        let mc = &self.motions[mi];
        let nf = mc.frames.len();
        let nu = self.tree.nu;
        ws.fs.reset();
        for v in ws.per_frame.iter_mut() {
            v.clear();
            v.resize(nf, 0.0);
        }
        ws.dframes.clear();
        ws.dframes.resize(devices.len(), DeviceFrame::default());
        let mut bufs = DeviceBuffers {
            scratch: devices.iter().map(|d| d.scratch(nu)).collect(),
            iface: devices.iter().map(|d| vec![Vec3::zeros(); d.interface_count()]).collect(),
        };
        let mut series = with_series.then(|| self.empty_series(devices));
        let mut metrics = Metrics::default();
        let mut failed = 0;
        // Path replay (see `PathMemo`): per device, whether its results are copied from the
        // memo (same geometry as the memo's motion) or computed and recorded into it.
        // One memo per (device, motion): a design visits every motion in turn.
        let nmot = self.motions.len();
        if ws.path_memo.len() < devices.len() * nmot {
            ws.path_memo.resize_with(devices.len() * nmot, PathMemo::default);
        }
        let mut replay: Vec<Option<bool>> = Vec::with_capacity(devices.len());
        for (di, d) in devices.iter().enumerate() {
            let key = if ws.replay_paths { PathMemo::key_of(d, mi) } else { None };
            let memo = &mut ws.path_memo[di * nmot + mi];
            replay.push(key.map(|k| {
                let hit = memo.key.as_ref() == Some(&k) && memo.frames.len() == nf;
                if !hit {
                    memo.frames.truncate(nf);
                    let template = bufs.scratch[di].path.as_ref().expect("path device");
                    while memo.frames.len() < nf {
                        memo.frames.push(template.clone());
                    }
                    memo.key = Some(k);
                }
                hit
            }));
        }
        if replay.contains(&Some(true)) {
            ws.path_replays += 1;
        }
        for fi in 0..nf {
            for (di, r) in replay.iter().enumerate() {
                if let (Some(true), Some(p)) = (r, bufs.scratch[di].path.as_mut()) {
                    p.copy_results_from(&ws.path_memo[di * nmot + mi].frames[fi]);
                    bufs.scratch[di].path_precomputed = true;
                }
            }
            let status = self.solve_design_frame(ws, &mut bufs, devices, mi, fi);
            for (di, r) in replay.iter().enumerate() {
                if let (Some(false), Some(p)) = (r, bufs.scratch[di].path.as_ref()) {
                    ws.path_memo[di * nmot + mi].frames[fi].copy_results_from(p);
                }
            }
            if status != FrameStatus::Solved {
                failed += 1;
            }
            self.frame_metrics(ws, &mut bufs, devices, mi, fi, &mut metrics);
            if self.needs_metabolics || with_series {
                ws.per_frame[8][fi] = self.frame_metabolics(ws, mi, fi);
                if let Some(se) = series.as_mut() {
                    se.metabolic_rate_w.push(ws.met_rates.clone());
                    se.metabolic_total_w.push(ws.per_frame[8][fi]);
                }
            }
            if self.reaction.is_some() {
                let f = self.frame_reaction(ws, &bufs, devices, mi, fi);
                let mag2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
                ws.per_frame[7][fi] = mag2;
                metrics.joint_reaction_peak = metrics.joint_reaction_peak.max(mag2.sqrt());
                if let Some(se) = series.as_mut() {
                    se.reaction.push(f);
                }
            }
            if let Some(se) = series.as_mut() {
                se.time.push(mc.frames[fi].time);
                se.controls.push(ws.fs.x().to_vec());
                se.device.push(ws.dframes.iter().map(|d| [d.force, d.length, d.speed, d.power_w]).collect());
                se.interfaces.push(bufs.iface.iter().map(|v| v.iter().map(|f| [f[0], f[1], f[2]]).collect()).collect());
            }
        }
        finish_metrics(&ws.per_frame, nf, &mut metrics);
        if let Some(se) = series.as_mut() {
            let nm = self.study.metabolics.muscles.len();
            se.metabolic_energy_j = (0..nm).map(|k| integrate(&se.time, &se.metabolic_rate_w.iter().map(|r| r[k]).collect::<Vec<_>>())).collect();
        }
        Evaluation { metrics, failed_frames: failed, series }
    }

    /// A series with names and no frames.
    fn empty_series(&self, devices: &[Device]) -> Series {
        let slots: Vec<&Vec<InterfaceSlot>> = (0..devices.len()).map(|di| &self.slots[di]).collect();
        Series {
            control_names: self
                .actuators
                .iter()
                .map(|a| a.name.clone())
                .chain(devices.iter().filter(|d| d.controls() > 0).map(|d| d.name().to_string()))
                .collect(),
            device_names: devices.iter().map(|d| d.name().to_string()).collect(),
            interface_names: slots.iter().map(|s| s.iter().map(|(n, _)| n.clone()).collect()).collect(),
            interface_areas_m2: slots.iter().map(|s| s.iter().map(|(_, a)| *a).collect()).collect(),
            metabolic_muscle_names: self.study.metabolics.muscles.clone(),
            ..Default::default()
        }
    }

    fn frame_context<'a>(&'a self, mi: usize, fi: usize, kin: &'a KinematicsData) -> FrameContext<'a> {
        let (mc, motion) = (&self.motions[mi], &self.study.motions[mi]);
        let fr = &mc.frames[fi];
        FrameContext {
            model: &self.study.model,
            tree: &self.tree,
            kin,
            q: &motion.states.q[fr.row],
            u: &motion.states.u[fr.row],
            time: fr.time,
            id_tau: &mc.id_tau[fi],
            gravity_tau: &mc.gravity_tau[fi],
        }
    }

    /// Adds the devices' forces and actuator columns to frame `fi`'s SO problem and solves it
    /// (controls in `ws.x`, device outputs in `ws.dframes`).
    fn solve_design_frame(&self, ws: &mut Workspace, bufs: &mut DeviceBuffers, devices: &[Device], mi: usize, fi: usize) -> FrameStatus {
        let model = &self.study.model;
        let mc = &self.motions[mi];
        let fr = &mc.frames[fi];
        let ctx = self.frame_context(mi, fi, &mc.kin[fi]);
        let (nu, n0, m) = (self.tree.nu, self.actuators.len(), self.free.len());
        let extra = ws.fpc_extra.len();
        let n = n0 + extra;
        let factor = if ws.structural_factors { mc.structural[fi].as_ref() } else { None };
        let Workspace { fs, gen, column, projector, dframes, fpc_extra, .. } = ws;
        // `a` is the extended A (None without device controls: the frame's own A is solved as
        // is, not copied).
        let mut fill = |mut a: Option<&mut [f64]>, b: &mut [f64]| {
            gen.iter_mut().for_each(|g| *g = 0.0);
            let mut col_k = 0;
            for (di, d) in devices.iter().enumerate() {
                column.iter_mut().for_each(|c| *c = 0.0);
                dframes[di] = d.evaluate(&ctx, &mut bufs.scratch[di], gen, column);
                if d.controls() > 0 {
                    let a = a.as_deref_mut().expect("extended A for device controls");
                    let j = n0 + col_k;
                    fpc_extra[col_k] = dframes[di].force;
                    for r in 0..m {
                        a[j * m + r] = fr.p_free[r * nu..(r + 1) * nu].iter().zip(column.iter()).map(|(a, b)| a * b).sum();
                    }
                    col_k += 1;
                }
            }
            // A device that applies nothing this frame (a slack band) leaves the frame's problem
            // bit-identical to the baseline's, so its ratio is exactly 1.
            let touched = extra > 0 || gen.iter().any(|g| *g != 0.0);
            if touched {
                for r in 0..m {
                    let dv: f64 = fr.p_free[r * nu..(r + 1) * nu].iter().zip(gen.iter()).map(|(a, b)| a * b).sum();
                    b[r] -= dv;
                }
                match (&mc.projectors[fi], extra) {
                    (Some(p), 0) => {
                        p.project(b, projector);
                    }
                    (Some(_), _) => {
                        sinew_analyses::so::project_onto_range(a.as_deref().expect("extended A"), m, n, b);
                    }
                    (None, _) => {}
                }
            }
        };
        if extra == 0 {
            fs.solve_rhs_factored(fr, model, factor, |b| fill(None, b))
        } else {
            fs.solve_extended_factored(fr, model, factor, |a, b| fill(Some(a), b))
        }
    }

    /// Metabolic rate (W) of the solved frame `fi`: each SO muscle sampled with a rigid tendon
    /// at its activation (= excitation), the other model muscles at rest; per-muscle rates in
    /// `ws.met_rates`. Allocation-free.
    fn frame_metabolics(&self, ws: &mut Workspace, mi: usize, fi: usize) -> f64 {
        self.metabolic_rate_at(mi, fi, ws.fs.x(), &mut ws.met_samples, &mut ws.met_rates)
    }

    /// Metabolic rate (W) of frame `fi` of motion `mi` at the controls `x` (SO actuators first):
    /// each SO muscle sampled with a rigid tendon at its activation (= excitation), the other
    /// model muscles at rest; `samples` and `rates` (per model muscle, W) have one entry per
    /// muscle of the study's probe set. Allocation-free.
    pub fn metabolic_rate_at(&self, mi: usize, fi: usize, x: &[f64], samples: &mut [sinew_simulation::metabolics::MuscleSample], rates: &mut [f64]) -> f64 {
        let mc = &self.motions[mi];
        samples.iter_mut().for_each(|s| *s = Default::default());
        for (j, a) in self.actuators.iter().enumerate() {
            if let (ActuatorKind::Muscle { law, .. }, Some(k)) = (&a.kind, self.model_muscle[j]) {
                samples[k] = sinew_simulation::metabolics::rigid_tendon_sample(law, mc.actuator_length[fi][j], mc.actuator_speed[fi][j], x[j]);
            }
        }
        self.study.metabolics.rates_by_muscle(samples, rates)
    }

    /// Per-frame sums and running maxima of the solved frame `fi`.
    fn frame_metrics(&self, ws: &mut Workspace, bufs: &mut DeviceBuffers, devices: &[Device], mi: usize, fi: usize, metrics: &mut Metrics) {
        let mc = &self.motions[mi];
        let fr = &mc.frames[fi];
        let ctx = self.frame_context(mi, fi, &mc.kin[fi]);
        let n0 = self.actuators.len();
        let p = self.study.exponent;
        let [t, eff, meff, fsq, maxact, mpow, dpow, _, _] = &mut ws.per_frame;
        t[fi] = fr.time;
        let mut col_k = 0;
        for (di, d) in devices.iter().enumerate() {
            let df = &mut ws.dframes[di];
            let force = if d.controls() > 0 {
                let v = ws.fs.x()[n0 + col_k] * ws.fpc_extra[col_k];
                col_k += 1;
                df.power_w = v * df.speed;
                df.force = v;
                v
            } else {
                df.force
            };
            fsq[fi] += force * force;
            dpow[fi] += df.power_w.abs();
            d.interface_forces(&ctx, &bufs.scratch[di], force, &mut bufs.iface[di]);
            for (k, f) in bufs.iface[di].iter().enumerate() {
                metrics.device_interface_peak = metrics.device_interface_peak.max(f.norm());
                if let Some(a) = self.slots[di].get(k).and_then(|s| s.1) {
                    metrics.device_interface_pressure_peak = metrics.device_interface_pressure_peak.max(f.norm() / a * 1e-3);
                }
            }
            metrics.device_peak_power = metrics.device_peak_power.max(df.power_w.abs());
        }
        eff[fi] = ws.fs.effort();
        for (j, xj) in ws.fs.x().iter().enumerate() {
            if j < n0 && matches!(self.actuators[j].kind, ActuatorKind::Muscle { .. }) {
                meff[fi] += xj.abs().powf(p);
                maxact[fi] = maxact[fi].max(*xj);
                mpow[fi] += (xj * fr.force_per_control[j] * mc.actuator_speed[fi][j]).abs();
            }
        }
    }

    /// The joint reaction force (x, y, z) of the solved frame `fi`.
    fn frame_reaction(&self, ws: &mut Workspace, bufs: &DeviceBuffers, devices: &[Device], mi: usize, fi: usize) -> [f64; 3] {
        let model = &self.study.model;
        let (mc, motion) = (&self.motions[mi], &self.study.motions[mi]);
        let fr = &mc.frames[fi];
        let (q, u) = (&motion.states.q[fr.row], &motion.states.u[fr.row]);
        let (tree, paths, acts) = (&self.tree, &self.paths, &self.actuators);
        let req = self.reaction.as_ref().expect("reaction requested");
        let (solver, row, pd) = ws.jr.as_mut().expect("reaction buffers");
        for a in acts {
            if let ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } = &a.kind {
                pd[*path].compute_geometry(model, &paths.paths[*path], &mc.kin[fi], q);
                pd[*path].compute_forces(model, tree, &paths.paths[*path], &mc.kin[fi], q);
            }
        }
        let (x, fpc, dfs) = (ws.fs.x(), &fr.force_per_control, &ws.dframes);
        let pd = &*pd;
        let known = mc.known_loads.as_ref().map(|k| &k[fi]);
        let mut apply = |kin: &KinematicsData, loads: &mut AppliedLoads| {
            add_recruited_loads(loads, known, acts, x, fpc, pd, model, tree, kin);
            let dctx = self.frame_context(mi, fi, kin);
            for (di, d) in devices.iter().enumerate() {
                let mut mob = std::mem::take(&mut loads.mobility);
                d.point_forces(&dctx, &bufs.scratch[di], dfs[di].force, &mut |node, pt, f| loads.add_point_force(node, pt, f), &mut mob);
                loads.mobility = mob;
            }
        };
        solver.solve(model, tree, fr.time, q, u, &mut apply, std::slice::from_ref(req), row);
        [row[0][0], row[0][1], row[0][2]]
    }

    /// Device `di`'s interface slots, each with its contact area (m^2) if the study gives one:
    /// `p<k>_<body>` for its k-th path point (1-based) and `wrap_<name>` for each wrap surface
    /// (no area); `cuff_<body>` and `harness_<body>` for joint assistance through cuffs; empty
    /// otherwise. Same order as `Device::interface_count` slots.
    pub fn interface_slots(&self, di: usize) -> Vec<InterfaceSlot> {
        self.slots[di].clone()
    }

    /// Objective of a design on one motion (see [`crate::objective::Objective::score`]).
    pub fn score(&self, mi: usize, e: &Evaluation) -> f64 {
        self.study.objective.score(&e.metrics, &self.motions[mi].baseline.metrics)
    }

    /// Evaluates one design (variables `x`) on every motion.
    pub fn evaluate(&self, x: &[f64], with_series: bool) -> DesignResult {
        let mut ws = self.workspace();
        self.evaluate_in(&mut ws, x, with_series)
    }

    /// Evaluates one design in a worker's buffers.
    pub fn evaluate_in(&self, ws: &mut Workspace, x: &[f64], with_series: bool) -> DesignResult {
        let devices = self.study.devices_at(&self.tree, x);
        let evals: Vec<Evaluation> = (0..self.motions.len()).map(|mi| self.evaluate_motion_in(ws, &devices, mi, with_series)).collect();
        let scores: Vec<f64> = evals.iter().enumerate().map(|(mi, e)| self.score(mi, e)).collect();
        let score = scores.iter().sum::<f64>() / scores.len().max(1) as f64;
        DesignResult { x: x.to_vec(), evaluations: evals, scores, score }
    }

    /// Evaluates many designs in parallel (order preserved), one workspace per worker.
    ///
    /// Designs are visited grouped by their device path geometry (stable order within a group),
    /// so that a worker meets the same geometry consecutively and replays its paths (see
    /// [`PathMemo`]); each design's result does not depend on the visiting order.
    pub fn evaluate_all(&self, xs: &[Vec<f64>], progress: &(dyn Fn(usize) + Sync)) -> Vec<DesignResult> {
        let keys: Vec<String> = xs
            .iter()
            .map(|x| {
                let devices = self.study.devices_at(&self.tree, x);
                devices.iter().filter_map(|d| d.path().map(|p| format!("{p:?}"))).collect::<Vec<_>>().join("|")
            })
            .collect();
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|a, b| keys[*a].cmp(&keys[*b]));
        drop(keys);
        let results: Vec<(usize, DesignResult)> = order
            .par_iter()
            .map_init(
                || self.workspace(),
                |ws, &i| {
                    let r = self.evaluate_in(ws, &xs[i], false);
                    progress(1);
                    (i, r)
                },
            )
            .collect();
        let mut out: Vec<Option<DesignResult>> = (0..xs.len()).map(|_| None).collect();
        for (i, r) in results {
            out[i] = Some(r);
        }
        out.into_iter().map(|r| r.expect("every design evaluated")).collect()
    }
}

/// Integrals and means of the per-frame sums.
fn finish_metrics(per_frame: &[Vec<f64>; 9], nf: usize, metrics: &mut Metrics) {
    let [t, eff, meff, fsq, maxact, mpow, dpow, jr2, met] = per_frame;
    metrics.metabolic_energy = integrate(t, met);
    metrics.effort = integrate(t, eff);
    metrics.muscle_effort = integrate(t, meff);
    metrics.device_force_squared = integrate(t, fsq);
    metrics.max_activation_mean = if nf > 0 { maxact.iter().sum::<f64>() / nf as f64 } else { 0.0 };
    metrics.max_activation_peak = maxact.iter().fold(0.0, |a, b| a.max(*b));
    metrics.muscle_energy = integrate(t, mpow);
    metrics.device_energy = integrate(t, dpow);
    metrics.joint_reaction_rss = integrate(t, jr2).sqrt();
}

/// One design's results over all motions.
#[derive(Clone, Debug)]
pub struct DesignResult {
    /// Variables.
    pub x: Vec<f64>,
    /// Per motion.
    pub evaluations: Vec<Evaluation>,
    /// Objective per motion.
    pub scores: Vec<f64>,
    /// Mean objective over motions (minimized).
    pub score: f64,
}

impl DesignResult {
    /// Frames not solved over all motions.
    pub fn failed_frames(&self) -> usize {
        self.evaluations.iter().map(|e| e.failed_frames).sum()
    }

    /// True if the design can be the best: a finite score and every frame solved.
    pub fn eligible(&self) -> bool {
        self.score.is_finite() && self.failed_frames() == 0
    }
}

/// Adds what JointReaction applies besides the devices to `loads` at one solved frame: the frame's
/// known loads (the model's passive forces and external loads, if any) and each recruited actuator's
/// force `x[j] * fpc[j]` (N or N·m) through its path's unit forces, its coordinate or its body.
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_recruited_loads(
    loads: &mut AppliedLoads,
    known: Option<&AppliedLoads>,
    acts: &[Actuator],
    x: &[f64],
    fpc: &[f64],
    pd: &[PathData],
    model: &sinew_model::Model,
    tree: &Tree,
    kin: &KinematicsData,
) {
    if let Some(k) = known {
        for (w, kw) in loads.node_wrench.iter_mut().zip(&k.node_wrench) {
            w.m += kw.m;
            w.f += kw.f;
        }
        for (v, kv) in loads.mobility.iter_mut().zip(&k.mobility) {
            *v += kv;
        }
    }
    for (j, a) in acts.iter().enumerate() {
        let f = x[j] * fpc[j];
        match &a.kind {
            ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } => {
                for uf in &pd[*path].unit_forces {
                    if uf.force.iter().all(|v| v.is_finite()) {
                        loads.add_point_force(uf.node, &uf.point, &(uf.force * f));
                    }
                }
                for (c, v) in &pd[*path].unit_mobility_forces {
                    loads.mobility[*c] += v * f;
                }
            }
            ActuatorKind::Coordinate { coord, .. } => loads.mobility[*coord] += f,
            ActuatorKind::Body { force, .. } => {
                if let Some(l) = sinew_analyses::applied_forces::BodyLoad::of(&model.forces[force.idx()].kind, f, tree, kin) {
                    l.add_to(loads);
                }
            }
        }
    }
}
