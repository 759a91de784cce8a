//! ClutchedPathSpring in a forward simulation against OpenSim 4.6 (`Manager`, Runge-Kutta-Merson
//! at accuracy 1e-9): a 2 kg block on a planar joint hanging from ground by a ClutchedPathSpring
//! (initial stretch 0.02 m, relaxing while the clutch is off, engaged by a PrescribedController
//! ramp at 0.2 s to 1.2 — above the clutch's [0, 1] —, released at 0.7-0.75 s), under gravity.
//! The stretch goes negative near 0.6 s and OpenSim's tension with it (4.6 does not clamp it).
//! Reference: `tests/data/clutched_path_spring/`, written by
//! `scripts/make_clutched_path_spring_reference.py`. Every state (the planar joint's values and
//! speeds and `/forceset/clutch/stretch`) must stay within 1e-6 of its range over the run
//! (ranges below 1e-3 count as 1e-3).

use sinew_model::io::osim::{load_osim, parse_osim};
use sinew_model::io::table::Table;
use sinew_model::ForceKind;
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson, Simulator};
use std::path::{Path, PathBuf};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clutched_path_spring")
}

#[test]
fn clutched_block_matches_opensim() {
    let model_path = data_dir().join("clutched_block.osim");
    let model = load_osim(&model_path).unwrap();
    let spring = model.forces.iter().find(|f| f.name == "clutch").unwrap();
    let ForceKind::ClutchedPathSpring { params, path } = &spring.kind else { panic!("clutch is not a ClutchedPathSpring") };
    assert_eq!((params.stiffness_npm, params.dissipation_spm, params.relaxation_time_constant_s, params.initial_stretch_m), (400.0, 0.5, 0.05, 0.02));
    assert_eq!(params.control_range, [0.0, 1.0]);
    assert_eq!(path.points.len(), 2);
    let sim = Simulator::new(model).unwrap();
    assert!(sim.state_names().iter().any(|n| n == "/forceset/clutch/stretch"), "{:?}", sim.state_names());
    let table = Table::read(&data_dir().join("clutched_block_states.sto")).unwrap();
    let mut controls = sim.zero_controls();
    controls.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), &model_path).unwrap();
    let mut data = sim.data();
    let mut y = sim.default_state();
    let cols: Vec<(usize, &str, &[f64], f64)> = sim
        .state_names()
        .iter()
        .zip(sim.state_name_index())
        .map(|(n, &i)| {
            let c = table.column(n).unwrap_or_else(|| panic!("reference lacks {n}"));
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            (i, n.as_str(), c, (hi - lo).max(1e-3))
        })
        .collect();
    assert_eq!(cols.len(), table.labels.iter().filter(|l| *l != "clutch_tension").count(), "state count differs from OpenSim's");
    let stretch = table.column("/forceset/clutch/stretch").unwrap();
    assert!(stretch.iter().any(|s| *s < -1e-3), "the reference should take the stretch negative");
    let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy: 1e-9, ..Default::default() }).unwrap();
    let mut t = 0.0;
    let (mut worst, mut worst_at, mut worst_stretch) = (0.0f64, String::new(), 0.0f64);
    for (row, &tr) in table.time.iter().enumerate() {
        if row > 0 {
            integ.step_to(&sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}).unwrap();
        }
        for (i, n, c, range) in &cols {
            let rel = (y[*i] - c[row]).abs() / range;
            if n.ends_with("/stretch") {
                worst_stretch = worst_stretch.max(rel);
            }
            if rel > worst {
                worst = rel;
                worst_at = format!("{n} at t = {tr}");
            }
        }
    }
    println!(
        "clutched_block: {} states over {} report times, {} steps: max |sinew - OpenSim| / range = {worst:.2e} ({worst_at}); stretch {worst_stretch:.2e}",
        cols.len(),
        table.time.len(),
        integ.stats.steps_taken
    );
    assert!(worst < 1e-6, "max relative state error {worst:e} ({worst_at})");
}

fn rejected(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(data_dir().join("clutched_block.osim")).unwrap();
    assert!(text.contains(from), "model lacks {from}");
    let bad = text.replacen(from, to, 1);
    parse_osim(&bad, Path::new("clutched_bad.osim")).expect_err("must be rejected").to_string()
}

#[test]
fn negative_stiffness_or_dissipation_names_file_line_and_element() {
    let text = std::fs::read_to_string(data_dir().join("clutched_block.osim")).unwrap();
    let line_of = |tag: &str| text.lines().position(|l| l.contains(tag)).unwrap() + 1;
    let e = rejected("<stiffness>400</stiffness>", "<stiffness>-400</stiffness>");
    assert!(
        e.contains(&format!("clutched_bad.osim:{}", line_of("<stiffness>"))) && e.contains("<stiffness>") && e.contains("'clutch'") && e.contains("-400"),
        "{e}"
    );
    let e = rejected("<dissipation>0.5</dissipation>", "<dissipation>-0.5</dissipation>");
    assert!(e.contains(&format!("clutched_bad.osim:{}", line_of("<dissipation>"))) && e.contains("<dissipation>") && e.contains("'clutch'"), "{e}");
    let e = rejected("<relaxation_time_constant>0.050000000000000003</relaxation_time_constant>", "<relaxation_time_constant>0</relaxation_time_constant>");
    assert!(e.contains("<relaxation_time_constant>") && e.contains("> 0"), "{e}");
    let e = rejected("<initial_stretch>0.02</initial_stretch>", "<initial_stretch>-1</initial_stretch>");
    assert!(e.contains("<initial_stretch>") && e.contains("'clutch'"), "{e}");
}

#[test]
fn disabled_clutch_keeps_its_stretch_and_applies_nothing() {
    let model_path = data_dir().join("clutched_block.osim");
    let mut model = load_osim(&model_path).unwrap();
    model.forces.iter_mut().find(|f| f.name == "clutch").unwrap().applies_force = false;
    let sim = Simulator::new(model).unwrap();
    let mut controls = sim.zero_controls();
    controls.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), &model_path).unwrap();
    let mut data = sim.data();
    let mut y = sim.default_state();
    let mut integ = RungeKuttaMerson::new(&sim, IntegratorOptions { accuracy: 1e-9, ..Default::default() }).unwrap();
    let mut t = 0.0;
    integ.step_to(&sim, &mut data, &controls, &mut t, &mut y, 0.5, |_| {}).unwrap();
    let zi = sim.state_name_index()[sim.state_names().iter().position(|n| n == "/forceset/clutch/stretch").unwrap()];
    let ty = sim.state_name_index()[sim.state_names().iter().position(|n| n.ends_with("planar_coord_2/value")).unwrap()];
    assert_eq!(y[zi], 0.02);
    // Free fall from -0.5 m over 0.5 s.
    assert!((y[ty] - (-0.5 - 0.5 * 9.81 * 0.25)).abs() < 1e-9, "{}", y[ty]);
}
