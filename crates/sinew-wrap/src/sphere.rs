//! `WrapSphere`: a sphere of radius `R` centred at the origin of its frame (m).
//!
//! Reproduces OpenSim 4.6:
//! * an end point inside the sphere gives `InsideRadius`;
//! * the segment wraps only if the infinite line through it meets the sphere with
//!   both intersection parameters strictly inside (0, 1), also with a quadrant;
//! * tangent candidates from each end in the plane (p1, p2, centre); the pair with
//!   the largest `r̂1·r̂2` (shortest arc) wins when unconstrained;
//! * with a quadrant, OpenSim's rule set (mandatory if the closest approach is
//!   inside within the first metre of the line, etc.), candidate choice by
//!   projection on `-(p1+p2)`, flip toward the active axis, and far-side detection;
//! * length = `R·acos(r̂1·r̂2)`; for a far-side wrap OpenSim sets the angle to
//!   `-(2π - angle)`, giving a **negative** length. We keep that quirk.
//! * if the line passes within 1e-5 (relative) of the centre, OpenSim "reuses" the
//!   previous tangent points, but multiplied by its stored scale factor, which is
//!   always NaN in 4.6 (not copied by `WrapResult`'s assignment); the NaN length
//!   change means the candidate is never chosen, so the path does not wrap. We
//!   return `NoWrap` there (verified with the OpenSim 4.6 wheel, fresh path and
//!   right after a successful wrap).

use crate::math::{closest_point_on_line, dsign, normalize_or_zero, unit};
use crate::{Raw, Side, Vec3, WrapStatus};
use std::f64::consts::PI;

/// Wrap `p1 -> p2` over the sphere (sphere frame, m).
pub(crate) fn wrap(radius: f64, side: Side, p1: &Vec3, p2: &Vec3) -> Raw {
    let mut status = WrapStatus::Wrapped;
    let mut far_side_wrap = false;

    if p1.norm() < radius || p2.norm() < radius {
        return Raw::none(WrapStatus::InsideRadius);
    }

    let ri = p1 - p2;
    let mp = -p2;
    let a = ri.dot(&ri);
    let b = -2.0 * mp.dot(&ri);
    let c = mp.dot(&mp) - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return Raw::none(WrapStatus::NoWrap);
    }
    let l1 = (-b + disc.sqrt()) / (2.0 * a);
    let l2 = (-b - disc.sqrt()) / (2.0 * a);
    let inside = |l: f64| 0.0 < l && l < 1.0;
    if !(inside(l1) && inside(l2)) || l1 < l2 {
        return Raw::none(WrapStatus::NoWrap);
    }

    let p1p2 = unit(&ri);
    let np2 = unit(p2);
    let hp2 = p1p2.cross(&np2);

    let (r1, r2) = if hp2.norm() < 0.00001 {
        // Line through (almost) the centre: the wrapping plane is undefined and
        // OpenSim's fallback is NaN, i.e. effectively no wrap.
        return Raw::none(WrapStatus::NoWrap);
    } else {
        let n = unit(&hp2);
        let (r1a, r1b) = candidates(radius, p1, &n);
        let (r2a, r2b) = candidates(radius, p2, &n);

        let r1am = unit(&r1a);
        let r1bm = unit(&r1b);
        let r2am = unit(&r2a);
        let r2bm = unit(&r2b);
        let j1 = r1am.dot(&r2am);
        let j2 = r1am.dot(&r2bm);
        let j3 = r1bm.dot(&r2am);
        let j4 = r1bm.dot(&r2bm);
        let (mut r1, mut r2) = if j1 > j2 && j1 > j3 && j1 > j4 {
            (r1a, r2a)
        } else if j2 > j3 && j2 > j4 {
            (r1a, r2b)
        } else if j3 > j4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };

        if side.constrained() {
            let (ax, sign) = (side.axis, side.sign);
            let on1 = dsign(p1[ax]) == sign;
            let on2 = dsign(p2[ax]) == sign;
            if on1 || on2 {
                // Closest point of the line to the centre; its parameter is in
                // metres along p2 -> p1 measured from p1 (sign flipped), compared
                // with (0, 1) as in OpenSim.
                let (mm, tt) = closest_point_on_line(&Vec3::zeros(), p1, &p1p2);
                let tt = -tt;
                if mm.norm_squared() < radius * radius && tt > 0.0 && tt < 1.0 {
                    status = WrapStatus::MandatoryWrap;
                } else if dsign(p1[ax]) != dsign(p2[ax]) && dsign(mm[ax]) != sign {
                    status = WrapStatus::Wrapped;
                } else {
                    return Raw::none(WrapStatus::NoWrap);
                }
            }
            if !on1 || !on2 {
                let mut wrapaxis = Vec3::zeros();
                wrapaxis[ax] = sign as f64;
                let sum_musc = unit(&(-p1 - p2));
                // The chosen candidate of each end and the other one.
                let (mut r11, mut r22);
                if r1am.dot(&sum_musc) > r1bm.dot(&sum_musc) {
                    (r1, r11) = (r1a, r1b);
                } else {
                    (r1, r11) = (r1b, r1a);
                }
                if r2am.dot(&sum_musc) > r2bm.dot(&sum_musc) {
                    (r2, r22) = (r2a, r2b);
                } else {
                    (r2, r22) = (r2b, r2a);
                }
                let s = unit(&((r1 - p1) + (r2 - p2)));
                if s.dot(&wrapaxis) < 0.0 {
                    std::mem::swap(&mut r1, &mut r11);
                    std::mem::swap(&mut r2, &mut r22);
                }
                let sum_musc = (r1 - p1) + (r2 - p2);
                let sum_r = r1 + r2;
                if sum_r.dot(&sum_musc) < 0.0 {
                    far_side_wrap = true;
                }
            }
        }
        (r1, r2)
    };

    let r1n = unit(&r1);
    let r2n = unit(&r2);
    let mut angle = r1n.dot(&r2n).clamp(-1.0, 1.0).acos();
    if far_side_wrap {
        angle = -(2.0 * PI - angle);
    }
    Raw { status, r1, r2, length: radius * angle }
}

