//! `WrapTorus`: a torus around the local z axis with tube radius `r_in` and
//! centre-circle radius `r_out` (torus frame, m). The path passes through the hole
//! and wraps around the inner rim.
//!
//! Reproduces OpenSim 4.6:
//! 1. the point of the line `p1 -> p2` closest to the centre circle, found by a
//!    1-D MINPACK `lmdif` minimisation (`ftol = xtol = 1e-4`, forward-difference
//!    step 1e-5, OpenSim's modified initial step bound) run from both ends. **Quirk
//!    kept:** OpenSim's residual is the derivative of the squared distance to a
//!    circle of radius `2·r_out`, while the distances used to pick the better pass
//!    and the projection onto the circle use `r_out`;
//! 2. a cylinder of radius `r_in`, length 10000, quadrant "+x", whose frame has
//!    x toward the torus centre, y = -z_torus, origin at the circle point; the
//!    cylinder algorithm (including its `single_wrap` behaviour) is then applied.
//!
//! OpenSim reports `wrapped` even when the inner cylinder does not wrap (and then
//! inserts no points); we report `NoWrap` in that case, so that the caller does
//! not insert anything either.

use crate::math::{dsign, normalize_or_zero};
use crate::{cylinder, Raw, Side, Vec3, WrapStatus};

const CYL_LENGTH: f64 = 10000.0;

/// Wrap `p1 -> p2` over the torus (torus frame, m).
pub(crate) fn wrap(inner: f64, outer: f64, side: Side, p1: &Vec3, p2: &Vec3, single_wrap: bool) -> Raw {
    let c = match closest_circle_point(outer, p1, p2, side) {
        Some(c) => c,
        None => return Raw::none(WrapStatus::NoWrap),
    };

    // Rows of `rot` are the cylinder axes in the torus frame: p_cyl = rot (p - c).
    let neg_c = -c;
    let (x_axis, _) = normalize_or_zero(&neg_c);
    let y_axis = Vec3::new(0.0, 0.0, -1.0);
    let z_axis = x_axis.cross(&y_axis);
    let to_cyl = |p: &Vec3| Vec3::new(x_axis.dot(p), y_axis.dot(p), z_axis.dot(p));
    let origin_cyl = to_cyl(&neg_c);
    let from_cyl = |q: &Vec3| {
        let d = q - origin_cyl;
        x_axis * d[0] + y_axis * d[1] + z_axis * d[2]
    };
    let q1 = to_cyl(p1) + origin_cyl;
    let q2 = to_cyl(p2) + origin_cyl;

    // OpenSim's internal cylinder is never finalised, so its quadrant is the
    // WrapObject default (axis x, sign +1), which equals the "+x" it sets.
    let cyl_side = Side { axis: 0, sign: 1 };
    let res = cylinder::wrap(inner, CYL_LENGTH, cyl_side, &q1, &q2, single_wrap);
    if !res.status.is_wrapped() {
        return Raw::none(WrapStatus::NoWrap);
    }
    Raw { status: WrapStatus::Wrapped, r1: from_cyl(&res.r1), r2: from_cyl(&res.r2), length: res.length }
}

/// OpenSim's residual along the line from `a` toward `b` at distance `u` from `a`
/// (derivative of the squared distance to a circle of radius `2 r`).
struct CircleResidual {
    c2: f64,
    c3: f64,
    c4: f64,
    c5: f64,
    r: f64,
}

impl CircleResidual {
    fn new(a: &Vec3, b: &Vec3, r: f64) -> Self {
        let d = b - a;
        let mag = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let (nx, ny, nz) = (d[0] / mag, d[1] / mag, d[2] / mag);
        CircleResidual { c2: 2.0 * (a[0] * nx + a[1] * ny + a[2] * nz), c3: a[0] * nx + a[1] * ny, c4: nx * nx + ny * ny, c5: a[0] * a[0] + a[1] * a[1], r }
    }

    #[inline]
    fn eval(&self, u: f64) -> f64 {
        let CircleResidual { c2, c3, c4, c5, r } = *self;
        c2 + 2.0 * u - 2.0 * r * (2.0 * c4 * u + 2.0 * c3) / (u * u * c4 + 2.0 * c3 * u + c5).sqrt()
    }
}

