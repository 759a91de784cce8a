//! Data splines as OpenSim fits them to motion data: `GCVSpline` with error
//! variance 0, i.e. Woltring's GCVSPL in mode 3 (Simbody
//! `SplineFitter::fitFromErrorVariance(degree, x, y, 0)`).
//!
//! With variance 0 the mode-3 criterion is the mean squared residual, so GCVSPL
//! drives its smoothing parameter down until it hits its lower clamp
//! (`p·el = 1e-15`). The result is, to rounding, the **natural interpolating
//! spline** of degree `2m − 1` (`m` = half order): derivatives `m … 2m − 2` vanish
//! at both end knots, and outside `[x_0, x_{n−1}]` the spline continues as the
//! polynomial of degree `m − 1` that matches value and derivatives at the end
//! knot (quadratic extrapolation for the quintic, linear for the cubic).
//!
//! "To rounding" is not good enough to match OpenSim to 1e-12: on real data a
//! directly solved interpolant and GCVSPL differ by up to ~2e-11 (relative) in
//! the third derivative, because GCVSPL's own fit carries that much rounding. This
//! module therefore re-implements the GCVSPL computation itself — the same natural
//! B-spline-like basis, the same divided-difference penalty matrix, the same banded
//! LDU solve, the same search for the smoothing parameter and the same evaluation
//! recursion, with the floating-point operations in the same order — so that it
//! reproduces OpenSim's numbers bit for bit where the compiler does the same.
//!
//! Reference: H. J. Woltring (1986), "A FORTRAN package for generalized,
//! cross-validatory spline smoothing and differentiation", Advances in
//! Engineering Software 8(2):104–113.

/// Largest half order supported (cubic: 2, quintic: 3).
const MAX_HALF_ORDER: usize = 3;
/// GCVSPL's clamp on the normalised smoothing parameter (`p·el`).
const P_EPS: f64 = 1e-15;
/// Iteration cap of the smoothing-parameter search (GCVSPL itself has none; in
/// exact mode 3 with variance 0 it needs about 50 fits).
const MAX_FITS: usize = 5000;

/// Why a data spline could not be fitted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// The abscissae and the values differ in length.
    #[error("spline data: {abscissae} abscissae but {values} values")]
    LengthMismatch {
        /// Number of abscissae.
        abscissae: usize,
        /// Number of values.
        values: usize,
    },
    /// Fewer points than the spline's order needs.
    #[error("a degree-{degree} data spline needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// Spline degree (5 or 3).
        degree: usize,
        /// Points needed.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// An abscissa is NaN or infinite.
    #[error("spline data: abscissa {index} is {value}")]
    NonFiniteAbscissa {
        /// 0-based index of the abscissa.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("spline data: value {index} (at {at}) is {value}")]
    NonFiniteValue {
        /// 0-based index of the value.
        index: usize,
        /// Its abscissa.
        at: f64,
        /// The value.
        value: f64,
    },
    /// The abscissae are not strictly increasing.
    #[error("spline data: abscissae must be strictly increasing, but x[{previous_index}] = {previous} >= x[{index}] = {value}", previous_index = .index - 1)]
    NotIncreasing {
        /// 0-based index of the first abscissa not above its predecessor.
        index: usize,
        /// The predecessor `x[index - 1]`.
        previous: f64,
        /// `x[index]`.
        value: f64,
    },
    /// The fit produced a non-finite coefficient.
    #[error("spline fit failed: coefficient {index} is not finite (ill-conditioned abscissae?)")]
    NonFiniteCoefficient {
        /// 0-based index of the coefficient.
        index: usize,
    },
    /// The smoothing-parameter search exceeded its trial budget.
    #[error("spline fit: smoothing-parameter search does not terminate")]
    NoTermination,
}

/// A [`SplineError`] of one column of a multi-column fit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("column {column}: {source}")]
pub struct ColumnSplineError {
    /// 0-based index of the failing column.
    pub column: usize,
    /// What is wrong with it.
    pub source: SplineError,
}

/// A natural interpolating spline fitted to data the way OpenSim's
/// `GCVSpline(degree, n, x, y, name, 0.0)` fits it.
///
/// The independent variable is usually time in seconds and the dependent one is
/// in the data's own unit; derivative `k` is then in unit/s^k.
#[derive(Clone, Debug, PartialEq)]
pub struct DataSpline {
    /// Half order `m` (degree `2m − 1`).
    m: usize,
    /// Knots (the data abscissae), strictly increasing.
    x: Vec<f64>,
    /// GCVSPL's spline coefficients, one per knot.
    c: Vec<f64>,
}

impl DataSpline {
    /// Fits the natural quintic interpolating spline (`GCVSpline` degree 5, error
    /// variance 0) through `(t[i], y[i])`. Needs at least 6 points, finite values
    /// and strictly increasing `t`.
    pub fn natural_quintic(t: &[f64], y: &[f64]) -> Result<Self, SplineError> {
        Self::fit(3, t, y)
    }

    /// Fits the natural cubic interpolating spline (`GCVSpline` degree 3, error
    /// variance 0; used by OpenSim for `ExternalForce` data) through
    /// `(t[i], y[i])`. Needs at least 4 points, finite values and strictly
    /// increasing `t`.
    pub fn natural_cubic(t: &[f64], y: &[f64]) -> Result<Self, SplineError> {
        Self::fit(2, t, y)
    }

    /// [`Self::natural_quintic`] of several columns sampled at the same `t`, bit-identical to
    /// fitting each alone but cheaper: GCVSPL's matrix `B + p·WE` depends only on the knots and
    /// on `p`, and every column follows the same sequence of trial `p` (halving down to the
    /// clamp), so each trial is factorised once and solved per column. A column whose search
    /// leaves that sequence (its criterion rises: rounding noise) is fitted on its own.
    /// The error names the failing column's index.
    pub fn natural_quintic_columns(t: &[f64], columns: &[&[f64]]) -> Result<Vec<Self>, ColumnSplineError> {
        Self::fit_columns(3, t, columns)
    }

