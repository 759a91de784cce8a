//! Allocations of one recruitment-mode evaluation (`Recruiter::evaluate`), counted with a
//! global allocator on the strapped thigh exoskeleton (tests/data/hybrid/): the straps,
//! controllers, SO columns and SO's solver allocate nothing; what remains is the
//! `ConstrainedSystem` update that static optimization also uses (kept for bit-identical
//! results with `sinew static-optimization`). The test pins that count so a new per-evaluation
//! allocation in the hybrid code fails it.

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::SoSettings;
use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};
use sinew_model::io::osim::load_osim;
use sinew_simulation::hybrid::exo::read_exo;
use sinew_simulation::hybrid::{HybridModel, Recruiter, Recruitment};
use std::path::Path;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn recruitment_evaluation_allocates_only_in_the_constrained_system() {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hybrid");
    let model = load_osim(&d.join("thigh_exo_free.osim")).unwrap();
    let p = d.join("hip_swing.mot");
    let t = sinew_model::io::table::Table::read(&p).unwrap();
    let m = map_table_with(&model, &t, &p, true).unwrap();
    let motion = PreparedMotion::new(&model, &m, None, MissingCoordinate::Zero, &p).unwrap();
    let hm = HybridModel::new(model);
    let free: Vec<usize> = (1..7).collect();
    let settings = SoSettings::default();
    let device = read_exo(&d.join("exo_straps.toml"), &hm.model, &hm.tree).unwrap();
    assert_eq!((device.straps.len(), device.controllers.len()), (3, 1));
    let mut rec = Recruiter::new(&hm, &motion, &settings, &device, &free, Recruitment::OpenSimEffort).unwrap();
    let y = rec.initial_state(0.1);
    let mut ydot = vec![0.0; y.len()];
    rec.evaluate(0.1, &y, &mut ydot).unwrap();
    let before = allocations_on_this_thread();
    for k in 0..10 {
        rec.evaluate(0.1 + 0.01 * k as f64, &y, &mut ydot).unwrap();
    }
    let per_eval = (allocations_on_this_thread() - before) as f64 / 10.0;
    // The constrained system alone, for comparison.
    let mut sys = sinew_dynamics::constrained_system::ConstrainedSystem::new(&hm.model, &hm.tree);
    let mut kin = sinew_kinematics::KinematicsData::new(&hm.tree);
    let mut dd = sinew_dynamics::inverse::DynamicsData::new(&hm.tree);
    let q = vec![0.1; hm.tree.nu];
    kin.update_positions(&hm.tree, &q);
    kin.update_velocities(&hm.tree, &q);
    sys.update(&hm.model, &hm.tree, &kin, &q, &q, 0.0, &mut dd);
    let before = allocations_on_this_thread();
    sys.update(&hm.model, &hm.tree, &kin, &q, &q, 0.0, &mut dd);
    let sys_allocs = (allocations_on_this_thread() - before) as f64;
    println!("recruitment evaluation: {per_eval} allocations (ConstrainedSystem::update alone: {sys_allocs})");
    assert!(per_eval <= sys_allocs, "{per_eval} > {sys_allocs}");
}