/// Closest point of the circle (radius `radius`, plane z = 0) to the line
/// `p1 -> p2`, with OpenSim's two passes and quadrant rule; `None` = no wrap.
fn closest_circle_point(radius: f64, p1: &Vec3, p2: &Vec3, side: Side) -> Option<Vec3> {
    let pass = |a: &Vec3, b: &Vec3| {
        let f = CircleResidual::new(a, b, radius);
        let u = lmdif_1d(|x| f.eval(x), 0.0);
        let d = b - a;
        let mag = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let n = Vec3::new(d[0] / mag, d[1] / mag, d[2] / mag);
        let pt = a + n * u;
        let (x, y, z) = (pt[0], pt[1], pt[2]);
        let dist = (x * x + y * y + z * z + radius * radius - 2.0 * radius * (x * x + y * y).sqrt()).sqrt();
        (pt, dist)
    };
    let (a1, distance1) = pass(p1, p2);
    let (a2, distance2) = pass(p2, p1);

    let first = if side.constrained() {
        let on1 = dsign(a1[side.axis]) == side.sign;
        let on2 = dsign(a2[side.axis]) == side.sign;
        if on1 && on2 {
            distance1 < distance2
        } else if on1 {
            true
        } else if on2 {
            false
        } else {
            return None;
        }
    } else {
        distance1 < distance2
    };
    let a = if first { a1 } else { a2 };
    let mag = (a[0] * a[0] + a[1] * a[1]).sqrt();
    Some(Vec3::new(a[0] * radius / mag, a[1] * radius / mag, 0.0))
}

/// Euclidean norm of a 1-vector (MINPACK `enorm` reduces to `|x|`).
#[inline]
fn enorm1(x: f64) -> f64 {
    x.abs()
}

/// MINPACK `lmdif` for one residual in one unknown, with OpenSim's settings and
/// modifications: `ftol = xtol = 1e-4`, `gtol = 0`, `maxfev = 500`, `mode = 1`,
/// `factor = 0.2`, forward-difference step fixed at 1e-5, and the initial step
/// bound replaced by `factor` when `|factor·|D x|| <= 1e-4`. Returns the final x.
fn lmdif_1d(fcn: impl Fn(f64) -> f64, x0: f64) -> f64 {
    const FTOL: f64 = 1e-4;
    const XTOL: f64 = 1e-4;
    const GTOL: f64 = 0.0;
    const MAXFEV: usize = 500;
    const FACTOR: f64 = 0.2;
    const MACHEP: f64 = 1.2e-16;
    const DWARF: f64 = 1.0e-38;
    const EPS: f64 = 1e-5;

    let mut x = x0;
    let mut fvec = fcn(x);
    let mut nfev = 1usize;
    let mut fnorm = enorm1(fvec);
    let mut par = 0.0f64;
    let mut iter = 1usize;
    let mut diag = 0.0f64;
    let mut delta = 0.0f64;
    let mut xnorm = 0.0f64;

    loop {
        // Forward-difference Jacobian.
        let fjac_raw = (fcn(x + EPS) - fvec) / EPS;
        // QR "factorisation" of the 1x1 Jacobian with MINPACK's Householder
        // conventions: rdiag = -a, acnorm = |a|, stored column = 2 (or a if 0).
        let acnorm = enorm1(fjac_raw);
        let mut ajnorm = acnorm;
        let mut fjac = fjac_raw;
        if ajnorm != 0.0 {
            if fjac < 0.0 {
                ajnorm = -ajnorm;
            }
            fjac /= ajnorm;
            fjac += 1.0;
        }
        let rdiag = -ajnorm;
        let wa2_col = acnorm;

        if iter == 1 {
            diag = if wa2_col == 0.0 { 1.0 } else { wa2_col };
            xnorm = enorm1(diag * x);
            delta = FACTOR * xnorm;
            if delta.abs() <= 1e-4 {
                delta = FACTOR;
            }
        }

        // qtf = (Q^T f)[0]; then fjac becomes R.
        let mut wa4 = fvec;
        let temp3 = fjac;
        if temp3 != 0.0 {
            let sum = fjac * wa4;
            let temp = -sum / temp3;
            wa4 += fjac * temp;
        }
        let r = rdiag;
        let qtf = wa4;

        // Scaled gradient norm.
        let mut gnorm = 0.0f64;
        if fnorm != 0.0 && wa2_col != 0.0 {
            let sum = r * (qtf / fnorm);
            gnorm = gnorm.max((sum / wa2_col).abs());
        }
        if gnorm <= GTOL {
            return x;
        }
        diag = diag.max(wa2_col);

        // Inner loop.
        loop {
            let step = lmpar_1d(r, diag, qtf, delta, &mut par, DWARF);
            let wa1 = -step;
            let wa2 = x + wa1;
            let pnorm = enorm1(diag * wa1);
            if iter == 1 {
                delta = delta.min(pnorm);
            }
            let wa4 = fcn(wa2);
            nfev += 1;
            let fnorm1 = enorm1(wa4);

            let mut actred = -1.0;
            if 0.1 * fnorm1 < fnorm {
                let t = fnorm1 / fnorm;
                actred = 1.0 - t * t;
            }
            let wa3 = 0.0 + r * wa1;
            let temp1 = enorm1(wa3) / fnorm;
            let temp2 = (par.sqrt() * pnorm) / fnorm;
            let prered = temp1 * temp1 + (temp2 * temp2) / 0.5;
            let dirder = -(temp1 * temp1 + temp2 * temp2);
            let mut ratio = 0.0;
            if prered != 0.0 {
                ratio = actred / prered;
            }

            if ratio <= 0.25 {
                let mut temp = if actred >= 0.0 { 0.5 } else { 0.5 * dirder / (dirder + 0.5 * actred) };
                if 0.1 * fnorm1 >= fnorm || temp < 0.1 {
                    temp = 0.1;
                }
                delta = temp * delta.min(pnorm / 0.1);
                par /= temp;
            } else if par == 0.0 || ratio >= 0.75 {
                delta = pnorm / 0.5;
                par *= 0.5;
            }

            if ratio >= 0.0001 {
                x = wa2;
                xnorm = enorm1(diag * x);
                fvec = wa4;
                fnorm = fnorm1;
                iter += 1;
            }

            let mut info = 0;
            if actred.abs() <= FTOL && prered <= FTOL && 0.5 * ratio <= 1.0 {
                info = 1;
            }
            if delta <= XTOL * xnorm {
                info = 2;
            }
            if info != 0 {
                return x;
            }
            if nfev >= MAXFEV || (actred.abs() <= MACHEP && prered <= MACHEP && 0.5 * ratio <= 1.0) || delta <= MACHEP * xnorm || gnorm <= MACHEP {
                return x;
            }
            if !(delta.is_finite() && par.is_finite() && x.is_finite()) {
                return x;
            }
            if ratio >= 0.0001 {
                break;
            }
        }
    }
}

