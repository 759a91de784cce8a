//! The IK solver on synthetic targets: a pose is recovered from its own marker positions
//! (gait2354, and leg39 with its CoordinateCouplerConstraints), clamped coordinates stay in
//! range, orientation goals recover a pose, and a frame's solve does not allocate.

use sinew_analyses::ik::{CoordinateGoal, Goal, IkOptions, IkProblem, MarkerGoal, OrientationGoal};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};
use sinew_model::io::osim::load_osim;
use sinew_model::math::spatial::Vec3;
use sinew_model::reference::opensim_models;
use sinew_model::Model;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn model(rel: &str) -> Model {
    load_osim(&opensim_models().join(rel)).unwrap()
}

/// A pose within the ranges: default plus a deterministic offset, couplers applied.
fn pose(m: &Model, p: &mut IkProblem, amp: f64) -> Vec<f64> {
    let mut q = m.default_q();
    for (k, c) in m.coordinates.iter().enumerate() {
        if c.locked || c.dependent {
            continue;
        }
        let [lo, hi] = c.range;
        let t = ((k as f64) * 1.7).sin();
        let cap = if c.motion_type == sinew_model::MotionType::Translational { 0.2 } else { 0.6 };
        q[k] = (c.default_value + amp * t * (0.5 * (hi - lo)).min(cap)).clamp(lo, hi);
    }
    p.apply_couplers(&mut q);
    q
}

fn marker_goals(m: &Model, tree: &Tree) -> Vec<Goal> {
    m.markers
        .iter()
        .map(|mk| {
            Goal::Marker(MarkerGoal {
                name: mk.name.clone(),
                node: tree.node_of(mk.body),
                station_m: mk.location_m,
                target_in_ground_m: Vec3::zeros(),
                weight: 1.0 + (mk.name.len() % 3) as f64,
            })
        })
        .collect()
}

fn set_targets(p: &mut IkProblem, tree: &Tree, q: &[f64]) {
    let mut kin = KinematicsData::new(tree);
    kin.update_positions(tree, q);
    for g in p.goals_mut() {
        match g {
            Goal::Marker(mk) => mk.target_in_ground_m = mk.location_in_ground(&kin),
            Goal::Orientation(o) => o.target_in_ground = o.rotation_in_ground(&kin),
            Goal::Coordinate(_) => {}
        }
    }
}

fn recover(rel: &str) {
    let m = model(rel);
    let tree = Tree::new(&m);
    let mut p = IkProblem::new(&m, &tree, marker_goals(&m, &tree), IkOptions { accuracy: 1e-10, max_iterations: 500, ..IkOptions::default() }).unwrap();
    let truth = pose(&m, &mut p, 0.3);
    set_targets(&mut p, &tree, &truth);
    let mut q = m.default_q();
    let rep = p.solve(&mut q).unwrap();
    // Coordinates that move no marker (e.g. the toes without a toe marker) are not determined.
    let moved: Vec<bool> = (0..m.nq()).map(|k| m.markers.iter().any(|mk| tree.mobility_moves(k, tree.node_of(mk.body)))).collect();
    let err = (0..m.nq()).filter(|&k| moved[k]).map(|k| (q[k] - truth[k]).abs()).fold(0.0, f64::max);
    for k in 0..m.nq() {
        if (q[k] - truth[k]).abs() > 1e-7 {
            println!("  {} {} vs {} (moves a marker: {})", m.coordinates[k].name, q[k], truth[k], moved[k]);
        }
    }
    println!("{rel}: {} iterations, cost {:e}, max |q - q_true| {:e}", rep.iterations, rep.cost, err);
    assert!(rep.converged);
    assert!(rep.cost < 1e-20, "cost {}", rep.cost);
    assert!(err < 1e-7, "max coordinate error {err}");
}

#[test]
fn recovers_gait2354_pose_from_its_markers() {
    recover("Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody.osim");
}

#[test]
fn recovers_leg39_pose_with_couplers() {
    recover("Models/Leg39/leg39.osim");
    let m = model("Models/Leg39/leg39.osim");
    let tree = Tree::new(&m);
    let g = MarkerGoal::for_model_marker(&m, &tree, &m.markers[2].name, 2.0).unwrap();
    assert_eq!((g.node, g.station_m, g.weight), (tree.node_of(m.markers[2].body), m.markers[2].location_m, 2.0));
    assert!(g.target_in_ground_m.x.is_nan());
    assert!(MarkerGoal::for_model_marker(&m, &tree, "No.Such", 1.0).is_none());
}

