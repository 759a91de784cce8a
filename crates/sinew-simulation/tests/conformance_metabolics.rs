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

/// Static optimization's assumptions (rigid tendons, excitation = activation) against OpenSim 4.6
/// run with `ignore_tendon_compliance = true` on every muscle (case `rigid_none`), evaluated two
/// ways: through the states path (`evaluate_states` on the rigid model, activations as
/// controls) and through the prescribed-motion library function `rigid_tendon_rates` (each
/// muscle's compiled law at sinew's path length and lengthening speed), as the design study's
/// `metabolic_energy` objective evaluates it.
#[test]
fn rigid_tendon_probes_match_opensim_46() {
    use sinew_dynamics::muscle::{CompiledMuscle, MuscleOptions};
    use sinew_kinematics::path::{PathData, PathSet};
    use sinew_kinematics::{KinematicsData, Tree};
    use sinew_model::{ForceKind, MuscleLaw};
    use sinew_simulation::metabolics::{rigid_tendon_rates, MuscleSample};

    let models = opensim_models();
    let model_path = models.join("Models/Gait10dof18musc/subject01_metabolics.osim");
    let mut model = load_osim(&model_path).unwrap();
    for f in &mut model.forces {
        if let ForceKind::Muscle { params, .. } = &mut f.kind {
            assert!(matches!(params.law, MuscleLaw::Millard2012(_)));
            params.ignore_tendon_compliance = true;
        }
    }
    let text = std::fs::read_to_string(&model_path).unwrap();
    let probes = ProbeSet::from_osim(&text, "subject01_metabolics.osim", &model).unwrap();
    let dir = models.join("Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC");
    let states = Table::read(&dir.join("walk_subject_states.sto")).unwrap();
    // Controls: each muscle's excitation = its activation state.
    let mut controls = states.clone();
    controls.labels = probes.muscles.clone();
    controls.columns = probes.muscles.iter().map(|m| states.column(&format!("{m}.activation")).unwrap().to_vec()).collect();
    let via_states = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", Some((&controls, "activations"))).unwrap();
    let reference = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/metabolics/rigid_none_probes.sto")).unwrap();
    assert_eq!(reference.labels, via_states.labels);

    // The library function on sinew's own path kinematics.
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let mut kin = KinematicsData::new(&tree);
    let mut pdata: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
    let muscles: Vec<(usize, CompiledMuscle)> = model
        .forces
        .iter()
        .enumerate()
        .filter_map(|(i, f)| match &f.kind {
            ForceKind::Muscle { params, .. } => {
                Some((paths.index_of(sinew_model::ForceId(i as u32)).unwrap(), CompiledMuscle::try_new(params, MuscleOptions::default()).unwrap()))
            }
            _ => None,
        })
        .collect();
    let nq = model.coordinates.len();
    let q_col: Vec<&[f64]> = model.coordinates.iter().map(|c| states.column(&c.name).unwrap()).collect();
    let u_col: Vec<&[f64]> = model.coordinates.iter().map(|c| states.column(&format!("{}_u", c.name)).unwrap()).collect();
    let a_col: Vec<&[f64]> = probes.muscles.iter().map(|m| states.column(&format!("{m}.activation")).unwrap()).collect();
    let mut samples = vec![MuscleSample::default(); muscles.len()];
    let mut per_muscle = vec![0.0; muscles.len()];
    let (mut worst_states, mut worst_lib) = (0.0f64, 0.0f64);
    let mut at = String::new();
    for (r, &t) in reference.time.iter().enumerate() {
        let row = 4 * r;
        let q: Vec<f64> = (0..nq).map(|i| q_col[i][row]).collect();
        let u: Vec<f64> = (0..nq).map(|i| u_col[i][row]).collect();
        kin.update_positions(&tree, &q);
        kin.update_velocities(&tree, &u);
        let mut inputs = Vec::new();
        for (k, (p, law)) in muscles.iter().enumerate() {
            pdata[*p].compute_geometry(&model, &paths.paths[*p], &kin, &q);
            pdata[*p].compute_speed(&model, &paths.paths[*p], &kin, &q, &u);
            inputs.push(Some((law, pdata[*p].length_m, pdata[*p].lengthening_speed_mps, a_col[k][row])));
        }
        let total = rigid_tendon_rates(&probes, &inputs, &mut samples, &mut per_muscle);
        let lib_row: Vec<f64> = std::iter::once(total).chain(std::iter::once(0.0)).chain(per_muscle.iter().copied()).collect();
        for (c, label) in reference.labels.iter().enumerate() {
            let want = reference.columns[c][r];
            let scale = want.abs().max(FLOOR_W);
            let rs = (via_states.rows[row][c] - want).abs() / scale;
            let rl = (lib_row[c] - want).abs() / scale;
            if rs.max(rl) > worst_states.max(worst_lib) {
                at = format!("{label} at t = {t} (states {}, library {}, OpenSim {want})", via_states.rows[row][c], lib_row[c]);
            }
            worst_states = worst_states.max(rs);
            worst_lib = worst_lib.max(rl);
        }
    }
    println!("rigid_none: worst relative difference via states {worst_states:.3e}, via rigid_tendon_rates {worst_lib:.3e} ({at})");
    assert!(worst_states <= TOL && worst_lib <= TOL, "rigid tendon probes beyond {TOL}: {at}");
}

