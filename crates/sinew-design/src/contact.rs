//! Recruitment with contact (seed 004, AnyBody's FrictionContactMuscles): the node forces of
//! [`ContactCuff`] devices are unknowns of each frame's static-optimization problem beside the
//! muscles, with the polynomial criterion `sum (f/N)^p` over muscles (`x` = activation) and edge
//! rays of the friction cones (`x` = ray weight / N_C), and the exoskeleton's equilibrium as extra
//! equality rows.
//!
//! Frame problem (column-major `A`, `M = m + R` rows, `N = n0 + C` columns):
//! ```text
//! [ A_muscles  P_free J^T (N_C rays) ] [x_m]   [ b - P_free tau_known ]   m free coordinates
//! [    0       exo equilibrium rows   ] [x_c] = [ tau_exo ; 0 ... ]        R exoskeleton rows
//! ```
//! solved exactly by the SO [`Solver`] (the same KKT tolerance and statuses as SO), after the
//! body rows are decoupled from the exoskeleton rows (`decouple_rows`: same solution, no
//! cancellation in the contacts' dual values at a large N_C). A frame whose
//! contacts cannot carry the exoskeleton's torque inside the friction cones is `Infeasible`,
//! with the residual per row (free coordinates, then `<device>:axis_moment`, `<device>:force_x`, ...).
//!
//! Compliant cuffs (node springs, [`ContactCuff::settle`]) add no unknowns: their settled spring
//! forces are known loads in `b`.
//!
//! Buffers are sized once per [`ContactWorkspace`]; a frame's solve does not allocate.

use crate::device::contact_cuff::{ContactCuff, ExoFrame};
use crate::device::{Device, DeviceFrame, DeviceScratch, FrameContext};
use crate::objective::integrate;
use crate::runner::Engine;
use sinew_analyses::joint_reaction::{ExpressIn, JointReactionSolver, OnBody, ReactionRequest, ReactionRow};
use sinew_analyses::so::solver::{Problem, SolveStatus, Solver};
use sinew_analyses::so::{ActuatorKind, FrameStatus};
use sinew_dynamics::inverse::AppliedLoads;
use sinew_kinematics::path::PathData;
use sinew_kinematics::KinematicsData;
use sinew_model::math::spatial::Vec3;
use std::io::Write;

/// Why contact recruitment cannot run on a study.
#[derive(Debug, thiserror::Error)]
pub enum ContactError {
    /// `carried_by` names no earlier harness-attached rigid contact cuff.
    #[error("{file}: device '{device}': `carried_by = \"{carrier}\"` must name an earlier rigid contact cuff with a harness")]
    Carrier {
        /// Study file.
        file: String,
        /// Device.
        device: String,
        /// The name given.
        carrier: String,
    },
    /// Another device adds SO controls (not supported beside contact cuffs).
    #[error("{file}: device '{device}': SO-controlled devices cannot be combined with contact cuffs")]
    Controlled {
        /// Study file.
        file: String,
        /// Device.
        device: String,
    },
}

/// Largest force per unit control of a contact column, N: a node with a larger N_C keeps this
/// column scale and gets the criterion weight `(s/N_C)^p` instead (same criterion, better scaled).
pub const COLUMN_SCALE_N: f64 = 1000.0;

/// Per-worker buffers of contact recruitment, sized once for a study's devices.
pub struct ContactWorkspace {
    solver: Solver,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Right-hand side of the block solves.
    bb: Vec<f64>,
    /// Multipliers of the muscle block.
    lam: Vec<f64>,
    /// KKT certificate scratch: per contact column, exo-row normal matrix and right-hand side.
    v: Vec<f64>,
    g: Vec<f64>,
    rhs: Vec<f64>,
    /// Row transform of the frame (`m x R`, row-major): the free-coordinate rows minus
    /// `T` x the exoskeleton rows (see [`decouple_rows`]).
    t: Vec<f64>,
    /// Range projection of `b` (constrained models, when other devices add known forces).
    projector: sinew_analyses::so::static_optimization::ProjectorWork,
    /// The contact columns' free-coordinate entries and `b`'s free rows before the transform
    /// (restored to decide an infeasible frame on the body's own rows).
    ah0: Vec<f64>,
    /// The frame's warm start.
    x0: Vec<f64>,
    x: Vec<f64>,
    /// Controls of the feasibility test (p = 1) of a stalled frame.
    xf: Vec<f64>,
    /// `A x - b` per row of the last frame, exoskeleton rows unscaled (N m, N).
    resid: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Criterion weights: 1 for muscles, `(s/N_C)^p` for contact rays (column scale `s`).
    weights: Vec<f64>,
    /// Scale of each contact device's exoskeleton rows.
    row_scale: Vec<f64>,
    /// Force per unit control of each contact column, N (`s = min(N_C, COLUMN_SCALE_N)`).
    scale: Vec<f64>,
    gen: Vec<f64>,
    col: Vec<f64>,
    row_names: Vec<String>,
    /// Per contact device: the carrying contact device (`attachment = "exoskeleton"`).
    carrier: Vec<Option<usize>>,
    /// Per contact device: its first exoskeleton row.
    first_row: Vec<usize>,
    exo: Vec<ExoFrame>,
    /// Every device's state at the last frame (force or moment, length, speed, power).
    dframes: Vec<DeviceFrame>,
    /// Node forces on the limb (ground, N), all devices' cuffs' nodes in order, at the last frame.
    pub node_force: Vec<Vec3>,
    /// Exo-frame geometry per device at the last frame.
    jr: Option<(JointReactionSolver, ReactionRow, Vec<PathData>, ReactionRequest)>,
    /// Rows M and columns N.
    pub size: (usize, usize),
}

/// Per-cuff results over one motion.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct CuffMetrics {
    /// `<device>:<body>`.
    pub name: String,
    /// Largest node force magnitude, N.
    pub peak_node_force_n: f64,
    /// Largest node normal force, N.
    pub peak_normal_n: f64,
    /// Largest node pressure (normal force / node area), kPa.
    pub peak_pressure_kpa: f64,
    /// Fraction of the frames with some node above the cuff's pressure pain threshold (0 without one).
    pub fraction_above_ppt: f64,
    /// Largest shear / normal ratio of a loaded node (normal > 1e-6 of the peak).
    pub max_shear_normal: f64,
    /// Largest node friction in excess of mu x normal, N (0 up to rounding: the polygon is inscribed).
    pub max_cone_excess_n: f64,
    /// Largest gap between an exo base node and its limb target, m (misalignment).
    pub peak_gap_m: f64,
}

