//! EMG processing: raw channels read from `.sto`/`.mot`, `.csv`, `.anc` or C3D analog data,
//! turned into activation-like envelopes (band-pass, full-wave rectification, low-pass, an
//! optional electromechanical delay, normalization to MVC values or to the peak), resampled
//! to a motion's frames, and compared with simulated activations ([`compare`]).
//!
//! Filters are zero-phase Butterworth filters designed and run exactly as
//! `scipy.signal.butter` + `filtfilt` (default padding) do them
//! ([`sinew_model::math::butterworth`]). Times are in seconds, frequencies in Hz; signals
//! keep the unit of the source (V, mV or A/D counts) until normalized.

pub mod compare;

use sinew_model::io::anc::AncData;
use sinew_model::io::table::Table;
use sinew_model::math::butterworth::{butter, ButterworthError, FilterBand, TransferFunction};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why EMG could not be read, processed or compared. Every message names the file and,
/// where there is one, the line/row and the channel or muscle.
#[derive(Debug, thiserror::Error)]
pub enum EmgError {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A `.sto`/`.mot` file could not be read.
    #[error(transparent)]
    Table(#[from] sinew_model::Error),
    /// A `.anc` file could not be read.
    #[error(transparent)]
    Anc(#[from] sinew_model::io::anc::AncError),
    /// A C3D file could not be read.
    #[error(transparent)]
    C3d(#[from] sinew_model::io::c3d::C3dError),
    /// The content of a file is invalid (line or row is 1-based as in the file).
    #[error("{path}:{line}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line (or row/frame for binary files).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file's extension is not one EMG is read from.
    #[error("{path}: unknown EMG file type (expected .sto, .mot, .csv, .anc or .c3d)")]
    UnknownType {
        /// The file.
        path: PathBuf,
    },
    /// A channel asked for is not in the file.
    #[error("{path}: no channel `{channel}` (channels: {available})")]
    MissingChannel {
        /// The file.
        path: PathBuf,
        /// The channel asked for.
        channel: String,
        /// The channels there are, comma separated.
        available: String,
    },
    /// A channel cannot be filtered.
    #[error("{path}: channel `{channel}`: {source}")]
    Filter {
        /// The file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// Why.
        source: ButterworthError,
    },
    /// The sampling is not uniform.
    #[error("{path}:{line}: time step {dt_s} s differs from the first step {first_dt_s} s; EMG must be sampled uniformly")]
    NonUniform {
        /// The file.
        path: PathBuf,
        /// 1-based line (or row) of the sample.
        line: usize,
        /// The step before it (s).
        dt_s: f64,
        /// The first step (s).
        first_dt_s: f64,
    },
    /// A processing option is invalid.
    #[error("{0}")]
    Options(String),
    /// A channel cannot be normalized.
    #[error("{path}: channel `{channel}`: {message}")]
    Normalize {
        /// The file (EMG or MVC file).
        path: PathBuf,
        /// The channel.
        channel: String,
        /// What is wrong.
        message: String,
    },
}

/// Raw signals of one trial, uniformly sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct EmgSignals {
    /// The file read.
    pub path: PathBuf,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Time of each sample, s.
    pub time_s: Vec<f64>,
    /// Channel labels.
    pub labels: Vec<String>,
    /// Column-major samples: `columns[j][row]`.
    pub columns: Vec<Vec<f64>>,
}

/// Reads EMG channels from `path` by its extension: `.sto`/`.mot` (OpenSim tables), `.csv`
/// (a header `time,<channel>,...` and one row per sample), `.anc` or `.c3d` (analog
/// channels). The sampling must be uniform.
pub fn read_signals(path: &Path) -> Result<EmgSignals, EmgError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let (time_s, labels, columns, first_line) = match ext.as_str() {
        "sto" | "mot" => {
            let t = Table::read(path)?;
            if t.time.is_empty() {
                return Err(EmgError::Format { path: path.into(), line: 1, message: "no data rows".into() });
            }
            (t.time, t.labels, t.columns, 0)
        }
        "csv" => {
            let text = std::fs::read_to_string(path).map_err(|source| EmgError::Io { path: path.into(), source })?;
            let (t, l, c, first) = parse_csv(&text, path)?;
            (t, l, c, first)
        }
        "anc" => {
            let d = AncData::read(path)?;
            let first = d.time_s.len(); // not used for errors below: rate is known
            let _ = first;
            let rate = d.rate_hz;
            return finish(path, d.time_s, d.labels, d.columns, Some(rate), 0);
        }
        "c3d" => {
            let c = sinew_model::io::c3d::C3dTrial::read(path)?;
            let a = c.analog;
            if a.time_s.is_empty() {
                return Err(EmgError::Format { path: path.into(), line: 1, message: "the C3D file has no analog samples".into() });
            }
            return finish(path, a.time_s, a.labels, a.values, Some(a.rate_hz), 0);
        }
        _ => return Err(EmgError::UnknownType { path: path.into() }),
    };
    finish(path, time_s, labels, columns, None, first_line)
}

/// Checks the sampling and builds the signals. `first_line` is the 1-based line of the first
/// row (0 when rows are not lines: errors then name the 1-based row).
fn finish(path: &Path, time_s: Vec<f64>, labels: Vec<String>, columns: Vec<Vec<f64>>, rate_hz: Option<f64>, first_line: usize) -> Result<EmgSignals, EmgError> {
    let n = time_s.len();
    let line_of = |row: usize| if first_line > 0 { first_line + row } else { row + 1 };
    if n < 2 {
        return Err(EmgError::Format { path: path.into(), line: line_of(0), message: format!("{n} sample(s); EMG needs at least 2") });
    }
    for (j, c) in columns.iter().enumerate() {
        if let Some(row) = c.iter().position(|v| !v.is_finite()) {
            return Err(EmgError::Format { path: path.into(), line: line_of(row), message: format!("channel `{}`: value is {}", labels[j], c[row]) });
        }
    }
    let first_dt = time_s[1] - time_s[0];
    for row in 1..n {
        let dt = time_s[row] - time_s[row - 1];
        // Printed times are rounded: accept steps within 1e-3 of the first (relative).
        if !((dt - first_dt).abs() <= 1e-3 * first_dt.abs()) || !(dt > 0.0) {
            return Err(EmgError::NonUniform { path: path.into(), line: line_of(row), dt_s: dt, first_dt_s: first_dt });
        }
    }
    let rate_hz = rate_hz.unwrap_or(((n - 1) as f64) / (time_s[n - 1] - time_s[0]));
    Ok(EmgSignals { path: path.into(), rate_hz, time_s, labels, columns })
}

type Parsed = (Vec<f64>, Vec<String>, Vec<Vec<f64>>, usize);

/// Parses EMG `.csv` text: a header line `time,<ch>,...` then numbers; blank lines skipped.
pub fn parse_csv(text: &str, path: &Path) -> Result<Parsed, EmgError> {
    let err = |line: usize, message: String| EmgError::Format { path: path.into(), line, message };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r'))).filter(|(_, l)| !l.trim().is_empty());
    let (hl, header) = lines.next().ok_or_else(|| err(1, "empty file: no header line `time,<channel>,...`".into()))?;
    let head: Vec<String> = header.split(',').map(|s| s.trim().trim_matches('"').to_string()).collect();
    if !head[0].eq_ignore_ascii_case("time") {
        return Err(err(hl, format!("the first column must be `time`, found `{}`", head[0])));
    }
    let labels = head[1..].to_vec();
    if labels.is_empty() {
        return Err(err(hl, "no channel columns after `time`".into()));
    }
    for (j, l) in labels.iter().enumerate() {
        if l.is_empty() || labels[..j].contains(l) {
            return Err(err(hl, format!("column {} label `{l}` is empty or repeated", j + 2)));
        }
    }
    let mut time = Vec::new();
    let mut cols = vec![Vec::new(); labels.len()];
    let mut first = 0;
    for (n, l) in lines {
        if first == 0 {
            first = n;
        } else if n != first + time.len() {
            // blank lines in the data would make row → line mapping ambiguous
            return Err(err(n, "blank line inside the data".into()));
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != labels.len() + 1 {
            return Err(err(n, format!("row has {} fields; the header has {}", f.len(), labels.len() + 1)));
        }
        let t: f64 = f[0].parse().map_err(|_| err(n, format!("time `{}` is not a number", f[0])))?;
        if !t.is_finite() {
            return Err(err(n, format!("time is {}", f[0])));
        }
        if let Some(&p) = time.last() {
            if !(t > p) {
                return Err(err(n, format!("time {t} is not after the previous row's {p}")));
            }
        }
        time.push(t);
        for (j, v) in f[1..].iter().enumerate() {
            let x: f64 = v.parse().map_err(|_| err(n, format!("channel `{}`: `{v}` is not a number", labels[j])))?;
            if !x.is_finite() {
                return Err(err(n, format!("channel `{}`: value is {v}", labels[j])));
            }
            cols[j].push(x);
        }
    }
    if time.is_empty() {
        return Err(err(hl, "no data rows".into()));
    }
    Ok((time, labels, cols, first))
}

impl EmgSignals {
    /// Keeps only `channels`, in that order; an absent channel is an error naming it.
    pub fn select(&self, channels: &[String]) -> Result<EmgSignals, EmgError> {
        let mut out = EmgSignals { path: self.path.clone(), rate_hz: self.rate_hz, time_s: self.time_s.clone(), labels: Vec::new(), columns: Vec::new() };
        for c in channels {
            let j = self.labels.iter().position(|l| l == c).ok_or_else(|| EmgError::MissingChannel {
                path: self.path.clone(),
                channel: c.clone(),
                available: self.labels.join(", "),
            })?;
            out.labels.push(c.clone());
            out.columns.push(self.columns[j].clone());
        }
        Ok(out)
    }
}

/// One zero-phase Butterworth stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    /// Prototype order N (as `scipy.signal.butter(N, ...)`; a band-pass has 2N poles).
    pub order: usize,
    /// Band.
    pub band: FilterBand,
}

/// How raw EMG becomes an envelope.
#[derive(Clone, Debug, PartialEq)]
pub struct EmgRecipe {
    /// Zero-phase band-pass (or high-pass) before rectification (`None`: skipped).
    pub band_pass: Option<Stage>,
    /// Subtract each channel's mean before filtering (offset removal).
    pub remove_mean: bool,
    /// Zero-phase low-pass of the rectified signal (`None`: no envelope filter).
    pub low_pass: Option<Stage>,
    /// Electromechanical delay, s: the envelope's times are moved later by it (≥ 0).
    pub delay_s: f64,
}

impl EmgRecipe {
    /// Seed 001's recipe: band-pass 30–450 Hz, full-wave rectification, low-pass 6 Hz, each a
    /// zero-phase 2nd-order Butterworth.
    pub fn seed001() -> EmgRecipe {
        EmgRecipe {
            band_pass: Some(Stage { order: 2, band: FilterBand::BandPass(30.0, 450.0) }),
            remove_mean: false,
            low_pass: Some(Stage { order: 2, band: FilterBand::LowPass(6.0) }),
            delay_s: 0.0,
        }
    }

