//! IMU IK output files as OpenSim 4.6's `STOFileAdapter_<double>` writes them:
//!
//! ```text
//! inDegrees=yes            (the motion only)
//! name=walking_motion.sto
//! DataType=double
//! version=3
//! OpenSimVersion=4.6
//! endheader
//! time<TAB>pelvis_tilt ...
//! ```
//!
//! Numbers are printed as C++ streams print them at precision 16 (`%.16g`).

use std::io::Write;

/// A table to write: metadata lines (`key=value`, in order), labels and rows (time first).
#[derive(Clone, Debug, Default)]
pub struct StoTable {
    /// `key=value` header pairs before `DataType=double`/`version=3`/`OpenSimVersion`.
    pub metadata: Vec<(String, String)>,
    /// Column labels after `time`.
    pub labels: Vec<String>,
    /// Time of each row, s.
    pub time_s: Vec<f64>,
    /// Row-major values, `labels.len()` per row.
    pub rows: Vec<Vec<f64>>,
}

/// `v` as C's `%.16g`.
pub fn fmt_g16(v: f64) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() { "-0".into() } else { "0".into() };
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    const P: i32 = 16;
    let sci = format!("{:.*e}", (P - 1) as usize, v);
    let (mant, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if !(-4..P).contains(&exp) {
        let mant = trim_zeros(mant);
        format!("{mant}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    } else {
        let decimals = (P - 1 - exp).max(0) as usize;
        trim_zeros(&format!("{v:.decimals$}")).to_string()
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

impl StoTable {
    /// Writes the table.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        for (k, v) in &self.metadata {
            writeln!(w, "{k}={v}")?;
        }
        writeln!(w, "DataType=double\nversion=3\nOpenSimVersion=4.6\nendheader")?;
        write!(w, "time")?;
        for l in &self.labels {
            write!(w, "\t{l}")?;
        }
        writeln!(w)?;
        for (t, row) in self.time_s.iter().zip(&self.rows) {
            write!(w, "{}", fmt_g16(*t))?;
            for v in row {
                write!(w, "\t{}", fmt_g16(*v))?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::fmt_g16;

    #[test]
    fn formats_as_c_g16() {
        assert_eq!(fmt_g16(10.50999999999982), "10.50999999999982");
        assert_eq!(fmt_g16(7.063893437989754e-32), "7.063893437989754e-32");
        assert_eq!(fmt_g16(0.93), "0.93");
        assert_eq!(fmt_g16(-6.259561875331674), "-6.259561875331674");
        assert_eq!(fmt_g16(1e20), "1e+20");
        assert_eq!(fmt_g16(0.0001), "0.0001");
        assert_eq!(fmt_g16(17.0), "17");
    }
}
