//! `WrapEllipsoid`: an ellipsoid with semi-axes `(a, b, c)` along the axes of its
//! frame, centred at the origin (m).
//!
//! Reproduces OpenSim 4.6's algorithm, which works in coordinates scaled by
//! `3/(a+b+c)`:
//! 1. an end point inside (by 1e-4 in the implicit function) gives `InsideRadius`;
//!    nearly collinear centre directions give `NoWrap`; the segment must cross the
//!    ellipsoid with both intersection parameters in (0, 1), then the result is
//!    always `MandatoryWrap`;
//! 2. a wrapping plane through `p1`, `p2` and a surface point `c1`, found by the
//!    `midpoint`, `axial` ("Frans") or `hybrid` (Frans/fan blend) method, with
//!    closest points on the ellipsoid from the Graphics-Gems-IV Newton iteration
//!    (2-D ellipse version near coordinate planes);
//! 3. with a quadrant, `c1` is mirrored to the active side (blended toward the
//!    bisection by the fan weight, which in OpenSim only exists when the fan was
//!    computed);
//! 4. each tangent point from a damped Gauss-Newton solve of 4 equations (plane,
//!    surface, tangent plane through the end point), loosely converged;
//! 5. the length is a polyline in the plane: `N = floor(|r1-r2| / 1 mm)` (at most
//!    499) segments between rays from the plane's intersection with the coordinate
//!    axis of largest normal component; chord if `|r1-r2| < 1 mm`. With a
//!    quadrant, a first/last segment that turns back re-runs it as a far-side wrap.
//!
//! Deviations (only where OpenSim produces NaN): a polyline ray that misses the
//! ellipsoid (negative discriminant, seen in far-side quadrant wraps) uses the
//! ray's closest approach instead of NaN; `acos` arguments are clamped to [-1, 1];
//! if a closest-point iteration fails to converge, OpenSim keeps the output's
//! previous (possibly uninitialised) value, we keep the previous value or a radial
//! projection.
//!
//! Evaluation order differs from OpenSim's code in one place, with bit-identical
//! results: the fan's 298 closest-point iterations run `LANES` at a time (see
//! `Ell::fan_sum`).

use crate::math::{dsign, unit};
use crate::{Raw, Side, Vec3, WrapMethod, WrapStatus};
use nalgebra::{Matrix4, Vector4};
use std::f64::consts::PI;

const ELLIPSOID_TINY: f64 = 0.00000001;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const NUM_FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
const ROUNDOFF_ERROR: f64 = 0.0000000000002;
const DESIRED_SEG_LENGTH: f64 = 0.001;
/// Number of fan samples whose closest points are solved side by side in
/// [`Ell::fan_sum`] (fastest of 4..16 on x86-64 with SSE2).
const LANES: usize = 12;
/// [`LANES`] for the AVX-512 copy of the fan (two or more 8-wide registers per quantity).
const LANES_AVX512: usize = 32;

/// The fan's sample fractions `i / 300` (`i = 0..300`), divided once at compile time.
static FAN_T: [f64; NUM_FAN_SAMPLES] = {
    let mut t = [0.0; NUM_FAN_SAMPLES];
    let mut i = 0;
    while i < NUM_FAN_SAMPLES {
        t[i] = i as f64 / NUM_FAN_SAMPLES as f64;
        i += 1;
    }
    t
};

#[inline]
fn near_zero(x: f64) -> bool {
    x.abs() <= ROUNDOFF_ERROR
}

/// Ellipsoid in scaled units plus the unscaled dimensions (OpenSim compares
/// unscaled radii sums when choosing a 2-D cross-section).
struct Ell {
    a: Vec3,
    dims: Vec3,
}

impl Ell {
    /// Radially scale `q` onto the surface (finite fallback point).
    fn radial(&self, q: &Vec3) -> Vec3 {
        let s = (q.component_div(&self.a)).norm();
        if s > 0.0 && s.is_finite() {
            q / s
        } else {
            Vec3::new(self.a[0], 0.0, 0.0)
        }
    }