/// One design on one motion with contact recruitment.
#[derive(Clone, Debug, Default)]
pub struct ContactEvaluation {
    /// `∫ Σ_all |x|^p dt` (muscles and contact rays).
    pub effort: f64,
    /// `∫ Σ_muscles |a|^p dt`.
    pub muscle_effort: f64,
    /// Peak joint reaction force magnitude of the study's `joint` (N; 0 without one).
    pub joint_reaction_peak: f64,
    /// Per cuff.
    pub cuffs: Vec<CuffMetrics>,
    /// Per frame status.
    pub status: Vec<FrameStatus>,
    /// Frames not solved.
    pub failed_frames: usize,
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Per frame, the node forces on the limb (ground, N), every cuff's nodes in order.
    pub node_force: Vec<Vec<[f64; 3]>>,
    /// Per frame, the node normal forces, N.
    pub node_normal: Vec<Vec<f64>>,
    /// Per frame, node pressure (normal / node area), kPa.
    pub node_pressure_kpa: Vec<Vec<f64>>,
    /// Node names (`<device>:<body>_n<k>`).
    pub node_names: Vec<String>,
    /// Per frame, the joint reaction force (x, y, z), N.
    pub reaction: Vec<[f64; 3]>,
    /// Per frame, the muscle activations.
    pub activation: Vec<Vec<f64>>,
    /// Per frame and device: force or moment, length, speed, power absorbed (W).
    pub device: Vec<Vec<[f64; 4]>>,
    /// Per frame and model muscle of the study's probe set, metabolic rate (W).
    pub metabolic_rate_w: Vec<Vec<f64>>,
    /// Per frame, total metabolic rate (W).
    pub metabolic_total_w: Vec<f64>,
}

fn contact_devices(devices: &[Device]) -> impl Iterator<Item = &ContactCuff> {
    devices.iter().filter_map(|d| match d {
        Device::ContactCuff(c) => Some(c),
        _ => None,
    })
}

/// True if a device set holds a contact cuff (its frames need [`evaluate_motion`]).
pub fn has_contact(devices: &[Device]) -> bool {
    contact_devices(devices).next().is_some()
}

impl ContactWorkspace {
    /// Buffers for `engine`'s model and the devices `devices` (one design's binding; every
    /// design of a study binds the same sizes).
    pub fn new(engine: &Engine, devices: &[Device]) -> Result<ContactWorkspace, ContactError> {
        let study = &engine.study;
        let model = &study.model;
        let file = study.file.display().to_string();
        for d in devices {
            if d.controls() > 0 {
                return Err(ContactError::Controlled { file, device: d.name().to_string() });
            }
        }
        let (n0, m) = (engine.actuators.len(), engine.free.len());
        let cols: usize = contact_devices(devices).map(|c| c.columns()).sum();
        let rows: usize = contact_devices(devices).map(|c| c.rows()).sum();
        let (mm, nn) = (m + rows, n0 + cols);
        let mut lower: Vec<f64> = engine.actuators.iter().map(|a| a.bounds[0]).collect();
        let mut upper: Vec<f64> = engine.actuators.iter().map(|a| a.bounds[1]).collect();
        lower.resize(nn, 0.0);
        upper.resize(nn, f64::INFINITY);
        let mut row_names: Vec<String> = engine.free.iter().map(|c| model.coordinates[*c].name.clone()).collect();
        for c in contact_devices(devices).filter(|c| !c.compliant()) {
            row_names.push(format!("{}:axis_moment", c.name));
            if c.harness.is_none() && c.carried_by.is_none() {
                for s in ["force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z"] {
                    row_names.push(format!("{}:{s}", c.name));
                }
            }
        }
        let cds: Vec<&ContactCuff> = contact_devices(devices).collect();
        let mut carrier = Vec::with_capacity(cds.len());
        let mut first_row = Vec::with_capacity(cds.len());
        let mut r0 = m;
        for (ci, c) in cds.iter().enumerate() {
            first_row.push(r0);
            r0 += c.rows();
            carrier.push(match &c.carried_by {
                None => None,
                Some(name) => match cds[..ci].iter().position(|d| &d.name == name) {
                    Some(k) if cds[k].harness.is_some() && !cds[k].compliant() && !c.compliant() => Some(k),
                    _ => return Err(ContactError::Carrier { file, device: c.name.clone(), carrier: name.clone() }),
                },
            });
        }
        let nodes: usize = contact_devices(devices).map(|c| c.interface_count_nodes()).sum();
        let nu = engine.tree.nu;
        let jr = study.objective.joint.as_ref().map(|(jid, frame)| {
            let (f, fname) = sinew_analyses::joint_reaction::resolve_frame(model, *jid, frame).unwrap_or((ExpressIn::Ground, "ground".into()));
            let req = ReactionRequest { joint: *jid, on: OnBody::Child, frame: f, label: format!("{}_in_{fname}", model.joints[jid.idx()].name) };
            (JointReactionSolver::new(model, &engine.tree), Vec::new(), engine.paths.paths.iter().map(|p| PathData::new(p, nu)).collect(), req)
        });
        let mut weights = vec![1.0; nn];
        let mut scale = Vec::with_capacity(cols);
        let mut row_scale = Vec::new();
        for c in contact_devices(devices) {
            let wmin = c.cuffs.iter().map(|cuff| (cuff.optimal_force_n.min(COLUMN_SCALE_N) / cuff.optimal_force_n).powf(study.exponent)).fold(1.0, f64::min);
            row_scale.push(wmin.sqrt());
            for cuff in c.cuffs.iter().filter(|_| !c.compliant()) {
                let s = cuff.optimal_force_n.min(COLUMN_SCALE_N);
                for _ in 0..cuff.nodes.len() * cuff.facets {
                    weights[n0 + scale.len()] = (s / cuff.optimal_force_n).powf(study.exponent);
                    scale.push(s);
                }
            }
        }
        Ok(ContactWorkspace {
            row_scale,
            weights,
            scale,
            solver: Solver::new(nn, mm),
            a: vec![0.0; mm * nn],
            b: vec![0.0; mm],
            bb: vec![0.0; mm],
            lam: vec![0.0; mm],
            v: vec![0.0; cols],
            g: vec![0.0; rows * rows],
            rhs: vec![0.0; rows],
            t: vec![0.0; m * rows],
            projector: sinew_analyses::so::static_optimization::ProjectorWork::new(m),
            ah0: vec![0.0; m * cols + m],
            x0: vec![0.0; nn],
            x: vec![0.0; nn],
            xf: vec![0.0; nn],
            resid: vec![0.0; mm],
            lower,
            upper,
            gen: vec![0.0; nu],
            col: vec![0.0; nu],
            row_names,
            carrier,
            first_row,
            exo: contact_devices(devices).map(|c| c.exo_frame()).collect(),
            dframes: vec![DeviceFrame::default(); devices.len()],
            node_force: vec![Vec3::zeros(); nodes],
            jr,
            size: (mm, nn),
        })
    }

