//! Constrained forward dynamics against OpenSim 4.6: the thorax-locked thoracoscapular model
//! (AC point constraint, six locked thorax and two locked arm coordinates) under gravity and
//! velocity terms alone, at 41 states of the flexion motion. The reference
//! (`tests/data/tsm_forward_dynamics.sto`) was made by `scripts/make_forward_dynamics_reference.py`.
//! This is the quantity static optimization's targets are matched with, on a model whose mass
//! matrix spans a 25 kg thorax and a scapula of ~1e-4 kg m^2.

use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::inverse::{mass_matrix, mass_matrix_by_columns, DynamicsData};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use std::path::Path;

#[test]
fn thoracoscapular_gravity_accelerations_match_opensim() {
    let r = sinew_model::reference::opensim_reference();
    let model = load_osim(&r.join("thoracoscapular/tsm_thoraxlocked.osim")).unwrap();
    let tree = Tree::new(&model);
    let nu = tree.nu;
    let table = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tsm_forward_dynamics.sto")).unwrap();
    let col = |c: usize, what: &str| table.column(&format!("{}/{what}", model.coordinates[c].name)).unwrap();
    let mut kin = KinematicsData::new(&tree);
    let mut dd = DynamicsData::new(&tree);
    let mut sys = ConstrainedSystem::new(&model, &tree);
    let (mut udot, mut lambda) = (vec![0.0; nu], vec![0.0; sys.rows()]);
    let zero = vec![0.0; nu];
    let (mut worst_rel, mut worst_abs, mut worst_lock, mut worst_eq, mut worst_mass) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for row in 0..table.time.len() {
        let q: Vec<f64> = (0..nu).map(|c| col(c, "value")[row]).collect();
        let u: Vec<f64> = (0..nu).map(|c| col(c, "speed")[row]).collect();
        kin.update_positions(&tree, &q);
        kin.update_velocities(&tree, &u);
        // The composite-rigid-body mass matrix against its column-by-column Newton-Euler check.
        let mut by_columns = DynamicsData::new(&tree);
        mass_matrix_by_columns(&tree, &kin, &q, &mut by_columns);
        mass_matrix(&tree, &kin, &q, &mut dd);
        let mmax = by_columns.mass.amax();
        worst_mass = worst_mass.max((&dd.mass - &by_columns.mass).amax() / mmax);
        assert!(sys.update(&model, &tree, &kin, &q, &u, table.time[row], &mut dd));
        sys.accelerations(&zero, &mut udot);
        sys.multipliers(&zero, &mut lambda);
        let scale = (0..nu).map(|c| col(c, "accel")[row].abs()).fold(0.0, f64::max);
        for c in 0..nu {
            let theirs = col(c, "accel")[row];
            worst_abs = worst_abs.max((udot[c] - theirs).abs());
            worst_rel = worst_rel.max((udot[c] - theirs).abs() / scale);
            if model.coordinates[c].locked {
                worst_lock = worst_lock.max(udot[c].abs());
            }
        }
        // Equations of motion with the multipliers: M u-dot + C = G^T lambda (no applied forces).
        for i in 0..nu {
            let lhs: f64 = (0..nu).map(|j| dd.mass[(i, j)] * udot[j]).sum::<f64>() + sys.bias[i];
            let rhs: f64 = (0..lambda.len()).map(|k| sys.g[(k, i)] * lambda[k]).sum();
            worst_eq = worst_eq.max((lhs - rhs).abs() / (1.0 + sys.bias[i].abs()));
        }
    }
    println!("thoracoscapular gravity u-dot vs OpenSim 4.6 over {} states: max {worst_abs:.2e} rad/s^2 ({worst_rel:.1e} of the largest), locked coordinates {worst_lock:.1e}, equation-of-motion residual {worst_eq:.1e}; mass matrix (composite rigid body vs by columns) {worst_mass:.1e} of its largest entry", table.time.len());
    assert!(worst_rel < 1e-7, "accelerations differ by {worst_rel} relative ({worst_abs} abs)");
    assert!(worst_lock == 0.0, "a locked coordinate accelerates: {worst_lock}");
    assert!(worst_eq < 1e-9, "equations of motion residual {worst_eq}");
    assert!(worst_mass < 1e-13, "mass matrix algorithms differ by {worst_mass}");
}