    /// Closest point on the ellipsoid to `q`, written into `out`; on failure of
    /// the general Newton iteration `out` is left unchanged (as in OpenSim).
    /// `special_axis` (0..2) forces the 2-D cross-section in the plane where that
    /// coordinate is `q`'s; -1 picks it automatically near coordinate planes.
    fn closest(&self, q: &Vec3, out: &mut Vec3, special_axis: i32) -> bool {
        let (a, b, c) = (self.a[0], self.a[1], self.a[2]);
        let (u, v, w) = (q[0], q[1], q[2]);
        let mut axis = special_axis;
        if axis < 0 {
            let mut min_sum = f64::INFINITY;
            for i in 0..3 {
                if near_zero(q[i]) {
                    let mut sum = 0.0;
                    for j in 0..3 {
                        if j != i {
                            sum += self.dims[j];
                        }
                    }
                    if min_sum > sum {
                        axis = i as i32;
                        min_sum = sum;
                    }
                }
            }
        }
        match axis {
            0 => {
                let (y, z) = closest_on_ellipse(b, c, v, w);
                *out = Vec3::new(u, y, z);
                return true;
            }
            1 => {
                let (z, x) = closest_on_ellipse(c, a, w, u);
                *out = Vec3::new(x, v, z);
                return true;
            }
            2 => {
                let (x, y) = closest_on_ellipse(a, b, u, v);
                *out = Vec3::new(x, y, w);
                return true;
            }
            _ => {}
        }
        let (a2, b2, c2) = (a * a, b * b, c * c);
        let (u2, v2, w2) = (u * u, v * v, w * w);
        let (a2u2, b2v2, c2w2) = (a2 * u2, b2 * v2, c2 * w2);
        let mut t = if (u / a) * (u / a) + (v / b) * (v / b) + (w / c) * (w / c) < 1.0 {
            0.0
        } else {
            let mut max = a;
            if b > max {
                max = b;
            }
            if c > max {
                max = c;
            }
            max * (u * u + v * v + w * w).sqrt()
        };
        for _ in 0..64 {
            let p = t + a2;
            let p2 = p * p;
            let qq = t + b2;
            let q2 = qq * qq;
            let r = t + c2;
            let r2 = r * r;
            let f = p2 * q2 * r2 - a2u2 * q2 * r2 - b2v2 * p2 * r2 - c2w2 * p2 * q2;
            if f.abs() < 1e-09 {
                *out = Vec3::new(a2 * u / p, b2 * v / qq, c2 * w / r);
                return true;
            }
            let pq = p * qq;
            let pr = p * r;
            let qr = qq * r;
            let pqr = p * qq * r;
            let fp = 2.0 * (pqr * (qr + pr + pq) - a2u2 * qr * (qq + r) - b2v2 * pr * (p + r) - c2w2 * pq * (p + qq));
            t -= f / fp;
        }
        false
    }

