//! EMG envelopes against simulated activations: a channel → muscles map, and per muscle the
//! Pearson correlation, the RMS difference and the onset times (first upward crossing of a
//! fraction of each signal's own peak, linearly interpolated between samples).

use super::{interpolate, EmgError, Envelopes};
use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};

/// One line of a muscle map: an EMG channel and the model muscles it stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct MapEntry {
    /// EMG channel label.
    pub channel: String,
    /// Model muscle names (at least one).
    pub muscles: Vec<String>,
    /// 1-based line in the map file.
    pub line: usize,
}

/// Which muscles each EMG channel is compared with.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleMap {
    /// The map file (or `<identity>` when built from channel names).
    pub path: PathBuf,
    /// Entries in file order.
    pub entries: Vec<MapEntry>,
}

impl MuscleMap {
    /// Reads a map: one line per channel, `channel,muscle[,muscle...]` (muscles may also be
    /// separated by `;`); an optional header line starting with `channel`; `#` comments.
    pub fn read(path: &Path) -> Result<MuscleMap, EmgError> {
        let text = std::fs::read_to_string(path).map_err(|source| EmgError::Io { path: path.into(), source })?;
        Self::parse(&text, path)
    }

    /// Parses map text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<MuscleMap, EmgError> {
        let err = |line: usize, message: String| EmgError::Format { path: path.into(), line, message };
        let mut entries: Vec<MapEntry> = Vec::new();
        for (i, l) in text.lines().enumerate() {
            let n = i + 1;
            let l = l.split('#').next().unwrap_or("").trim();
            if l.is_empty() {
                continue;
            }
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            if entries.is_empty() && f[0].eq_ignore_ascii_case("channel") {
                continue;
            }
            let muscles: Vec<String> = f[1..].iter().flat_map(|s| s.split(';')).map(str::trim).filter(|s| !s.is_empty()).map(String::from).collect();
            if f[0].is_empty() {
                return Err(err(n, "empty channel name".into()));
            }
            if muscles.is_empty() {
                return Err(err(n, format!("channel `{}` maps to no muscle", f[0])));
            }
            if let Some(prev) = entries.iter().find(|e| e.channel == f[0]) {
                return Err(err(n, format!("channel `{}` already mapped on line {}", f[0], prev.line)));
            }
            entries.push(MapEntry { channel: f[0].to_string(), muscles, line: n });
        }
        if entries.is_empty() {
            return Err(err(1, "the muscle map has no entries".into()));
        }
        Ok(MuscleMap { path: path.into(), entries })
    }

    /// The map that pairs every channel with the muscle of the same name.
    pub fn identity(channels: &[String]) -> MuscleMap {
        MuscleMap {
            path: "<identity>".into(),
            entries: channels.iter().enumerate().map(|(i, c)| MapEntry { channel: c.clone(), muscles: vec![c.clone()], line: i + 1 }).collect(),
        }
    }

    /// Checks every muscle against `known` (e.g. the activation file's columns, read from
    /// `known_from`): an unknown muscle is an error naming the map line and the muscle.
    pub fn check_muscles(&self, known: &[String], known_from: &Path) -> Result<(), EmgError> {
        for e in &self.entries {
            for m in &e.muscles {
                if !known.contains(m) {
                    return Err(EmgError::Format {
                        path: self.path.clone(),
                        line: e.line,
                        message: format!("channel `{}`: muscle `{m}` is not in {}", e.channel, known_from.display()),
                    });
                }
            }
        }
        Ok(())
    }

    /// The channels the map names, in order.
    pub fn channels(&self) -> Vec<String> {
        self.entries.iter().map(|e| e.channel.clone()).collect()
    }
}

/// Pearson correlation of two equally long series; `None` if shorter than 2 or either is
/// constant.
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len();
    if n < 2 || b.len() != n {
        return None;
    }
    let ma = a.iter().sum::<f64>() / n as f64;
    let mb = b.iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if !(saa > 0.0) || !(sbb > 0.0) {
        return None;
    }
    Some((sab / (saa.sqrt() * sbb.sqrt())).clamp(-1.0, 1.0))
}

