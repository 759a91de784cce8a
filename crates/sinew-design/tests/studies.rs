//! Design studies on the project's own elbow model: qualitative results the seed papers report,
//! exact baseline ratios for slack devices, determinism, and bad study files.

use sinew_design::run::run_study;
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Writes a study file next to the elbow example (so its relative paths resolve) in a temp dir.
fn study_file(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_study_test_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let elbow = repo().join("examples/elbow");
    let text = body.replace("@ELBOW@", &elbow.to_string_lossy());
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

const EXOTENDON: &str = r#"
[study]
name = "elbow_exotendon"
model = "@ELBOW@/elbow.osim"

[[motion]]
name = "flexion"
file = "@ELBOW@/elbow_flexion.mot"

[[load]]
body = "forearm"
mass_kg = 3.0
location_m = [0.0, -0.33, 0.0]

# An elastic band in front of the elbow: stretched when the elbow extends, it helps the flexors
# hold the load; too short, it pulls harder than the motion needs and the extensors must fight it.
[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 2000.0
rest_length_m = "$rest"
point = [
  { body = "humerus", location_m = [0.05, -0.10, 0.0] },
  { body = "forearm", location_m = [0.04, -0.12, 0.0] },
]

[[variable]]
name = "rest"
range = [0.05, 0.45]
steps = 9

[objective]
kind = "muscle_effort"
"#;

#[test]
fn exotendon_slack_is_exactly_baseline_and_too_short_costs_effort() {
    let f = study_file("exotendon", EXOTENDON);
    let study = Study::load(&f).unwrap();
    let engine = Engine::new(study).unwrap();
    assert_eq!(engine.motions[0].baseline.failed_frames, 0);
    let run = run_study(&engine, None, &|_, _| {});
    assert_eq!(run.rows.len(), 9);
    let by_rest: Vec<(f64, f64)> = run.rows.iter().map(|r| (r.result.x[0], r.result.score)).collect();
    println!("rest length -> muscle effort ratio: {by_rest:?}");
    // Longest rest lengths: the band never stretches over the motion -> exactly the no-device effort.
    let slack = by_rest.iter().filter(|(r, _)| *r >= 0.4).collect::<Vec<_>>();
    assert!(!slack.is_empty());
    for (r, s) in slack {
        assert_eq!(*s, 1.0, "slack band at rest length {r} must give a ratio of exactly 1");
    }
    // Some rest length helps, the shortest one hurts (seed 000: too short a rest length raises effort).
    let best = by_rest.iter().map(|(_, s)| *s).fold(f64::INFINITY, f64::min);
    assert!(best < 0.95, "a well-tuned band should lower effort, best ratio {best}");
    assert!(by_rest[0].1 > 1.0, "the shortest band should raise effort, ratio {}", by_rest[0].1);
    // Same study, same results (also across threads: rayon is used for the grid).
    let again = run_study(&engine, None, &|_, _| {});
    for (a, b) in run.rows.iter().zip(&again.rows) {
        assert_eq!(a.result.score.to_bits(), b.result.score.to_bits());
    }
}

#[test]
fn distal_ventral_cable_anchor_lowers_peak_elbow_reaction() {
    let study = Study::load(&repo().join("examples/studies/elbow_cable_grid.toml")).unwrap();
    let engine = Engine::new(study).unwrap();
    let run = run_study(&engine, None, &|_, _| {});
    let score = |ventral: f64, distal: f64| {
        run.rows.iter().find(|r| (r.result.x[0] - ventral).abs() < 1e-9 && (r.result.x[1] - distal).abs() < 1e-9).unwrap().result.score
    };
    // Seed 002: a more distal and more ventral forearm anchor lowers the peak elbow reaction force.
    assert!(score(0.05, -0.20) < score(0.01, -0.20));
    assert!(score(0.05, -0.20) < score(0.05, -0.04));
    assert!(score(0.05, -0.20) < 1.0);
    let best = &run.rows[run.best.unwrap()].result;
    assert_eq!((best.x[0], best.x[1]), (0.05, -0.20));
}

#[test]
fn bad_study_file_lists_every_problem_with_its_line() {
    let f = study_file(
        "bad",
        r#"
[study]
name = "bad"
model = "@ELBOW@/elbow.osim"

[[motion]]
name = "missing"
file = "@ELBOW@/no_such_motion.mot"

[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 500.0
rest_length_m = "$rest"
point = [
  { body = "humerus", location_m = [0.05, -0.10, 0.0] },
  { body = "radius_nonexistent", location_m = [0.04, -0.12, 0.0] },
]

[[device]]
name = "assist"
kind = "joint_assist"
coordinate = "wrist_flexion"
profile = "gravity_compensation"
gain = 0.3

[[variable]]
name = "rest"
range = [-0.1, 0.5]
steps = 3

[objective]
kind = "joint_reaction_peak"
joint = "wrist"

[[device]]
name = "exo"
kind = "joint_assist"
coordinate = "elbow_flexion"
profile = "angle"
table = [[0.0, 0.0], [90.0, 5.0]]
point = [{ body = "forearm", location_m = [0.0, -0.2, "$cuff_z"], contact_area_m2 = -0.01 }]
"#,
    );
    let e = Study::load(&f).err().expect("the study is invalid").problems;
    let all = e.join("\n");
    println!("{all}");
    assert!(e.len() >= 5, "every problem listed at once: {all}");
    let has = |needle: &str, line: usize| e.iter().any(|p| p.contains(needle) && p.contains(&format!("bad.toml:{line}:")));
    assert!(has("no body 'radius_nonexistent'", 17), "{all}");
    assert!(has("rest_length_m` must be > 0", 10), "{all}");
    assert!(has("no coordinate 'wrist_flexion'", 23), "{all}");
    assert!(has("no joint 'wrist'", 34), "{all}");
    assert!(has("does not exist", 6), "{all}");
    assert!(has("joint_assist cuffs are `point = [proximal attachment, distal cuff]` (2 points), got 1", 36), "{all}");
    assert!(has("undefined variable", 42), "{all}");
    assert!(has("contact_area_m2 must be a positive area, got -0.01", 42), "{all}");
}

const BACK_BAND: &str = r#"
[study]
name = "elbow_back_band"
model = "@ELBOW@/elbow.osim"

[[motion]]
name = "flexion"
file = "@ELBOW@/elbow_flexion.mot"

# A band behind the elbow over the olecranon cylinder, with a strap (via point) on the upper arm.
[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 1500.0
rest_length_m = 0.2
point = [
  { body = "humerus", location_m = [-0.03, -0.08, 0.0] },
  { body = "humerus", location_m = [-0.035, -0.18, 0.0] },
  { body = "forearm", location_m = [-0.025, -0.10, 0.0] },
]
wraps = ["TRI_olecranon"]

[[variable]]
name = "unused"
range = [0.0, 1.0]
steps = 2

[objective]
kind = "device_interface_peak"
ratio = false
"#;

#[test]
fn exotendon_interface_forces_balance_the_tension() {
    let f = study_file("back_band", BACK_BAND);
    let study = Study::load(&f).unwrap();
    let engine = Engine::new(study).unwrap();
    let study = engine.study.clone();
    let devices = study.devices_at(&engine.tree, &[0.0]);
    let e = engine.evaluate_motion(&devices, 0, true);
    let se = e.series.unwrap();
    assert_eq!(se.interface_names[0], ["p1_humerus", "p2_humerus", "p3_forearm", "wrap_TRI_olecranon"]);
    let (mut worst_sum, mut worst_end, mut wrapped, mut peak) = (0.0f64, 0.0f64, 0, 0.0f64);
    for (fi, dev) in se.interfaces.iter().enumerate() {
        let tension = se.device[fi][0][0];
        let slots = &dev[0];
        let norm = |f: &[f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        // An internal tension: the forces on the bodies it touches sum to zero.
        let sum: Vec<f64> = (0..3).map(|k| slots.iter().map(|f| f[k]).sum::<f64>()).collect();
        worst_sum = worst_sum.max(norm(&[sum[0], sum[1], sum[2]]) / tension.max(1.0));
        // The end attachments each carry the tension.
        for end in [0, 2] {
            worst_end = worst_end.max((norm(&slots[end]) - tension).abs() / tension.max(1.0));
        }
        if norm(&slots[3]) > 0.0 {
            wrapped += 1;
        }
        peak = slots.iter().map(norm).fold(peak, f64::max);
    }
    println!(
        "back band: {} frames, {wrapped} wrapped; |sum of interface forces| <= {worst_sum:.1e} T, end forces - T <= {worst_end:.1e} T, peak {peak:.2} N",
        se.time.len()
    );
    assert!(wrapped > 10, "the band should wrap the olecranon on part of the motion ({wrapped} frames)");
    assert!(worst_sum < 1e-12 && worst_end < 1e-12, "{worst_sum} {worst_end}");
    assert!(peak > 0.0 && (e.metrics.device_interface_peak - peak).abs() <= 1e-12 * peak);
}

/// Seed 001 on sinew's arm model: the GA's elbow-wrist exosuit (two 1000 N tendons as SO
/// actuators) lifts the 3 kg load with far less muscle effort, relieving the elbow flexors and the
/// wrist/finger flexors that hold the load; the best anchors move to the ends of their ranges
/// that give the tendons the longest moment arms (the paper's optimized parameters also sit at
/// their limits).
#[test]
fn seed001_elbow_wrist_exosuit_relieves_elbow_and_wrist_flexors() {
    let study = Study::load(&repo().join("examples/studies/elbow_wrist_exosuit_seed001.toml")).unwrap();
    let engine = Engine::new(study).unwrap();
    let study = engine.study.clone();
    assert_eq!(engine.motions[0].baseline.failed_frames, 0, "the model must lift 3 kg without the suit");
    let run = run_study(&engine, None, &|_, _| {});
    let best = &run.rows[run.best.unwrap()].result;
    assert_eq!(best.evaluations[0].failed_frames, 0);
    let devices = study.devices_at(&engine.tree, &best.x);
    let with = engine.evaluate_motion(&devices, 0, true);
    let base = &engine.motions[0].baseline;
    let ratio = with.metrics.muscle_effort / base.metrics.muscle_effort;
    let (bs, ws) = (base.series.as_ref().unwrap(), with.series.as_ref().unwrap());
    let mean = |s: &sinew_design::runner::Series, name: &str| {
        let j = s.control_names.iter().position(|n| n == name).unwrap();
        s.controls.iter().map(|c| c[j]).sum::<f64>() / s.controls.len() as f64
    };
    for m in ["BIClong", "BRA", "FCR", "FDS", "FDP"] {
        println!("{m}: mean activation {:.3} without, {:.3} with the suit", mean(bs, m), mean(ws, m));
        assert!(mean(ws, m) < 0.5 * mean(bs, m), "{m} is not relieved");
    }
    println!("seed 001: muscle effort ratio {ratio:.4}, tendon force^2 integral {:.0} N^2 s, best anchors {:?}", best.score, best.x);
    assert!(ratio < 0.1, "muscle effort ratio {ratio}");
    // Upper-arm anchor as far forward as allowed (longest elbow moment arm).
    assert!(best.x[0] > 0.06, "arm_x {}", best.x[0]);
}

/// Seed 003's EksoVest-like shoulder zone on the thorax-locked thoracoscapular model (needs the
/// OpenSim reference folder): the paper's 10 N m peak lowers muscle effort and the deltoid's
/// activity; far too much torque costs effort (the muscles must then hold the arm down).
#[test]
fn seed003_shoulder_assistance_zone_lowers_effort() {
    let study = Study::load(&repo().join("examples/studies/shoulder_eksovest_seed003.toml")).unwrap();
    let engine = Engine::new(study).unwrap();
    let study = engine.study.clone();
    let run = run_study(&engine, None, &|_, _| {});
    let at = |scale: f64| run.rows.iter().find(|r| (r.result.x[0] - scale).abs() < 1e-9).unwrap().result.score;
    println!("EksoVest zone: muscle effort ratio {:?}", run.rows.iter().map(|r| (r.result.x[0], r.result.score)).collect::<Vec<_>>());
    assert_eq!(at(0.0), 1.0);
    assert!(at(1.0) < 0.95, "10 N m peak: {}", at(1.0));
    assert!(at(1.5) > at(1.0), "15 N m should cost more than 10 N m");
    for r in &run.rows {
        assert_eq!(r.result.evaluations[0].failed_frames, 0);
    }
    let devices = study.devices_at(&engine.tree, &[1.0]);
    let with = engine.evaluate_motion(&devices, 0, true);
    let (bs, ws) = (engine.motions[0].baseline.series.as_ref().unwrap(), with.series.as_ref().unwrap());
    let mean = |s: &sinew_design::runner::Series, name: &str| {
        let j = s.control_names.iter().position(|n| n == name).unwrap();
        s.controls.iter().map(|c| c[j]).sum::<f64>() / s.controls.len() as f64
    };
    let (b, w) = (mean(bs, "DeltoideusScapula_M"), mean(ws, "DeltoideusScapula_M"));
    println!("middle deltoid mean activation {b:.4} without, {w:.4} with the zone");
    assert!(w < b);
}

/// Seed 004's exoskeleton torque through cuffs (the example) against the same torque as an ideal
/// joint torque: the muscles see the same elbow moment, so the effort is the same; the forearm
/// cuff carries |tau| / 0.2 m and, pressing on the forearm, changes the elbow reaction force.
#[test]
fn seed004_cuffs_deliver_the_ideal_torque_and_load_the_elbow() {
    let cuffs = Study::load(&repo().join("examples/studies/elbow_gravity_compensation_seed004.toml")).unwrap();
    let text = std::fs::read_to_string(repo().join("examples/studies/elbow_gravity_compensation_seed004.toml")).unwrap();
    let start = text.find("point = [").unwrap();
    let end = start + text[start..].find("]\n\n").unwrap() + 2;
    let ideal_text = format!("{}{}", &text[..start], &text[end..]).replace("../elbow/", "@ELBOW@/");
    let ideal = Study::load(&study_file("seed004_ideal", &ideal_text)).unwrap();
    let (ec, ei) = (Engine::new(cuffs).unwrap(), Engine::new(ideal).unwrap());
    let (cuffs, ideal) = (ec.study.clone(), ei.study.clone());
    let k = [0.5];
    let wc = ec.evaluate_motion(&cuffs.devices_at(&ec.tree, &k), 0, true);
    let wi = ei.evaluate_motion(&ideal.devices_at(&ei.tree, &k), 0, true);
    let rel = (wc.metrics.muscle_effort - wi.metrics.muscle_effort).abs() / wi.metrics.muscle_effort;
    let sc = wc.series.as_ref().unwrap();
    let mut worst_lever = 0.0f64;
    let mut jr_change = 0.0f64;
    let si = wi.series.as_ref().unwrap();
    for f in 0..sc.time.len() {
        let tau = sc.device[f][0][0];
        let cuff = sc.interfaces[f][0][0];
        let harness = sc.interfaces[f][0][1];
        let mag = (cuff[0] * cuff[0] + cuff[1] * cuff[1] + cuff[2] * cuff[2]).sqrt();
        worst_lever = worst_lever.max((mag * 0.2 - tau.abs()).abs());
        assert!((0..3).all(|c| (cuff[c] + harness[c]).abs() < 1e-12), "harness force must balance the cuff");
        let d: f64 = (0..3).map(|c| (sc.reaction[f][c] - si.reaction[f][c]).powi(2)).sum::<f64>().sqrt();
        jr_change = jr_change.max(d);
    }
    println!("seed 004 K=0.5: muscle effort with cuffs vs ideal torque differs by {rel:.1e} relative; |cuff force| x 0.2 m - |tau| <= {worst_lever:.1e} N m; elbow reaction changes by up to {jr_change:.2} N; interface peak {:.1} N", wc.metrics.device_interface_peak);
    assert!(rel < 1e-9, "effort differs by {rel}");
    assert!(worst_lever < 1e-9);
    assert!(jr_change > 1.0, "the cuff force should change the elbow reaction");
    assert_eq!(sc.interface_names[0], ["cuff_forearm", "harness_humerus"]);
    // Interface pressure: the cuff's force over its 0.006 m^2 (the harness's is larger, same force).
    let expect_kpa = wc.metrics.device_interface_peak / 0.006 * 1e-3;
    println!("peak cuff pressure {:.2} kPa", wc.metrics.device_interface_pressure_peak);
    assert!((wc.metrics.device_interface_pressure_peak - expect_kpa).abs() < 1e-12 * expect_kpa);
}