    /// Sum over the hybrid method's fan samples `r1 + r1r2 * i/300`
    /// (`i = 1..=298`) of the unit vectors from each sample to its closest point,
    /// exactly as the sequential OpenSim loop computes it (same sample order, and
    /// a failed closest point keeps the previous one, or the sample itself for
    /// `i = 1`).
    ///
    /// Not OpenSim's code structure, same numbers: the general Newton iterations
    /// of [`Ell::closest`] for `LANES` consecutive samples run side by side
    /// (same cold start, same operations in the same order, each sample frozen
    /// once its own `|f| < 1e-9` test passes), so the results are bit-identical
    /// while the compiler can use SIMD and overlap the divisions. Chunks with a
    /// sample near a coordinate plane (2-D cross-section) use [`Ell::closest`].
    ///
    /// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (wider vectors for the
    /// lanes; no fused multiply-add, since Rust never contracts `a * b + c`), chosen at run
    /// time, so results are bit-identical on every CPU.
    ///
    /// With AVX-512 (checked first) the copy compiled for it solves `LANES_AVX512` samples
    /// side by side (8 per vector register); the chunking changes nothing in the numbers.
    fn fan_sum(&self, r1: &Vec3, r1r2: &Vec3) -> Vec3 {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU supports AVX-512F (checked just above).
                return unsafe { self.fan_sum_avx512(r1, r1r2) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                return unsafe { self.fan_sum_avx2(r1, r1r2) };
            }
        }
        self.fan_sum_portable::<LANES>(r1, r1r2)
    }

    /// [`Ell::fan_sum`] compiled for AVX-512F.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn fan_sum_avx512(&self, r1: &Vec3, r1r2: &Vec3) -> Vec3 {
        self.fan_sum_portable::<LANES_AVX512>(r1, r1r2)
    }

    /// [`Ell::fan_sum`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fan_sum_avx2(&self, r1: &Vec3, r1r2: &Vec3) -> Vec3 {
        self.fan_sum_portable::<LANES>(r1, r1r2)
    }

    /// The body of [`Ell::fan_sum`] (inlined into each target-specific copy).
    #[inline(always)]
    fn fan_sum_portable<const L: usize>(&self, r1: &Vec3, r1r2: &Vec3) -> Vec3 {
        let mut v_sum = Vec3::zeros();
        let mut scratch = *r1;
        let mut i0 = 1;
        while i0 < NUM_FAN_SAMPLES - 1 {
            let n = (NUM_FAN_SAMPLES - 1 - i0).min(L);
            // Samples of this chunk; unused lanes repeat the last sample.
            let mut samples = [Vec3::zeros(); L];
            for (k, s) in samples.iter_mut().enumerate() {
                *s = r1 + r1r2 * FAN_T[i0 + k.min(n - 1)];
            }
            let general = samples[..n].iter().all(|q| !(0..3).any(|j| near_zero(q[j])));
            let mut found = [None; L];
            if general {
                found = self.newton_lanes(&samples);
            } else {
                for k in 0..n {
                    let mut out = scratch;
                    if self.closest(&samples[k], &mut out, -1) {
                        found[k] = Some(out);
                    }
                }
            }
            // Each sample's closest point (a failed one keeps the previous, in order), then
            // the unit vectors of all lanes side by side (`unit`'s operations: `|d|` as
            // `sqrt((x² + y²) + z²)`, zero below `f64::EPSILON`, else `d * (1 / |d|)`), summed
            // in sample order.
            let (mut dx, mut dy, mut dz) = ([0.0; L], [0.0; L], [0.0; L]);
            for k in 0..n {
                match found[k] {
                    Some(x) => scratch = x,
                    None if i0 + k == 1 => scratch = samples[k],
                    None => {}
                }
                let d = scratch - samples[k];
                (dx[k], dy[k], dz[k]) = (d[0], d[1], d[2]);
            }
            for k in 0..L {
                let mag = (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]).sqrt();
                let (x, y, z) = if mag >= f64::EPSILON {
                    let inv = 1.0 / mag;
                    (dx[k] * inv, dy[k] * inv, dz[k] * inv)
                } else {
                    (0.0, 0.0, 0.0)
                };
                (dx[k], dy[k], dz[k]) = (x, y, z);
            }
            for k in 0..n {
                v_sum += Vec3::new(dx[k], dy[k], dz[k]);
            }
            i0 += n;
        }
        v_sum
    }

    /// The general 3-D Newton iteration of [`Ell::closest`] (cold start, at most
    /// 64 steps, stop at `|f| < 1e-9`) for `L` points at once; `None` for a
    /// point whose iteration does not converge.
    #[inline(always)]
    fn newton_lanes<const L: usize>(&self, qs: &[Vec3; L]) -> [Option<Vec3>; L] {
        let (a, b, c) = (self.a[0], self.a[1], self.a[2]);
        let (a2, b2, c2) = (a * a, b * b, c * c);
        let mut max = a;
        if b > max {
            max = b;
        }
        if c > max {
            max = c;
        }
        let mut u = [0.0; L];
        let mut v = [0.0; L];
        let mut w = [0.0; L];
        let mut a2u2 = [0.0; L];
        let mut b2v2 = [0.0; L];
        let mut c2w2 = [0.0; L];
        let mut t = [0.0; L];
        for k in 0..L {
            let (uk, vk, wk) = (qs[k][0], qs[k][1], qs[k][2]);
            u[k] = uk;
            v[k] = vk;
            w[k] = wk;
            a2u2[k] = a2 * (uk * uk);
            b2v2[k] = b2 * (vk * vk);
            c2w2[k] = c2 * (wk * wk);
            t[k] = if (uk / a) * (uk / a) + (vk / b) * (vk / b) + (wk / c) * (wk / c) < 1.0 { 0.0 } else { max * (uk * uk + vk * vk + wk * wk).sqrt() };
        }
        // All-ones bits for lanes whose iteration has converged (their `t` is
        // frozen); bit masks instead of `bool`s so that the selects vectorize.
        let mut done = [0u64; L];
        for _ in 0..64 {
            let mut f = [0.0; L];
            let mut fp = [0.0; L];
            for k in 0..L {
                let p = t[k] + a2;
                let p2 = p * p;
                let qq = t[k] + b2;
                let q2 = qq * qq;
                let r = t[k] + c2;
                let r2 = r * r;
                f[k] = p2 * q2 * r2 - a2u2[k] * q2 * r2 - b2v2[k] * p2 * r2 - c2w2[k] * p2 * q2;
                let pq = p * qq;
                let pr = p * r;
                let qr = qq * r;
                let pqr = p * qq * r;
                fp[k] = 2.0 * (pqr * (qr + pr + pq) - a2u2[k] * qr * (qq + r) - b2v2[k] * pr * (p + r) - c2w2[k] * pq * (p + qq));
            }
            let mut all = !0u64;
            for k in 0..L {
                done[k] |= 0u64.wrapping_sub((f[k].abs() < 1e-09) as u64);
                let step = t[k] - f[k] / fp[k];
                t[k] = f64::from_bits((t[k].to_bits() & done[k]) | (step.to_bits() & !done[k]));
                all &= done[k];
            }
            if all != 0 {
                break;
            }
        }
        let mut out = [None; L];
        for k in 0..L {
            if done[k] != 0 {
                let p = t[k] + a2;
                let qq = t[k] + b2;
                let r = t[k] + c2;
                out[k] = Some(Vec3::new(a2 * u[k] / p, b2 * v[k] / qq, c2 * w[k] / r));
            }
        }
        out
    }
}