/// Bhargava2004MuscleMetabolicsProbe against OpenSim 4.6 (case `bhargava_none`: the no-device
/// states with two Bhargava probes added after the Umberger one, `tests/data/metabolics/
/// bhargava_probeset.xml` as OpenSim printed the ProbeSet, spliced into the model text here).
#[test]
fn bhargava_probes_match_opensim_46() {
    let models = opensim_models();
    let model_path = models.join("Models/Gait10dof18musc/subject01_metabolics.osim");
    let model = load_osim(&model_path).unwrap();
    let text = std::fs::read_to_string(&model_path).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/metabolics");
    let probeset = std::fs::read_to_string(data.join("bhargava_probeset.xml")).unwrap();
    let (a, b) = (text.find("<ProbeSet").unwrap(), text.find("</ProbeSet>").unwrap() + "</ProbeSet>".len());
    let spliced = format!("{}{}{}", &text[..a], probeset.trim(), &text[b..]);
    let probes = ProbeSet::from_osim(&spliced, "subject01_metabolics.osim + bhargava_probeset.xml", &model).unwrap();
    assert_eq!(probes.probes.len(), 3);
    let dir = models.join("Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC");
    let states = Table::read(&dir.join("walk_subject_states.sto")).unwrap();
    let controls = Table::read(&dir.join("walk_subject_controls.sto")).unwrap();
    let got = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", Some((&controls, "walk_subject_controls.sto"))).unwrap();
    let reference = Table::read(&data.join("bhargava_none_probes.sto")).unwrap();
    assert_eq!(reference.labels, got.labels);
    let mut worst = 0.0f64;
    let mut at = String::new();
    for (r, &t) in reference.time.iter().enumerate() {
        let row = 4 * r;
        for (c, label) in got.labels.iter().enumerate() {
            let want = reference.columns[c][r];
            let rel = (got.rows[row][c] - want).abs() / want.abs().max(FLOOR_W);
            if rel > worst && label.starts_with("bhargava") {
                worst = rel;
                at = format!("{label} at t = {t} (sinew {}, OpenSim {want})", got.rows[row][c]);
            }
        }
    }
    let col = |l: &str| got.labels.iter().position(|x| x == l).unwrap();
    let mean = |c: usize| got.rows.iter().map(|r| r[c]).sum::<f64>() / got.rows.len() as f64;
    println!(
        "bhargava_none: worst relative difference {worst:.3e} ({at}); mean bhargava_TOTAL {:.3} W, bhargava_force_TOTAL {:.3} W",
        mean(col("bhargava_TOTAL")),
        mean(col("bhargava_force_TOTAL"))
    );
    assert!(worst <= TOL, "Bhargava probes beyond {TOL}: {at}");
}