    /// [`Self::natural_cubic`] of several columns sampled at the same `t` (OpenSim's
    /// `ExternalForce` data), bit-identical to fitting each alone; shares each trial's
    /// factorisation as [`Self::natural_quintic_columns`] does. The error names the failing
    /// column's index.
    pub fn natural_cubic_columns(t: &[f64], columns: &[&[f64]]) -> Result<Vec<Self>, ColumnSplineError> {
        Self::fit_columns(2, t, columns)
    }

    /// Degree of the spline (5 or 3).
    pub fn degree(&self) -> usize {
        2 * self.m - 1
    }

    /// The knots (data abscissae) the spline was fitted at.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// Value (`derivative = 0`) or `derivative`-th derivative at `t`, as
    /// OpenSim's `calcValue` / `calcDerivative` return it, including outside the
    /// knot range (natural polynomial continuation). Derivatives of order ≥ the
    /// degree + 1 are 0. A NaN `t` gives NaN. Allocation-free, O(log n).
    pub fn eval(&self, t: f64, derivative: usize) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        self.eval_in(self.interval(t), t, derivative)
    }

    /// The knot interval `l` of `t` (1-based: `x_l <= t < x_{l+1}`; 0 before the first knot,
    /// n at or after the last one), for [`Self::eval_in`]. Splines with the same knots share it.
    pub fn interval(&self, t: f64) -> usize {
        let n = self.x.len();
        if t < self.x[0] {
            0
        } else if t >= self.x[n - 1] {
            n
        } else {
            self.x.partition_point(|&v| v <= t)
        }
    }

    /// [`Self::eval`] with the interval `l = self.interval(t)` already found (e.g. once for
    /// several splines on the same knots); the same value bit for bit. `t` must not be NaN.
    #[inline]
    pub fn eval_in(&self, l: usize, t: f64, derivative: usize) -> f64 {
        match self.m {
            2 => self.eval_with::<2>(l, t, derivative),
            _ => self.eval_with::<3>(l, t, derivative),
        }
    }

    /// [`Self::eval_in`] for half order `M` known at compile time.
    #[inline(always)]
    fn eval_with<const M: usize>(&self, l: usize, t: f64, derivative: usize) -> f64 {
        let m = M;
        debug_assert_eq!(m, self.m);
        let n = self.x.len();
        let m2 = 2 * m;
        if derivative >= m2 {
            return 0.0;
        }
        let x = |i: usize| self.x[i - 1]; // 1-based knots
        let c = |i: usize| self.c[i - 1]; // 1-based coefficients

        let ider = derivative;
        let k = m2 - ider; // order of the polynomial piece still to evaluate
                           // Working vector q[1..=2m] (index 0 unused).
        let mut q = [0.0f64; 2 * MAX_HALF_ORDER + 1];

        // The 2m coefficients that influence interval l (zero outside 1..=n).
        for j in (l + 1)..=(l + m2) {
            q[j - l] = if j > m && j <= n + m { c(j - m) } else { 0.0 };
        }

        // Differentiate: repeated divided differences of the coefficients.
        if ider > 0 {
            // jl and ml may become negative; work in isize.
            let mut jl = (l + 1) as isize - m2 as isize;
            let ml = m2 as isize - l as isize;
            let mut ii = n as isize - m2 as isize;
            for i in 1..=ider as isize {
                jl += 1;
                ii += 1;
                let j1 = jl.max(1);
                let j2 = (l as isize).min(ii);
                let mi = m2 as isize - i;
                let mut j = j2;
                while j >= j1 {
                    let jm = (ml + j) as usize;
                    q[jm] = (q[jm] - q[jm - 1]) / (x((j + mi) as usize) - x(j as usize));
                    j -= 1;
                }
                if jl >= 1 {
                    continue;
                }
                // Left of the data the differences continue with alternating sign.
                let mut j = ml;
                while j > i {
                    q[j as usize] = -q[(j - 1) as usize];
                    j -= 1;
                }
            }
            for j in 1..=k {
                q[j] = q[j + ider];
            }
        }

        // Evaluate the remaining order-k piece at t (de Boor-like recursion on the
        // natural basis).
        let nk = n as isize - k as isize;
        let lk1 = l as isize - k as isize + 1;
        for i in 1..k as isize {
            let nki = nk + i;
            let ki = k as isize - i;
            let mut ir = k;
            let mut jj = l as isize;
            let mut j = nki + 1;
            while j <= l as isize {
                q[ir] = q[ir - 1] + (t - x(jj as usize)) * q[ir];
                jj -= 1;
                ir -= 1;
                j += 1;
            }
            let lk1i = lk1 + i;
            let j1 = lk1i.max(1);
            let j2 = (l as isize).min(nki);
            let mut j = j1;
            while j <= j2 {
                let xjki = x((jj + ki) as usize);
                let z = q[ir];
                q[ir] = z + (xjki - t) * (q[ir - 1] - z) / (xjki - x(jj as usize));
                ir -= 1;
                jj -= 1;
                j += 1;
            }
            if lk1i <= 0 {
                let mut jj = ki;
                for _ in 0..(1 - lk1i) {
                    q[ir] += (x(jj as usize) - t) * q[ir - 1];
                    jj -= 1;
                    ir -= 1;
                }
            }
        }

        let mut z = q[k];
        if ider > 0 {
            for j in k..m2 {
                z *= j as f64;
            }
        }
        z
    }

    /// GCVSPL on several columns with a shared factorisation (see [`Self::natural_quintic_columns`]).
    fn fit_columns(m: usize, t: &[f64], columns: &[&[f64]]) -> Result<Vec<Self>, ColumnSplineError> {
        let k = columns.len();
        if k < 2 {
            return columns.iter().enumerate().map(|(j, y)| Self::fit(m, t, y).map_err(|source| ColumnSplineError { column: j, source })).collect();
        }
        // The single-column checks (lengths, finiteness, increasing t), with its messages.
        for (j, y) in columns.iter().enumerate() {
            if y.len() != t.len() || t.len() < 2 * m || t.iter().chain(y.iter()).any(|v| !v.is_finite()) || (1..t.len()).any(|i| t[i - 1] >= t[i]) {
                if let Err(source) = Self::fit(m, t, y) {
                    return Err(ColumnSplineError { column: j, source });
                }
            }
        }
        let n = t.len();
        let mut fitter = Fitter::new(m, t);
        let mut coef = vec![vec![0.0; n]; k];
        let mut gf2 = vec![0.0; k];
        // Per column: where its search left the shared halving sequence, (r1, r2, gf2).
        let mut left: Vec<Option<(f64, f64, f64)>> = vec![None; k];
        let mut fits = 0usize;
        let mut r1 = 1.0 / fitter.el;
        let mut r2 = r1 * 2.0;
        let err = |source| ColumnSplineError { column: 0, source };
        fitter.counted_factor(r2, &mut fits).map_err(err)?;
        for j in 0..k {
            gf2[j] = fitter.solve(columns[j], &mut coef[j]);
        }
        loop {
            let p_used = fitter.counted_factor(r1, &mut fits).map_err(err)?;
            let mut on = 0;
            for j in 0..k {
                if left[j].is_some() {
                    continue;
                }
                let gf1 = fitter.solve(columns[j], &mut coef[j]);
                if gf1 > gf2[j] {
                    left[j] = Some((r1, r2, gf2[j]));
                } else {
                    gf2[j] = gf1;
                    on += 1;
                }
            }
            if p_used <= 0.0 || on == 0 {
                break;
            }
            r2 = r1;
            r1 /= 2.0;
        }
        // The final fits: at the clamped parameter for the columns that stayed on the shared
        // sequence (one factorisation), after their own search for the others.
        let final_shared = r1;
        fitter.counted_factor(final_shared, &mut fits).map_err(err)?;
        for j in 0..k {
            if left[j].is_none() {
                fitter.solve(columns[j], &mut coef[j]);
            }
        }
        for j in 0..k {
            if let Some((a, b, g)) = left[j] {
                let mut own = fits;
                let p = fitter.finish_search(columns[j], &mut coef[j], a, b, g, &mut own).map_err(|source| ColumnSplineError { column: j, source })?;
                fitter.trial(p, columns[j], &mut coef[j], &mut own).map_err(|source| ColumnSplineError { column: j, source })?;
            }
        }
        let mut out = Vec::with_capacity(k);
        for (j, c) in coef.into_iter().enumerate() {
            if let Some(i) = c.iter().position(|v| !v.is_finite()) {
                return Err(ColumnSplineError { column: j, source: SplineError::NonFiniteCoefficient { index: i } });
            }
            out.push(DataSpline { m, x: t.to_vec(), c });
        }
        Ok(out)
    }

    /// GCVSPL, mode 3 with error variance 0, unit weights, one data column.
    fn fit(m: usize, t: &[f64], y: &[f64]) -> Result<Self, SplineError> {
        debug_assert!((2..=MAX_HALF_ORDER).contains(&m));
        let n = t.len();
        if y.len() != n {
            return Err(SplineError::LengthMismatch { abscissae: n, values: y.len() });
        }
        if n < 2 * m {
            return Err(SplineError::TooFewPoints { degree: 2 * m - 1, needed: 2 * m, got: n });
        }
        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
            return Err(SplineError::NonFiniteAbscissa { index: i, value: t[i] });
        }
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(SplineError::NonFiniteValue { index: i, at: t[i], value: y[i] });
        }
        if let Some(i) = (1..n).find(|&i| t[i - 1] >= t[i]) {
            return Err(SplineError::NotIncreasing { index: i, previous: t[i - 1], value: t[i] });
        }

        let mut fitter = Fitter::new(m, t);
        let mut fits = 0usize;
        let mut c = vec![0.0; n];
        // Start at p·el = 1 and search as GCVSPL does; with variance 0 this nearly
        // always halves p until the lower clamp (stat p = 0) is reached.
        let mut r1 = 1.0 / fitter.el;
        let mut r2 = r1 * 2.0;
        let mut gf2 = fitter.trial(r2, y, &mut c, &mut fits)?.0;
        let final_p = loop {
            let (gf1, p_used) = fitter.trial(r1, y, &mut c, &mut fits)?;
            if gf1 > gf2 {
                break fitter.finish_search(y, &mut c, r1, r2, gf2, &mut fits)?;
            }
            if p_used <= 0.0 {
                break r1;
            }
            r2 = r1;
            gf2 = gf1;
            r1 /= 2.0;
        };
        fitter.trial(final_p, y, &mut c, &mut fits)?;
        fitter.c = c;
        if let Some(i) = fitter.c.iter().position(|v| !v.is_finite()) {
            return Err(SplineError::NonFiniteCoefficient { index: i });
        }
        Ok(DataSpline { m, x: t.to_vec(), c: fitter.c })
    }
}

