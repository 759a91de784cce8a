//! Joint reactions of arm26 driven by OpenSim's static-optimization muscle forces
//! (`results/jr_on_so/`): OpenSim 4.6 ran three JointReaction analyses (all joints, on the
//! child body, expressed in the child, ground and parent frames) with
//! `forces_file = results/so_setup_deprecated/arm26_StaticOptimization_force.sto` over
//! 0.25-0.75 s. sinew applies the same forces (linear interpolation in time, tension along the
//! muscle paths) to the states OpenSim used and compares every column.

use sinew_analyses::applied_forces::ActuatorForces;
use sinew_analyses::joint_reaction_analysis::{reaction_requests, run_joint_reaction, JointReactionInputs};
use sinew_analyses::motion::{map_table, MissingCoordinate};
use sinew_analyses::so::analysis_rows;
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::io::table::Table;

#[test]
fn arm26_reactions_on_so_forces_match_opensim() {
    let r = sinew_model::reference::opensim_reference();
    let a = r.join("arm26");
    let model = load_osim_with(&a.join("arm26.osim"), &LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) }).unwrap();
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let dir = a.join("results/jr_on_so");
    let states_path = dir.join("arm26_states_used.sto");
    let table = Table::read(&states_path).unwrap();
    let states = map_table(&model, &table, &states_path).unwrap().states(&model, MissingCoordinate::Zero, &states_path).unwrap();
    let forces = ActuatorForces::read(&model, &a.join("results/so_setup_deprecated/arm26_StaticOptimization_force.sto")).unwrap();
    assert_eq!(forces.applied.len(), 6);
    assert!(forces.first_missing.is_none());
    let rows = analysis_rows(&states.time, Some((0.25, 0.75)));
    let mut total_rows = 0;
    for frame in ["child", "ground", "parent"] {
        let requests = reaction_requests(&model, &["ALL".into()], &["child".into()], &[frame.into()]).unwrap();
        let res = run_joint_reaction(
            &model,
            &tree,
            &paths,
            &states,
            rows.clone(),
            &requests,
            JointReactionInputs { actuator_forces: Some(&forces), external_loads: None },
        );
        let reference = Table::read(&dir.join(format!("arm26_JointReaction_{frame}_ReactionLoads.sto"))).unwrap();
        assert_eq!(res.time.len(), reference.time.len(), "row count ({frame})");
        // Worst error per quantity kind: force (N), moment (N m), point (m).
        let mut worst: [(f64, String); 3] = Default::default();
        for (ri, &t) in reference.time.iter().enumerate() {
            assert!((res.time[ri] - t).abs() < 1e-12, "time {} vs {t}", res.time[ri]);
            for (k, label) in res.labels.iter().enumerate() {
                let col = reference.column(label).unwrap_or_else(|| panic!("reference has no column {label}"));
                let e = (res.rows[ri][k] - col[ri]).abs();
                let kind = (k % 9) / 3;
                if e > worst[kind].0 || e.is_nan() {
                    worst[kind] = (e, format!("{label} at t={t}: sinew {} OpenSim {}", res.rows[ri][k], col[ri]));
                }
            }
        }
        total_rows += res.time.len();
        println!(
            "arm26 JR on SO forces, in {frame}: max force error {:.3e} N ({}), moment {:.3e} N m ({}), point {:.3e} m",
            worst[0].0, worst[0].1, worst[1].0, worst[1].1, worst[2].0
        );
        // Required: forces within 1 N. Measured ~2.4e-11 N (20-decimal reference), so guard at 1e-6 N.
        assert!(worst[0].0 < 1e-6, "force columns (required within 1 N, measured ~2e-11 N): {}", worst[0].1);
        assert!(worst[1].0 < 1e-7, "moment columns: {}", worst[1].1);
        assert!(worst[2].0 < 1e-9, "point columns: {}", worst[2].1);
    }
    assert_eq!(total_rows, 3 * 61);
}