    /// The recipe the opensim-models notes give for the Rajagopal walking EMG (after OpenSim
    /// Moco's 3-D walking example): band-pass 50–500 Hz with a 6th-order Butterworth (taken as
    /// `butter(6, ...)`), rectification, a 4th-order 7.5 Hz low-pass, all zero-phase, then
    /// normalization to the peak. The notes' extra critically damped 15 Hz stage is not applied.
    pub fn rajagopal() -> EmgRecipe {
        EmgRecipe {
            band_pass: Some(Stage { order: 6, band: FilterBand::BandPass(50.0, 500.0) }),
            remove_mean: false,
            low_pass: Some(Stage { order: 4, band: FilterBand::LowPass(7.5) }),
            delay_s: 0.0,
        }
    }

    /// A recipe by name: `seed001` or `rajagopal`.
    pub fn named(name: &str) -> Option<EmgRecipe> {
        match name {
            "seed001" => Some(Self::seed001()),
            "rajagopal" => Some(Self::rajagopal()),
            _ => None,
        }
    }

    /// Names [`EmgRecipe::named`] knows.
    pub const NAMES: &'static [&'static str] = &["seed001", "rajagopal"];
}

/// How envelopes are scaled.
#[derive(Clone, Debug, PartialEq)]
pub enum Normalization {
    /// Left in the source's unit.
    None,
    /// Each channel divided by its own peak (max of the envelope).
    Peak,
    /// Each channel divided by its MVC value (same unit as the envelope), by channel label.
    Mvc {
        /// The MVC file (for messages).
        path: PathBuf,
        /// MVC value per channel.
        values: BTreeMap<String, f64>,
    },
}

