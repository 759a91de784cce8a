//! `.anc` analog data (Motion Analysis "Analog R/C ASCII", e.g. raw EMG and force-plate
//! voltages), tab separated:
//!
//! ```text
//! File_Type:  Analog R/C ASCII  Generation#:  2
//! Board_Type: NI USB-6225       Polarity:     Bipolar
//! Trial_Name: walk  Trial#: 3  Duration(Sec.): 2.389500  #Channels: 28
//! BitDepth:   16    PreciseRate: 2000.000000
//! (blank lines)
//! Name    F1X   F1Y  ...  SOL  GAS ...
//! Rate    2000  2000 ...
//! Range   5000  5000 ...
//! 0.000000  0  6  ...
//! ```
//!
//! The first data column is the time (s). Values are kept as written (A/D counts for most
//! systems); [`AncData::ranges`] holds each channel's `Range` so that a caller can convert.
//! Every problem is an error naming the file, the line and, for values, the channel.

use std::path::{Path, PathBuf};

/// Analog channels of one `.anc` trial.
#[derive(Clone, Debug, PartialEq)]
pub struct AncData {
    /// The file read.
    pub path: PathBuf,
    /// `Trial_Name` from the header (empty if absent).
    pub trial_name: String,
    /// `BitDepth` from the header (0 if absent).
    pub bit_depth: u32,
    /// Sampling rate, Hz: `PreciseRate` if given, else the first channel's `Rate`.
    pub rate_hz: f64,
    /// Channel labels, in column order (the time column excluded).
    pub labels: Vec<String>,
    /// `Rate` of each channel, Hz.
    pub rates_hz: Vec<f64>,
    /// `Range` of each channel as written (the system's full-scale value, often mV).
    pub ranges: Vec<f64>,
    /// Time of each row, s (strictly increasing).
    pub time_s: Vec<f64>,
    /// Data, column-major: `columns[j][row]` belongs to `labels[j]`.
    pub columns: Vec<Vec<f64>>,
}

/// A `.anc` file that cannot be read. (the shared lab-file error).
pub type AncError = super::lab_file::LabFileError;

/// Most channels accepted (bounds the allocation a corrupt header can ask for).
const MAX_CHANNELS: usize = 4096;

