//! Umberger2010MuscleMetabolicsProbe values against OpenSim 4.6 on the metabolics tutorial's
//! CMC states (Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC*/walk_subject_states.sto
//! with walk_subject_controls.sto, models Models/Gait10dof18musc/subject01_metabolics*.osim:
//! no device, ankle spring, path spring, path actuator; 18 Millard2012EquilibriumMuscles with
//! damped compliant tendons). References: `tests/data/metabolics/<case>_probes.sto` (every 4th
//! state row), written by `scripts/make_metabolics_reference.py`.
//! Every probe value (TOTAL, BASAL, each muscle) must be within 1e-6 relative of OpenSim's:
//! `|sinew - OpenSim| <= 1e-6 max(|OpenSim|, 1 W)` (the floor: a muscle's rate at its 1 W/kg
//! minimum heat rate is about 0.1-1 W).

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::reference::opensim_models;
use sinew_simulation::metabolics::states::evaluate_states;
use sinew_simulation::metabolics::ProbeSet;
use std::path::Path;

const TOL: f64 = 1e-6;
const FLOOR_W: f64 = 1.0;

fn run(case: &str, model_file: &str, results: &str) -> (f64, String, f64, f64) {
    let models = opensim_models();
    let model_path = models.join("Models/Gait10dof18musc").join(model_file);
    let model = load_osim(&model_path).unwrap();
    let text = std::fs::read_to_string(&model_path).unwrap();
    let probes = ProbeSet::from_osim(&text, &model_path.display().to_string(), &model).unwrap();
    let dir = models.join("Tutorials/Design_to_Reduce_Metabolic_Cost/CMC").join(results);
    let states = Table::read(&dir.join("walk_subject_states.sto")).unwrap();
    let controls = Table::read(&dir.join("walk_subject_controls.sto")).unwrap();
    let got = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", Some((&controls, "walk_subject_controls.sto"))).unwrap();
    let reference = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/metabolics/{case}_probes.sto"))).unwrap();
    assert_eq!(reference.labels, got.labels, "{case}: labels differ from ProbeReporter's");
    let mut worst = 0.0f64;
    let mut worst_at = String::new();
    let (mut sum_ref, mut sum_got) = (0.0, 0.0);
    for (r, &t) in reference.time.iter().enumerate() {
        let row = 4 * r;
        assert!((got.time_s[row] - t).abs() < 1e-9, "{case}: row {row} time {} vs {t}", got.time_s[row]);
        for (c, label) in got.labels.iter().enumerate() {
            let want = reference.columns[c][r];
            let have = got.rows[row][c];
            let rel = (have - want).abs() / want.abs().max(FLOOR_W);
            if rel > worst {
                worst = rel;
                worst_at = format!("{label} at t = {t} (sinew {have}, OpenSim {want})");
            }
        }
        sum_ref += reference.columns[0][r];
        sum_got += got.rows[row][0];
    }
    let n = reference.time.len() as f64;
    let mean_all = got.rows.iter().map(|r| r[0]).sum::<f64>() / got.rows.len() as f64;
    println!("{case}: worst relative difference {worst:.3e} ({worst_at}); mean TOTAL sinew {:.6} W, OpenSim {:.6} W (compared rows); all {} rows: sinew {mean_all:.6} W", sum_got / n, sum_ref / n, got.rows.len());
    (worst, worst_at, sum_got / n, sum_ref / n)
}

#[test]
fn umberger_probes_match_opensim_46() {
    let cases = [
        ("none", "subject01_metabolics.osim", "ResultsCMC"),
        ("ankle_spring", "subject01_metabolics_spring.osim", "ResultsCMC_AnkleSpring"),
        ("path_spring", "subject01_metabolics_path_spring.osim", "ResultsCMC_PathSpring"),
        ("path_actuator", "subject01_metabolics_path_actuator.osim", "ResultsCMC_PathActuator"),
    ];
    let mut failures = Vec::new();
    for (case, model, results) in cases {
        let (worst, at, mean_got, mean_ref) = run(case, model, results);
        if worst > TOL {
            failures.push(format!("{case}: {worst:.3e} at {at}"));
        }
        assert!((mean_got - mean_ref).abs() <= TOL * mean_ref.abs(), "{case}: mean TOTAL {mean_got} vs {mean_ref}");
    }
    assert!(failures.is_empty(), "probe values beyond {TOL} relative: {failures:?}");
}
