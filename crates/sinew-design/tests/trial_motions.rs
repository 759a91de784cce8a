//! `[[motion]]`s straight from lab trials (`trial.rs`): a marker trial's IK inside the study
//! equals the IK tool's run on the same model and range, and is within the setup's accuracy of
//! OpenSim 4.6's converged IK (`crates/sinew-analyses/tests/data/ik/gait2354_converged.mot`,
//! written by `scripts/make_ik_reference.py`); an IMU trial's IK inside the study is within
//! 1e-3 rad of OpenSim 4.6's (`crates/sinew-analyses/tests/data/imu/walking_motion_tight.sto`,
//! `scripts/make_imu_reference.py`); each subject gets its own IK; bad keys and files are
//! errors naming the study line.

use sinew_analyses::ik::tool::{run_inverse_kinematics, IkSettings};
use sinew_analyses::setup::ToolSetup;
use sinew_design::study::{Limits, Study};
use sinew_model::io::table::Table;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::reference::{opensim_models, repo_root};
use sinew_model::MotionType;
use std::path::PathBuf;

/// The study's origin: relative paths resolve from the Gait2354 pipeline folder.
fn gait_origin() -> PathBuf {
    opensim_models().join("Pipelines/Gait2354_Simbody/trial_study.toml")
}

const GAIT: &str = r#"
[study]
name = "trial"
model = "OutputReference/subject01_simbody.osim"

[[motion]]
name = "walk"
markers = "subject01_walk1.trc"
ik_setup = "subject01_Setup_IK.xml"
time_range = [0.6, 0.9]

[objective]
kind = "effort"
"#;

/// Per coordinate, the reference value at `t` (rad or m) from a `.mot` in degrees.
/// (`None` if the reference has no row at `t`.)
fn reference_at(table: &Table, name: &str, rotational: bool, t: f64) -> Option<f64> {
    let col = table.column_index(name).unwrap_or_else(|| panic!("no column {name}"));
    let row = table.time.iter().position(|x| (x - t).abs() < 1e-6)?;
    let v = table.columns[col][row];
    Some(if rotational { v.to_radians() } else { v })
}