/// Reads MVC values: lines `channel,value` (a header line `channel,mvc` is allowed; `#`
/// starts a comment). Values must be positive.
pub fn read_mvc(path: &Path) -> Result<Normalization, EmgError> {
    let text = std::fs::read_to_string(path).map_err(|source| EmgError::Io { path: path.into(), source })?;
    let err = |line: usize, message: String| EmgError::Format { path: path.into(), line, message };
    let mut values = BTreeMap::new();
    for (i, l) in text.lines().enumerate() {
        let n = i + 1;
        let l = l.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != 2 {
            return Err(err(n, format!("expected `channel,value`, found {} fields", f.len())));
        }
        let Ok(v) = f[1].parse::<f64>() else {
            if values.is_empty() && f[0].eq_ignore_ascii_case("channel") {
                continue; // header
            }
            return Err(err(n, format!("channel `{}`: MVC `{}` is not a number", f[0], f[1])));
        };
        if !(v > 0.0) || !v.is_finite() {
            return Err(err(n, format!("channel `{}`: MVC must be positive, got {v}", f[0])));
        }
        if values.insert(f[0].to_string(), v).is_some() {
            return Err(err(n, format!("channel `{}` appears twice", f[0])));
        }
    }
    if values.is_empty() {
        return Err(err(1, "no MVC values".into()));
    }
    Ok(Normalization::Mvc { path: path.into(), values })
}

