//! The range projector cached per frame gives bit for bit what `project_onto_range` gives on
//! the same frame, for the seed-000 frames (thorax-locked thoracoscapular model, AC constraint)
//! and right-hand sides that a device would produce (the frame's `b` plus a perturbation).

use sinew_analyses::so::{project_onto_range, ProjectorWork};
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::path::Path;

#[test]
fn cached_projector_matches_project_onto_range_bit_for_bit() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/shoulder_exotendon_seed000.toml");
    let engine = Engine::new(Study::load(&file).unwrap()).unwrap();
    let mc = &engine.motions[0];
    let (m, n) = (engine.free.len(), engine.actuators.len());
    let mut work = ProjectorWork::new(m);
    let mut checked = 0;
    let mut largest_removed = 0.0f64;
    for (fi, fr) in mc.frames.iter().enumerate() {
        let p = mc.projectors[fi].as_ref().expect("constrained model: a projector per frame");
        for k in 0..3 {
            let mut b0: Vec<f64> = fr.b.iter().enumerate().map(|(r, v)| v + 0.37 * (k as f64) * ((r * 7 + fi) as f64).sin()).collect();
            let mut b1 = b0.clone();
            let w0 = project_onto_range(&fr.a, m, n, &mut b0);
            let w1 = p.project(&mut b1, &mut work);
            assert_eq!(w0.to_bits(), w1.to_bits(), "frame {fi}");
            assert!(b0.iter().zip(&b1).all(|(x, y)| x.to_bits() == y.to_bits()), "frame {fi}: projections differ");
            largest_removed = largest_removed.max(w1);
            checked += 1;
        }
    }
    println!("{checked} projections identical bit for bit; largest removed component {largest_removed:.3e}");
    assert_eq!(checked, 3 * mc.frames.len());
}