    /// Controls of the last frame: muscles (activations), then contact ray weights / N_C.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Exoskeleton geometry per contact device at the last frame.
    pub fn exo(&self) -> &[ExoFrame] {
        &self.exo
    }

    /// Every device's state at the last frame: force (N) or moment (N m, contact cuffs: the
    /// controller torque), length or coordinate value, speed, power absorbed (W).
    pub fn device_frames(&self) -> &[DeviceFrame] {
        &self.dframes
    }

    /// The residual `A x - b` per row of the last frame, with the row names: free coordinates
    /// (rad/s^2 or m/s^2, as SO), then per contact device `<device>:axis_moment` (N m) and,
    /// floating, `:force_x..z` (N) and `:moment_x..z` (N m), ground frame. NaN after an
    /// `InvalidInput` frame.
    pub fn residual(&self) -> impl Iterator<Item = (&str, f64)> {
        self.row_names.iter().map(|s| s.as_str()).zip(self.resid.iter().copied())
    }
}

impl ContactCuff {
    /// Number of nodes over all cuffs.
    pub fn interface_count_nodes(&self) -> usize {
        self.cuffs.iter().map(|c| c.nodes.len()).sum()
    }
}

/// Builds and solves frame `fi` of motion `mi` with the devices' contact unknowns; node forces
/// in `ws.node_force`.
pub fn solve_frame(engine: &Engine, ws: &mut ContactWorkspace, devices: &[Device], scratch: &mut [DeviceScratch], mi: usize, fi: usize) -> FrameStatus {
    let study = &engine.study;
    let model = &study.model;
    let mc = &engine.motions[mi];
    let motion = &study.motions[mi];
    let fr = &mc.frames[fi];
    let kin = &mc.kin[fi];
    let ctx = FrameContext {
        model,
        tree: &engine.tree,
        kin,
        q: &motion.states.q[fr.row],
        u: &motion.states.u[fr.row],
        time: fr.time,
        id_tau: &mc.id_tau[fi],
        gravity_tau: &mc.gravity_tau[fi],
    };
    let (nu, n0, m) = (engine.tree.nu, engine.actuators.len(), engine.free.len());
    let (mm, nn) = ws.size;
    let ContactWorkspace {
        solver,
        a,
        b,
        bb,
        lam,
        v,
        g,
        rhs,
        t,
        projector,
        ah0,
        x0,
        x,
        xf,
        resid,
        lower,
        upper,
        weights,
        scale,
        row_scale,
        gen,
        col,
        exo,
        node_force,
        row_names,
        dframes,
        carrier,
        first_row,
        ..
    } = ws;
    a.iter_mut().for_each(|v| *v = 0.0);
    for j in 0..n0 {
        a[j * mm..j * mm + m].copy_from_slice(&fr.a[j * m..(j + 1) * m]);
    }
    b[..m].copy_from_slice(&fr.b);
    b[m..].iter_mut().for_each(|v| *v = 0.0);
    // Known forces of the other devices (a contact cuff's `evaluate` adds none: its torque
    // reaches the limb through the contact columns); every device's state for the outputs.
    gen.iter_mut().for_each(|g| *g = 0.0);
    for (di, d) in devices.iter().enumerate() {
        dframes[di] = d.evaluate(&ctx, &mut scratch[di], gen, col);
    }
    // Compliant cuffs: the exoskeleton settles on its node springs; their forces are known
    // forces on the limb (and the harness carries the rest of the exoskeleton's wrench).
    let mut placed = true;
    let mut settled = true;
    for (ci, c) in contact_devices(devices).enumerate().filter(|(_, c)| c.compliant()) {
        let ex = &mut exo[ci];
        placed &= c.place(kin, ex).is_some();
        settled &= c.settle(ex, c.assist.moment(&ctx));
        for (k, cuff) in c.cuffs.iter().enumerate() {
            for nf in &ex.nodes[k] {
                kin.add_point_force(&engine.tree, cuff.node, &nf.point, &nf.spring_force, gen);
                if let Some((hn, _)) = c.harness {
                    kin.add_point_force(&engine.tree, hn, &nf.point, &(-nf.spring_force), gen);
                }
            }
        }
    }
    if gen.iter().any(|g| *g != 0.0) {
        for r in 0..m {
            b[r] -= fr.p_free[r * nu..(r + 1) * nu].iter().zip(gen.iter()).map(|(p, g)| p * g).sum::<f64>();
        }
        // Constrained models: back onto the range of the body rows, as the runner does.
        if let Some(p) = &mc.projectors[fi] {
            p.project(&mut b[..m], projector);
        }
    }
    let mut j = n0;
    let mut row = m;
    // Rigid placements first (a carried joint turns with its carrier's distal segment).
    for (ci, c) in contact_devices(devices).enumerate().filter(|(_, c)| !c.compliant()) {
        let link = carrier[ci].map(|k| (exo[k].origin, exo[k].axis, exo[k].distal_rotation_rad));
        placed &= c.place_on(kin, &mut exo[ci], link).is_some();
    }
    for (ci, c) in contact_devices(devices).enumerate().filter(|(_, c)| !c.compliant()) {
        // The carrier's geometry (its axis row takes this joint's contacts too) and harness.
        let (link, harness) = match carrier[ci] {
            Some(k) => {
                let d = contact_devices(devices).nth(k).expect("carrier index");
                (Some((exo[k].origin, exo[k].axis, first_row[k], row_scale[k])), d.harness)
            }
            None => (None, c.harness),
        };
        let ex = &exo[ci];
        // Exo rows scaled by sqrt of the device's smallest criterion weight: with a large N_C the
        // dual curvature of these rows grows like 1/w, and the scaling keeps the Newton system
        // balanced against the muscles' rows (the constraints are the same).
        let sigma = row_scale[ci];
        let tau = c.assist.moment(&ctx);
        b[row] = sigma * tau;
        let nd = c.distal();
        for (k, cuff) in c.cuffs.iter().enumerate() {
            for nf in &ex.nodes[k] {
                for f in 0..cuff.facets {
                    let force = ContactCuff::ray(cuff, nf, f) * scale[j - n0];
                    col.iter_mut().for_each(|v| *v = 0.0);
                    kin.add_point_force(&engine.tree, cuff.node, &nf.point, &force, col);
                    // The harness carries the rest of the massless exoskeleton's wrench: the
                    // opposite force at the same point, on the harness body (nothing on ground).
                    if let Some((hn, _)) = harness {
                        kin.add_point_force(&engine.tree, hn, &nf.point, &(-force), col);
                    }
                    let cj = &mut a[j * mm..(j + 1) * mm];
                    for r in 0..m {
                        cj[r] = fr.p_free[r * nu..(r + 1) * nu].iter().zip(col.iter()).map(|(p, g)| p * g).sum();
                    }
                    let moment = (nf.point - ex.origin).cross(&force);
                    if k == nd {
                        cj[row] = sigma * ex.axis.dot(&moment);
                    }
                    if let Some((lo, la, lr, ls)) = link {
                        cj[lr] = ls * la.dot(&(nf.point - lo).cross(&force));
                    }
                    if c.harness.is_none() && link.is_none() {
                        for d in 0..3 {
                            cj[row + 1 + d] = sigma * force[d];
                            cj[row + 4 + d] = sigma * moment[d];
                        }
                    }
                    j += 1;
                }
            }
        }
        row += c.rows();
    }
    debug_assert_eq!((j, row), (nn, mm));
    for k in n0..nn {
        ah0[(k - n0) * m..(k - n0 + 1) * m].copy_from_slice(&a[k * mm..k * mm + m]);
    }
    ah0[(nn - n0) * m..].copy_from_slice(&b[..m]);
    decouple_rows(a, b, mm, n0, m, g, rhs, t);
    let valid = fr.valid && placed;
    x0.copy_from_slice(x);
    let mut pass = 0;
    let status = if valid {
        loop {
            let prob = Problem { weights: Some(weights), ..Problem::new(a, mm, nn, b, lower, upper, study.exponent) };
            let mut sol = solver.solve(&prob, x);
            // A stalled dual (contact columns weighted far from the muscles' when N_C is large):
            // alternate the two well-scaled blocks a few times (muscles with the contacts fixed,
            // contacts with the muscles fixed), then re-solve the whole problem warm started there.
            // Only the whole problem's own KKT test can report the frame solved.
            if sol.status == SolveStatus::MaxIterations {
                let cols = nn - n0;
                let mut certified = false;
                for _ in 0..10 {
                    // Muscles, contacts fixed: b_h - A_hc x_c on the free-coordinate rows.
                    for r in 0..m {
                        bb[r] = b[r] - (0..cols).map(|k| a[(n0 + k) * mm + r] * x[n0 + k]).sum::<f64>();
                    }
                    let pm = Problem::new(&fr.a, m, n0, &bb[..m], &lower[..n0], &upper[..n0], study.exponent);
                    let sa = solver.solve(&pm, &mut x[..n0]);
                    lam[..m].copy_from_slice(&solver.multipliers()[..m]);
                    // Contacts, muscles fixed: b - A_m x_m on every row.
                    for r in 0..mm {
                        bb[r] = b[r] - (0..n0).map(|k| a[k * mm + r] * x[k]).sum::<f64>();
                    }
                    let pc = Problem {
                        weights: Some(&weights[n0..]),
                        ..Problem::new(&a[n0 * mm..], mm, cols, &bb[..mm], &lower[n0..], &upper[n0..], study.exponent)
                    };
                    let sc = solver.solve(&pc, &mut x[n0..]);
                    // KKT of the whole problem at x: one multiplier vector for every column. The
                    // muscle block fixes the free-coordinate rows' multipliers (lam_A); the contact
                    // block's (lam_B) may split differently between dependent rows, so look for
                    // exo-row multipliers d with A_c^T [lam_A; lam_B,exo + d] = A_c^T lam_B, i.e.
                    // A_exo^T d = -A_h^T (lam_A - lam_B,h) (least squares over the contact columns);
                    // certified when that leaves every contact column's dual value unchanged.
                    let lb = solver.multipliers();
                    let rr = mm - m;
                    let mut vmax = 0.0f64;
                    for k in 0..cols {
                        let cj = &a[(n0 + k) * mm..(n0 + k + 1) * mm];
                        v[k] = (0..m).map(|r| cj[r] * (lam[r] - lb[r])).sum::<f64>();
                        let cb: f64 = (0..mm).map(|r| cj[r] * lb[r]).sum();
                        vmax = vmax.max(v[k].abs()).max(cb.abs());
                    }
                    g.iter_mut().for_each(|e| *e = 0.0);
                    rhs.iter_mut().for_each(|e| *e = 0.0);
                    for k in 0..cols {
                        let ce = &a[(n0 + k) * mm + m..(n0 + k + 1) * mm];
                        for i in 0..rr {
                            rhs[i] -= ce[i] * v[k];
                            for j in 0..rr {
                                g[i * rr + j] += ce[i] * ce[j];
                            }
                        }
                    }
                    let solved = solve_spd(&mut g[..rr * rr], &mut rhs[..rr], rr);
                    let worst = (0..cols)
                        .map(|k| {
                            let ce = &a[(n0 + k) * mm + m..(n0 + k + 1) * mm];
                            (v[k] + (0..rr).map(|i| ce[i] * rhs[i]).sum::<f64>()).abs()
                        })
                        .fold(0.0f64, f64::max);
                    if sa.status == SolveStatus::Optimal && sc.status == SolveStatus::Optimal && solved && worst <= 1e-9 * vmax.max(1e-300) {
                        certified = true;
                        sol = sc;
                        break;
                    }
                }
                if !certified {
                    sol = solver.solve(&prob, x);
                }
            }
            // No exoskeleton torque and aligned axes: every contact set that balances the
            // exoskeleton does no virtual work on the body (the exoskeleton follows any body motion
            // without turning its joint), so zero contact forces are optimal and the frame is the
            // muscles' problem alone. Its dual is degenerate at that kink (all contact columns
            // clamped), which the dual Newton iteration may not certify: solve the reduced problem.
            let aligned = contact_devices(devices).all(|c| c.misalignment_m.norm() == 0.0);
            if sol.status != SolveStatus::Optimal && aligned && b[m..].iter().all(|v| *v == 0.0) {
                x[n0..].iter_mut().for_each(|v| *v = 0.0);
                let reduced = Problem::new(&fr.a, m, n0, &b[..m], &lower[..n0], &upper[..n0], study.exponent);
                sol = solver.solve(&reduced, &mut x[..n0]);
            }
            // Still stalled: decide feasibility exactly with the linear program (p = 1) on the same
            // rows and cones (the same feasible set; its phase 1 is a simplex, which does not stall
            // like the dual). Infeasible there: the frame is infeasible, its controls the
            // least-squares compromise; feasible there: the frame stays not converged.
            let mut status = sol.status;
            if status == SolveStatus::MaxIterations {
                xf.iter_mut().for_each(|v| *v = 0.0);
                let lp = Problem::new(a, mm, nn, b, lower, upper, 1.0);
                if solver.solve(&lp, xf).status == SolveStatus::Infeasible {
                    x.copy_from_slice(xf);
                    status = SolveStatus::Infeasible;
                }
            }
            // Infeasible: the least-squares compromise depends on the rows' basis, so decide it
            // again on the body's own rows (the transform undone exactly, the same warm start).
            if status == SolveStatus::Infeasible && pass == 0 && t.iter().any(|v| *v != 0.0) {
                for k in n0..nn {
                    a[k * mm..k * mm + m].copy_from_slice(&ah0[(k - n0) * m..(k - n0 + 1) * m]);
                }
                b[..m].copy_from_slice(&ah0[(nn - n0) * m..]);
                t.iter_mut().for_each(|v| *v = 0.0);
                x.copy_from_slice(x0);
                pass = 1;
                continue;
            }
            frame_residual(a, b, x, mm, nn, m, row_scale, t, devices, resid);
            break match status {
                SolveStatus::Optimal => FrameStatus::Solved,
                SolveStatus::Infeasible => FrameStatus::Infeasible(row_names.iter().cloned().zip(resid.iter().copied()).collect()),
                SolveStatus::MaxIterations => FrameStatus::NotConverged,
                SolveStatus::InvalidInput => FrameStatus::InvalidInput,
            };
        }
    } else {
        FrameStatus::InvalidInput
    };
    if status == FrameStatus::InvalidInput {
        x.iter_mut().for_each(|v| *v = 0.0);
        resid.iter_mut().for_each(|v| *v = f64::NAN);
    }
    // A compliant exoskeleton that did not settle: the frame is not converged.
    let status = if !settled && status == FrameStatus::Solved { FrameStatus::NotConverged } else { status };
    // Node forces from the ray weights (compliant cuffs: their springs).
    let (mut j, mut k0) = (n0, 0);
    for (ci, c) in contact_devices(devices).enumerate() {
        for (k, cuff) in c.cuffs.iter().enumerate() {
            for nf in &exo[ci].nodes[k] {
                if c.compliant() {
                    node_force[k0] = nf.spring_force;
                    k0 += 1;
                    continue;
                }
                let mut f = Vec3::zeros();
                for r in 0..cuff.facets {
                    f += ContactCuff::ray(cuff, nf, r) * (x[j] * scale[j - n0]);
                    j += 1;
                }
                node_force[k0] = f;
                k0 += 1;
            }
        }
    }
    status
}

