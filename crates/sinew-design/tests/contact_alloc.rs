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
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
        let before = ALLOCS.with(|c| c.get());
        for fi in 0..nf {
            assert!(solve_frame(&engine, &mut ws, &devs, &mut scratch, 0, fi) == FrameStatus::Solved);
        }
        let n = ALLOCS.with(|c| c.get()) - before;
        println!("{study}, x = {x:?}: {n} allocations over {nf} contact frames ({} x {} problem)", ws.size.0, ws.size.1);
        assert_eq!(n, 0);
    }
}