/// MINPACK `lmpar` for n = 1: the Levenberg-Marquardt step `x` (returned) for the
/// 1x1 upper-triangular `r`, scaling `diag`, `qtb`, and bound `delta`; updates `par`.
fn lmpar_1d(r: f64, diag: f64, qtb: f64, delta: f64, par: &mut f64, dwarf: f64) -> f64 {
    // Gauss-Newton direction.
    let nsing_full = r != 0.0;
    let mut x = if nsing_full { qtb / r } else { 0.0 };
    let mut wa2 = diag * x;
    let mut dxnorm = enorm1(wa2);
    let mut fp = dxnorm - delta;
    if fp <= 0.1 * delta {
        *par = 0.0;
        return x;
    }
    let mut parl = 0.0;
    if nsing_full {
        let wa1 = diag * (wa2 / dxnorm);
        let wa1 = (wa1 - 0.0) / r;
        let temp = enorm1(wa1);
        parl = ((fp / delta) / temp) / temp;
    }
    let sum = 0.0 + r * qtb;
    let gnorm = enorm1(sum / diag);
    let mut paru = gnorm / delta;
    if paru == 0.0 {
        paru = dwarf / delta.min(0.1);
    }
    *par = par.max(parl);
    *par = par.min(paru);
    if *par == 0.0 {
        *par = gnorm / dxnorm;
    }
    let mut iter = 0;
    loop {
        iter += 1;
        if *par == 0.0 {
            *par = dwarf.max(0.001 * paru);
        }
        let sdiag_in = par.sqrt() * diag;
        // qrsolv for n = 1.
        let (xs, sdiag) = qrsolv_1d(r, sdiag_in, qtb);
        x = xs;
        wa2 = diag * x;
        dxnorm = enorm1(wa2);
        let temp = fp;
        fp = dxnorm - delta;
        if fp.abs() <= 0.1 * delta || (parl == 0.0 && fp <= temp && temp < 0.0) || iter == 10 {
            return x;
        }
        let wa1 = diag * (wa2 / dxnorm);
        let wa1 = wa1 / sdiag;
        let temp = enorm1(wa1);
        let parc = ((fp / delta) / temp) / temp;
        if fp > 0.0 {
            parl = parl.max(*par);
        }
        if fp < 0.0 {
            paru = paru.min(*par);
        }
        *par = parl.max(*par + parc);
        if !par.is_finite() {
            return x;
        }
    }
}