/// Root mean square of `a - b`; `None` if empty or of different lengths.
pub fn rms_difference(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.is_empty() || a.len() != b.len() {
        return None;
    }
    Some((a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt())
}

/// Onset: the first time `x(t)` rises through `fraction` × its peak (linear interpolation
/// between samples). A series that starts at or above the threshold counts only after it
/// has fallen below it. `None` if it never rises through it (or its peak is not positive).
pub fn onset_time(t: &[f64], x: &[f64], fraction: f64) -> Option<f64> {
    let peak = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(peak > 0.0) {
        return None;
    }
    let thr = fraction * peak;
    for i in 1..x.len().min(t.len()) {
        if x[i - 1] < thr && x[i] >= thr {
            let w = (thr - x[i - 1]) / (x[i] - x[i - 1]);
            return Some(t[i - 1] + w * (t[i] - t[i - 1]));
        }
    }
    None
}

/// The comparison of one channel with one muscle, over the frames of the activation file
/// that the envelope covers.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleComparison {
    /// EMG channel.
    pub channel: String,
    /// Model muscle.
    pub muscle: String,
    /// Frames compared.
    pub frames: usize,
    /// Pearson correlation (None: fewer than 2 frames or a constant series).
    pub pearson_r: Option<f64>,
    /// RMS of envelope − activation (envelope in its normalized unit).
    pub rms_difference: Option<f64>,
    /// Onset of the envelope, s.
    pub emg_onset_s: Option<f64>,
    /// Onset of the activation, s.
    pub activation_onset_s: Option<f64>,
}

impl MuscleComparison {
    /// Envelope onset minus activation onset, s.
    pub fn onset_difference_s(&self) -> Option<f64> {
        Some(self.emg_onset_s? - self.activation_onset_s?)
    }
}

/// Compares `env` (every mapped channel must be there) with the activations in `act` (read
/// from `act_path`; every mapped muscle must be a column), at the activation frames inside
/// the envelope's time range. `onset_fraction` is the onset threshold as a fraction of peak.
pub fn compare(env: &Envelopes, act: &Table, act_path: &Path, map: &MuscleMap, onset_fraction: f64) -> Result<Vec<MuscleComparison>, EmgError> {
    if !(onset_fraction > 0.0 && onset_fraction < 1.0) {
        return Err(EmgError::Options(format!("onset threshold must be a fraction in (0, 1), got {onset_fraction}")));
    }
    map.check_muscles(&act.labels, act_path)?;
    let mut out = Vec::new();
    for e in &map.entries {
        let j = env.labels.iter().position(|l| *l == e.channel).ok_or_else(|| EmgError::MissingChannel {
            path: env.path.clone(),
            channel: e.channel.clone(),
            available: env.labels.join(", "),
        })?;
        let mut t = Vec::new();
        let mut x = Vec::new();
        let mut rows = Vec::new();
        for (row, &ti) in act.time.iter().enumerate() {
            if let Some(v) = interpolate(&env.time_s, &env.columns[j], ti) {
                t.push(ti);
                x.push(v);
                rows.push(row);
            }
        }
        for m in &e.muscles {
            let c = &act.columns[act.column_index(m).expect("checked above")];
            let y: Vec<f64> = rows.iter().map(|&r| c[r]).collect();
            out.push(MuscleComparison {
                channel: e.channel.clone(),
                muscle: m.clone(),
                frames: t.len(),
                pearson_r: pearson(&x, &y),
                rms_difference: rms_difference(&x, &y),
                emg_onset_s: onset_time(&t, &x, onset_fraction),
                activation_onset_s: onset_time(&t, &y, onset_fraction),
            });
        }
    }
    Ok(out)
}

/// One muscle's envelope and activation at common frames.
#[derive(Clone, Debug, PartialEq)]
pub struct MusclePair {
    /// EMG channel.
    pub channel: String,
    /// Model muscle.
    pub muscle: String,
    /// Envelope per frame.
    pub emg: Vec<f64>,
    /// Activation per frame.
    pub activation: Vec<f64>,
}

