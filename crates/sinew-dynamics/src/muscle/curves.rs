//! Millard's smooth muscle curves: piecewise quintic Bézier "corners" with linear
//! extrapolation, built once per muscle, evaluated by Newton inversion of x(u).
//!
//! Construction follows OpenSim's `SmoothSegmentedFunctionFactory` (primer §3.3): each
//! curve is a chain of corners `(x0, y0, dy/dx0) → (x1, y1, dy/dx1)`; a corner's six
//! control points are the two end points, each repeated control point pulled toward the
//! intersection of the two end tangents by the scaled curviness `c' = 0.1 + 0.8 c`.
//! Evaluation: outside `[x_first, x_last]` the curve is continued linearly with the end
//! values/slopes; inside, `u` with `x(u) = x` is found by Newton's method
//! (|x(u) − x| ≤ 100 ε, at most 20 iterations, `u` clamped to [0, 1]) started from a
//! natural cubic interpolating spline of `u(x)` through 100 samples per segment; then
//! `y = y(u)` and `dy/dx = y'(u)/x'(u)`.

use sinew_model::{ActiveForceLengthCurveParams, FiberForceLengthCurveParams, ForceVelocityCurveParams, TendonForceLengthCurveParams};

/// Newton tolerance on |x(u) − x|.
const U_TOL: f64 = f64::EPSILON * 1e2;
/// Newton iteration limit.
const MAX_ITER: usize = 20;
/// Samples of u(x) per segment for the initial guess.
const N_SAMPLES: usize = 100;

/// Binomial coefficients C(5, k).
const C5: [f64; 6] = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
/// Binomial coefficients C(4, k).
const C4: [f64; 5] = [1.0, 4.0, 6.0, 4.0, 1.0];

/// Value of the quintic Bézier polynomial with control values `p` at `u` (Bernstein form).
fn bezier(u: f64, p: &[f64; 6]) -> f64 {
    let t = 1.0 - u;
    let mut up = [1.0; 6];
    let mut tp = [1.0; 6];
    for k in 1..6 {
        up[k] = up[k - 1] * u;
        tp[k] = tp[k - 1] * t;
    }
    (0..6).map(|k| C5[k] * tp[5 - k] * up[k] * p[k]).sum()
}

/// d/du of the quintic Bézier polynomial.
fn bezier_du(u: f64, p: &[f64; 6]) -> f64 {
    let t = 1.0 - u;
    let mut up = [1.0; 5];
    let mut tp = [1.0; 5];
    for k in 1..5 {
        up[k] = up[k - 1] * u;
        tp[k] = tp[k - 1] * t;
    }
    5.0 * (0..5).map(|k| C4[k] * tp[4 - k] * up[k] * (p[k + 1] - p[k])).sum::<f64>()
}

/// Natural cubic interpolating spline (second-derivative form), used for the Newton start.
#[derive(Clone, Debug)]
struct GuessSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl GuessSpline {
    fn natural(x: Vec<f64>, y: Vec<f64>) -> GuessSpline {
        let n = x.len();
        let mut m = vec![0.0; n];
        if n >= 3 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm).
            let mut diag = vec![0.0; n];
            let mut rhs = vec![0.0; n];
            let h = |i: usize| (x[i + 1] - x[i]).max(f64::MIN_POSITIVE);
            for i in 1..n - 1 {
                diag[i] = 2.0 * (h(i - 1) + h(i));
                rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h(i) - (y[i] - y[i - 1]) / h(i - 1));
            }
            for i in 2..n - 1 {
                let w = h(i - 1) / diag[i - 1];
                diag[i] -= w * h(i - 1);
                rhs[i] -= w * rhs[i - 1];
            }
            for i in (1..n - 1).rev() {
                let next = if i + 1 < n - 1 { h(i) * m[i + 1] } else { 0.0 };
                m[i] = (rhs[i] - next) / diag[i];
            }
        }
        GuessSpline { x, y, m }
    }

    fn eval(&self, xv: f64) -> f64 {
        let n = self.x.len();
        let xs = &self.x;
        let k = if xv <= xs[0] {
            0
        } else if xv >= xs[n - 1] {
            n - 2
        } else {
            let (mut lo, mut hi) = (0usize, n - 1);
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if xv < xs[mid] {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        };
        let h = xs[k + 1] - xs[k];
        if h <= 0.0 {
            return self.y[k];
        }
        let a = (xs[k + 1] - xv) / h;
        let b = (xv - xs[k]) / h;
        a * self.y[k] + b * self.y[k + 1] + ((a * a * a - a) * self.m[k] + (b * b * b - b) * self.m[k + 1]) * h * h / 6.0
    }
}

