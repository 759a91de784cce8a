//! Property: inverse dynamics recovers the generalized forces that produced a motion.
//!
//! A 3-link spatial chain written inline as an `.osim` model:
//! - `j1`, a CustomJoint with two coordinates: `q1` about z (LinearFunction, slope 1) and `q2`,
//!   which drives a rotation about x **and** a translation along x through two SimmSplines of
//!   non-unit, non-constant slope (a Coupled coordinate);
//! - `j2`, a GimbalJoint (body-fixed XYZ, u = q-dot) with offset, rotated joint frames;
//! - `j3`, a CustomJoint with a rotation about a non-unit, non-axis direction and a translation.
//!
//! Every mobilizer here has u = q-dot (ball-like joints are left out on purpose: OpenSim's ID
//! tool, and sinew's, set u to the Euler-angle rates there, so the property does not hold
//! for them). The chain is driven by known generalized forces (a PD law towards smooth
//! references plus sinusoids, evaluated on the current state), integrated with explicit RK4
//! at 0.1 ms using the constrained forward dynamics (`ConstrainedSystem`), and q is sampled at
//! 1 kHz for 1 s. `run_inverse_dynamics` (no filter, natural quintic splines of q) must return
//! the applied forces. The first and last 30 samples (30 ms) are excluded: the natural spline
//! end conditions (3rd and 4th derivatives zero at the ends) distort q-ddot there.