/// A band matrix `A(l, i)`, `l ∈ -h..=h`, `i ∈ 1..=n`, stored column by column.
struct Band {
    h: usize,
    data: Vec<f64>,
}

impl Band {
    fn new(h: usize, n: usize) -> Self {
        Band { h, data: vec![0.0; (2 * h + 1) * n] }
    }
    #[inline]
    fn idx(&self, l: isize, i: usize) -> usize {
        (l + self.h as isize) as usize + (i - 1) * (2 * self.h + 1)
    }
    #[inline]
    fn get(&self, l: isize, i: usize) -> f64 {
        self.data[self.idx(l, i)]
    }
    #[inline]
    fn set(&mut self, l: isize, i: usize, v: f64) {
        let k = self.idx(l, i);
        self.data[k] = v;
    }
}

/// The state of one GCVSPL fit: basis matrix B, penalty matrix WE, their
/// normalisation, and the workspace of the smoothing-parameter trials.
struct Fitter {
    m: usize,
    /// Basis values at the knots, half-bandwidth m − 1.
    b: Band,
    /// Weighted divided-difference (penalty) matrix, half-bandwidth m.
    we: Band,
    /// `B + p·WE`, factorised in place on every trial.
    bwe: Band,
    /// Normalisation of p (mean |WE| / mean |B|).
    el: f64,
    /// Coefficients of the latest trial.
    c: Vec<f64>,
}