/// One quintic Bézier segment with its Newton start spline.
///
/// The start spline (100 samples of x(u) and a tridiagonal solve) is built on the segment's
/// first evaluation, not with the curve: an analysis evaluates only some curves of a muscle
/// (static optimization: the active force-length and force-velocity curves) and only the
/// segments its fibre lengths and velocities reach, so most are never built. The spline is
/// the same whenever it is built, so values are bit-identical to building it eagerly.
#[derive(Clone, Debug)]
struct Segment {
    px: [f64; 6],
    py: [f64; 6],
    guess: std::sync::OnceLock<GuessSpline>,
}

impl Segment {
    fn new(px: [f64; 6], py: [f64; 6]) -> Segment {
        Segment { px, py, guess: std::sync::OnceLock::new() }
    }

    /// The Newton start spline of u(x), built on first use.
    fn guess(&self) -> &GuessSpline {
        self.guess.get_or_init(|| {
            let mut xs = Vec::with_capacity(N_SAMPLES);
            let mut us = Vec::with_capacity(N_SAMPLES);
            for i in 0..N_SAMPLES {
                let u = i as f64 / (N_SAMPLES - 1) as f64;
                us.push(u);
                xs.push(bezier(u, &self.px));
            }
            GuessSpline::natural(xs, us)
        })
    }

    /// u in [0, 1] with x(u) = x (Newton).
    fn solve_u(&self, x: f64) -> f64 {
        let mut u = self.guess().eval(x).clamp(0.0, 1.0);
        let mut f = bezier(u, &self.px) - x;
        let mut iter = 0;
        while f.abs() > U_TOL && iter < MAX_ITER {
            let df = bezier_du(u, &self.px);
            if df == 0.0 || !df.is_finite() {
                break;
            }
            u = (u - f / df).clamp(0.0, 1.0);
            f = bezier(u, &self.px) - x;
            iter += 1;
        }
        u
    }
}

/// A smooth segmented curve y(x): quintic Bézier segments, linear outside its domain.
#[derive(Clone, Debug)]
pub struct SmoothSegmentedFunction {
    segments: Vec<Segment>,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dydx0: f64,
    dydx1: f64,
}

impl SmoothSegmentedFunction {
    /// Builds the curve from per-segment control points (x and y, 6 each), the domain
    /// `[x0, x1]`, and the values/slopes used for extrapolation at both ends.
    #[allow(clippy::too_many_arguments)]
    pub fn new(ctrl_x: &[[f64; 6]], ctrl_y: &[[f64; 6]], x0: f64, x1: f64, y0: f64, y1: f64, dydx0: f64, dydx1: f64) -> Self {
        assert_eq!(ctrl_x.len(), ctrl_y.len(), "control point arrays differ in length");
        let segments = ctrl_x.iter().zip(ctrl_y).map(|(px, py)| Segment::new(*px, *py)).collect();
        SmoothSegmentedFunction { segments, x0, x1, y0, y1, dydx0, dydx1 }
    }

    /// The domain `[x0, x1]` covered by the Bézier segments.
    pub fn domain(&self) -> [f64; 2] {
        [self.x0, self.x1]
    }

    fn segment_index(&self, x: f64) -> Option<usize> {
        let n = self.segments.len();
        if let Some(i) = self.segments.iter().position(|s| x >= s.px[0] && x < s.px[5]) {
            return Some(i);
        }
        (n > 0 && x == self.segments[n - 1].px[5]).then(|| n - 1)
    }

    /// Curve value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        if x < self.x0 {
            return self.y0 + self.dydx0 * (x - self.x0);
        }
        if x > self.x1 {
            return self.y1 + self.dydx1 * (x - self.x1);
        }
        match self.segment_index(x) {
            Some(i) => {
                let s = &self.segments[i];
                bezier(s.solve_u(x), &s.py)
            }
            None => f64::NAN,
        }
    }

    /// Curve value and first derivative dy/dx at `x`.
    pub fn value_and_derivative(&self, x: f64) -> (f64, f64) {
        if x < self.x0 {
            return (self.y0 + self.dydx0 * (x - self.x0), self.dydx0);
        }
        if x > self.x1 {
            return (self.y1 + self.dydx1 * (x - self.x1), self.dydx1);
        }
        match self.segment_index(x) {
            Some(i) => {
                let s = &self.segments[i];
                let u = s.solve_u(x);
                (bezier(u, &s.py), bezier_du(u, &s.py) / bezier_du(u, &s.px))
            }
            None => (f64::NAN, f64::NAN),
        }
    }
}

