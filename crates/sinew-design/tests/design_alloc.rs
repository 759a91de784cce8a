//! The design loop allocates nothing per design-frame after warm-up: a counting global allocator
//! (per thread) is installed in this dedicated test binary, and one design is evaluated in a
//! warmed-up `Workspace`. What it may allocate is per design (binding the devices, their path
//! buffers, the result), so the count must stay below the number of frames. Runs the seed-000
//! study (constrained shoulder: the cached range projector) and an elbow band. (A joint-reaction
//! objective still allocates per frame inside the dynamics layer's `ConstrainedSystem::update`,
//! about 10 allocations per frame on the elbow; not covered here.)

use sinew_design::runner::Engine;
use sinew_design::study::Study;
use sinew_model::alloc_counter::{allocations_on_this_thread, CountingAllocator};
use std::path::Path;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations of one design evaluation after a warm-up one, and the frame count.
fn count(engine: &Engine, x: &[f64]) -> (usize, usize) {
    let mut ws = engine.workspace();
    let warm = engine.evaluate_in(&mut ws, x, false);
    let before = allocations_on_this_thread();
    let r = engine.evaluate_in(&mut ws, x, false);
    let n = allocations_on_this_thread() - before;
    assert_eq!(r.score.to_bits(), warm.score.to_bits(), "a reused workspace changes nothing");
    assert_eq!(r.failed_frames(), 0, "the design must solve every frame (a failed frame reports its residuals)");
    (n, engine.motions.iter().map(|m| m.frames.len()).sum())
}

#[test]
fn seed000_design_evaluation_allocates_per_design_not_per_frame() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/shoulder_exotendon_seed000.toml");
    let engine = Engine::new(Study::load(&file).unwrap()).unwrap();
    let (n, frames) = count(&engine, &[0.82, 0.06]);
    println!("seed 000: {n} allocations for one design of {frames} frames");
    assert!(n < frames / 4, "{n} allocations for {frames} frames");
}

#[test]
fn elbow_band_design_evaluation_allocates_per_design_not_per_frame() {
    let elbow = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/elbow");
    let text = r#"[study]
name = "band"
model = "elbow.osim"
[[motion]]
name = "flexion"
file = "elbow_flexion.mot"
[[load]]
body = "forearm"
mass_kg = 3.0
location_m = [0.0, -0.33, 0.0]
[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 2000.0
rest_length_m = "$rest"
point = [{ body = "humerus", location_m = [0.05, -0.10, 0.0] }, { body = "forearm", location_m = [0.04, -0.12, 0.0] }]
[[variable]]
name = "rest"
range = [0.05, 0.45]
steps = 3
[objective]
kind = "muscle_effort"
"#;
    let engine = Engine::new(Study::from_toml_str(text, &elbow.join("alloc.toml")).unwrap()).unwrap();
    let (n, frames) = count(&engine, &[0.1]);
    println!("elbow band: {n} allocations for one design of {frames} frames");
    assert!(n < frames / 4, "{n} allocations for {frames} frames");
}
