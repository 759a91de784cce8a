//! Contact spheres replacing the measured GRF in the hybrid loop on walking (gait10dof18musc,
//! the SO setup `sinew-analyses/tests/data/gait_so/g10_setup.xml`: its residual and reserve
//! actuators, 6 Hz filter, 0.6-1.4 s), every coordinate prescribed:
//! - once with the measured GRF (the setup's ExternalLoads, lab frame), once with six
//!   SmoothSphereHalfSpaceForce spheres per foot on calcn and toes (centres and radius of
//!   Falisse et al. 2019's gait model, its stiffness 1e6 Pa and dissipation 2 s/m) and no GRF;
//! - the trial is on a treadmill, so the sphere run uses the motion in the belt's frame
//!   (pelvis_tx + 1.15 m/s t: no acceleration changes); the ground plane's height is the one at
//!   which the spheres' mean vertical force over the window equals body weight (the IK feet
//!   stand up to ~2 cm off the force plates' surface);
//! - prints the pelvis residual actuators (FX, FY, MZ) with either ground and the muscle
//!   activation differences; asserts the physically necessary facts: no contact force (< 1 N)
//!   on a foot whose spheres are all >= 20 mm above the plane, and in mid-stance single support
//!   (measured vertical GRF > 0.8 body weight, other foot 0) the spheres' vertical force within
//!   50 % of the measured one. Residual and activation differences are printed, not bounded:
//!   the penetration follows the prescribed kinematics, so the spheres cannot reproduce the GRF.
//!
//! No generated reference: the measured GRF and sinew's own SO on it are the comparison.

use sinew_analyses::analyze_tool::{analyze_external_loads, analyze_model, so_settings};
use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::setup::{AnalysisSetup, AnalyzeInput, ToolSetup};
use sinew_dynamics::force::{apply_state_force, ForceSink};
use sinew_kinematics::{KinematicsData, NodeId};
use sinew_model::math::spatial::Vec3;
use sinew_simulation::hybrid::contact::add_ground_from_str;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use std::path::Path;

#[path = "common/foot_spheres.rs"]
mod foot_spheres;
use foot_spheres::{spheres_toml, SPHERES};

/// Treadmill belt speed, m/s (see the test).
const BELT_SPEED_MPS: f64 = 1.15;

/// Sums the forces the contact elements put on each foot (bodies other than ground).
struct FootForces<'a> {
    right: &'a [NodeId],
    force: [Vec3; 2],
}

impl ForceSink for FootForces<'_> {
    fn point_force(&mut self, node: NodeId, _p: &Vec3, f: &Vec3) {
        if node.idx() != 0 {
            let side = if self.right.contains(&node) { 0 } else { 1 };
            self.force[side] += f;
        }
    }
    fn moment(&mut self, _node: NodeId, _m: &Vec3) {}
    fn mobility_force(&mut self, _k: usize, _tau: f64) {}
}

fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|v| *v <= x).clamp(1, t.len() - 1);
    y[k - 1] + (y[k] - y[k - 1]) * (x - t[k - 1]) / (t[k] - t[k - 1])
}

