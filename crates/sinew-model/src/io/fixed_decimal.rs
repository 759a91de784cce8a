//! Fixed-decimal text of a float, byte for byte what `format!("{v:>width$.precision$}")`
//! writes (the exact binary value rounded half to even at `precision` decimals, a `-` for
//! every negative value including `-0`, right-aligned in `width` with spaces), but without
//! the big-number fallback the standard library takes for many decimals: a double is
//! `m · 2^e`, so `v · 10^p = m · 5^p · 2^(e + p)` is one 128-bit product and one shift,
//! rounded on the shifted-out bits. Values whose scaled magnitude does not fit (|v| beyond
//! about 1e38 / 10^p), non-finite values and precisions above 27 go to the standard formatter.

use std::fmt::Write;

/// Largest precision done by the 128-bit path (`m · 5^p < 2^128` for every 53-bit `m`).
const MAX_PRECISION: usize = 27;
/// 10^19, the largest power of ten in a `u64`.
const TEN19: u128 = 10_000_000_000_000_000_000;

/// Appends `v` as `{v:>width$.precision$}` would.
pub fn push_fixed(out: &mut String, v: f64, width: usize, precision: usize) {
    match scaled(v, precision) {
        Some(n) => push_digits(out, v.is_sign_negative(), n, width, precision),
        None => {
            let _ = write!(out, "{v:>width$.precision$}");
        }
    }
}

/// `|v| · 10^precision` rounded half to even, if it fits the fast path.
fn scaled(v: f64, precision: usize) -> Option<u128> {
    if !v.is_finite() || precision > MAX_PRECISION {
        return None;
    }
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, e) = if biased == 0 { (fraction, -1074) } else { (fraction | (1u64 << 52), biased - 1075) };
    let product = m as u128 * 5u128.pow(precision as u32);
    let shift = e + precision as i32;
    let n = if shift >= 0 {
        if shift as u32 >= product.leading_zeros() {
            return None;
        }
        product << shift
    } else {
        let s = (-shift) as u32;
        if s >= 128 {
            0 // product < 2^117 < half of 2^s
        } else {
            let q = product >> s;
            let r = product & ((1u128 << s) - 1);
            let half = 1u128 << (s - 1);
            if r > half || (r == half && q & 1 == 1) {
                q + 1
            } else {
                q
            }
        }
    };
    // The digit writer splits n at 10^19 into two u64 halves.
    (n < TEN19 * TEN19).then_some(n)
}

/// Appends the decimal text of `n / 10^precision` (sign, integer digits, point, `precision`
/// decimals), right-aligned in `width`.
fn push_digits(out: &mut String, negative: bool, n: u128, width: usize, precision: usize) {
    // Digits from the right: at least precision + 1 of them (a leading 0 before the point).
    let mut buf = [0u8; 48];
    let mut i = buf.len();
    let (hi, mut lo) = ((n / TEN19) as u64, (n % TEN19) as u64);
    let mut count = 0;
    let mut emit = |d: u8, i: &mut usize, count: &mut usize| {
        if *count == precision && precision > 0 {
            *i -= 1;
            buf[*i] = b'.';
        }
        *i -= 1;
        buf[*i] = b'0' + d;
        *count += 1;
    };
    if hi > 0 {
        for _ in 0..19 {
            emit((lo % 10) as u8, &mut i, &mut count);
            lo /= 10;
        }
        let mut h = hi;
        while h > 0 {
            emit((h % 10) as u8, &mut i, &mut count);
            h /= 10;
        }
    } else {
        while lo > 0 {
            emit((lo % 10) as u8, &mut i, &mut count);
            lo /= 10;
        }
    }
    while count < precision + 1 {
        emit(0, &mut i, &mut count);
    }
    let len = buf.len() - i + negative as usize;
    for _ in len..width {
        out.push(' ');
    }
    if negative {
        out.push('-');
    }
    // Only ASCII digits and '.' were written.
    out.push_str(std::str::from_utf8(&buf[i..]).expect("ASCII digits"));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(v: f64, width: usize, precision: usize) {
        let mut s = String::new();
        push_fixed(&mut s, v, width, precision);
        assert_eq!(s, format!("{v:>width$.precision$}"), "v = {v:e} ({:#x}), width {width}, precision {precision}", v.to_bits());
    }

    /// Equal to the standard formatter on ties (half to even), signed zeros, subnormals,
    /// huge values (fallback), and many random bit patterns and magnitudes.
    #[test]
    fn matches_the_standard_formatter() {
        let special = [
            0.0,
            -0.0,
            0.125,
            0.375,
            2.5,
            3.5,
            -2.5,
            2f64.powi(-21),
            -2f64.powi(-21),
            2f64.powi(-22),
            1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            -1e-30,
            1.0,
            9.999999999999999,
            0.99999999999999999999,
            1234.5,
            -1234.5,
            1e17,
            1e18,
            1e19,
            1e20,
            1e38,
            1e300,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for &v in &special {
            for p in [0, 1, 2, 3, 8, 12, 16, 17, 19, 20, 21, 27, 28, 30] {
                for w in [0, 8, 28, 40] {
                    check(v, w, p);
                }
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for k in 0..200_000 {
            let r = next();
            // Random bit patterns (all magnitudes), and values of the sizes states have.
            let v = if k % 2 == 0 { f64::from_bits(r) } else { ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((k % 13) as i32 - 8) };
            let p = [20, 20, 8, 12, 0, 1, 27][k % 7];
            check(v, 8 + p, p);
        }
        // Exact ties at every precision: k / 2^j for small j.
        for j in 1..40 {
            for k in 0..64u64 {
                let v = (2 * k + 1) as f64 / 2f64.powi(j);
                for p in 0..=27 {
                    check(v, 0, p);
                    check(-v, 0, p);
                }
            }
        }
    }
}