use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::{MappedMotion, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::inverse::DynamicsData;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::parse_osim;
use sinew_model::{Model, MotionType};
use std::path::Path;

fn offset(name: &str, parent: &str, t: &str, o: &str) -> String {
    format!(
        r#"<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent><translation>{t}</translation><orientation>{o}</orientation></PhysicalOffsetFrame>"#
    )
}

fn axis(name: &str, coords: &str, dir: &str, function: &str) -> String {
    format!(r#"<TransformAxis name="{name}"><coordinates>{coords}</coordinates><axis>{dir}</axis>{function}</TransformAxis>"#)
}

fn linear(m: f64, b: f64) -> String {
    format!(r#"<LinearFunction name="function"><coefficients>{m} {b}</coefficients></LinearFunction>"#)
}

fn constant() -> String {
    r#"<Constant name="function"><value>0</value></Constant>"#.into()
}

fn spline(f: impl Fn(f64) -> f64) -> String {
    let x: Vec<f64> = (0..13).map(|i| -1.5 + 0.25 * i as f64).collect();
    let xs: Vec<String> = x.iter().map(|v| format!("{v}")).collect();
    let ys: Vec<String> = x.iter().map(|v| format!("{}", f(*v))).collect();
    format!(r#"<SimmSpline name="function"><x>{}</x><y>{}</y></SimmSpline>"#, xs.join(" "), ys.join(" "))
}

fn chain_model() -> Model {
    let body =
        |name: &str, m: f64, c: &str, i: &str| format!("<Body name=\"{name}\"><mass>{m}</mass><mass_center>{c}</mass_center><inertia>{i}</inertia></Body>");
    let coord = |name: &str| format!("<Coordinate name=\"{name}\"><default_value>0</default_value><range>-10 10</range></Coordinate>");
    let j1 = format!(
        r#"<CustomJoint name="j1"><socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>b1_offset</socket_child_frame>
        <coordinates>{}{}</coordinates><frames>{}{}</frames><SpatialTransform>{}{}{}{}{}{}</SpatialTransform></CustomJoint>"#,
        coord("q1"),
        coord("q2"),
        offset("ground_offset", "/ground", "0 0 0", "0 0 0"),
        offset("b1_offset", "/bodyset/b1", "0 0.05 0", "0 0 0"),
        axis("rotation1", "q1", "0 0 1", &linear(1.0, 0.0)),
        axis("rotation2", "q2", "1 0 0", &spline(|x| 0.7 * x + 0.15 * x * x - 0.05 * x * x * x)),
        axis("rotation3", "", "0 1 0", &constant()),
        axis("translation1", "q2", "1 0 0", &spline(|x| 0.03 * x + 0.02 * x * x)),
        axis("translation2", "", "0 1 0", &constant()),
        axis("translation3", "", "0 0 1", &constant()),
    );
    let j2 = format!(
        r#"<GimbalJoint name="j2"><socket_parent_frame>b1_offset</socket_parent_frame><socket_child_frame>b2_offset</socket_child_frame>
        <coordinates>{}{}{}</coordinates><frames>{}{}</frames></GimbalJoint>"#,
        coord("q3"),
        coord("q4"),
        coord("q5"),
        offset("b1_offset", "/bodyset/b1", "0.02 -0.3 0.01", "0.1 -0.2 0.3"),
        offset("b2_offset", "/bodyset/b2", "0 0.02 0", "0 0.1 0"),
    );
    let j3 = format!(
        r#"<CustomJoint name="j3"><socket_parent_frame>b2_offset</socket_parent_frame><socket_child_frame>b3_offset</socket_child_frame>
        <coordinates>{}{}</coordinates><frames>{}{}</frames><SpatialTransform>{}{}{}{}{}{}</SpatialTransform></CustomJoint>"#,
        coord("q6"),
        coord("q7"),
        offset("b2_offset", "/bodyset/b2", "0 -0.25 0", "0 0 0"),
        offset("b3_offset", "/bodyset/b3", "0 0 0", "0 0 0"),
        axis("rotation1", "q6", "0.3 0 1", &linear(1.0, 0.0)),
        axis("rotation2", "", "1 0 0", &constant()),
        axis("rotation3", "", "0 1 0", &constant()),
        axis("translation1", "q7", "0 1 0", &linear(1.0, 0.0)),
        axis("translation2", "", "1 0 0", &constant()),
        axis("translation3", "", "0 0 1", &constant()),
    );
    let text = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="chain3">
<Ground name="ground"/><gravity>0 -9.80665 0</gravity>
<BodySet name="bodyset"><objects>{}{}{}</objects></BodySet>
<JointSet name="jointset"><objects>{j1}{j2}{j3}</objects></JointSet>
</Model></OpenSimDocument>"#,
        body("b1", 2.0, "0.01 -0.15 0.02", "0.030 0.008 0.028 0.002 -0.001 0.003"),
        body("b2", 1.5, "-0.02 -0.12 0.01", "0.020 0.006 0.018 -0.001 0.002 0.001"),
        body("b3", 0.8, "0.03 -0.05 -0.02", "0.004 0.003 0.005 0.0005 0.0 -0.0004"),
    );
    parse_osim(&text, Path::new("chain3.osim")).unwrap()
}

/// Applied generalized force at (t, q, u): PD towards a smooth reference plus a sinusoid.
fn applied(t: f64, q: &[f64], u: &[f64], tau: &mut [f64]) {
    const K: [f64; 7] = [6.0, 4.0, 3.0, 3.0, 2.0, 1.0, 60.0];
    const C: [f64; 7] = [0.6, 0.5, 0.3, 0.3, 0.2, 0.1, 6.0];
    for i in 0..7 {
        let w = 2.0 + 0.7 * i as f64;
        let reference = 0.4 * (w * t + 0.3 * i as f64).sin() + if i == 6 { 0.05 } else { 0.0 };
        let feed = if i == 6 { 0.8 * 9.80665 } else { 0.5 * (1.3 * w * t).cos() };
        tau[i] = K[i] * (reference - q[i]) - C[i] * u[i] + feed;
    }
}

struct Integrator<'a> {
    model: &'a Model,
    tree: &'a Tree,
    kin: KinematicsData,
    dd: DynamicsData,
    sys: ConstrainedSystem,
    tau: Vec<f64>,
}

impl Integrator<'_> {
    /// u-dot at (t, q, u) under the applied forces.
    fn udot(&mut self, t: f64, q: &[f64], u: &[f64], out: &mut [f64]) {
        self.kin.update_positions(self.tree, q);
        self.kin.update_velocities(self.tree, u);
        assert!(self.sys.update(self.model, self.tree, &self.kin, q, u, t, &mut self.dd));
        applied(t, q, u, &mut self.tau);
        self.sys.accelerations(&self.tau, out);
    }
}

#[test]
fn inverse_dynamics_recovers_applied_forces_of_a_simulated_motion() {
    let model = chain_model();
    assert_eq!(model.nq(), 7);
    assert_eq!(model.coordinates[1].motion_type, MotionType::Coupled, "q2 drives splines: Coupled");
    let tree = Tree::new(&model);
    let nu = tree.nu;
    let mut it = Integrator {
        model: &model,
        tree: &tree,
        kin: KinematicsData::new(&tree),
        dd: DynamicsData::new(&tree),
        sys: ConstrainedSystem::new(&model, &tree),
        tau: vec![0.0; nu],
    };
    let (dt, sub, samples) = (1e-4, 10usize, 1001usize);
    let mut q = vec![0.1, -0.2, 0.15, -0.1, 0.2, 0.1, 0.05];
    let mut u = vec![0.0; nu];
    let mut time = Vec::with_capacity(samples);
    let mut qs: Vec<Vec<f64>> = vec![Vec::with_capacity(samples); nu];
    let mut taus = Vec::with_capacity(samples);
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; nu], vec![0.0; nu], vec![0.0; nu], vec![0.0; nu]);
    let (mut qt, mut ut) = (vec![0.0; nu], vec![0.0; nu]);
    let mut t = 0.0;
    for s in 0..samples {
        time.push(s as f64 * 1e-3);
        for i in 0..nu {
            qs[i].push(q[i]);
        }
        let mut tau = vec![0.0; nu];
        applied(time[s], &q, &u, &mut tau);
        taus.push(tau);
        if s + 1 == samples {
            break;
        }
        for _ in 0..sub {
            // RK4 on (q, u) with q-dot = u.
            it.udot(t, &q, &u, &mut k1);
            for i in 0..nu {
                qt[i] = q[i] + 0.5 * dt * u[i];
                ut[i] = u[i] + 0.5 * dt * k1[i];
            }
            let v2 = ut.clone();
            it.udot(t + 0.5 * dt, &qt, &ut, &mut k2);
            for i in 0..nu {
                qt[i] = q[i] + 0.5 * dt * v2[i];
                ut[i] = u[i] + 0.5 * dt * k2[i];
            }
            let v3 = ut.clone();
            it.udot(t + 0.5 * dt, &qt, &ut, &mut k3);
            for i in 0..nu {
                qt[i] = q[i] + dt * v3[i];
                ut[i] = u[i] + dt * k3[i];
            }
            let v4 = ut.clone();
            it.udot(t + dt, &qt, &ut, &mut k4);
            for i in 0..nu {
                q[i] += dt / 6.0 * (u[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                u[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += dt;
        }
        t = (s + 1) as f64 * 1e-3;
    }
    let span: Vec<f64> = qs.iter().map(|c| c.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b)) - c.iter().fold(f64::INFINITY, |a, b| a.min(*b))).collect();
    assert!(span.iter().all(|s| *s > 0.05), "every coordinate must move: ranges {span:?}");
    let mapped = MappedMotion { time: time.clone(), values: qs.into_iter().map(Some).collect(), speeds: vec![None; nu] };
    let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Default, Path::new("simulated.mot")).unwrap();
    let id = run_inverse_dynamics(&model, &tree, &prepared, None, None);
    assert_eq!(id.time.len(), samples);
    let edge = 30;
    let (mut worst, mut at, mut peak, mut worst_edge, mut worst_inner) = (0.0f64, String::new(), 0.0f64, 0.0f64, 0.0f64);
    #[allow(clippy::needless_range_loop)]
    for f in 0..samples {
        for c in 0..nu {
            let e = (id.tau[f][c] - taus[f][c]).abs();
            if f < edge || f >= samples - edge {
                worst_edge = worst_edge.max(e);
                continue;
            }
            peak = peak.max(taus[f][c].abs());
            if (100..samples - 100).contains(&f) {
                worst_inner = worst_inner.max(e);
            }
            if e > worst || e.is_nan() {
                worst = e;
                at = format!("{} at t={:.3}: ID {} applied {}", id.labels[c], id.time[f], id.tau[f][c], taus[f][c]);
            }
        }
    }
    println!("ID recovers applied forces: max error {worst:.3e} (N m or N; peak applied {peak:.2}) over samples {edge}..{}; samples 100..{}: {worst_inner:.3e}; within the first/last {edge} samples: {worst_edge:.3e}; worst: {at}; coordinate ranges {span:.3?}", samples - edge, samples - 100);
    assert!(worst < 1e-6, "{worst:.3e}: {at}");
}
