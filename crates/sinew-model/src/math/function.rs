//! OpenSim's `Function` types as they appear in `.osim` files, evaluated exactly
//! as OpenSim 4.6 evaluates them (value, first and second derivative).

/// Why a tabulated function cannot be built from its knots.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// `x` and `y` differ in length.
    #[error("{x} x values but {y} y values")]
    LengthMismatch {
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// Fewer knots than the function type needs.
    #[error("needs at least {min} points, has {got}")]
    TooFewPoints {
        /// Points needed.
        min: usize,
        /// Points given.
        got: usize,
    },
    /// A knot coordinate is NaN or infinite.
    #[error("non-finite knot value")]
    NonFinite,
    /// The x values decrease somewhere.
    #[error("x values are not ascending")]
    NotAscending,
}

/// Value and first two derivatives of a scalar function of one argument.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FnValue {
    /// f(x)
    pub value: f64,
    /// df/dx
    pub d1: f64,
    /// d2f/dx2
    pub d2: f64,
}

/// One of OpenSim's function types (`Common/*Function.cpp`, `SimmSpline.cpp`).
#[derive(Clone, Debug, PartialEq)]
pub enum Function {
    /// `Constant`: v.
    Constant(f64),
    /// `LinearFunction` with n+1 coefficients for n arguments: `sum(c_i x_i) + c_n`.
    Linear(Vec<f64>),
    /// `PolynomialFunction`, coefficients highest order first.
    Polynomial(Vec<f64>),
    /// `MultiplierFunction`: `scale * f(x)`.
    Multiplier {
        /// Scale factor.
        scale: f64,
        /// Wrapped function.
        inner: Box<Function>,
    },
    /// `PiecewiseLinearFunction` (knots `x`, values `y`, per-interval slopes `b`).
    PiecewiseLinear {
        /// Knots, ascending.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
        /// Slopes, `b[i]` on `[x_i, x_{i+1}]`, last one repeated.
        b: Vec<f64>,
    },
    /// `SimmSpline` (also `NaturalCubicSpline` in old files): an FMM cubic spline with
    /// linear extrapolation outside the knots.
    SimmSpline(CubicSpline),
}

/// Coefficients of a piecewise cubic `y_k + dx (b_k + dx (c_k + dx d_k))`.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    /// Knots, ascending.
    pub x: Vec<f64>,
    /// Values at the knots.
    pub y: Vec<f64>,
    /// First-order coefficients.
    pub b: Vec<f64>,
    /// Second-order coefficients.
    pub c: Vec<f64>,
    /// Third-order coefficients.
    pub d: Vec<f64>,
}

const TINY: f64 = 1e-7;
const END_EPS: f64 = 2e-13;

