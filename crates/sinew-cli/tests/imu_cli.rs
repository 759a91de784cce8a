//! `sinew imu-placer`, `sinew imu-ik` and `sinew run-tool` on the OpenSense tutorial
//! (Tutorials/Inverese_Kinematics_with_IMUs, Rajagopal2015_opensense.osim), run on a copy of its
//! folder: the calibrated model, the motion and orientation errors as OpenSim 4.6 names them, and
//! bad inputs exiting with a message naming the file.

use sinew_model::reference::opensim_models;
use std::path::PathBuf;
use std::process::Command;

fn copy_tutorial(tag: &str) -> PathBuf {
    let src = opensim_models().join("Tutorials").join("Inverese_Kinematics_with_IMUs");
    let d = std::env::temp_dir().join(format!("sinew_imu_cli_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), d.join(e.file_name())).unwrap();
    }
    d
}

fn model() -> PathBuf {
    opensim_models().join("Models").join("Rajagopal_OpenSense").join("Rajagopal2015_opensense.osim")
}

fn sinew(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn placer_then_ik_write_opensim_outputs() {
    let d = copy_tutorial("run");
    let cal = d.join("cal.osim");
    let (ok, out, err) = sinew(&[
        "imu-placer".as_ref(),
        d.join("imuPlacer_Setup.xml").as_os_str(),
        "--model".as_ref(),
        model().as_os_str(),
        "--output-model".as_ref(),
        cal.as_os_str(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("heading correction: 114.80") && out.contains("pelvis_imu: added"), "{out}");
    let (ok, out, err) = sinew(&["imu-ik".as_ref(), d.join("imuInverseKinematics_Setup.xml").as_os_str(), "--model".as_ref(), cal.as_os_str()]);
    assert!(ok, "{err}");
    assert!(out.contains("650 frames, 8 sensors"), "{out}");
    assert!(err.contains("OpenSim 4.6 then writes no output file"), "{err}");
    let motion = std::fs::read_to_string(d.join("walking_motion.sto")).unwrap();
    assert!(motion.starts_with("inDegrees=yes\nname=walking_motion.sto\nDataType=double\nversion=3\n"), "{}", &motion[..100]);
    assert!(!d.join("walking_motion.sto_orientationErrors.sto").exists(), "report_errors is false in the setup");
    // run-tool with the same setups.
    let rt = d.join("rt");
    let (ok, _, err) =
        sinew(&["run-tool".as_ref(), d.join("imuPlacer_Setup.xml").as_os_str(), "--model".as_ref(), model().as_os_str(), "--out".as_ref(), rt.as_os_str()]);
    assert!(ok, "{err}");
    let cal_rt = rt.join("Rajagopal2015_opensense_calibrated.osim");
    assert_eq!(std::fs::read_to_string(&cal_rt).unwrap(), std::fs::read_to_string(&cal).unwrap());
    let setup = std::fs::read_to_string(d.join("imuInverseKinematics_Setup.xml")).unwrap().replace("<report_errors>false", "<report_errors>true");
    std::fs::write(d.join("ik_errors.xml"), setup).unwrap();
    let (ok, _, err) =
        sinew(&["run-tool".as_ref(), d.join("ik_errors.xml").as_os_str(), "--model".as_ref(), cal_rt.as_os_str(), "--out".as_ref(), rt.as_os_str()]);
    assert!(ok, "{err}");
    assert_eq!(std::fs::read_to_string(rt.join("walking_motion.sto")).unwrap(), motion);
    let errors = std::fs::read_to_string(rt.join("walking_motion.sto_orientationErrors.sto")).unwrap();
    assert!(errors.starts_with("name=OrientationErrors\n") && errors.contains("time\tpelvis_imu\tfemur_r_imu"), "{}", &errors[..120]);
}

#[test]
fn bad_inputs_exit_with_the_file_named() {
    let d = copy_tutorial("bad");
    // No model: the setup leaves model_file empty.
    let (ok, _, err) = sinew(&["imu-placer".as_ref(), d.join("imuPlacer_Setup.xml").as_os_str()]);
    assert!(!ok && err.starts_with("error: ") && err.contains("imuPlacer_Setup.xml") && err.contains("no model_file"), "{err}");
    // Empty orientation file.
    std::fs::write(d.join("placement_orientations.sto"), "").unwrap();
    let (ok, _, err) = sinew(&["imu-placer".as_ref(), d.join("imuPlacer_Setup.xml").as_os_str(), "--model".as_ref(), model().as_os_str()]);
    assert!(!ok && err.contains("placement_orientations.sto:1:") && err.contains("empty") && !err.contains("panicked"), "{err}");
    // IMU IK on a model without IMU frames.
    let (ok, _, err) = sinew(&["imu-ik".as_ref(), d.join("imuInverseKinematics_Setup.xml").as_os_str(), "--model".as_ref(), model().as_os_str()]);
    assert!(!ok && err.contains("walking_orientations.sto") && err.contains("run the IMU Placer first"), "{err}");
}