#[test]
fn marker_trial_motion_is_the_ik_of_the_trial() {
    let study = Study::from_toml_str(GAIT, &gait_origin()).unwrap_or_else(|e| panic!("{e}"));
    let m = &study.motions[0];
    let st = &m.states;
    assert_eq!(m.time_range, Some((0.6, 0.9)));
    // The same IK through the tool on the same model and range (widened by the margin).
    let dir = gait_origin().parent().unwrap().to_path_buf();
    let ToolSetup::InverseKinematics(s) = ToolSetup::read(&dir.join("subject01_Setup_IK.xml")).unwrap() else { panic!() };
    let markers = MarkerTrajectories::read(&dir.join("subject01_walk1.trc")).unwrap();
    let margin = sinew_design::trial::IK_MARGIN_S;
    let settings = IkSettings {
        tasks: s.tasks.clone(),
        accuracy: s.accuracy,
        constraint_weight: s.constraint_weight,
        time_range_s: (0.6 - margin, 0.9 + margin),
        setup_file: Some(s.file.clone()),
        ..IkSettings::default()
    };
    let run = run_inverse_kinematics(&study.model, &markers, None, &settings).unwrap();
    assert_eq!(st.time, run.time_s, "frames of the widened range");
    let reference = Table::read(&repo_root().join("crates/sinew-analyses/tests/data/ik/gait2354_converged.mot")).unwrap();
    let (mut same, mut vs_os) = (0.0f64, 0.0f64);
    for (i, t) in st.time.iter().enumerate() {
        for (c, coord) in study.model.coordinates.iter().enumerate() {
            let k = run.coordinate_names.iter().position(|n| *n == coord.name).unwrap();
            same = same.max((st.q[i][c] - run.q[i][k]).abs());
            if (0.6 - 1e-9..=0.9 + 1e-9).contains(t) {
                let r =
                    reference_at(&reference, &coord.name, coord.motion_type == MotionType::Rotational && reference.in_degrees, *t).expect("a reference row");
                vs_os = vs_os.max((st.q[i][c] - r).abs());
            }
        }
    }
    println!("study motion vs the IK tool: {same:.3e}; vs OpenSim 4.6 converged (setup accuracy 1e-5): {vs_os:.3e} rad or m");
    assert!(same <= 1e-12, "the study's motion is not the IK solution: {same}");
    assert!(vs_os < 1e-3, "study IK {vs_os} from OpenSim 4.6's");
    assert!(st.u.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn imu_trial_motion_matches_opensim() {
    let origin = repo_root().join("crates/sinew-design/tests/imu_trial_study.toml");
    let text = r#"
[study]
name = "imu"
model = "../../sinew-analyses/tests/data/imu/calibrated_model.osim"

[[motion]]
name = "walk"
orientations = "../../../testdata/opensim-models/Tutorials/Inverese_Kinematics_with_IMUs/walking_orientations.sto"
imu_ik_setup = "../../../testdata/opensim-models/Tutorials/Inverese_Kinematics_with_IMUs/imuInverseKinematics_Setup.xml"
time_range = [11.0, 11.5]

[objective]
kind = "effort"
"#;
    let study = Study::from_toml_str(text, &origin).unwrap_or_else(|e| panic!("{e}"));
    let st = &study.motions[0].states;
    let reference = Table::read(&repo_root().join("crates/sinew-analyses/tests/data/imu/walking_motion_tight.sto")).unwrap();
    let mut worst = (0.0f64, String::new());
    let mut compared = 0;
    for (i, t) in st.time.iter().enumerate() {
        if !(11.0 - 1e-9..=11.5 + 1e-9).contains(t) {
            continue;
        }
        for (c, coord) in study.model.coordinates.iter().enumerate() {
            if reference.column_index(&coord.name).is_none() {
                continue;
            }
            let Some(r) = reference_at(&reference, &coord.name, coord.motion_type == MotionType::Rotational && reference.in_degrees, *t) else { continue };
            compared += 1;
            let d = (st.q[i][c] - r).abs();
            if d > worst.0 {
                worst = (d, format!("{} at {t} s", coord.name));
            }
        }
    }
    println!("study IMU IK vs OpenSim 4.6 at accuracy 1e-8: max {:.3e} rad ({}), {compared} values", worst.0, worst.1);
    assert!(compared > 100, "only {compared} values compared");
    assert!(worst.0 < 1e-3, "{worst:?}");
}

#[test]
fn each_subject_solves_its_own_ik() {
    let text = format!(
        "{GAIT}\n[[subject]]\nname = \"same\"\n\n[[subject]]\nname = \"taller\"\n[subject.scale]\nfemur_r = [1.1, 1.1, 1.1]\nfemur_l = [1.1, 1.1, 1.1]\n"
    );
    let studies = Study::from_toml_str_subjects(&text, &gait_origin(), Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (&studies[0].motions[0].states, &studies[1].motions[0].states);
    let plain = Study::from_toml_str(GAIT, &gait_origin()).unwrap();
    assert_eq!(a.q, plain.motions[0].states.q, "an unscaled subject solves the same IK");
    let knee = studies[1].model.coord_id("knee_angle_r").unwrap().idx();
    let d = a.q.iter().zip(&b.q).map(|(x, y)| (x[knee] - y[knee]).abs()).fold(0.0, f64::max);
    println!("longer femurs change the knee angle by up to {d:.3e} rad");
    assert!(d > 1e-3, "the scaled subject's IK is not its own");
}

#[test]
fn bad_trial_motions_name_the_line() {
    let line_of = |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let check = |text: String, needle: &str, want: &str| {
        let e = Study::from_toml_str(&text, &gait_origin()).err().unwrap_or_else(|| panic!("accepted: {text}")).to_string();
        assert!(e.contains(want), "{e}");
        assert!(e.contains(&format!(":{}:", line_of(&text, needle))), "line of {needle}: {e}");
    };
    check(GAIT.replace("subject01_walk1.trc", "no_such.trc"), "no_such.trc", "markers file");
    check(GAIT.replace("subject01_Setup_IK.xml", "no_such.xml"), "no_such.xml", "ik_setup file");
    check(GAIT.replace("subject01_Setup_IK.xml", "subject01_Setup_Scale.xml"), "subject01_Setup_Scale.xml", "not an <InverseKinematicsTool> setup");
    check(GAIT.replace("markers = ", "file = \"subject01_walk1_ik.mot\"\nmarkers = "), "[[motion]]", "give one of file, markers or orientations");
    check(GAIT.replace("markers = \"subject01_walk1.trc\"\n", ""), "ik_setup", "ik_setup needs markers");
    check(GAIT.replace("ik_setup = \"subject01_Setup_IK.xml\"", "imu_ik_setup = \"x.xml\""), "imu_ik_setup", "imu_ik_setup needs orientations");
    check(GAIT.replace("[0.6, 0.9]", "[5.0, 6.0]"), "subject01_walk1.trc", "time_range [5, 6] s does not overlap");
    // IMU trial on a model without IMU frames.
    let imu = "../../Tutorials/Inverese_Kinematics_with_IMUs/walking_orientations.sto";
    check(
        GAIT.replace("markers = \"subject01_walk1.trc\"\nik_setup = \"subject01_Setup_IK.xml\"", &format!("orientations = \"{imu}\""))
            .replace("[0.6, 0.9]", "[8.0, 8.2]"),
        "orientations",
        "walking_orientations.sto",
    );
    // A trial that is not a marker file.
    check(GAIT.replace("subject01_walk1.trc", "subject01_walk1_grf.xml"), "subject01_walk1_grf.xml", "subject01_walk1_grf.xml");
}

#[test]
fn markers_without_setup_weigh_one_and_warn_about_unknown_markers() {
    let text = GAIT.replace("ik_setup = \"subject01_Setup_IK.xml\"\n", "");
    let study = Study::from_toml_str(&text, &gait_origin()).unwrap_or_else(|e| panic!("{e}"));
    println!("{:?}", study.warnings);
    assert!(study.warnings.iter().any(|w| w.contains("motion 'walk'") && w.contains("subject01_walk1.trc") && w.contains("'R.Bicep'")), "{:?}", study.warnings);
    let weighted = Study::from_toml_str(GAIT, &gait_origin()).unwrap();
    let (a, b) = (&study.motions[0].states.q, &weighted.motions[0].states.q);
    assert!(a.iter().flatten().all(|v| v.is_finite()));
    let d = a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    println!("weights 1 vs the setup's task weights: poses differ by up to {d:.3e}");
    assert!(d > 1e-4, "the setup's weights had no effect");
}