/// Replaces the free-coordinate rows `h` of the frame problem (`mm x nn`, column-major, muscles
/// in the first `n0` columns, exoskeleton rows `e` from row `m`) by `h - T e`, with `T` the
/// least-squares fit of the contact columns' free-coordinate entries by their exoskeleton-row
/// entries (`T = A_hc A_ec^T (A_ec A_ec^T)^+`, into `t`, `m x R` row-major). Same feasible set
/// and optimum (an invertible row combination; the muscle columns have no exoskeleton-row
/// entries, so they are unchanged). Why: with a large N_C a contact column's dual value
/// `a_hc^T l_h + a_ec^T l_e` is the tiny `p w x^(p-1)`, the difference of two large terms
/// (the contacts carry the exoskeleton torque into the body's rows, where the muscles set
/// `l_h`): at N_C = 1e6 N it lost ~1e-4 of its value to rounding and the dual stalled. Aligned,
/// the contacts' body rows are combinations of the exoskeleton rows, so after the transform
/// their entries there vanish and their dual values no longer cancel.
#[allow(clippy::too_many_arguments)]
fn decouple_rows(a: &mut [f64], b: &mut [f64], mm: usize, n0: usize, m: usize, g: &mut [f64], rhs: &mut [f64], t: &mut [f64]) {
    let rr = mm - m;
    let nn = a.len() / mm.max(1);
    t.iter_mut().for_each(|v| *v = 0.0);
    if rr == 0 || m == 0 {
        return;
    }
    let g = &mut g[..rr * rr];
    g.iter_mut().for_each(|v| *v = 0.0);
    for k in n0..nn {
        let ce = &a[k * mm + m..(k + 1) * mm];
        for i in 0..rr {
            for j in 0..rr {
                g[i * rr + j] += ce[i] * ce[j];
            }
        }
    }
    if !cholesky_in_place(g, rr) {
        return;
    }
    for r in 0..m {
        let rh = &mut rhs[..rr];
        rh.iter_mut().for_each(|v| *v = 0.0);
        for k in n0..nn {
            let (ah, ce) = (a[k * mm + r], &a[k * mm + m..(k + 1) * mm]);
            for i in 0..rr {
                rh[i] += ce[i] * ah;
            }
        }
        cholesky_solve(g, rh, rr);
        t[r * rr..(r + 1) * rr].copy_from_slice(rh);
    }
    // What is left of an entry at rounding level (a body row that is a combination of the
    // exoskeleton rows, as aligned) is set to zero: it is noise of `A` itself, and multiplied by
    // the muscles' multipliers it would perturb the contacts' tiny dual values again.
    for k in n0..nn {
        for r in 0..m {
            let (mut s, mut mag) = (0.0, a[k * mm + r].abs());
            for i in 0..rr {
                let v = t[r * rr + i] * a[k * mm + m + i];
                s += v;
                mag += v.abs();
            }
            let v = a[k * mm + r] - s;
            a[k * mm + r] = if v.abs() <= 64.0 * f64::EPSILON * mag { 0.0 } else { v };
        }
    }
    for r in 0..m {
        b[r] -= (0..rr).map(|i| t[r * rr + i] * b[m + i]).sum::<f64>();
    }
}