/// Envelope and activation of every mapped muscle at the activation frames the envelope
/// covers: the frame times and one [`MusclePair`] per muscle. Call after [`compare`] (which
/// checks the map).
pub fn paired_series(env: &Envelopes, act: &Table, map: &MuscleMap) -> (Vec<f64>, Vec<MusclePair>) {
    let (t0, t1) = (env.time_s[0], env.time_s[env.time_s.len() - 1]);
    let rows: Vec<usize> = (0..act.time.len()).filter(|&r| act.time[r] >= t0 && act.time[r] <= t1).collect();
    let times: Vec<f64> = rows.iter().map(|&r| act.time[r]).collect();
    let mut out = Vec::new();
    for e in &map.entries {
        let Some(j) = env.labels.iter().position(|l| *l == e.channel) else { continue };
        let x: Vec<f64> = times.iter().map(|&t| interpolate(&env.time_s, &env.columns[j], t).unwrap_or(f64::NAN)).collect();
        for m in &e.muscles {
            let Some(c) = act.column_index(m) else { continue };
            out.push(MusclePair {
                channel: e.channel.clone(),
                muscle: m.clone(),
                emg: x.clone(),
                activation: rows.iter().map(|&r| act.columns[c][r]).collect(),
            });
        }
    }
    (times, out)
}

