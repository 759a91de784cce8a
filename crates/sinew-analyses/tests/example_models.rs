//! sinew's own example models (`examples/elbow/elbow.osim`, `examples/arm/arm.osim`) against
//! OpenSim 4.6: every muscle's length and moment arms over a grid of poses (elbow 0-150 deg, wrist
//! -60..60 deg). The references (`tests/data/*_muscle_reference.sto`) were made by
//! `scripts/make_example_model_reference.py`; this test reads only the project's own models and references.

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::muscle_analysis::{run_muscle_analysis, MomentArmMethod, MuscleAnalysisOptions};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use std::path::Path;

fn check(model_rel: &str, reference: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = load_osim(&root.join("../..").join(model_rel)).unwrap();
    let data = root.join("tests/data").join(reference);
    let table = Table::read(&data).unwrap();
    let mut states = map_table_with(&model, &table, &data, true).unwrap().states(&model, MissingCoordinate::Default, &data).unwrap();
    for u in states.u.iter_mut() {
        u.iter_mut().for_each(|x| *x = 0.0);
    }
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    let coords: Vec<usize> = (0..model.coordinates.len()).collect();
    let ma = run_muscle_analysis(
        &model,
        &tree,
        &paths,
        &states,
        &MuscleAnalysisOptions { coords: coords.clone(), method: MomentArmMethod::GeneralizedForce, muscles_only: true },
    );
    let (mut dl, mut dr) = ((0.0f64, String::new()), (0.0f64, String::new()));
    for (k, n) in ma.names.iter().enumerate() {
        let col = table.column(&format!("{n}|length")).unwrap();
        for f in 0..col.len() {
            let e = (ma.length_m[f][k] - col[f]).abs();
            if e > dl.0 || e.is_nan() {
                dl = (e, format!("{n} at pose {f}"));
            }
        }
        for (ci, c) in coords.iter().enumerate() {
            let cname = &model.coordinates[*c].name;
            let col = table.column(&format!("{n}|moment_arm_{cname}")).unwrap();
            for f in 0..col.len() {
                let e = (ma.moment_arm_m[ci][f][k] - col[f]).abs();
                if e > dr.0 || e.is_nan() {
                    dr = (e, format!("{n} about {cname} at pose {f}"));
                }
            }
        }
    }
    println!(
        "{model_rel}: {} muscles x {} poses: lengths max {:.2e} m ({}), moment arms max {:.2e} m ({})",
        ma.names.len(),
        table.time.len(),
        dl.0,
        dl.1,
        dr.0,
        dr.1
    );
    assert!(dl.0 < 1e-12, "length {}", dl.1);
    assert!(dr.0 < 1e-12, "moment arm {}", dr.1);
}

#[test]
fn elbow_model_matches_opensim() {
    check("examples/elbow/elbow.osim", "elbow_muscle_reference.sto");
}

#[test]
fn arm_model_matches_opensim() {
    check("examples/arm/arm.osim", "arm_muscle_reference.sto");
}