impl AncData {
    /// Reads a `.anc` file.
    pub fn read(path: &Path) -> Result<AncData, AncError> {
        let text = super::lab_file::read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses `.anc` text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<AncData, AncError> {
        let err = |line: usize, message: String| AncError::format(path, line, message);
        let fields = |l: &str| -> Vec<String> {
            let mut f: Vec<String> = l.split('\t').map(|s| s.trim().to_string()).collect();
            while f.last().is_some_and(|s| s.is_empty()) {
                f.pop();
            }
            f
        };
        let mut trial_name = String::new();
        let mut bit_depth = 0u32;
        let mut precise_rate: Option<f64> = None;
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
        // Header up to the `Name` line.
        let (name_line, labels) = loop {
            let Some((n, l)) = lines.next() else {
                return Err(err(text.lines().count().max(1), "no `Name` line with the channel labels".into()));
            };
            let f = fields(l);
            if f.first().map(String::as_str) == Some("Name") {
                break (n, f[1..].to_vec());
            }
            // `Key:` value pairs.
            let mut i = 0;
            while i + 1 < f.len() {
                let (k, v) = (f[i].as_str(), f[i + 1].as_str());
                match k {
                    "Trial_Name:" => trial_name = v.to_string(),
                    "BitDepth:" => bit_depth = v.parse().map_err(|_| err(n, format!("BitDepth `{v}` is not a whole number")))?,
                    "PreciseRate:" => {
                        let r: f64 = v.parse().map_err(|_| err(n, format!("PreciseRate `{v}` is not a number")))?;
                        if !(r > 0.0) || !r.is_finite() {
                            return Err(err(n, format!("PreciseRate {v} must be positive")));
                        }
                        precise_rate = Some(r);
                    }
                    _ => {}
                }
                i += 2;
            }
        };
        if labels.is_empty() {
            return Err(err(name_line, "the `Name` line lists no channels".into()));
        }
        if labels.len() > MAX_CHANNELS {
            return Err(err(name_line, format!("{} channels; at most {MAX_CHANNELS} are accepted", labels.len())));
        }
        for (j, l) in labels.iter().enumerate() {
            if l.is_empty() {
                return Err(err(name_line, format!("channel {} has an empty label", j + 1)));
            }
            if labels[..j].contains(l) {
                return Err(err(name_line, format!("channel label `{l}` appears twice")));
            }
        }
        let nc = labels.len();
        let mut per_channel = |key: &str| -> Result<Vec<f64>, AncError> {
            let (n, l) = lines.next().ok_or_else(|| err(name_line + 1, format!("missing `{key}` line")))?;
            let f = fields(l);
            if f.first().map(String::as_str) != Some(key) {
                return Err(err(n, format!("expected the `{key}` line, found `{}`", f.first().map(String::as_str).unwrap_or(""))));
            }
            if f.len() - 1 != nc {
                return Err(err(n, format!("`{key}` has {} values for {nc} channels", f.len() - 1)));
            }
            f[1..]
                .iter()
                .zip(&labels)
                .map(|(v, lab)| {
                    v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| err(n, format!("`{key}` of channel {lab}: `{v}` is not a number")))
                })
                .collect()
        };
        let rates_hz = per_channel("Rate")?;
        let ranges = per_channel("Range")?;
        for (r, lab) in rates_hz.iter().zip(&labels) {
            if !(*r > 0.0) {
                return Err(err(name_line + 1, format!("`Rate` of channel {lab} must be positive, got {r}")));
            }
        }
        let mut time_s = Vec::new();
        let mut columns = vec![Vec::new(); nc];
        for (n, l) in lines {
            if l.trim().is_empty() {
                continue;
            }
            let f = fields(l);
            if f.len() != nc + 1 {
                return Err(err(n, format!("row has {} values; expected time and {nc} channels", f.len())));
            }
            let t: f64 = f[0].parse().map_err(|_| err(n, format!("time `{}` is not a number", f[0])))?;
            if !t.is_finite() {
                return Err(err(n, format!("time is {t}")));
            }
            if let Some(&prev) = time_s.last() {
                if !(t > prev) {
                    return Err(err(n, format!("time {t} is not after the previous row's {prev}")));
                }
            }
            time_s.push(t);
            for (j, v) in f[1..].iter().enumerate() {
                let x: f64 = v.parse().map_err(|_| err(n, format!("channel {}: `{v}` is not a number", labels[j])))?;
                if !x.is_finite() {
                    return Err(err(n, format!("channel {}: value is {x}", labels[j])));
                }
                columns[j].push(x);
            }
        }
        if time_s.is_empty() {
            return Err(err(text.lines().count().max(1), "no data rows".into()));
        }
        let rate_hz = precise_rate.unwrap_or(rates_hz[0]);
        Ok(AncData { path: path.to_path_buf(), trial_name, bit_depth, rate_hz, labels, rates_hz, ranges, time_s, columns })
    }

    /// Index of the channel `label`.
    pub fn channel_index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "File_Type:\tAnalog R/C ASCII\tGeneration#:\t2\nTrial_Name:\tt\tTrial#:\t3\nBitDepth:\t16\tPreciseRate:\t1000.0\n\nName\tA\tB\t\nRate\t1000\t1000\t\nRange\t10\t20\t\n";

    #[test]
    fn reads_a_small_file() {
        let d = AncData::parse(&format!("{HEAD}0.000\t1\t2\t\n0.001\t3\t-4\t\n"), Path::new("x.anc")).unwrap();
        assert_eq!(d.labels, ["A", "B"]);
        assert_eq!(d.rate_hz, 1000.0);
        assert_eq!(d.bit_depth, 16);
        assert_eq!(d.ranges, [10.0, 20.0]);
        assert_eq!(d.columns[1], [2.0, -4.0]);
        assert_eq!(d.time_s, [0.0, 0.001]);
    }

    #[test]
    fn errors_name_file_line_and_channel() {
        let e = AncData::parse(&format!("{HEAD}0.000\t1\t2\n0.001\t3\tNaN\n"), Path::new("x.anc")).unwrap_err().to_string();
        assert!(e.contains("x.anc:9") && e.contains("channel B"), "{e}");
        let e = AncData::parse(&format!("{HEAD}0.000\t1\t2\n0.001\t3\n"), Path::new("x.anc")).unwrap_err().to_string();
        assert!(e.contains("x.anc:9") && e.contains("2 values"), "{e}");
        let e = AncData::parse(HEAD, Path::new("x.anc")).unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let e = AncData::parse("", Path::new("e.anc")).unwrap_err().to_string();
        assert!(e.contains("e.anc:1") && e.contains("Name"), "{e}");
        let e = AncData::parse(&format!("{HEAD}0.001\t1\t2\n0.001\t3\t4\n"), Path::new("x.anc")).unwrap_err().to_string();
        assert!(e.contains("x.anc:9") && e.contains("not after"), "{e}");
    }
}
