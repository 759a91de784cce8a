//! OpenSim's preprocessing of motion data before an analysis (AnalyzeTool,
//! InverseDynamicsTool with `lowpass_cutoff_frequency_for_coordinates ≥ 0`):
//! `Storage::pad(N/2)` followed by `Storage::lowpassIIR(fc)`, i.e.
//!
//! 1. odd-reflection padding of every column **and of the time column** by
//!    `P = floor(N/2)` rows at each end (the padded rows stay in the data);
//! 2. if the sampling is not uniform (`avgΔt − minΔt > ε`, ε = 2.2e-16, which is
//!    true for nearly every file because printed times are rounded), resampling
//!    at `dt = minΔt` with natural quintic data splines at the accumulated times
//!    `t = t_first, t += dt while t ≤ t_last`;
//! 3. a third-order Butterworth low-pass (bilinear transform with pre-warping),
//!    run forward and then backward over the reversed output (zero phase).
//!
//! Every step reproduces OpenSim's arithmetic, including the order of the
//! floating-point operations, so the results agree with OpenSim 4.6 to rounding.
//! Times are in seconds, frequencies in Hz; the data columns may be in any unit.

use super::data_spline::{DataSpline, SplineError};

/// Why motion data could not be resampled or filtered. Rows and columns are 0-based.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The resampling step is not a positive finite number.
    #[error("resample: time step must be positive, got {dt}")]
    NonPositiveStep {
        /// The step (s).
        dt: f64,
    },
    /// There is no row to resample.
    #[error("resample: no rows")]
    NoRows,
    /// The spline through one column could not be fitted.
    #[error("resample: column {column}: {source}")]
    Spline {
        /// 0-based column index.
        column: usize,
        /// Why the fit failed.
        source: SplineError,
    },
    /// A column has a different length than the time column.
    #[error("column {column} has {rows} rows but the time column has {time_rows}")]
    ColumnLength {
        /// 0-based column index.
        column: usize,
        /// Its length.
        rows: usize,
        /// Length of the time column.
        time_rows: usize,
    },
    /// A data value is NaN or infinite.
    #[error("column {column}, row {row} (t = {time_s}): value is {value}")]
    NonFiniteValue {
        /// 0-based column index.
        column: usize,
        /// 0-based row index.
        row: usize,
        /// Time of the row (s).
        time_s: f64,
        /// The value.
        value: f64,
    },
    /// A time is NaN or infinite.
    #[error("time column, row {row}: value is {value}")]
    NonFiniteTime {
        /// 0-based row index.
        row: usize,
        /// The value.
        value: f64,
    },
    /// A time is not above the one before it.
    #[error("time is not strictly increasing: row {row} has t = {time_s} after t = {previous_s} in row {previous_row}", previous_row = .row - 1)]
    NotIncreasing {
        /// 0-based row index.
        row: usize,
        /// Its time (s).
        time_s: f64,
        /// Time of the row before (s).
        previous_s: f64,
    },
    /// The cutoff frequency is NaN.
    #[error("cutoff frequency is NaN")]
    NanCutoff,
    /// Fewer than 2 rows to filter.
    #[error("too few rows to filter: {rows} (need at least 2)")]
    TooFewRows {
        /// Rows given.
        rows: usize,
    },
    /// The smallest time step is below `SimTK::Eps`.
    #[error("cannot resample: the smallest time step ({dt} s) is below 2.2e-16 s")]
    StepTooSmall {
        /// The smallest step (s).
        dt: f64,
    },
    /// Fewer than 4 rows after padding (and resampling).
    #[error("too few rows to filter: {rows} after padding (need at least 4)")]
    TooFewPadded {
        /// Rows after padding.
        rows: usize,
    },
}

/// `SimTK::Eps`, the threshold of OpenSim's "is the sampling uniform" test.
const EPS: f64 = f64::EPSILON;
/// `Storage::MAX_RESAMPLE_SIZE`: resampling never produces more steps than this.
const MAX_RESAMPLE_SIZE: f64 = 100_000.0;