/// `resid = A x - b` of a frame problem (`mm x nn`, column-major) on the original rows: the
/// free-coordinate rows un-transformed (`+ T e`, see [`decouple_rows`]), the exoskeleton rows
/// (from row `m`) divided by their device's row scale, so they are in N m and N.
#[allow(clippy::too_many_arguments)]
fn frame_residual(a: &[f64], b: &[f64], x: &[f64], mm: usize, nn: usize, m: usize, row_scale: &[f64], t: &[f64], devices: &[Device], resid: &mut [f64]) {
    for (r, v) in resid.iter_mut().enumerate() {
        *v = -b[r];
    }
    for j in 0..nn {
        if x[j] != 0.0 {
            for (r, v) in resid.iter_mut().enumerate() {
                *v += a[j * mm + r] * x[j];
            }
        }
    }
    let rr = mm - m;
    for r in 0..m {
        let s: f64 = (0..rr).map(|i| t[r * rr + i] * resid[m + i]).sum();
        resid[r] += s;
    }
    let mut row = m;
    for (ci, c) in contact_devices(devices).enumerate() {
        for v in &mut resid[row..row + c.rows()] {
            *v /= row_scale[ci];
        }
        row += c.rows();
    }
}

/// The joint reaction of the study's `joint` at the solved frame `fi` (ground/requested frame, N).
pub fn frame_reaction(engine: &Engine, ws: &mut ContactWorkspace, devices: &[Device], mi: usize, fi: usize) -> Option<[f64; 3]> {
    let study = &engine.study;
    let model = &study.model;
    let (mc, motion) = (&engine.motions[mi], &study.motions[mi]);
    let fr = &mc.frames[fi];
    let (q, u) = (&motion.states.q[fr.row], &motion.states.u[fr.row]);
    let (tree, paths, acts) = (&engine.tree, &engine.paths, &engine.actuators);
    let ContactWorkspace { jr, x, node_force, exo, .. } = ws;
    let (solver, row, pd, req) = jr.as_mut()?;
    for a in acts {
        if let ActuatorKind::Muscle { path, .. } | ActuatorKind::Path { path, .. } = &a.kind {
            pd[*path].compute_geometry(model, &paths.paths[*path], &mc.kin[fi], q);
            pd[*path].compute_forces(model, tree, &paths.paths[*path], &mc.kin[fi], q);
        }
    }
    let fpc = &fr.force_per_control;
    let pd = &*pd;
    let known = mc.known_loads.as_ref().map(|k| &k[fi]);
    let (x, node_force, exo) = (&*x, &*node_force, &*exo);
    let mut apply = |kin: &KinematicsData, loads: &mut AppliedLoads| {
        crate::runner::add_recruited_loads(loads, known, acts, x, fpc, pd, model, tree, kin);
        let mut k0 = 0;
        for (ci, c) in contact_devices(devices).enumerate() {
            let (mut sf, mut sm) = (Vec3::zeros(), Vec3::zeros());
            for (k, cuff) in c.cuffs.iter().enumerate() {
                for nf in &exo[ci].nodes[k] {
                    let f = node_force[k0];
                    loads.add_point_force(cuff.node, &nf.point, &f);
                    sf += f;
                    sm += nf.point.cross(&f);
                    k0 += 1;
                }
            }
            // The harness (a carried joint's: its carrier's) takes the rest of the (massless)
            // exoskeleton's wrench.
            let harness = match &c.carried_by {
                Some(name) => contact_devices(devices).find(|d| &d.name == name).and_then(|d| d.harness),
                None => c.harness,
            };
            if let Some((hn, _)) = harness {
                let w = &mut loads.node_wrench[hn.idx()];
                w.f -= sf;
                w.m -= sm;
            }
        }
    };
    solver.solve(model, tree, fr.time, q, u, &mut apply, std::slice::from_ref(req), row);
    Some([row[0][0], row[0][1], row[0][2]])
}

