//! Seed 003's equivalent-force prediction of the ground reaction in single support (running):
//! with one foot on the ground and no measured GRF, the ground reaction on that foot is the
//! wrench that makes the six residual generalized forces of the root (pelvis) joint zero —
//! whole-body Newton-Euler: the pelvis residuals of inverse dynamics without ground reaction,
//! transported to the stance foot and expressed as a force at the centre of pressure on the
//! ground plane plus a free moment.
//!
//! ```toml
//! ground = "equivalent_force"
//! [equivalent_force]
//! feet = ["calcn_r", "calcn_l"]
//! # per foot, points in its body (default its origin); the lowest decides stance
//! contact_points_m = [[[0.0, -0.01, 0.0], [0.18, -0.01, 0.0]], [[0.0, -0.01, 0.0], [0.18, -0.01, 0.0]]]
//! stance_height_m = 0.05     # a foot is in stance while a contact point is this close to the ground
//! ground_height_m = 0.0
//! # or a foot-contact schedule instead of the threshold:
//! # schedule = [{ start_s = 0.71, end_s = 0.93, foot = "calcn_r" }]
//! ```
//!
//! Per motion sample the kinematics (q, u) are the prescribed curves and the accelerations the
//! derivative of the natural quintic spline through the u samples — the hybrid loop's targets —
//! so with every root coordinate prescribed the predicted wrench makes the root rows of the
//! recruitment need no residual at the samples. Free coordinates enter with the motion's
//! accelerations (the prediction is made once, before the run). In flight no force is applied.
//!
//! Double support (two feet in contact: both below the threshold, or overlapping schedule
//! intervals) is split by a smooth transition, as in Ren et al. 2008's smooth transition
//! assumption: over a double-support run of samples, from the last single-support sample before
//! it (`t_s`) to the first after it (`t_e`), the trailing foot (the one in single support
//! before; else the one that leaves contact after) carries the share
//! `w(t) = 1 - (3 s^2 - 2 s^3)`, `s = (t - t_s) / (t_e - t_s)` (C1, 1 at `t_s` and 0 at `t_e`,
//! so it joins both single supports continuously), the leading foot `1 - w`; a run with no
//! single support on either side is split evenly. The root rows of a spatial force are the
//! same for every body below the root, so the whole-body wrench (force F, moment M_O about the
//! ground origin) is split exactly: foot k gets `w_k F` at its centre of pressure `c_k` (its
//! lowest contact point projected on the ground plane) plus the free moment
//! `w_k (M_O - sum_j c_j x w_j F)`, and the two feet together still zero the root residuals.
//! (Ren's method also shapes each force component and the CoP path; here only the share.)
//! Each foot's wrench enters the model as one `PrescribedForce` (force, centre of pressure and
//! free moment in ground, piecewise linear in time through the samples).

use serde::Deserialize;
use sinew_analyses::motion::assemble_couplers;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_dynamics::inverse::{inverse_dynamics, AppliedLoads, DynamicsData};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::function::Function;
use sinew_model::math::spatial::{Transform, Vec3};
use sinew_model::{BodyId, Force, ForceKind, Model, PrescribedForceParams};

/// `[equivalent_force]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EquivalentForceSpec {
    /// Foot bodies that can be in stance.
    pub feet: Vec<String>,
    /// Per foot, the points (body frame, m) whose lowest height decides stance; default the origin.
    #[serde(default)]
    pub contact_points_m: Option<Vec<Vec<[f64; 3]>>>,
    /// Stance threshold on the contact point's height above the ground, m.
    #[serde(default)]
    pub stance_height_m: Option<f64>,
    /// Ground plane height (ground y), m.
    #[serde(default)]
    pub ground_height_m: f64,
    /// Foot-contact schedule (instead of the threshold).
    #[serde(default)]
    pub schedule: Vec<StanceSpec>,
}

/// One stance interval of the schedule.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StanceSpec {
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Foot body.
    pub foot: String,
}

/// How the stance foot is chosen.
#[derive(Clone, Debug)]
pub enum StanceRule {
    /// The foot whose contact point is below this height above the ground, m (the lower one if both).
    Height(f64),
    /// Intervals `[start, end]` s with the foot index.
    Schedule(Vec<(f64, f64, usize)>),
}

