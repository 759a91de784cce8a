//! EMG envelope against simulated activation: one figure (a panel per muscle) from the
//! `*_emg_vs_activation.csv` files `sinew emg --activations` writes into the output folder.
//!
//! File layout: a header `time,emg:<channel>:<muscle>,activation:<muscle>,...` (pairs), then one
//! row per frame (times in s, envelope in its normalized unit, activation 0..1).

use crate::figure::{render, LegendEntry, Line, Panel, Panels, Stroke, PALETTE};
use crate::plots::Plot;
use std::path::{Path, PathBuf};

/// File-name suffix of the paired series.
pub const SUFFIX: &str = "_emg_vs_activation.csv";

/// One muscle's envelope and activation.
#[derive(Clone, Debug, PartialEq)]
pub struct EmgPair {
    /// EMG channel.
    pub channel: String,
    /// Model muscle.
    pub muscle: String,
    /// Envelope per frame.
    pub emg: Vec<f64>,
    /// Activation per frame.
    pub activation: Vec<f64>,
}

/// Parses a paired-series file; errors name the file's line.
pub fn parse_pairs(text: &str, path: &Path) -> Result<(Vec<f64>, Vec<EmgPair>), String> {
    let err = |line: usize, m: String| format!("{}:{line}: {m}", path.display());
    let mut lines = text.lines().enumerate();
    let (_, head) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let cols: Vec<&str> = head.split(',').collect();
    if cols.first() != Some(&"time") || cols.len() % 2 != 1 {
        return Err(err(1, "expected `time` then pairs of `emg:<channel>:<muscle>,activation:<muscle>` columns".into()));
    }
    let mut pairs = Vec::new();
    for p in cols[1..].chunks(2) {
        let e: Vec<&str> = p[0].splitn(3, ':').collect();
        if e.len() != 3 || e[0] != "emg" || p[1] != format!("activation:{}", e[2]) {
            return Err(err(1, format!("columns `{}`, `{}` are not an emg/activation pair", p[0], p[1])));
        }
        pairs.push(EmgPair { channel: e[1].into(), muscle: e[2].into(), emg: vec![], activation: vec![] });
    }
    let mut times = Vec::new();
    for (i, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = l.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| err(i + 1, "a value is not a number".into()))?;
        if v.len() != cols.len() {
            return Err(err(i + 1, format!("{} values for {} columns", v.len(), cols.len())));
        }
        times.push(v[0]);
        for (k, p) in pairs.iter_mut().enumerate() {
            p.emg.push(v[1 + 2 * k]);
            p.activation.push(v[2 + 2 * k]);
        }
    }
    Ok((times, pairs))
}

/// The paired-series files in `dir`, sorted by name.
pub fn pair_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.ends_with(SUFFIX))).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// Draws `emg_vs_activation` into `plots_dir` from the first paired-series file of `dir`.
/// `None` if there is none; `Some(Err(warning))` if it cannot be read or drawn.
pub fn emg_plot(dir: &Path, plots_dir: &Path) -> Option<Result<Plot, String>> {
    let path = pair_files(dir).into_iter().next()?;
    Some((|| {
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let (times, pairs) = parse_pairs(&text, &path)?;
        if pairs.is_empty() || times.is_empty() {
            return Err(format!("{}: no muscles or no frames to plot", path.display()));
        }
        let (emg_c, act_c) = (PALETTE[0], PALETTE[1]);
        let panels = pairs
            .iter()
            .map(|p| Panel {
                title: format!("{} (EMG {})", p.muscle, p.channel),
                y_label: "envelope / activation".into(),
                lines: vec![
                    Line { xs: times.clone(), ys: p.emg.clone(), color: emg_c, stroke: Stroke::Solid, width: 2 },
                    Line { xs: times.clone(), ys: p.activation.clone(), color: act_c, stroke: Stroke::Dashed, width: 2 },
                ],
                y_range: None,
                hline: None,
            })
            .collect();
        let file = path.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
        let fig = Panels {
            title: "EMG envelope against simulated activation".into(),
            subtitle: file.clone(),
            x_label: "time (s)".into(),
            panels,
            columns: 3,
            panel_size: (340, 240),
            legend: vec![
                LegendEntry { color: emg_c, stroke: Stroke::Solid, label: "EMG envelope (normalized)".into() },
                LegendEntry { color: act_c, stroke: Stroke::Dashed, label: "simulated activation".into() },
            ],
        };
        let name = "emg_vs_activation".to_string();
        let svg = render(&fig, plots_dir, &name).map_err(|e| format!("plot {name}: {e}"))?;
        Ok(Plot {
            name,
            title: "EMG envelope against simulated activation".into(),
            caption: format!("Per muscle, the processed EMG envelope of its mapped channel and the simulated activation at the activation file's frames ({file}, written by `sinew emg --activations`)."),
            svg,
        })
    })())
}