impl Function {
    /// A `PiecewiseLinearFunction` through the points; `x` must be ascending with at least 2 points.
    pub fn piecewise_linear(x: Vec<f64>, y: Vec<f64>) -> Result<Function, FunctionError> {
        check_knots(&x, &y, 2)?;
        let n = x.len();
        let mut b = vec![0.0; n];
        for i in 0..n - 1 {
            b[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]).max(TINY);
        }
        b[n - 1] = b[n - 2];
        Ok(Function::PiecewiseLinear { x, y, b })
    }

    /// A `SimmSpline` through the points (FMM end conditions); at least 2 points.
    pub fn simm_spline(x: Vec<f64>, y: Vec<f64>) -> Result<Function, FunctionError> {
        check_knots(&x, &y, 2)?;
        Ok(Function::SimmSpline(CubicSpline::fmm(x, y)))
    }

    /// Number of arguments the function takes (1 for all but a multi-argument `LinearFunction`).
    pub fn arg_count(&self) -> usize {
        match self {
            Function::Linear(c) => c.len().saturating_sub(1).max(1),
            Function::Multiplier { inner, .. } => inner.arg_count(),
            _ => 1,
        }
    }

    /// True if this is `LinearFunction` with slope exactly +1 or -1 and one argument
    /// (OpenSim's test for an uncoupled rotational/translational coordinate).
    pub fn is_unit_slope_linear(&self) -> bool {
        matches!(self, Function::Linear(c) if c.len() == 2 && (c[0] == 1.0 || c[0] == -1.0))
    }

    /// Value and derivatives at `x` (single-argument use).
    pub fn eval(&self, x: f64) -> FnValue {
        match self {
            Function::Constant(v) => FnValue { value: *v, d1: 0.0, d2: 0.0 },
            Function::Linear(c) => {
                let m = c.first().copied().unwrap_or(0.0);
                let b = if c.len() >= 2 { c[c.len() - 1] } else { 0.0 };
                FnValue { value: m * x + b, d1: m, d2: 0.0 }
            }
            Function::Polynomial(c) => {
                // Horner for value and both derivatives.
                let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
                for &ci in c {
                    ddp = ddp * x + 2.0 * dp;
                    dp = dp * x + p;
                    p = p * x + ci;
                }
                FnValue { value: p, d1: dp, d2: ddp }
            }
            Function::Multiplier { scale, inner } => {
                let v = inner.eval(x);
                FnValue { value: scale * v.value, d1: scale * v.d1, d2: scale * v.d2 }
            }
            Function::PiecewiseLinear { x: xs, y, b } => {
                let n = xs.len();
                if x < xs[0] {
                    return FnValue { value: y[0] + (x - xs[0]) * b[0], d1: b[0], d2: 0.0 };
                }
                if x > xs[n - 1] {
                    return FnValue { value: y[n - 1] + (x - xs[n - 1]) * b[n - 1], d1: b[n - 1], d2: 0.0 };
                }
                if (x - xs[0]).abs() <= END_EPS {
                    return FnValue { value: y[0], d1: b[0], d2: 0.0 };
                }
                let k = interval(xs, x);
                FnValue { value: y[k] + (x - xs[k]) * b[k], d1: b[k], d2: 0.0 }
            }
            Function::SimmSpline(s) => s.eval(x),
        }
    }

    /// Value and gradient for a multi-argument function (only `LinearFunction`
    /// and wrappers of it take more than one argument); `grad` receives df/dx_i.
    pub fn eval_multi(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        match self {
            Function::Linear(c) if c.len() > 2 => {
                let n = c.len() - 1;
                let mut v = c[n];
                for i in 0..n {
                    v += c[i] * x[i];
                    grad[i] = c[i];
                }
                v
            }
            Function::Multiplier { scale, inner } if inner.arg_count() > 1 => {
                let v = inner.eval_multi(x, grad);
                for g in grad.iter_mut() {
                    *g *= scale;
                }
                scale * v
            }
            _ => {
                let v = self.eval(x[0]);
                grad[0] = v.d1;
                v.value
            }
        }
    }
}

fn check_knots(x: &[f64], y: &[f64], min: usize) -> Result<(), FunctionError> {
    if x.len() != y.len() {
        return Err(FunctionError::LengthMismatch { x: x.len(), y: y.len() });
    }
    if x.len() < min {
        return Err(FunctionError::TooFewPoints { min, got: x.len() });
    }
    if x.iter().chain(y.iter()).any(|v| !v.is_finite()) {
        return Err(FunctionError::NonFinite);
    }
    if x.windows(2).any(|w| w[1] < w[0]) {
        return Err(FunctionError::NotAscending);
    }
    Ok(())
}