/// Checked settings.
#[derive(Clone, Debug)]
pub struct EquivalentForceSettings {
    /// Foot bodies.
    pub feet: Vec<BodyId>,
    /// Contact points per foot in its body, m (the lowest decides stance).
    pub contact_points_m: Vec<Vec<Vec3>>,
    /// Stance rule.
    pub stance: StanceRule,
    /// Ground plane height, m.
    pub ground_height_m: f64,
}

impl EquivalentForceSettings {
    /// Checks a spec against the model.
    pub fn from_spec(s: &EquivalentForceSpec, model: &Model) -> Result<Self, String> {
        if s.feet.is_empty() {
            return Err("feet must name at least one body".into());
        }
        let mut feet = Vec::new();
        for f in &s.feet {
            match model.body_id(f) {
                Some(b) if b != BodyId(0) => feet.push(b),
                _ => return Err(format!("foot '{f}': no body of that name in the model")),
            }
        }
        let contact_points_m = match &s.contact_points_m {
            None => vec![vec![Vec3::zeros()]; feet.len()],
            Some(p) if p.len() == feet.len() && p.iter().all(|f| !f.is_empty()) && p.iter().flatten().flatten().all(|v| v.is_finite()) => {
                p.iter().map(|f| f.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect()).collect()
            }
            Some(p) => return Err(format!("contact_points_m needs a non-empty list of finite points per foot ({} feet, {} lists)", feet.len(), p.len())),
        };
        if !s.ground_height_m.is_finite() {
            return Err("ground_height_m must be finite".into());
        }
        let stance = match (s.stance_height_m, s.schedule.is_empty()) {
            (Some(h), true) if h.is_finite() && h > 0.0 => StanceRule::Height(h),
            (Some(h), true) => return Err(format!("stance_height_m must be positive and finite, is {h}")),
            (None, false) => {
                let mut iv = Vec::new();
                for st in &s.schedule {
                    let Some(k) = s.feet.iter().position(|f| *f == st.foot) else { return Err(format!("schedule: foot '{}' is not in feet", st.foot)) };
                    if !(st.start_s.is_finite() && st.end_s.is_finite() && st.end_s >= st.start_s) {
                        return Err(format!("schedule: interval {} .. {} s of '{}' must be finite and increasing", st.start_s, st.end_s, st.foot));
                    }
                    iv.push((st.start_s, st.end_s, k));
                }
                StanceRule::Schedule(iv)
            }
            (Some(_), false) => return Err("give stance_height_m or schedule, not both".into()),
            (None, true) => return Err("needs stance_height_m or a schedule".into()),
        };
        Ok(EquivalentForceSettings { feet, contact_points_m, stance, ground_height_m: s.ground_height_m })
    }
}

/// The predicted ground reaction per motion sample.
#[derive(Clone, Debug)]
pub struct EquivalentGround {
    /// Foot bodies.
    pub feet: Vec<BodyId>,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Lowest contact-point height above the ground per sample and foot, m.
    pub foot_height_m: Vec<Vec<f64>>,
    /// Stance foot index per sample (None: flight; in double support the foot with the larger share).
    pub stance: Vec<Option<usize>>,
    /// Feet in contact per sample (two or more: double support).
    pub contact: Vec<Vec<bool>>,
    /// Whole-body ground force (all feet), ground, N.
    pub force_n: Vec<Vec3>,
    /// Whole-body centre of pressure on the ground plane, ground, m.
    pub cop_m: Vec<Vec3>,
    /// Whole-body free moment (about `cop_m`), ground, N m.
    pub torque_nm: Vec<Vec3>,
    /// Per sample and foot: its share of the whole-body wrench (0 off contact, 1 in single support).
    pub share: Vec<Vec<f64>>,
    /// Per sample and foot: its force, ground, N.
    pub foot_force_n: Vec<Vec<Vec3>>,
    /// Per sample and foot: its centre of pressure on the ground plane, ground, m.
    pub foot_cop_m: Vec<Vec<Vec3>>,
    /// Per sample and foot: its free moment about its centre of pressure, ground, N m.
    pub foot_torque_nm: Vec<Vec<Vec3>>,
    /// Root (pelvis) residual generalized forces without ground reaction per sample (the six
    /// root coordinates, in model order), N m or N.
    pub root_residual: Vec<[f64; 6]>,
    /// The six root coordinates.
    pub root_coords: [usize; 6],
}

