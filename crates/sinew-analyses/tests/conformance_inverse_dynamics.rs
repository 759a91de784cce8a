//! Inverse dynamics against OpenSim 4.6's InverseDynamicsTool (arm26 with a 6 Hz filter,
//! thoracoscapular flexion motion without filter) and the opensim-core std file.

use sinew_analyses::inverse_dynamics::run_inverse_dynamics;
use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use std::path::Path;

/// Max |ours - reference| over rows whose time matches (within 1e-9 s) and all columns.
fn compare(model_path: &Path, motion: &Path, lowpass: Option<f64>, range: Option<(f64, f64)>, reference: &Path) -> (f64, String, usize) {
    let model = load_osim(model_path).unwrap();
    let table = Table::read(motion).unwrap();
    let mapped = map_table_with(&model, &table, motion, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, lowpass, MissingCoordinate::Default, motion).unwrap();
    let tree = Tree::new(&model);
    let id = run_inverse_dynamics(&model, &tree, &prepared, range, None);
    let r = Table::read(reference).unwrap();
    let mut worst = (0.0f64, String::new(), 0usize);
    for (ri, &t) in r.time.iter().enumerate() {
        let Some(f) = id.time.iter().position(|x| (x - t).abs() < 1e-9) else { continue };
        worst.2 += 1;
        for (k, label) in id.labels.iter().enumerate() {
            let col = r.column(label).unwrap_or_else(|| panic!("reference has no column {label}"));
            let e = (id.tau[f][k] - col[ri]).abs();
            if std::env::var("SINEW_DEBUG").is_ok() && e > 1e-5 {
                println!("  {label} t={t} ours {} ref {} err {e:.2e}", id.tau[f][k], col[ri]);
            }
            if e > worst.0 || e.is_nan() {
                worst.0 = e;
                worst.1 = format!("{label} at t={t}");
            }
        }
    }
    worst
}

#[test]
fn arm26_matches_opensim_and_std() {
    let r = sinew_model::reference::opensim_reference();
    let d = r.join("arm26/id_tool");
    let (e, at, n) = compare(
        &d.join("arm26.osim"),
        &d.join("arm26_InverseKinematics.mot"),
        Some(6.0),
        Some((0.0, 1.0)),
        &r.join("arm26/results/id_tool/arm26_InverseDynamics.sto"),
    );
    println!("arm26 ID vs OpenSim 4.6: max {e:.3e} N m ({at}) over {n} rows");
    assert!(n >= 120);
    assert!(e < 1e-5, "{e} at {at}");
    let (e, at, n) =
        compare(&d.join("arm26.osim"), &d.join("arm26_InverseKinematics.mot"), Some(6.0), Some((0.0, 1.0)), &d.join("std_arm26_InverseDynamics.sto"));
    println!("arm26 ID vs std: max {e:.3e} N m ({at}) over {n} rows");
    assert!(n >= 100);
    assert!(e < 2e-3, "{e} at {at}");
}

#[test]
fn thoracoscapular_flexion_matches_opensim() {
    let r = sinew_model::reference::opensim_reference();
    let t = r.join("thoracoscapular");
    for (model, reference) in [
        ("tsm_thoraxlocked.osim", "results/id_motion_locked/tsm_id_locked.sto"),
        ("ThoracoscapularShoulderModel.osim", "results/id_motion_asis/tsm_id_asis.sto"),
    ] {
        let (e, at, n) = compare(&t.join(model), &t.join("tsm_flexion_motion.mot"), None, None, &t.join(reference));
        println!("thoracoscapular ID ({model}) vs OpenSim 4.6: max {e:.3e} N m ({at}) over {n} rows");
        assert!(n == 401);
        assert!(e < 1e-4, "{e} at {at}");
    }
}
