//! A contact-recruitment frame (`sinew_design::contact::solve_frame`) allocates nothing after
//! warm-up: a counting global allocator (per thread) is installed in this dedicated test binary
//! and every frame of the seed-004 curl (24 nodes x 8 cone edges beside 7 muscles, floating
//! exoskeleton, misaligned by 2 cm) is solved twice in one `ContactWorkspace`; so is the
//! compliant-cuff curl (the exoskeleton settled on its node springs each frame).

use sinew_analyses::so::FrameStatus;
use sinew_design::contact::{solve_frame, ContactWorkspace};
use sinew_design::device::DeviceScratch;
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn contact_frames_allocate_nothing_after_warm_up() {
    for (study, x) in [
        ("elbow_contact_cuffs_seed004.toml", [0.5, 0.0]),
        ("elbow_contact_cuffs_seed004.toml", [0.3, 0.02]),
        ("elbow_compliant_cuffs_seed004.toml", [0.5, 0.02]),
    ] {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies").join(study);
        let engine = Engine::new(Study::load(&file).unwrap()).unwrap();
        let devs = engine.study.devices_at(&engine.tree, &x);
        let mut ws = ContactWorkspace::new(&engine, &devs).unwrap();
        let mut scratch: Vec<DeviceScratch> = devs.iter().map(|d| d.scratch(engine.tree.nu)).collect();
        let nf = engine.motions[0].frames.len();
        for fi in 0..nf {
            assert_eq!(solve_frame(&engine, &mut ws, &devs, &mut scratch, 0, fi), FrameStatus::Solved);
        }
        let before = allocations_on_this_thread();
        for fi in 0..nf {
            assert!(solve_frame(&engine, &mut ws, &devs, &mut scratch, 0, fi) == FrameStatus::Solved);
        }
        let n = allocations_on_this_thread() - before;
        println!("{study}, x = {x:?}: {n} allocations over {nf} contact frames ({} x {} problem)", ws.size.0, ws.size.1);
        assert_eq!(n, 0);
    }
}
