//! OpenSense bad inputs on the tutorial data (Tutorials/Inverese_Kinematics_with_IMUs): an IMU
//! name with no matching body, NaN rows, an empty orientation file, a base IMU label not in the
//! file. Each is an error or a warning naming the file and the row or column.

use sinew_analyses::imu::{ik, placer, ImuError};
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::orientations::Orientations;
use sinew_model::io::osim::load_osim_with_frames;
use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};

fn tutorial() -> PathBuf {
    opensim_models().join("Tutorials").join("Inverese_Kinematics_with_IMUs")
}

fn model_path() -> PathBuf {
    opensim_models().join("Models").join("Rajagopal_OpenSense").join("Rajagopal2015_opensense.osim")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_imu_bad_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn placer_setup() -> sinew_analyses::imu::setup::ImuPlacerSetup {
    let ToolSetup::ImuPlacer(s) = ToolSetup::read(&tutorial().join("imuPlacer_Setup.xml")).unwrap() else { panic!() };
    s
}

fn ik_setup() -> sinew_analyses::imu::setup::ImuIkSetup {
    let ToolSetup::ImuInverseKinematics(s) = ToolSetup::read(&tutorial().join("imuInverseKinematics_Setup.xml")).unwrap() else { panic!() };
    s
}

/// The placement file with its text changed by `edit`, written to a temporary file and read.
fn edited(file: &str, name: &str, edit: impl Fn(&str) -> String) -> (PathBuf, Result<Orientations, sinew_model::io::orientations::OrientationsError>) {
    let text = std::fs::read_to_string(tutorial().join(file)).unwrap();
    let p = tmp(name).join(file);
    std::fs::write(&p, edit(&text)).unwrap();
    let o = Orientations::read(&p);
    (p, o)
}

fn calibrate(data: &Orientations, setup: &sinew_analyses::imu::setup::ImuPlacerSetup) -> Result<placer::Calibration, ImuError> {
    let (model, frames) = load_osim_with_frames(&model_path()).unwrap();
    placer::calibrate(&model, &frames, setup, data)
}

#[test]
fn imu_name_with_no_body_is_skipped_with_a_warning_naming_file_and_column() {
    let (p, o) = edited("placement_orientations.sto", "nobody", |t| t.replace("\tcalcn_l_imu", "\twing_imu"));
    let cal = calibrate(&o.unwrap(), &placer_setup()).unwrap();
    assert_eq!(cal.frames.len(), 7);
    let w = cal.warnings.join("\n");
    assert!(w.contains(&p.display().to_string()) && w.contains("column 'wing_imu'") && w.contains("no body 'wing'"), "{w}");
    // No column at all naming a body: an error.
    let (_, o) = edited("placement_orientations.sto", "nobody_all", |t| t.replace("_imu", "_sensor"));
    let mut s = placer_setup();
    s.base_imu_label.clear();
    let e = calibrate(&o.unwrap(), &s).unwrap_err().to_string();
    assert!(e.contains("placement_orientations.sto") && e.contains("no column names a model body"), "{e}");
    // IMU IK: a column naming no model frame is not tracked, with a warning.
    let (p, o) = edited("walking_orientations.sto", "ik_nobody", |t| t.replacen("\tcalcn_l_imu", "\twing_imu", 1));
    let (model, frames) = load_osim_with_frames(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/imu/calibrated_model.osim")).unwrap();
    let mut s = ik_setup();
    s.time_range_s = (10.5, 10.6);
    let r = ik::run(&model, &frames, &s, &o.unwrap(), &Default::default()).unwrap();
    assert_eq!(r.sensor_names.len(), 7);
    let w = r.warnings.join("\n");
    assert!(w.contains(&p.display().to_string()) && w.contains("column 'wing_imu' names no frame"), "{w}");
}

/// Replaces the `col`-th IMU cell (0-based) of data row `row` (0-based) with NaNs.
fn nan_cell(text: &str, row: usize, col: Option<usize>) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let first = lines.iter().position(|l| l.starts_with("time\t")).unwrap() + 1;
    let mut f: Vec<String> = lines[first + row].split('\t').map(str::to_string).collect();
    for (k, c) in f.iter_mut().enumerate().skip(1) {
        if col.is_none_or(|c| c + 1 == k) {
            *c = "nan,nan,nan,nan".into();
        }
    }
    lines[first + row] = f.join("\t");
    lines.join("\n") + "\n"
}

#[test]
fn nan_rows_are_errors_naming_file_line_and_row_or_drop_the_sensor() {
    // Placer: the calibration row of an IMU is NaN.
    let (_, o) = edited("placement_orientations.sto", "nan_placer", |t| nan_cell(t, 0, Some(2)));
    let e = calibrate(&o.unwrap(), &placer_setup()).unwrap_err().to_string();
    assert!(e.contains("placement_orientations.sto:7:") && e.contains("row 1") && e.contains("'tibia_r_imu'") && e.contains("NaN"), "{e}");
    // ... or the base IMU's.
    let (_, o) = edited("placement_orientations.sto", "nan_base", |t| nan_cell(t, 0, Some(0)));
    let e = calibrate(&o.unwrap(), &placer_setup()).unwrap_err().to_string();
    assert!(e.contains("placement_orientations.sto:7:") && e.contains("'torso_imu'") && e.contains("heading"), "{e}");
    // IK: a whole row of NaN is an error naming its line and row.
    let (model, frames) = load_osim_with_frames(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/imu/calibrated_model.osim")).unwrap();
    let mut s = ik_setup();
    s.time_range_s = (0.0, 0.05);
    let (_, o) = edited("walking_orientations.sto", "nan_ik_row", |t| nan_cell(t, 2, None));
    let e = ik::run(&model, &frames, &s, &o.unwrap(), &Default::default()).unwrap_err().to_string();
    assert!(e.contains("walking_orientations.sto:9:") && e.contains("row 3") && e.contains("no tracked IMU has a finite orientation"), "{e}");
    // IK: one NaN sample drops that sensor from that frame only (Simbody skips it).
    let (_, o) = edited("walking_orientations.sto", "nan_ik_cell", |t| nan_cell(t, 2, Some(1)));
    let r = ik::run(&model, &frames, &s, &o.unwrap(), &Default::default()).unwrap();
    let pelvis = r.sensor_names.iter().position(|n| n == "pelvis_imu").unwrap();
    assert!(r.errors_rad[2][pelvis].is_nan() && r.errors_rad[1][pelvis].is_finite());
    assert!(r.q.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn empty_orientation_file_is_an_error_naming_the_file() {
    let (p, o) = edited("placement_orientations.sto", "empty", |_| String::new());
    let e = o.unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:1:", p.display())) && e.contains("empty"), "{e}");
    let (p, o) = edited("placement_orientations.sto", "header_only", |t| t.lines().take(6).collect::<Vec<_>>().join("\n"));
    let e = o.unwrap_err().to_string();
    assert!(e.contains(&p.display().to_string()) && e.contains("no data rows"), "{e}");
    // Through the setup runner as well.
    let mut s = placer_setup();
    s.orientation_file = tmp("empty").join("placement_orientations.sto");
    let e = placer::run_setup(&s, Some(&model_path()), Some(&tmp("empty").join("out.osim"))).unwrap_err().to_string();
    assert!(e.contains("placement_orientations.sto:1:") && e.contains("empty"), "{e}");
}

#[test]
fn base_imu_label_not_in_the_file_is_an_error() {
    let mut s = placer_setup();
    s.base_imu_label = "chest_imu".into();
    let o = Orientations::read(&s.orientation_file).unwrap();
    let e = calibrate(&o, &s).unwrap_err().to_string();
    assert!(e.contains("placement_orientations.sto") && e.contains("base IMU 'chest_imu'") && e.contains("imuPlacer_Setup.xml"), "{e}");
    s.base_imu_label = "torso_imu".into();
    s.base_heading_axis = "w".into();
    let e = calibrate(&o, &s).unwrap_err().to_string();
    assert!(e.contains("imuPlacer_Setup.xml") && e.contains("base_heading_axis 'w'"), "{e}");
}

#[test]
fn setup_without_model_names_the_setup() {
    let e = placer::run_setup(&placer_setup(), None, None).unwrap_err().to_string();
    assert!(e.contains("imuPlacer_Setup.xml") && e.contains("no model_file"), "{e}");
    let e = ik::run_setup(&ik_setup(), None, None, &Default::default()).unwrap_err().to_string();
    assert!(e.contains("imuInverseKinematics_Setup.xml") && e.contains("no model_file"), "{e}");
    let mut s = ik_setup();
    s.time_range_s = (100.0, 200.0);
    let e = ik::run_setup(
        &s,
        Some(Path::new(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/imu/calibrated_model.osim"))),
        Some(&tmp("range")),
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("walking_orientations.sto") && e.contains("no row in time_range"), "{e}");
}
