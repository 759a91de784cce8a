//! `WrapCylinder`: a cylinder of radius `R` around the local z axis, spanning
//! `z ∈ [-L/2, L/2]` (frame of the cylinder, m).
//!
//! Reproduces OpenSim 4.6's construction:
//! 1. inside test against the infinite axis; closest points between the segment
//!    and the axis segment decide a mandatory wrap (unconstrained) or, with a
//!    quadrant, the rule set on which end points / candidates are on the active side;
//! 2. 2-D tangent-point candidates from each end, the best pair chosen by the
//!    largest dot product of their radial directions (or by the quadrant rule table,
//!    which also decides the far-side/long wrap);
//! 3. an axial placement step: a plane through both end points and an "apex" on
//!    the cylinder surface slides the candidates along the cylinder's generators;
//! 4. the helix length `sqrt((R θ)² + Δz²)` between the two points;
//! 5. only when the path has more than one `PathWrap` (`single_wrap == false`), the
//!    tangency refinement that moves the tangent points until the straight lines
//!    meet the helix within 0.1° (at most 100 restarts).
//!
//! For a single-wrap path the result is therefore *not* exactly tangent (OpenSim
//! quirk, up to ~0.1 mm of length error), and we keep it that way. The refinement
//! over-relaxes each move by 1.5 and runs after the axial-extent check; in some
//! quadrant long-way wraps it diverges and slides the tangent points metres along
//! the axis (OpenSim 4.6 then reports paths of several metres for a 0.1 m
//! segment). This is reproduced too (see the conformance data).
//!
//! Evaluation differs from OpenSim's code in the refinement only: the tangency
//! test is evaluated without `acos` (same decision except exactly at the
//! threshold, see `tangency_exceeded`), the projections onto the generator reuse
//! the unit vectors already computed, and `atan2` / `sin_cos` are re-evaluated
//! only when their arguments change (see `Memo`); the numbers are OpenSim's.

use crate::math::{
    closest_point_on_line, dist_sq_point_to_line, dsign, intersect_line_with_direction, intersect_lines, intersect_segment_plane, normalize_or_zero, unit,
};
use crate::{Raw, Side, Vec3, WrapStatus};

const MAX_ITERATIONS: usize = 100;
/// OpenSim's tangency threshold, 0.1 degree, in radians (only its sine is used).
#[cfg(test)]
const TANGENCY_THRESHOLD: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// `sin(TANGENCY_THRESHOLD)`, i.e. sin(0.1 degree).
const SIN_TANGENCY_THRESHOLD: f64 = 0.0017453283658983088;

#[inline]
fn axis_origin() -> Vec3 {
    Vec3::new(0.0, 0.0, -1.0)
}

#[inline]
fn axis_dir() -> Vec3 {
    Vec3::new(0.0, 0.0, 1.0)
}

/// Wrap `p1 -> p2` over the cylinder (cylinder frame, m).
///
/// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2, chosen at run time (no fused
/// multiply-add: Rust never contracts `a * b + c`), so results are bit-identical on every CPU.
pub(crate) fn wrap(radius: f64, length: f64, side: Side, p1: &Vec3, p2: &Vec3, single_wrap: bool) -> Raw {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { wrap_avx2(radius, length, side, p1, p2, single_wrap) };
        }
    }
    wrap_portable(radius, length, side, p1, p2, single_wrap)
}

/// [`wrap`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn wrap_avx2(radius: f64, length: f64, side: Side, p1: &Vec3, p2: &Vec3, single_wrap: bool) -> Raw {
    wrap_portable(radius, length, side, p1, p2, single_wrap)
}

