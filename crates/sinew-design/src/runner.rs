//! Evaluating designs: per-motion caches of everything that does not depend on the design
//! (states, SO problems, inverse dynamics, gravity torques, kinematics), and per-design
//! evaluation that only adds the devices' forces and actuators and re-solves each frame.
//! Designs are evaluated in parallel (rayon); the study is shared read-only and each worker
//! owns its scratch, so results do not depend on the thread count.

use crate::device::{Device, FrameContext};
use crate::objective::{integrate, ratio, Metrics};
use crate::study::Study;
use rayon::prelude::*;
use sinew_analyses::joint_reaction::{JointReactionSolver, OnBody, ReactionRequest, ExpressIn};
use sinew_analyses::so::solver::Solver;
use sinew_analyses::so::{actuators, build_frames, free_coordinates, solve_frame, Actuator, ActuatorKind, FrameStatus, SoFrame, SoSettings};
use sinew_dynamics::inverse::{inverse_dynamics, DynamicsData};
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};

/// Everything about one motion that no design changes.
pub struct MotionCache {
    /// Motion name.
    pub name: String,
    /// SO problems per frame.
    pub frames: Vec<SoFrame>,
    /// Kinematics per frame.
    pub kin: Vec<KinematicsData>,
    /// Net ID generalized forces per frame.
    pub id_tau: Vec<Vec<f64>>,
    /// Gravity-holding generalized forces per frame.
    pub gravity_tau: Vec<Vec<f64>>,
    /// Muscle lengthening speed per frame and actuator (0 for non-muscles), m/s.
    pub actuator_speed: Vec<Vec<f64>>,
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
}

/// The study prepared for evaluation.
pub struct Engine<'s> {
    /// The study.
    pub study: &'s Study,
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
}

/// Per-worker scratch.
struct Scratch {
    solver: Solver,
    x: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    gen: Vec<f64>,
    column: Vec<f64>,
}

impl<'s> Engine<'s> {
    /// Builds the caches (and the no-device baselines) for every motion.
    pub fn new(study: &'s Study) -> Result<Engine<'s>, String> {
        let model = &study.model;
        let tree = Tree::new(model);
        let paths = PathSet::new(model, &tree);
        let settings = SoSettings { exponent: study.exponent, reserve_optimal_force: study.reserve_optimal_force, ..Default::default() };
        let acts = actuators(model, &paths, &settings)?;
        let free = free_coordinates(model);
        let reaction = study.objective.joint.as_ref().map(|j| {
            let jid = model.joint_id(j.get_ref()).expect("validated");
            let frame = study.objective.frame.clone().unwrap_or_else(|| "ground".into());
            let (f, fname) = sinew_analyses::joint_reaction::resolve_frame(model, jid, &frame).unwrap_or((ExpressIn::Ground, "ground".into()));
            ReactionRequest { joint: jid, on: OnBody::Child, frame: f, label: format!("{}_in_{fname}", j.get_ref()) }
        });
        let mut engine = Engine { study, tree, paths, actuators: acts, free, motions: Vec::new(), reaction };
        for m in &study.motions {
            let settings = SoSettings { time_range: m.time_range, ..settings.clone() };
            let frames = build_frames(model, &engine.tree, &engine.paths, &m.states, &engine.actuators, &settings).map_err(|e| format!("motion '{}': {e}", m.name))?;
            let nu = engine.tree.nu;
            let mut kin_all = Vec::with_capacity(frames.len());
            let mut id_tau = Vec::with_capacity(frames.len());
            let mut gravity_tau = Vec::with_capacity(frames.len());
            let mut speeds = Vec::with_capacity(frames.len());
            let targets = sinew_analyses::so::target_accelerations(&m.states)?;
            let mut dd = DynamicsData::new(&engine.tree);
            let mut pdata: Vec<PathData> = engine.paths.paths.iter().map(|p| PathData::new(p, nu)).collect();
            for fr in &frames {
                let (q, u) = (&m.states.q[fr.row], &m.states.u[fr.row]);
                let mut kin = KinematicsData::new(&engine.tree);
                kin.update_positions(&engine.tree, q);
                kin.update_velocities(&engine.tree, u);
                let mut tau = vec![0.0; nu];
                inverse_dynamics(&engine.tree, &kin, q, u, &targets[fr.row], true, None, &mut dd, &mut tau);
                id_tau.push(tau);
                let mut k0 = kin.clone();
                let zero = vec![0.0; nu];
                k0.update_velocities(&engine.tree, &zero);
                let mut g = vec![0.0; nu];
                inverse_dynamics(&engine.tree, &k0, q, &zero, &zero, true, None, &mut dd, &mut g);
                gravity_tau.push(g);
                let mut sp = vec![0.0; engine.actuators.len()];
                for (j, a) in engine.actuators.iter().enumerate() {
                    if let ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } = &a.kind {
                        let d = &mut pdata[*path];
                        d.compute_geometry(model, &engine.paths.paths[*path], &kin, q);
                        d.compute_speed(model, &engine.paths.paths[*path], &kin, q, u);
                        sp[j] = d.lengthening_speed_mps;
                    }
                }
                speeds.push(sp);
                kin_all.push(kin);
            }
            engine.motions.push(MotionCache { name: m.name.clone(), frames, kin: kin_all, id_tau, gravity_tau, actuator_speed: speeds, baseline: Evaluation::default() });
        }
        for mi in 0..engine.motions.len() {
            let base = engine.evaluate_motion(&[], mi, true);
            engine.motions[mi].baseline = base;
        }
        Ok(engine)
    }

