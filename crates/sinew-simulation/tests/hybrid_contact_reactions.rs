//! Joint reactions of the hybrid loop with foot contact spheres (issue 14): gait10dof18musc
//! walking (the SO setup `sinew-analyses/tests/data/gait_so/g10_setup.xml`: its residual and
//! reserve actuators, 6 Hz filter, 0.6-1.4 s; motion in the treadmill belt's frame as in
//! `hybrid_contact_walking.rs`), every coordinate prescribed, no measured GRF, twelve
//! SmoothSphereHalfSpaceForce spheres from an exo-file `[ground]` declaration. The loop's joint
//! reactions (`hybrid_joint_reactions` on the model with the spheres) are compared with sinew's
//! JointReaction analysis (`run_joint_reaction`, what `sinew joint-reaction` runs) on the model
//! WITHOUT spheres, given (1) the loop's recruited actuator forces as a forces table and (2) the
//! spheres' forces as OpenSim ExternalLoads: per foot segment (calcn, toes) the sum of its
//! spheres' forces applied at the ground origin plus their moment about it, written to a `.mot`
//! at the report times (read back through `ExternalLoads::load`, the natural cubic spline through
//! those rows). Tolerance: 1e-9 relative (|difference| / (1 + the reaction's peak magnitude)).
//!
//! No generated reference: both sides are sinew's own, each checked against OpenSim 4.6 by its
//! conformance test (SmoothSphereHalfSpaceForce, JointReaction, SO).

use sinew_analyses::analyze_tool::{analyze_model, so_settings};
use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::motion::{map_table_with, MissingCoordinate, States};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::setup::{AnalysisSetup, AnalyzeInput, ToolSetup};
use sinew_dynamics::force::{apply_state_force, ForceSink};
use sinew_kinematics::{KinematicsData, NodeId};
use sinew_model::io::table::Table;
use sinew_model::math::spatial::Vec3;
use sinew_simulation::hybrid::contact::add_ground_from_str;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::reactions::{hybrid_joint_reactions, peak_reaction_force_n};
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use std::io::Write;
use std::path::Path;

#[path = "common/foot_spheres.rs"]
mod foot_spheres;
use foot_spheres::spheres_toml;

/// Treadmill belt speed, m/s (`hybrid_contact_walking.rs`).
const BELT_SPEED_MPS: f64 = 1.15;
/// Ground height, m: where `hybrid_contact_walking.rs` finds the spheres' mean vertical force equal to body weight.
const GROUND_HEIGHT_M: f64 = 0.0146;

/// Per node: the force and its moment about the ground origin (ground node skipped).
struct Wrenches {
    force: Vec<Vec3>,
    moment: Vec<Vec3>,
}

impl ForceSink for Wrenches {
    fn point_force(&mut self, node: NodeId, p: &Vec3, f: &Vec3) {
        if node.idx() != 0 {
            self.force[node.idx()] += f;
            self.moment[node.idx()] += p.cross(f);
        }
    }
    fn moment(&mut self, node: NodeId, m: &Vec3) {
        if node.idx() != 0 {
            self.moment[node.idx()] += m;
        }
    }
    fn mobility_force(&mut self, _k: usize, _tau: f64) {
        panic!("contact spheres give no mobility forces");
    }
}

