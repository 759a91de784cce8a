//! Designs evaluated per second on the seed 000 study (thorax-locked thoracoscapular model,
//! flexion motion, 401 frames, one exotendon), single thread and all threads.
//! Run: `cargo bench -p sinew-design --bench designs_per_second`.

use rayon::ThreadPoolBuilder;
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::time::Instant;

fn main() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/shoulder_exotendon_seed000.toml");
    let study = Study::load(&file).expect("seed 000 study");
    let t0 = Instant::now();
    let engine = Engine::new(study).expect("engine");
    println!("cache build (401 frames, baseline SO included): {:.3} s", t0.elapsed().as_secs_f64());
    // A 6 x 6 sub-grid of the study's design space (rest length 0.6-0.85 m, waist -0.1..0.1 m).
    let xs: Vec<Vec<f64>> = (0..36).map(|i| vec![0.6 + 0.05 * (i / 6) as f64, -0.1 + 0.04 * (i % 6) as f64]).collect();
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    for threads in [1, cores] {
        let pool = ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let r = pool.install(|| engine.evaluate_all(&xs, &|_| {}));
            assert_eq!(r.len(), xs.len());
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!("{threads} thread(s): {:.1} designs/s ({:.1} ms per design of 401 frames, best of 3)", xs.len() as f64 / best, 1e3 * best / xs.len() as f64);
    }
}
