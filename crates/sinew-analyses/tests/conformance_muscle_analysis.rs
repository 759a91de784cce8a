//! Conformance of path lengths and moment arms with OpenSim 4.6 (reference folder
//! `testdata/opensim-reference`): arm26 and thoracoscapular MuscleAnalysis, and the
//! gait-model path lengths of `testGeometryPathWrapping`.

use sinew_analyses::motion::{map_table, map_table_with, MissingCoordinate, States};
use sinew_analyses::muscle_analysis::{run_muscle_analysis, MomentArmMethod, MuscleAnalysis, MuscleAnalysisOptions};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::{load_osim, load_osim_with, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::Model;
use std::path::Path;

fn states_of(model: &Model, file: &Path) -> States {
    let t = Table::read(file).unwrap();
    map_table(model, &t, file).unwrap().states(model, MissingCoordinate::Zero, file).unwrap()
}

fn analyse(model: &Model, states: &States, coords: &[&str], method: MomentArmMethod) -> MuscleAnalysis {
    let tree = Tree::new(model);
    let paths = PathSet::new(model, &tree);
    let coords = coords.iter().map(|c| model.coord_id(c).unwrap().idx()).collect();
    run_muscle_analysis(model, &tree, &paths, states, &MuscleAnalysisOptions { coords, method, muscles_only: true })
}

/// Max abs difference between our per-frame values and a reference table column by name.
fn max_err(ours: &[Vec<f64>], times: &[f64], names: &[String], reference: &Table, col_name: impl Fn(&str) -> String) -> (f64, String) {
    let rows: Vec<(usize, usize)> =
        reference.time.iter().enumerate().filter_map(|(ri, t)| times.iter().position(|x| (x - t).abs() < 1e-9).map(|f| (ri, f))).collect();
    assert_eq!(rows.len(), reference.time.len(), "every reference row has a frame");
    let mut worst = (0.0, String::new());
    for (k, n) in names.iter().enumerate() {
        let col = reference.column(&col_name(n)).unwrap_or_else(|| panic!("reference has no column {}", col_name(n)));
        for &(ri, f) in &rows {
            let row = &ours[f];
            let e = (row[k] - col[ri]).abs();
            if e > worst.0 || e.is_nan() {
                worst = (e, format!("{n} at t={}", reference.time[ri]));
            }
        }
    }
    worst
}

#[test]
fn arm26_lengths_and_moment_arms() {
    let r = sinew_model::reference::opensim_reference();
    let dir = r.join("arm26/results/muscle_analysis");
    let opts = LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) };
    let model = load_osim_with(&r.join("arm26/arm26.osim"), &opts).unwrap();
    let states = states_of(&model, &dir.join("arm26_states_used.sto"));
    let ma = analyse(&model, &states, &["r_shoulder_elev", "r_elbow_flex"], MomentArmMethod::GeneralizedForce);
    let len_ref = Table::read(&dir.join("arm26_MuscleAnalysis_Length.sto")).unwrap();
    let (e, at) = max_err(&ma.length_m, &ma.time, &ma.names, &len_ref, |n| n.to_string());
    println!("arm26 length max error {e:.3e} m ({at})");
    assert!(e < 1e-6, "arm26 length error {e} at {at}");
    for (ci, c) in ["r_shoulder_elev", "r_elbow_flex"].iter().enumerate() {
        let mref = Table::read(&dir.join(format!("arm26_MuscleAnalysis_MomentArm_{c}.sto"))).unwrap();
        let (e, at) = max_err(&ma.moment_arm_m[ci], &ma.time, &ma.names, &mref, |n| n.to_string());
        println!("arm26 moment arm {c} max error {e:.3e} m ({at})");
        assert!(e < 1e-5, "arm26 moment arm {c} error {e} at {at}");
    }
}