#[test]
fn clamped_coordinates_stay_in_range() {
    let mut m = model("Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody.osim");
    let cid = m.coord_id("knee_angle_r").unwrap();
    let k = cid.idx();
    m.coordinates[k].clamped = true;
    let tree = Tree::new(&m);
    let mut goals = marker_goals(&m, &tree);
    // A strong coordinate goal beyond the range pulls the knee to its bound, not past it.
    let hi = m.coordinates[k].range[1];
    goals.push(Goal::Coordinate(CoordinateGoal { name: "clamped".into(), coordinate: cid, target: hi + 1.0, weight: 1e3 }));
    let mut p = IkProblem::new(&m, &tree, goals, IkOptions { accuracy: 1e-9, max_iterations: 500, ..IkOptions::default() }).unwrap();
    let truth = pose(&m, &mut p, 0.2);
    set_targets(&mut p, &tree, &truth);
    let mut q = m.default_q();
    p.solve(&mut q).unwrap();
    println!("{} {} (upper bound {hi})", m.coordinates[k].name, q[k]);
    assert_eq!(q[k], hi);
    for (c, v) in m.coordinates.iter().zip(&q) {
        if c.clamped {
            assert!(*v >= c.range[0] && *v <= c.range[1], "{} = {v} outside {:?}", c.name, c.range);
        }
    }
}

#[test]
fn orientation_goals_recover_pose() {
    let m = model("Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody.osim");
    let tree = Tree::new(&m);
    let goals: Vec<Goal> = ["pelvis", "femur_r", "tibia_r", "calcn_r", "femur_l", "tibia_l", "calcn_l", "torso"]
        .iter()
        .map(|b| {
            Goal::Orientation(OrientationGoal {
                name: b.to_string(),
                node: tree.node_of(m.body_id(b).unwrap()),
                sensor_in_body: sinew_model::math::spatial::body_fixed_xyz(Vec3::new(0.3, -0.2, 0.1)),
                target_in_ground: sinew_model::math::spatial::Mat3::identity(),
                weight: 1.0,
            })
        })
        .collect();
    let mut p = IkProblem::new(&m, &tree, goals, IkOptions { accuracy: 1e-10, max_iterations: 500, ..IkOptions::default() }).unwrap();
    let truth = pose(&m, &mut p, 0.15);
    set_targets(&mut p, &tree, &truth);
    let mut q = m.default_q();
    let rep = p.solve(&mut q).unwrap();
    // Rotational coordinates whose bodies carry a sensor are determined (translations are not).
    for name in ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "hip_flexion_r", "hip_adduction_r", "knee_angle_r", "ankle_angle_r", "lumbar_extension"] {
        let k = m.coord_id(name).unwrap().idx();
        assert!((q[k] - truth[k]).abs() < 1e-7, "{name}: {} vs {}", q[k], truth[k]);
    }
    println!("orientation: {} iterations, cost {:e}", rep.iterations, rep.cost);
    assert!(rep.cost < 1e-20);
}

#[test]
fn frame_solve_does_not_allocate() {
    let m = model("Models/Leg39/leg39.osim");
    let tree = Tree::new(&m);
    let mut p = IkProblem::new(&m, &tree, marker_goals(&m, &tree), IkOptions::default()).unwrap();
    let truth = pose(&m, &mut p, 0.2);
    set_targets(&mut p, &tree, &truth);
    let mut q = m.default_q();
    p.solve(&mut q).unwrap();
    let truth2 = pose(&m, &mut p, 0.25);
    set_targets(&mut p, &tree, &truth2);
    // One marker missing in this frame.
    p.goals_mut()[0].as_marker_mut().unwrap().target_in_ground_m = Vec3::new(f64::NAN, 0.0, 0.0);
    let before = allocations_on_this_thread();
    let rep = p.solve(&mut q).unwrap();
    let after = allocations_on_this_thread();
    assert!(rep.converged);
    assert_eq!(after - before, 0, "a frame's solve allocated");
}

#[test]
fn finite_constraint_weight_penalises_couplers() {
    // Leg39's couplers, with targets off the constraint manifold (a pose with a dependent moved).
    let m = model("Models/Leg39/leg39.osim");
    let tree = Tree::new(&m);
    let mut hard = IkProblem::new(&m, &tree, marker_goals(&m, &tree), IkOptions { accuracy: 1e-10, ..IkOptions::default() }).unwrap();
    let mut truth = pose(&m, &mut hard, 0.2);
    let dep = m.coordinates.iter().position(|c| c.dependent).expect("leg39 has coupler dependents");
    truth[dep] += 0.01;
    set_targets(&mut hard, &tree, &truth);
    let mut q_hard = m.default_q();
    hard.solve(&mut q_hard).unwrap();
    let mut errs = Vec::new();
    for w in [20.0, 1e6] {
        let mut soft = IkProblem::new(&m, &tree, marker_goals(&m, &tree), IkOptions { accuracy: 1e-12, constraint_weight: w, ..IkOptions::default() }).unwrap();
        set_targets(&mut soft, &tree, &truth);
        let mut q = m.default_q();
        soft.solve(&mut q).unwrap();
        let mut q_proj = q.clone();
        hard.apply_couplers(&mut q_proj);
        let violation = (q[dep] - q_proj[dep]).abs();
        let to_hard = q.iter().zip(&q_hard).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("constraint weight {w:e}: coupler violation {violation:e}, distance to the enforced solution {to_hard:e}");
        errs.push((violation, to_hard));
    }
    assert!(errs[0].0 > 1e-6, "a weight of 20 leaves the coupler violated");
    assert!(errs[1].0 < 1e-8 && errs[1].1 < 1e-6, "a huge weight approaches the enforced solution");
}
