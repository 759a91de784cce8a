//! Digital Butterworth filters designed and applied as SciPy does it:
//! `scipy.signal.butter(N, Wn, btype, fs=fs)` (analog prototype poles, pre-warped
//! frequencies, the low-pass → low/high/band-pass transform, bilinear transform, and
//! expansion of the zeros and poles into the polynomials `b`, `a`), and
//! `scipy.signal.filtfilt(b, a, x)` with its default padding (odd extension by
//! `3 * max(len(a), len(b))` samples, initial conditions from `lfilter_zi` scaled by the
//! first sample of each pass).
//!
//! The order of the floating-point operations follows SciPy's, so results agree with it to
//! rounding. Frequencies are in Hz, the sampling rate in samples per second.

use nalgebra::{Complex, DMatrix, DVector};

/// Why a Butterworth filter cannot be designed or applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ButterworthError {
    /// The order is zero or unreasonably large.
    #[error("filter order must be 1..=20, got {order}")]
    Order {
        /// The order asked for.
        order: usize,
    },
    /// The sampling rate is not a positive finite number.
    #[error("sampling rate must be positive and finite, got {rate_hz} Hz")]
    Rate {
        /// The rate (Hz).
        rate_hz: f64,
    },
    /// A cutoff is not strictly between 0 and the Nyquist frequency.
    #[error("cutoff {cutoff_hz} Hz must be above 0 and below the Nyquist frequency {nyquist_hz} Hz (sampling rate {rate_hz} Hz)", nyquist_hz = .rate_hz / 2.0)]
    Cutoff {
        /// The cutoff (Hz).
        cutoff_hz: f64,
        /// The sampling rate (Hz).
        rate_hz: f64,
    },
    /// The band's low edge is not below its high edge.
    #[error("band-pass edges must satisfy low < high, got {low_hz} Hz and {high_hz} Hz")]
    Band {
        /// Low edge (Hz).
        low_hz: f64,
        /// High edge (Hz).
        high_hz: f64,
    },
    /// The signal is too short for `filtfilt`'s padding.
    #[error("signal has {len} samples; zero-phase filtering needs more than {padlen}")]
    TooShort {
        /// Samples in the signal.
        len: usize,
        /// Padding length (samples at each end).
        padlen: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is {value}")]
    NonFinite {
        /// 0-based index of the sample.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// The kind of Butterworth filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterBand {
    /// Low-pass with the cutoff (Hz).
    LowPass(f64),
    /// High-pass with the cutoff (Hz).
    HighPass(f64),
    /// Band-pass between the two edges (Hz).
    BandPass(f64, f64),
}

/// Transfer-function coefficients of a digital filter: `a[0] = 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    /// Numerator coefficients, highest power of `z^-0` first.
    pub b: Vec<f64>,
    /// Denominator coefficients (`a[0] = 1`).
    pub a: Vec<f64>,
}

type C = Complex<f64>;