/// The body of [`wrap`] (inlined into each target-specific copy).
#[inline(always)]
fn wrap_portable(radius: f64, length: f64, side: Side, p1: &Vec3, p2: &Vec3, single_wrap: bool) -> Raw {
    let p0 = axis_origin();
    let dn = axis_dir();
    let r_sq = radius * radius;
    let constrained = side.constrained();
    let (ax, sign) = (side.axis, side.sign);
    let mut status = WrapStatus::Wrapped;
    let mut far_side_wrap = false;
    let mut long_wrap = false;

    if dist_sq_point_to_line(p1, &p0, &dn) < r_sq || dist_sq_point_to_line(p2, &p0, &dn) < r_sq {
        return Raw::none(WrapStatus::InsideRadius);
    }

    // Closest approach of the segment to the (finite) axis segment.
    let cyl_start = Vec3::new(0.0, 0.0, -0.5 * length);
    let cyl_end = Vec3::new(0.0, 0.0, 0.5 * length);
    let (near12, t12, near00) = match intersect_lines(p1, p2, &cyl_start, &cyl_end) {
        Some((a, s, b, _)) => (a, s, b),
        None => {
            let nan = Vec3::from_element(f64::NAN);
            (nan, f64::NAN, nan)
        }
    };
    let hits = (near12 - near00).norm_squared() < r_sq && t12 > 0.0 && t12 < 1.0;

    if !constrained {
        if hits {
            status = WrapStatus::MandatoryWrap;
        } else {
            return Raw::none(WrapStatus::NoWrap);
        }
    }

    // Projections of the end points on the axis.
    let (p11, _) = closest_point_on_line(p1, &p0, &dn);
    let (p22, _) = closest_point_on_line(p2, &p0, &dn);

    let (r1a, r1b, p11_dist) = candidates(radius, p1, &p11, &dn);
    let (r2a, r2b, p22_dist) = candidates(radius, p2, &p22, &dn);

    let mut r1;
    let mut r2;
    if constrained {
        let on = |v: &Vec3| dsign(v[ax]) == sign;
        if on(p1) || on(p2) {
            if hits {
                status = WrapStatus::MandatoryWrap;
            } else if dsign(p1[ax]) != dsign(p2[ax]) && dsign(near12[ax]) != sign {
                status = WrapStatus::Wrapped;
            } else {
                return Raw::none(WrapStatus::NoWrap);
            }
        }

        let r1am = r1a - p11;
        let r1bm = r1b - p11;
        let r2am = r2a - p22;
        let r2bm = r2b - p22;
        let alpha = (r1am.dot(&r2bm) / (r1am.norm() * r2bm.norm())).acos();
        let beta = (r1bm.dot(&r2am) / (r1bm.norm() * r2am.norm())).acos();

        // (r1a, r2b) is the pair that goes "one way", (r1b, r2a) the other.
        // far side when the chosen pair's angle is the larger of the two.
        let pick_a = |alpha_gt_beta: bool| (r1a, r2b, alpha_gt_beta);
        let pick_b = |alpha_gt_beta: bool| (r1b, r2a, !alpha_gt_beta);
        let agb = alpha > beta;
        let (c1, c2, fsw) = match (on(&r1a), on(&r1b)) {
            (true, true) => {
                if on(&r2a) {
                    pick_b(agb)
                } else {
                    pick_a(agb)
                }
            }
            (true, false) => pick_a(agb),
            (false, true) => pick_b(agb),
            (false, false) => {
                if on(&r2a) {
                    pick_b(agb)
                } else if on(&r2b) {
                    pick_a(agb)
                } else if agb {
                    (r1a, r2b, true)
                } else {
                    (r1b, r2a, true)
                }
            }
        };
        r1 = c1;
        r2 = c2;
        far_side_wrap = fsw;

        let sum_musc = (r1 - p1) + (r2 - p2);
        let sum_r = (r1 - p11) + (r2 - p22);
        if sum_r.dot(&sum_musc) < 0.0 {
            long_wrap = true;
        }
    } else {
        let r1am = unit(&(r1a - p11));
        let r1bm = unit(&(r1b - p11));
        let r2am = unit(&(r2a - p22));
        let r2bm = unit(&(r2b - p22));
        let dot1 = r1am.dot(&r2am);
        let dot2 = r1am.dot(&r2bm);
        let dot3 = r1bm.dot(&r2am);
        let dot4 = r1bm.dot(&r2bm);
        if dot1 > dot2 && dot1 > dot3 && dot1 > dot4 {
            r1 = r1a;
            r2 = r2a;
        } else if dot2 > dot3 && dot2 > dot4 {
            r1 = r1a;
            r2 = r2b;
        } else if dot3 > dot4 {
            r1 = r1b;
            r2 = r2a;
        } else {
            r1 = r1b;
            r2 = r2b;
        }
    }

    // Axial placement: find the apex on the cylinder between the two ends, then
    // slide r1 / r2 along the generators onto the plane (p1, p2, apex).
    let t = p11_dist / (p11_dist + p22_dist);
    let mpt = p1 + (p2 - p1) * t;
    let (axispt, _) = closest_point_on_line(&mpt, &p0, &dn);
    let l1 = unit(&(p1 - axispt));
    let l2 = unit(&(p2 - axispt));
    let plane_normal = unit(&unit_exact(&l1.cross(&l2)));
    let vert1 = unit(&dn.cross(&plane_normal));
    let vert2 = unit(&plane_normal.cross(&dn));
    let apex1 = axispt + vert1 * radius;
    let apex2 = axispt + vert2 * radius;
    let dist1 = (mpt - apex1).norm_squared();
    let dist2 = (mpt - apex2).norm_squared();
    let apex = if far_side_wrap {
        if dist1 < dist2 {
            apex2
        } else {
            apex1
        }
    } else if dist1 < dist2 {
        apex1
    } else {
        apex2
    };

    let uu = unit(&(p1 - apex));
    let vv = unit(&(p2 - apex));
    let pn = unit_exact(&uu.cross(&vv));
    let d = -p1[0] * pn[0] - p1[1] * pn[1] - p1[2] * pn[2];

    let r1_lo = r1 - dn * 10.0;
    let r2_lo = r2 - dn * 10.0;
    let r1_hi = r1 + dn * 10.0;
    let r2_hi = r2 + dn * 10.0;
    let r1p = intersect_segment_plane(&r1_lo, &r1_hi, &pn, d);
    let r2p = intersect_segment_plane(&r2_lo, &r2_hi, &pn, d);

    let p11p22 = p22 - p11;
    if let Some(r1p) = r1p {
        let (proj, _) = closest_point_on_line(&r1p, &p11, &p11p22);
        if (proj - p22).norm_squared() < (p11 - p22).norm_squared() {
            r1 = r1p;
        }
    }
    if let Some(r2p) = r2p {
        let (proj, _) = closest_point_on_line(&r2p, &p11, &p11p22);
        if (proj - p11).norm_squared() < (p22 - p11).norm_squared() {
            r2 = r2p;
        }
    }

    let half_l = length / 2.0;
    if (r1[2] < -half_l || r1[2] > half_l) && (r2[2] < -half_l || r2[2] > half_l) {
        return Raw::none(WrapStatus::NoWrap);
    }

    let len = spiral_path(radius, p1, p2, long_wrap, single_wrap, &mut r1, &mut r2);
    Raw { status, r1, r2, length: len }
}

