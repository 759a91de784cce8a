//! The design runner's exact caches (issue 15) change no result: over the three motions of the
//! seed-000 study (flexion, and the minimum-jerk abduction and scaption written by
//! `examples/motions/make_shoulder_motions.py`), designs evaluated with
//!
//! * device paths replayed from an earlier design with the same path geometry (`PathMemo`), and
//! * the SO solves given the motion cache's per-frame structural factors,
//!
//! are bit-identical (metrics, every per-frame series: controls, device force/length/speed,
//! interface forces, metabolics) to the same designs evaluated in fresh workspaces with both caches
//! off, and `evaluate_all` (which visits designs grouped by geometry) returns the same scores in
//! the caller's order. Needs the thoracoscapular model of the reference data (testdata).

use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::path::Path;

#[test]
fn replayed_paths_and_cached_factors_are_bit_identical_to_recomputing() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/shoulder_exotendon_seed000_three_motions.toml");
    let engine = Engine::new(Study::load(&file).unwrap()).unwrap();
    assert_eq!(engine.motions.len(), 3);
    // Rest length, waist: three designs share a geometry (waist 0.06), one differs, then back.
    let xs: Vec<Vec<f64>> = vec![vec![0.82, 0.06], vec![0.55, 0.06], vec![0.4, 0.06], vec![0.7, -0.04], vec![0.61, 0.06]];
    let reference: Vec<String> = xs
        .iter()
        .map(|x| {
            let mut ws = engine.workspace();
            ws.set_replay_paths(false);
            ws.set_structural_factors(false);
            let r = engine.evaluate_in(&mut ws, x, true);
            assert_eq!(ws.path_replays(), 0);
            assert!(r.evaluations.iter().any(|e| e.metrics.device_force_squared > 0.0), "design {x:?}: the band must pull somewhere");
            format!("{:?} {:?} {:?}", r.score.to_bits(), r.scores, r.evaluations)
        })
        .collect();
    let mut ws = engine.workspace();
    for (x, want) in xs.iter().zip(&reference) {
        let r = engine.evaluate_in(&mut ws, x, true);
        let got = format!("{:?} {:?} {:?}", r.score.to_bits(), r.scores, r.evaluations);
        assert!(got == *want, "design {x:?}: cached evaluation differs from the uncached one");
    }
    // Designs 2 and 3 replay design 1's paths on every motion; design 5 follows design 4's other
    // geometry, so it recomputes.
    assert_eq!(ws.path_replays(), 2 * engine.motions.len(), "the replay must actually be exercised");
    let frames: usize = engine.motions.iter().map(|m| m.frames.len()).sum();
    assert_eq!(frames, 3 * 401);
    // The parallel, geometry-grouped evaluation gives the same scores in the caller's order.
    let all = engine.evaluate_all(&xs, &|_| {});
    for ((x, r), want) in xs.iter().zip(&all).zip(&reference) {
        assert_eq!(&r.x, x);
        let got = format!("{:?} {:?} {:?}", r.score.to_bits(), r.scores, r.evaluations);
        let want_no_series = {
            let mut ws = engine.workspace();
            ws.set_replay_paths(false);
            ws.set_structural_factors(false);
            let r = engine.evaluate_in(&mut ws, x, false);
            format!("{:?} {:?} {:?}", r.score.to_bits(), r.scores, r.evaluations)
        };
        assert!(got == want_no_series, "design {x:?}: evaluate_all differs");
        assert!(want.starts_with(&format!("{:?}", r.score.to_bits())));
    }
    // The cached factors are in use (a constrained model without device controls has them).
    assert!(engine.motions.iter().all(|m| m.structural.iter().filter(|f| f.is_some()).count() == m.frames.len()));
}
