//! Corrupt C3D files: 60,000 random mutations (byte changes, biased to the header and parameter
//! blocks, and truncations) of the fuzz seed `fuzz/corpus/c3d/tiny_plates.c3d` and of the test
//! trial. Each must read or give an error; none may panic, neither in sinew nor inside c3dio
//! (which `C3dTrial` checks the file for first, because a panic under the fuzzer aborts even
//! when it would be caught).

use sinew_model::io::c3d::C3dTrial;
use std::path::Path;

fn mutate(base: &[u8], iterations: usize, mut seed: u64) -> (usize, usize) {
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let (mut ok, mut contained) = (0, 0);
    for _ in 0..iterations {
        let mut b = base.to_vec();
        for _ in 0..1 + rnd() % 4 {
            let i = if rnd() % 2 == 0 { rnd() as usize % b.len().min(2048) } else { rnd() as usize % b.len() };
            b[i] = rnd() as u8;
        }
        if rnd() % 5 == 0 {
            let l = rnd() as usize % b.len();
            b.truncate(l);
        }
        match C3dTrial::from_bytes(&b, Path::new("m.c3d")) {
            Ok(t) => {
                ok += 1;
                if !t.plates.is_empty() {
                    let _ = t.grf_table(10.0);
                }
            }
            Err(e) => {
                let text = e.to_string();
                assert!(text.starts_with("m.c3d"), "{text}");
                if text.contains("the C3D reader failed") {
                    contained += 1;
                }
            }
        }
    }
    (ok, contained)
}

#[test]
fn mutated_c3d_files_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tiny = std::fs::read(root.join("../../fuzz/corpus/c3d/tiny_plates.c3d")).unwrap();
    let trial = std::fs::read(root.join("tests/data/c3d/rajagopal_walk.c3d")).unwrap();
    let (ok1, c1) = mutate(&tiny, 57_000, 0x9e37_79b9_7f4a_7c15);
    let (ok2, c2) = mutate(&trial, 3_000, 12345);
    println!("tiny: {ok1} of 57000 read; trial: {ok2} of 3000 read; panics contained inside c3dio: {}", c1 + c2);
    assert!(ok1 > 1000 && ok2 > 100);
    assert_eq!(c1 + c2, 0, "c3dio panicked on inputs the pre-check let through");
}

#[test]
fn fuzz_regressions_give_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions/c3d");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let bytes = std::fs::read(&p).unwrap();
        let r = C3dTrial::from_bytes(&bytes, Path::new("r.c3d"));
        if let Err(e) = &r {
            assert!(!e.to_string().contains("the C3D reader failed"), "{}: {e}", p.display());
        }
        n += 1;
    }
    assert!(n >= 1);
}