/// Index k with `xs[k] <= x <= xs[k+1]` for `xs[0] <= x <= xs[n-1]` (binary search).
fn interval(xs: &[f64], x: f64) -> usize {
    let n = xs.len();
    let (mut lo, mut hi) = (0usize, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if x < xs[mid] {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

impl CubicSpline {
    /// Forsythe-Malcolm-Moler cubic spline (OpenSim `SimmSpline::calcCoefficients`).
    pub fn fmm(x: Vec<f64>, y: Vec<f64>) -> CubicSpline {
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n < 3 {
            let t = (y[1] - y[0]) / (x[1] - x[0]).max(TINY);
            b[0] = t;
            b[1] = t;
            return CubicSpline { x, y, b, c, d };
        }
        let nm1 = n - 1;
        // Tridiagonal system: diagonal in b, off-diagonal in d, rhs in c.
        d[0] = (x[1] - x[0]).max(TINY);
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = (x[i + 1] - x[i]).max(TINY);
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        // End conditions: third derivatives at the ends matched to cubics through 4 points.
        b[0] = -d[0];
        b[nm1] = -d[n - 2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d1 = (x[3] - x[1]).max(TINY);
            let d2 = (x[2] - x[0]).max(TINY);
            let d3 = (x[nm1] - x[n - 3]).max(TINY);
            let d4 = (x[n - 2] - x[n - 4]).max(TINY);
            c[0] = c[2] / d1 - c[1] / d2;
            c[nm1] = c[n - 2] / d3 - c[n - 3] / d4;
            c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]).max(TINY);
            c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4]).max(TINY);
        }
        // Forward elimination.
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        // Back substitution.
        c[nm1] /= b[nm1];
        for j in 0..nm1 {
            let i = n - 2 - j;
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        // Polynomial coefficients.
        b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[n - 2];
        CubicSpline { x, y, b, c, d }
    }

    /// Value and derivatives; linear extrapolation outside the knots.
    pub fn eval(&self, x: f64) -> FnValue {
        let xs = &self.x;
        let n = xs.len();
        if x < xs[0] {
            if (xs[0] - x) <= END_EPS {
                return FnValue { value: self.y[0], d1: self.b[0], d2: 2.0 * self.c[0] };
            }
            return FnValue { value: self.y[0] + (x - xs[0]) * self.b[0], d1: self.b[0], d2: 0.0 };
        }
        if x > xs[n - 1] {
            if (x - xs[n - 1]) <= END_EPS {
                return FnValue { value: self.y[n - 1], d1: self.b[n - 1], d2: 2.0 * self.c[n - 1] };
            }
            return FnValue { value: self.y[n - 1] + (x - xs[n - 1]) * self.b[n - 1], d1: self.b[n - 1], d2: 0.0 };
        }
        let k = interval(xs, x);
        let dx = x - xs[k];
        FnValue {
            value: self.y[k] + dx * (self.b[k] + dx * (self.c[k] + dx * self.d[k])),
            d1: self.b[k] + dx * (2.0 * self.c[k] + 3.0 * dx * self.d[k]),
            d2: 2.0 * self.c[k] + 6.0 * dx * self.d[k],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn knot_errors() {
        let e = Function::piecewise_linear(vec![0.0, 1.0], vec![0.0]).unwrap_err();
        assert_eq!(e.to_string(), "2 x values but 1 y values");
        let e = Function::simm_spline(vec![0.0], vec![0.0]).unwrap_err();
        assert_eq!(e, FunctionError::TooFewPoints { min: 2, got: 1 });
        assert_eq!(e.to_string(), "needs at least 2 points, has 1");
        assert_eq!(Function::simm_spline(vec![1.0, 0.0], vec![0.0, 0.0]).unwrap_err(), FunctionError::NotAscending);
    }

    #[test]
    fn spline_interpolates_and_extrapolates_linearly() {
        let x = vec![0.0, 0.5, 1.2, 2.0, 3.0];
        let y = vec![0.0, 0.3, -0.2, 0.8, 1.0];
        let f = Function::simm_spline(x.clone(), y.clone()).unwrap();
        for (xi, yi) in x.iter().zip(&y) {
            assert!((f.eval(*xi).value - yi).abs() < 1e-12);
        }
        let e = f.eval(3.0);
        let o = f.eval(4.0);
        assert!((o.value - (e.value + e.d1)).abs() < 1e-12);
        assert_eq!(o.d2, 0.0);
    }

    #[test]
    fn spline_reproduces_a_cubic_exactly() {
        // FMM end conditions are exact for cubic data.
        let x: Vec<f64> = (0..7).map(|i| i as f64 * 0.4 - 1.0).collect();
        let y: Vec<f64> = x.iter().map(|t| 1.0 - 2.0 * t + 0.5 * t * t + 0.3 * t * t * t).collect();
        let f = Function::simm_spline(x, y).unwrap();
        for i in 0..50 {
            let t = -1.0 + i as f64 * 0.047;
            let v = f.eval(t);
            assert!((v.value - (1.0 - 2.0 * t + 0.5 * t * t + 0.3 * t * t * t)).abs() < 1e-12);
            assert!((v.d1 - (-2.0 + t + 0.9 * t * t)).abs() < 1e-11);
        }
    }

    #[test]
    fn polynomial_derivatives() {
        let f = Function::Polynomial(vec![2.0, -1.0, 3.0]); // 2x^2 - x + 3
        let v = f.eval(1.5);
        assert_eq!(v.value, 2.0 * 2.25 - 1.5 + 3.0);
        assert_eq!(v.d1, 4.0 * 1.5 - 1.0);
        assert_eq!(v.d2, 4.0);
    }
}
