//! Thelen2003Muscle equilibrium with non-zero speeds against OpenSim 4.6's `equilibrateMuscles`
//! (`tests/data/thelen_speed_equilibrium/cases.tsv`, written by
//! `scripts/make_thelen_speed_equilibrium_reference.py`): arm26 (6 muscles, wrapping) at three
//! moving poses and one at rest, Tug_of_War sliding both ways. Each muscle's equilibrium fibre
//! length must match within 1e-6 of its optimal fibre length; prints the largest difference and,
//! for contrast, how far the static (at rest) equilibrium is from OpenSim's moving one. A
//! non-finite speed is a typed error.

use sinew_model::io::osim::load_osim;
use sinew_simulation::{SimError, Simulator};
use std::collections::BTreeMap;

struct Case {
    model: String,
    coords: Vec<(String, f64, f64)>,
    muscles: Vec<(String, f64, f64, f64, f64)>,
}

fn cases() -> BTreeMap<String, Case> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/thelen_speed_equilibrium/cases.tsv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out: BTreeMap<String, Case> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let model = if f[0].starts_with("arm26") { "Arm26/arm26.osim" } else { "Tug_of_War/Tug_of_War.osim" };
        let c = out.entry(f[0].to_string()).or_insert_with(|| Case { model: model.into(), coords: vec![], muscles: vec![] });
        let v: Vec<f64> = f[3..].iter().map(|x| x.parse().unwrap()).collect();
        match f[1] {
            "coord" => c.coords.push((f[2].into(), v[0], v[1])),
            _ => c.muscles.push((f[2].into(), v[0], v[1], v[2], v[3])),
        }
    }
    out
}

fn index(sim: &Simulator, name: &str) -> usize {
    let p = sim.state_names().iter().position(|n| n == name).unwrap_or_else(|| panic!("no state {name}"));
    sim.state_name_index()[p]
}

/// The state of a case before equilibration (coordinates set, activations set).
fn state(sim: &Simulator, c: &Case) -> Vec<f64> {
    let nq = sim.nq();
    let mut y = sim.default_state();
    for (name, q, u) in &c.coords {
        let i = sim.model.coordinates.iter().position(|k| &k.name == name).unwrap();
        y[i] = *q;
        y[nq + i] = *u;
    }
    for (m, a, ..) in &c.muscles {
        y[index(sim, &format!("/forceset/{m}/activation"))] = *a;
    }
    y
}

#[test]
fn thelen_equilibrium_with_speeds_matches_opensim() {
    let mut worst = 0.0f64;
    for (name, c) in cases() {
        let sim = Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models").join(&c.model)).unwrap()).unwrap();
        let mut data = sim.data();
        let mut y = state(&sim, &c);
        sim.equilibrate_muscles(&mut data, 0.0, &mut y).unwrap();
        // Static equilibrium for contrast: the same pose at rest.
        let mut y_rest = state(&sim, &c);
        let nq = sim.nq();
        y_rest[nq..2 * nq].iter_mut().for_each(|v| *v = 0.0);
        sim.equilibrate_muscles(&mut data, 0.0, &mut y_rest).unwrap();
        let (mut case_worst, mut rest_worst) = (0.0f64, 0.0f64);
        for (m, _a, lf, _l, _v) in &c.muscles {
            let i = index(&sim, &format!("/forceset/{m}/fiber_length"));
            let lo = match &sim.model.forces.iter().find(|f| &f.name == m).unwrap().kind {
                sinew_model::ForceKind::Muscle { params, .. } => params.optimal_fiber_length_m,
                _ => unreachable!(),
            };
            let e = (y[i] - lf).abs() / lo;
            case_worst = case_worst.max(e);
            rest_worst = rest_worst.max((y_rest[i] - lf).abs() / lo);
            assert!(e < 1e-6, "{name}: {m} fibre length {} m, OpenSim {lf} m ({e:.2e} of the optimal length)", y[i]);
        }
        println!("{name}: max |fibre length - OpenSim| / optimal length {case_worst:.2e} (static equilibrium ignoring the speeds: {rest_worst:.2e})");
        worst = worst.max(case_worst);
    }
    println!("all cases: {worst:.2e}");
}

#[test]
fn a_non_finite_speed_is_a_typed_error() {
    let cs = cases();
    let c = &cs["arm26_flexing"];
    let sim = Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models").join(&c.model)).unwrap()).unwrap();
    let mut data = sim.data();
    let mut y = state(&sim, c);
    let nq = sim.nq();
    y[nq + 1] = f64::NAN;
    match sim.equilibrate_muscles(&mut data, 0.0, &mut y) {
        Err(SimError::Equilibrium { muscle, message, .. }) => println!("NaN speed: muscle '{muscle}': {message}"),
        other => panic!("expected an equilibrium error, got {other:?}"),
    }
}