/// Why a Millard curve cannot be built from its parameters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// A scaled curviness outside [0, 1].
    #[error("curviness must be between 0 and 1")]
    Curviness {
        /// The scaled curviness.
        value: f64,
    },
    /// The end tangents of a corner do not intersect between its ends.
    #[error("the end tangents do not form a C-shaped corner (inconsistent curve parameters)")]
    NotCShaped,
    /// Some but not all of a curve's optional parameters are set.
    #[error("{curve}: optional parameters must be all set or all absent")]
    PartialOptional {
        /// OpenSim class of the curve, e.g. `FiberForceLengthCurve`.
        curve: &'static str,
    },
}

/// Control points (x, y) of a quintic Bézier corner from `(x0, y0)` with slope `dydx0`
/// to `(x1, y1)` with slope `dydx1`; `c` is the already scaled curviness in [0, 1].
/// Errors if the tangent intersection is not consistent with a C-shaped corner.
#[allow(clippy::too_many_arguments)]
pub fn corner_control_points(x0: f64, y0: f64, dydx0: f64, x1: f64, y1: f64, dydx1: f64, c: f64) -> Result<([f64; 6], [f64; 6]), CurveError> {
    if !(0.0..=1.0).contains(&c) {
        return Err(CurveError::Curviness { value: c });
    }
    let xc = if (dydx0 - dydx1).abs() > f64::EPSILON.sqrt() { (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1) } else { (x1 + x0) / 2.0 };
    let yc = (xc - x1) * dydx1 + y1;
    let a = (xc - x0).powi(2) + (yc - y0).powi(2);
    let b = (xc - x1).powi(2) + (yc - y1).powi(2);
    let d = (x1 - x0).powi(2) + (y1 - y0).powi(2);
    if !(d > a && d > b) {
        return Err(CurveError::NotCShaped);
    }
    let x0m = x0 + c * (xc - x0);
    let y0m = y0 + c * (yc - y0);
    let x1m = x1 + c * (xc - x1);
    let y1m = y1 + c * (yc - y1);
    Ok(([x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]))
}

/// OpenSim's curviness scaling `0.1 + 0.8 c`.
fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

/// Builds a curve from a list of corners `(x, y, dy/dx)` joined in order.
fn from_corners(points: &[(f64, f64, f64)], c: &[f64], x_range: [f64; 2], y_ext: [f64; 2], slope_ext: [f64; 2]) -> Result<SmoothSegmentedFunction, CurveError> {
    let mut cx = Vec::with_capacity(points.len() - 1);
    let mut cy = Vec::with_capacity(points.len() - 1);
    for (i, w) in points.windows(2).enumerate() {
        let (px, py) = corner_control_points(w[0].0, w[0].1, w[0].2, w[1].0, w[1].1, w[1].2, c[i])?;
        cx.push(px);
        cy.push(py);
    }
    Ok(SmoothSegmentedFunction::new(&cx, &cy, x_range[0], x_range[1], y_ext[0], y_ext[1], slope_ext[0], slope_ext[1]))
}

/// Millard active force-length curve f_AL(l̃) (`ActiveForceLengthCurve`; curviness fixed at 1).
pub fn active_force_length_curve(p: &ActiveForceLengthCurveParams) -> Result<SmoothSegmentedFunction, CurveError> {
    let (x0, x1, x2, x3) = (p.min_norm_active_fiber_length, p.transition_norm_fiber_length, 1.0, p.max_norm_active_fiber_length);
    let (ylow, slope) = (p.minimum_value, p.shallow_ascending_slope);
    let c = scale_curviness(1.0);
    let dx = 0.05 * x2;
    let xs = x2 - dx;
    let y1 = 1.0 - slope * (xs - x1);
    let m01 = 1.25 * y1 / (x1 - x0);
    let x01 = x0 + 0.5 * (x1 - x0);
    let y01 = 0.5 * y1;
    let x1s = x1 + 0.5 * (xs - x1);
    let y1s = y1 + 0.5 * (1.0 - y1);
    let x23 = (x2 + dx) + 0.5 * (x3 - (x2 + dx));
    let y23 = 0.5;
    let m23 = -1.0 / ((x3 - dx) - (x2 + dx));
    let pts = [(x0, ylow, 0.0), (x01, y01, m01), (x1s, y1s, slope), (x2, 1.0, 0.0), (x23, y23, m23), (x3, ylow, 0.0)];
    from_corners(&pts, &[c; 5], [x0, x3], [ylow, ylow], [0.0, 0.0])
}

