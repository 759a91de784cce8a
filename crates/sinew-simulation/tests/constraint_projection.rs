//! Constraint projection after each accepted Runge-Kutta-Merson step (Simbody's `project`,
//! constraint tolerance = the accuracy) on bouncing_block (two PointOnLineConstraints holding
//! its leg to the y axis, Hunt-Crossley contact), from the state OpenSim 4.6's initSystem
//! assembled (`tests/data/forward_sim/bouncing_block_states.sto`, row 0, written by
//! `scripts/make_forward_sim_reference.py`) with out-of-plane speeds added (projected). Prints the largest constraint position and
//! position errors over 1 s with and without the projection at accuracies 1e-3 to 1e-5, and
//! asserts that projected states hold the constraints to 1e-3 of the accuracy while
//! unprojected ones drift further. Then counts allocations: a derivative evaluation through
//! `ConstrainedSystem` and a projection allocate nothing after the first pass.

use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};
use sinew_model::io::osim::load_osim;
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson, Simulator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn bouncing_block() -> (Simulator, Vec<f64>) {
    let sim = Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models/BouncingBlock/bouncing_block.osim")).unwrap()).unwrap();
    let file = "tests/data/forward_sim/bouncing_block_states.sto";
    let table = sinew_model::io::table::Table::read(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let mut y0 = sim.state_from_table(&table, 0, file).unwrap();
    // Out-of-plane speeds (then projected onto the constraints) so the constrained leg moves
    // in 3-D and the constraints can drift; OpenSim's state keeps the motion planar, where
    // the PointOnLine constraints hold by symmetry.
    let nq = sim.nq();
    for i in 0..nq {
        y0[nq + i] += 0.3 * ((i as f64 * 1.7).sin());
    }
    let mut data = sim.data();
    sim.project_constraints(&mut data, &mut y0, 1e-12).unwrap();
    (sim, y0)
}

/// (largest position error at accepted states, largest drift found before projections, steps).
fn run(sim: &Simulator, y0: &[f64], accuracy: f64, project: bool) -> (f64, f64, usize) {
    let controls = sim.zero_controls();
    let mut data = sim.data();
    let mut check = sim.data();
    let mut y = y0.to_vec();
    let mut t = 0.0;
    let mut integ = RungeKuttaMerson::new(sim, IntegratorOptions { accuracy, ..Default::default() }).unwrap();
    if !project {
        integ = integ.without_projection();
    }
    let mut worst = 0.0f64;
    for k in 1..=100 {
        integ
            .step_to(sim, &mut data, &controls, &mut t, &mut y, k as f64 * 0.01, |r| {
                worst = worst.max(sim.constraint_position_error(&mut check, r.y));
            })
            .unwrap();
    }
    (worst, integ.projection.drift.position, integ.stats.steps_taken)
}

#[test]
fn projection_holds_the_constraints_to_the_tolerance() {
    let (sim, y0) = bouncing_block();
    assert!(sim.has_model_constraints());
    for acc in [1e-3, 1e-4, 1e-5] {
        let (with, drift, n1) = run(&sim, &y0, acc, true);
        let (without, _, n2) = run(&sim, &y0, acc, false);
        println!(
            "bouncing_block, accuracy {acc:e}: largest constraint position error {with:.2e} m projected ({n1} steps; before projection up to {drift:.2e} m), {without:.2e} m without projection ({n2} steps)"
        );
        // RMS at most 1e-3 acc over 4 rows: the largest at most 2e-3 acc.
        assert!(with <= 2e-3 * acc, "projected states off the constraints by {with:e} m");
        if drift > 2e-3 * acc {
            assert!(without > 10.0 * with, "the unprojected run ({without:e} m) should drift more than the projected one ({with:e} m)");
        }
    }
}

#[test]
fn constrained_evaluations_and_projections_allocate_nothing() {
    let (sim, y0) = bouncing_block();
    let controls = sim.zero_controls();
    let mut data = sim.data();
    let mut y = y0.clone();
    let mut ydot = vec![0.0; y.len()];
    let mut counts = [0usize; 2];
    let dt = 1e-4;
    for c in &mut counts {
        y.copy_from_slice(&y0);
        let before = allocations_on_this_thread();
        for k in 0..200 {
            let t = k as f64 * dt;
            for i in 0..y.len() {
                y[i] += dt * ydot[i];
            }
            sim.derivatives(&mut data, &controls, t, &y, &mut ydot).unwrap();
            sim.project_constraints(&mut data, &mut y, 1e-9).unwrap();
        }
        *c = allocations_on_this_thread() - before;
    }
    println!("bouncing_block: {} allocations in the first pass of 200 evaluations and projections, {} in the second", counts[0], counts[1]);
    assert_eq!(counts[1], 0);
}

#[test]
fn projection_returns_a_perturbed_state_to_the_manifold() {
    let (sim, y0) = bouncing_block();
    let nq = sim.nq();
    let mut data = sim.data();
    let mut y = y0.clone();
    for i in 0..nq {
        y[i] += 2e-3 * ((i as f64 * 0.9 + 0.3).cos());
        y[nq + i] += 0.1 * ((i as f64 * 1.3 + 0.2).sin());
    }
    let r = sim.project_constraints(&mut data, &mut y, 1e-9).unwrap();
    println!(
        "bouncing_block perturbed: position error {:.2e} -> {:.2e} m in {} Newton iterations, velocity error {:.2e} -> {:.2e} m/s",
        r.position_error_before, r.position_error_after, r.iterations, r.velocity_error_before, r.velocity_error_after
    );
    assert!(r.position_error_before > 1e-4 && r.velocity_error_before > 1e-3, "the perturbation should leave the manifold: {r:?}");
    assert!(r.position_error_after <= 2e-12 && r.velocity_error_after <= 2e-12, "{r:?}");
    assert!(r.iterations <= 5, "{r:?}");
    // A state already on the manifold is left alone.
    let before = y.clone();
    let r = sim.project_constraints(&mut data, &mut y, 1e-9).unwrap();
    assert_eq!(r.iterations, 0);
    let moved = y.iter().zip(&before).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(moved < 1e-12, "an on-manifold state moved by {moved:e}");
}
