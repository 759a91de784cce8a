//! OpenSense against OpenSim 4.6 on the opensim-models tutorial Tutorials/Inverese_Kinematics_with_IMUs
//! (Rajagopal2015_opensense.osim). References in tests/data/imu/ are written by
//! `scripts/make_imu_reference.py` (OpenSim 4.6 IMUPlacer, then IMUInverseKinematicsTool on its
//! calibrated model, report_errors on).
//!
//! - Calibrated IMU frames: rotation in the body within 1e-10, translation (the body's mass
//!   center) within 1e-12 m; also after the calibrated model sinew writes is read back.
//! - IMU IK over the setup's time_range, from sinew's calibrated model and from OpenSim's, at
//!   4.6's fixed accuracy 1e-4 and at 1e-8: every coordinate within 1e-3 rad of 4.6's
//!   `InverseKinematicsSolver` run to accuracy 1e-8 (measured 3.9e-5), and Simbody's goal per
//!   frame never above 4.6's (neither the tool's nor the 1e-8 run's). The tool itself (fixed
//!   1e-4) stops early: it is 1.1e-2 rad from its own converged answer, so sinew is compared
//!   with it only through the goal and the bound |sinew - tool| <= |tool - tight| + 1e-3.
//! - The same with orientation_weights (tests/data/imu/weighted_Setup.xml: feet IMUs 0, torso 3).
//!   The ankles then move no weighted IMU: sinew keeps them at their defaults and reports them;
//!   4.6 drifts them toward the middle of their range (its interior-point bound barrier), so
//!   they are not compared.

use sinew_analyses::imu::{ik, placer};
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::orientations::Orientations;
use sinew_model::io::osim::load_osim_with_frames;
use sinew_model::io::table::Table;
use sinew_model::math::spatial::Mat3;
use sinew_model::model::MotionType;
use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};

fn tutorial() -> PathBuf {
    opensim_models().join("Tutorials").join("Inverese_Kinematics_with_IMUs")
}

fn model_path() -> PathBuf {
    opensim_models().join("Models").join("Rajagopal_OpenSense").join("Rajagopal2015_opensense.osim")
}

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join("imu")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_imu_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (name, parent, R, p) rows of imu_frames.csv.
fn reference_frames() -> Vec<(String, String, Mat3, [f64; 3])> {
    frames_csv("imu_frames.csv")
}

/// (name, parent, R, p) rows of a frames file of tests/data/imu.
fn frames_csv(file: &str) -> Vec<(String, String, Mat3, [f64; 3])> {
    let text = std::fs::read_to_string(data_dir().join(file)).unwrap_or_else(|e| panic!("tests/data/imu/{file} (scripts/make_imu_reference.py): {e}"));
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v: Vec<f64> = f[2..].iter().map(|s| s.parse().unwrap()).collect();
            (f[0].to_string(), f[1].to_string(), Mat3::from_row_slice(&v[..9]), [v[9], v[10], v[11]])
        })
        .collect()
}

/// Calibrates the tutorial model and writes it into a folder of its own per caller (tests run in
/// parallel in one process, so a shared path would race).
fn calibrate(caller: &str) -> (placer::Calibration, PathBuf) {
    let ToolSetup::ImuPlacer(setup) = ToolSetup::read(&tutorial().join("imuPlacer_Setup.xml")).unwrap() else { panic!("not an IMUPlacer setup") };
    let (model, frames) = load_osim_with_frames(&model_path()).unwrap();
    let data = Orientations::read(&setup.orientation_file).unwrap();
    let cal = placer::calibrate(&model, &frames, &setup, &data).unwrap();
    let source = std::fs::read_to_string(model_path()).unwrap();
    let text = placer::calibrated_model_text(&source, &model_path(), &model, &cal).unwrap();
    let out = tmp(&format!("placer_{caller}")).join("calibrated.osim");
    std::fs::write(&out, text).unwrap();
    (cal, out)
}

