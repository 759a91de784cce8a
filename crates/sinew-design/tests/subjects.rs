//! `[[subject]]`s: the seed-001 example's three arm sizes scale the model as measured (segment
//! lengths between joint centres equal the measured lengths), muscle lengths follow their paths,
//! one design is evaluated per subject, and bad subjects are errors naming the line.

use sinew_design::study::{Limits, Study};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::Model;
use std::path::{Path, PathBuf};

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/elbow_wrist_subjects_seed001.toml")
}

fn joint_distance(m: &Model, a: &str, b: &str) -> f64 {
    let tree = Tree::new(m);
    let mut kin = KinematicsData::new(&tree);
    kin.update_positions(&tree, &m.default_q());
    let c = |n: &str| {
        let j = &m.joints[m.joint_id(n).unwrap().idx()];
        kin.station_in_ground(tree.node_of(j.child), &j.child_frame.translation_m)
    };
    (c(a) - c(b)).norm()
}

#[test]
fn three_sizes_scale_the_arm_as_measured() {
    let studies = Study::load_subjects_with(&example(), Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<_> = studies.iter().map(|s| s.subject.clone().unwrap()).collect();
    assert_eq!(names, ["S", "M", "L"]);
    let generic = sinew_model::io::osim::load_osim(&example().parent().unwrap().join("../arm/arm.osim")).unwrap();
    for (s, (arm, forearm)) in studies.iter().zip([(0.30, 0.23), (0.34, 0.26), (0.38, 0.30)]) {
        let m = &s.model;
        let da = (joint_distance(m, "shoulder_fixed", "elbow") - arm).abs();
        let df = (joint_distance(m, "elbow", "wrist") - forearm).abs();
        println!("{}: arm {:.3e} m, forearm {:.3e} m from the measured lengths", s.subject.as_ref().unwrap(), da, df);
        assert!(da < 1e-12 && df < 1e-12);
        // Masses are kept (preserve_mass_distribution, no subject mass); inertias scale with length^2.
        let f = arm / joint_distance(&generic, "shoulder_fixed", "elbow");
        let (b0, b1) = (&generic.bodies[1], &m.bodies[1]);
        assert_eq!(b0.mass_kg, b1.mass_kg);
        assert!((b1.inertia_com_kgm2[(0, 0)] - b0.inertia_com_kgm2[(0, 0)] * f * f).abs() <= 1e-15 * b0.inertia_com_kgm2[(0, 0)].abs().max(1.0));
        assert_ne!(format!("{:?}", m.forces), format!("{:?}", generic.forces), "muscle lengths and paths change with the size");
    }
}

#[test]
fn bad_subjects_name_the_line() {
    let text = std::fs::read_to_string(example()).unwrap();
    let bad = text.replacen("between = [\"shoulder_fixed\", \"elbow\"]", "between = [\"shoulder_fixed\", \"no_such_joint\"]", 1).replacen(
        "hand = [0.8333",
        "pinky = [0.8333",
        1,
    );
    let e = Study::from_toml_str_subjects(&bad, &example(), Limits::default()).err().expect("bad subject").to_string();
    let line_of = |needle: &str| bad.lines().position(|l| l.contains(needle)).unwrap() + 1;
    assert!(e.contains("no joint or marker named no_such_joint"), "{e}");
    assert!(e.contains(&format!(":{}:", line_of("pinky"))) && e.contains("no body 'pinky'"), "{e}");
    // The single-study API refuses a study with subjects instead of ignoring them.
    let e = Study::from_toml_str_with(&text, &example(), Limits::default()).err().expect("subjects need load_subjects_with").to_string();
    assert!(e.contains("[[subject]]") && e.contains(&format!(":{}:", line_of("[[subject]]"))), "{e}");
}

#[test]
fn robust_design_is_best_in_the_worst_case() {
    use sinew_design::subject::robust_design;
    let s = |n: &str, rows: &[(usize, f64, usize)]| (n.to_string(), rows.to_vec());
    // Design 0 wins on A but is worst on B; design 1 is best in the worst case; design 2 fails a frame on B.
    let scores = vec![s("A", &[(0, 1.0, 0), (1, 2.0, 0), (2, 0.5, 0)]), s("B", &[(0, 5.0, 0), (1, 3.0, 0), (2, 0.1, 4)])];
    assert_eq!(robust_design(&scores), Some((1, 3.0, "B".to_string())));
    assert_eq!(robust_design(&[s("A", &[(0, f64::NAN, 0)])]), None);
}