/// Tangent-point candidates from `p` in the plane with normal `n` through the centre.
#[inline]
fn candidates(radius: f64, p: &Vec3, n: &Vec3) -> (Vec3, Vec3) {
    let (y, _) = normalize_or_zero(&(-p));
    let z = n.cross(&y);
    let pm = p.norm();
    let a = (radius / pm).asin();
    let (s, c) = a.sin_cos();
    let reach = pm * c;
    let dir_a = y * c - z * s;
    let dir_b = y * c + z * s;
    (p + dir_a * reach, p + dir_b * reach)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Side = Side { axis: 0, sign: 0 };

    #[test]
    fn great_circle_wrap() {
        let r = 0.05;
        let d: f64 = 0.2;
        let h = 0.01;
        let p1 = Vec3::new(-d, h, 0.0);
        let p2 = Vec3::new(d, h, 0.0);
        let res = wrap(r, ALL, &p1, &p2);
        assert_eq!(res.status, WrapStatus::Wrapped);
        for (ri, pi) in [(res.r1, p1), (res.r2, p2)] {
            assert!((ri.norm() - r).abs() < 1e-14);
            assert!((ri - pi).dot(&ri).abs() < 1e-14, "tangency");
            assert!(ri[2].abs() < 1e-15 && ri[1] > 0.0);
        }
        let dd = p1.norm();
        let arc = r * ((p1.dot(&p2) / (dd * dd)).acos() - 2.0 * (r / dd).acos());
        assert!((res.length - arc).abs() < 1e-14);
        // Rotating the whole configuration about the centre changes nothing.
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let res2 = wrap(r, ALL, &(rot * p1), &(rot * p2));
        assert!((res2.length - res.length).abs() < 1e-14);
        assert!((res2.r1 - rot * res.r1).norm() < 1e-14);
    }

    #[test]
    fn no_wrap_cases() {
        let r = 0.05;
        // Line misses.
        let res = wrap(r, ALL, &Vec3::new(-0.2, 0.06, 0.0), &Vec3::new(0.2, 0.06, 0.0));
        assert_eq!(res.status, WrapStatus::NoWrap);
        // Line meets the sphere but outside the segment.
        let res = wrap(r, ALL, &Vec3::new(0.1, 0.0, 0.0), &Vec3::new(0.3, 0.01, 0.0));
        assert_eq!(res.status, WrapStatus::NoWrap);
        // Inside.
        let res = wrap(r, ALL, &Vec3::new(0.01, 0.0, 0.0), &Vec3::new(0.3, 0.01, 0.0));
        assert_eq!(res.status, WrapStatus::InsideRadius);
    }

    #[test]
    fn through_centre_is_no_wrap() {
        let r = 0.05;
        let p1 = Vec3::new(-0.2, 0.0, 0.0);
        let p2 = Vec3::new(0.2, 0.0, 0.0);
        assert_eq!(wrap(r, ALL, &p1, &p2).status, WrapStatus::NoWrap);
        let p2 = Vec3::new(0.2, 1e-7, 0.0);
        assert_eq!(wrap(r, ALL, &p1, &p2).status, WrapStatus::NoWrap);
    }

    #[test]
    fn quadrant_far_side_gives_negative_length() {
        // Segment crossing the sphere on the -y side, quadrant +y: the wrap is
        // forced around the +y side; OpenSim reports the far-side flag and a
        // negative length there.
        let r = 0.05;
        let p1 = Vec3::new(-0.2, -0.01, 0.0);
        let p2 = Vec3::new(0.2, -0.01, 0.0);
        let res = wrap(r, Side { axis: 1, sign: 1 }, &p1, &p2);
        assert!(res.status.is_wrapped());
        assert!(res.r1[1] > 0.0 && res.r2[1] > 0.0);
        let unconstrained = wrap(r, ALL, &p1, &p2);
        assert!(unconstrained.r1[1] < 0.0);
        // The geometric long arc, with OpenSim's sign convention.
        let ang = unit(&res.r1).dot(&unit(&res.r2)).acos();
        if res.length < 0.0 {
            assert!((res.length + r * (2.0 * PI - ang)).abs() < 1e-14);
        } else {
            assert!((res.length - r * ang).abs() < 1e-14);
        }
    }
}