/// Evaluates a design's devices (some of them contact cuffs) on motion `mi`.
pub fn evaluate_motion(engine: &Engine, ws: &mut ContactWorkspace, devices: &[Device], mi: usize) -> ContactEvaluation {
    let mc = &engine.motions[mi];
    let nf = mc.frames.len();
    let nu = engine.tree.nu;
    let n0 = engine.actuators.len();
    let p = engine.study.exponent;
    let mut scratch: Vec<DeviceScratch> = devices.iter().map(|d| d.scratch(nu)).collect();
    ws.x.iter_mut().for_each(|v| *v = 0.0);
    let mut ev = ContactEvaluation::default();
    let mut cuff_info = Vec::new();
    for c in contact_devices(devices) {
        for cuff in &c.cuffs {
            ev.cuffs.push(CuffMetrics { name: format!("{}:{}", c.name, cuff.body_name), ..Default::default() });
            cuff_info.push((cuff.nodes.len(), cuff.mu, cuff.node_area_m2, cuff.ppt_kpa));
            for k in 0..cuff.nodes.len() {
                ev.node_names.push(format!("{}:{}_n{}", c.name, cuff.body_name, k + 1));
            }
        }
    }
    let mut above = vec![0usize; cuff_info.len()];
    let nmet = engine.study.metabolics.muscles.len();
    let (mut met_samples, mut met_rates) = (vec![Default::default(); nmet], vec![0.0; nmet]);
    let (mut eff, mut meff) = (vec![0.0; nf], vec![0.0; nf]);
    for fi in 0..nf {
        let status = solve_frame(engine, ws, devices, &mut scratch, mi, fi);
        if status != FrameStatus::Solved {
            ev.failed_frames += 1;
        }
        eff[fi] = ws.x.iter().zip(&ws.weights).map(|(v, w)| w * v.abs().powf(p)).sum();
        meff[fi] = ws.x[..n0].iter().zip(&engine.actuators).filter(|(_, a)| matches!(a.kind, ActuatorKind::Muscle { .. })).map(|(v, _)| v.abs().powf(p)).sum();
        // Per-node normal and shear (normal along the exo cuff's inward normal).
        let (mut normals, mut press, mut forces) = (Vec::with_capacity(ws.node_force.len()), Vec::new(), Vec::new());
        let (mut k0, mut cu) = (0, 0);
        for (ci, c) in contact_devices(devices).enumerate() {
            for (k, _) in c.cuffs.iter().enumerate() {
                let (nodes, mu, area, ppt) = cuff_info[cu];
                let cm = &mut ev.cuffs[cu];
                let peak_n = (0..nodes).map(|i| ws.node_force[k0 + i].norm()).fold(0.0, f64::max);
                let mut over = false;
                for i in 0..nodes {
                    let f = ws.node_force[k0 + i];
                    let nfr = &ws.exo[ci].nodes[k][i];
                    let fnorm = f.dot(&nfr.normal);
                    let shear = (f - nfr.normal * fnorm).norm();
                    let pk = if area > 0.0 { fnorm / area * 1e-3 } else { 0.0 };
                    cm.peak_node_force_n = cm.peak_node_force_n.max(f.norm());
                    cm.peak_normal_n = cm.peak_normal_n.max(fnorm);
                    cm.peak_pressure_kpa = cm.peak_pressure_kpa.max(pk);
                    cm.max_cone_excess_n = cm.max_cone_excess_n.max(shear - mu * fnorm);
                    if fnorm > 1e-6 * peak_n.max(1e-300) && fnorm > 0.0 {
                        cm.max_shear_normal = cm.max_shear_normal.max(shear / fnorm);
                    }
                    cm.peak_gap_m = cm.peak_gap_m.max((nfr.base - nfr.point).norm());
                    over |= ppt.is_some_and(|t| pk > t);
                    normals.push(fnorm);
                    press.push(pk);
                    forces.push([f.x, f.y, f.z]);
                }
                if over {
                    above[cu] += 1;
                }
                k0 += nodes;
                cu += 1;
            }
        }
        if let Some(r) = frame_reaction(engine, ws, devices, mi, fi) {
            ev.joint_reaction_peak = ev.joint_reaction_peak.max((r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt());
            ev.reaction.push(r);
        }
        ev.time.push(mc.frames[fi].time);
        ev.node_force.push(forces);
        ev.node_normal.push(normals);
        ev.node_pressure_kpa.push(press);
        ev.activation.push(ws.x[..n0].to_vec());
        ev.device.push(ws.dframes.iter().map(|d| [d.force, d.length, d.speed, d.power_w]).collect());
        ev.metabolic_total_w.push(engine.metabolic_rate_at(mi, fi, &ws.x[..n0], &mut met_samples, &mut met_rates));
        ev.metabolic_rate_w.push(met_rates.clone());
        ev.status.push(status);
    }
    for (cm, a) in ev.cuffs.iter_mut().zip(&above) {
        cm.fraction_above_ppt = if nf > 0 { *a as f64 / nf as f64 } else { 0.0 };
    }
    ev.effort = integrate(&ev.time, &eff);
    ev.muscle_effort = integrate(&ev.time, &meff);
    ev
}

/// Writes the node forces and pressures over time (`interfaces_<motion>.csv` of a contact
/// design): `time`, then per node `<node>_fx,_fy,_fz` (ground, N), `<node>_normal_N` and
/// `<node>_pressure_kPa`, then `status`.
pub fn write_interfaces(ev: &ContactEvaluation, out: &mut dyn Write) -> std::io::Result<()> {
    write!(out, "time")?;
    for n in &ev.node_names {
        write!(out, ",{n}_fx,{n}_fy,{n}_fz,{n}_normal_N,{n}_pressure_kPa")?;
    }
    writeln!(out, ",status")?;
    for (fi, t) in ev.time.iter().enumerate() {
        write!(out, "{t}")?;
        for (k, f) in ev.node_force[fi].iter().enumerate() {
            write!(out, ",{},{},{},{},{}", f[0], f[1], f[2], ev.node_normal[fi][k], ev.node_pressure_kpa[fi][k])?;
        }
        let s = match &ev.status[fi] {
            FrameStatus::Solved => "solved".to_string(),
            FrameStatus::Infeasible(r) => {
                let worst = r.iter().fold(("", 0.0f64), |w, (n, v)| if v.abs() > w.1.abs() { (n.as_str(), *v) } else { w });
                format!("infeasible({}={:e})", worst.0, worst.1)
            }
            FrameStatus::NotConverged => "not_converged".into(),
            FrameStatus::InvalidInput => "invalid_input".into(),
        };
        writeln!(out, ",{s}")?;
    }
    Ok(())
}

/// A design with contact cuffs evaluated for the runner ([`Engine::evaluate_motion_in`] calls
/// this when a device is a [`ContactCuff`]): metrics (effort, activations, muscle energy, joint
/// reaction, interface peaks over the nodes and the `contact_*` metrics) and, when asked, the
/// series with one interface slot per node, the devices' states and power, and the metabolic
/// rates (as the runner: rigid-tendon samples of the recruited activations). A device set the
/// contact recruitment cannot run (an SO-controlled device) fails every frame; such studies are
/// refused when read.
pub fn runner_evaluation(engine: &Engine, devices: &[Device], mi: usize, with_series: bool) -> crate::runner::Evaluation {
    use crate::runner::{Evaluation, Series};
    let mc = &engine.motions[mi];
    let nf = mc.frames.len();
    let mut ws = match ContactWorkspace::new(engine, devices) {
        Ok(ws) => ws,
        Err(_) => return Evaluation { failed_frames: nf, metrics: crate::objective::Metrics { effort: f64::INFINITY, ..Default::default() }, series: None },
    };
    let ev = evaluate_motion(engine, &mut ws, devices, mi);
    let n0 = engine.actuators.len();
    let mut m =
        crate::objective::Metrics { effort: ev.effort, muscle_effort: ev.muscle_effort, joint_reaction_peak: ev.joint_reaction_peak, ..Default::default() };
    let (mut maxact, mut mpow, mut jr2) = (vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]);
    let (mut fsq, mut dpow) = (vec![0.0; nf], vec![0.0; nf]);
    for fi in 0..nf {
        let fr = &mc.frames[fi];
        for (j, a) in engine.actuators.iter().enumerate() {
            if matches!(a.kind, ActuatorKind::Muscle { .. }) {
                let xj = ev.activation[fi][j];
                maxact[fi] = f64::max(maxact[fi], xj);
                mpow[fi] += (xj * fr.force_per_control[j] * mc.actuator_speed[fi][j]).abs();
            }
        }
        if let Some(r) = ev.reaction.get(fi) {
            jr2[fi] = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        }
        // Devices (none adds SO controls beside contact cuffs): as the runner's frame metrics.
        for d in &ev.device[fi] {
            fsq[fi] += d[0] * d[0];
            dpow[fi] += d[3].abs();
            m.device_peak_power = m.device_peak_power.max(d[3].abs());
        }
    }
    m.device_force_squared = integrate(&ev.time, &fsq);
    m.device_energy = integrate(&ev.time, &dpow);
    m.metabolic_energy = integrate(&ev.time, &ev.metabolic_total_w);
    m.max_activation_mean = if nf > 0 { maxact.iter().sum::<f64>() / nf as f64 } else { 0.0 };
    m.max_activation_peak = maxact.iter().fold(0.0, |a, b| a.max(*b));
    m.muscle_energy = integrate(&ev.time, &mpow);
    m.joint_reaction_rss = integrate(&ev.time, &jr2).sqrt();
    for c in &ev.cuffs {
        m.device_interface_peak = m.device_interface_peak.max(c.peak_node_force_n);
        m.device_interface_pressure_peak = m.device_interface_pressure_peak.max(c.peak_pressure_kpa);
        m.contact_pressure_peak = m.contact_pressure_peak.max(c.peak_pressure_kpa);
        m.contact_above_ppt_fraction = m.contact_above_ppt_fraction.max(c.fraction_above_ppt);
        m.contact_shear_normal_peak = m.contact_shear_normal_peak.max(c.max_shear_normal);
    }
    if engine.study.objective.joint.is_some() && contact_devices(devices).any(|c| c.misalignment_m.norm() > 0.0) {
        let aligned: Vec<Device> = devices
            .iter()
            .map(|d| match d {
                Device::ContactCuff(c) => Device::ContactCuff(ContactCuff { misalignment_m: Vec3::zeros(), ..c.clone() }),
                other => other.clone(),
            })
            .collect();
        let e0 = evaluate_motion(engine, &mut ws, &aligned, mi);
        m.contact_reaction_change = ev.joint_reaction_peak - e0.joint_reaction_peak;
    }
    let series = with_series.then(|| {
        let mut se = Series {
            time: ev.time.clone(),
            control_names: engine.actuators.iter().map(|a| a.name.clone()).collect(),
            controls: ev.activation.clone(),
            device_names: devices.iter().map(|d| d.name().to_string()).collect(),
            reaction: ev.reaction.clone(),
            metabolic_muscle_names: engine.study.metabolics.muscles.clone(),
            ..Default::default()
        };
        let slots: Vec<_> = (0..devices.len()).map(|di| engine.interface_slots(di)).collect();
        se.interface_names = slots.iter().map(|s| s.iter().map(|(n, _)| n.clone()).collect()).collect();
        se.interface_areas_m2 = slots.iter().map(|s| s.iter().map(|(_, a)| *a).collect()).collect();
        let nmet = engine.study.metabolics.muscles.len();
        for fi in 0..nf {
            let mut k0 = 0;
            let per_dev: Vec<Vec<[f64; 3]>> = devices
                .iter()
                .map(|d| match d {
                    Device::ContactCuff(c) => {
                        let n = c.interface_count_nodes();
                        let v = ev.node_force[fi][k0..k0 + n].to_vec();
                        k0 += n;
                        v
                    }
                    _ => vec![[0.0; 3]; d.interface_count()],
                })
                .collect();
            se.interfaces.push(per_dev);
            let mut k0 = 0;
            se.interface_normals_n.push(
                devices
                    .iter()
                    .map(|d| match d {
                        Device::ContactCuff(c) => {
                            let n = c.interface_count_nodes();
                            let v = ev.node_normal[fi][k0..k0 + n].to_vec();
                            k0 += n;
                            v
                        }
                        _ => Vec::new(),
                    })
                    .collect(),
            );
        }
        se.device = ev.device.clone();
        se.metabolic_rate_w = ev.metabolic_rate_w.clone();
        se.metabolic_total_w = ev.metabolic_total_w.clone();
        se.metabolic_energy_j = (0..nmet).map(|k| integrate(&se.time, &se.metabolic_rate_w.iter().map(|r| r[k]).collect::<Vec<_>>())).collect();
        se
    });
    let _ = n0;
    Evaluation { metrics: m, failed_frames: ev.failed_frames, series }
}