/// Closest point on the ellipse `(x/a)² + (y/b)² = 1` to `(u, v)` (Graphics Gems
/// IV, with OpenSim's special cases near the axes).
fn closest_on_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (u2, v2) = (u * u, v * v);
    let (a2u2, b2v2) = (a2 * u2, b2 * v2);
    let near_x = near_zero(u);
    let near_y = near_zero(v);
    if near_x && near_y {
        return if a < b { (if u < 0.0 { -a } else { a }, v) } else { (u, if v < 0.0 { -b } else { b }) };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        // OpenSim always takes the +x root here.
        return (a * (1.0 - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (1.0 - xda * xda).abs().sqrt());
    }
    let mut t = if (u / a) * (u / a) + (v / b) * (v / b) < 1.0 {
        0.0
    } else {
        let max = if b > a { b } else { a };
        max * (u * u + v * v).sqrt()
    };
    let mut p = t + a2;
    let mut q = t + b2;
    for _ in 0..64 {
        p = t + a2;
        let p2 = p * p;
        q = t + b2;
        let q2 = q * q;
        let f = p2 * q2 - a2u2 * q2 - b2v2 * p2;
        if f.abs() < 1e-09 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

/// Wrap `p1 -> p2` (ellipsoid frame, m). `prev_c1` is the memory of the last
/// surface point `c1` (scaled units), used only if a closest-point iteration fails.
pub(crate) fn wrap(dims: &Vec3, side: Side, method: WrapMethod, p1_m: &Vec3, p2_m: &Vec3, prev_c1: &mut Option<Vec3>) -> Raw {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { wrap_avx512(dims, side, method, p1_m, p2_m, prev_c1) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { wrap_avx2(dims, side, method, p1_m, p2_m, prev_c1) };
        }
    }
    wrap_portable(dims, side, method, p1_m, p2_m, prev_c1)
}

/// [`wrap`] compiled for AVX-512F (same operations, bit-identical).
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn wrap_avx512(dims: &Vec3, side: Side, method: WrapMethod, p1_m: &Vec3, p2_m: &Vec3, prev_c1: &mut Option<Vec3>) -> Raw {
    wrap_portable(dims, side, method, p1_m, p2_m, prev_c1)
}

/// [`wrap`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn wrap_avx2(dims: &Vec3, side: Side, method: WrapMethod, p1_m: &Vec3, p2_m: &Vec3, prev_c1: &mut Option<Vec3>) -> Raw {
    wrap_portable(dims, side, method, p1_m, p2_m, prev_c1)
}

