//! PointOnLineConstraint in constrained dynamics against OpenSim 4.6: BouncingBlock's
//! accelerations at 10 random states (assembled q, random u) with its two point-on-line
//! constraints and its state forces (contact, bushing, spring, coordinate limit) applied.
//! Reference: `tests/data/bouncing_block_accelerations.json`, written by
//! `scripts/make_point_on_line_reference.py`. Tolerance: 1e-8 of the largest |u-dot| per state.

use sinew_dynamics::constrained_system::ConstrainedSystem;
use sinew_dynamics::force::{apply_state_forces, GeneralizedForces};
use sinew_dynamics::inverse::DynamicsData;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::load_osim;

#[test]
fn bouncing_block_accelerations_match_opensim() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bouncing_block_accelerations.json")).expect("reference");
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let model = load_osim(&sinew_model::reference::opensim_models().join("Models/BouncingBlock/bouncing_block.osim")).unwrap();
    assert_eq!(model.constraints.iter().filter(|c| matches!(c, sinew_model::Constraint::PointOnLine { .. })).count(), 2);
    let tree = Tree::new(&model);
    let nu = tree.nu;
    let mut kin = KinematicsData::new(&tree);
    let mut dd = DynamicsData::new(&tree);
    let mut sys = ConstrainedSystem::new(&model, &tree);
    let mut udot = vec![0.0; nu];
    let mut worst = 0.0f64;
    let states = reference["states"].as_array().unwrap();
    for (si, st) in states.iter().enumerate() {
        let get = |what: &str| -> Vec<f64> { model.coordinates.iter().map(|c| st[what][&c.name].as_f64().unwrap()).collect() };
        let (q, u, theirs) = (get("q"), get("u"), get("udot"));
        let t = st["t"].as_f64().unwrap();
        kin.update_positions(&tree, &q);
        kin.update_velocities(&tree, &u);
        assert!(sys.update(&model, &tree, &kin, &q, &u, t, &mut dd));
        let mut tau = vec![0.0; nu];
        apply_state_forces(&model, t, &tree, &kin, &q, &u, &mut GeneralizedForces { tree: &tree, kin: &kin, tau: &mut tau });
        sys.accelerations(&tau, &mut udot);
        let scale = theirs.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        let err = (0..nu).map(|k| (udot[k] - theirs[k]).abs()).fold(0.0, f64::max) / scale;
        worst = worst.max(err);
        assert!(err < 1e-8, "state {si}: u-dot differs by {err:.3e} of {scale}: sinew {udot:?} OpenSim {theirs:?}");
    }
    println!("BouncingBlock constrained u-dot vs OpenSim 4.6 over {} states: max relative error {worst:.3e} (tolerance 1e-8)", states.len());
}
