//! Per-frame cost of recruitment with contact cuffs (seed 004 biceps curl: two cuffs of 12 nodes,
//! 24 nodes x 8 cone edges = 192 extra unknowns, 7 exoskeleton rows) against the same frames
//! recruited without contacts (the same study's ideal cuffs: the runner's SO step).
//! Run: `cargo bench -p sinew-design --bench contact_recruitment`.

use sinew_design::contact::{solve_frame, ContactWorkspace};
use sinew_design::device::DeviceScratch;
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::time::Instant;

fn main() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/elbow_contact_cuffs_seed004.toml");
    let engine = Engine::new(Study::load(&file).expect("seed 004 contact study")).expect("engine");
    let nf = engine.motions[0].frames.len();
    let devs = engine.study.devices_at(&engine.tree, &[0.5, 0.0]);
    let mut ws = ContactWorkspace::new(&engine, &devs).expect("workspace");
    let mut scratch: Vec<DeviceScratch> = devs.iter().map(|d| d.scratch(engine.tree.nu)).collect();
    let nodes: usize = devs.iter().map(|d| d.interface_count()).sum();
    let mut best_contact = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for fi in 0..nf {
            std::hint::black_box(solve_frame(&engine, &mut ws, &devs, &mut scratch, 0, fi));
        }
        best_contact = best_contact.min(t.elapsed().as_secs_f64() / nf as f64);
    }
    // Without contacts: the same motion's frames through the runner with no device (muscles only).
    let mut best_plain = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        std::hint::black_box(engine.evaluate_motion(&[], 0, false));
        best_plain = best_plain.min(t.elapsed().as_secs_f64() / nf as f64);
    }
    println!("{nf} frames; problem with contacts {} x {} (rows x unknowns), {nodes} nodes", ws.size.0, ws.size.1);
    println!(
        "per frame with {nodes} contact nodes: {:.1} us; without contacts (runner SO frame): {:.1} us; ratio {:.1}",
        best_contact * 1e6,
        best_plain * 1e6,
        best_contact / best_plain
    );
    // Compliant cuffs (the exoskeleton settled on its node springs; 24 known node forces).
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/elbow_compliant_cuffs_seed004.toml");
    let ce = Engine::new(Study::load(&file).expect("seed 004 compliant study")).expect("engine");
    let cdevs = ce.study.devices_at(&ce.tree, &[0.5, 0.02]);
    let mut cws = ContactWorkspace::new(&ce, &cdevs).expect("workspace");
    let mut cscratch: Vec<DeviceScratch> = cdevs.iter().map(|d| d.scratch(ce.tree.nu)).collect();
    let mut best_compliant = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for fi in 0..nf {
            std::hint::black_box(solve_frame(&ce, &mut cws, &cdevs, &mut cscratch, 0, fi));
        }
        best_compliant = best_compliant.min(t.elapsed().as_secs_f64() / nf as f64);
    }
    println!(
        "per frame with {nodes} compliant nodes (settle + muscles, 2 cm): {:.1} us; ratio to the plain frame {:.1}",
        best_compliant * 1e6,
        best_compliant / best_plain
    );
}