/// `SimTK::UnitVec3(v)`: divides by the norm (no zero check; NaN for zero input,
/// caught by the caller's finiteness check).
#[inline]
fn unit_exact(v: &Vec3) -> Vec3 {
    v / v.norm()
}

/// The two 2-D tangent-point candidates from end point `p` (projection `pa` on
/// the axis), and the radial distance of `p` from the axis.
#[inline]
fn candidates(radius: f64, p: &Vec3, pa: &Vec3, dn: &Vec3) -> (Vec3, Vec3, f64) {
    let (vv, p_dist) = normalize_or_zero(&(p - pa));
    let sin_theta = radius / p_dist;
    let dist = radius * sin_theta;
    let pp = pa + vv * dist;
    let dist = (radius * radius - dist * dist).sqrt();
    let uu = dn.cross(&vv);
    (pp + uu * dist, pp - uu * dist, p_dist)
}

/// Helix point at fraction `t` from `r1`: `r1` rotated about z by
/// `sense·t·theta`, shifted by `t·axial` along z. `memo` holds the last angle
/// and its sine and cosine (see [`Memo`]).
#[inline]
fn spiral_point(r1: &Vec3, sense: f64, theta: f64, axial: f64, t: f64, memo: &mut Memo) -> Vec3 {
    let (s, c) = memo.get(sense * t * theta, 0.0, |angle, _| angle.sin_cos());
    Vec3::new(c * r1[0] - s * r1[1], s * r1[0] + c * r1[1], r1[2] + t * axial)
}

