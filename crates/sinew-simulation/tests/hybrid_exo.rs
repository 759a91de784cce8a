//! A passive exoskeleton segment (2 kg, free joint) tied to a prescribed thigh by three stiff
//! straps (1e6 N/m per axis) moves with the thigh within 1 mm, and its straps carry its weight
//! and inertia as a rigid weld would: the straps' net force equals `m (a_com - g)` of the welded
//! segment, and the hip torque recruited for the thigh equals static optimization's on the
//! welded model, both within 1 % of the weld's (after the straps' first 50 ms of settling). Models and motion:
//! `tests/data/hybrid/`, written by `scripts/make_hybrid_exo_model.py`.

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::{run_static_optimization, SoSettings};
use sinew_model::io::osim::load_osim;
use sinew_model::math::spatial::Vec3;
use sinew_simulation::hybrid::controller::{ControlLaw, Controller};
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::strap::Strap;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridResult, HybridSpec, Recruitment};
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hybrid")
}

fn prepared(model: &sinew_model::Model) -> PreparedMotion {
    let p = data().join("hip_swing.mot");
    let t = sinew_model::io::table::Table::read(&p).unwrap();
    let m = map_table_with(model, &t, &p, true).unwrap();
    PreparedMotion::new(model, &m, None, MissingCoordinate::Zero, &p).unwrap()
}

/// Frames before this are the straps' initial settling, s.
const SETTLE_S: f64 = 0.05;

/// The free-exoskeleton model on its three straps with `controllers`: (simulator, motion, result).
fn run_exo(controllers: &dyn Fn(&HybridModel) -> Vec<Controller>) -> (HybridModel, PreparedMotion, HybridResult) {
    let model = load_osim(&data().join("thigh_exo_free.osim")).unwrap();
    let motion = prepared(&model);
    let sim = HybridModel::new(model);
    let (thigh, exo) = (sim.tree.node_of(sim.model.body_id("thigh").unwrap()), sim.tree.node_of(sim.model.body_id("exo").unwrap()));
    let points = [Vec3::new(0.0, -0.1, 0.05), Vec3::new(0.0, -0.35, 0.05), Vec3::new(0.06, -0.25, 0.05)];
    let straps = points
        .iter()
        .enumerate()
        .map(|(i, p)| Strap {
            name: format!("strap{i}"),
            node_a: thigh,
            point_in_a_m: *p,
            node_b: exo,
            point_in_b_m: *p,
            stiffness_n_per_m: [1e6; 3],
            damping_n_s_per_m: [2e3; 3],
            rest_m: Vec3::zeros(),
        })
        .collect();
    let device = Device { straps, controllers: controllers(&sim) };
    let free: Vec<usize> = ["exo_rx", "exo_ry", "exo_rz", "exo_tx", "exo_ty", "exo_tz"].iter().map(|n| sim.model.coord_id(n).unwrap().idx()).collect();
    let spec = HybridSpec {
        free,
        so: SoSettings::default(),
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-8, max_step_s: None },
        t_initial_s: 0.0,
        t_final_s: 1.0,
        report_interval_s: None,
    };
    let res = run_hybrid(&sim, Some(&motion), &spec, &device, &sinew_simulation::Controls::zero(0), None).unwrap();
    (sim, motion, res)
}

