//! Seed 003's EksoVest-like shoulder zone on a lifting motion
//! (`examples/studies/shoulder_lift_eksovest_hybrid_seed003.toml`: the thorax-locked
//! thoracoscapular model of testdata/opensim-reference, a min-jerk lift with a 2 kg box from
//! `scripts/make_shoulder_lift_motion.py`), hybrid study with every coordinate prescribed, the
//! zone's peak 0 and 10 N m. Printed: muscle effort, mean and peak activation of the deltoids
//! and supraspinatus, and the zone torque. Asserted (the seed's purpose, on the physics as
//! simulated): the study's effort is lower with the device and the clavicular deltoid (the main
//! shoulder flexor) is less active on average; every report time solves.

use sinew_analyses::so::FrameStatus;
use sinew_design::hybrid_study::HybridStudy;
use sinew_simulation::hybrid::run_hybrid;
use std::path::Path;

#[test]
fn shoulder_lift_eksovest_seed003() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/shoulder_lift_eksovest_hybrid_seed003.toml");
    let study = HybridStudy::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let zero = sinew_simulation::Controls::zero(0);
    let muscles = ["DeltoideusClavicle_A", "DeltoideusScapula_M", "DeltoideusScapula_P", "Supraspinatus_A"];
    let mut effort = Vec::new();
    let mut mean_ad = Vec::new();
    for (name, x) in [("without", [0.0]), ("with 10 N m zone", [10.0])] {
        let d = study.evaluate(0, &x);
        assert_eq!(d.failed_frames, 0, "{name}");
        let r = run_hybrid(&study.model, Some(&study.motion), &study.spec, &study.device_at(&x), &zero, None).unwrap();
        assert!(r.status.iter().all(|s| *s == FrameStatus::Solved));
        let e = d.objectives.as_ref().unwrap().effort_integral;
        let torque = r.controller_torque_nm.iter().map(|t| t[0]).fold(0.0, f64::max);
        let mut line = format!("lift {name}: muscle effort {e:.4} s, peak zone torque {torque:.2} N m;");
        for m in muscles {
            let k = r.actuator_names.iter().position(|n| n == m).unwrap_or_else(|| panic!("no {m}"));
            let a: Vec<f64> = r.activation.iter().map(|row| row[k]).collect();
            let mean = a.iter().sum::<f64>() / a.len() as f64;
            line += &format!(" {m} mean {mean:.4} peak {:.4};", a.iter().cloned().fold(0.0, f64::max));
            if m == "DeltoideusClavicle_A" {
                mean_ad.push(mean);
            }
        }
        println!("{line}");
        effort.push(e);
    }
    println!(
        "lift: effort {:+.1} %, DeltoideusClavicle_A mean activation {:+.1} % with the zone",
        100.0 * (effort[1] / effort[0] - 1.0),
        100.0 * (mean_ad[1] / mean_ad[0] - 1.0)
    );
    assert!(effort[1] < effort[0]);
    assert!(mean_ad[1] < mean_ad[0]);
}