/// The six coordinates of the joint between ground and the rest of the model.
pub fn root_coordinates(model: &Model) -> Result<[usize; 6], String> {
    let roots: Vec<_> = model.joints.iter().filter(|j| j.parent == BodyId(0) && j.dof() == 6).collect();
    match roots.as_slice() {
        [j] => {
            let c: Vec<usize> = j.coord_ids().map(|c| c.idx()).collect();
            Ok([c[0], c[1], c[2], c[3], c[4], c[5]])
        }
        [] => Err("the model has no 6-dof joint to ground (the equivalent force needs a free-floating root)".into()),
        _ => Err("the model has several 6-dof joints to ground".into()),
    }
}

/// Solves the 6x6 system `a x = b` (Gaussian elimination with partial pivoting); None if singular.
fn solve6(a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    let mut m: Vec<f64> = a.iter().flatten().copied().collect();
    super::solve_small(&mut m, &mut b, 6).then_some(b)
}

/// Predicts the ground reaction at every sample of `motion` (see the module docs).
pub fn equivalent_ground_force(model: &Model, motion: &PreparedMotion, s: &EquivalentForceSettings) -> Result<EquivalentGround, String> {
    let root = root_coordinates(model)?;
    let tree = Tree::new(model);
    let nu = tree.nu;
    let states = motion.states(model);
    let mut targets = Vec::with_capacity(nu);
    for c in 0..nu {
        let col: Vec<f64> = states.u.iter().map(|u| u[c]).collect();
        if col.iter().all(|v| *v == col[0]) {
            targets.push(None);
        } else {
            targets.push(Some(DataSpline::natural_quintic(&states.time, &col).map_err(|e| format!("acceleration spline of speed {c}: {e}"))?));
        }
    }
    let mut kin = KinematicsData::new(&tree);
    let mut dd = DynamicsData::new(&tree);
    let mut loads = AppliedLoads::new(&tree);
    let (mut q, mut u, mut udot, mut tau, mut unit) = (vec![0.0; nu], vec![0.0; nu], vec![0.0; nu], vec![0.0; nu], vec![0.0; nu]);
    let h = s.ground_height_m;
    let mut out = EquivalentGround {
        feet: s.feet.clone(),
        time_s: Vec::new(),
        stance: Vec::new(),
        contact: Vec::new(),
        foot_height_m: Vec::new(),
        force_n: Vec::new(),
        cop_m: Vec::new(),
        torque_nm: Vec::new(),
        share: Vec::new(),
        foot_force_n: Vec::new(),
        foot_cop_m: Vec::new(),
        foot_torque_nm: Vec::new(),
        root_residual: Vec::new(),
        root_coords: root,
    };
    for &t in &motion.time {
        for (c, curve) in motion.coords.iter().enumerate() {
            q[c] = curve.eval(t, 0);
            u[c] = curve.eval(t, 1);
            udot[c] = targets[c].as_ref().map_or(0.0, |sp| sp.eval(t, 1));
        }
        assemble_couplers(model, &mut q, &mut u);
        kin.update_positions(&tree, &q);
        kin.update_velocities(&tree, &u);
        loads.clear();
        sinew_dynamics::force::apply_state_forces(model, t, &tree, &kin, &q, &u, &mut loads);
        inverse_dynamics(&tree, &kin, &q, &u, &udot, true, Some(&loads), &mut dd, &mut tau);
        let residual: [f64; 6] = std::array::from_fn(|r| tau[root[r]]);
        let heights: Vec<f64> = s
            .feet
            .iter()
            .zip(&s.contact_points_m)
            .map(|(b, pts)| pts.iter().map(|p| kin.station_in_ground(tree.node_of(*b), p).y - h).fold(f64::INFINITY, f64::min))
            .collect();
        let contact: Vec<bool> = match &s.stance {
            StanceRule::Height(th) => heights.iter().map(|z| z < th).collect(),
            StanceRule::Schedule(iv) => (0..s.feet.len()).map(|k| iv.iter().any(|(a, b, f)| *f == k && t >= *a && t <= *b)).collect(),
        };
        // The foot whose unit forces give the root rows: the lowest in contact.
        let stance = (0..s.feet.len()).filter(|&k| contact[k]).min_by(|&a, &b| heights[a].total_cmp(&heights[b]));
        // Each foot's centre of pressure in double support: its lowest contact point on the plane.
        let projections: Vec<Vec3> = s
            .feet
            .iter()
            .zip(&s.contact_points_m)
            .map(|(b, pts)| {
                let p =
                    pts.iter().map(|p| kin.station_in_ground(tree.node_of(*b), p)).min_by(|a, b| a.y.total_cmp(&b.y)).expect("contact points are not empty");
                Vec3::new(p.x, h, p.z)
            })
            .collect();
        let (mut f, mut cop, mut m, mut m_origin) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        if let Some(k) = stance {
            let node = tree.node_of(s.feet[k]);
            // Generalized force on the root rows of a unit spatial force (moment about the
            // ground origin, then force) on the stance foot.
            let mut a = [[0.0; 6]; 6];
            for j in 0..6 {
                unit.iter_mut().for_each(|v| *v = 0.0);
                let mut e = Vec3::zeros();
                e[j % 3] = 1.0;
                let (mo, fo) = if j < 3 { (e, Vec3::zeros()) } else { (Vec3::zeros(), e) };
                kin.add_spatial_force(&tree, node, &mo, &fo, &mut unit);
                for r in 0..6 {
                    a[r][j] = unit[root[r]];
                }
            }
            let w = solve6(a, residual).ok_or_else(|| format!("t = {t} s: the root rows of the stance foot's wrench are singular"))?;
            let m_o = Vec3::new(w[0], w[1], w[2]);
            f = Vec3::new(w[3], w[4], w[5]);
            // Centre of pressure on the plane y = h: the point where the moment of F leaves only
            // a vertical free moment; with no vertical force, the contact point's projection.
            let foot = kin.station_in_ground(node, &s.contact_points_m[k][0]);
            cop =
                if f.y.abs() > 1e-9 * (1.0 + f.norm()) { Vec3::new((m_o.z + h * f.x) / f.y, h, (h * f.z - m_o.x) / f.y) } else { Vec3::new(foot.x, h, foot.z) };
            m = m_o - cop.cross(&f);
            m_origin = m_o;
        }
        out.time_s.push(t);
        out.stance.push(stance);
        out.contact.push(contact);
        out.foot_cop_m.push(projections);
        out.foot_torque_nm.push(vec![m_origin; s.feet.len()]);
        out.foot_height_m.push(heights);
        out.force_n.push(f);
        out.cop_m.push(cop);
        out.torque_nm.push(m);
        out.root_residual.push(residual);
    }
    out.split_between_feet();
    Ok(out)
}