/// Writes [`paired_series`] as CSV: `time`, then per muscle `emg:<channel>:<muscle>` and
/// `activation:<muscle>` (what the study report plots).
pub fn write_pairs_csv(times: &[f64], pairs: &[MusclePair], w: &mut impl std::io::Write) -> std::io::Result<()> {
    write!(w, "time")?;
    for p in pairs {
        write!(w, ",emg:{}:{m},activation:{m}", p.channel, m = p.muscle)?;
    }
    writeln!(w)?;
    for (k, t) in times.iter().enumerate() {
        write!(w, "{t:.6}")?;
        for p in pairs {
            write!(w, ",{:.8},{:.8}", p.emg[k], p.activation[k])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes the comparison as CSV (`channel,muscle,frames,pearson_r,rms_difference,
/// emg_onset_s,activation_onset_s,onset_difference_s`); undefined values are empty fields.
pub fn write_csv(rows: &[MuscleComparison], w: &mut impl std::io::Write) -> std::io::Result<()> {
    let f = |v: Option<f64>| v.map(|x| format!("{x:.10}")).unwrap_or_default();
    writeln!(w, "channel,muscle,frames,pearson_r,rms_difference,emg_onset_s,activation_onset_s,onset_difference_s")?;
    for r in rows {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{}",
            r.channel,
            r.muscle,
            r.frames,
            f(r.pearson_r),
            f(r.rms_difference),
            f(r.emg_onset_s),
            f(r.activation_onset_s),
            f(r.onset_difference_s())
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|i| i as f64 * dt).collect()
    }

    #[test]
    fn pearson_of_phase_shifted_sines_is_the_cosine_of_the_shift() {
        // Over whole periods, corr(sin(wt), sin(wt + phi)) = cos(phi).
        let n = 10_000;
        let t = grid(n, 1.0 / n as f64);
        for phi in [0.0, 0.3, PI / 2.0, 2.0, PI] {
            let a: Vec<f64> = t.iter().map(|&x| (2.0 * PI * x).sin()).collect();
            let b: Vec<f64> = t.iter().map(|&x| 3.0 * (2.0 * PI * x + phi).sin() + 7.0).collect();
            let r = pearson(&a, &b).unwrap();
            assert!((r - phi.cos()).abs() < 1e-9, "phi {phi}: r {r}");
        }
        assert_eq!(pearson(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
    }

    #[test]
    fn rms_difference_of_sines_is_known() {
        // sin(wt) - sin(wt + phi) has amplitude 2 sin(phi/2), RMS sqrt(2) sin(phi/2).
        let n = 10_000;
        let t = grid(n, 1.0 / n as f64);
        let phi: f64 = 1.1;
        let a: Vec<f64> = t.iter().map(|&x| (2.0 * PI * x).sin()).collect();
        let b: Vec<f64> = t.iter().map(|&x| (2.0 * PI * x + phi).sin()).collect();
        let r = rms_difference(&a, &b).unwrap();
        assert!((r - 2f64.sqrt() * (phi / 2.0).sin()).abs() < 1e-9, "{r}");
        assert_eq!(rms_difference(&[1.0, 2.0, 3.0], &[0.0, 0.0, 0.0]), Some((14.0f64 / 3.0).sqrt()));
    }

    #[test]
    fn onset_of_a_ramp_is_interpolated() {
        // x = max(0, t - 0.2) * 2 on 0..1 s: peak 1.6, 25 % threshold 0.4 reached at t = 0.4.
        let t = grid(11, 0.1);
        let x: Vec<f64> = t.iter().map(|&s| 2.0 * (s - 0.2f64).max(0.0)).collect();
        let o = onset_time(&t, &x, 0.25).unwrap();
        assert!((o - 0.4).abs() < 1e-12, "{o}");
        // 30 %: 0.48 at t = 0.44, between samples.
        let o = onset_time(&t, &x, 0.3).unwrap();
        assert!((o - 0.44).abs() < 1e-12, "{o}");
        // Starting high, falling, rising again: the second rise counts.
        let y = [1.0, 0.0, 0.0, 1.0];
        assert_eq!(onset_time(&[0.0, 1.0, 2.0, 3.0], &y, 0.5), Some(2.5));
        assert_eq!(onset_time(&[0.0, 1.0], &[0.0, 0.0], 0.5), None);
    }

    #[test]
    fn compare_reports_shifted_onset_and_perfect_correlation() {
        let t = grid(101, 0.01);
        let bump = |s: f64, c: f64| (-((s - c) / 0.1).powi(2)).exp();
        let env = Envelopes { path: "e.anc".into(), time_s: t.clone(), labels: vec!["TA".into()], columns: vec![t.iter().map(|&s| bump(s, 0.5)).collect()] };
        let act = Table {
            name: "act".into(),
            header: vec![],
            in_degrees: false,
            labels: vec!["tibant_r".into(), "soleus_r".into()],
            time: t.clone(),
            columns: vec![t.iter().map(|&s| bump(s, 0.5)).collect(), t.iter().map(|&s| bump(s, 0.6)).collect()],
        };
        let map = MuscleMap::parse("channel,muscles\nTA,tibant_r;soleus_r\n", Path::new("map.csv")).unwrap();
        let rows = compare(&env, &act, Path::new("a.sto"), &map, 0.5).unwrap();
        assert_eq!(rows.len(), 2);
        assert!((rows[0].pearson_r.unwrap() - 1.0).abs() < 1e-12);
        assert!(rows[0].rms_difference.unwrap() < 1e-15);
        assert!(rows[0].onset_difference_s().unwrap().abs() < 1e-12);
        // The soleus bump is 0.1 s later on the same grid: the onset difference is -0.1 s.
        assert!((rows[1].onset_difference_s().unwrap() + 0.1).abs() < 1e-9, "{:?}", rows[1]);
        let mut s = Vec::new();
        write_csv(&rows, &mut s).unwrap();
        assert!(String::from_utf8(s).unwrap().starts_with("channel,muscle,frames"));
    }

    #[test]
    fn unknown_muscle_names_map_line_and_muscle() {
        let map = MuscleMap::parse("# map\nTA,tibant_r\nSOL,soleus_x\n", Path::new("map.csv")).unwrap();
        let e = map.check_muscles(&["tibant_r".into(), "soleus_r".into()], Path::new("a.sto")).unwrap_err().to_string();
        assert!(e.contains("map.csv:3") && e.contains("`soleus_x`") && e.contains("`SOL`") && e.contains("a.sto"), "{e}");
        let e = MuscleMap::parse("TA,\n", Path::new("map.csv")).unwrap_err().to_string();
        assert!(e.contains("map.csv:1"), "{e}");
    }
}