#[test]
fn hybrid_reactions_with_foot_spheres_equal_joint_reaction_with_the_sphere_forces_as_external_loads() {
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/gait_so/g10_setup.xml");
    let ToolSetup::Analyze(s) = ToolSetup::read(&p).unwrap() else { panic!("not an AnalyzeTool setup") };
    let model = analyze_model(&s, &Default::default()).unwrap();
    let an = s.analyses.iter().find(|a| matches!(a, AnalysisSetup::StaticOptimization { .. })).unwrap();
    let settings = so_settings(&s, an, None).unwrap();
    let AnalyzeInput::Coordinates { path, lowpass_hz } = &s.input else { panic!("g10 reads a coordinates file") };
    let mut table = Table::read(path).unwrap();
    let tx = table.column_index("pelvis_tx").unwrap();
    let time = table.time.clone();
    for (x, t) in table.columns[tx].iter_mut().zip(&time) {
        *x += BELT_SPEED_MPS * t;
    }
    let mapped = map_table_with(&model, &table, path, true).unwrap();
    let belt = PreparedMotion::new(&model, &mapped, *lowpass_hz, MissingCoordinate::Zero, path).unwrap();
    let mut with_spheres = model.clone();
    add_ground_from_str(&mut with_spheres, &spheres_toml(GROUND_HEIGHT_M), Path::new("g10_spheres.toml"), None).unwrap();
    let hm = HybridModel::new(with_spheres);
    let (t0, t1) = settings.time_range.unwrap();
    let spec = HybridSpec {
        free: vec![],
        so: settings.clone(),
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-6, max_step_s: None },
        t_initial_s: t0,
        t_final_s: t1,
        report_interval_s: None,
    };
    let run = run_hybrid(&hm, Some(&belt), &spec, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    let requests = reaction_requests(&hm.model, &["ALL".into()], &["child".into()], &["ground".into()]).unwrap();
    let hr = hybrid_joint_reactions(&hm, &spec, &Device::default(), &run, &requests).unwrap();

    // The spheres' forces at the report times, per foot segment, as an ExternalLoads file.
    let feet = ["calcn_r", "toes_r", "calcn_l", "toes_l"];
    let nodes: Vec<NodeId> = feet.iter().map(|b| hm.tree.node_of(hm.model.body_id(b).unwrap())).collect();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hybrid_contact_reactions");
    std::fs::create_dir_all(&dir).unwrap();
    let mut mot = String::new();
    let mut labels = vec!["time".to_string()];
    for b in feet {
        for k in ["force_vx", "force_vy", "force_vz", "force_px", "force_py", "force_pz", "torque_x", "torque_y", "torque_z"] {
            labels.push(format!("{b}_{k}"));
        }
    }
    let mut kin = KinematicsData::new(&hm.tree);
    let mut rows = Vec::new();
    let (mut peak_fy, mut stance) = (0.0f64, 0);
    for (k, &t) in run.time_s.iter().enumerate() {
        let (q, u) = (&run.q[k], &run.u[k]);
        kin.update_positions(&hm.tree, q);
        kin.update_velocities(&hm.tree, u);
        let mut w = Wrenches { force: vec![Vec3::zeros(); hm.tree.node_count()], moment: vec![Vec3::zeros(); hm.tree.node_count()] };
        for id in model.forces.len()..hm.model.forces.len() {
            apply_state_force(&hm.model, sinew_model::ForceId(id as u32), t, &hm.tree, &kin, q, u, &mut w);
        }
        let mut row = vec![t];
        let mut fy = 0.0;
        for n in &nodes {
            let (f, m) = (w.force[n.idx()], w.moment[n.idx()]);
            fy += f.y;
            row.extend([f.x, f.y, f.z, 0.0, 0.0, 0.0, m.x, m.y, m.z]);
        }
        peak_fy = peak_fy.max(fy);
        if fy > 1.0 {
            stance += 1;
        }
        rows.push(row);
    }
    mot += &format!("spheres\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\n", rows.len(), labels.len());
    mot += &(labels.join("\t") + "\n");
    for r in &rows {
        mot += &(r.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join("\t") + "\n");
    }
    std::fs::write(dir.join("spheres.mot"), mot).unwrap();
    let mut xml =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n<ExternalLoads name=\"spheres\">\n<objects>\n");
    for b in feet {
        xml += &format!(
            "<ExternalForce name=\"{b}\"><applied_to_body>{b}</applied_to_body><force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>ground</point_expressed_in_body><force_identifier>{b}_force_v</force_identifier><point_identifier>{b}_force_p</point_identifier><torque_identifier>{b}_torque_</torque_identifier></ExternalForce>\n"
        );
    }
    xml += "</objects>\n<datafile>spheres.mot</datafile>\n</ExternalLoads>\n</OpenSimDocument>\n";
    let xml_path = dir.join("spheres.xml");
    std::fs::File::create(&xml_path).unwrap().write_all(xml.as_bytes()).unwrap();
    let el = sinew_analyses::external_loads::ExternalLoads::load(&xml_path, &model, &dir).unwrap();

    // JointReaction on the model without spheres: the run's states and actuator forces, the sphere loads.
    let forces = Table {
        name: "hybrid_forces".into(),
        header: vec![],
        in_degrees: false,
        labels: run.actuator_names.clone(),
        time: run.time_s.clone(),
        columns: (0..run.actuator_names.len()).map(|j| run.actuator_force_n.iter().map(|r| r[j]).collect()).collect(),
    };
    let af = ActuatorForces::from_table(&model, &forces, Path::new("hybrid_forces.sto")).unwrap();
    let states = States { time: run.time_s.clone(), q: run.q.clone(), u: run.u.clone() };
    let tree0 = sinew_kinematics::Tree::new(&model);
    let paths0 = sinew_kinematics::path::PathSet::new(&model, &tree0);
    let req0 = reaction_requests(&model, &["ALL".into()], &["child".into()], &["ground".into()]).unwrap();
    let jr = run_joint_reaction(
        &model,
        &tree0,
        &paths0,
        &states,
        0..states.time.len(),
        &req0,
        JointReactionInputs { actuator_forces: Some(&af), external_loads: Some(&el) },
    );
    assert_eq!(hr.labels, jr.labels);
    assert_eq!(hr.time, jr.time);
    let n = hr.labels.len() / 9;
    let mut rel = 0.0f64;
    for k in 0..n {
        for lo in [0usize, 3] {
            let peak = jr.rows.iter().map(|r| (r[9 * k + lo].powi(2) + r[9 * k + lo + 1].powi(2) + r[9 * k + lo + 2].powi(2)).sqrt()).fold(0.0, f64::max);
            for (a, b) in hr.rows.iter().zip(&jr.rows) {
                for c in 9 * k + lo..9 * k + lo + 3 {
                    rel = rel.max((a[c] - b[c]).abs() / (1.0 + peak));
                }
            }
        }
    }
    let peaks = peak_reaction_force_n(&hr);
    let ankle = req0.iter().position(|r| r.label.starts_with("ankle_r")).unwrap();
    println!(
        "gait10dof18musc on 12 foot spheres, {} report times ({} with contact force > 1 N, peak total vertical {peak_fy:.1} N), {} joints: hybrid reactions vs joint-reaction with the sphere forces as external loads: max rel diff {rel:.2e}; peak ankle_r reaction {:.1} N",
        hr.time.len(),
        stance,
        n,
        peaks[ankle]
    );
    assert!(stance > 10 && peak_fy > 500.0, "the spheres must carry the body: {stance} frames, peak {peak_fy} N");
    assert!(rel <= 1e-9, "{rel}");
}