/// The body of [`wrap`] (inlined into each target-specific copy).
#[inline(always)]
fn wrap_portable(dims: &Vec3, side: Side, method: WrapMethod, p1_m: &Vec3, p2_m: &Vec3, prev_c1: &mut Option<Vec3>) -> Raw {
    let factor = 3.0 / (dims[0] + dims[1] + dims[2]);
    let p1 = p1_m * factor;
    let p2 = p2_m * factor;
    let a = dims * factor;
    let ell = Ell { a, dims: *dims };

    let implicit = |p: &Vec3| {
        let mut e = -1.0;
        for i in 0..3 {
            let x = p[i] / a[i];
            e += x * x;
        }
        e
    };
    let p1e = implicit(&p1);
    let p2e = implicit(&p2);
    if p1e < -0.0001 || p2e < -0.0001 {
        return Raw::none(WrapStatus::InsideRadius);
    }

    let p1p2 = p1 - p2;
    let ppm = unit(&p1).dot(&unit(&p2)) - 1.0;
    if ppm.abs() < 0.0001 {
        return Raw::none(WrapStatus::NoWrap);
    }

    let f1 = p1p2.component_div(&a);
    let f2 = p2.component_div(&a);
    let aa = f1.dot(&f1);
    let bb = 2.0 * f1.dot(&f2);
    let cc = f2.dot(&f2) - 1.0;
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return Raw::none(WrapStatus::NoWrap);
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    let inside = |l: f64| 0.0 < l && l < 1.0;
    if !(inside(l1) && inside(l2)) {
        return Raw::none(WrapStatus::NoWrap);
    }

    // Intersection points of the segment with the ellipsoid.
    let mut r1 = p2 + p1p2 * l1;
    let mut r2 = p2 + p1p2 * l2;
    let r1r2 = r2 - r1;

    // ---- wrapping plane ----
    let mut mu = unit(&p1p2);
    for i in 0..3 {
        mu[i] = mu[i].abs();
    }
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }
    let mut mu_best = mu[best];
    // Frans point for the most parallel axis: where the chord crosses coordinate `best` = 0.
    let t_best = (0.0 - r1[best]) / r1r2[best];
    let sv_frans = r1 + r1r2 * t_best;
    let mut c1_frans = sv_frans;
    ell.closest(&sv_frans, &mut c1_frans, best as i32);

    let mut c1 = match prev_c1 {
        Some(c) => *c,
        None => ell.radial(&(r1 + r1r2 * 0.5)),
    };
    let mut fan_weight = f64::NEG_INFINITY;

    match method {
        WrapMethod::Hybrid | WrapMethod::Axial => {
            if method == WrapMethod::Hybrid && mu_best > MU_BLEND_MIN {
                // Fade out the Frans solution when its point is near/outside the chord ends.
                let mut s = 1.0;
                if !(0.0..=1.0).contains(&t_best) {
                    s = 0.0;
                } else if t_best < SV_BOUNDARY_BLEND {
                    s = t_best / SV_BOUNDARY_BLEND;
                } else if t_best > 1.0 - SV_BOUNDARY_BLEND {
                    s = (1.0 - t_best) / SV_BOUNDARY_BLEND;
                }
                if s < 1.0 {
                    mu_best = MU_BLEND_MIN + s * (mu_best - MU_BLEND_MIN);
                }
            }
            if method == WrapMethod::Axial || mu_best > MU_BLEND_MIN {
                c1 = c1_frans;
            }
            if method == WrapMethod::Hybrid && mu_best < MU_BLEND_MAX {
                // Fan: average unit vectors from chord samples to their closest points.
                let mid = r1 + r1r2 * 0.5;
                let v_sum = unit(&ell.fan_sum(&r1, &r1r2));
                let tc = mid + v_sum;
                if mu_best <= MU_BLEND_MIN {
                    ell.closest(&tc, &mut c1, -1);
                    fan_weight = 1.0;
                } else {
                    let tt = (mu_best - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                    let one_minus_t = 1.0 - tt;
                    let mut c_fan = ell.radial(&tc);
                    ell.closest(&tc, &mut c_fan, -1);
                    let blend = c1 * tt + c_fan * one_minus_t;
                    ell.closest(&blend, &mut c1, -1);
                    fan_weight = one_minus_t;
                }
            }
        }
        WrapMethod::Midpoint => {
            let sv = r1 + (r2 - r1) * 0.5;
            ell.closest(&sv, &mut c1, -1);
        }
    }

    // Start the tangent-point search at c1 (axial: only if the Frans point lies
    // within the chord; otherwise from the intersection points).
    let use_c1 = method != WrapMethod::Axial || (t_best > 0.0 && t_best < 1.0);
    if use_c1 {
        r1 = c1;
        r2 = c1;
    }

    if side.constrained() {
        let ax = side.axis;
        if dsign(c1[ax]) != side.sign {
            let orig_c1 = c1;
            c1[ax] = -c1[ax];
            r1 = c1;
            r2 = c1;
            // OpenSim's test for "fan weight unset" can never succeed (it compares
            // -inf with -inf by difference), so the weight stays unset then.
            if fan_weight > 1.0 {
                fan_weight = 1.0;
            }
            if fan_weight > 0.0 {
                let bisection = (orig_c1[ax] + c1[ax]) / 2.0;
                c1[ax] += fan_weight * (bisection - c1[ax]);
                let tc1 = c1;
                ell.closest(&tc1, &mut c1, -1);
            }
        }
    }
    *prev_c1 = Some(c1);

    let vs = unit(&p1p2.cross(&(p1 - c1)));
    let vs4 = -vs.dot(&c1);

    tangent_point(p1e, &mut r1, &p1, &a, &vs, vs4);
    tangent_point(p2e, &mut r2, &p2, &a, &vs, vs4);

    let mut far_side = false;
    let mut path = polyline(&r1, &r2, &a, &vs, vs4, far_side, factor);
    if side.constrained() && path.n_points > 2 {
        let r1p1 = unit(&(p1 - r1));
        let r1w1 = unit(&(path.w1 - r1));
        let r2p2 = unit(&(p2 - r2));
        let r2w2 = unit(&(path.w2 - r2));
        if r1p1.dot(&r1w1) > 0.0 || r2p2.dot(&r2w2) > 0.0 {
            far_side = true;
            path = polyline(&r1, &r2, &a, &vs, vs4, far_side, factor);
        }
    }

    Raw { status: WrapStatus::MandatoryWrap, r1: r1 / factor, r2: r2 / factor, length: path.length / factor }
}

/// Residuals of the tangent-point equations for point `r` and plane offset `d`.
#[inline]
fn residuals(r: &Vec3, d: f64, p: &Vec3, a: &Vec3, vs: &Vec3, vs4: f64) -> (Vector4<f64>, f64) {
    let mut nr = Vec3::zeros();
    for i in 0..3 {
        nr[i] = 2.0 * r[i] / (a[i] * a[i]);
    }
    let mut e1 = -1.0;
    for i in 0..3 {
        let x = r[i] / a[i];
        e1 += x * x;
    }
    let ee = Vector4::new(vs.dot(r) + vs4, e1, nr.dot(r) + d, nr.dot(p) + d);
    let ssq = ee[0] * ee[0] + ee[1] * ee[1] + ee[2] * ee[2] + ee[3] * ee[3];
    (ee, ssq)
}