#[test]
fn placer_frames_match_opensim() {
    let (cal, out) = calibrate("frames");
    let (model, _) = load_osim_with_frames(&model_path()).unwrap();
    let reference = reference_frames();
    assert_eq!(cal.frames.len(), reference.len());
    println!("heading correction: {:.12} deg", cal.heading_rad.unwrap().to_degrees());
    let (mut max_r, mut max_p) = (0.0f64, 0.0f64);
    for (name, parent, r, p) in &reference {
        let f = cal.frames.iter().find(|f| f.name == *name).unwrap_or_else(|| panic!("no frame {name}"));
        assert_eq!(model.bodies[f.body.0 as usize].name, *parent);
        max_r = max_r.max((f.rotation - r).abs().max());
        for k in 0..3 {
            max_p = max_p.max((f.translation_m[k] - p[k]).abs());
        }
    }
    // Read back from the written model (orientation through body-fixed XYZ angles).
    let (_, frames) = load_osim_with_frames(&out).unwrap();
    let mut max_back = 0.0f64;
    for (name, parent, r, _) in &reference {
        let f = frames.iter().find(|f| f.name == *name).unwrap_or_else(|| panic!("written model lacks {name}"));
        assert_eq!(f.path, format!("/bodyset/{parent}/{name}"));
        max_back = max_back.max((f.in_body.rotation - r).abs().max());
    }
    println!("IMU frames: max |R - R_4.6| {max_r:.3e}, read back {max_back:.3e}; max |p - p_4.6| {max_p:.3e} m");
    assert!(max_r < 1e-10 && max_back < 1e-10, "rotation {max_r:e}, read back {max_back:e}");
    assert!(max_p < 1e-12, "translation {max_p:e}");
}

/// Largest |a - b| over all coordinates but `skip` and frames (rad or m), with its coordinate and time.
fn max_difference(model: &sinew_model::Model, a: &Table, b: &Table, skip: &[String]) -> (f64, String, f64) {
    assert_eq!(a.time.len(), b.time.len(), "rows in time_range");
    for (x, y) in a.time.iter().zip(&b.time) {
        assert!((x - y).abs() < 1e-9, "time {x} vs {y}");
    }
    let mut worst = (0.0f64, String::new(), 0.0);
    for (j, l) in b.labels.iter().enumerate().filter(|(_, l)| !skip.contains(l)) {
        let c = &model.coordinates[model.coord_id(l).unwrap().idx()];
        let to_si = |t: &Table| if t.in_degrees && c.motion_type == MotionType::Rotational { 1f64.to_radians() } else { 1.0 };
        let ja = a.column_index(l).unwrap_or_else(|| panic!("no column {l}"));
        for (i, (x, y)) in a.columns[ja].iter().zip(&b.columns[j]).enumerate() {
            let d = (x * to_si(a) - y * to_si(b)).abs();
            if d > worst.0 {
                worst = (d, l.clone(), b.time[i]);
            }
        }
    }
    worst
}