/// Pads `x` with `pad` points at each end by odd reflection about the end
/// points, as `Signal::Pad` does: `x[-k] = 2·x[0] − x[k]` and
/// `x[N−1+k] = 2·x[N−1] − x[N−1−k]` for `k = 1..=pad`. Works for the time column
/// too. A `pad` ≥ `x.len()` is built up by repeated reflection as OpenSim does;
/// a signal of one point is repeated (its reflection is itself); an empty
/// signal stays empty.
pub fn pad_odd(x: &[f64], pad: usize) -> Vec<f64> {
    let n = x.len();
    if pad == 0 || n == 0 {
        return x.to_vec();
    }
    if n == 1 {
        return vec![x[0]; 1 + 2 * pad];
    }
    if pad >= n {
        // Signal::Pad grows the signal in steps of at most size − 1 per side.
        let target = n + 2 * pad;
        let mut s = x.to_vec();
        let mut step = n - 1;
        while s.len() < target {
            s = pad_once(&s, step);
            step = (target - s.len()) / 2;
            if step >= s.len() {
                step = s.len() - 1;
            }
            if step == 0 && s.len() < target {
                // Cannot happen for n >= 2 (the remaining difference is even).
                break;
            }
        }
        return s;
    }
    pad_once(x, pad)
}

/// One reflection step with `pad < x.len()`.
fn pad_once(x: &[f64], pad: usize) -> Vec<f64> {
    let n = x.len();
    let mut s = Vec::with_capacity(n + 2 * pad);
    for i in 0..pad {
        s.push(2.0 * x[0] - x[pad - i]);
    }
    s.extend_from_slice(x);
    for i in 0..pad {
        s.push(2.0 * x[n - 1] - x[n - 2 - i]);
    }
    s
}

/// Smallest time step of `time` (`Storage::getMinTimeStep`; +∞ for fewer than
/// two rows), in the unit of `time`.
pub fn min_time_step(time: &[f64]) -> f64 {
    time.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min)
}

/// OpenSim's resampling rule: `Some(minΔt)` if `avgΔt − minΔt > 2.2e-16`
/// (`Storage::lowpassIIR` then resamples at `minΔt`), `None` if the sampling is
/// uniform to that tolerance or there are fewer than two rows.
pub fn resample_step(time: &[f64]) -> Option<f64> {
    let n = time.len();
    if n < 2 {
        return None;
    }
    let dtmin = min_time_step(time);
    let avg = (time[n - 1] - time[0]) / (n - 1) as f64;
    (avg - dtmin > EPS).then_some(dtmin)
}

/// Result of [`resample`].
#[derive(Clone, Debug, PartialEq)]
pub struct Resampled {
    /// The step actually used (s): the requested one, or a larger one if the
    /// requested step would give more than 100 000 samples (OpenSim's limit).
    pub dt: f64,
    /// New sample times (s): `t_first, t_first + dt, …` accumulated by repeated
    /// addition while `≤ t_last`.
    pub time: Vec<f64>,
    /// Resampled columns, `columns[j][row]`.
    pub columns: Vec<Vec<f64>>,
}

/// Resamples every column at step `dt` (s) with natural quintic data splines
/// through `(time, column)`, as `Storage::resample(dt, 5)` does. `time` must be
/// strictly increasing with at least 6 rows; `dt` must be positive.
pub fn resample(time: &[f64], columns: &[Vec<f64>], dt: f64) -> Result<Resampled, FilterError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(FilterError::NonPositiveStep { dt });
    }
    if time.is_empty() {
        return Err(FilterError::NoRows);
    }
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let mut dt = dt;
    if (t1 - t0) / dt > MAX_RESAMPLE_SIZE {
        dt = (t1 - t0) / MAX_RESAMPLE_SIZE;
    }
    let refs: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
    let splines = DataSpline::natural_quintic_columns(time, &refs).map_err(|e| FilterError::Spline { column: e.column, source: e.source })?;
    let mut new_time = Vec::with_capacity(((t1 - t0) / dt) as usize + 2);
    let mut t = t0;
    while t <= t1 {
        new_time.push(t);
        t += dt;
    }
    let new_columns = splines.iter().map(|s| new_time.iter().map(|&t| s.eval(t, 0)).collect()).collect();
    Ok(Resampled { dt, time: new_time, columns: new_columns })
}