/// Envelopes of the processed channels.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelopes {
    /// The EMG file they come from.
    pub path: PathBuf,
    /// Times, s (the samples' times plus the electromechanical delay).
    pub time_s: Vec<f64>,
    /// Channel labels.
    pub labels: Vec<String>,
    /// Column-major envelopes.
    pub columns: Vec<Vec<f64>>,
}

fn design(stage: &Stage, rate_hz: f64, path: &Path, channel: &str) -> Result<TransferFunction, EmgError> {
    butter(stage.order, stage.band, rate_hz).map_err(|source| EmgError::Filter { path: path.into(), channel: channel.into(), source })
}

/// Processes every channel of `signals` by `recipe`, then normalizes.
pub fn process(signals: &EmgSignals, recipe: &EmgRecipe, norm: &Normalization) -> Result<Envelopes, EmgError> {
    if !(recipe.delay_s >= 0.0) || !recipe.delay_s.is_finite() {
        return Err(EmgError::Options(format!("electromechanical delay must be ≥ 0 s, got {}", recipe.delay_s)));
    }
    let path = &signals.path;
    let first = signals.labels.first().map(String::as_str).unwrap_or("");
    let bp = recipe.band_pass.as_ref().map(|s| design(s, signals.rate_hz, path, first)).transpose()?;
    let lp = recipe.low_pass.as_ref().map(|s| design(s, signals.rate_hz, path, first)).transpose()?;
    let mut columns = Vec::with_capacity(signals.columns.len());
    for (label, raw) in signals.labels.iter().zip(&signals.columns) {
        let ferr = |source| EmgError::Filter { path: path.clone(), channel: label.clone(), source };
        let mut x = raw.clone();
        if recipe.remove_mean {
            let m = x.iter().sum::<f64>() / x.len() as f64;
            x.iter_mut().for_each(|v| *v -= m);
        }
        if let Some(tf) = &bp {
            x = tf.filtfilt(&x).map_err(ferr)?;
        }
        x.iter_mut().for_each(|v| *v = v.abs());
        if let Some(tf) = &lp {
            x = tf.filtfilt(&x).map_err(ferr)?;
        }
        let scale = match norm {
            Normalization::None => 1.0,
            Normalization::Peak => {
                let peak = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                if !(peak > 0.0) {
                    return Err(EmgError::Normalize {
                        path: path.clone(),
                        channel: label.clone(),
                        message: format!("peak of the envelope is {peak}; cannot normalize to it"),
                    });
                }
                peak
            }
            Normalization::Mvc { path: mvc_path, values } => *values.get(label).ok_or_else(|| EmgError::Normalize {
                path: mvc_path.clone(),
                channel: label.clone(),
                message: "no MVC value for this channel".into(),
            })?,
        };
        x.iter_mut().for_each(|v| *v /= scale);
        columns.push(x);
    }
    let time_s = signals.time_s.iter().map(|t| t + recipe.delay_s).collect();
    Ok(Envelopes { path: path.clone(), time_s, labels: signals.labels.clone(), columns })
}