/// One IMU IK case: the setup (read as if in the tutorial folder) and 4.6's outputs.
struct Case {
    /// Setup file name in the tutorial folder, or in tests/data/imu (read as if in the tutorial folder).
    setup: &'static str,
    /// 4.6's tool outputs: motion, orientation errors.
    tool: [&'static str; 2],
    /// 4.6's solver at accuracy 1e-8: motion, orientation errors.
    tight: [&'static str; 2],
    /// Coordinates no IMU of positive weight moves.
    untracked: &'static [&'static str],
}

const TUTORIAL: Case = Case {
    setup: "imuInverseKinematics_Setup.xml",
    tool: ["walking_motion.sto", "walking_motion.sto_orientationErrors.sto"],
    tight: ["walking_motion_tight.sto", "walking_motion_tight_orientationErrors.sto"],
    untracked: &[],
};

const WEIGHTED: Case = Case {
    setup: "weighted_Setup.xml",
    tool: ["weighted_motion.mot", "weighted_motion.mot_orientationErrors.sto"],
    tight: ["weighted_motion_tight.sto", "weighted_motion_tight_orientationErrors.sto"],
    untracked: &["ankle_angle_r", "ankle_angle_l"],
};

fn read_setup(case: &Case) -> sinew_analyses::imu::setup::ImuIkSetup {
    let in_tutorial = tutorial().join(case.setup);
    let file = if in_tutorial.exists() { in_tutorial.clone() } else { data_dir().join(case.setup) };
    let text = std::fs::read_to_string(&file).unwrap();
    let ToolSetup::ImuInverseKinematics(s) = ToolSetup::parse(&text, &tutorial().join(case.setup)).unwrap() else { panic!() };
    s
}

/// Runs sinew's IMU IK of `case` on `model_file` at `accuracy`; returns the motion and
/// orientation error files written, the weights per sensor and the unconverged frame count.
fn run_ik(case: &Case, model_file: &Path, label: &str, accuracy: f64) -> (sinew_model::Model, Table, Table, Vec<f64>, usize, Vec<String>) {
    let mut setup = read_setup(case);
    setup.report_errors = true;
    setup.results_directory = tmp(label);
    let (model, frames) = load_osim_with_frames(model_file).unwrap();
    let data = Orientations::read(&setup.orientations_file).unwrap();
    let res = ik::run(&model, &frames, &setup, &data, &ik::ImuIkOptions { accuracy, ..Default::default() }).unwrap();
    let written = ik::write_outputs(&model, &setup, &res).unwrap();
    assert_eq!(written.len(), 2);
    assert!(written[0].ends_with(case.tool[0]) && written[1].ends_with(case.tool[1]), "{written:?}");
    let weights = res.sensor_names.iter().map(|n| setup.orientation_weights.iter().find(|(m, _)| m == n).map_or(1.0, |w| w.1)).collect();
    let unconverged = res.reports.iter().filter(|r| !r.converged).count();
    let untracked = res.untracked_coordinates.iter().map(|&k| model.coordinates[k].name.clone()).collect();
    (model, Table::read(&written[0]).unwrap(), Table::read(&written[1]).unwrap(), weights, unconverged, untracked)
}

fn compare_ik(case: &Case, model_file: &Path, label: &str) {
    let tool = Table::read(&data_dir().join(case.tool[0])).unwrap();
    let tight = Table::read(&data_dir().join(case.tight[0])).unwrap();
    let errs_tool = Table::read(&data_dir().join(case.tool[1])).unwrap();
    let errs_tight = Table::read(&data_dir().join(case.tight[1])).unwrap();
    assert_eq!(errs_tight.labels, errs_tool.labels);
    for accuracy in [ik::OPENSIM_IMU_IK_ACCURACY, 1e-8] {
        let (model, ours, errs, w, unconverged, untracked) = run_ik(case, model_file, label, accuracy);
        assert_eq!(unconverged, 0, "unconverged frames");
        assert_eq!(untracked, case.untracked, "coordinates no weighted IMU determines");
        // Those keep their default values (4.6 drifts them toward mid-range: not compared).
        for n in &untracked {
            let c = &model.coordinates[model.coord_id(n).unwrap().idx()];
            let col = ours.column(n).unwrap();
            assert!(col.iter().all(|v| (v - c.default_value.to_degrees()).abs() < 1e-12), "{n} moved");
        }
        assert_eq!(ours.labels, tool.labels, "columns in OpenSim's component order");
        assert_eq!(errs.labels, errs_tool.labels, "sensors in OpenSim's order");
        let vs_tight = max_difference(&model, &ours, &tight, &untracked);
        let vs_tool = max_difference(&model, &ours, &tool, &untracked);
        let tool_vs_tight = max_difference(&model, &tool, &tight, &untracked);
        let mut worst_e = 0.0f64;
        // Sensors of weight 0 are reported but not tracked (their errors follow the untracked coordinates).
        for ((a, b), _) in errs.columns.iter().zip(&errs_tight.columns).zip(&w).filter(|(_, w)| **w > 0.0) {
            for (x, y) in a.iter().zip(b) {
                worst_e = worst_e.max((x - y).abs());
            }
        }
        // Simbody's goal 1/2 sum w_i a_i^2 / sum w_i per frame: sinew's is never above 4.6's
        // (the tool's), nor above 4.6's at accuracy 1e-8 (whose remaining difference is 4.6 still short).
        let wsum: f64 = w.iter().sum();
        let (mut excess, mut gain, mut excess_tight) = (f64::NEG_INFINITY, 0.0f64, f64::NEG_INFINITY);
        for i in 0..ours.time.len() {
            let cost = |t: &Table| t.columns.iter().zip(&w).map(|(c, w)| w * c[i] * c[i]).sum::<f64>() / (2.0 * wsum);
            let (a, b, c) = (cost(&errs), cost(&errs_tool), cost(&errs_tight));
            excess = excess.max((a - b) / b);
            gain = gain.max((b - a) / b);
            excess_tight = excess_tight.max((a - c) / c);
        }
        println!(
            "IMU IK ({} on {label}, sinew accuracy {accuracy:e}, {} frames): vs OpenSim 4.6 at accuracy 1e-8: max {:.3e} rad ({} at {:.2} s), \
             orientation errors {worst_e:.3e} rad; vs the 4.6 tool (fixed 1e-4): max {:.3e} rad ({} at {:.2} s), which is 4.6 stopping early \
             (4.6 at 1e-4 vs 4.6 at 1e-8: {:.3e} rad, {}); per-frame goal relative to the tool's: at most {excess:+.2e}, up to {gain:.2e} lower; \
             relative to 4.6 at 1e-8: at most {excess_tight:+.2e}",
            case.setup,
            ours.time.len(),
            vs_tight.0,
            vs_tight.1,
            vs_tight.2,
            vs_tool.0,
            vs_tool.1,
            vs_tool.2,
            tool_vs_tight.0,
            tool_vs_tight.1
        );
        assert!(vs_tight.0 < 1e-3, "coordinate {} differs from converged OpenSim by {:e} rad at {} s", vs_tight.1, vs_tight.0, vs_tight.2);
        assert!(worst_e < 1e-3, "orientation errors differ from converged OpenSim by {worst_e:e} rad");
        assert!(excess < 1e-9, "sinew's goal exceeds 4.6's by a relative {excess:e} in some frame");
        assert!(excess_tight < 1e-9, "sinew's goal exceeds 4.6's at accuracy 1e-8 by a relative {excess_tight:e} in some frame");
        assert!(vs_tool.0 <= tool_vs_tight.0 + 1e-3, "difference to the 4.6 tool {:e} is not explained by its early stop {:e}", vs_tool.0, tool_vs_tight.0);
    }
}

#[test]
fn imu_ik_matches_opensim_from_sinew_calibration() {
    let (_, out) = calibrate("ik");
    compare_ik(&TUTORIAL, &out, "sinew_cal");
}

#[test]
fn imu_ik_matches_opensim_from_opensim_calibration() {
    compare_ik(&TUTORIAL, &data_dir().join("calibrated_model.osim"), "opensim_cal");
}

#[test]
fn imu_ik_with_orientation_weights_matches_opensim() {
    let (_, out) = calibrate("weighted");
    compare_ik(&WEIGHTED, &out, "weighted");
}

/// Calibrating a model that already has the IMU frames (OpenSim's calibrated model) updates their
/// rotations in place, as 4.6 does: no second frame or IMU component, the same rotations.
#[test]
fn placer_recalibrates_existing_frames_in_place() {
    let ToolSetup::ImuPlacer(setup) = ToolSetup::read(&tutorial().join("imuPlacer_Setup.xml")).unwrap() else { panic!() };
    let src = data_dir().join("calibrated_model.osim");
    let (model, frames) = load_osim_with_frames(&src).unwrap();
    let data = Orientations::read(&setup.orientation_file).unwrap();
    let cal = placer::calibrate(&model, &frames, &setup, &data).unwrap();
    assert!(cal.frames.iter().all(|f| f.existed));
    let source = std::fs::read_to_string(&src).unwrap();
    let text = placer::calibrated_model_text(&source, &src, &model, &cal).unwrap();
    assert_eq!(text.matches("<IMU name=").count(), 8);
    assert_eq!(text.matches("<PhysicalOffsetFrame name=\"pelvis_imu\"").count(), 1);
    let out = tmp("recal").join("recalibrated.osim");
    std::fs::write(&out, text).unwrap();
    let (_, frames) = load_osim_with_frames(&out).unwrap();
    let mut worst = 0.0f64;
    for (name, _, r, p) in reference_frames() {
        let f = frames.iter().find(|f| f.name == name).unwrap();
        worst = worst.max((f.in_body.rotation - r).abs().max());
        assert!((f.in_body.translation_m - sinew_model::math::spatial::Vec3::new(p[0], p[1], p[2])).norm() < 1e-15);
    }
    println!("re-calibration of OpenSim's calibrated model: max |R - R_4.6| {worst:.3e}");
    assert!(worst < 1e-10, "{worst:e}");
}

/// Heading correction from other base IMUs and axes (and none) against 4.6's placer.
#[test]
fn placer_heading_variants_match_opensim() {
    let ToolSetup::ImuPlacer(base) = ToolSetup::read(&tutorial().join("imuPlacer_Setup.xml")).unwrap() else { panic!() };
    let (model, frames) = load_osim_with_frames(&model_path()).unwrap();
    let data = Orientations::read(&base.orientation_file).unwrap();
    for (label, axis, file) in [
        ("pelvis_imu", "z", "imu_frames_pelvis_imu_z.csv"),
        ("torso_imu", "-x", "imu_frames_torso_imu_minusx.csv"),
        ("femur_r_imu", "y", "imu_frames_femur_r_imu_y.csv"),
        ("", "", "imu_frames_none_none.csv"),
    ] {
        let mut setup = base.clone();
        setup.base_imu_label = label.into();
        setup.base_heading_axis = axis.into();
        let cal = placer::calibrate(&model, &frames, &setup, &data).unwrap();
        assert_eq!(cal.heading_rad.is_some(), !label.is_empty());
        let reference = frames_csv(file);
        assert_eq!(reference.len(), cal.frames.len());
        let mut worst = 0.0f64;
        for (name, _, r, _) in &reference {
            let f = cal.frames.iter().find(|f| f.name == *name).unwrap();
            worst = worst.max((f.rotation - r).abs().max());
        }
        println!("heading from {label:?} {axis:?} ({:?} deg): max |R - R_4.6| {worst:.3e}", cal.heading_rad.map(f64::to_degrees));
        assert!(worst < 1e-10, "{label} {axis}: {worst:e}");
    }
}