/// Inverse of a 4x4 matrix by Gauss-Jordan elimination with partial pivoting.
#[inline(always)]
fn invert4(m: &Matrix4<f64>) -> Option<Matrix4<f64>> {
    let mut a = *m;
    let mut inv = Matrix4::<f64>::identity();
    for col in 0..4 {
        let mut piv = col;
        for row in col + 1..4 {
            if a[(row, col)].abs() > a[(piv, col)].abs() {
                piv = row;
            }
        }
        let pv = a[(piv, col)];
        if pv == 0.0 || !pv.is_finite() {
            return None;
        }
        if piv != col {
            a.swap_rows(piv, col);
            inv.swap_rows(piv, col);
        }
        // Columns `0..=col` of `a` are never read again (the pivot search and the factors
        // `f` look at columns above `col` only), so only the columns right of the pivot are
        // updated: the same numbers in every entry that is read, fewer divisions.
        for j in col + 1..4 {
            a[(col, j)] /= pv;
        }
        for j in 0..4 {
            inv[(col, j)] /= pv;
        }
        for row in 0..4 {
            if row != col {
                let f = a[(row, col)];
                if f != 0.0 {
                    for j in col + 1..4 {
                        a[(row, j)] -= f * a[(col, j)];
                    }
                    for j in 0..4 {
                        inv[(row, j)] -= f * inv[(col, j)];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// Move `r` (start: a surface point) so that it lies on the plane `(vs, vs4)`, on
/// the ellipsoid, and the tangent plane at `r` contains `p` (scaled units).
/// OpenSim's damped Gauss-Newton loop with step halving/doubling, reproduced
/// step for step (including its cumulative trial steps).
#[inline(always)]
fn tangent_point(pe: f64, r: &mut Vec3, p: &Vec3, a: &Vec3, vs: &Vec3, vs4: f64) {
    const MAXIT: usize = 50;
    const MAXIT2: usize = 1000;
    if pe.abs() < 0.0001 {
        *r = *p;
        return;
    }
    let mut nr = Vec3::zeros();
    for i in 0..3 {
        nr[i] = 2.0 * r[i] / (a[i] * a[i]);
    }
    let mut d1 = -nr.dot(r);
    let (mut ee, mut ssq) = residuals(r, d1, p, a, vs, vs4);
    let mut ssqo;
    let mut alpha = 0.01;
    let pm = unit(p);
    let mut nit = 0;
    while ssq > ELLIPSOID_TINY && nit < MAXIT {
        nit += 1;
        // dedth[i][j] = d e_j / d theta_i (theta = r0, r1, r2, d).
        let mut dedth = Matrix4::<f64>::zeros();
        for i in 0..3 {
            let ai2 = a[i] * a[i];
            dedth[(i, 0)] = vs[i];
            dedth[(i, 1)] = 2.0 * r[i] / ai2;
            dedth[(i, 2)] = 2.0 * (2.0 * r[i]) / ai2;
            dedth[(i, 3)] = 2.0 * p[i] / ai2;
        }
        dedth[(3, 2)] = 1.0;
        dedth[(3, 3)] = 1.0;

        let pcos = unit(&(p - *r)).dot(&pm);
        let dd = if pcos > 0.1 { 1.0 - pcos.powf(100.0) } else { 1.0 };

        let mut v = Vector4::<f64>::zeros();
        for i in 0..4 {
            for j in 0..4 {
                v[i] -= dedth[(i, j)] * ee[j];
            }
        }
        let mut jj = Matrix4::<f64>::zeros();
        for i in 0..4 {
            for j in 0..4 {
                let mut s = 0.0;
                for k in 0..4 {
                    s += dedth[(i, k)] * dedth[(j, k)];
                }
                jj[(i, j)] = s;
            }
        }
        let diag = Vector4::new(jj[(0, 0)], jj[(1, 1)], jj[(2, 2)], jj[(3, 3)]);

        let mut vt = Vector4::<f64>::zeros();
        ssqo = ssq;
        let mut nit2 = 0;
        while ssq >= ssqo && nit2 < MAXIT2 {
            for i in 0..4 {
                jj[(i, i)] = diag[i] * (1.0 + alpha);
            }
            let inv = match invert4(&jj) {
                Some(m) => m,
                None => return,
            };
            for i in 0..4 {
                let mut s = 0.0;
                for j in 0..4 {
                    s += dd * inv[(i, j)] * v[j] / 16.0;
                }
                vt[i] = s;
            }
            for i in 0..3 {
                r[i] += vt[i];
            }
            d1 += vt[3];
            let (_, s) = residuals(r, d1, p, a, vs, vs4);
            ssqo = ssq;
            ssq = s;
            alpha *= 4.0;
            nit2 += 1;
        }
        alpha /= 8.0;

        let mut fakt = 0.5;
        let mut nit2 = 0;
        while ssq <= ssqo && nit2 < MAXIT2 {
            fakt *= 2.0;
            for i in 0..3 {
                r[i] += vt[i] * fakt;
            }
            d1 += vt[3] * fakt;
            let (_, s) = residuals(r, d1, p, a, vs, vs4);
            ssqo = ssq;
            ssq = s;
            nit2 += 1;
        }
        for i in 0..3 {
            r[i] -= vt[i] * fakt;
        }
        d1 -= vt[3] * fakt;
        let (e, s) = residuals(r, d1, p, a, vs, vs4);
        ee = e;
        ssq = s;
    }
}

/// Polyline over the surface between `r1` and `r2` in the plane `(vs, vs4)`.
struct Polyline {
    /// Length, scaled units.
    length: f64,
    /// Number of points including `r1` and `r2`.
    n_points: usize,
    /// First and last interior points (valid when `n_points > 2`).
    w1: Vec3,
    w2: Vec3,
}

#[inline(always)]
fn polyline(r1: &Vec3, r2: &Vec3, a: &Vec3, vs: &Vec3, vs4: f64, far_side: bool, factor: f64) -> Polyline {
    let len = (r1 - r2).norm() / factor;
    if len < DESIRED_SEG_LENGTH {
        return Polyline { length: len * factor, n_points: 2, w1: *r1, w2: *r2 };
    }
    let mut n = (len / DESIRED_SEG_LENGTH) as usize;
    if n == 0 {
        // Unreachable for len >= 1 mm; kept as in OpenSim (length in metres).
        return Polyline { length: len, n_points: 2, w1: *r1, w2: *r2 };
    }
    if n > 499 {
        n = 499;
    }

    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut a0 = Vec3::zeros();
    a0[imax] = (-0.0 - vs4) / vs[imax];

    let ar1 = unit(&(r1 - a0));
    let ar2 = unit(&(r2 - a0));
    let phi0 = ar1.dot(&ar2).clamp(-1.0, 1.0).acos();
    let dphi = if far_side { -(2.0 * PI - phi0) / n as f64 } else { phi0 / n as f64 };
    let vsz = unit(&ar1.cross(&ar2));
    let vsy = vsz.cross(&ar1);

    let f2 = a0.component_div(a);
    let cc = f2.dot(&f2) - 1.0;

    let mut length = 0.0;
    let mut prev = *r1;
    let mut w1 = *r1;
    let mut w2 = *r2;
    for i in 0..n - 1 {
        let phi = (i + 1) as f64 * dphi;
        let (s, c) = phi.sin_cos();
        let dir = ar1 * c + vsy * s;
        let f1 = dir.component_div(a);
        let aa = f1.dot(&f1);
        let bb = 2.0 * f1.dot(&f2);
        let disc = (bb * bb - 4.0 * aa * cc).max(0.0);
        let mu3 = (-bb + disc.sqrt()) / (2.0 * aa);
        let pt = a0 + dir * mu3;
        if i == 0 {
            w1 = pt;
        }
        w2 = pt;
        length += (pt - prev).norm();
        prev = pt;
    }
    length += (r2 - prev).norm();
    Polyline { length, n_points: n + 1, w1, w2 }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Side = Side { axis: 0, sign: 0 };

    #[test]
    fn closest_point_on_sphere_and_ellipse() {
        let ell = Ell { a: Vec3::new(1.0, 1.0, 1.0), dims: Vec3::new(1.0, 1.0, 1.0) };
        let q = Vec3::new(0.3, 0.8, 1.2);
        let mut out = Vec3::zeros();
        assert!(ell.closest(&q, &mut out, -1));
        assert!((out - q / q.norm()).norm() < 1e-9);
        // 2-D ellipse: the normal at the closest point passes through the query point.
        let (a, b) = (2.0, 1.0);
        let (u, v) = (1.5, 1.7);
        let (x, y) = closest_on_ellipse(a, b, u, v);
        assert!(((x / a).powi(2) + (y / b).powi(2) - 1.0).abs() < 1e-9);
        let n = (x / (a * a), y / (b * b));
        let d = (u - x, v - y);
        assert!((n.0 * d.1 - n.1 * d.0).abs() < 1e-9);
        // General ellipsoid: on the surface, normal parallel to q - x.
        let ell = Ell { a: Vec3::new(1.2, 0.8, 1.0), dims: Vec3::new(1.2, 0.8, 1.0) };
        let q = Vec3::new(0.9, -0.7, 1.1);
        assert!(ell.closest(&q, &mut out, -1));
        let e: f64 = (0..3).map(|i| (out[i] / ell.a[i]).powi(2)).sum();
        assert!((e - 1.0).abs() < 1e-9);
        let n = out.component_div(&ell.a.component_mul(&ell.a));
        assert!(n.cross(&(q - out)).norm() < 1e-8);
    }

    /// On a sphere-shaped ellipsoid the construction approximates the great-circle wrap.
    #[test]
    fn spherical_ellipsoid_matches_great_circle() {
        let r = 0.05;
        let dims = Vec3::new(r, r, r);
        let p1 = Vec3::new(-0.2, 0.01, 0.003);
        let p2 = Vec3::new(0.2, 0.012, -0.002);
        for method in [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial] {
            let mut mem = None;
            let res = wrap(&dims, ALL, method, &p1, &p2, &mut mem);
            assert_eq!(res.status, WrapStatus::MandatoryWrap);
            let s = crate::sphere::wrap(r, ALL, &p1, &p2);
            // Tangent points loosely converged; polyline with 1 mm chords.
            assert!((res.r1 - s.r1).norm() < 2e-4, "{:?} {:?}", res.r1, s.r1);
            assert!((res.r2 - s.r2).norm() < 2e-4);
            let tot = |x: &Raw| (p1 - x.r1).norm() + x.length + (x.r2 - p2).norm();
            assert!((tot(&res) - tot(&s)).abs() < 1e-5, "{} {}", tot(&res), tot(&s));
        }
    }

    #[test]
    fn no_wrap_and_inside() {
        let dims = Vec3::new(0.05, 0.08, 0.1);
        let mut mem = None;
        let res = wrap(&dims, ALL, WrapMethod::Hybrid, &Vec3::new(-0.2, 0.09, 0.0), &Vec3::new(0.2, 0.09, 0.0), &mut mem);
        assert_eq!(res.status, WrapStatus::NoWrap);
        let res = wrap(&dims, ALL, WrapMethod::Hybrid, &Vec3::new(0.0, 0.0, 0.05), &Vec3::new(0.2, 0.09, 0.0), &mut mem);
        assert_eq!(res.status, WrapStatus::InsideRadius);
    }

    #[test]
    fn segment_count_rule() {
        // 1 mm chords: N = floor(|r1 - r2| / 1 mm), capped at 499.
        let a = Vec3::new(1.0, 1.0, 1.0);
        let vs = Vec3::new(0.0, 0.0, 1.0);
        let r1 = Vec3::new(1.0, 0.0, 0.0);
        let r2 = Vec3::new(0.0, 1.0, 0.0);
        // factor 1: |r1 - r2| = sqrt(2) m -> capped at 499 segments.
        let pl = polyline(&r1, &r2, &a, &vs, 0.0, false, 1.0);
        assert_eq!(pl.n_points, 500);
        let exact = PI / 2.0;
        let n = 499.0;
        let chord = 2.0 * (exact / (2.0 * n)).sin() * n;
        assert!((pl.length - chord).abs() < 1e-12);
    }

    /// The fan loop as OpenSim writes it: one `closest` per sample, in order.
    fn fan_sum_sequential(ell: &Ell, r1: &Vec3, r1r2: &Vec3) -> Vec3 {
        let mut v_sum = Vec3::zeros();
        let mut scratch = *r1;
        for i in 1..NUM_FAN_SAMPLES - 1 {
            let tt = i as f64 / NUM_FAN_SAMPLES as f64;
            let sample = r1 + r1r2 * tt;
            if !ell.closest(&sample, &mut scratch, -1) && i == 1 {
                scratch = sample;
            }
            v_sum += unit(&(scratch - sample));
        }
        v_sum
    }

    /// `fan_sum` (samples solved `LANES` or `LANES_AVX512` at a time) is bit-identical to the
    /// sequential loop, also when samples fall on a coordinate plane (2-D
    /// section) or the chord runs along one.
    #[test]
    fn fan_sum_is_bit_identical_to_sequential_loop() {
        let mut rnd = crate::test_uniform(0x1234_5678_9abc_def1);
        let mut n = 0;
        for k in 0..300 {
            let dims = Vec3::new(0.03 + 0.05 * rnd().abs(), 0.03 + 0.08 * rnd().abs(), 0.03 + 0.1 * rnd().abs());
            let factor = 3.0 / (dims[0] + dims[1] + dims[2]);
            let ell = Ell { a: dims * factor, dims };
            let mut r1 = ell.radial(&Vec3::new(rnd(), rnd(), rnd()));
            let mut r2 = ell.radial(&Vec3::new(rnd(), rnd(), rnd()));
            match k % 5 {
                // Sample 150 (tt = 0.5) exactly on the plane x = 0.
                0 => {
                    r2[0] = -r1[0];
                    r2 = ell.radial(&r2);
                    r2[0] = -r1[0];
                }
                // Chord in the plane z = 0.
                1 => {
                    r1[2] = 0.0;
                    r2[2] = 0.0;
                }
                // Short chord.
                2 => r2 = ell.radial(&(r1 + Vec3::new(rnd(), rnd(), rnd()) * 1e-3)),
                _ => {}
            }
            let r1r2 = r2 - r1;
            let seq = fan_sum_sequential(&ell, &r1, &r1r2);
            // The dispatched copy (AVX-512, AVX2 or portable on this CPU) and both chunk widths.
            for lanes in [ell.fan_sum(&r1, &r1r2), ell.fan_sum_portable::<LANES>(&r1, &r1r2), ell.fan_sum_portable::<LANES_AVX512>(&r1, &r1r2)] {
                for i in 0..3 {
                    assert_eq!(lanes[i].to_bits(), seq[i].to_bits(), "case {k}: {lanes:?} {seq:?}");
                }
            }
            n += 1;
        }
        assert_eq!(n, 300);
    }
}