#[test]
fn walking_with_foot_spheres_instead_of_measured_grf() {
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/gait_so/g10_setup.xml");
    let ToolSetup::Analyze(s) = ToolSetup::read(&p).unwrap() else { panic!("not an AnalyzeTool setup") };
    let model = analyze_model(&s, &Default::default()).unwrap();
    let external = analyze_external_loads(&s, &model).unwrap().map(std::sync::Arc::new);
    let an = s.analyses.iter().find(|a| matches!(a, AnalysisSetup::StaticOptimization { .. })).unwrap();
    let settings = so_settings(&s, an, external.clone()).unwrap();
    let AnalyzeInput::Coordinates { path, lowpass_hz } = &s.input else { panic!("g10 reads a coordinates file") };
    let table = sinew_model::io::table::Table::read(path).unwrap();
    let mapped = map_table_with(&model, &table, path, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, *lowpass_hz, MissingCoordinate::Zero, path).unwrap();
    // The trial is on a treadmill: a stance foot moves backwards with the belt (the right heel's
    // fore-aft velocity is -1.14 to -1.15 m/s in every mid-stance frame, 0.83-0.98 s). Contact
    // with a stationary ground half-space needs the motion in the belt's frame: the Galilean
    // shift pelvis_tx + v t changes no acceleration, muscle length or joint angle, so
    // activations and residual forces are comparable with the lab-frame GRF run.
    let mut belt_table = table.clone();
    let tx = belt_table.column_index("pelvis_tx").unwrap();
    for (x, t) in belt_table.columns[tx].iter_mut().zip(&table.time) {
        *x += BELT_SPEED_MPS * t;
    }
    let belt_mapped = map_table_with(&model, &belt_table, path, true).unwrap();
    let belt = PreparedMotion::new(&model, &belt_mapped, *lowpass_hz, MissingCoordinate::Zero, path).unwrap();
    let (t0, t1) = settings.time_range.unwrap();
    let spec = |so| HybridSpec {
        free: vec![],
        so,
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-6, max_step_s: None },
        t_initial_s: t0,
        t_final_s: t1,
        report_interval_s: None,
    };
    let grf_run = {
        let hm = HybridModel::new(model.clone());
        run_hybrid(&hm, Some(&prepared), &spec(settings.clone()), &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap()
    };
    // The force plates' surface: the GRF file's centre-of-pressure height.
    let el = external.as_ref().unwrap();
    let grf = sinew_model::io::table::Table::read(&el.data_file).unwrap();
    let plate_y = grf.column("ground_force_py").unwrap()[0];
    let weight_n = model.bodies.iter().map(|b| b.mass_kg).sum::<f64>() * 9.80665;
    // The ground plane's height: where the spheres' mean vertical force over the window, on the
    // prescribed kinematics, equals body weight (vertical momentum balance over the window; the
    // IK feet stand up to ~1 cm above or below the plates, so the plate height itself would
    // leave a stance foot floating).
    let hm0 = HybridModel::new(model.clone());
    let mean_fy = |h: f64| -> f64 {
        let mut m = model.clone();
        add_ground_from_str(&mut m, &spheres_toml(h), Path::new("g10_spheres.toml"), None).unwrap();
        let mut kin = KinematicsData::new(&hm0.tree);
        let mut total = 0.0;
        let tx = model.coord_id("pelvis_tx").unwrap().idx();
        for (k, &t) in grf_run.time_s.iter().enumerate() {
            let (mut q, mut u) = (grf_run.q[k].clone(), grf_run.u[k].clone());
            q[tx] = belt.coords[tx].eval(t, 0);
            u[tx] = belt.coords[tx].eval(t, 1);
            kin.update_positions(&hm0.tree, &q);
            kin.update_velocities(&hm0.tree, &u);
            let mut sink = FootForces { right: &[], force: [Vec3::zeros(); 2] };
            for id in model.forces.len()..m.forces.len() {
                apply_state_force(&m, sinew_model::ForceId(id as u32), t, &hm0.tree, &kin, &q, &u, &mut sink);
            }
            total += sink.force[1].y;
        }
        total / grf_run.time_s.len() as f64
    };
    let (mut lo, mut hi) = (plate_y - 0.05, plate_y + 0.05);
    assert!(mean_fy(lo) < weight_n && mean_fy(hi) > weight_n, "no ground height in +-5 cm of the plates carries the body weight");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mean_fy(mid) < weight_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let ground_y = 0.5 * (lo + hi);
    println!("ground plane at y = {ground_y:.4} m (force plates at {plate_y:.4} m): mean sphere Fy over the window {:.1} N = body weight", mean_fy(ground_y));
    let mut with_spheres = model.clone();
    add_ground_from_str(&mut with_spheres, &spheres_toml(ground_y), Path::new("g10_spheres.toml"), None).unwrap();
    let hm = HybridModel::new(with_spheres);
    let sph_run = run_hybrid(
        &hm,
        Some(&belt),
        &spec(sinew_analyses::so::SoSettings { external_loads: None, ..settings.clone() }),
        &Device::default(),
        &sinew_simulation::Controls::zero(0),
        None,
    )
    .unwrap();
    assert_eq!(grf_run.actuator_names, sph_run.actuator_names);
    assert_eq!(grf_run.time_s, sph_run.time_s);
    // Contact forces on each foot at the report times.
    let tree = &hm.tree;
    let right: Vec<NodeId> = ["calcn_r", "toes_r"].iter().map(|b| tree.node_of(hm.model.body_id(b).unwrap())).collect();
    let contact: Vec<_> = hm
        .model
        .forces
        .iter()
        .enumerate()
        .filter(|(_, f)| f.name.starts_with('s') && f.type_name == "SmoothSphereHalfSpaceForce")
        .map(|(i, _)| sinew_model::ForceId(i as u32))
        .collect();
    assert_eq!(contact.len(), 12);
    let mut kin = KinematicsData::new(tree);
    let idx = |n: &str| grf_run.actuator_names.iter().position(|a| a == n).unwrap();
    let residuals = [idx("FX"), idx("FY"), idx("MZ")];
    let muscles: Vec<usize> =
        (0..grf_run.actuator_names.len()).filter(|j| !residuals.contains(j) && !grf_run.actuator_names[*j].ends_with("_reserve")).collect();
    let (mut swing_max, mut stance_worst, mut n_swing, mut n_mid) = (0.0f64, 0.0f64, 0, 0);
    let (mut scrape_n, mut scrape_max) = (0, 0.0f64);
    let mut res_diff = [0.0f64; 3];
    let (mut res_ss, mut res_grf_ss) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut act_diff, mut act_ss, mut n_act) = (0.0f64, 0.0f64, 0);
    for (k, &t) in sph_run.time_s.iter().enumerate() {
        kin.update_positions(tree, &sph_run.q[k]);
        kin.update_velocities(tree, &sph_run.u[k]);
        let mut sink = FootForces { right: &right, force: [Vec3::zeros(); 2] };
        for &id in &contact {
            apply_state_force(&hm.model, id, t, tree, &kin, &sph_run.q[k], &sph_run.u[k], &mut sink);
        }
        let bottoms: Vec<f64> = ["r", "l"]
            .iter()
            .map(|side| {
                SPHERES
                    .iter()
                    .map(|(b, c)| {
                        let z = if *side == "l" { -c[2] } else { c[2] };
                        let node = tree.node_of(hm.model.body_id(&format!("{b}_{side}")).unwrap());
                        kin.station_in_ground(node, &Vec3::new(c[0], c[1], z)).y - 0.032 - ground_y
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let meas = [interp(&grf.time, grf.column("ground_force_vy").unwrap(), t), interp(&grf.time, grf.column("1_ground_force_vy").unwrap(), t)];
        for side in 0..2 {
            // Swing with every sphere at least 20 mm above the plane: no contact force (the smooth law's tanh transition, hertz_smoothing 300 /m, still gives ~2 N per sphere at 5 mm).
            if meas[side] == 0.0 && bottoms[side] > 0.02 {
                swing_max = swing_max.max(sink.force[side].norm());
                n_swing += 1;
            }
            // Swing in the data but a sphere touches (the IK toe clearance is below the
            // stance foot's sphere depth): counted, not bounded.
            if meas[side] == 0.0 && sink.force[side].y > 10.0 {
                scrape_n += 1;
                scrape_max = scrape_max.max(sink.force[side].norm());
            }
            if meas[side] > 0.8 * weight_n && meas[1 - side] == 0.0 {
                stance_worst = stance_worst.max((sink.force[side].y - meas[side]).abs() / meas[side]);
                n_mid += 1;
            }
        }
        for (d, &j) in residuals.iter().enumerate() {
            res_diff[d] = res_diff[d].max((sph_run.activation[k][j] - grf_run.activation[k][j]).abs());
            res_ss[d] += sph_run.activation[k][j].powi(2);
            res_grf_ss[d] += grf_run.activation[k][j].powi(2);
        }
        for &j in &muscles {
            let d = (sph_run.activation[k][j] - grf_run.activation[k][j]).abs();
            act_diff = act_diff.max(d);
            act_ss += d * d;
            n_act += 1;
        }
        println!(
            "t {t:.3}: spheres Fx [{:.0}, {:.0}] Fy [{:.0}, {:.0}] N, measured [{:.0}, {:.0}]; residual FX FY MZ with GRF [{:.1}, {:.1}, {:.1}] with spheres [{:.1}, {:.1}, {:.1}]",
            sink.force[0].x, sink.force[1].x, sink.force[0].y, sink.force[1].y, meas[0], meas[1],
            grf_run.activation[k][residuals[0]], grf_run.activation[k][residuals[1]], grf_run.activation[k][residuals[2]],
            sph_run.activation[k][residuals[0]], sph_run.activation[k][residuals[1]], sph_run.activation[k][residuals[2]]
        );
    }
    println!("g10 walking {t0}-{t1} s, {} frames, body weight {weight_n:.0} N: spheres vs measured GRF", sph_run.time_s.len());
    let n = sph_run.time_s.len() as f64;
    let rms = |v: f64| (v / n).sqrt();
    println!("  swing with every sphere > 20 mm above the plane ({n_swing} foot-frames): max |F| of the spheres {swing_max:.2e} N");
    println!("  swing in the data but a sphere touching (toe scrape): {scrape_n} foot-frames, max |F| {scrape_max:.0} N");
    println!("  mid-stance single support ({n_mid} foot-frames, measured Fy > 0.8 BW): max relative vertical-force difference {stance_worst:.3}");
    println!(
        "  pelvis residuals RMS with GRF: FX {:.1} N, FY {:.1} N, MZ {:.1} N m; with spheres: FX {:.1}, FY {:.1}, MZ {:.1}; max |difference| FX {:.1}, FY {:.1}, MZ {:.1}",
        rms(res_grf_ss[0]), rms(res_grf_ss[1]), rms(res_grf_ss[2]), rms(res_ss[0]), rms(res_ss[1]), rms(res_ss[2]), res_diff[0], res_diff[1], res_diff[2]
    );
    println!("  muscle activations ({} muscles): RMS difference {:.3}, max |difference| {act_diff:.3}", muscles.len(), (act_ss / n_act as f64).sqrt());
    assert!(sph_run.status.iter().filter(|s| **s != sinew_analyses::so::FrameStatus::Solved).count() == 0, "every frame recruited with the spheres");
    assert!(n_swing >= 3 && swing_max < 1.0, "contact force on a foot in the air: {swing_max} N");
    assert!(n_mid >= 10 && stance_worst < 0.5, "mid-stance vertical force off by {stance_worst} of the measured");
}