/// MINPACK `qrsolv` for n = 1: solve `r x = qtb`, `d x = 0` in the least-squares
/// sense with a Givens rotation. Returns `(x, sdiag)`.
fn qrsolv_1d(r: f64, d: f64, qtb: f64) -> (f64, f64) {
    let mut rr = r;
    let mut wa = qtb;
    if d != 0.0 {
        let sdiag = d;
        let qtbpj = 0.0;
        let (sin, cos);
        if rr.abs() < sdiag.abs() {
            let cotan = rr / sdiag;
            sin = 0.5 / (0.25 + 0.25 * cotan * cotan).sqrt();
            cos = sin * cotan;
        } else {
            let tan = sdiag / rr;
            cos = 0.5 / (0.25 + 0.25 * tan * tan).sqrt();
            sin = cos * tan;
        }
        rr = cos * rr + sin * sdiag;
        wa = cos * wa + sin * qtbpj;
    }
    let sdiag = rr;
    if sdiag == 0.0 {
        return (0.0, sdiag);
    }
    ((wa - 0.0) / sdiag, sdiag)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Side = Side { axis: 0, sign: 0 };

    #[test]
    fn lmdif_finds_root_of_linear_residual() {
        // Minimising (x - 3)^2: converges toward 3 within the loose tolerances.
        let x = lmdif_1d(|x| x - 3.0, 0.0);
        assert!((x - 3.0).abs() < 1e-3, "{x}");
        let x = lmdif_1d(|x| 2.0 * (x + 0.04), 0.0);
        assert!((x + 0.04).abs() < 1e-4, "{x}");
    }

    #[test]
    fn closest_circle_point_uses_double_radius() {
        // A tilted line in the xz plane: the lmdif point is the minimiser of the
        // distance to the circle of radius 2R (OpenSim quirk), not R.
        let r = 0.05;
        let p1 = Vec3::new(0.005, 0.002, -0.1);
        let p2 = Vec3::new(0.08, 0.002, 0.1);
        let f = CircleResidual::new(&p1, &p2, r);
        let u = lmdif_1d(|x| f.eval(x), 0.0);
        let n = (p2 - p1).normalize();
        let dist2 = |u: f64, rad: f64| {
            let p = p1 + n * u;
            let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
            (rho - rad).powi(2) + p[2] * p[2]
        };
        let argmin = |rad: f64| {
            let mut best = (f64::INFINITY, 0.0);
            for k in 0..200_000 {
                let uu = k as f64 * (p2 - p1).norm() / 200_000.0;
                let d = dist2(uu, rad);
                if d < best.0 {
                    best = (d, uu);
                }
            }
            best.1
        };
        let u2 = argmin(2.0 * r);
        let u1 = argmin(r);
        assert!((u - u2).abs() < 1e-3, "lmdif {u} vs 2R argmin {u2}");
        assert!((u - u1).abs() > 1e-2, "should differ from the R argmin {u1}");
        let c = closest_circle_point(r, &p1, &p2, ALL).unwrap();
        assert!((c.norm() - r).abs() < 1e-12 && c[2] == 0.0);
    }

    #[test]
    fn wraps_around_the_inner_rim() {
        // Straight line through the tube, parallel to the torus axis: the path is
        // pulled toward the centre around the rim at (R, 0, 0). Planar and
        // symmetric, so the construction is exact.
        let (ri, ro) = (0.01, 0.05);
        let p1 = Vec3::new(0.045, 0.0, -0.1);
        let p2 = Vec3::new(0.045, 0.0, 0.1);
        let res = wrap(ri, ro, ALL, &p1, &p2, true);
        assert_eq!(res.status, WrapStatus::Wrapped);
        let c = Vec3::new(ro, 0.0, 0.0);
        for (r, p) in [(res.r1, p1), (res.r2, p2)] {
            assert!(((r - c).norm() - ri).abs() < 1e-12);
            assert!((r - p).dot(&(r - c)).abs() < 1e-12, "tangent");
            assert!(r[0] < ro && r[1].abs() < 1e-15);
        }
        assert!(res.r1[2] < 0.0 && res.r2[2] > 0.0);
        let d = (p1 - c).norm();
        let through_inside = (p1 - c).angle(&(p2 - c));
        let arc = ri * (through_inside - 2.0 * (ri / d).acos());
        assert!((res.length - arc).abs() < 1e-12, "{} vs {}", res.length, arc);
        // A line well inside the hole does not touch the rim.
        let q1 = Vec3::new(0.02, 0.0, -0.1);
        let q2 = Vec3::new(0.02, 0.0, 0.1);
        assert_eq!(wrap(ri, ro, ALL, &q1, &q2, true).status, WrapStatus::NoWrap);
    }
}