/// `2·π·fc` evaluated as OpenSim's `Signal::LowpassIIR` does it: with `π` as an
/// x87 long double (64-bit mantissa) and the product rounded first to long
/// double, then to double.
fn two_pi_times_long_double(fc: f64) -> f64 {
    // 2π as long double = 2π (double) + 565·2^-61, both parts exact doubles.
    const HI: f64 = 2.0 * std::f64::consts::PI;
    const LO: f64 = 565.0 / 2305843009213693952.0; // 565 · 2^-61
    if fc == 0.0 || !fc.is_finite() {
        return HI * fc;
    }
    let p1 = fc * HI;
    let e1 = fc.mul_add(HI, -p1);
    let p2 = fc * LO;
    let e2 = fc.mul_add(LO, -p2);
    let r = (e1 + p2) + e2; // exact product = p1 + r (to ~2^-106 relative)
                            // Spacing of the 64-bit-mantissa grid at |p1 + r|.
    let exp = p1.abs().log2().floor() as i32;
    let mut ulp64 = 2f64.powi(exp - 63);
    if p1.abs() == 2f64.powi(exp) && r.signum() != p1.signum() && r != 0.0 {
        ulp64 /= 2.0;
    }
    let r64 = (r / ulp64).round_ties_even() * ulp64;
    p1 + r64
}

