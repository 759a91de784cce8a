//! Small vector helpers with OpenSim's `WrapMath` semantics (normalisation that
//! zeroes tiny vectors, closest points on lines, line/line and segment/plane
//! intersections). Units are whatever the caller uses (m or scaled units).

use crate::Vec3;

/// `DSIGN`: +1 for `v >= 0`, -1 otherwise (also -1 for NaN).
#[inline]
pub(crate) fn dsign(v: f64) -> i32 {
    if v >= 0.0 {
        1
    } else {
        -1
    }
}

/// Unit vector of `v` (multiplying by `1/|v|`) and `|v|`; the zero vector if
/// `|v| < f64::EPSILON`.
#[inline]
pub(crate) fn normalize_or_zero(v: &Vec3) -> (Vec3, f64) {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        (v * (1.0 / mag), mag)
    } else {
        (Vec3::zeros(), mag)
    }
}

/// Unit vector of `v` (see [`normalize_or_zero`]), magnitude dropped.
#[inline]
pub(crate) fn unit(v: &Vec3) -> Vec3 {
    normalize_or_zero(v).0
}

/// Closest point to `pt` on the line through `line_pt` with direction `line`
/// (any length), and its parameter `t` in units of `line`.
#[inline]
pub(crate) fn closest_point_on_line(pt: &Vec3, line_pt: &Vec3, line: &Vec3) -> (Vec3, f64) {
    let (v1, mag) = normalize_or_zero(&(pt - line_pt));
    let (v2, mag2) = normalize_or_zero(line);
    let t = v1.dot(&v2) * mag;
    let closest = line_pt + v2 * t;
    (closest, t / mag2)
}

/// Squared distance from `point` to the line through `line_pt` along `line`.
#[inline]
pub(crate) fn dist_sq_point_to_line(point: &Vec3, line_pt: &Vec3, line: &Vec3) -> f64 {
    let d = line_pt - point;
    let n = line / line.norm();
    (d - n * d.dot(&n)).norm_squared()
}

/// Determinant of the 3x3 matrix with rows `a`, `b`, `c`.
#[inline]
fn det_rows(a: &Vec3, b: &Vec3, c: &Vec3) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Closest points between the lines `p1->p2` and `p3->p4`.
/// Returns `(on_first, s, on_second, t)` with `s`, `t` the parameters along
/// `p1->p2` and `p3->p4` (0 at the first point, 1 at the second), or `None`
/// when the lines are (nearly) parallel.
#[inline]
pub(crate) fn intersect_lines(p1: &Vec3, p2: &Vec3, p3: &Vec3, p4: &Vec3) -> Option<(Vec3, f64, Vec3, f64)> {
    let (vec1, mag1) = normalize_or_zero(&(p2 - p1));
    let (vec2, mag2) = normalize_or_zero(&(p4 - p3));
    let cross = vec1.cross(&vec2);
    let denom = cross.norm_squared();
    if denom.abs() <= 2e-13 {
        return None;
    }
    let row0 = p3 - p1;
    let t = det_rows(&row0, &vec1, &cross) / denom;
    let on_second = p3 + vec2 * t;
    let s = det_rows(&row0, &vec2, &cross) / denom;
    let on_first = p1 + vec1 * s;
    Some((on_first, s / mag1, on_second, t / mag2))
}

/// The point on the second line of [`intersect_lines`] only, with that line
/// given by a point `p3` and its unit direction `vec2` (as
/// `normalize_or_zero(p4 - p3)` gives it): the same operations, so the same
/// numbers, without the first line's point and the parameters.
#[inline]
pub(crate) fn intersect_line_with_direction(p1: &Vec3, p2: &Vec3, p3: &Vec3, vec2: &Vec3) -> Option<Vec3> {
    let (vec1, _) = normalize_or_zero(&(p2 - p1));
    let cross = vec1.cross(vec2);
    let denom = cross.norm_squared();
    if denom.abs() <= 2e-13 {
        return None;
    }
    let row0 = p3 - p1;
    let t = det_rows(&row0, &vec1, &cross) / denom;
    Some(p3 + vec2 * t)
}

/// Intersection of the segment `pt1->pt2` (with a 1e-5 parameter margin) with
/// the plane `n·x + d = 0`; `None` when nearly parallel or outside the segment.
#[inline]
pub(crate) fn intersect_segment_plane(pt1: &Vec3, pt2: &Vec3, n: &Vec3, d: f64) -> Option<Vec3> {
    const LINE_EPSILON: f64 = 0.00001;
    let vec = pt2 - pt1;
    let dotprod = vec.dot(n);
    if dotprod.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - n[0] * pt1[0] - n[1] * pt1[1] - n[2] * pt1[2]) / dotprod;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(pt1 + vec * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_and_lines() {
        let (c, t) = closest_point_on_line(&Vec3::new(1.0, 2.0, 3.0), &Vec3::new(0.0, 0.0, -1.0), &Vec3::new(0.0, 0.0, 2.0));
        assert!((c - Vec3::new(0.0, 0.0, 3.0)).norm() < 1e-15);
        assert!((t - 2.0).abs() < 1e-15);
        let (a, s, b, t) =
            intersect_lines(&Vec3::new(-1.0, 0.0, 1.0), &Vec3::new(1.0, 0.0, 1.0), &Vec3::new(0.5, -1.0, 0.0), &Vec3::new(0.5, 1.0, 0.0)).unwrap();
        assert!((a - Vec3::new(0.5, 0.0, 1.0)).norm() < 1e-15);
        assert!((b - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert!((s - 0.75).abs() < 1e-15 && (t - 0.5).abs() < 1e-15);
        assert!(intersect_lines(&Vec3::zeros(), &Vec3::new(1.0, 0.0, 0.0), &Vec3::new(0.0, 1.0, 0.0), &Vec3::new(2.0, 1.0, 0.0)).is_none());
        assert!((dist_sq_point_to_line(&Vec3::new(3.0, 4.0, 7.0), &Vec3::zeros(), &Vec3::new(0.0, 0.0, 1.0)) - 25.0).abs() < 1e-12);
        // The second-point-only version gives the same numbers.
        for (p1, p2, p3, p4) in [
            (Vec3::new(-1.0, 0.3, 1.0), Vec3::new(1.1, 0.2, 0.9), Vec3::new(0.5, -1.0, 0.1), Vec3::new(0.45, 1.3, 0.0)),
            (Vec3::new(0.02, -0.013, 0.07), Vec3::new(0.031, 0.04, -0.02), Vec3::new(0.011, 0.019, -0.3), Vec3::new(0.011, 0.019, 0.25)),
        ] {
            let full = intersect_lines(&p1, &p2, &p3, &p4).unwrap().2;
            let dir = unit(&(p4 - p3));
            assert_eq!(intersect_line_with_direction(&p1, &p2, &p3, &dir), Some(full));
        }
        assert!(intersect_line_with_direction(&Vec3::zeros(), &Vec3::new(1.0, 0.0, 0.0), &Vec3::new(0.0, 1.0, 0.0), &Vec3::new(1.0, 0.0, 0.0)).is_none());
        let p = intersect_segment_plane(&Vec3::new(0.0, 0.0, -1.0), &Vec3::new(0.0, 0.0, 1.0), &Vec3::new(0.0, 0.0, 1.0), -0.25).unwrap();
        assert!((p - Vec3::new(0.0, 0.0, 0.25)).norm() < 1e-15);
    }
}