#[test]
fn passive_exo_on_stiff_straps_moves_with_the_thigh_and_carries_its_weight_like_a_weld() {
    let (sim, motion, res) = run_exo(&|_| vec![]);
    // The rigid reference: the same segment welded to the thigh, static optimization.
    let weld = load_osim(&data().join("thigh_exo_weld.osim")).unwrap();
    let wmotion = prepared(&weld);
    let wsim = HybridModel::new(weld);
    let states = wmotion.states(&wsim.model);
    let so = run_static_optimization(&wsim.model, &wsim.tree, &wsim.paths, &states, &SoSettings::default()).unwrap();
    assert_eq!(so.time, res.time_s);
    let exo_body = &sim.model.bodies[sim.model.body_id("exo").unwrap().idx()];
    let (m, c) = (exo_body.mass_kg, exo_body.mass_center_m);
    let g = 9.80665;
    let hip = sim.model.coord_id("hip_flexion").unwrap().idx();
    let (mut disp, mut dforce, mut dtau, mut peak_tau) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (k, &t) in res.time_s.iter().enumerate() {
        // The exoskeleton starts on unloaded straps: skip their settling (period 5 ms, damping ratio 0.7).
        if t < SETTLE_S {
            continue;
        }
        for s in &res.straps[k] {
            disp = disp.max(s.displacement_m.iter().map(|v| v * v).sum::<f64>().sqrt());
        }
        // Net strap force on the exo, ground frame (thigh rotation about z by q).
        let (q, qd, qdd) = (motion.coords[hip].eval(t, 0), motion.coords[hip].eval(t, 1), motion.coords[hip].eval(t, 2));
        let (s, co) = q.sin_cos();
        let mut f = [0.0; 2];
        for st in &res.straps[k] {
            let [fx, fy, _] = st.force_on_exo_n;
            f[0] += co * fx - s * fy;
            f[1] += s * fx + co * fy;
        }
        let d1 = [-c.x * s - c.y * co, c.x * co - c.y * s];
        let d2 = [-(c.x * co - c.y * s), -(c.x * s + c.y * co)];
        let a = [qdd * d1[0] + qd * qd * d2[0], qdd * d1[1] + qd * qd * d2[1]];
        let want = [m * a[0], m * (a[1] + g)];
        dforce = dforce.max(((f[0] - want[0]).powi(2) + (f[1] - want[1]).powi(2)).sqrt());
        let tau = res.activation[k][0] * 100.0;
        let wtau = so.activation[k][0] * 100.0;
        dtau = dtau.max((tau - wtau).abs());
        peak_tau = peak_tau.max(wtau.abs());
    }
    println!(
        "exo on 3 straps (1e6 N/m), {} frames, {} steps: max strap displacement {:.3e} m; net strap force vs weld m(a-g): max {:.3e} N = {:.2e} of the weight; hip torque vs welded SO: max {:.3e} N m = {:.2e} of peak {:.2} N m",
        res.time_s.len(),
        res.steps,
        disp,
        dforce,
        dforce / (m * g),
        dtau,
        dtau / peak_tau,
        peak_tau
    );
    assert!(disp < 1e-3, "{disp}");
    assert!(dforce / (m * g) < 0.01, "{dforce}");
    assert!(dtau / peak_tau < 0.01, "{dtau}");
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

/// Interference reduction on the exo's rotation about the hip (lever of the lower strap's
/// x axis 0.35 m) takes over part of the moment the lower strap transmitted: its fore-aft
/// force RMS drops to at most 3/4 of the passive exoskeleton's (about 1/2 expected).
#[test]
fn interference_controller_reduces_the_fore_aft_strap_force() {
    let (_, _, passive) = run_exo(&|_| vec![]);
    let (_, _, ctl) = run_exo(&|sim| {
        vec![Controller {
            name: "interference".into(),
            actuated_coord: sim.model.coord_id("exo_rz").unwrap().idx(),
            law: ControlLaw::InterferenceReduction { strap: 1, axis: 0, gain_m: 0.35 },
            max_torque_nm: 50.0,
        }]
    });
    let fx = |r: &HybridResult| rms(r.time_s.iter().zip(&r.straps).filter(|(t, _)| **t >= SETTLE_S).map(|(_, s)| s[1].force_on_exo_n[0]));
    let torque = rms(ctl.controller_torque_nm.iter().map(|v| v[0]));
    println!(
        "lower strap fore-aft force RMS: passive {:.3} N, interference controller {:.3} N (controller torque RMS {:.3} N m)",
        fx(&passive),
        fx(&ctl),
        torque
    );
    assert!(fx(&ctl) < 0.75 * fx(&passive));
    assert!(torque > 0.0);
}

/// Assistance of 30 % of the hip torque, applied to the exo about the hip axis, reaches the
/// thigh through the straps: the recruited hip torque becomes the passive case's / 1.3
/// (tau_h + 0.3 tau_h = the same total), within 1 % of its peak.
#[test]
fn assistance_controller_takes_over_its_fraction_of_the_hip_torque() {
    let (_, _, passive) = run_exo(&|_| vec![]);
    let (_, _, ctl) = run_exo(&|sim| {
        vec![Controller {
            name: "assist".into(),
            actuated_coord: sim.model.coord_id("exo_rz").unwrap().idx(),
            law: ControlLaw::Assistance { coord: sim.model.coord_id("hip_flexion").unwrap().idx(), fraction: 0.3 },
            max_torque_nm: f64::INFINITY,
        }]
    });
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for k in 0..passive.time_s.len() {
        if passive.time_s[k] < SETTLE_S {
            continue;
        }
        let (p, a) = (passive.activation[k][0] * 100.0, ctl.activation[k][0] * 100.0);
        worst = worst.max((a - p / 1.3).abs());
        peak = peak.max(p.abs());
    }
    println!("hip torque with 30 % assistance vs passive / 1.3: max difference {worst:.3e} N m of peak {peak:.2} N m");
    assert!(worst < 0.01 * peak, "{worst}");
}

/// The exoskeleton declared as an `.osim` fragment (`exo_fragment.osim`: its body and FreeJoint)
/// merged into the thigh-only model gives the same model as `thigh_exo_free.osim`, and the same
/// hybrid run to the last bit; a fragment naming an unknown parent frame is refused by the
/// model reader, one without bodies or joints by the merge.
#[test]
fn exo_from_an_osim_fragment_equals_the_model_with_it() {
    use sinew_simulation::hybrid::exo::merge_osim_fragment;
    let (base, frag) = (data().join("thigh_only.osim"), data().join("exo_fragment.osim"));
    let text = merge_osim_fragment(&std::fs::read_to_string(&base).unwrap(), &base, &std::fs::read_to_string(&frag).unwrap(), &frag).unwrap();
    let merged = sinew_model::io::osim::parse_osim(&text, &base).unwrap();
    let direct = load_osim(&data().join("thigh_exo_free.osim")).unwrap();
    assert_eq!(merged.bodies.len(), direct.bodies.len());
    let names = |m: &sinew_model::Model| m.coordinates.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&merged), names(&direct));
    let run = |model: sinew_model::Model| {
        let motion = prepared(&model);
        let hm = HybridModel::new(model);
        let free: Vec<usize> = (1..7).collect();
        let spec = HybridSpec {
            free,
            so: SoSettings::default(),
            recruitment: Recruitment::OpenSimEffort,
            method: OdeMethod::FixedRk4 { step_s: 1e-3 },
            t_initial_s: 0.0,
            t_final_s: 0.2,
            report_interval_s: None,
        };
        run_hybrid(&hm, Some(&motion), &spec, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap()
    };
    let (a, b) = (run(merged), run(direct));
    assert_eq!(a.q, b.q);
    assert_eq!(a.activation, b.activation);
    println!("fragment-merged model: {} coordinates, hybrid run identical over {} frames", a.q[0].len(), a.time_s.len());
    // Bad fragments.
    let bad = std::fs::read_to_string(&frag).unwrap().replace("<socket_parent>/ground</socket_parent>", "<socket_parent>/bodyset/pelvis</socket_parent>");
    let t = merge_osim_fragment(&std::fs::read_to_string(&base).unwrap(), &base, &bad, &frag).unwrap();
    let e = sinew_model::io::osim::parse_osim(&t, &base).unwrap_err().to_string();
    assert!(e.contains("exo_free") && e.contains("does not exist"), "{e}");
    let empty = "<OpenSimDocument><Model name=\"x\"><BodySet><objects /></BodySet></Model></OpenSimDocument>";
    let e = merge_osim_fragment(&std::fs::read_to_string(&base).unwrap(), &base, empty, &frag).unwrap_err().to_string();
    assert!(e.contains("exo_fragment.osim") && e.contains("no bodies"), "{e}");
}