/// Solves the symmetric positive semidefinite `n x n` system `g y = r` in place (Cholesky with a
/// relative pivot floor: dependent directions get `y = 0`); `y` in `r`. False if `g` is not finite.
fn solve_spd(g: &mut [f64], r: &mut [f64], n: usize) -> bool {
    if !r.iter().all(|v| v.is_finite()) || !cholesky_in_place(g, n) {
        return false;
    }
    cholesky_solve(g, r, n);
    true
}

/// Cholesky factor `L` (lower triangle of `g`, row-major `n x n`) of a symmetric positive
/// semidefinite matrix, with a relative pivot floor (1e-14 of the largest diagonal): dependent
/// directions get a zero column. False if `g` is not finite.
fn cholesky_in_place(g: &mut [f64], n: usize) -> bool {
    if !g.iter().all(|v| v.is_finite()) {
        return false;
    }
    let dmax = (0..n).map(|i| g[i * n + i]).fold(0.0f64, f64::max);
    for j in 0..n {
        let mut d = g[j * n + j] - (0..j).map(|k| g[j * n + k] * g[j * n + k]).sum::<f64>();
        let dead = d <= 1e-14 * dmax;
        if dead {
            d = 0.0;
        }
        let l = d.sqrt();
        g[j * n + j] = l;
        for i in j + 1..n {
            let s = g[i * n + j] - (0..j).map(|k| g[i * n + k] * g[j * n + k]).sum::<f64>();
            g[i * n + j] = if dead { 0.0 } else { s / l };
        }
    }
    true
}

/// Solves `L L^T y = r` with the factor of [`cholesky_in_place`] (zero pivots give `y = 0` in
/// their direction); `y` in `r`.
fn cholesky_solve(g: &[f64], r: &mut [f64], n: usize) {
    for i in 0..n {
        let l = g[i * n + i];
        let s = r[i] - (0..i).map(|k| g[i * n + k] * r[k]).sum::<f64>();
        r[i] = if l > 0.0 { s / l } else { 0.0 };
    }
    for i in (0..n).rev() {
        let l = g[i * n + i];
        let s = r[i] - (i + 1..n).map(|k| g[k * n + i] * r[k]).sum::<f64>();
        r[i] = if l > 0.0 { s / l } else { 0.0 };
    }
}
