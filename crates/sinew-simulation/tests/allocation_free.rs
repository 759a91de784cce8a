//! A derivative evaluation of a model without constraints or locked coordinates allocates
//! nothing (buffers are sized once in `SimData`): counted with a global allocator over arm26
//! (6 Thelen2003 muscles with wrapping) and Tug_of_War_Millard (damped Millard muscles).
//! ToyLanding (70 Thelen2003 muscles under its ToyReflexController, Hunt-Crossley foot
//! contact, locked coordinates solved on the free block) from its OpenSim state at 0.34 s, feet
//! on the platform. Models with model constraints (`<ConstraintSet>`) go through
//! `ConstrainedSystem`, which still allocates its block matrices per evaluation (not checked).

use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};
use sinew_model::io::osim::load_osim;
use sinew_simulation::controls::ControlSource;
use sinew_simulation::Simulator;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn count(model: &str, excitations: &[(&str, f64)]) -> (usize, usize) {
    count_from(model, excitations, None, 1e-3)
}

/// Counts allocations of derivative evaluations along explicit Euler steps of `dt` s, from the
/// equilibrated default state or from row `start.1` of the states table `start.0`.
fn count_from(model: &str, excitations: &[(&str, f64)], start: Option<(&str, usize)>, dt: f64) -> (usize, usize) {
    let path = sinew_model::reference::opensim_models().join(model);
    let sim = Simulator::new(load_osim(&path).unwrap()).unwrap();
    let mut controls = sim.zero_controls();
    controls.add_model_controllers(sim.actuator_names(), &|i| sim.actuator_max_speed_mps(i), &path).unwrap();
    for (n, v) in excitations {
        controls.set(sim.actuator_names(), "test", n, ControlSource::Constant(*v)).unwrap();
    }
    let mut data = sim.data();
    let mut y = match start {
        Some((file, row)) => {
            let table = sinew_model::io::table::Table::read(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
            sim.state_from_table(&table, row, file).unwrap()
        }
        None => {
            let mut y = sim.default_state();
            sim.equilibrate_muscles(&mut data, 0.0, &mut y).unwrap();
            y
        }
    };
    let mut ydot = vec![0.0; y.len()];
    let y0 = y.clone();
    let n = 200;
    // Pass 1 warms up (a path's point buffers grow to the most points it has had); pass 2,
    // over the same states, must not allocate.
    let mut counts = [0usize; 2];
    for c in &mut counts {
        y.copy_from_slice(&y0);
        let before = allocations_on_this_thread();
        for k in 0..n {
            let t = k as f64 * dt;
            // Move along the trajectory so paths wrap differently.
            for i in 0..y.len() {
                y[i] += dt * ydot[i];
            }
            sim.derivatives(&mut data, &controls, t, &y, &mut ydot).unwrap();
        }
        *c = allocations_on_this_thread() - before;
    }
    println!("{model}: {} allocations in the first pass, {} in the second", counts[0], counts[1]);
    (counts[1], n)
}

#[test]
fn derivative_evaluations_allocate_nothing() {
    let arm = count("Models/Arm26/arm26.osim", &[("BIClong", 0.6), ("TRIlong", 0.3), ("BRA", 0.4)]);
    let millard = count("Models/Tug_of_War/Tug_of_War_Millard.osim", &[("LeftMuscle", 0.8), ("RightMuscle", 0.2)]);
    let toy = count_from("Models/ToyLanding/ToyLandingModel.osim", &[], Some(("tests/data/forward_sim/toy_landing_states.sto", 34)), 1e-6);
    println!("allocations over {} evaluations: arm26 {}, Tug_of_War_Millard {}, ToyLanding {}", arm.1, arm.0, millard.0, toy.0);
    assert_eq!(arm.0, 0);
    assert_eq!(millard.0, 0);
    assert_eq!(toy.0, 0);
}