/// Millard force-velocity curve f_V(ṽ) (`ForceVelocityCurve`), ṽ in [−1, 1], lengthening positive.
pub fn force_velocity_curve(p: &ForceVelocityCurveParams) -> Result<SmoothSegmentedFunction, CurveError> {
    let (mc, mnc, miso, me, mne, fe) = (
        p.concentric_slope_at_vmax,
        p.concentric_slope_near_vmax,
        p.isometric_slope,
        p.eccentric_slope_at_vmax,
        p.eccentric_slope_near_vmax,
        p.max_eccentric_velocity_force_multiplier,
    );
    let cc = scale_curviness(p.concentric_curviness);
    let ce = scale_curviness(p.eccentric_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let xnc = -0.9;
    let ync = yc + 0.5 * mnc * (xnc - xc) + 0.5 * mc * (xnc - xc);
    let (xe, ye) = (1.0, fe);
    let xne = 0.9;
    let yne = ye + 0.5 * mne * (xne - xe) + 0.5 * me * (xne - xe);
    let pts = [(xc, yc, mc), (xnc, ync, mnc), (0.0, 1.0, miso), (xne, yne, mne), (xe, ye, me)];
    from_corners(&pts, &[cc, cc, ce, ce], [xc, xe], [yc, ye], [mc, me])
}

/// Inverse of the Millard force-velocity curve, ṽ(f_V) (OpenSim's `ForceVelocityInverseCurve`
/// as `createFiberForceVelocityInverseCurve` builds it: the control points of
/// [`force_velocity_curve`] with x and y swapped, reciprocal end slopes). Needs non-zero slopes
/// at ±v_max (the classic-Hill load-time adjustment of an undamped compliant Millard muscle).
pub fn force_velocity_inverse_curve(p: &ForceVelocityCurveParams) -> Result<SmoothSegmentedFunction, CurveError> {
    let (mc, mnc, miso, me, mne, fe) = (
        p.concentric_slope_at_vmax,
        p.concentric_slope_near_vmax,
        p.isometric_slope,
        p.eccentric_slope_at_vmax,
        p.eccentric_slope_near_vmax,
        p.max_eccentric_velocity_force_multiplier,
    );
    let cc = scale_curviness(p.concentric_curviness);
    let ce = scale_curviness(p.eccentric_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let xnc = -0.9;
    let ync = yc + 0.5 * mnc * (xnc - xc) + 0.5 * mc * (xnc - xc);
    let (xe, ye) = (1.0, fe);
    let xne = 0.9;
    let yne = ye + 0.5 * mne * (xne - xe) + 0.5 * me * (xne - xe);
    let pts = [(xc, yc, mc), (xnc, ync, mnc), (0.0, 1.0, miso), (xne, yne, mne), (xe, ye, me)];
    let c = [cc, cc, ce, ce];
    let mut cx = Vec::with_capacity(4);
    let mut cy = Vec::with_capacity(4);
    for (i, w) in pts.windows(2).enumerate() {
        let (px, py) = corner_control_points(w[0].0, w[0].1, w[0].2, w[1].0, w[1].1, w[1].2, c[i])?;
        cx.push(px);
        cy.push(py);
    }
    Ok(SmoothSegmentedFunction::new(&cy, &cx, yc, ye, xc, xe, 1.0 / mc, 1.0 / me))
}

/// Millard passive fibre force-length curve f_PE(l̃) (`FiberForceLengthCurve`).
pub fn fiber_force_length_curve(p: &FiberForceLengthCurveParams) -> Result<SmoothSegmentedFunction, CurveError> {
    let (k_low, k_iso, curv) = p.resolved().ok_or(CurveError::PartialOptional { curve: "FiberForceLengthCurve" })?;
    let c = scale_curviness(curv);
    let x_zero = 1.0 + p.strain_at_zero_force;
    let x_iso = 1.0 + p.strain_at_one_norm_force;
    let dx = (0.1 * (1.0 / k_iso)).min(0.1 * (x_iso - x_zero));
    let x_low = x_zero + dx;
    let x_foot = x_zero + 0.5 * (x_low - x_zero);
    let y_low = k_low * (x_low - x_foot);
    let pts = [(x_zero, 0.0, 0.0), (x_low, y_low, k_low), (x_iso, 1.0, k_iso)];
    from_corners(&pts, &[c, c], [x_zero, x_iso], [0.0, 1.0], [0.0, k_iso])
}

/// Millard tendon force-length curve f_SE(l_t / l_ts) (`TendonForceLengthCurve`).
pub fn tendon_force_length_curve(p: &TendonForceLengthCurveParams) -> Result<SmoothSegmentedFunction, CurveError> {
    let (k_iso, f_toe, curv) = p.resolved().ok_or(CurveError::PartialOptional { curve: "TendonForceLengthCurve" })?;
    let c = scale_curviness(curv);
    let x_iso = 1.0 + p.strain_at_one_norm_force;
    let x_toe = (f_toe - 1.0) / k_iso + x_iso;
    let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
    let y_toe_mid = 0.5 * f_toe;
    let x_toe_mid = (y_toe_mid - 1.0) / k_iso + x_iso;
    let m_toe_mid = y_toe_mid / (x_toe_mid - x_foot);
    let x_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
    let y_ctrl = m_toe_mid * (x_ctrl - x_foot);
    let pts = [(1.0, 0.0, 0.0), (x_ctrl, y_ctrl, m_toe_mid), (x_toe, f_toe, k_iso)];
    from_corners(&pts, &[c, c], [1.0, x_toe], [0.0, f_toe], [0.0, k_iso])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(curve: &SmoothSegmentedFunction, table: &[(f64, f64)]) {
        for &(x, y) in table {
            let v = curve.value(x);
            assert!((v - y).abs() < 1e-9, "x = {x}: {v} vs {y} (diff {:e})", v - y);
            let (v2, _) = curve.value_and_derivative(x);
            assert_eq!(v, v2);
        }
    }

    // Reference values: primer §3.3 (OpenSim 4.6, 10 significant digits).
    #[test]
    fn active_force_length_reference_values() {
        let mut p = ActiveForceLengthCurveParams::default();
        let f = active_force_length_curve(&p).unwrap();
        check(&f, &[(0.5, 0.1176533549), (0.6, 0.4511018783), (0.73, 0.8063052463), (0.9, 0.9567598325), (1.2, 0.8236809709), (1.5, 0.4033687055)]);
        p.minimum_value = 0.0;
        let f = active_force_length_curve(&p).unwrap();
        check(&f, &[(0.5, 0.0985324896), (1.5, 0.403344727)]);
        assert_eq!(f.value(0.2), 0.0);
        assert_eq!(f.value(3.0), 0.0);
        assert!((f.value(1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn force_velocity_reference_values() {
        let f = force_velocity_curve(&ForceVelocityCurveParams::default()).unwrap();
        check(&f, &[(-0.9, 0.0125), (-0.5, 0.1580856044), (-0.1, 0.6252142843), (0.1, 1.225153838), (0.5, 1.331131569), (0.9, 1.3925)]);
        assert_eq!(f.value(-1.5), 0.0);
        assert!((f.value(2.0) - 1.4).abs() < 1e-15);
        let (v, d) = f.value_and_derivative(0.0);
        assert!((v - 1.0).abs() < 1e-14 && (d - 5.0).abs() < 1e-9);
    }

    #[test]
    fn fiber_force_length_reference_values() {
        let f = fiber_force_length_curve(&FiberForceLengthCurveParams::default()).unwrap();
        check(&f, &[(1.0175, 0.0006015625), (1.1, 0.0170448351), (1.3, 0.1261111835), (1.5, 0.4602615048), (1.8, 1.285714286)]);
        assert_eq!(f.value(0.9), 0.0);
    }

    #[test]
    fn tendon_force_length_reference_values() {
        let f = tendon_force_length_curve(&TendonForceLengthCurveParams::default()).unwrap();
        check(&f, &[(1.005, 0.03760449363), (1.01, 0.09967827012), (1.02, 0.2609359826), (1.03, 0.4793987123), (1.06, 1.308673469)]);
        assert_eq!(f.value(0.99), 0.0);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let f = active_force_length_curve(&ActiveForceLengthCurveParams::default()).unwrap();
        for i in 0..200 {
            let x = 0.45 + i as f64 * 0.0068;
            let h = 1e-6;
            let fd = (f.value(x + h) - f.value(x - h)) / (2.0 * h);
            let (_, d) = f.value_and_derivative(x);
            assert!((fd - d).abs() < 1e-6, "x = {x}: {d} vs fd {fd}");
        }
    }

    #[test]
    fn inconsistent_corner_is_an_error() {
        // Tangents from (0, 0) with slope 2 and (1, 0.1) with slope 3 meet at x = 2.9.
        assert_eq!(corner_control_points(0.0, 0.0, 2.0, 1.0, 0.1, 3.0, 0.5).unwrap_err(), CurveError::NotCShaped);
        assert_eq!(corner_control_points(0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 1.5).unwrap_err().to_string(), "curviness must be between 0 and 1");
        assert!(corner_control_points(0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 0.5).is_ok());
    }
}