#[test]
fn gait_model_lengths_match_std() {
    let r = sinew_model::reference::opensim_reference();
    for (model_file, motion, std) in [
        ("subject_walk_armless_18musc.osim", "subject_walk_armless_coordinates.mot", "std_testGeometryPathWrapping_subject_walk_armless_muscle_lengths.sto"),
        ("walk_gait1018_subject01.osim", "walk_gait1018_state_reference.mot", "std_testGeometryPathWrapping_walk_gait1018_muscle_lengths.sto"),
    ] {
        let w = r.join("wrapping");
        let model = load_osim(&w.join(model_file)).unwrap();
        let t = Table::read(&w.join(motion)).unwrap();
        // The test feeds the coordinate table directly (absolute state names, radians), no splines.
        let mapped = map_table_with(&model, &t, &w.join(motion), true).unwrap();
        let states = mapped.states(&model, MissingCoordinate::Default, &w.join(motion)).unwrap();
        let ma = analyse(&model, &states, &[], MomentArmMethod::GeneralizedForce);
        let reference = Table::read(&w.join(std)).unwrap();
        let mut worst = (0.0f64, String::new());
        for (k, n) in ma.names.iter().enumerate() {
            let col = reference.column(&format!("/forceset/{n}|length")).or_else(|| reference.column(n)).unwrap_or_else(|| panic!("no column for {n}"));
            for f in 0..col.len() {
                let rel = (ma.length_m[f][k] - col[f]).abs() / col[f].abs();
                if rel > worst.0 || rel.is_nan() {
                    worst = (rel, format!("{n} frame {f}"));
                }
            }
        }
        for (k, n) in ma.names.iter().enumerate() {
            let col = reference.column(&format!("/forceset/{n}|length")).unwrap();
            let m = (0..col.len()).map(|f| (ma.length_m[f][k] - col[f]).abs()).fold(0.0, f64::max);
            if m > 1e-9 {
                println!("  {n}: max abs error {m:.3e} m");
            }
            if std::env::var("SINEW_DEBUG").is_ok() && m > 1e-4 {
                for f in 0..col.len() {
                    println!("    frame {f}: ours {:.9} ref {:.9}", ma.length_m[f][k], col[f]);
                }
            }
        }
        println!("{model_file}: max relative length error {:.3e} ({})", worst.0, worst.1);
        assert!(worst.0 < 1e-6, "{model_file}: {} at {}", worst.0, worst.1);
    }
}

/// Pairs of (muscle, coordinate) that `moment_arm_consistency.csv` marks `yes`.
fn consistent_pairs(r: &Path) -> Vec<(String, String, bool)> {
    let text = std::fs::read_to_string(r.join("thoracoscapular/moment_arm_consistency.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mi = header.iter().position(|h| *h == "muscle").unwrap();
    let ci = header.iter().position(|h| *h == "coordinate").unwrap();
    let yi = header.iter().position(|h| h.contains("consistent") || *h == "agrees").unwrap_or(header.len() - 1);
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[mi].to_string(), f[ci].to_string(), f[yi].trim() == "yes")
        })
        .collect()
}

#[test]
fn thoracoscapular_lengths_and_consistent_moment_arms() {
    let r = sinew_model::reference::opensim_reference();
    let t = r.join("thoracoscapular");
    let res = t.join("results/tsm_muscle_analysis");
    let model = load_osim(&t.join("tsm_thoraxlocked.osim")).unwrap();
    let states = states_of(&model, &t.join("results/so_nodevice/so_nodevice_states_used.sto"));
    let coords =
        ["clav_prot", "clav_elev", "scapula_abduction", "scapula_elevation", "scapula_upward_rot", "scapula_winging", "plane_elv", "shoulder_elv", "axial_rot"];
    let ma = analyse(&model, &states, &coords, MomentArmMethod::GeneralizedForce);
    let len_ref = Table::read(&res.join("tsm_muscle_analysis_MuscleAnalysis_Length.sto")).unwrap();
    let (e, at) = max_err(&ma.length_m, &ma.time, &ma.names, &len_ref, |n| n.to_string());
    println!("thoracoscapular length max error {e:.3e} m ({at})");
    assert!(e < 1e-4, "length error {e} at {at}");
    let pairs = consistent_pairs(&r);
    let mut worst_yes = (0.0f64, String::new());
    let mut worst_no = (0.0f64, String::new());
    for (ci, c) in coords.iter().enumerate() {
        let mref = Table::read(&res.join(format!("tsm_muscle_analysis_MuscleAnalysis_MomentArm_{c}.sto"))).unwrap();
        for (k, n) in ma.names.iter().enumerate() {
            let yes = pairs.iter().find(|(m, cc, _)| m == n && cc == c).map(|p| p.2).unwrap_or(false);
            let col = mref.column(n).unwrap();
            for f in 0..col.len() {
                let e = (ma.moment_arm_m[ci][f][k] - col[f]).abs();
                let w = if yes { &mut worst_yes } else { &mut worst_no };
                if e > w.0 {
                    *w = (e, format!("{n} about {c} at t={}", mref.time[f]));
                }
            }
        }
    }
    println!("thoracoscapular moment arms, 'yes' pairs: max error {:.3e} m ({})", worst_yes.0, worst_yes.1);
    println!("thoracoscapular moment arms, 'no' pairs:  max error {:.3e} m ({})", worst_no.0, worst_no.1);
    assert!(worst_yes.0 < 1e-4, "{} at {}", worst_yes.0, worst_yes.1);
}