/// Third-order Butterworth low-pass run forward and backward over `x` in place
/// (OpenSim `Signal::LowpassIIR`): `dt` is the sample interval (s), `cutoff_hz`
/// the cutoff (Hz); a cutoff ≥ half the sampling frequency is replaced by
/// 0.49·fs. The first three samples seed each pass unfiltered. Signals shorter
/// than 4 samples, or a `dt` that is not positive and finite, are left unchanged
/// (OpenSim refuses to filter them).
pub fn lowpass_iir(dt: f64, cutoff_hz: f64, x: &mut [f64]) {
    let n = x.len();
    if n < 4 || !(dt > 0.0 && dt.is_finite()) {
        return;
    }
    let fs = 1.0 / dt;
    let mut fc = cutoff_hz;
    if fc >= 0.5 * fs {
        fc = 0.49 * fs;
    }
    let wc = two_pi_times_long_double(fc);
    let wa = (wc * dt / 2.0).tan();
    let wa2 = wa * wa;
    let wa3 = wa * wa * wa;
    let denom = (wa + 1.0) * (wa * wa + wa + 1.0);
    let a = [wa3 / denom, 3.0 * wa3 / denom, 3.0 * wa3 / denom, wa3 / denom];
    let b1 = (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / denom;
    let b2 = (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / denom;
    let b3 = (wa - 1.0) * (wa2 - wa + 1.0) / denom;

    let pass = |s: &[f64], f: &mut [f64]| {
        f[..3].copy_from_slice(&s[..3]);
        for i in 3..s.len() {
            f[i] = a[0] * s[i] + a[1] * s[i - 1] + a[2] * s[i - 2] + a[3] * s[i - 3] - b1 * f[i - 1] - b2 * f[i - 2] - b3 * f[i - 3];
        }
    };
    let mut f = vec![0.0; n];
    pass(x, &mut f);
    f.reverse();
    pass(&f, x);
    x.reverse();
}

/// OpenSim's coordinate preprocessing (AnalyzeTool / InverseDynamicsTool) on a
/// time column (s) and data columns (`columns[j][row]`, any unit): with
/// `cutoff_hz = Some(fc)`, `fc ≥ 0`, it pads by `floor(N/2)` rows at each end,
/// resamples at the minimum step if the sampling is not uniform, and low-passes
/// every column at `fc` Hz; the padded rows are kept. `None` (or a negative
/// cutoff, OpenSim's "no filter" value) returns the data unchanged.
///
/// Errors: columns of a different length than `time`, non-finite values,
/// non-increasing (decreasing or repeated) times, or too few rows to filter
/// (fewer than 4 after padding, or fewer than 6 when resampling is needed).
pub fn preprocess_like_opensim(time: &[f64], columns: &[Vec<f64>], cutoff_hz: Option<f64>) -> Result<(Vec<f64>, Vec<Vec<f64>>), FilterError> {
    let n = time.len();
    for (j, c) in columns.iter().enumerate() {
        if c.len() != n {
            return Err(FilterError::ColumnLength { column: j, rows: c.len(), time_rows: n });
        }
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(FilterError::NonFiniteValue { column: j, row: i, time_s: time[i], value: c[i] });
        }
    }
    if let Some(i) = time.iter().position(|v| !v.is_finite()) {
        return Err(FilterError::NonFiniteTime { row: i, value: time[i] });
    }
    if let Some(i) = (1..n).find(|&i| time[i] <= time[i - 1]) {
        return Err(FilterError::NotIncreasing { row: i, time_s: time[i], previous_s: time[i - 1] });
    }
    let fc = match cutoff_hz {
        Some(fc) if fc.is_nan() => return Err(FilterError::NanCutoff),
        Some(fc) if fc >= 0.0 => fc,
        _ => return Ok((time.to_vec(), columns.to_vec())),
    };
    if n < 2 {
        return Err(FilterError::TooFewRows { rows: n });
    }

    let pad = n / 2;
    let mut t = pad_odd(time, pad);
    let mut cols: Vec<Vec<f64>> = columns.iter().map(|c| pad_odd(c, pad)).collect();

    let mut dt = min_time_step(&t);
    if dt < EPS {
        return Err(FilterError::StepTooSmall { dt });
    }
    if let Some(step) = resample_step(&t) {
        let r = resample(&t, &cols, step)?;
        dt = r.dt;
        t = r.time;
        cols = r.columns;
    }
    if t.len() < 4 {
        return Err(FilterError::TooFewPadded { rows: t.len() });
    }
    for c in &mut cols {
        lowpass_iir(dt, fc, c);
    }
    Ok((t, cols))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pad_reflects_oddly() {
        let x = [1.0, 2.0, 4.0, 7.0];
        assert_eq!(pad_odd(&x, 2), vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        assert_eq!(pad_odd(&x, 0), x.to_vec());
        // Pad larger than the signal: repeated reflection, final length n + 2·pad.
        let p = pad_odd(&x, 5);
        assert_eq!(p.len(), 14);
        assert_eq!(&p[5..9], &x);
        assert_eq!(pad_odd(&[3.0], 2), vec![3.0; 5]);
        assert!(pad_odd(&[], 3).is_empty());
    }

    #[test]
    fn long_double_two_pi() {
        // 2π·6 in 80-bit then rounded: compare with a correctly rounded value
        // computed from π to 30 digits (2π·6 = 37.69911184307751739...).
        let v = two_pi_times_long_double(6.0);
        assert!((v - 37.699_111_843_077_52).abs() <= 7.2e-15);
        assert_eq!(two_pi_times_long_double(0.0), 0.0);
        // Cutoffs where the long-double product rounds differently from the
        // double one (values from a 60-digit emulation of the x87 arithmetic).
        assert_eq!(two_pi_times_long_double(2.75), 17.278759594743864);
        assert_eq!(two_pi_times_long_double(7.5), 47.1238898038469);
        assert_eq!(two_pi_times_long_double(9.5), 59.69026041820607);
        assert_ne!(2.0 * std::f64::consts::PI * 7.5, 47.1238898038469);
        for fc in [0.1, 1.0, 3.0, 6.0, 10.0, 59.0, 1234.5] {
            let v = two_pi_times_long_double(fc);
            assert!((v - 2.0 * std::f64::consts::PI * fc).abs() <= 2.0 * f64::EPSILON * v);
        }
    }

    #[test]
    fn lowpass_passes_dc_and_kills_high_frequencies() {
        let dt = 0.01;
        let mut c = vec![2.5; 50];
        lowpass_iir(dt, 6.0, &mut c);
        for v in &c {
            assert!((v - 2.5).abs() < 1e-12);
        }
        let mut s: Vec<f64> = (0..400).map(|i| (2.0 * std::f64::consts::PI * 45.0 * i as f64 * dt).sin()).collect();
        lowpass_iir(dt, 3.0, &mut s);
        let mid = s[100..300].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(mid < 1e-3, "{mid}");
        let mut short = vec![1.0, 2.0, 3.0];
        lowpass_iir(dt, 3.0, &mut short);
        assert_eq!(short, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn preprocess_errors() {
        let t = [0.0, 0.1, 0.2, 0.2, 0.4];
        let c = vec![vec![0.0; 5]];
        let e = preprocess_like_opensim(&t, &c, Some(6.0)).unwrap_err();
        assert_eq!(e, FilterError::NotIncreasing { row: 3, time_s: 0.2, previous_s: 0.2 });
        assert_eq!(e.to_string(), "time is not strictly increasing: row 3 has t = 0.2 after t = 0.2 in row 2");
        assert!(preprocess_like_opensim(&t, &c, None).is_err());
        let t = [0.0, 0.1, 0.05];
        assert!(preprocess_like_opensim(&t, &[vec![0.0; 3]], Some(6.0)).is_err());
        assert!(preprocess_like_opensim(&[0.0], &[vec![0.0]], Some(6.0)).unwrap_err().to_string().contains("too few"));
        assert!(preprocess_like_opensim(&[0.0, 1.0], &[vec![0.0]], Some(6.0)).is_err());
        assert!(preprocess_like_opensim(&[0.0, 1.0], &[vec![0.0, f64::NAN]], Some(6.0)).is_err());
        // Uneven three rows: padded to 5, needs resampling, too few for a quintic spline.
        assert!(preprocess_like_opensim(&[0.0, 0.1, 0.25], &[vec![0.0, 1.0, 2.0]], Some(6.0)).is_err());
        // None and negative cutoffs are pass-through.
        let (t2, c2) = preprocess_like_opensim(&[0.0, 0.1], &[vec![1.0, 2.0]], Some(-1.0)).unwrap();
        assert_eq!((t2, c2), (vec![0.0, 0.1], vec![vec![1.0, 2.0]]));
    }

    #[test]
    fn preprocess_uniform_keeps_padded_grid() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 / 64.0).collect();
        let c = vec![t.iter().map(|v| v * v).collect::<Vec<_>>()];
        let (tp, cp) = preprocess_like_opensim(&t, &c, Some(5.0)).unwrap();
        assert_eq!(tp.len(), 40);
        assert_eq!(tp[0], -10.0 / 64.0);
        assert_eq!(cp[0].len(), 40);
    }

    #[test]
    fn resample_accumulates_time() {
        let t: Vec<f64> = (0..10).map(|i| i as f64 * 0.1 + if i == 4 { 0.01 } else { 0.0 }).collect();
        let c = vec![t.clone()];
        let dt = resample_step(&t).unwrap();
        let r = resample(&t, &c, dt).unwrap();
        let mut acc = t[0];
        for (i, &v) in r.time.iter().enumerate() {
            assert_eq!(v, acc, "row {i}");
            acc += dt;
        }
        assert!(acc > t[9]);
        // A straight line is reproduced.
        for (tt, v) in r.time.iter().zip(&r.columns[0]) {
            assert!((tt - v).abs() < 1e-12);
        }
    }
}