impl Fitter {
    fn new(m: usize, x: &[f64]) -> Self {
        let n = x.len();
        let mut b = Band::new(m - 1, n);
        let bl = basis(m, x, &mut b);
        let mut we = Band::new(m, n);
        let el = penalty(m, x, &mut we);
        Fitter { m, b, we, bwe: Band::new(m, n), el: el / bl, c: vec![0.0; n] }
    }

    /// Forms and factorises `B + p·WE` (it does not depend on the data column); returns the
    /// parameter as GCVSPL reports it.
    fn factor(&mut self, p: f64) -> f64 {
        let m = self.m as isize;
        let n = self.c.len();
        let mut dp = p;
        let mut p_used = p;
        let pel = p * self.el;
        if pel < P_EPS {
            dp = P_EPS / self.el;
            p_used = 0.0;
        }
        if pel * P_EPS > 1.0 {
            dp = 1.0 / (self.el * P_EPS);
            p_used = dp;
        }
        // (flat band indices: entry (l, i) of a band with half-width h is at (i - 1)(2h + 1) + h + l)
        let (hb, hw) = (self.b.h, self.we.h);
        let (wb, ww) = (2 * hb + 1, 2 * hw + 1);
        let (b, we, bwe) = (&self.b.data, &self.we.data, &mut self.bwe.data);
        match (m, hb, hw) {
            (2, 1, 2) => form_interior::<2, 3, 5>(b, we, bwe, dp, n),
            (3, 2, 3) => form_interior::<3, 5, 7>(b, we, bwe, dp, n),
            _ => {}
        }
        let interior = |i: usize| matches!((m, hb, hw), (2, 1, 2) | (3, 2, 3)) && i > m as usize && i + (m as usize) <= n;
        for i in 1..n + 1 {
            if interior(i) {
                continue;
            }
            let km = -(m.min(i as isize - 1));
            let kp = m.min((n - i) as isize);
            let rb = ((i - 1) * wb + hb) as isize;
            let rw = ((i - 1) * ww + hw) as isize;
            for l in km..kp + 1 {
                let wv = we[(rw + l) as usize];
                bwe[(rw + l) as usize] = if l.abs() == m { dp * wv } else { b[(rb + l) as usize] + dp * wv };
            }
        }
        band_ldu(&mut self.bwe, self.m, n);
        p_used
    }

    /// One counted trial at `p` for data `y` (coefficients into `c`): (criterion, reported p).
    fn trial(&mut self, p: f64, y: &[f64], c: &mut [f64], fits: &mut usize) -> Result<(f64, f64), SplineError> {
        let p_used = self.counted_factor(p, fits)?;
        Ok((self.solve(y, c), p_used))
    }

    /// [`Self::factor`], counted against GCVSPL's trial budget.
    fn counted_factor(&mut self, p: f64, fits: &mut usize) -> Result<f64, SplineError> {
        *fits += 1;
        if *fits > MAX_FITS {
            return Err(SplineError::NoTermination);
        }
        Ok(self.factor(p))
    }

    /// GCVSPL's search after the criterion rose when p was halved from `r2` to `r1` (`gf2`
    /// the criterion at `r2`; only reached through rounding noise in practice): bracket
    /// upwards, then golden section. Returns the final p.
    fn finish_search(&mut self, y: &[f64], c: &mut [f64], mut r1: f64, r2: f64, mut gf2: f64, fits: &mut usize) -> Result<f64, SplineError> {
        let golden = 1.618033983f64;
        let mut r3 = r2 * 2.0;
        let mut gf3;
        loop {
            let (g, p_used) = self.trial(r3, y, c, fits)?;
            gf3 = g;
            if gf3 > gf2 {
                break;
            }
            // GCVSPL's upper limit of the reported p (the double nearest 999999999999999.88).
            if p_used >= 999_999_999_999_999.9 {
                return Ok(r1);
            }
            gf2 = gf3;
            r3 *= 2.0;
        }
        let mut r2 = r3;
        let mut alpha = (r2 - r1) / golden;
        let mut r4 = r1 + alpha;
        r3 = r2 - alpha;
        gf3 = self.trial(r3, y, c, fits)?.0;
        let mut gf4 = self.trial(r4, y, c, fits)?.0;
        loop {
            if gf3 <= gf4 {
                r2 = r4;
                let err = (r2 - r1) / (r1 + r2);
                if err * err + 1.0 == 1.0 || err <= 1e-6 {
                    break;
                }
                r4 = r3;
                gf4 = gf3;
                alpha /= golden;
                r3 = r2 - alpha;
                gf3 = self.trial(r3, y, c, fits)?.0;
            } else {
                r1 = r3;
                let err = (r2 - r1) / (r1 + r2);
                if err * err + 1.0 == 1.0 || err <= 1e-6 {
                    break;
                }
                r3 = r4;
                gf3 = gf4;
                alpha /= golden;
                r4 = r1 + alpha;
                gf4 = self.trial(r4, y, c, fits)?.0;
            }
        }
        Ok((r1 + r2) / 2.0)
    }