    fn scratch(&self, extra: usize) -> Scratch {
        let (n, m) = (self.actuators.len() + extra, self.free.len());
        Scratch { solver: Solver::new(n, m), x: vec![0.0; n], a: vec![0.0; m * n], b: vec![0.0; m], gen: vec![0.0; self.tree.nu], column: vec![0.0; self.tree.nu] }
    }

    /// Evaluates a set of devices on motion `mi`.
    pub fn evaluate_motion(&self, devices: &[Device], mi: usize, with_series: bool) -> Evaluation {
        let study = self.study;
        let model = &study.model;
        let mc = &self.motions[mi];
        let motion = &study.motions[mi];
        let nu = self.tree.nu;
        let n0 = self.actuators.len();
        let m = self.free.len();
        let extra: usize = devices.iter().map(|d| d.controls()).sum();
        let n = n0 + extra;
        let mut s = self.scratch(extra);
        let mut dev_scratch: Vec<_> = devices.iter().map(|d| d.scratch(nu)).collect();
        let mut lower: Vec<f64> = self.actuators.iter().map(|a| a.bounds[0]).collect();
        let mut upper: Vec<f64> = self.actuators.iter().map(|a| a.bounds[1]).collect();
        lower.extend(std::iter::repeat(0.0).take(extra));
        upper.extend(std::iter::repeat(f64::INFINITY).take(extra));
        let is_muscle: Vec<bool> = self.actuators.iter().map(|a| matches!(a.kind, ActuatorKind::Muscle { .. })).collect();
        let p = study.exponent;
        let nf = mc.frames.len();
        let (mut t, mut eff, mut meff, mut fsq, mut maxact, mut mpow, mut dpow, mut jr2): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) = (vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]);
        let mut metrics = Metrics::default();
        let mut failed = 0;
        let slots: Vec<Vec<(String, Option<f64>)>> = (0..devices.len()).map(|di| self.interface_slots(di)).collect();
        let mut series = with_series.then(|| Series {
            control_names: self.actuators.iter().map(|a| a.name.clone()).chain(devices.iter().filter(|d| d.controls() > 0).map(|d| d.name().to_string())).collect(),
            device_names: devices.iter().map(|d| d.name().to_string()).collect(),
            interface_names: slots.iter().map(|s| s.iter().map(|(n, _)| n.clone()).collect()).collect(),
            interface_areas_m2: slots.iter().map(|s| s.iter().map(|(_, a)| *a).collect()).collect(),
            ..Default::default()
        });
        let mut iface: Vec<Vec<sinew_model::math::spatial::Vec3>> = devices.iter().map(|d| vec![sinew_model::math::spatial::Vec3::zeros(); d.interface_count()]).collect();

        let mut jr = self.reaction.as_ref().map(|_| (JointReactionSolver::new(model, &self.tree), Vec::new(), self.paths.paths.iter().map(|p| PathData::new(p, nu)).collect::<Vec<_>>()));
        let mut dframes = vec![crate::device::DeviceFrame::default(); devices.len()];
        let mut fpc_extra = vec![0.0; extra];
        for (fi, fr) in mc.frames.iter().enumerate() {
            let (q, u) = (&motion.states.q[fr.row], &motion.states.u[fr.row]);
            let ctx = FrameContext { model, tree: &self.tree, kin: &mc.kin[fi], q, u, time: fr.time, id_tau: &mc.id_tau[fi], gravity_tau: &mc.gravity_tau[fi] };
            s.a[..m * n0].copy_from_slice(&fr.a);
            s.b.copy_from_slice(&fr.b);
            s.gen.iter_mut().for_each(|g| *g = 0.0);
            let mut col_k = 0;
            for (di, d) in devices.iter().enumerate() {
                s.column.iter_mut().for_each(|c| *c = 0.0);
                dframes[di] = d.evaluate(&ctx, &mut dev_scratch[di], &mut s.gen, &mut s.column);
                if d.controls() > 0 {
                    let j = n0 + col_k;
                    fpc_extra[col_k] = dframes[di].force;
                    for r in 0..m {
                        s.a[j * m + r] = fr.p_free[r * nu..(r + 1) * nu].iter().zip(&s.column).map(|(a, b)| a * b).sum();
                    }
                    col_k += 1;
                }
            }
            // A device that applies nothing this frame (a slack band) leaves the frame's problem
            // bit-identical to the baseline's, so its ratio is exactly 1.
            let touched = extra > 0 || s.gen.iter().any(|g| *g != 0.0);
            if touched {
                for r in 0..m {
                    let dv: f64 = fr.p_free[r * nu..(r + 1) * nu].iter().zip(&s.gen).map(|(a, b)| a * b).sum();
                    s.b[r] -= dv;
                }
            }
            if touched && !model.constraints.is_empty() {
                sinew_analyses::so::project_onto_range(&s.a, m, n, &mut s.b);
            }
            let status = solve_frame(&mut s.solver, &s.a, &s.b, m, &lower, &upper, p, &self.free, model, fr.valid, &mut s.x);
            if status != FrameStatus::Solved {
                failed += 1;
            }
            // Metrics for this frame.
            t[fi] = fr.time;
            col_k = 0;
            for (di, d) in devices.iter().enumerate() {
                let force = if d.controls() > 0 {
                    let v = s.x[n0 + col_k] * fpc_extra[col_k];
                    col_k += 1;
                    dframes[di].power_w = v * dframes[di].speed;
                    dframes[di].force = v;
                    v
                } else {
                    dframes[di].force
                };
                fsq[fi] += force * force;
                dpow[fi] += dframes[di].power_w.abs();
                if let (Some(path), Some(pd)) = (d.path(), dev_scratch[di].path.as_ref()) {
                    pd.interface_forces(path, &mut iface[di]);
                    for f in iface[di].iter_mut() {
                        *f *= force;
                    }
                }
                if let crate::device::Device::JointAssist(ja) = d {
                    if let Some(l) = ja.cuff_loads(&ctx, force) {
                        iface[di][0] = l.distal_force;
                        iface[di][1] = l.proximal_force;
                    }
                }
                for (k, f) in iface[di].iter().enumerate() {
                    metrics.device_interface_peak = metrics.device_interface_peak.max(f.norm());
                    if let Some(a) = slots[di].get(k).and_then(|s| s.1) {
                        metrics.device_interface_pressure_peak = metrics.device_interface_pressure_peak.max(f.norm() / a * 1e-3);
                    }
                }
                metrics.device_peak_power = metrics.device_peak_power.max(dframes[di].power_w.abs());
            }
            for j in 0..n {
                let xa = s.x[j].abs().powf(p);
                eff[fi] += xa;
                if j < n0 && is_muscle[j] {
                    meff[fi] += xa;
                    maxact[fi] = maxact[fi].max(s.x[j]);
                    mpow[fi] += (s.x[j] * fr.force_per_control[j] * mc.actuator_speed[fi][j]).abs();
                }
            }
            if let (Some((solver, row, pd)), Some(req)) = (jr.as_mut(), self.reaction.as_ref()) {
                let x = &s.x;
                let fpc = &fr.force_per_control;
                let acts = &self.actuators;
                let paths = &self.paths;
                let tree = &self.tree;
                for (j, a) in acts.iter().enumerate() {
                    if let ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } = &a.kind {
                        pd[*path].compute_geometry(model, &paths.paths[*path], &mc.kin[fi], q);
                        pd[*path].compute_forces(model, tree, &paths.paths[*path], &mc.kin[fi], q);
                    }
                    let _ = j;
                }
                let ds = &dev_scratch;
                let dfs = &dframes;
                let mut apply = |kin: &KinematicsData, loads: &mut sinew_dynamics::inverse::AppliedLoads| {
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
                    let dctx = FrameContext { model, tree, kin, q, u, time: fr.time, id_tau: &mc.id_tau[fi], gravity_tau: &mc.gravity_tau[fi] };
                    for (di, d) in devices.iter().enumerate() {
                        let mut mob = std::mem::take(&mut loads.mobility);
                        d.point_forces(&dctx, &ds[di], dfs[di].force, &mut |node, pt, f| loads.add_point_force(node, pt, f), &mut mob);
                        loads.mobility = mob;
                    }
                };
                solver.solve(model, tree, fr.time, q, u, &mut apply, std::slice::from_ref(req), row);
                let f = [row[0][0], row[0][1], row[0][2]];
                let mag2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
                jr2[fi] = mag2;
                metrics.joint_reaction_peak = metrics.joint_reaction_peak.max(mag2.sqrt());
                if let Some(se) = series.as_mut() {
                    se.reaction.push(f);
                }
            }
            if let Some(se) = series.as_mut() {
                se.time.push(fr.time);
                se.controls.push(s.x.clone());
                se.device.push(dframes.iter().map(|d| [d.force, d.length, d.speed, d.power_w]).collect());
                se.interfaces.push(iface.iter().map(|v| v.iter().map(|f| [f[0], f[1], f[2]]).collect()).collect());
            }
        }
        metrics.effort = integrate(&t, &eff);
        metrics.muscle_effort = integrate(&t, &meff);
        metrics.device_force_squared = integrate(&t, &fsq);
        metrics.max_activation_mean = if nf > 0 { maxact.iter().sum::<f64>() / nf as f64 } else { 0.0 };
        metrics.max_activation_peak = maxact.iter().fold(0.0, |a, b| a.max(*b));
        metrics.muscle_energy = integrate(&t, &mpow);
        metrics.device_energy = integrate(&t, &dpow);
        metrics.joint_reaction_rss = integrate(&t, &jr2).sqrt();
        Evaluation { metrics, failed_frames: failed, series }
    }

    /// Device `di`'s interface slots, each with its contact area (m^2) if the study gives one:
    /// `p<k>_<body>` for its k-th path point (1-based) and `wrap_<name>` for each wrap surface
    /// (no area); `cuff_<body>` and `harness_<body>` for joint assistance through cuffs; empty
    /// otherwise. Same order as `Device::interface_count` slots.
    pub fn interface_slots(&self, di: usize) -> Vec<(String, Option<f64>)> {
        let d = &self.study.devices[di];
        let point = |prefix: String, k: usize| {
            let p = d.point[k].get_ref();
            (format!("{prefix}_{}", p.body.get_ref()), p.contact_area_m2)
        };
        if d.kind == "joint_assist" && d.point.len() == 2 {
            return vec![point("cuff".into(), 1), point("harness".into(), 0)];
        }
        if !matches!(d.kind.as_str(), "exotendon" | "cable") {
            return Vec::new();
        }
        let points = (0..d.point.len()).map(|k| point(format!("p{}", k + 1), k));
        points.chain(d.wraps.iter().map(|w| (format!("wrap_{}", w.get_ref().name()), None))).collect()
    }

    /// Objective of a design on one motion: the chosen metric (as a ratio to the baseline
    /// unless `ratio = false`), or the weighted sum of ratios.
    pub fn score(&self, mi: usize, e: &Evaluation) -> f64 {
        let obj = &self.study.objective;
        let base = &self.motions[mi].baseline.metrics;
        let use_ratio = obj.ratio.unwrap_or(true);
        let one = |k: &str| if use_ratio { ratio(e.metrics.get(k), base.get(k)) } else { e.metrics.get(k) };
        if obj.kind == "weighted" {
            obj.terms.iter().flatten().map(|(k, w)| w * one(k)).sum()
        } else {
            one(&obj.kind)
        }
    }

    /// Evaluates one design (variables `x`) on every motion.
    pub fn evaluate(&self, x: &[f64], with_series: bool) -> DesignResult {
        let devices = self.study.devices_at(&self.tree, x);
        let evals: Vec<Evaluation> = (0..self.motions.len()).map(|mi| self.evaluate_motion(&devices, mi, with_series)).collect();
        let scores: Vec<f64> = evals.iter().enumerate().map(|(mi, e)| self.score(mi, e)).collect();
        let score = scores.iter().sum::<f64>() / scores.len().max(1) as f64;
        DesignResult { x: x.to_vec(), evaluations: evals, scores, score }
    }

    /// Evaluates many designs in parallel (order preserved).
    pub fn evaluate_all(&self, xs: &[Vec<f64>], progress: &(dyn Fn(usize) + Sync)) -> Vec<DesignResult> {
        xs.par_iter()
            .map(|x| {
                let r = self.evaluate(x, false);
                progress(1);
                r
            })
            .collect()
    }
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
