//! Bad inputs of the metabolic probes: a probe naming a muscle the model lacks, a states
//! table without a muscle's columns, non-finite state and control values, malformed probe
//! properties. Each is a typed error naming the file, probe / row and element.

use sinew_model::io::osim::{load_osim, parse_osim};
use sinew_model::io::table::Table;
use sinew_model::reference::opensim_models;
use sinew_simulation::metabolics::states::evaluate_states;
use sinew_simulation::metabolics::{MetabolicsError, ProbeSet};
use std::path::{Path, PathBuf};

fn model_path() -> PathBuf {
    opensim_models().join("Models/Gait10dof18musc/subject01_metabolics.osim")
}

fn cmc(file: &str) -> PathBuf {
    opensim_models().join("Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC").join(file)
}

/// The first `rows` data rows of a table file, with `edit` applied to the text.
fn table_text(path: &Path, rows: usize, edit: impl Fn(String) -> String) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let end = text.find("endheader").unwrap();
    let (head, rest) = text.split_at(end);
    let lines: Vec<&str> = rest.lines().take(2 + rows).collect();
    let t = format!("{}{}\n", head.replace("nRows=", "nRows_was="), lines.join("\n"));
    Table::parse(&edit(t), path).unwrap()
}

#[test]
fn probe_naming_a_missing_muscle_is_refused() {
    let path = model_path();
    let text = std::fs::read_to_string(&path).unwrap();
    let model = load_osim(&path).unwrap();
    let bad = text.replacen(
        "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name=\"vasti_r\"",
        "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name=\"vastus_nowhere\"",
        1,
    );
    assert_ne!(bad, text);
    let err = ProbeSet::from_osim(&bad, "subject01_metabolics.osim", &model).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(&err, MetabolicsError::UnknownMuscle { muscle, probe, .. } if muscle == "vastus_nowhere" && probe == "metabolics"), "{msg}");
    assert!(msg.contains("subject01_metabolics.osim: line "), "{msg}");
}

#[test]
fn malformed_probe_properties_are_refused() {
    let path = model_path();
    let text = std::fs::read_to_string(&path).unwrap();
    let model = load_osim(&path).unwrap();
    let bad = text.replacen("<aerobic_factor>1.5</aerobic_factor>", "<aerobic_factor>nan</aerobic_factor>", 1);
    let err = ProbeSet::from_osim(&bad, "m.osim", &model).unwrap_err();
    assert!(matches!(err, MetabolicsError::BadProperty { .. }) && err.to_string().contains("aerobic_factor"), "{err}");
    let bad = text.replacen(
        "<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>",
        "<ratio_slow_twitch_fibers>1.5</ratio_slow_twitch_fibers>",
        1,
    );
    let err = ProbeSet::from_osim(&bad, "m.osim", &model).unwrap_err();
    assert!(err.to_string().contains("hamstrings_r") && err.to_string().contains("ratio_slow_twitch_fibers"), "{err}");
    let bad = text.replacen("<probe_operation>value</probe_operation>", "<probe_operation>integrate</probe_operation>", 1);
    let err = ProbeSet::from_osim(&bad, "m.osim", &model).unwrap_err();
    assert!(matches!(err, MetabolicsError::Unsupported { .. }) && err.to_string().contains("integrate"), "{err}");
    // The same file parsed as a model still loads; disabled probes are not reported.
    let off = text.replacen("<enabled>true</enabled>", "<enabled>false</enabled>", 1);
    let m2 = parse_osim(&off, &path).unwrap();
    assert!(ProbeSet::from_osim(&off, "m.osim", &m2).unwrap().probes.is_empty());
}

#[test]
fn states_without_a_muscle_column_are_refused() {
    let path = model_path();
    let model = load_osim(&path).unwrap();
    let probes = ProbeSet::from_osim(&std::fs::read_to_string(&path).unwrap(), "m.osim", &model).unwrap();
    let states = table_text(&cmc("walk_subject_states.sto"), 3, |t| t.replace("gastroc_l.fiber_length", "gastroc_l.fibre_length_typo"));
    let err = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", None).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, MetabolicsError::MissingColumn { .. }), "{msg}");
    assert!(msg.contains("walk_subject_states.sto") && msg.contains("/forceset/gastroc_l/fiber_length") && msg.contains("gastroc_l.fiber_length"), "{msg}");
}

#[test]
fn non_finite_states_and_controls_are_refused() {
    let path = model_path();
    let model = load_osim(&path).unwrap();
    let probes = ProbeSet::from_osim(&std::fs::read_to_string(&path).unwrap(), "m.osim", &model).unwrap();
    // A NaN fibre length in row 2.
    let good = table_text(&cmc("walk_subject_states.sto"), 3, |t| t);
    let mut states = good.clone();
    let col = states.column_index("soleus_r.fiber_length").unwrap();
    states.columns[col][1] = f64::NAN;
    let err = evaluate_states(&model, &probes, &states, "walk_subject_states.sto", None).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("walk_subject_states.sto") && msg.contains("row 2") && msg.contains("soleus_r.fiber_length"), "{msg}");
    // An infinite speed.
    let mut states = good.clone();
    let col = states.column_index("knee_angle_r_u").unwrap();
    states.columns[col][0] = f64::INFINITY;
    let err = evaluate_states(&model, &probes, &states, "s.sto", None).unwrap_err();
    assert!(err.to_string().contains("row 1") && err.to_string().contains("knee_angle_r_u"), "{err}");
    // A NaN control.
    let mut controls = table_text(&cmc("walk_subject_controls.sto"), 3, |t| t);
    let col = controls.column_index("tib_ant_l").unwrap();
    controls.columns[col].iter_mut().for_each(|v| *v = f64::NAN);
    let err = evaluate_states(&model, &probes, &good, "s.sto", Some((&controls, "c.sto"))).unwrap_err();
    assert!(err.to_string().contains("c.sto") && err.to_string().contains("tib_ant_l"), "{err}");
    // The good rows evaluate to finite values.
    let ok = evaluate_states(&model, &probes, &good, "s.sto", None).unwrap();
    assert_eq!(ok.rows.len(), 3);
    assert!(ok.rows.iter().flatten().all(|v| v.is_finite()));
}
