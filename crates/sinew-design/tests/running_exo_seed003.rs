//! Seed 003's running example (section 3.3, Fig. 4c), `examples/studies/running_exo_controllers_seed003.toml`:
//! Hamner's subject02 (testdata Pipelines/Hamner: registered model, IK, measured GRF) over one
//! right gait cycle with a right-leg exoskeleton (`scripts/make_running_exo_model.py`) on femur
//! and tibia straps (Table 1), hybrid ID/FD. Measured and printed:
//! - the fraction of the cycle's report times at which controller 2's (assistance) fore-aft
//!   strap force has the opposite sign to the passive exoskeleton's, per strap;
//! - the peak hip and knee reaction forces (on the child, N) of passive, controller 1,
//!   controller 2 and the runner without the exoskeleton.
//!
//! The claims asserted are the seed's, on the physics as simulated (no parameter of the example
//! was chosen from these numbers): controller 2's fore-aft strap forces have the opposite sign
//! over most (> 50 %) of the cycle on at least one strap, and its peak knee or hip reaction is
//! below the passive exoskeleton's. Every run's recruitment must solve at every report time.
//! Measured when written: opposite sign at 59 % (femur) and 44 % (tibia) of the report times;
//! peak hip reaction passive 5959 N vs controller 2 4978 N, knee 6672 N vs 6391 N (assistance from
//! the same evaluation's human torque; 4981 / 6388 N with the previous evaluation's).
//! Also printed per report time: the fore-aft strap forces of passive and controller 2, the
//! assistance part (controller 2 minus passive), the controller torques and the tibia strap's
//! fore-aft stretch, and the sign fractions in stance (measured right vertical GRF > 50 N) and swing.

use sinew_analyses::joint_reaction_analysis::reaction_requests;
use sinew_analyses::so::FrameStatus;
use sinew_design::hybrid_study::HybridStudy;
use sinew_simulation::hybrid::reactions::{hybrid_joint_reactions, peak_reaction_force_n};
use sinew_simulation::hybrid::{run_hybrid, HybridResult};
use std::path::Path;

struct Case {
    name: &'static str,
    run: HybridResult,
    peaks: Vec<f64>,
}

