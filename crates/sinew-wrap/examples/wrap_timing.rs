//! Times `wrap_segment` per call on fixed pseudo-random segments over an ellipsoid (hybrid
//! method, the fan runs on most of them) and a cylinder (two-wrap refinement), printed as JSON.
//! A development aid for issue 15 (the wrap's cost per call, independent of any model).
//! `hash` is an FNV-1a hash of the bits of every result (status, tangent points, length) over
//! a wider set of calls (every method, quadrant and `single_wrap`, segments that miss, touch or
//! cross): equal hashes before and after a change mean bit-identical results on those calls.
//!
//! Usage: `cargo run --release -p sinew-wrap --example wrap_timing [REPEATS] [CALLS]`. `CALLS`
//! replays recorded cylinder calls, one a line: `CYL radius length axis sign p1x p1y p1z p2x p2y
//! p2z single`, the numbers as `f64::to_bits` integers (axis 0..2, sign -1/0/1 as the quadrant,
//! single 0/1); their median and fastest time per call are printed as `replay`.

use sinew_wrap::{wrap_segment, Quadrant, Vec3, WrapMemory, WrapMethod, WrapShape};
use std::hint::black_box;
use std::time::Instant;

/// One `wrap_segment` call: surface, quadrant, end points (surface frame, m), `single_wrap`.
type Call = (WrapShape, Quadrant, Vec3, Vec3, bool);

/// Median and fastest time per call (µs) of `repeats` passes over `calls` (hybrid method, a
/// fresh memory per call, so the call cache never answers), after one untimed pass, and a
/// checksum of the results.
fn time_calls(repeats: usize, calls: &[Call]) -> (f64, f64, f64) {
    let pass = || {
        let mut check = 0.0;
        for (shape, quadrant, p1, p2, single) in calls {
            let mut mem = WrapMemory::default();
            let r = wrap_segment(shape, *quadrant, WrapMethod::Hybrid, p1, p2, *single, &mut mem);
            check += r.length_m + r.r1[0] + r.r2[2];
        }
        check
    };
    let check = pass();
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let t0 = Instant::now();
            black_box(pass());
            t0.elapsed().as_secs_f64() * 1e6 / calls.len().max(1) as f64
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    (t[t.len() / 2], t[0], check)
}

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(15);
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    // Segments through the surface: end points on opposite sides, 5-15 cm out.
    let mut segs = Vec::new();
    for _ in 0..256 {
        let d = Vec3::new(rnd(), rnd(), rnd()).normalize();
        let off = Vec3::new(rnd(), rnd(), rnd()) * 0.01;
        segs.push((d * (-0.08 - 0.05 * rnd().abs()) + off, d * (0.08 + 0.05 * rnd().abs()) + off));
    }
    let cases = [
        ("ellipsoid_hybrid", WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.035, 0.02, 0.02) }, Quadrant::All, false),
        ("ellipsoid_hybrid_quadrant", WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.035, 0.02, 0.02) }, Quadrant::Axis { axis: 1, positive: true }, false),
        ("cylinder_refined", WrapShape::Cylinder { radius_m: 0.016, length_m: 0.2 }, Quadrant::All, false),
        ("cylinder_refined_quadrant", WrapShape::Cylinder { radius_m: 0.016, length_m: 0.2 }, Quadrant::Axis { axis: 0, positive: false }, false),
    ];
    let mut out = Vec::new();
    for (name, shape, quadrant, single) in cases {
        let calls: Vec<Call> = segs.iter().map(|(p1, p2)| (shape, quadrant, *p1, *p2, single)).collect();
        let (median, min, check) = time_calls(repeats, &calls);
        out.push(format!("\"{name}\": {{\"median_us\": {median:.4}, \"min_us\": {min:.4}, \"check\": {check:e}}}"));
    }
    if let Some(file) = std::env::args().nth(2) {
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let calls: Vec<Call> = text
            .lines()
            .filter(|l| l.starts_with("CYL "))
            .map(|l| {
                let v: Vec<&str> = l.split_whitespace().skip(1).collect();
                let f = |i: usize| f64::from_bits(v[i].parse().unwrap_or_else(|e| panic!("{file}: {l}: {e}")));
                let sign: i32 = v[3].parse().unwrap_or(0);
                let quadrant = if sign == 0 { Quadrant::All } else { Quadrant::Axis { axis: v[2].parse().unwrap_or(0), positive: sign > 0 } };
                let shape = WrapShape::Cylinder { radius_m: f(0), length_m: f(1) };
                (shape, quadrant, Vec3::new(f(4), f(5), f(6)), Vec3::new(f(7), f(8), f(9)), v[10] == "1")
            })
            .collect();
        let (median, min, check) = time_calls(repeats, &calls);
        out.push(format!("\"replay\": {{\"calls\": {}, \"median_us\": {median:.4}, \"min_us\": {min:.4}, \"check\": {check:e}}}", calls.len()));
    }
    // Bitwise hash over many varied calls.
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100_0000_01b3);
        }
    };
    let shapes = [
        WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.035, 0.02, 0.02) },
        WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.07, 0.15, 0.09) },
        WrapShape::Cylinder { radius_m: 0.016, length_m: 0.2 },
        WrapShape::Cylinder { radius_m: 0.03, length_m: 0.05 },
    ];
    let quadrants =
        [Quadrant::All, Quadrant::Axis { axis: 0, positive: true }, Quadrant::Axis { axis: 1, positive: false }, Quadrant::Axis { axis: 2, positive: true }];
    let mut calls = 0usize;
    for k in 0..6000 {
        let scale = [0.05, 0.1, 0.2, 0.4][k % 4];
        let p1 = Vec3::new(rnd(), rnd(), rnd()) * scale;
        let p2 = if k % 3 == 0 { -p1 * (0.5 + rnd().abs()) + Vec3::new(rnd(), rnd(), rnd()) * 0.01 } else { Vec3::new(rnd(), rnd(), rnd()) * scale };
        for shape in &shapes {
            let mut mem = WrapMemory::default();
            for (j, method) in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial].into_iter().enumerate() {
                if matches!(shape, WrapShape::Cylinder { .. }) && j > 0 {
                    break;
                }
                for single in [false, true] {
                    let r = wrap_segment(shape, quadrants[(k + j) % 4], method, &p1, &p2, single, &mut mem);
                    eat(r.status as u64);
                    for v in [r.r1[0], r.r1[1], r.r1[2], r.r2[0], r.r2[1], r.r2[2], r.length_m] {
                        eat(v.to_bits());
                    }
                    calls += 1;
                }
            }
        }
    }
    out.push(format!("\"hash\": \"{h:016x}\", \"hashed_calls\": {calls}"));
    println!("{{{}}}", out.join(", "));
}
