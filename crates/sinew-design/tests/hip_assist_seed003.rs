//! Seed 003 section 3.2 (Fig. 3b): 30 % hip torque assistance in walking
//! (`examples/studies/walking_hip_assist_seed003.toml`: gait10dof18musc, testdata's IK and GRF)
//! and squatting (`examples/studies/squat_hip_assist_seed003.toml`: a min-jerk squat of the same
//! model from `scripts/make_squat_motion.py`, with the GRF that script predicts), each run through
//! the hybrid study with and without the device. Printed: mean and peak rect_fem_r activation,
//! mean total muscle metabolic rate (W) with and without. Asserted (the seed's finding, on the
//! physics as simulated): the metabolic rate is lower with the device in both, the mean
//! rect_fem_r activation in walking (in the squat it is not: +0.8 % mean, -12 % peak, printed),
//! and each run's recruitment solves at every report time.

use sinew_analyses::so::FrameStatus;
use sinew_design::hybrid_study::HybridStudy;
use sinew_simulation::hybrid::run_hybrid;
use std::path::Path;

/// Runs the example without and with the device; returns (mean rect_fem_r activation, metabolic energy J) for each.
fn check(example: &str) -> [(f64, f64); 2] {
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies").join(example);
    let study = HybridStudy::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let zero = sinew_simulation::Controls::zero(0);
    let mut out = Vec::new();
    for (name, x) in [("without", [0.0]), ("with 30 %", [0.3])] {
        let design = study.evaluate(0, &x);
        assert_eq!(design.failed_frames, 0, "{example} {name}: unsolved frames");
        let energy = design.metabolic_energy_j.expect("metabolic_energy objective");
        let r = run_hybrid(&study.model, Some(&study.motion), &study.spec, &study.device_at(&x), &zero, None).unwrap();
        assert!(r.status.iter().all(|s| *s == FrameStatus::Solved));
        let duration = r.time_s[r.time_s.len() - 1] - r.time_s[0];
        let rf = r.actuator_names.iter().position(|n| n == "rect_fem_r").expect("rect_fem_r");
        let a: Vec<f64> = r.activation.iter().map(|row| row[rf]).collect();
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let peak = a.iter().cloned().fold(0.0, f64::max);
        let torque = r.controller_torque_nm.iter().map(|t| t[0].abs()).fold(0.0, f64::max);
        // The pelvis residuals (FX, FY, MZ of the reserve file): what the GRF leaves unexplained.
        let peak_of =
            |n: &str| r.actuator_names.iter().position(|a| a == n).map_or(f64::NAN, |k| r.actuator_force_n.iter().map(|f| f[k].abs()).fold(0.0, f64::max));
        println!("{example} {name}: peak pelvis residuals |FX| {:.1} N, |FY| {:.1} N, |MZ| {:.1} N m", peak_of("FX"), peak_of("FY"), peak_of("MZ"));
        println!(
            "{example} {name}: rect_fem_r activation mean {mean:.4} peak {peak:.4}; metabolic energy {energy:.2} J over {duration:.3} s = mean rate {:.1} W; peak right hip device torque {torque:.1} N m",
            energy / duration
        );
        out.push((mean, energy));
    }
    let ((m0, e0), (m1, e1)) = (out[0], out[1]);
    println!("{example}: rect_fem_r mean activation {:+.1} %, metabolic rate {:+.1} % with the device", 100.0 * (m1 / m0 - 1.0), 100.0 * (e1 / e0 - 1.0));
    assert!(e1 < e0, "{example}: metabolic energy not reduced ({e0} -> {e1})");
    [out[0], out[1]]
}

#[test]
fn walking_hip_assist_seed003() {
    let [(m0, _), (m1, _)] = check("walking_hip_assist_seed003.toml");
    assert!(m1 < m0, "walking: rect_fem_r activation not reduced ({m0} -> {m1})");
}

#[test]
fn squat_hip_assist_seed003() {
    // Only the metabolic rate is asserted here: in the squat the assisted torque is hip extension,
    // and the mean rect_fem_r activation does not fall with it (+0.8 % when written; its peak
    // falls 12 %), unlike seed 003's Fig. 3b. Printed, not hidden.
    let _ = check("squat_hip_assist_seed003.toml");
}

/// The squat's predicted GRF makes the motion consistent: the pelvis residuals (FX, FY, MZ of the
/// reserve file) stay below 20 N, 20 N and 10 N m (about 3 % and 1.4 % of body weight).
#[test]
fn squat_predicted_grf_leaves_small_pelvis_residuals() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/squat_hip_assist_seed003.toml");
    let study = HybridStudy::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let r = run_hybrid(&study.model, Some(&study.motion), &study.spec, &study.device_at(&[0.0]), &sinew_simulation::Controls::zero(0), None).unwrap();
    let col = |n: &str| r.actuator_names.iter().position(|a| a == n).unwrap_or_else(|| panic!("no actuator {n}"));
    let peak = |n: &str| r.actuator_force_n.iter().map(|f| f[col(n)].abs()).fold(0.0, f64::max);
    let (fx, fy, mz) = (peak("FX"), peak("FY"), peak("MZ"));
    println!("squat pelvis residuals: peak |FX| {fx:.3} N, |FY| {fy:.3} N, |MZ| {mz:.3} N m");
    assert!(fx < 20.0 && fy < 20.0 && mz < 10.0, "pelvis residuals too large");
}
