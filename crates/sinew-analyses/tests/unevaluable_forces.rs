//! Force elements sinew loads but cannot evaluate are named when an analysis needs them.

use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;

/// A muscle sinew has no force law for (wrist.osim's Schutte1993Muscle_Deprecated) loads with its
/// parameters, and static optimization, which needs its force, names it instead of dropping it.
#[test]
fn static_optimization_names_a_muscle_without_a_force_law() {
    let model = load_osim(&sinew_model::reference::opensim_models().join("Models/WristModel/wrist.osim")).unwrap();
    let tree = Tree::new(&model);
    let paths = sinew_kinematics::path::PathSet::new(&model, &tree);
    let Err(e) = sinew_analyses::so::actuators(&model, &paths, &Default::default()) else { panic!("must be refused") };
    assert!(matches!(&e, sinew_analyses::so::SoError::Muscle { muscle, .. } if muscle == "FCR"), "{e}");
    let e = e.to_string();
    assert!(e.contains("muscle 'FCR'") && e.contains("Schutte1993Muscle_Deprecated"), "{e}");
}