/// The columns of `emg_<motion>.csv`: (channel, muscle, envelope per frame).
pub type StudyEmgColumns = Vec<(String, String, Vec<f64>)>;

/// Parses `emg_<motion>.csv` as the study output writes it (`time,emg:<channel>:<muscle>,...`,
/// then one row per frame); errors name the file's line and column.
pub fn parse_study_emg(text: &str, path: &Path) -> Result<(Vec<f64>, StudyEmgColumns), String> {
    let err = |line: usize, m: String| format!("{}:{line}: {m}", path.display());
    let mut lines = text.lines().enumerate();
    let (_, head) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let cols: Vec<&str> = head.split(',').map(str::trim).collect();
    if cols.first() != Some(&"time") {
        return Err(err(1, "the first column must be `time`".into()));
    }
    let mut out = Vec::new();
    for c in &cols[1..] {
        let e: Vec<&str> = c.splitn(3, ':').collect();
        if e.len() != 3 || e[0] != "emg" {
            return Err(err(1, format!("column `{c}` is not `emg:<channel>:<muscle>`")));
        }
        out.push((e[1].to_string(), e[2].to_string(), Vec::new()));
    }
    let mut times = Vec::new();
    for (i, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = l.split(',').collect();
        if cells.len() != cols.len() {
            return Err(err(i + 1, format!("{} values for {} columns", cells.len(), cols.len())));
        }
        let mut v = Vec::with_capacity(cells.len());
        for (k, c) in cells.iter().enumerate() {
            v.push(c.trim().parse::<f64>().map_err(|_| err(i + 1, format!("column `{}`: `{}` is not a number", cols[k], c.trim())))?);
        }
        times.push(v[0]);
        for (k, o) in out.iter_mut().enumerate() {
            o.2.push(v[k + 1]);
        }
    }
    Ok((times, out))
}

/// Pearson correlation of two equally long series (`None` if shorter than 2 or either is constant).
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len();
    if n < 2 || b.len() != n {
        return None;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n as f64, b.iter().sum::<f64>() / n as f64);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    let d = (saa * sbb).sqrt();
    (d > 0.0 && d.is_finite()).then(|| sab / d)
}

