//! The state-dependent force elements give OpenSim 4.6's generalized forces at random states
//! (q, u, t) of models that have them, each force alone and all together through `ModelForces`
//! (what ID, SO and joint reactions apply): CoordinateLimitForce, BushingForce,
//! PointToPointSpring, HuntCrossleyForce on BouncingBlock, ToyLanding and Gait10dof18musc (ankle
//! limit spring); SpringGeneralizedForce, ExpressionBasedCoordinateForce, Ligament,
//! PrescribedForce, ExpressionBasedBushingForce on `tests/data/extra_forces.osim` (OpenSim's
//! double pendulum with one of each, written by `scripts/make_extra_forces_model.py`);
//! SmoothSphereHalfSpaceForce on `tests/data/smooth_contact.osim` (the bouncing block with two
//! of them, written by `scripts/make_smooth_contact_model.py`).
//! Reference: `tests/data/state_forces.json`, written by `scripts/make_state_force_reference.py`
//! (OpenSim's InverseDynamicsSolver at zero accelerations, force disabled minus enabled).
//! Tolerance: |sinew - OpenSim| <= 1e-9 * max(1, max |tau| of that force in that state).

use sinew_analyses::applied_forces::{ModelForces, ModelForcesOptions};
use sinew_dynamics::force::ligament::path_tension;
use sinew_dynamics::force::{apply_state_force, GeneralizedForces};
use sinew_dynamics::inverse::{inverse_dynamics, AppliedLoads, DynamicsData};
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::load_osim;

const TOL: f64 = 1e-9;

#[test]
fn state_forces_match_opensim_at_random_states() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/state_forces.json")).expect("state_forces.json");
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dir = sinew_model::reference::opensim_models().join("Models");
    let mut failures = Vec::new();
    let mut per_kind: std::collections::BTreeMap<String, (f64, usize, usize)> = Default::default();
    let mut total_worst = 0.0f64;
    for (rel, case) in reference.as_object().unwrap() {
        // Models of testdata/opensim-models, or generated ones under this crate (extra_forces.osim).
        let file = match rel.strip_prefix("crates/sinew-analyses/") {
            Some(own) => std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(own),
            None => dir.join(rel),
        };
        let model = load_osim(&file).unwrap_or_else(|e| panic!("{e}"));
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        let mut kin = KinematicsData::new(&tree);
        let mut dd = DynamicsData::new(&tree);
        let nu = tree.nu;
        let types = case["force_types"].as_object().unwrap();
        for (si, st) in case["states"].as_array().unwrap().iter().enumerate() {
            let mut q = vec![0.0; nu];
            let mut u = vec![0.0; nu];
            for (i, c) in model.coordinates.iter().enumerate() {
                q[i] = st["q"][&c.name].as_f64().unwrap_or_else(|| panic!("{rel}: no q for {}", c.name));
                u[i] = st["u"][&c.name].as_f64().unwrap();
            }
            let t = st["t"].as_f64().unwrap_or(0.0);
            kin.update_positions(&tree, &q);
            kin.update_velocities(&tree, &u);
            let mut sum_ref = vec![0.0; nu];
            for (fname, tau_ref) in st["forces"].as_object().unwrap() {
                let fid = model.force_id(fname).unwrap_or_else(|| panic!("{rel}: no force {fname}"));
                let mut tau = vec![0.0; nu];
                let f = &model.forces[fid.idx()];
                if let Some(path) = paths.index_of(fid) {
                    // Path forces (Ligament): tension along the path's unit generalized forces.
                    let mut d = PathData::new(&paths.paths[path], nu);
                    d.compute_geometry(&model, &paths.paths[path], &kin, &q);
                    d.compute_speed(&model, &paths.paths[path], &kin, &q, &u);
                    d.compute_forces(&model, &tree, &paths.paths[path], &kin, &q);
                    let tension = path_tension(&f.kind, d.length_m, d.lengthening_speed_mps).expect("a passive path force");
                    for k in 0..nu {
                        tau[k] = tension * d.unit_generalized_force[k];
                    }
                } else {
                    assert!(apply_state_force(&model, fid, t, &tree, &kin, &q, &u, &mut GeneralizedForces { tree: &tree, kin: &kin, tau: &mut tau }));
                }
                let r: Vec<f64> = model.coordinates.iter().map(|c| tau_ref[&c.name].as_f64().unwrap()).collect();
                let scale = r.iter().fold(1.0f64, |a, x| a.max(x.abs()));
                let err = (0..nu).map(|k| (tau[k] - r[k]).abs()).fold(0.0, f64::max) / scale;
                let kind = types[fname].as_str().unwrap().to_string();
                let e = per_kind.entry(kind.clone()).or_default();
                e.0 = e.0.max(err);
                e.1 += 1;
                e.2 += usize::from(r.iter().any(|x| *x != 0.0));
                if !(err <= TOL) {
                    let k = (0..nu).max_by(|&a, &b| (tau[a] - r[a]).abs().total_cmp(&(tau[b] - r[b]).abs())).unwrap();
                    failures.push(format!(
                        "{rel} state {si} {kind} '{fname}': relative error {err:.3e} (at {}: sinew {} OpenSim {})",
                        model.coordinates[k].name, tau[k], r[k]
                    ));
                }
                for k in 0..nu {
                    sum_ref[k] += r[k];
                }
            }
            // All of them through ModelForces, as the analyses apply them: tau_ID(without) - tau_ID(with).
            let mut forces = ModelForces::new(&model, &tree, &paths, ModelForcesOptions { path_springs: true, actuator_forces: None, external_loads: None });
            let mut loads = AppliedLoads::new(&tree);
            forces.apply(t, &kin, &q, &u, &mut loads);
            let zero = vec![0.0; nu];
            let (mut with, mut without) = (vec![0.0; nu], vec![0.0; nu]);
            inverse_dynamics(&tree, &kin, &q, &u, &zero, true, Some(&loads), &mut dd, &mut with);
            inverse_dynamics(&tree, &kin, &q, &u, &zero, true, None, &mut dd, &mut without);
            let scale = sum_ref.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            let err = (0..nu).map(|k| (without[k] - with[k] - sum_ref[k]).abs()).fold(0.0, f64::max) / scale;
            total_worst = total_worst.max(err);
            if !(err <= TOL) {
                failures.push(format!("{rel} state {si}: ModelForces total relative error {err:.3e}"));
            }
        }
    }
    for (kind, (worst, n, nonzero)) in &per_kind {
        println!("{kind:<22} {n:>3} force-states ({nonzero} nonzero): max relative error {worst:.3e}");
    }
    println!("ModelForces totals: max relative error {total_worst:.3e} (tolerance {TOL:e})");
    for kind in [
        "CoordinateLimitForce",
        "BushingForce",
        "PointToPointSpring",
        "HuntCrossleyForce",
        "SpringGeneralizedForce",
        "ExpressionBasedCoordinateForce",
        "Ligament",
        "PrescribedForce",
        "ExpressionBasedBushingForce",
        "SmoothSphereHalfSpaceForce",
    ] {
        assert!(per_kind.get(kind).is_some_and(|e| e.2 > 0), "no nonzero reference for {kind}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