    /// With the current factorisation: the coefficients `c` for data `y` and the criterion.
    fn solve(&self, y: &[f64], c: &mut [f64]) -> f64 {
        match (self.m, self.bwe.h, self.b.h) {
            (2, 2, 1) => return self.solve_with::<2, 5, 3>(y, c),
            (3, 3, 2) => return self.solve_with::<3, 7, 5>(y, c),
            _ => {}
        }
        let n = y.len();
        band_solve(&self.bwe, y, c, self.m, n);
        // (GCVSPL also computes the trace of the influence matrix here; with error
        // variance 0 it is multiplied by 0 in the criterion and is not needed.)
        self.residual(y, c, 1, n) / n as f64
    }

    /// [`Self::solve`] with the half order `M` known at compile time (`W = 2M + 1` the width
    /// of `B + p·WE`, `WB = 2M - 1` that of B): the interior rows, whose loops run full
    /// length, index fixed-size windows; the first and last rows take the general loops. The
    /// same operations in the same order as [`band_solve`] and the general residual loop.
    fn solve_with<const M: usize, const W: usize, const WB: usize>(&self, y: &[f64], c: &mut [f64]) -> f64 {
        let n = y.len();
        if n < 2 * M + 2 {
            let m = self.m;
            band_solve(&self.bwe, y, c, m, n);
            return self.residual(y, c, 1, n) / n as f64;
        }
        let h = M;
        let d = &self.bwe.data;
        // Forward substitution (unit lower factor).
        c[0] = y[0];
        for i in 2..M + 1 {
            let mi = i - 1;
            let start = (i - 1) * W + h - mi;
            let mut v = y[i - 1];
            for l in 1..mi + 1 {
                v -= d[start + mi - l] * c[i - 1 - l];
            }
            c[i - 1] = v;
        }
        for i in M + 1..n + 1 {
            let start = (i - 1) * W + h - M;
            let lower: &[f64; M] = d[start..start + M].try_into().expect("band row");
            let prev: &[f64; M] = c[i - 1 - M..i - 1].try_into().expect("previous coefficients");
            let mut v = y[i - 1];
            for l in 1..M + 1 {
                v -= lower[M - l] * prev[M - l];
            }
            c[i - 1] = v;
        }
        // Back substitution (the upper factor D·U).
        c[n - 1] /= d[(n - 1) * W + h];
        for i in (n - M + 1..n).rev() {
            let row = (i - 1) * W + h;
            let mi = n - i;
            let mut v = c[i - 1];
            for l in 1..mi + 1 {
                v -= d[row + l] * c[i - 1 + l];
            }
            c[i - 1] = v / d[row];
        }
        for i in (1..n - M + 1).rev() {
            let row = (i - 1) * W + h;
            let upper: &[f64; M] = d[row + 1..row + 1 + M].try_into().expect("band row");
            let next: &[f64; M] = c[i..i + M].try_into().expect("next coefficients");
            let mut v = c[i - 1];
            for l in 1..M + 1 {
                v -= upper[l - 1] * next[l - 1];
            }
            c[i - 1] = v / d[row];
        }
        // The criterion: mean squared residual of B·c against y, summed in row order.
        let hb = M - 1;
        let b = &self.b.data;
        let mut esn = self.residual(y, c, 1, M - 1);
        for i in M..n - M + 2 {
            let rb = (i - 1) * WB;
            let row: &[f64; WB] = b[rb..rb + WB].try_into().expect("basis row");
            let ci: &[f64; WB] = c[i - 1 - hb..i + hb].try_into().expect("coefficients");
            let mut dt = -y[i - 1];
            for k in 0..WB {
                dt += row[k] * ci[k];
            }
            esn += dt * dt;
        }
        esn = self.residual_from(esn, y, c, n - M + 2, n);
        esn / n as f64
    }

    /// Sum of squared residuals `(B·c − y)_i` for rows `first..=last` (1-based), from 0.
    fn residual(&self, y: &[f64], c: &[f64], first: usize, last: usize) -> f64 {
        self.residual_from(0.0, y, c, first, last)
    }

    /// [`Self::residual`] added to `esn` row by row.
    fn residual_from(&self, mut esn: f64, y: &[f64], c: &[f64], first: usize, last: usize) -> f64 {
        let m = self.m as isize;
        let n = y.len();
        let hb = self.b.h;
        let wb = 2 * hb + 1;
        let b = &self.b.data;
        for i in first..last + 1 {
            let mut dt = -y[i - 1];
            let km = -((m - 1).min(i as isize - 1));
            let kp = (m - 1).min((n - i) as isize);
            let rb = ((i - 1) * wb + hb) as isize;
            for l in km..kp + 1 {
                dt += b[(rb + l) as usize] * c[(i as isize + l - 1) as usize];
            }
            esn += dt * dt;
        }
        esn
    }
}

/// The interior rows `i ∈ M+1 ..= n−M` of `B + dp·WE` (all 2M+1 entries in the band) with the
/// widths known at compile time (`WB = 2M − 1` of B, `W = 2M + 1` of WE): the same
/// expressions as [`Fitter::factor`]'s general loop, which fills the other rows.
fn form_interior<const M: usize, const WB: usize, const W: usize>(b: &[f64], we: &[f64], bwe: &mut [f64], dp: f64, n: usize) {
    for i in M + 1..n.saturating_sub(M) + 1 {
        let rw = (i - 1) * W;
        let rb = (i - 1) * WB;
        let wrow: &[f64; W] = we[rw..rw + W].try_into().expect("penalty row");
        let brow: &[f64; WB] = b[rb..rb + WB].try_into().expect("basis row");
        let out: &mut [f64; W] = (&mut bwe[rw..rw + W]).try_into().expect("band row");
        out[0] = dp * wrow[0];
        for k in 1..W - 1 {
            out[k] = brow[k - 1] + dp * wrow[k];
        }
        out[W - 1] = dp * wrow[W - 1];
    }
}