/// The last arguments and value of a pure function, so that the refinement loop
/// calls `atan2` / `sin_cos` only when their arguments change (not in OpenSim,
/// same numbers). The refinement moves the tangent points only along the axis,
/// so the angle about the axis, and with it these arguments, are usually
/// bitwise the same as in the previous iteration.
#[derive(Default)]
struct Memo {
    key: Option<(u64, u64)>,
    value: (f64, f64),
}

impl Memo {
    /// `f(x, y)`, recomputed only when `(x, y)` differ bitwise from the last call.
    #[inline]
    fn get(&mut self, x: f64, y: f64, f: impl Fn(f64, f64) -> (f64, f64)) -> (f64, f64) {
        let key = (x.to_bits(), y.to_bits());
        if self.key != Some(key) {
            self.key = Some(key);
            self.value = f(x, y);
        }
        self.value
    }
}

/// Length of the helix between `r1` and `r2`; runs the tangency refinement
/// (which moves `r1`, `r2`) when `single_wrap` is false.
#[inline(always)]
fn spiral_path(radius: f64, p1: &Vec3, p2: &Vec3, far_side_wrap: bool, single_wrap: bool, r1: &mut Vec3, r2: &mut Vec3) -> f64 {
    let p0 = axis_origin();
    let dn = axis_dir();
    let sense = if far_side_wrap { -1.0 } else { 1.0 };
    let mut iterations = 0;
    let (mut atan2_memo, mut w1_memo, mut w2_memo) = (Memo::default(), Memo::default(), Memo::default());
    let (mut last_n, mut t, mut one_minus_t) = (0i64, 0.0, 0.0);
    loop {
        let (r1a, _) = closest_point_on_line(r1, &p0, &dn);
        let (r2a, _) = closest_point_on_line(r2, &p0, &dn);
        let axial = (r2a - r1a).dot(&dn);
        let uu = *r1 - r1a;
        let vv = *r2 - r2a;
        let (mut theta, _) = atan2_memo.get(uu.cross(&vv).dot(&dn), uu.dot(&vv), |y, x| (y.atan2(x), 0.0));
        if far_side_wrap {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let x = radius * theta;
        let len = (x * x + axial * axial).sqrt();

        if single_wrap || iterations >= MAX_ITERATIONS || !len.is_finite() {
            return len;
        }
        let n = samples_of(len);
        if n < 2 {
            return len;
        }
        // `1 / n` and `1 - 1 / n`, divided again only when `n` changes.
        if n != last_n {
            last_n = n;
            t = 1.0 / n as f64;
            one_minus_t = 1.0 - t;
        }
        let w1 = spiral_point(r1, sense, theta, axial, t, &mut w1_memo);
        let adj1 = adjust_tangent_point(p1, r1, &w1);
        // OpenSim evaluates the second sample after r1 may have moved.
        let w2 = spiral_point(r1, sense, theta, axial, one_minus_t, &mut w2_memo);
        let adj2 = adjust_tangent_point(p2, r2, &w2);
        if adj1 || adj2 {
            iterations += 1;
        } else {
            return len;
        }
    }
}

/// OpenSim's helix sample count `(len / 0.002) as i64` (`len` finite, >= 0). Not OpenSim's
/// code, same number: `len * 500` differs from the quotient by less than 1e-9 below 1e6, so
/// its integer part is the quotient's unless it lies within 1e-9 of an integer, where the
/// quotient is divided as OpenSim does (the division is off the refinement's critical path).
#[inline]
fn samples_of(len: f64) -> i64 {
    let y = len * 500.0;
    if y < 1e6 {
        let n = y as i64;
        let frac = y - n as f64;
        if frac > 1e-9 && frac < 1.0 - 1e-9 {
            return n;
        }
    }
    (len / 0.002) as i64
}

/// Slide `r` along the generator through it when the line `pt -> r` and the
/// helix direction `r -> w` differ by more than the tangency threshold (their
/// angles with the cylinder axis, which is z).
#[inline(always)]
fn adjust_tangent_point(pt: &Vec3, r: &mut Vec3, w: &Vec3) -> bool {
    let dn = axis_dir();
    let (pr, pr_mag) = normalize_or_zero(&(*r - pt));
    let (rw, rw_mag) = normalize_or_zero(&(w - *r));
    let (pr_z, rw_z) = (pr.dot(&dn), rw.dot(&dn));
    if tangency_exceeded(pr_z, rw_z) {
        // Projections of `pt` and `w` on the generator through `r`, i.e.
        // `closest_point_on_line(pt, r, dn)` and `closest_point_on_line(w, r, dn)`
        // (OpenSim's calls), from the unit vectors above: `pt - r` is exactly
        // `-(r - pt)`, so these are the same numbers without normalising again.
        let pa = *r + dn * (-pr_z * pr_mag);
        let wa = *r + dn * (rw_z * rw_mag);
        // `wa - pa` is exactly `(0, 0, dz)`, whose norm is `|dz|` (in binary
        // arithmetic `sqrt(dz * dz) == |dz|` without under/overflow), so its unit
        // vector needs no square root.
        let dz = wa[2] - pa[2];
        let gen_dir = if dz.abs() >= f64::EPSILON { Vec3::new(0.0, 0.0, dz * (1.0 / dz.abs())) } else { Vec3::zeros() };
        match intersect_line_with_direction(pt, w, &pa, &gen_dir) {
            Some(x) => {
                *r += (x - *r) * 1.5;
                true
            }
            None => false,
        }
    } else {
        false
    }
}

/// OpenSim's test `|acos(x) - acos(y)| > TANGENCY_THRESHOLD`, evaluated without
/// the two `acos` calls (not OpenSim's code, same decision up to round-off at the
/// threshold itself): with `alpha = acos(x)`, `omega = acos(y)` in `[0, pi]`,
/// `|alpha - omega| > threshold` iff `cos(alpha - omega) < 0` or
/// `|sin(alpha - omega)| > sin(threshold)`, both from `sin(acos(x)) =
/// sqrt((1 - x)(1 + x))`. Arguments outside `[-1, 1]` (or NaN) make `acos` NaN
/// and OpenSim's comparison false; so does this.
///
/// Clear cases are decided first without the square roots (not in OpenSim, same decisions,
/// see [`tangency_formula`]): `|acos x - acos y| >= |x - y|` and, by the mean value theorem,
/// `|acos x - acos y| <= |x - y| / sqrt(1 - m²)` with `m = max(|x|, |y|)`; a difference more
/// than 1e-9 rad from the threshold by these bounds is decided by them, where the formula's
/// round-off (about 1e-15) cannot change its answer.
#[inline]
fn tangency_exceeded(x: f64, y: f64) -> bool {
    if !(x.abs() <= 1.0 && y.abs() <= 1.0) {
        return false;
    }
    let d = x - y;
    let d2 = d * d;
    if d2 > CLEAR_ABOVE_SQ {
        return true;
    }
    let m = x.abs().max(y.abs());
    if d2 < CLEAR_BELOW_SQ * ((1.0 - m) * (1.0 + m)) {
        return false;
    }
    tangency_formula(x, y)
}

/// `(0.1° + 1e-9 rad)²` and `(0.1° - 1e-9 rad)²`: beyond these bounds [`tangency_exceeded`]
/// needs no square root.
const CLEAR_ABOVE_SQ: f64 = (0.0017453292519943296 + 1e-9) * (0.0017453292519943296 + 1e-9);
const CLEAR_BELOW_SQ: f64 = (0.0017453292519943296 - 1e-9) * (0.0017453292519943296 - 1e-9);

/// The acos-free form of the tangency test for `x`, `y` in `[-1, 1]` (see
/// [`tangency_exceeded`]).
#[inline]
fn tangency_formula(x: f64, y: f64) -> bool {
    let sx = ((1.0 - x) * (1.0 + x)).sqrt();
    let sy = ((1.0 - y) * (1.0 + y)).sqrt();
    let cos_diff = x * y + sx * sy;
    let sin_diff = sx * y - x * sy;
    cos_diff < 0.0 || sin_diff.abs() > SIN_TANGENCY_THRESHOLD
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The square-root-free clear cases of `tangency_exceeded` decide as the formula (also
    /// within 1e-8 of the threshold and near |x| = 1), and `samples_of` gives the quotient's
    /// integer part (also next to multiples of 2 mm).
    #[test]
    fn clear_cases_decide_as_the_formula() {
        let mut rnd = crate::test_uniform(0x7a1e_5eed_0bad_f00d);
        let mut clear = 0;
        for k in 0..400_000 {
            let x = match k % 5 {
                0 => rnd().signum() * (1.0 - 1e-7 * rnd().abs()),
                _ => rnd(),
            };
            let y = match k % 4 {
                0 => rnd(),
                1 | 2 => {
                    let d = TANGENCY_THRESHOLD * (1.0 + [1e-3, 1e-6, 1e-8][k % 3] * rnd());
                    (x.acos() + if k % 4 == 1 { d } else { -d }).cos()
                }
                _ => x + 1e-4 * rnd(),
            };
            if !(x.abs() <= 1.0 && y.abs() <= 1.0) {
                continue;
            }
            let d2 = (x - y) * (x - y);
            let m = x.abs().max(y.abs());
            clear += (d2 > CLEAR_ABOVE_SQ || d2 < CLEAR_BELOW_SQ * ((1.0 - m) * (1.0 + m))) as usize;
            assert_eq!(tangency_exceeded(x, y), tangency_formula(x, y), "{x} {y}");
        }
        assert!(clear > 100_000, "{clear}");
        // The sample count: the product's integer part or the quotient's, always the quotient's.
        for k in 0..200_000 {
            let len = match k % 3 {
                0 => rnd().abs() * 0.5,
                1 => (k / 3) as f64 * 0.002 * (1.0 + 1e-15 * rnd()),
                _ => rnd().abs() * 3e3,
            };
            assert_eq!(samples_of(len), (len / 0.002) as i64, "{len}");
        }
    }

    /// The acos-free test decides as OpenSim's `|acos(x) - acos(y)| > 0.1 deg`,
    /// except within round-off of the threshold.
    #[test]
    fn tangency_test_matches_acos_form() {
        assert!((TANGENCY_THRESHOLD.sin() - SIN_TANGENCY_THRESHOLD).abs() < 1e-18);
        let acos_form = |x: f64, y: f64| (x.acos() - y.acos()).abs() > TANGENCY_THRESHOLD;
        let mut rnd = crate::test_uniform(0x0bad_cafe_dead_beef);
        let mut near = 0;
        for k in 0..200_000 {
            let x = rnd();
            let y = match k % 4 {
                0 => rnd(),
                // Near the threshold, on both sides.
                1 | 2 => {
                    let d = TANGENCY_THRESHOLD * (1.0 + 1e-3 * rnd());
                    let s = if k % 4 == 1 { 1.0 } else { -1.0 };
                    (x.acos() + s * d).cos()
                }
                // Nearly parallel to the axis.
                _ => x.signum() * (1.0 - 1e-9 * rnd().abs()),
            };
            let margin = ((x.acos() - y.acos()).abs() - TANGENCY_THRESHOLD).abs();
            if margin < 1e-13 {
                continue;
            }
            if margin < 1e-5 {
                near += 1;
            }
            assert_eq!(tangency_exceeded(x, y), acos_form(x, y), "{x} {y}");
        }
        assert!(near > 10_000);
        // acos is NaN outside [-1, 1]: OpenSim's comparison is false.
        for (x, y) in [(1.0 + f64::EPSILON, 0.0), (0.3, -1.0 - f64::EPSILON), (f64::NAN, 0.5), (2.0, -2.0)] {
            assert_eq!(tangency_exceeded(x, y), acos_form(x, y));
            assert!(!tangency_exceeded(x, y));
        }
        // End points of the range and far-apart angles.
        for (x, y) in [(1.0, -1.0), (1.0, 1.0), (-1.0, -1.0), (0.0, -1.0), (1.0, 0.0)] {
            assert_eq!(tangency_exceeded(x, y), acos_form(x, y), "{x} {y}");
        }
    }

    fn side_all() -> Side {
        Side { axis: 0, sign: 0 }
    }

    /// Planar case (everything at z = 0): the helix is a circular arc and the
    /// construction is exact.
    #[test]
    fn planar_wrap_matches_analytic() {
        let r = 0.05;
        let p1 = Vec3::new(-0.2, 0.01, 0.0);
        let p2 = Vec3::new(0.2, 0.01, 0.0);
        let res = wrap(r, 1.0, side_all(), &p1, &p2, true);
        assert_eq!(res.status, WrapStatus::MandatoryWrap);
        for (ri, pi) in [(res.r1, p1), (res.r2, p2)] {
            assert!((ri.norm() - r).abs() < 1e-14);
            assert!((ri - pi).dot(&ri).abs() < 1e-14);
            assert!(ri[2].abs() < 1e-15 && ri[1] > 0.0);
        }
        let d = p1.norm();
        let ang_total = (p1.dot(&p2) / (d * d)).acos();
        let arc = r * (ang_total - 2.0 * (r / d).acos());
        assert!((res.length - arc).abs() < 1e-14, "{} vs {}", res.length, arc);
    }

    #[test]
    fn misses_and_inside() {
        let p1 = Vec3::new(-0.2, 0.1, 0.0);
        let p2 = Vec3::new(0.2, 0.1, 0.0);
        assert_eq!(wrap(0.05, 1.0, side_all(), &p1, &p2, true).status, WrapStatus::NoWrap);
        let p1 = Vec3::new(-0.02, 0.0, 0.0);
        assert_eq!(wrap(0.05, 1.0, side_all(), &p1, &p2, true).status, WrapStatus::InsideRadius);
        // Beyond the axial extent of the cylinder.
        let p1 = Vec3::new(-0.2, 0.01, 0.8);
        let p2 = Vec3::new(0.2, 0.01, 0.9);
        assert_eq!(wrap(0.05, 1.0, side_all(), &p1, &p2, true).status, WrapStatus::NoWrap);
    }

    #[test]
    fn refined_wrap_is_a_tangent_helix() {
        // With refinement (multi-wrap path) the points approach the exact geodesic:
        // lines tangent to the helix.
        let r = 0.05;
        let p1 = Vec3::new(-0.2, 0.01, -0.1);
        let p2 = Vec3::new(0.25, 0.02, 0.12);
        let a = wrap(r, 1.0, side_all(), &p1, &p2, true);
        let b = wrap(r, 1.0, side_all(), &p1, &p2, false);
        assert!(a.status.is_wrapped() && b.status.is_wrapped());
        let total = |x: &Raw| (p1 - x.r1).norm() + x.length + (x.r2 - p2).norm();
        // Exact geodesic: unroll the cylinder. Planar (xy) length and axial length
        // combine along a straight line on the developed surface.
        let dp1 = (p1[0] * p1[0] + p1[1] * p1[1]).sqrt();
        let dp2 = (p2[0] * p2[0] + p2[1] * p2[1]).sqrt();
        let t1 = (dp1 * dp1 - r * r).sqrt();
        let t2 = (dp2 * dp2 - r * r).sqrt();
        let ang_total = ((p1[0] * p2[0] + p1[1] * p2[1]) / (dp1 * dp2)).acos();
        let arc = r * (ang_total - (r / dp1).acos() - (r / dp2).acos());
        let planar = t1 + arc + t2;
        let axial = p2[2] - p1[2];
        let exact = (planar * planar + axial * axial).sqrt();
        assert!((total(&b) - exact).abs() < 1e-6, "refined {} exact {}", total(&b), exact);
        assert!(total(&a) >= exact - 1e-9);
        for x in [&a, &b] {
            let rr1 = (x.r1[0].powi(2) + x.r1[1].powi(2)).sqrt();
            let rr2 = (x.r2[0].powi(2) + x.r2[1].powi(2)).sqrt();
            assert!((rr1 - r).abs() < 1e-12 && (rr2 - r).abs() < 1e-12);
        }
    }

    #[test]
    fn symmetric_under_end_swap_and_mirror() {
        let r = 0.04;
        let p1 = Vec3::new(-0.15, 0.01, 0.03);
        let p2 = Vec3::new(0.18, 0.0, -0.05);
        let a = wrap(r, 1.0, side_all(), &p1, &p2, true);
        let b = wrap(r, 1.0, side_all(), &p2, &p1, true);
        assert!(a.status.is_wrapped() && b.status.is_wrapped());
        assert!((a.length - b.length).abs() < 1e-9);
        // Mirror z -> -z.
        let m = |v: &Vec3| Vec3::new(v[0], v[1], -v[2]);
        let c = wrap(r, 1.0, side_all(), &m(&p1), &m(&p2), true);
        assert!((a.length - c.length).abs() < 1e-12);
        assert!((m(&a.r1) - c.r1).norm() < 1e-12);
    }

    #[test]
    fn quadrant_rules() {
        let r = 0.05;
        // Segment passing the +y side without touching: with quadrant +y a wrap is
        // forced (the ends are on opposite x sides only if the rule says so).
        let p1 = Vec3::new(-0.2, 0.06, 0.0);
        let p2 = Vec3::new(0.2, 0.06, 0.0);
        let minus_y = Side { axis: 1, sign: -1 };
        let plus_y = Side { axis: 1, sign: 1 };
        // Both ends on the +y side, line misses: +y quadrant -> the line is
        // outside and on the active side: no wrap.
        assert_eq!(wrap(r, 1.0, plus_y, &p1, &p2, true).status, WrapStatus::NoWrap);
        // -y quadrant: both ends off the active side -> OpenSim still wraps, the
        // long way around the -y side (planar, so the arc is exact).
        let res = wrap(r, 1.0, minus_y, &p1, &p2, true);
        assert_eq!(res.status, WrapStatus::Wrapped);
        assert!(res.r1[1] < 0.0 && res.r2[1] < 0.0);
        let d = p1.norm();
        let bottom = 2.0 * PI - (p1.dot(&p2) / (d * d)).acos();
        let arc = r * (bottom - 2.0 * (r / d).acos());
        assert!((res.length - arc).abs() < 1e-12, "{} vs {}", res.length, arc);
        // Ends on opposite sides of the x quadrant plane.
        let p1 = Vec3::new(-0.2, 0.02, 0.0);
        let p2 = Vec3::new(0.2, 0.02, 0.0);
        let plus_x = Side { axis: 0, sign: 1 };
        let res = wrap(r, 1.0, plus_x, &p1, &p2, true);
        assert_eq!(res.status, WrapStatus::MandatoryWrap);
    }
}