/// Draws `emg_<motion>` into `plots_dir` for each motion whose `emg_<motion>.csv` (the study's
/// `[[motion]] emg`) is in the folder: a panel per mapped muscle with the EMG envelope and the
/// muscle's activation with the best design and without a device (`series_<motion>.json`).
/// Each item is a plot or a warning.
pub fn study_emg_plots(out: &crate::data::StudyOutput, plots_dir: &Path) -> Vec<Result<Plot, String>> {
    let (emg_c, best_c, none_c) = (PALETTE[3], PALETTE[0], plotters::style::RGBColor(85, 85, 85));
    let mut plots = Vec::new();
    for s in &out.series {
        let path = out.dir.join(format!("emg_{}.csv", s.motion));
        let Ok(text) = std::fs::read_to_string(&path) else { continue };
        let r = (|| {
            let (times, cols) = parse_study_emg(&text, &path)?;
            let mut missing = Vec::new();
            let mut panels = Vec::new();
            let mut corr = Vec::new();
            for (ch, muscle, env) in &cols {
                let (Some(b), n) = (s.best.control(muscle), s.baseline.control(muscle)) else {
                    missing.push(muscle.clone());
                    continue;
                };
                let r =
                    |a: Option<&Vec<f64>>| a.filter(|a| a.len() == env.len()).and_then(|a| pearson(env, a)).map_or("–".to_string(), |r| format!("{r:.2}"));
                corr.push(format!("{muscle} {}/{}", r(Some(&b)), r(n.as_ref())));
                let mut lines = vec![
                    Line { xs: times.clone(), ys: env.clone(), color: emg_c, stroke: Stroke::Solid, width: 2 },
                    Line { xs: s.best.time.clone(), ys: b, color: best_c, stroke: Stroke::Solid, width: 2 },
                ];
                if let Some(n) = n {
                    lines.push(Line { xs: s.baseline.time.clone(), ys: n, color: none_c, stroke: Stroke::Dashed, width: 2 });
                }
                panels.push(Panel { title: format!("{muscle} (EMG {ch})"), y_label: "envelope / activation".into(), lines, y_range: None, hline: None });
            }
            if panels.is_empty() {
                return Err(format!("{}: none of its muscles ({}) is an SO control of the series", path.display(), missing.join(", ")));
            }
            let fig = Panels {
                title: format!("EMG envelope against simulated activation, motion {}", s.motion),
                subtitle: String::new(),
                x_label: "time (s)".into(),
                panels,
                columns: 4,
                panel_size: (320, 230),
                legend: vec![
                    LegendEntry { color: emg_c, stroke: Stroke::Solid, label: "EMG envelope (peak = 1)".into() },
                    LegendEntry { color: best_c, stroke: Stroke::Solid, label: "activation, best design".into() },
                    LegendEntry { color: none_c, stroke: Stroke::Dashed, label: "activation, no device".into() },
                ],
            };
            let name = format!("emg_{}", s.motion);
            let svg = render(&fig, plots_dir, &name).map_err(|e| format!("plot {name}: {e}"))?;
            let not = if missing.is_empty() { String::new() } else { format!(" Not drawn (no activation in the series): {}.", missing.join(", ")) };
            Ok(Plot {
                name,
                title: format!("EMG against simulated activation ({})", s.motion),
                caption: format!(
                    "Per mapped muscle, the processed EMG envelope of its channel (normalized to the channel's peak, resampled to the motion's frames; emg_{}.csv) and the static-optimization activation with the best design and without a device. Pearson r of envelope and activation (best design/no device): {}.{not}",
                    s.motion,
                    corr.join(", ")
                ),
                svg,
            })
        })();
        plots.push(r);
    }
    plots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_pairs_and_names_bad_lines() {
        let (t, p) = parse_pairs("time,emg:TA:tibant_r,activation:tibant_r\n0,0.1,0.2\n0.01,0.3,0.4\n", Path::new("x.csv")).unwrap();
        assert_eq!(t, [0.0, 0.01]);
        assert_eq!(p[0].emg, [0.1, 0.3]);
        assert_eq!(p[0].activation, [0.2, 0.4]);
        let e = parse_pairs("time,emg:TA:tibant_r,activation:tibant_r\n0,0.1\n", Path::new("x.csv")).unwrap_err();
        assert!(e.contains("x.csv:2"), "{e}");
        let e = parse_pairs("time,emg:TA:a,activation:b\n", Path::new("x.csv")).unwrap_err();
        assert!(e.contains("x.csv:1"), "{e}");
    }

    #[test]
    fn pearson_values() {
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.5]).unwrap() - 0.9979487157886733).abs() < 1e-12); // numpy.corrcoef
        assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(pearson(&[1.0, 1.0], &[1.0, 2.0]), None);
    }

    #[test]
    fn study_emg_file_errors_name_line_and_column() {
        let (t, c) = parse_study_emg("time,emg:TA:tibant_r\n0.5,0.1\n0.51,0.2\n", Path::new("emg_walk.csv")).unwrap();
        assert_eq!(t, [0.5, 0.51]);
        assert_eq!(c[0], ("TA".to_string(), "tibant_r".to_string(), vec![0.1, 0.2]));
        let e = parse_study_emg("time,emg:TA:tibant_r\n0.5,x\n", Path::new("emg_walk.csv")).unwrap_err();
        assert!(e.contains("emg_walk.csv:2") && e.contains("emg:TA:tibant_r"), "{e}");
        let e = parse_study_emg("time,TA\n", Path::new("emg_walk.csv")).unwrap_err();
        assert!(e.contains("emg_walk.csv:1") && e.contains("`TA`"), "{e}");
        let e = parse_study_emg("time,emg:TA:tibant_r\n0.5,1,2\n", Path::new("emg_walk.csv")).unwrap_err();
        assert!(e.contains("emg_walk.csv:2"), "{e}");
    }

    #[test]
    fn draws_the_figure() {
        let d = std::env::temp_dir().join(format!("sinew_report_emg_{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let mut s = String::from("time,emg:TA:tibant_r,activation:tibant_r,emg:SOL:soleus_r,activation:soleus_r\n");
        for i in 0..50 {
            let t = i as f64 * 0.02;
            s.push_str(&format!("{t},{},{},{},{}\n", (t * 6.0).sin().abs(), (t * 6.0 + 0.3).sin().abs(), t, 1.0 - t));
        }
        std::fs::write(d.join("trial_emg_vs_activation.csv"), s).unwrap();
        let p = emg_plot(&d, &d).unwrap().unwrap();
        assert!(p.svg.contains("<svg") && p.svg.contains("soleus_r"));
        assert!(d.join("emg_vs_activation.png").is_file());
        assert!(emg_plot(&d.join("nothing"), &d).is_none());
    }
}