#[test]
fn running_exo_controllers_seed003() {
    assert!(sinew_model::reference::opensim_models().is_dir(), "testdata/opensim-models is missing");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/running_exo_controllers_seed003.toml");
    let study = HybridStudy::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(study.variables.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(), ["interference", "assistance"]);
    let zero = sinew_simulation::Controls::zero(0);
    let joints = ["hip_r".to_string(), "knee_r".to_string()];
    let mut cases = Vec::new();
    for (name, x) in [("passive", [0.0, 0.0]), ("controller 1 (interference)", [0.6, 0.0]), ("controller 2 (assistance)", [0.0, 0.5])] {
        let d = study.device_at(&x);
        let run = run_hybrid(&study.model, Some(&study.motion), &study.spec, &d, &zero, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(run.status.iter().all(|s| *s == FrameStatus::Solved), "{name}: recruitment failed at some report time");
        let req = reaction_requests(&study.model.model, &joints, &[], &[]).unwrap();
        let jr = hybrid_joint_reactions(&study.model, &study.spec, &d, &run, &req).unwrap();
        cases.push(Case { name, peaks: peak_reaction_force_n(&jr), run });
    }
    let (hm, motion, spec) = study.no_device.as_ref().expect("the example has exo_bodies");
    let alone = run_hybrid(hm, Some(motion), spec, &Default::default(), &zero, None).unwrap();
    let req = reaction_requests(&hm.model, &joints, &[], &[]).unwrap();
    let alone_peaks = peak_reaction_force_n(&hybrid_joint_reactions(hm, spec, &Default::default(), &alone, &req).unwrap());
    let (passive, c1, c2) = (&cases[0], &cases[1], &cases[2]);
    let n = passive.run.time_s.len();
    assert!(n > 30, "{n} report times");
    println!("Hamner running, right gait cycle {:.3} .. {:.3} s, {n} report times", passive.run.time_s[0], passive.run.time_s[n - 1]);
    let mut best_fraction = 0.0f64;
    for (k, strap) in passive.run.strap_names.iter().enumerate() {
        let fx = |c: &Case| c.run.straps.iter().map(|s| s[k].force_on_exo_n[0]).collect::<Vec<f64>>();
        let (p, a, b) = (fx(passive), fx(c1), fx(c2));
        // Report times after the first (all cases start from the same state at rest in the straps).
        let opposite = (1..n).filter(|&i| p[i] * b[i] < 0.0).count();
        let fraction = opposite as f64 / (n - 1) as f64;
        let rms = |v: &[f64]| (v[1..].iter().map(|x| x * x).sum::<f64>() / (n - 1) as f64).sqrt();
        println!(
            "{strap} strap fore-aft force: controller 2 opposite in sign to passive at {opposite}/{} report times ({:.0} %); rms passive {:.1} N, controller 1 {:.1} N, controller 2 {:.1} N",
            n - 1,
            100.0 * fraction,
            rms(&p),
            rms(&a),
            rms(&b)
        );
        best_fraction = best_fraction.max(fraction);
    }
    for (j, joint) in joints.iter().enumerate() {
        println!(
            "peak {joint} reaction force (on the child): passive {:.1} N, controller 1 {:.1} N, controller 2 {:.1} N, no exoskeleton {:.1} N",
            passive.peaks[j], c1.peaks[j], c2.peaks[j], alone_peaks[j]
        );
    }
    for c in &cases {
        println!("{}: {} report times, {} steps, {} evaluations", c.name, c.run.time_s.len(), c.run.steps, c.run.evaluations);
    }
    // Where the signs agree: per report time, and by phase (stance from the measured GRF).
    let grf = sinew_model::io::table::Table::read(&sinew_model::reference::opensim_models().join("Pipelines/Hamner/subject02_running_grf.mot")).unwrap();
    let vy = grf.column("ground_force_vy").unwrap();
    let at = |t: f64| {
        let k = grf.time.partition_point(|v| *v <= t).clamp(1, grf.time.len() - 1);
        vy[k - 1] + (vy[k] - vy[k - 1]) * (t - grf.time[k - 1]) / (grf.time[k] - grf.time[k - 1])
    };
    println!("t, right vGRF, femur fx passive / c2 / c2-passive, tibia fx passive / c2 / c2-passive, c2 hip / knee assist torque, tibia dx passive / c2 (mm)");
    let ids: Vec<usize> = ["hip_assist", "knee_assist"].iter().map(|n| c2.run.controller_names.iter().position(|c| c == n).unwrap()).collect();
    let mut phase = [[0usize; 4]; 2]; // per strap: stance opposite, stance total, swing opposite, swing total
    for i in 1..n {
        let t = passive.run.time_s[i];
        let g = at(t);
        let f = |c: &Case, k: usize| c.run.straps[i][k].force_on_exo_n[0];
        println!(
            "{t:.3} {g:7.0} | {:7.1} {:7.1} {:7.1} | {:7.1} {:7.1} {:7.1} | {:7.1} {:7.1} | {:6.2} {:6.2}",
            f(passive, 0),
            f(c2, 0),
            f(c2, 0) - f(passive, 0),
            f(passive, 1),
            f(c2, 1),
            f(c2, 1) - f(passive, 1),
            c2.run.controller_torque_nm[i][ids[0]],
            c2.run.controller_torque_nm[i][ids[1]],
            1e3 * passive.run.straps[i][1].displacement_m[0],
            1e3 * c2.run.straps[i][1].displacement_m[0]
        );
        for (k, ph) in phase.iter_mut().enumerate() {
            let o = if g > 50.0 { 0 } else { 2 };
            ph[o + 1] += 1;
            if f(passive, k) * f(c2, k) < 0.0 {
                ph[o] += 1;
            }
        }
    }
    for (k, ph) in phase.iter().enumerate() {
        println!("{} strap: opposite sign in stance {}/{}, in swing {}/{}", ["femur", "tibia"][k], ph[0], ph[1], ph[2], ph[3]);
    }
    assert!(best_fraction > 0.5, "controller 2's fore-aft strap forces are opposite to passive over only {:.0} % of the cycle", 100.0 * best_fraction);
    assert!(
        c2.peaks[0] < passive.peaks[0] || c2.peaks[1] < passive.peaks[1],
        "controller 2's peak hip/knee reactions {:?} are not below passive {:?}",
        c2.peaks,
        passive.peaks
    );
}