/// Values of GCVSPL's natural-spline basis at the knots (band B, half-bandwidth
/// m − 1); returns the mean absolute band entry.
fn basis(m: usize, xs: &[f64], b: &mut Band) -> f64 {
    let n = xs.len();
    let x = |i: usize| xs[i - 1];
    let mm1 = m as isize - 1;
    let m2 = 2 * m;
    // q(j), j ∈ 1−m..=m, stored at j + m − 1.
    let mut qbuf = [0.0f64; 2 * MAX_HALF_ORDER];
    let qi = |j: isize| (j + mm1) as usize;
    for l in 1..=n {
        qbuf.iter_mut().for_each(|v| *v = 0.0);
        qbuf[qi(mm1)] = 1.0;
        if l != 1 && l != n {
            qbuf[qi(mm1)] = 1.0 / (x(l + 1) - x(l - 1));
        }
        let arg = x(l);
        for i in 3..=m2 {
            let mut ir = m as isize + 1 - i as isize;
            let mut v = qbuf[qi(ir)];
            if l < i {
                for j in (l + 1)..=i {
                    let u = v;
                    v = qbuf[qi(ir + 1)];
                    qbuf[qi(ir)] = u + (x(j) - arg) * v;
                    ir += 1;
                }
            }
            let j1 = (l as isize - i as isize + 1).max(1);
            let j2 = (l as isize - 1).min(n as isize - i as isize);
            if j1 <= j2 {
                for j in j1 as usize..=j2 as usize {
                    let u = v;
                    v = qbuf[qi(ir + 1)];
                    qbuf[qi(ir)] = if i < m2 {
                        let yv = x(i + j);
                        u + (v - u) * (yv - arg) / (yv - x(j))
                    } else {
                        (arg - x(j)) * u + (x(i + j) - arg) * v
                    };
                    ir += 1;
                }
            }
            let nmip1 = n as isize - i as isize + 1;
            if nmip1 < l as isize {
                for j in nmip1 as usize..l {
                    let u = v;
                    v = qbuf[qi(ir + 1)];
                    qbuf[qi(ir)] = (arg - x(j)) * u + v;
                    ir += 1;
                }
            }
        }
        for j in -mm1..=mm1 {
            b.set(j, l, qbuf[qi(j)]);
        }
    }
    for i in 1..=(mm1 as usize) {
        for k in i..=(mm1 as usize) {
            b.set(-(k as isize), i, 0.0);
            b.set(k as isize, n + 1 - i, 0.0);
        }
    }
    let mut bl = 0.0;
    for i in 1..=n {
        for k in -mm1..=mm1 {
            bl += b.get(k, i).abs();
        }
    }
    bl / n as f64
}

/// GCVSPL's penalty matrix WE (m-th divided differences, scaled; band of
/// half-bandwidth m, unit weights); returns its mean absolute band entry.
fn penalty(m: usize, xs: &[f64], we: &mut Band) -> f64 {
    let n = xs.len();
    let x = |i: usize| xs[i - 1];
    let m2 = 2 * m;
    let m2p1 = m2 + 1;
    let nm = n as isize - m as isize;
    // Signed factorial-like scale factor.
    let mut f1 = -1.0f64;
    if m != 1 {
        for i in 2..=m {
            f1 = -f1 * i as f64;
        }
        for i in (m + 1)..m2 {
            f1 *= i as f64;
        }
    }
    // The band is filled along its anti-diagonals through the flat storage
    // (0-based position jj − 1 of GCVSPL's 1-based `jj`).
    let w = &mut we.data;
    let mut i1 = 1usize;
    let mut i2 = m;
    let mut jm = m + 1;
    for j in 1..=n {
        let mut inc = m2p1;
        let f;
        if j as isize > nm {
            f1 = -f1;
            f = f1;
        } else if j < m + 1 {
            inc = 1;
            f = f1;
        } else {
            f = f1 * (x(j + m) - x(j - m));
        }
        if j > m + 1 {
            i1 += 1;
        }
        if i2 < n {
            i2 += 1;
        }
        let mut jj = jm;
        let mut ff = f;
        let yv = x(i1);
        for i in (i1 + 1)..=i2 {
            ff /= yv - x(i);
        }
        w[jj - 1] = ff;
        jj += m2;
        if i1 + 1 < i2 {
            for l in (i1 + 1)..i2 {
                let mut ff = f;
                let yv = x(l);
                for i in i1..l {
                    ff /= yv - x(i);
                }
                for i in (l + 1)..=i2 {
                    ff /= yv - x(i);
                }
                w[jj - 1] = ff;
                jj += m2;
            }
        }
        let mut ff = f;
        let yv = x(i2);
        for i in i1..i2 {
            ff /= yv - x(i);
        }
        w[jj - 1] = ff;
        jm += inc;
    }
    // Clear the corners outside the matrix.
    let n2m = m2p1 * n + 1;
    let mut kl = 1usize;
    for i in 1..=m {
        let ku = kl + m - i;
        for k in kl..=ku {
            w[k - 1] = 0.0;
            w[n2m - k - 1] = 0.0;
        }
        kl += m2p1;
    }
    // Unit weights: the division by the weight leaves the values unchanged.
    let mut el = 0.0;
    for v in w.iter() {
        el += v.abs();
    }
    el / n as f64
}