/// Linear interpolation of `x(t)` (t increasing) at `at`; `None` outside `[t0, t_last]`.
pub fn interpolate(t: &[f64], x: &[f64], at: f64) -> Option<f64> {
    let n = t.len();
    if n == 0 || !(at >= t[0]) || !(at <= t[n - 1]) {
        return None;
    }
    let i = t.partition_point(|&ti| ti <= at);
    if i >= n {
        return Some(x[n - 1]);
    }
    let (t0, t1) = (t[i - 1], t[i]);
    let w = (at - t0) / (t1 - t0);
    Some(x[i - 1] + w * (x[i] - x[i - 1]))
}

impl Envelopes {
    /// The envelopes linearly interpolated at `times` (e.g. a motion's frames); every time
    /// must lie within the envelopes' time range.
    pub fn resample(&self, times: &[f64], times_from: &Path) -> Result<Envelopes, EmgError> {
        let mut columns: Vec<Vec<f64>> = (0..self.columns.len()).map(|_| Vec::with_capacity(times.len())).collect();
        for (row, &t) in times.iter().enumerate() {
            for (j, c) in self.columns.iter().enumerate() {
                let v = interpolate(&self.time_s, c, t).ok_or_else(|| EmgError::Format {
                    path: times_from.into(),
                    line: row + 1,
                    message: format!(
                        "frame time {t} s is outside the EMG envelope of `{}` ({} to {} s)",
                        self.labels[j],
                        self.time_s[0],
                        self.time_s[self.time_s.len() - 1]
                    ),
                })?;
                columns[j].push(v);
            }
        }
        Ok(Envelopes { path: self.path.clone(), time_s: times.to_vec(), labels: self.labels.clone(), columns })
    }

