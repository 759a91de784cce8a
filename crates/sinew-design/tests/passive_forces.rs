//! The design runner's no-device baseline on a model with passive state forces (a
//! CoordinateLimitForce and a PointToPointSpring added to the project's elbow model) equals a
//! direct static optimization (`run_static_optimization`) followed by OpenSim's JointReaction
//! (`run_joint_reaction` with the SO forces as its forces file): every model force enters the
//! SO problems, the cached inverse-dynamics torques and the joint reactions alike. The reference
//! The same with an external load (a hand force) given by the motion's `external_loads`. The reference
//! is sinew's own analyses layer (itself checked against OpenSim 4.6 in sinew-analyses' tests).

use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction::{resolve_frame, OnBody, ReactionRequest};
use sinew_analyses::joint_reaction_analysis::{run_joint_reaction, JointReactionInputs};
use sinew_analyses::so::{run_static_optimization, ActuatorKind, SoSettings};
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};

/// Relative tolerance of the metric comparison: the same arithmetic summed in another order.
const TOL: f64 = 1e-9;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The passive forces: the elbow limit springs (active below 40 and above 100 degrees of the
/// 30-120 degree flexion) and an elastic cord in front of the elbow.
const PASSIVE: &str = r#"
				<CoordinateLimitForce name="elbow_limits">
					<coordinate>elbow_flexion</coordinate>
					<upper_stiffness>0.5</upper_stiffness>
					<upper_limit>100</upper_limit>
					<lower_stiffness>0.5</lower_stiffness>
					<lower_limit>40</lower_limit>
					<damping>0.02</damping>
					<transition>5</transition>
				</CoordinateLimitForce>
				<PointToPointSpring name="cord">
					<socket_body1>/bodyset/humerus</socket_body1>
					<socket_body2>/bodyset/forearm</socket_body2>
					<point1>0.03 -0.12 0</point1>
					<point2>0.03 -0.10 0</point2>
					<stiffness>400</stiffness>
					<rest_length>0.12</rest_length>
				</PointToPointSpring>"#;

/// A hand force on the forearm (ground axes, N; point in the forearm, m), constant over the motion.
const HAND_LOAD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
	<ExternalLoads name="hand">
		<objects>
			<ExternalForce name="push">
				<applied_to_body>forearm</applied_to_body>
				<force_expressed_in_body>ground</force_expressed_in_body>
				<point_expressed_in_body>forearm</point_expressed_in_body>
				<force_identifier>hand_force_v</force_identifier>
				<point_identifier>hand_force_p</point_identifier>
				<data_source_name>hand</data_source_name>
			</ExternalForce>
		</objects>
		<groups />
		<datafile>hand.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
"#;

/// A study on the elbow model (with the passive forces if `passive`, with [`HAND_LOAD`] on the
/// motion if `external`), a slack band as its device.
fn study(name: &str, passive: bool) -> Study {
    study_with(name, passive, false)
}

fn study_with(name: &str, passive: bool, external: bool) -> Study {
    let dir = std::env::temp_dir().join(format!("sinew_passive_test_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let elbow = repo().join("examples/elbow");
    let mut osim = std::fs::read_to_string(elbow.join("elbow.osim")).unwrap();
    if passive {
        let at = osim.find("<ForceSet name=\"forceset\">").unwrap();
        let at = at + osim[at..].find("<objects>").unwrap() + "<objects>".len();
        osim.insert_str(at, PASSIVE);
    }
    std::fs::write(dir.join("elbow.osim"), osim).unwrap();
    std::fs::write(dir.join("hand.xml"), HAND_LOAD).unwrap();
    let mut mot = String::from("hand\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\n");
    mot += "time\thand_force_vx\thand_force_vy\thand_force_vz\thand_force_px\thand_force_py\thand_force_pz\n";
    for t in [0.0, 10.0] {
        mot += &format!("{t}\t15\t-25\t0\t0.02\t-0.30\t0\n");
    }
    std::fs::write(dir.join("hand.mot"), mot).unwrap();
    let external = if external { "external_loads = \"hand.xml\"" } else { "" };
    let toml = format!(
        r#"
[study]
name = "passive"
model = "elbow.osim"

[[motion]]
name = "flexion"
file = "{}"
{external}

[[load]]
body = "forearm"
mass_kg = 2.0
location_m = [0.0, -0.33, 0.0]

[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 100.0
rest_length_m = "$rest"
point = [
  {{ body = "humerus", location_m = [0.05, -0.10, 0.0] }},
  {{ body = "forearm", location_m = [0.04, -0.12, 0.0] }},
]

[[variable]]
name = "rest"
range = [0.5, 0.6]
steps = 2

[objective]
kind = "joint_reaction_peak"
joint = "elbow"
frame = "child"
"#,
        elbow.join("elbow_flexion.mot").to_string_lossy().replace('\\', "/")
    );
    let p = dir.join("study.toml");
    std::fs::write(&p, toml).unwrap();
    Study::load(&p).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

#[test]
fn baseline_with_passive_forces_equals_static_optimization_and_joint_reaction() {
    check_baseline(Engine::new(study("with", true)).unwrap());
}

#[test]
fn baseline_with_external_loads_equals_static_optimization_and_joint_reaction() {
    let engine = Engine::new(study_with("external", true, true)).unwrap();
    assert!(engine.study.motions[0].external_loads.is_some());
    let without = Engine::new(study("external_cmp", true)).unwrap();
    let (a, b) = (&engine.motions[0].baseline.metrics, &without.motions[0].baseline.metrics);
    println!("reaction peak with the hand load {} without {}", a.joint_reaction_peak, b.joint_reaction_peak);
    assert!(rel(a.joint_reaction_peak, b.joint_reaction_peak) > 1e-3);
    check_baseline(engine);
}

/// The runner's baseline metrics and ID torques against SO + JointReaction of the analyses layer.
fn check_baseline(engine: Engine) {
    let model = &engine.study.model;
    assert!(model.state_forces().count() == 2, "the two passive forces are in the model");
    let tree = Tree::new(model);
    let paths = PathSet::new(model, &tree);
    let states = &engine.study.motions[0].states;
    let external = engine.study.motions[0].external_loads.clone();
    let settings = SoSettings {
        exponent: engine.study.exponent,
        reserve_optimal_force: engine.study.reserve_optimal_force,
        external_loads: external.clone(),
        ..Default::default()
    };
    let so = run_static_optimization(model, &tree, &paths, states, &settings).unwrap();
    assert_eq!(so.failed_frames(), 0);
    let mc = &engine.motions[0];
    let base = &mc.baseline;
    assert_eq!(base.failed_frames, 0);
    assert_eq!(so.time.len(), mc.frames.len());

    // Effort and activations.
    let effort = so.effort_integral();
    let peak_act = so.activation.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
    let mean_max_act = so.activation.iter().map(|r| r.iter().fold(0.0f64, |a, b| a.max(*b))).sum::<f64>() / so.time.len() as f64;
    println!(
        "effort: runner {} SO {effort} (rel {:.2e}); peak activation rel {:.2e}; mean max activation rel {:.2e}",
        base.metrics.effort,
        rel(base.metrics.effort, effort),
        rel(base.metrics.max_activation_peak, peak_act),
        rel(base.metrics.max_activation_mean, mean_max_act)
    );
    assert!(rel(base.metrics.effort, effort) < TOL);
    assert!(rel(base.metrics.muscle_effort, effort) < TOL);
    assert!(rel(base.metrics.max_activation_peak, peak_act) < TOL);
    assert!(rel(base.metrics.max_activation_mean, mean_max_act) < TOL);

    // Joint reaction with the SO forces as the forces file.
    let table = Table {
        name: "so_forces".into(),
        header: vec![],
        in_degrees: false,
        labels: so.names.clone(),
        time: so.time.clone(),
        columns: (0..so.names.len()).map(|k| so.force.iter().map(|r| r[k]).collect()).collect(),
    };
    let af = ActuatorForces::from_table(model, &table, Path::new("so_forces.sto")).unwrap();
    let jid = model.joint_id("elbow").unwrap();
    let (frame, fname) = resolve_frame(model, jid, "child").unwrap();
    let req = ReactionRequest { joint: jid, on: OnBody::Child, frame, label: format!("elbow_in_{fname}") };
    let jr = run_joint_reaction(
        model,
        &tree,
        &paths,
        states,
        mc.frames.iter().map(|f| f.row).collect::<Vec<_>>().into_iter(),
        std::slice::from_ref(&req),
        JointReactionInputs { actuator_forces: Some(&af), external_loads: external.as_deref() },
    );
    let mag2: Vec<f64> = jr.rows.iter().map(|r| r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).collect();
    let peak = mag2.iter().fold(0.0f64, |a, b| a.max(b.sqrt()));
    let rss = jr.time.windows(2).zip(mag2.windows(2)).map(|(t, m)| 0.5 * (t[1] - t[0]) * (m[0] + m[1])).sum::<f64>().sqrt();
    println!(
        "joint reaction peak: runner {} JointReaction {peak} (rel {:.2e}); rss rel {:.2e} (tolerance {TOL:e})",
        base.metrics.joint_reaction_peak,
        rel(base.metrics.joint_reaction_peak, peak),
        rel(base.metrics.joint_reaction_rss, rss)
    );
    assert!(rel(base.metrics.joint_reaction_peak, peak) < TOL);
    assert!(rel(base.metrics.joint_reaction_rss, rss) < TOL);

    // The cached ID torques include the passive forces: the SO muscles supply exactly them.
    let mut kin = KinematicsData::new(&tree);
    let mut pd: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
    let mut worst = 0.0f64;
    for (fi, fr) in mc.frames.iter().enumerate() {
        let q = &states.q[fr.row];
        kin.update_positions(&tree, q);
        kin.update_velocities(&tree, &states.u[fr.row]);
        let mut tau = vec![0.0; tree.nu];
        for (j, a) in engine.actuators.iter().enumerate() {
            if let ActuatorKind::Muscle { path, .. } = &a.kind {
                pd[*path].compute_geometry(model, &paths.paths[*path], &kin, q);
                pd[*path].compute_forces(model, &tree, &paths.paths[*path], &kin, q);
                for (t, g) in tau.iter_mut().zip(&pd[*path].unit_generalized_force) {
                    *t += so.force[fi][j] * g;
                }
            }
        }
        for (t, id) in tau.iter().zip(&mc.id_tau[fi]) {
            worst = worst.max((t - id).abs());
        }
    }
    println!("muscle torque - cached ID torque: max {worst:.3e} N m (tolerance 1e-6)");
    assert!(worst < 1e-6);
}

#[test]
fn passive_forces_change_the_baseline() {
    // Without this the test above could pass with the passive forces ignored everywhere.
    let with = Engine::new(study("cmp_with", true)).unwrap();
    let without = Engine::new(study("cmp_without", false)).unwrap();
    let (a, b) = (&with.motions[0].baseline.metrics, &without.motions[0].baseline.metrics);
    println!("reaction peak with {} without {}; effort with {} without {}", a.joint_reaction_peak, b.joint_reaction_peak, a.effort, b.effort);
    assert!(rel(a.joint_reaction_peak, b.joint_reaction_peak) > 1e-3);
    assert!(rel(a.effort, b.effort) > 1e-3);
    assert!(without.motions[0].known_loads.is_none() && with.motions[0].known_loads.is_some());
}