/// The smooth transition share of the trailing foot at `s` in [0, 1] of a double-support run.
fn trailing_share(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    1.0 - (3.0 * s * s - 2.0 * s * s * s)
}

impl EquivalentGround {
    /// Fills `share`, `foot_force_n`, `foot_cop_m`, `foot_torque_nm` from the whole-body wrench
    /// (`foot_torque_nm` holds the moment about the ground origin on entry; see the module docs).
    fn split_between_feet(&mut self) {
        let (n, nf) = (self.time_s.len(), self.feet.len());
        let in_contact = |i: usize| (0..nf).filter(|&k| self.contact[i][k]).count();
        let mut share = vec![vec![0.0; nf]; n];
        let mut i = 0;
        while i < n {
            match in_contact(i) {
                0 => i += 1,
                1 => {
                    share[i][self.stance[i].expect("one foot in contact")] = 1.0;
                    i += 1;
                }
                _ => {
                    let i0 = i;
                    while i < n && in_contact(i) >= 2 {
                        i += 1;
                    }
                    let i1 = i - 1;
                    let feet: Vec<usize> = (0..nf).filter(|&k| self.contact[i0][k]).collect();
                    let before = (i0 > 0 && in_contact(i0 - 1) == 1).then(|| self.stance[i0 - 1]).flatten().filter(|k| feet.contains(k));
                    let after = (i1 + 1 < n && in_contact(i1 + 1) == 1).then(|| self.stance[i1 + 1]).flatten();
                    let trailing = before.or_else(|| after.and_then(|a| feet.iter().copied().find(|&k| k != a)));
                    let (ts, te) = (self.time_s[i0.saturating_sub(1)], self.time_s[(i1 + 1).min(n - 1)]);
                    for (r, row) in share.iter_mut().enumerate().take(i1 + 1).skip(i0) {
                        let here: Vec<usize> = (0..nf).filter(|&k| self.contact[r][k]).collect();
                        match (trailing, feet.len()) {
                            (Some(tr), 2) if here.len() == 2 && here.contains(&tr) && te > ts => {
                                let w = trailing_share((self.time_s[r] - ts) / (te - ts));
                                let lead = if here[0] == tr { here[1] } else { here[0] };
                                row[tr] = w;
                                row[lead] = 1.0 - w;
                            }
                            _ => here.iter().for_each(|&k| row[k] = 1.0 / here.len() as f64),
                        }
                    }
                }
            }
        }
        self.foot_force_n = vec![vec![Vec3::zeros(); nf]; n];
        for i in 0..n {
            let (f, m_o) = (self.force_n[i], self.foot_torque_nm[i][0]);
            let mut torques = vec![Vec3::zeros(); nf];
            if in_contact(i) == 1 {
                // Single support: the whole-body centre of pressure and free moment.
                let k = self.stance[i].expect("one foot in contact");
                self.foot_force_n[i][k] = f;
                self.foot_cop_m[i][k] = self.cop_m[i];
                torques[k] = self.torque_nm[i];
            } else if in_contact(i) >= 2 {
                let mut rest = m_o;
                for k in 0..nf {
                    self.foot_force_n[i][k] = f * share[i][k];
                    rest -= self.foot_cop_m[i][k].cross(&self.foot_force_n[i][k]);
                }
                for k in 0..nf {
                    torques[k] = rest * share[i][k];
                }
                // The foot with the larger share names the sample's stance.
                self.stance[i] = (0..nf).max_by(|&a, &b| share[i][a].total_cmp(&share[i][b]));
            }
            self.foot_torque_nm[i] = torques;
        }
        self.share = share;
    }
}