/// Complex division as NumPy's ufunc does it (Smith's method).
fn cdiv(a: C, b: C) -> C {
    if b.re.abs() >= b.im.abs() {
        let rat = b.im / b.re;
        let scl = 1.0 / (b.re + b.im * rat);
        C::new((a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl)
    } else {
        let rat = b.re / b.im;
        let scl = 1.0 / (b.im + b.re * rat);
        C::new((a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl)
    }
}

/// Principal complex square root as C99 `csqrt` (glibc) computes it for moderate values.
fn csqrt(x: C) -> C {
    if x.im == 0.0 {
        return if x.re < 0.0 { C::new(0.0, (-x.re).sqrt().copysign(x.im)) } else { C::new(x.re.sqrt().abs(), 0.0f64.copysign(x.im)) };
    }
    let d = x.re.hypot(x.im);
    let (r, s) = if x.re > 0.0 {
        let r = (0.5 * (d + x.re)).sqrt();
        (r, 0.5 * (x.im / r))
    } else {
        let s = (0.5 * (d - x.re)).sqrt();
        ((0.5 * (x.im / s)).abs(), s)
    };
    C::new(r, s.copysign(x.im))
}

/// `np.poly`: coefficients of `prod(x - r)`, highest power first. Each step is NumPy's
/// `convolve(a, [1, -r])`, whose two-term sums are evaluated as BLAS `zdotu` does (real and
/// imaginary products accumulated separately), so the coefficients agree bit for bit.
fn poly(roots: &[C]) -> Vec<C> {
    let mut a = vec![C::new(1.0, 0.0)];
    for &r in roots {
        let v = [C::new(1.0, 0.0), -r];
        let mut next = Vec::with_capacity(a.len() + 1);
        for k in 0..=a.len() {
            // Overlap of a[k-1], a[k] with v[1], v[0].
            let (mut d0, mut d1, mut d2, mut d3) = (0.0, 0.0, 0.0, 0.0);
            let mut term = |x: C, y: C| {
                d0 += x.re * y.re;
                d1 += x.im * y.im;
                d2 += x.re * y.im;
                d3 += x.im * y.re;
            };
            if a.len() == 1 {
                // First root: NumPy swaps the operands; the products with 1 are exact.
                next.push(if k == 0 { a[0] } else { v[1] * a[0] });
                continue;
            }
            if k >= 1 {
                term(a[k - 1], v[1]);
            }
            if k < a.len() {
                term(a[k], v[0]);
            }
            next.push(C::new(d0 - d1, d2 + d3));
        }
        a = next;
    }
    a
}

/// Designs the digital Butterworth filter of `order` (the prototype's order; a band-pass
/// has twice as many poles) for a signal sampled at `rate_hz`, as `scipy.signal.butter(order,
/// Wn, btype, fs=rate_hz)` does.
pub fn butter(order: usize, band: FilterBand, rate_hz: f64) -> Result<TransferFunction, ButterworthError> {
    if order == 0 || order > 20 {
        return Err(ButterworthError::Order { order });
    }
    if !(rate_hz > 0.0) || !rate_hz.is_finite() {
        return Err(ButterworthError::Rate { rate_hz });
    }
    let check = |f: f64| {
        if f > 0.0 && f < rate_hz / 2.0 {
            Ok(())
        } else {
            Err(ButterworthError::Cutoff { cutoff_hz: f, rate_hz })
        }
    };
    match band {
        FilterBand::LowPass(f) | FilterBand::HighPass(f) => check(f)?,
        FilterBand::BandPass(lo, hi) => {
            check(lo)?;
            check(hi)?;
            if !(lo < hi) {
                return Err(ButterworthError::Band { low_hz: lo, high_hz: hi });
            }
        }
    }
    // buttap: no zeros, poles on the left unit half circle, gain 1.
    let n = order as f64;
    let mut p: Vec<C> = (0..order)
        .map(|i| {
            let m = -(order as f64) + 1.0 + 2.0 * i as f64;
            // NumPy divides the complex angle by 2N through the reciprocal (Smith's method).
            let angle = (std::f64::consts::PI * m) * (1.0 / (2.0 * n));
            -C::new(angle.cos(), angle.sin())
        })
        .collect();
    let mut z: Vec<C> = Vec::new();
    let mut k = 1.0_f64;
    // Pre-warping at fs = 2 after normalizing by the Nyquist frequency.
    let fs = 2.0;
    let warp = |f_hz: f64| {
        let wn = 2.0 * f_hz / rate_hz;
        2.0 * fs * (std::f64::consts::PI * wn / fs).tan()
    };
    let degree = p.len() - z.len();
    match band {
        FilterBand::LowPass(f) => {
            let wo = warp(f);
            z.iter_mut().for_each(|x| *x *= wo);
            p.iter_mut().for_each(|x| *x *= wo);
            k *= wo.powf(degree as f64);
        }
        FilterBand::HighPass(f) => {
            let wo = warp(f);
            let num: C = z.iter().fold(C::new(1.0, 0.0), |acc, &x| acc * -x);
            let den: C = p.iter().fold(C::new(1.0, 0.0), |acc, &x| acc * -x);
            k *= cdiv(num, den).re;
            z = z.iter().map(|&x| cdiv(C::new(wo, 0.0), x)).collect();
            p = p.iter().map(|&x| cdiv(C::new(wo, 0.0), x)).collect();
            z.extend(std::iter::repeat_n(C::new(0.0, 0.0), degree));
        }
        FilterBand::BandPass(lo, hi) => {
            let (w0, w1) = (warp(lo), warp(hi));
            let bw = w1 - w0;
            let wo = (w0 * w1).sqrt();
            let zl: Vec<C> = z.iter().map(|&x| x * bw / 2.0).collect();
            let pl: Vec<C> = p.iter().map(|&x| x * bw / 2.0).collect();
            let wo2 = C::new(wo * wo, 0.0);
            let mut zb: Vec<C> = zl.iter().map(|&x| x + csqrt(x * x - wo2)).collect();
            zb.extend(zl.iter().map(|&x| x - csqrt(x * x - wo2)));
            let mut pb: Vec<C> = pl.iter().map(|&x| x + csqrt(x * x - wo2)).collect();
            pb.extend(pl.iter().map(|&x| x - csqrt(x * x - wo2)));
            zb.extend(std::iter::repeat_n(C::new(0.0, 0.0), degree));
            z = zb;
            p = pb;
            k *= bw.powf(degree as f64);
        }
    }
    // bilinear_zpk at fs = 2.
    let fs2 = C::new(2.0 * fs, 0.0);
    let degree = p.len() - z.len();
    let num: C = z.iter().fold(C::new(1.0, 0.0), |acc, &x| acc * (fs2 - x));
    let den: C = p.iter().fold(C::new(1.0, 0.0), |acc, &x| acc * (fs2 - x));
    let mut zz: Vec<C> = z.iter().map(|&x| cdiv(fs2 + x, fs2 - x)).collect();
    let pz: Vec<C> = p.iter().map(|&x| cdiv(fs2 + x, fs2 - x)).collect();
    zz.extend(std::iter::repeat_n(C::new(-1.0, 0.0), degree));
    let kz = k * cdiv(num, den).re;
    // zpk2tf: the roots come in conjugate pairs, so the coefficients are real.
    let b: Vec<f64> = poly(&zz).iter().map(|c| kz * c.re).collect();
    let a: Vec<f64> = poly(&pz).iter().map(|c| c.re).collect();
    Ok(TransferFunction { b, a })
}

impl TransferFunction {
    /// `scipy.signal.lfilter_zi`: the steady-state initial conditions of the transposed
    /// direct form II state for a unit step input.
    pub fn lfilter_zi(&self) -> Vec<f64> {
        let n = self.a.len().max(self.b.len());
        let a0 = self.a[0];
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        for (i, &x) in self.a.iter().enumerate() {
            a[i] = x / a0;
        }
        for (i, &x) in self.b.iter().enumerate() {
            b[i] = x / a0;
        }
        if n < 2 {
            return Vec::new();
        }
        let m = n - 1;
        // IminusA = I - companion(a).T; companion's first row is -a[1:]/a[0], ones below.
        let mut i_minus_a = DMatrix::<f64>::identity(m, m);
        for r in 0..m {
            // companion(a).T[r][0] = -a[r+1]; companion(a).T[r][r+1] = 1.
            i_minus_a[(r, 0)] -= -a[r + 1];
            if r + 1 < m {
                i_minus_a[(r, r + 1)] -= 1.0;
            }
        }
        let rhs = DVector::from_iterator(m, (0..m).map(|i| b[i + 1] - a[i + 1] * b[0]));
        match i_minus_a.lu().solve(&rhs) {
            Some(zi) => zi.iter().copied().collect(),
            None => vec![0.0; m],
        }
    }

    /// `scipy.signal.lfilter(b, a, x, zi=zi)` in place (transposed direct form II);
    /// `state` holds `zi` on entry and the final state on return.
    pub fn lfilter_in_place(&self, x: &mut [f64], state: &mut [f64]) {
        let a0 = self.a[0];
        let n = self.a.len().max(self.b.len());
        let coef = |v: &[f64], i: usize| if i < v.len() { v[i] / a0 } else { 0.0 };
        let b: Vec<f64> = (0..n).map(|i| coef(&self.b, i)).collect();
        let a: Vec<f64> = (0..n).map(|i| coef(&self.a, i)).collect();
        let m = n - 1;
        for xi in x.iter_mut() {
            let input = *xi;
            let y = if m > 0 { b[0] * input + state[0] } else { b[0] * input };
            for j in 0..m {
                let next = if j + 1 < m { state[j + 1] } else { 0.0 };
                state[j] = b[j + 1] * input + next - a[j + 1] * y;
            }
            *xi = y;
        }
    }

    /// Padding length `filtfilt` uses by default: `3 * max(len(a), len(b))`.
    pub fn default_padlen(&self) -> usize {
        3 * self.a.len().max(self.b.len())
    }

    /// `scipy.signal.filtfilt(b, a, x)` with the default `padtype='odd'` and
    /// `padlen = 3 * max(len(a), len(b))`: zero-phase forward-backward filtering.
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, ButterworthError> {
        let padlen = self.default_padlen();
        if x.len() <= padlen {
            return Err(ButterworthError::TooShort { len: x.len(), padlen });
        }
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ButterworthError::NonFinite { index, value });
        }
        let n = x.len();
        // odd_ext
        let mut ext = Vec::with_capacity(n + 2 * padlen);
        for i in (1..=padlen).rev() {
            ext.push(2.0 * x[0] - x[i]);
        }
        ext.extend_from_slice(x);
        for i in 1..=padlen {
            ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
        }
        let zi = self.lfilter_zi();
        let x0 = ext[0];
        let mut state: Vec<f64> = zi.iter().map(|z| z * x0).collect();
        self.lfilter_in_place(&mut ext, &mut state);
        ext.reverse();
        let y0 = ext[0];
        let mut state: Vec<f64> = zi.iter().map(|z| z * y0).collect();
        self.lfilter_in_place(&mut ext, &mut state);
        ext.reverse();
        Ok(ext[padlen..padlen + n].to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_has_unit_dc_gain_and_zero_nyquist_gain() {
        let tf = butter(4, FilterBand::LowPass(6.0), 100.0).unwrap();
        let dc: f64 = tf.b.iter().sum::<f64>() / tf.a.iter().sum::<f64>();
        assert!((dc - 1.0).abs() < 1e-12, "{dc}");
        let alt = |v: &[f64]| v.iter().enumerate().map(|(i, c)| if i % 2 == 0 { *c } else { -*c }).sum::<f64>();
        assert!((alt(&tf.b) / alt(&tf.a)).abs() < 1e-12);
    }

    #[test]
    fn bandpass_blocks_dc_and_passes_the_centre() {
        let tf = butter(2, FilterBand::BandPass(30.0, 450.0), 2000.0).unwrap();
        assert_eq!(tf.a.len(), 5);
        assert!(tf.b.iter().sum::<f64>().abs() < 1e-12);
        // A constant in gives (nearly) nothing out.
        let y = tf.filtfilt(&[3.0; 200]).unwrap();
        assert!(y.iter().all(|v| v.abs() < 1e-9), "{:?}", &y[..5]);
    }

    #[test]
    fn filtfilt_keeps_a_constant_through_a_lowpass() {
        let tf = butter(2, FilterBand::LowPass(10.0), 1000.0).unwrap();
        let y = tf.filtfilt(&[2.5; 100]).unwrap();
        assert!(y.iter().all(|v| (v - 2.5).abs() < 1e-12));
    }

    #[test]
    fn bad_designs_are_refused() {
        assert!(matches!(butter(2, FilterBand::LowPass(600.0), 1000.0), Err(ButterworthError::Cutoff { .. })));
        assert!(matches!(butter(2, FilterBand::BandPass(30.0, 20.0), 1000.0), Err(ButterworthError::Band { .. })));
        assert!(matches!(butter(0, FilterBand::LowPass(6.0), 1000.0), Err(ButterworthError::Order { .. })));
        let tf = butter(2, FilterBand::LowPass(6.0), 1000.0).unwrap();
        assert!(matches!(tf.filtfilt(&[1.0; 5]), Err(ButterworthError::TooShort { .. })));
        assert!(matches!(tf.filtfilt(&[1.0, 2.0, f64::NAN, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]), Err(ButterworthError::NonFinite { index: 2, .. })));
    }
}
