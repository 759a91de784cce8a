//! The `metabolic_energy` objective on the example study
//! `examples/studies/elbow_exotendon_metabolic.toml` (elbow model without a ProbeSet: OpenSim
//! 4.6's Umberger2010 defaults on every muscle; SO activations with rigid tendons). The
//! per-frame rates are recomputed with the library function
//! `sinew_simulation::metabolics::rigid_tendon_rates` (checked against OpenSim 4.6 in
//! sinew-simulation's conformance_metabolics) and integrated; per-muscle energies sum to the
//! total; a slack band gives exactly the baseline; an assisting band lowers the energy.

use sinew_analyses::so::ActuatorKind;
use sinew_design::objective::integrate;
use sinew_design::run::run_study;
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use sinew_simulation::metabolics::{rigid_tendon_rates, MuscleSample};
use std::path::Path;

#[test]
fn metabolic_energy_objective_on_the_elbow_exotendon_study() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/elbow_exotendon_metabolic.toml");
    let study = Study::load(&file).unwrap();
    let probes = study.metabolics.clone();
    assert_eq!(probes.probes.len(), 1, "default Umberger2010 probe");
    let engine = Engine::new(study).unwrap();
    let base = &engine.motions[0].baseline;
    let series = base.series.as_ref().expect("the baseline keeps its series");
    let e = base.metrics.metabolic_energy;
    assert!(e.is_finite() && e > 0.0, "baseline metabolic energy {e}");

    // Recompute each frame from the SO controls with the library function.
    let mc = &engine.motions[0];
    let nm = probes.muscles.len();
    let mut samples = vec![MuscleSample::default(); nm];
    let mut per = vec![0.0; nm];
    let mut totals = Vec::new();
    for (fi, x) in series.controls.iter().enumerate() {
        let mut inputs = vec![None; nm];
        for (j, a) in engine.actuators.iter().enumerate() {
            if let ActuatorKind::Muscle { law, .. } = &a.kind {
                let k = probes.muscles.iter().position(|m| *m == a.name).unwrap();
                inputs[k] = Some((&**law, mc.actuator_length[fi][j], mc.actuator_speed[fi][j], x[j]));
            }
        }
        totals.push(rigid_tendon_rates(&probes, &inputs, &mut samples, &mut per));
        for (k, p) in per.iter().enumerate() {
            assert_eq!(p.to_bits(), series.metabolic_rate_w[fi][k].to_bits(), "frame {fi} muscle {}", probes.muscles[k]);
        }
    }
    let recomputed = integrate(&series.time, &totals);
    let per_muscle_sum: f64 = series.metabolic_energy_j.iter().sum();
    println!(
        "baseline metabolic energy {e:.6} J (recomputed {recomputed:.6} J, per-muscle sum {per_muscle_sum:.6} J over {} muscles, {:.3} s)",
        nm,
        series.time.last().unwrap() - series.time[0]
    );
    assert!((recomputed - e).abs() <= 1e-12 * e);
    assert!((per_muscle_sum - e).abs() <= 1e-9 * e, "basal is off: muscles sum to the total");
    assert_eq!(series.metabolic_muscle_names, probes.muscles);

    // The grid: slack bands are exactly the baseline; some band lowers the metabolic energy.
    let run = run_study(&engine, None, &|_, _| {});
    let by_rest: Vec<(f64, f64)> = run.rows.iter().map(|r| (r.result.x[0], r.result.score)).collect();
    println!("rest length -> metabolic energy ratio: {by_rest:?}");
    for (r, s) in by_rest.iter().filter(|(r, _)| *r >= 0.4) {
        assert_eq!(*s, 1.0, "slack band at rest length {r}");
    }
    let best = by_rest.iter().map(|(_, s)| *s).fold(f64::INFINITY, f64::min);
    assert!(best < 0.95, "an assisting band should lower the metabolic energy, best ratio {best}");
}