/// In-place LDU factorisation of a band matrix (half-bandwidth m) without
/// pivoting: afterwards the diagonal holds D, the upper band D·U and the lower band
/// L (unit diagonal).
fn band_ldu(e: &mut Band, m: usize, n: usize) {
    match (m, e.h) {
        (3, 3) => band_ldu_with::<3, 7, 49>(e, n),
        (2, 2) => band_ldu_with::<2, 5, 25>(e, n),
        _ => band_ldu_rows(e, m, 1, n, n),
    }
}

/// [`band_ldu`] with the half-bandwidth `M` known at compile time (`W = 2M + 1`, `N = W * W`):
/// the interior rows, whose loops all run full length, work on a fixed-size window of the band
/// (rows i - M ..= i + M); the first and last M rows take the general path. Same operations in
/// the same order as the general loop.
fn band_ldu_with<const M: usize, const W: usize, const N: usize>(e: &mut Band, n: usize) {
    if n < 2 * M + 2 {
        return band_ldu_rows(e, M, 1, n, n);
    }
    band_ldu_rows(e, M, 1, M, n);
    let h = M;
    for i in M + 1..n - M + 1 {
        let start = (i - 1 - M) * W;
        let win: &mut [f64; N] = (&mut e.data[start..start + N]).try_into().expect("band window");
        let row = M * W + h;
        let mut di = win[row];
        for k in 1..M + 1 {
            di -= win[row - k] * win[(M - k) * W + h + k];
        }
        win[row] = di;
        for l in 1..M + 1 {
            let rowl = (M + l) * W + h;
            let mut dl = win[rowl - l];
            if M - l >= 1 {
                let mut du = win[row + l];
                for k in 1..M - l + 1 {
                    let up = (M - k) * W + h;
                    du -= win[row - k] * win[up + l + k];
                    dl -= win[rowl - l - k] * win[up + k];
                }
                win[row + l] = du;
            }
            win[rowl - l] = dl / di;
        }
    }
    band_ldu_rows(e, M, n - M + 1, n, n);
}

/// GCVSPL's LDU for rows `first..=last` of an n-row band (rows before `first` already done);
/// entry (l, i) at (i - 1) w + h + l.
fn band_ldu_rows(e: &mut Band, m: usize, first: usize, last: usize, n: usize) {
    let h = e.h;
    let w = 2 * h + 1;
    let d = &mut e.data;
    for i in first..last + 1 {
        let row = (i - 1) * w + h;
        let mut di = d[row];
        let mi = m.min(i - 1);
        if mi >= 1 {
            for k in 1..mi + 1 {
                di -= d[row - k] * d[(i - 1 - k) * w + h + k];
            }
            d[row] = di;
        }
        let lm = m.min(n - i);
        for l in 1..lm + 1 {
            let rowl = (i - 1 + l) * w + h;
            let mut dl = d[rowl - l];
            let km = (m - l).min(i - 1);
            if km >= 1 {
                let mut du = d[row + l];
                for k in 1..km + 1 {
                    let up = (i - 1 - k) * w + h;
                    du -= d[row - k] * d[up + l + k];
                    dl -= d[rowl - l - k] * d[up + k];
                }
                d[row + l] = du;
            }
            d[rowl - l] = dl / di;
        }
    }
}