impl EquivalentGround {
    /// Adds one `PrescribedForce` per foot (`equivalent_grf_<foot>`: its force, centre of
    /// pressure and free moment in ground, piecewise linear through the samples, zero off contact).
    pub fn add_to_model(&self, model: &mut Model) -> Result<(), String> {
        if self.time_s.len() < 2 {
            return Err("the motion needs at least two samples".into());
        }
        for (k, &foot) in self.feet.iter().enumerate() {
            let col = |sel: &dyn Fn(usize) -> f64| -> Result<Function, String> {
                Function::piecewise_linear(self.time_s.clone(), (0..self.time_s.len()).map(sel).collect()).map_err(|e| e.to_string())
            };
            let vec3 = |v: &Vec<Vec<Vec3>>| -> Result<Box<[Function; 3]>, String> {
                let f = |d: usize| col(&|i| v[i][k][d]);
                Ok(Box::new([f(0)?, f(1)?, f(2)?]))
            };
            let name = format!("equivalent_grf_{}", model.bodies[foot.idx()].name);
            model.forces.push(Force {
                name,
                type_name: "PrescribedForce".into(),
                applies_force: true,
                kind: ForceKind::Prescribed(Box::new(PrescribedForceParams {
                    body: foot,
                    frame_in_body: Transform::identity(),
                    force_is_global: true,
                    point_is_global: true,
                    force: Some(vec3(&self.foot_force_n)?),
                    point: Some(vec3(&self.foot_cop_m)?),
                    torque: Some(vec3(&self.foot_torque_nm)?),
                })),
            });
        }
        Ok(())
    }
}