/// Bhargava2004SmoothedMuscleMetabolics against OpenSim 4.6 (case `smoothed_none`: three
/// components, tanh smoothing, huber smoothing with the force-dependent shortening constant and
/// no negative work, and no smoothing; `tests/data/metabolics/smoothed_components.xml` as
/// OpenSim printed them, spliced into the model's `<components>` here).
#[test]
fn bhargava_smoothed_matches_opensim_46() {
    let models = opensim_models();
    let model_path = models.join("Models/Gait10dof18musc/subject01_metabolics.osim");
    let model = load_osim(&model_path).unwrap();
    let text = std::fs::read_to_string(&model_path).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/metabolics");
    let comps = std::fs::read_to_string(data.join("smoothed_components.xml")).unwrap();
    // Only the components: drop the model's Umberger probe.
    let (a, b) = (text.find("<ProbeSet").unwrap(), text.find("</ProbeSet>").unwrap() + "</ProbeSet>".len());
    let end = text.rfind("</Model>").unwrap();
    let spliced = format!("{}{}<components>{}</components>{}", &text[..a], &text[b..end], comps, &text[end..]);
    let probes = ProbeSet::from_osim(&spliced, "subject01_metabolics.osim + smoothed_components.xml", &model).unwrap();
    assert_eq!(probes.probes.len(), 3);
    let dir = models.join("Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC");
    let states = Table::read(&dir.join("walk_subject_states.sto")).unwrap();
    let controls = Table::read(&dir.join("walk_subject_controls.sto")).unwrap();
    let got = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", Some((&controls, "walk_subject_controls.sto"))).unwrap();
    let reference = Table::read(&data.join("smoothed_none_probes.sto")).unwrap();
    assert_eq!(reference.labels, got.labels);
    let mut worst = 0.0f64;
    let mut at = String::new();
    for (r, &t) in reference.time.iter().enumerate() {
        let row = 4 * r;
        for (c, label) in got.labels.iter().enumerate() {
            let want = reference.columns[c][r];
            let rel = (got.rows[row][c] - want).abs() / want.abs().max(FLOOR_W);
            if rel > worst {
                worst = rel;
                at = format!("{label} at t = {t} (sinew {}, OpenSim {want})", got.rows[row][c]);
            }
        }
    }
    let col = |l: &str| got.labels.iter().position(|x| x == l).unwrap();
    let mean = |c: usize| got.rows.iter().map(|r| r[c]).sum::<f64>() / got.rows.len() as f64;
    println!(
        "smoothed_none: worst relative difference {worst:.3e} ({at}); mean TOTAL tanh {:.3} W, huber {:.3} W, sharp {:.3} W",
        mean(col("smoothed_tanh_TOTAL")),
        mean(col("smoothed_huber_TOTAL")),
        mean(col("sharp_TOTAL"))
    );
    assert!(worst <= TOL, "smoothed Bhargava beyond {TOL}: {at}");
}

/// Umberger2010 on OpenSim 4.6's own forward simulations (states by OpenSim path, constant
/// excitations 0.8 / 0.2): Tug_of_War_Millard (damped compliant Millard2012) and Tug_of_War
/// (Thelen2003), probes from `tug_probeset.xml` / `tug_thelen_probeset.xml`.
#[test]
fn umberger_on_forward_simulation_states_matches_opensim_46() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for (case, model_file, states_file, probes_file, exc) in [
        ("forward_tug_millard", "Tug_of_War_Millard.osim", "tug_of_war_millard_states.sto", "tug_probeset.xml", [("LeftMuscle", 0.8), ("RightMuscle", 0.2)]),
        ("forward_tug_thelen", "Tug_of_War.osim", "tug_of_war_states.sto", "tug_thelen_probeset.xml", [("muscle1", 0.8), ("muscle2", 0.2)]),
    ] {
        let model_path = opensim_models().join("Models/Tug_of_War").join(model_file);
        let model = load_osim(&model_path).unwrap();
        let text = std::fs::read_to_string(&model_path).unwrap();
        let ps = std::fs::read_to_string(data.join("metabolics").join(probes_file)).unwrap();
        let (a, b) = (text.find("<ProbeSet").unwrap(), text.find("</ProbeSet>").unwrap() + "</ProbeSet>".len());
        let probes = ProbeSet::from_osim(&format!("{}{}{}", &text[..a], ps.trim(), &text[b..]), model_file, &model).unwrap();
        let states = Table::read(&data.join("forward_sim").join(states_file)).unwrap();
        let controls = Table {
            name: "controls".into(),
            header: vec![],
            in_degrees: false,
            labels: exc.iter().map(|(n, _)| n.to_string()).collect(),
            time: vec![0.0, 1.0],
            columns: exc.iter().map(|(_, v)| vec![*v, *v]).collect(),
        };
        let got = evaluate_states(&model, &probes, &states, states_file, Some((&controls, "constant"))).unwrap();
        let reference = Table::read(&data.join("metabolics").join(format!("{case}_probes.sto"))).unwrap();
        assert_eq!(reference.labels, got.labels);
        let mut worst = 0.0f64;
        let mut at = String::new();
        for r in 0..reference.time.len() {
            for c in 0..got.labels.len() {
                let want = reference.columns[c][r];
                let rel = (got.rows[r][c] - want).abs() / want.abs().max(FLOOR_W);
                if rel > worst {
                    worst = rel;
                    at = format!("{} at t = {} (sinew {}, OpenSim {want})", got.labels[c], reference.time[r], got.rows[r][c]);
                }
            }
        }
        println!("{case}: worst relative difference {worst:.3e} ({at})");
        assert!(worst <= TOL, "{case}: beyond {TOL}: {at}");
    }
}