/// Solves `L·(D·U)·c = y` with the factors from [`band_ldu`].
fn band_solve(e: &Band, y: &[f64], c: &mut [f64], m: usize, n: usize) {
    let h = e.h;
    let w = 2 * h + 1;
    let d = &e.data;
    c[0] = y[0];
    for i in 2..n + 1 {
        let mi = m.min(i - 1);
        let start = (i - 1) * w + h - mi;
        let lower = &d[start..start + mi];
        let prev = &c[i - 1 - mi..i - 1];
        let mut v = y[i - 1];
        // l = 1..=mi: lower[mi - l] * c[i - 1 - l] = lower[mi - l] * prev[mi - l]
        for l in 1..mi + 1 {
            v -= lower[mi - l] * prev[mi - l];
        }
        c[i - 1] = v;
    }
    c[n - 1] /= d[(n - 1) * w + h];
    for i in (1..n).rev() {
        let row = (i - 1) * w + h;
        let mi = m.min(n - i);
        let upper = &d[row + 1..row + 1 + mi];
        let mut v = c[i - 1];
        let next = &c[i..i + mi];
        for l in 1..mi + 1 {
            v -= upper[l - 1] * next[l - 1];
        }
        c[i - 1] = v / d[row];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_index_and_values() {
        let e = DataSpline::natural_quintic(&[0.0, 0.1, 0.3, 0.2, 0.4, 0.5], &[0.0; 6]).unwrap_err();
        assert_eq!(e, SplineError::NotIncreasing { index: 3, previous: 0.3, value: 0.2 });
        assert_eq!(e.to_string(), "spline data: abscissae must be strictly increasing, but x[2] = 0.3 >= x[3] = 0.2");
        let e = DataSpline::natural_cubic(&[0.0, 1.0, 2.0], &[0.0; 3]).unwrap_err();
        assert_eq!(e.to_string(), "a degree-3 data spline needs at least 4 points, got 3");
        let e = DataSpline::natural_cubic(&[0.0, 1.0, 2.0, 3.0], &[0.0, f64::NAN, 0.0, 0.0]).unwrap_err();
        assert_eq!(e.to_string(), "spline data: value 1 (at 1) is NaN");
    }

    /// The shared-factorisation fit of several columns is bit-identical to fitting each alone,
    /// on smooth, noisy, tiny, large and nearly constant columns.
    #[test]
    fn columns_fit_is_bit_identical_to_single_fits() {
        let n = 241;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.008333 + 1e-9 * ((i * 7919) % 13) as f64).collect();
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut noise = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let cols: Vec<Vec<f64>> = vec![
            t.iter().map(|x| (2.0 * x).sin()).collect(),
            t.iter().map(|x| 1e3 * (7.0 * x).cos() + 3.0).collect(),
            t.iter().map(|_| noise()).collect(),
            t.iter().map(|x| 1e-9 * x * x).collect(),
            t.iter().map(|x| 0.5 + 1e-14 * x).collect(),
            t.iter().map(|x| if *x < 1.0 { 0.0 } else { 1.0 }).collect(),
        ];
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let many = DataSpline::natural_quintic_columns(&t, &refs).unwrap();
        for (j, c) in cols.iter().enumerate() {
            let one = DataSpline::natural_quintic(&t, c).unwrap();
            assert!(one == many[j], "column {j} differs");
        }
        let many = DataSpline::natural_cubic_columns(&t, &refs).unwrap();
        for (j, c) in cols.iter().enumerate() {
            let one = DataSpline::natural_cubic(&t, c).unwrap();
            assert!(one == many[j], "cubic column {j} differs");
        }
        // Errors name the column.
        let mut bad = cols.clone();
        bad[3][10] = f64::NAN;
        let refs: Vec<&[f64]> = bad.iter().map(|c| c.as_slice()).collect();
        let e = DataSpline::natural_quintic_columns(&t, &refs).unwrap_err();
        assert_eq!(e.column, 3);
        assert!(e.source.to_string().contains("value 10"), "{}", e.source);
    }

    fn data(n: usize) -> (Vec<f64>, Vec<f64>) {
        // Slightly uneven abscissae, like printed times.
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.1 + if i % 3 == 1 { 1e-9 } else { 0.0 }).collect();
        let y: Vec<f64> = t.iter().map(|&v| (2.0 * v).sin() + 0.3 * v * v).collect();
        (t, y)
    }

    #[test]
    fn quintic_interpolates_and_is_natural() {
        let (t, y) = data(25);
        let s = DataSpline::natural_quintic(&t, &y).unwrap();
        assert_eq!(s.degree(), 5);
        for (ti, yi) in t.iter().zip(&y) {
            assert!((s.eval(*ti, 0) - yi).abs() < 1e-13, "{} {}", s.eval(*ti, 0), yi);
        }
        // Third derivative vanishes at the ends; beyond, the continuation is quadratic.
        let (a, b) = (t[0], t[t.len() - 1]);
        let scale = s.eval(a + 0.5, 3).abs().max(1.0);
        assert!(s.eval(a, 3).abs() < 1e-8 * scale);
        assert!(s.eval(b - 1e-12, 3).abs() < 1e-6 * scale);
        assert_eq!(s.eval(b + 0.3, 3), 0.0);
        let (v, d1, d2) = (s.eval(b, 0), s.eval(b, 1), s.eval(b, 2));
        let h = 0.05;
        let ext = v + h * d1 + 0.5 * h * h * d2;
        assert!((s.eval(b + h, 0) - ext).abs() < 1e-12);
        // Derivative consistency with finite differences inside.
        let tm = 1.234;
        let fd = (s.eval(tm + 1e-6, 0) - s.eval(tm - 1e-6, 0)) / 2e-6;
        assert!((fd - s.eval(tm, 1)).abs() < 1e-7);
        assert_eq!(s.eval(tm, 6), 0.0);
        assert!(s.eval(f64::NAN, 0).is_nan());
    }

    #[test]
    fn cubic_is_natural_with_linear_extrapolation() {
        let (t, y) = data(12);
        let s = DataSpline::natural_cubic(&t, &y).unwrap();
        assert_eq!(s.degree(), 3);
        for (ti, yi) in t.iter().zip(&y) {
            assert!((s.eval(*ti, 0) - yi).abs() < 1e-13);
        }
        assert!(s.eval(t[0], 2).abs() < 1e-9);
        assert_eq!(s.eval(t[0] - 1.0, 2), 0.0);
        let d1 = s.eval(t[0], 1);
        assert!((s.eval(t[0] - 0.2, 0) - (y[0] - 0.2 * d1)).abs() < 1e-12);
    }

    #[test]
    fn reproduces_polynomials_of_low_degree() {
        // A natural quintic reproduces any quadratic exactly (up to rounding).
        let t: Vec<f64> = (0..10).map(|i| (i as f64).powf(1.3)).collect();
        let y: Vec<f64> = t.iter().map(|&v| 1.0 - 2.0 * v + 0.5 * v * v).collect();
        let s = DataSpline::natural_quintic(&t, &y).unwrap();
        for &tt in &[0.3, 2.2, 7.7, 15.0, -1.0] {
            let exact = 1.0 - 2.0 * tt + 0.5 * tt * tt;
            assert!((s.eval(tt, 0) - exact).abs() < 1e-10, "{tt}");
            assert!((s.eval(tt, 1) - (-2.0 + tt)).abs() < 1e-9, "{tt}");
            assert!((s.eval(tt, 2) - 1.0).abs() < 1e-8, "{tt}");
        }
    }

    #[test]
    fn rejects_bad_input() {
        let (t, y) = data(8);
        assert!(DataSpline::natural_quintic(&t[..5], &y[..5]).is_err());
        assert!(DataSpline::natural_cubic(&t[..3], &y[..3]).is_err());
        assert!(DataSpline::natural_quintic(&t, &y[..7]).is_err());
        let mut t2 = t.clone();
        t2[4] = t2[3];
        assert!(DataSpline::natural_quintic(&t2, &y).is_err());
        let mut y2 = y.clone();
        y2[2] = f64::NAN;
        assert!(DataSpline::natural_quintic(&t, &y2).is_err());
    }
}