    /// The envelopes as a `.sto` table named `name`.
    pub fn to_table(&self, name: &str) -> Table {
        Table {
            name: name.into(),
            header: Vec::new(),
            in_degrees: false,
            labels: self.labels.clone(),
            time: self.time_s.clone(),
            columns: self.columns.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sig(n: usize, rate: f64, f: impl Fn(f64) -> f64) -> EmgSignals {
        let time_s: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let col = time_s.iter().map(|&t| f(t)).collect();
        EmgSignals { path: "x.csv".into(), rate_hz: rate, time_s, labels: vec!["A".into()], columns: vec![col] }
    }

    #[test]
    fn csv_errors_name_line_and_channel() {
        let e = parse_csv("time,A,B\n0,1,2\n0.001,nan,3\n", Path::new("e.csv")).unwrap_err().to_string();
        assert!(e.contains("e.csv:3") && e.contains("`A`"), "{e}");
        let e = parse_csv("", Path::new("e.csv")).unwrap_err().to_string();
        assert!(e.contains("e.csv:1") && e.contains("empty"), "{e}");
        let e = parse_csv("time,A\n", Path::new("e.csv")).unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
    }

    #[test]
    fn absent_channel_is_named() {
        let s = sig(100, 1000.0, |t| t);
        let e = s.select(&["B".into()]).unwrap_err().to_string();
        assert!(e.contains("x.csv") && e.contains("`B`") && e.contains("A"), "{e}");
    }

    #[test]
    fn cutoff_above_nyquist_names_channel() {
        let s = sig(100, 500.0, |t| t);
        let e = process(&s, &EmgRecipe::seed001(), &Normalization::Peak).unwrap_err().to_string();
        assert!(e.contains("x.csv") && e.contains("`A`") && e.contains("Nyquist"), "{e}");
    }

    #[test]
    fn rectified_sine_envelope_is_its_mean_and_peak_normalization_gives_one() {
        // |sin| of 100 Hz sampled 20 times a period, low-passed at 2 Hz: in the middle, the mean
        // of the samples over a period, (1/10) cot(pi/20) (the continuous mean is 2/pi).
        let s = sig(16000, 2000.0, |t| (2.0 * std::f64::consts::PI * 100.0 * t).sin());
        let recipe = EmgRecipe { band_pass: None, remove_mean: false, low_pass: Some(Stage { order: 2, band: FilterBand::LowPass(2.0) }), delay_s: 0.05 };
        let e = process(&s, &recipe, &Normalization::None).unwrap();
        let mid = e.columns[0][8000];
        let mean = 0.1 / (std::f64::consts::PI / 20.0).tan();
        // The 200 Hz ripple passes the twice-applied 2nd-order 2 Hz filter attenuated by (2/200)^4.
        assert!((mid - mean).abs() < 1e-8, "{mid} vs {mean}");
        assert!((e.time_s[0] - 0.05).abs() < 1e-15);
        let p = process(&s, &recipe, &Normalization::Peak).unwrap();
        let peak = p.columns[0].iter().cloned().fold(f64::MIN, f64::max);
        assert!((peak - 1.0).abs() < 1e-15);
    }

    #[test]
    fn resampling_is_linear_and_refuses_times_outside() {
        let e = Envelopes { path: "x".into(), time_s: vec![0.0, 1.0, 2.0], labels: vec!["A".into()], columns: vec![vec![0.0, 10.0, 30.0]] };
        let r = e.resample(&[0.5, 1.5, 2.0], Path::new("m.sto")).unwrap();
        assert_eq!(r.columns[0], [5.0, 20.0, 30.0]);
        let err = e.resample(&[0.5, 2.5], Path::new("m.sto")).unwrap_err().to_string();
        assert!(err.contains("m.sto:2") && err.contains("`A`"), "{err}");
    }

    #[test]
    fn mvc_normalization_needs_every_channel() {
        let s = sig(200, 1000.0, |t| t);
        let n = Normalization::Mvc { path: "mvc.csv".into(), values: BTreeMap::from([("B".to_string(), 2.0)]) };
        let recipe = EmgRecipe { band_pass: None, remove_mean: false, low_pass: None, delay_s: 0.0 };
        let e = process(&s, &recipe, &n).unwrap_err().to_string();
        assert!(e.contains("mvc.csv") && e.contains("`A`"), "{e}");
        let n = Normalization::Mvc { path: "mvc.csv".into(), values: BTreeMap::from([("A".to_string(), 2.0)]) };
        let e = process(&s, &recipe, &n).unwrap();
        assert!((e.columns[0][100] - s.columns[0][100] / 2.0).abs() < 1e-15);
    }
}