/// The coupled solve satisfies the partitioned equations of motion on every row: with the
/// prescribed accelerations (the motion's targets) and the free ones the hybrid integrates,
/// `M u-dot + C - g = tau_hip_motor + tau_straps` holds on the hip row and on all six exo rows
/// (inverse dynamics by recursive Newton-Euler, independent of the projected inverse the
/// hybrid uses), within 1e-9 of the largest term.
#[test]
fn recruitment_satisfies_the_coupled_equations_of_motion_on_every_row() {
    use sinew_simulation::hybrid::Recruiter;
    let model = load_osim(&data().join("thigh_exo_free.osim")).unwrap();
    let motion = prepared(&model);
    let hm = HybridModel::new(model);
    let device = sinew_simulation::hybrid::exo::read_exo(&data().join("exo_straps.toml"), &hm.model, &hm.tree).unwrap();
    let device = Device { straps: device.straps, controllers: vec![] };
    let free: Vec<usize> = (1..7).collect();
    let settings = SoSettings::default();
    let mut rec = Recruiter::new(&hm, &motion, &settings, &device, &free, Recruitment::OpenSimEffort).unwrap();
    let nu = hm.tree.nu;
    let mut y = rec.initial_state(0.2);
    // A state off the motion: the exo displaced by 0.5 mm and moving, so the straps pull.
    y[3] += 5e-4;
    y[6 + 2] += 0.05;
    let mut ydot = vec![0.0; 12];
    let mut kin = sinew_kinematics::KinematicsData::new(&hm.tree);
    let mut dd = sinew_dynamics::inverse::DynamicsData::new(&hm.tree);
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for t in [0.2, 0.35, 0.6] {
        rec.evaluate(t, &y, &mut ydot).unwrap();
        let (q, u) = (rec.q().to_vec(), rec.u().to_vec());
        let mut udot = vec![0.0; nu];
        udot[1..7].copy_from_slice(&ydot[6..12]);
        let mut act = vec![0.0; 1];
        rec.activations(&mut act);
        kin.update_positions(&hm.tree, &q);
        kin.update_velocities(&hm.tree, &u);
        let mut applied = vec![0.0; nu];
        for s in &device.straps {
            s.apply(&hm.tree, &kin, &mut applied);
        }
        applied[0] += act[0] * 100.0;
        let mut tau = vec![0.0; nu];
        // The prescribed hip's acceleration: SO's target (the spline through the u samples).
        let states = motion.states(&hm.model);
        let col: Vec<f64> = states.u.iter().map(|u| u[0]).collect();
        let target = sinew_model::math::data_spline::DataSpline::natural_quintic(&states.time, &col).unwrap().eval(t, 1);
        udot[0] = target;
        sinew_dynamics::inverse::inverse_dynamics(&hm.tree, &kin, &q, &u, &udot, true, None, &mut dd, &mut tau);
        for i in 0..nu {
            worst = worst.max((tau[i] - applied[i]).abs());
            scale = scale.max(applied[i].abs()).max(tau[i].abs());
        }
    }
    println!("coupled equations of motion: max |M u-dot + C - g - tau_applied| = {worst:.2e} (largest term {scale:.2e})");
    assert!(worst <= 1e-9 * scale, "{worst} vs {scale}");
}
