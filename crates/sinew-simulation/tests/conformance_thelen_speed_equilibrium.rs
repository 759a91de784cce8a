//! Muscle equilibrium with non-zero speeds against OpenSim 4.6's `equilibrateMuscles`.
//!
//! - Thelen2003Muscle (`tests/data/thelen_speed_equilibrium/cases.tsv`, written by
//!   `scripts/make_thelen_speed_equilibrium_reference.py`): arm26 (6 muscles, wrapping) at three
//!   moving poses and one at rest, Tug_of_War sliding both ways. 4.6 shares the MTU speed between
//!   fibre and tendon, so the moving equilibrium differs from the static one.
//! - Millard2012EquilibriumMuscle (`tests/data/millard_speed_equilibrium/cases.tsv`, written by
//!   `scripts/make_millard_speed_equilibrium_reference.py`): Tug_of_War_Millard sliding both ways
//!   and at rest, gait10dof18musc (18 pennated muscles) in a fast swing, each damped and undamped.
//!   4.6 initializes these fibres statically whatever the speeds: `computeInitialFiberEquilibrium`
//!   calls `computeFiberEquilibrium(s, false)` (path speed 0), and even with `true` that flag is
//!   passed on as `estimateMuscleFiberState`'s `staticSolution`, so the velocity-sharing branch
//!   never runs (the reference script's `computeFiberEquilibrium(s, True)` column equals the
//!   static one). The test checks that the reference's moving and resting fibre lengths agree
//!   and that sinew's equilibrium at the moving state matches.
//!
//! Each muscle's equilibrium fibre length must match within 1e-6 of its optimal fibre length;
//! prints the largest difference and, for contrast, how far the static (at rest) equilibrium is
//! from OpenSim's moving one. A non-finite speed is a typed error.

use sinew_model::io::osim::load_osim;
use sinew_simulation::{SimError, Simulator};
use std::collections::BTreeMap;

struct Case {
    model: String,
    coords: Vec<(String, f64, f64)>,
    muscles: Vec<(String, f64, f64, f64, f64)>,
    /// Millard cases: OpenSim's `computeFiberEquilibrium(s, true)` fibre length per muscle.
    velocity_form: Vec<f64>,
}

fn cases() -> BTreeMap<String, Case> {
    read_cases("tests/data/thelen_speed_equilibrium/cases.tsv", &|case| {
        if case.starts_with("arm26") {
            "Arm26/arm26.osim"
        } else {
            "Tug_of_War/Tug_of_War.osim"
        }
    })
}

/// Cases of a reference file; `model` names the model of a case.
fn read_cases(file: &str, model: &dyn Fn(&str) -> &'static str) -> BTreeMap<String, Case> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out: BTreeMap<String, Case> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let c = out.entry(f[0].to_string()).or_insert_with(|| Case { model: model(f[0]).into(), coords: vec![], muscles: vec![], velocity_form: vec![] });
        let v: Vec<f64> = f[3..].iter().map(|x| x.parse().unwrap()).collect();
        match f[1] {
            "coord" => c.coords.push((f[2].into(), v[0], v[1])),
            _ => {
                c.muscles.push((f[2].into(), v[0], v[1], v[2], v[3]));
                c.velocity_form.push(v.get(4).copied().unwrap_or(f64::NAN));
            }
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
    compare(cases(), &|_, _| {});
}

#[test]
fn millard_equilibrium_with_speeds_matches_opensim() {
    let cs = read_cases("tests/data/millard_speed_equilibrium/cases.tsv", &|case| {
        if case.starts_with("tug") {
            "Tug_of_War/Tug_of_War_Millard.osim"
        } else {
            "Gait10dof18musc/gait10dof18musc.osim"
        }
    });
    assert_eq!(cs.len(), 8);
    // 4.6 ignores the speeds (see the header): its velocity form equals equilibrateMuscles, and
    // the block sliding at 0.4 m/s gives the fibre lengths of the block at rest in the same pose.
    for (name, c) in &cs {
        for ((m, _, lf, ..), lv) in c.muscles.iter().zip(&c.velocity_form) {
            assert_eq!(lf, lv, "{name}: {m}: OpenSim's velocity form differs from its equilibrateMuscles");
        }
    }
    for d in ["damped", "undamped"] {
        let (f, r) = (&cs[&format!("tug_forward_{d}")], &cs[&format!("tug_rest_{d}")]);
        for (a, b) in f.muscles.iter().zip(&r.muscles) {
            assert!(a.4.abs() > 0.1 && b.4 == 0.0 && a.2 == b.2, "{d}: {} moving {} m, at rest {} m", a.0, a.2, b.2);
        }
    }
    let moving = cs.values().filter(|c| c.muscles.iter().any(|m| m.4.abs() > 0.1)).count();
    assert!(moving >= 6, "the cases should move the muscles ({moving} moving)");
    compare(cs, &|name, model| {
        if name.ends_with("_undamped") {
            for f in &mut model.forces {
                if let sinew_model::ForceKind::Muscle { params, .. } = &mut f.kind {
                    if let sinew_model::MuscleLaw::Millard2012(p) = &mut params.law {
                        p.fiber_damping = 0.0;
                    }
                }
            }
        }
    });
}

/// Equilibrates each case's state in sinew and compares the fibre lengths with OpenSim's;
/// `edit` changes a case's model before it is compiled.
fn compare(cases: BTreeMap<String, Case>, edit: &dyn Fn(&str, &mut sinew_model::Model)) {
    let mut worst = 0.0f64;
    for (name, c) in cases {
        let mut model = load_osim(&sinew_model::reference::opensim_models().join("Models").join(&c.model)).unwrap();
        edit(&name, &mut model);
        let sim = Simulator::new(model).unwrap();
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
