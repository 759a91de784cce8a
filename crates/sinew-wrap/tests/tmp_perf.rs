use sinew_wrap::*;
#[test]
fn perf() {
    let cases = [
        (WrapShape::Cylinder { radius_m: 0.05, length_m: 0.3 }, Vec3::new(-0.2, 0.01, -0.1), Vec3::new(0.25, 0.02, 0.12)),
        (WrapShape::Sphere { radius_m: 0.05 }, Vec3::new(-0.2, 0.01, -0.01), Vec3::new(0.25, 0.02, 0.012)),
        (WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.04, 0.07, 0.1) }, Vec3::new(-0.2, 0.01, -0.1), Vec3::new(0.25, 0.02, 0.12)),
        (WrapShape::Ellipsoid { dimensions_m: Vec3::new(0.04, 0.07, 0.1) }, Vec3::new(-0.1, 0.15, -0.1), Vec3::new(0.1, -0.12, 0.12)),
        (WrapShape::Torus { inner_radius_m: 0.01, outer_radius_m: 0.05 }, Vec3::new(0.045, 0.0, -0.1), Vec3::new(0.047, 0.003, 0.1)),
    ];
    for (shape, p1, p2) in cases {
        for single in [true, false] {
            let mut m = WrapMemory::default();
            let n = 20000;
            let t = std::time::Instant::now();
            let mut acc = 0.0;
            for i in 0..n {
                let d = Vec3::new(0.0, 0.0, 1e-6 * (i % 100) as f64);
                let r = wrap_segment(&shape, Quadrant::All, WrapMethod::Hybrid, &(p1 + d), &p2, single, &mut m);
                acc += r.length_m;
            }
            println!("{:?} single={} {:.2} us/call ({})", shape, single, t.elapsed().as_secs_f64() / n as f64 * 1e6, acc);
        }
    }
}
