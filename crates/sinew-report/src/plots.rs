//! The report's plots, built from a study's output folder.

use crate::contour::Surface;
use crate::data::{Design, MotionSeries, StudyOutput};
use crate::figure::{fmt_num, render, Figure, Heatmap, LegendEntry, Line, Panel, Panels, Stroke, PALETTE};
use plotters::style::RGBColor;
use std::path::Path;

/// A rendered plot.
#[derive(Clone, Debug)]
pub struct Plot {
    /// File stem in `plots/` (`<name>.svg`, `<name>.png`).
    pub name: String,
    /// Heading.
    pub title: String,
    /// What it shows and how to read it.
    pub caption: String,
    /// The SVG text.
    pub svg: String,
}

const BEST: RGBColor = PALETTE[0];
const BASE: RGBColor = RGBColor(85, 85, 85);
/// Largest number of distinct values per variable still drawn as grid cells.
const MAX_GRID: usize = 200;
/// Bins per axis for scattered (GA/CMA-ES) designs.
const BINS: usize = 20;

fn file_safe(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

fn unique_sorted(vals: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = vals.filter(|v| v.is_finite()).collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v.dedup_by(|a, b| close(*a, *b));
    v
}

/// A surface of `value` over variables `i` and `j`: grid nodes when the designs lie on a grid,
/// else `BINS` x `BINS` bins; each node holds the minimum over the designs that fall on it.
/// Returns the surface and whether it was binned.
fn surface_of(out: &StudyOutput, i: usize, j: usize, value: &dyn Fn(&Design) -> f64) -> (Surface, bool) {
    let ds = &out.results.designs;
    let ux = unique_sorted(ds.iter().map(|d| d.x[i]));
    let uy = unique_sorted(ds.iter().map(|d| d.x[j]));
    let gridded = !out.study.is_iterative() && ux.len() <= MAX_GRID && uy.len() <= MAX_GRID;
    let bins = |k: usize, u: &[f64]| -> (Vec<f64>, f64, f64) {
        let name = &out.results.variables[k];
        let (lo, hi) = out
            .study
            .variable(name)
            .and_then(|v| v.range)
            .map(|r| (r[0].min(r[1]), r[0].max(r[1])))
            .unwrap_or((u.first().copied().unwrap_or(0.0), u.last().copied().unwrap_or(1.0)));
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
        let w = (hi - lo) / BINS as f64;
        ((0..BINS).map(|b| lo + (b as f64 + 0.5) * w).collect(), lo, w)
    };
    let (xs, ys, index): (Vec<f64>, Vec<f64>, Box<NodeOf>) = if gridded {
        let (ux2, uy2) = (ux.clone(), uy.clone());
        let find = move |u: &[f64], v: f64| u.iter().position(|w| close(*w, v));
        (ux, uy, Box::new(move |a, b| Some((find(&ux2, a)?, find(&uy2, b)?))))
    } else {
        let (bx, xlo, xw) = bins(i, &ux);
        let (by, ylo, yw) = bins(j, &uy);
        let idx = move |v: f64, lo: f64, w: f64| if v.is_finite() { Some((((v - lo) / w).floor().max(0.0) as usize).min(BINS - 1)) } else { None };
        (bx, by, Box::new(move |a, b| Some((idx(a, xlo, xw)?, idx(b, ylo, yw)?))))
    };
    let mut z = vec![vec![f64::NAN; ys.len()]; xs.len()];
    for d in ds {
        if let Some((a, b)) = index(d.x[i], d.x[j]) {
            let v = value(d);
            // Keep the smallest value (the node starts as NaN).
            if v.is_finite() && (z[a][b].is_nan() || v < z[a][b]) {
                z[a][b] = v;
            }
        }
    }
    (Surface { xs, ys, z }, !gridded)
}

/// Two significant digits.
fn fmt_sig2(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return fmt_num(v);
    }
    let d = (1 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{v:.d$}")
}

/// The node of a design's two variable values.
type NodeOf = dyn Fn(f64, f64) -> Option<(usize, usize)>;

fn pairs(n: usize) -> Vec<(usize, usize)> {
    let mut p = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            p.push((i, j));
        }
    }
    p.truncate(6);
    p
}

fn search_name(s: &str) -> &str {
    match s {
        "ga" => "genetic-algorithm",
        "cmaes" => "CMA-ES",
        "grid" => "grid",
        other => other,
    }
}

/// Builds every plot, writing `<name>.svg` and `<name>.png` into `plots_dir`. Plots that cannot
/// be drawn are reported in the returned warnings.
/// Collects rendered plots and the warnings of plots that failed.
struct Sink<'a> {
    dir: &'a Path,
    plots: Vec<Plot>,
    warnings: Vec<String>,
}

impl Sink<'_> {
    fn add<F: Figure>(&mut self, name: String, title: String, caption: String, fig: F) {
        match render(&fig, self.dir, &name) {
            Ok(svg) => self.plots.push(Plot { name, title, caption, svg }),
            Err(e) => self.warnings.push(format!("plot {name}: {e:#}")),
        }
    }
}

/// Builds every plot, writing `<name>.svg` and `<name>.png` into `plots_dir`. Plots that cannot
/// be drawn are reported in the returned warnings.
pub fn make_plots(out: &StudyOutput, plots_dir: &Path) -> (Vec<Plot>, Vec<String>) {
    let mut sink = Sink { dir: plots_dir, plots: Vec::new(), warnings: Vec::new() };
    let res = &out.results;
    let nv = res.variables.len();
    let best = out.best_design();
    let objective = out.study.objective.clone().unwrap_or_else(|| res.objective.clone());
    let n_designs = res.designs.len();
    // The no-device level (1 for ratio objectives).
    let level = out.no_device_score();
    let lv = level.map(fmt_num).unwrap_or_else(|| "?".into());
    let norm = if level == Some(1.0) { format!("{objective} relative to no device") } else { format!("{objective} objective") };
    let score_axis = match level {
        Some(l) => format!("score ({} = no device; lower is better)", fmt_num(l)),
        None => "score (lower is better)".into(),
    };
    let level_label = format!("score = {lv} (no device)");

    // Cost surfaces.
    for (i, j) in pairs(nv) {
        let (surf, binned) = surface_of(out, i, j, &|d| d.score);
        let (lo, hi) = surf.range().unwrap_or((f64::NAN, f64::NAN));
        let crosses = level.is_some_and(|l| lo < l && hi > l);
        let mut sub = format!("{norm}, {n_designs} designs");
        if nv > 2 {
            sub.push_str("; minimum over the other variables");
        }
        if binned {
            sub.push_str(&format!("; best per cell of a {BINS} x {BINS} binning"));
        }
        if let (false, true, Some(l)) = (crosses, lo.is_finite(), level) {
            sub.push_str(&if hi <= l {
                format!("; every design is at or below the no-device level {lv}")
            } else {
                format!("; no design goes below the no-device level {lv}")
            });
            let _ = l;
        }
        let marker = best.map(|b| ((b.x[i], b.x[j]), format!("best design #{}: score {}", b.id, fmt_num(b.score))));
        let (vi, vj) = (&res.variables[i], &res.variables[j]);
        // When a few bad designs stretch the colour range, a second map zooms the colours onto
        // the designs near and below the no-device level.
        let zoom = match level {
            Some(l) if crosses && hi - l > 4.0 * (l - lo) => Some(l + 2.0 * (l - lo)),
            _ => None,
        };
        let missing_label = if binned { "grey: no design evaluated in the cell" } else { "grey: no finite score" }.to_string();
        let zoomed = zoom.map(|cap| Heatmap {
            title: format!("Cost surface (zoomed colours): score over {vi} and {vj}"),
            subtitle: format!("{sub}; colours saturate at {}", fmt_num(cap)),
            x_label: out.variable_label(i),
            y_label: out.variable_label(j),
            surface: surf.clone(),
            value_label: score_axis.clone(),
            level: level.map(|l| (l, format!("score = {} (no-device level)", fmt_num(l)))),
            marker: marker.clone(),
            points: if binned { res.designs.iter().map(|d| (d.x[i], d.x[j])).collect() } else { vec![] },
            points_label: "evaluated designs".into(),
            value_range: Some((lo, cap)),
            missing_label: missing_label.clone(),
        });
        let fig = Heatmap {
            missing_label,
            title: format!("Cost surface: score over {vi} and {vj}"),
            subtitle: sub,
            x_label: out.variable_label(i),
            y_label: out.variable_label(j),
            surface: surf,
            value_label: score_axis.clone(),
            level: level.filter(|_| crosses).map(|l| (l, format!("score = {} (no-device level)", fmt_num(l)))),
            marker,
            points: if binned { res.designs.iter().map(|d| (d.x[i], d.x[j])).collect() } else { vec![] },
            points_label: "evaluated designs".into(),
            value_range: None,
        };
        let caption = format!(
            "{} over {vi} and {vj}. {} The red circle marks the best design.",
            if level == Some(1.0) {
                "Normalized cost (score = the objective with the device divided by its value without; 1 = no device, below 1 = the device helps)"
            } else {
                "Cost (score; lower is better)"
            },
            match (crosses, level) {
                (true, _) => format!("The black line is the no-device level {lv}: designs on its low side beat no device."),
                (false, Some(l)) if hi <= l => format!("Every design scores at or below the no-device level {lv}, so there is no level line."),
                (false, Some(_)) => format!("No design scores below the no-device level {lv}, so there is no level line."),
                (false, None) => String::new(),
            }
        );
        sink.add(format!("surface_{}_{}", file_safe(vi), file_safe(vj)), format!("Cost surface over {vi} and {vj}"), caption, fig);
        if let (Some(z), Some(cap)) = (zoomed, zoom) {
            sink.add(
                format!("surface_{}_{}_zoom", file_safe(vi), file_safe(vj)),
                format!("Cost surface over {vi} and {vj}, colours zoomed near the no-device level"),
                format!("The same surface with the colour scale ending at {}: every score above it is drawn in the top colour, so the differences among the designs that help stand out.", fmt_num(cap)),
                z,
            );
        }
    }

    // One variable: score against it.
    if nv == 1 {
        let mut pts: Vec<(f64, f64)> = res.designs.iter().map(|d| (d.x[0], d.score)).filter(|p| p.1.is_finite()).collect();
        pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        let stroke = if out.study.is_iterative() { Stroke::Dots } else { Stroke::Solid };
        let fig = Panels {
            title: format!("Score over {}", res.variables[0]),
            subtitle: format!("{norm}, {n_designs} designs"),
            x_label: out.variable_label(0),
            panels: vec![Panel {
                title: String::new(),
                y_label: score_axis.clone(),
                lines: std::iter::once(Line { xs: pts.iter().map(|p| p.0).collect(), ys: pts.iter().map(|p| p.1).collect(), color: BEST, stroke, width: 2 })
                    .chain(best.map(|b| Line { xs: vec![b.x[0]], ys: vec![b.score], color: RGBColor(214, 39, 40), stroke: Stroke::Dots, width: 7 }))
                    .collect(),
                y_range: None,
                hline: level,
            }],
            columns: 1,
            panel_size: (1000, 420),
            legend: vec![
                LegendEntry { color: BEST, stroke, label: "score".into() },
                LegendEntry {
                    color: RGBColor(214, 39, 40),
                    stroke: Stroke::Dots,
                    label: best.map(|b| format!("best design #{}: score {}", b.id, fmt_num(b.score))).unwrap_or_default(),
                },
                LegendEntry { color: RGBColor(110, 110, 110), stroke: Stroke::Solid, label: level_label.clone() },
            ],
        };
        sink.add(
            format!("score_{}", file_safe(&res.variables[0])),
            format!("Score over {}", res.variables[0]),
            "Score of each design against the single design variable; the grey line is the no-device level.".into(),
            fig,
        );
    }

    // Failed frames.
    if res.designs.iter().any(|d| d.failed_frames() > 0.0) {
        for (i, j) in pairs(nv).into_iter().take(1) {
            let (surf, binned) = surface_of(out, i, j, &|d| d.failed_frames());
            let (vi, vj) = (&res.variables[i], &res.variables[j]);
            let fig = Heatmap {
                title: format!("Failed frames over {vi} and {vj}"),
                subtitle: format!("frames static optimization did not solve, summed over motions{}", if binned { "; fewest per cell" } else { "" }),
                x_label: out.variable_label(i),
                y_label: out.variable_label(j),
                surface: surf,
                value_label: "failed frames".into(),
                level: None,
                marker: best.map(|b| ((b.x[i], b.x[j]), format!("best design #{}: {} failed frames", b.id, fmt_num(b.failed_frames())))),
                points: vec![],
                points_label: String::new(),
                value_range: None,
                missing_label: if binned { "grey: no design evaluated in the cell" } else { "grey: no value" }.into(),
            };
            sink.add(
                format!("failed_frames_{}_{}", file_safe(vi), file_safe(vj)),
                format!("Failed frames over {vi} and {vj}"),
                "Frames at which static optimization found no solution (muscles cannot produce the motion with that design). Scores of designs with many more failed frames than their neighbours are less trustworthy.".into(),
                fig,
            );
        }
    }

    // Convergence (GA/CMA-ES), or ranked scores (grids).
    let scores: Vec<f64> = res.designs.iter().map(|d| d.score).collect();
    if scores.iter().any(|s| s.is_finite()) {
        let (title, sub, xl, lines, legend, caption) = if out.study.is_iterative() {
            let xs: Vec<f64> = (1..=scores.len()).map(|k| k as f64).collect();
            let mut m = f64::INFINITY;
            let bsf: Vec<f64> = scores
                .iter()
                .map(|s| {
                    if s.is_finite() {
                        m = m.min(*s);
                    }
                    if m.is_finite() {
                        m
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            (
                format!("Convergence of the {} search", search_name(&out.study.search)),
                format!("{} evaluations; best so far {}", scores.len(), fmt_num(m)),
                "evaluation".to_string(),
                vec![Line { xs: xs.clone(), ys: scores.clone(), color: RGBColor(150, 150, 150), stroke: Stroke::Dots, width: 2 }, Line { xs, ys: bsf, color: BEST, stroke: Stroke::Solid, width: 3 }],
                vec![
                    LegendEntry { color: RGBColor(150, 150, 150), stroke: Stroke::Dots, label: "score of each evaluation".into() },
                    LegendEntry { color: BEST, stroke: Stroke::Solid, label: "best so far".into() },
                    LegendEntry { color: RGBColor(110, 110, 110), stroke: Stroke::Solid, label: level_label.clone() },
                ],
                "Score of each evaluated design in evaluation order (design id), and the best score found so far. A flat best-so-far line at the end means the search has converged.".to_string(),
            )
        } else {
            let mut s: Vec<f64> = scores.iter().copied().filter(|s| s.is_finite()).collect();
            s.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let better = s.iter().filter(|&&v| level.is_some_and(|l| v < l)).count();
            let xs: Vec<f64> = (1..=s.len()).map(|k| k as f64).collect();
            (
                "Designs ranked by score".to_string(),
                match level {
                    Some(_) => format!("{} of {} designs beat no device (score < {lv})", better, s.len()),
                    None => format!("{} designs", s.len()),
                },
                "rank".to_string(),
                vec![Line { xs, ys: s, color: BEST, stroke: Stroke::Solid, width: 2 }],
                vec![
                    LegendEntry { color: BEST, stroke: Stroke::Solid, label: "score, sorted".into() },
                    LegendEntry { color: RGBColor(110, 110, 110), stroke: Stroke::Solid, label: level_label.clone() },
                ],
                "Every grid design's score, sorted from best to worst: how many designs help, and how much the best ones differ.".to_string(),
            )
        };
        let name = if out.study.is_iterative() { "convergence" } else { "ranked_scores" };
        let fig = Panels {
            title: title.clone(),
            subtitle: sub,
            x_label: xl,
            panels: vec![Panel { title: String::new(), y_label: score_axis.clone(), lines, y_range: None, hline: level }],
            columns: 1,
            panel_size: (1000, 420),
            legend,
        };
        sink.add(name.into(), title, caption, fig);
    }

    // Time series per motion.
    let best_id = best.map(|b| format!("#{}", b.id)).unwrap_or_default();
    for ms in &out.series {
        series_plots(out, ms, &best_id, &mut sink);
    }
    (sink.plots, sink.warnings)
}

fn series_plots(out: &StudyOutput, ms: &MotionSeries, best_id: &str, sink: &mut Sink<'_>) {
    let m = &ms.motion;
    let mf = file_safe(m);
    let legend = vec![
        LegendEntry { color: BEST, stroke: Stroke::Solid, label: format!("best design {best_id}") },
        LegendEntry { color: BASE, stroke: Stroke::Dashed, label: "no device (baseline)".into() },
    ];
    let (bs, b0) = (&ms.best, &ms.baseline);

    // Devices.
    for (di, dname) in bs.device_names.iter().enumerate() {
        let kind = out.study.device_kind(dname);
        let (force_label, length_label) = match kind {
            "joint_assist" => ("moment (N m)", "coordinate (rad or m)"),
            "body_force" => ("force (N)", "length (m)"),
            "cable" | "exotendon" => ("tension (N)", "path length (m)"),
            _ => ("force (N)", "length (m)"),
        };
        let col = PALETTE[di % PALETTE.len()];
        let ln = |k: usize| Line { xs: bs.time.clone(), ys: bs.device(dname, k).unwrap_or_default(), color: col, stroke: Stroke::Solid, width: 2 };
        let mut panels = vec![Panel {
            title: force_label.split(' ').next().unwrap_or("").to_string(),
            y_label: force_label.into(),
            lines: vec![ln(0)],
            y_range: None,
            hline: Some(0.0),
        }];
        let length = ln(1);
        if length.ys.iter().any(|v| *v != 0.0 && v.is_finite()) {
            panels.push(Panel {
                title: length_label.split(" (").next().unwrap_or("").to_string(),
                y_label: length_label.into(),
                lines: vec![length],
                y_range: None,
                hline: None,
            });
        }
        panels.push(Panel {
            title: "power absorbed by the device (+) / delivered (−)".into(),
            y_label: "power (W)".into(),
            lines: vec![ln(3)],
            y_range: None,
            hline: Some(0.0),
        });
        // Interface loads (attachments, straps, cuffs, wrap surfaces): |F| per slot.
        let mut legend = vec![LegendEntry { color: col, stroke: Stroke::Solid, label: format!("{dname}, best design {best_id}") }];
        if let Some(slots) = bs.interface_names.get(di).filter(|s| !s.is_empty()) {
            let lines: Vec<Line> = slots
                .iter()
                .enumerate()
                .map(|(k, _)| {
                    let ys = bs
                        .interfaces
                        .iter()
                        .map(|fr| fr.get(di).and_then(|d| d.get(k)).map_or(f64::NAN, |f| f.iter().map(|c| c * c).sum::<f64>().sqrt()))
                        .collect();
                    Line {
                        xs: bs.time.clone(),
                        ys,
                        color: PALETTE[(di + 1 + k) % PALETTE.len()],
                        stroke: if k % 2 == 0 { Stroke::Solid } else { Stroke::Dashed },
                        width: 2,
                    }
                })
                .collect();
            for (k, n) in slots.iter().enumerate() {
                legend.push(LegendEntry { color: lines[k].color, stroke: lines[k].stroke, label: format!("|F| at {n}") });
            }
            panels.push(Panel { title: "interface loads".into(), y_label: "force (N)".into(), lines, y_range: None, hline: Some(0.0) });
        }
        let peak = bs.device(dname, 0).unwrap_or_default().iter().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(v.abs()));
        let fig = Panels {
            title: format!("Device '{dname}' on motion '{m}'"),
            subtitle: format!(
                "{} with the best design {best_id}; peak {} {}",
                if kind.is_empty() { "device" } else { kind },
                fmt_num(peak),
                force_label.rsplit('(').next().unwrap_or("").trim_end_matches(')')
            ),
            x_label: "time (s)".into(),
            panels,
            columns: 1,
            panel_size: (1000, 230),
            legend,
        };
        sink.add(
            format!("device_{mf}_{}", file_safe(dname)),
            format!("Device '{dname}' over motion '{m}'"),
            format!("Tension (or force/moment), length and power of device '{dname}' over motion '{m}' with the best design, and the force it applies at each attachment, strap, cuff or wrap surface. Power is tension × lengthening speed: positive when the device absorbs energy (is stretched), negative when it delivers it."),
            fig,
        );
    }

    // Muscle activations (actuator controls; devices' own controls are shown above).
    let names: Vec<String> = if !b0.control_names.is_empty() {
        b0.control_names.clone()
    } else {
        bs.control_names.iter().filter(|n| !bs.device_names.contains(n)).cloned().collect()
    };
    if !names.is_empty() {
        let data: Vec<(String, Vec<f64>, Vec<f64>)> =
            names.iter().map(|n| (n.clone(), b0.control(n).unwrap_or_default(), bs.control(n).unwrap_or_default())).collect();
        let in_unit = |v: &[f64]| v.iter().filter(|x| x.is_finite()).all(|x| (-1e-6..=1.0 + 1e-6).contains(x));
        let shared_max = data
            .iter()
            .filter(|(_, a, b)| in_unit(a) && in_unit(b))
            .flat_map(|(_, a, b)| a.iter().chain(b.iter()))
            .filter(|x| x.is_finite())
            .fold(0.0f64, |a, &x| a.max(x));
        let shared = (0.0, (shared_max * 1.06).max(0.05));
        let cols = if names.len() <= 4 {
            names.len()
        } else if names.len() <= 16 {
            4
        } else {
            5
        };
        let mean = |v: &[f64]| {
            let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            if f.is_empty() {
                f64::NAN
            } else {
                f.iter().sum::<f64>() / f.len() as f64
            }
        };
        let panels: Vec<Panel> = data
            .iter()
            .enumerate()
            .map(|(k, (n, a, b))| Panel {
                title: format!("{n}  {} → {}", fmt_sig2(mean(a)), fmt_sig2(mean(b))),
                y_label: if k % cols == 0 { "activation".into() } else { String::new() },
                lines: vec![
                    Line { xs: b0.time.clone(), ys: a.clone(), color: BASE, stroke: Stroke::Dashed, width: 2 },
                    Line { xs: bs.time.clone(), ys: b.clone(), color: BEST, stroke: Stroke::Solid, width: 2 },
                ],
                y_range: (in_unit(a) && in_unit(b)).then_some(shared),
                hline: None,
            })
            .collect();
        let pw = if cols <= 3 {
            440
        } else if cols == 4 {
            340
        } else {
            280
        };
        let fig = Panels {
            title: format!("Muscle activations on motion '{m}'"),
            subtitle: format!("{} actuators; each title gives the mean activation without → with the device; panels share one y axis", names.len()),
            x_label: "time (s)".into(),
            panels,
            columns: cols,
            panel_size: (pw, 200),
            legend: legend.clone(),
        };
        sink.add(
            format!("activations_{mf}"),
            format!("Muscle activations over motion '{m}'"),
            "Static-optimization activation of every muscle (and other actuator) without the device (dashed) and with the best design (solid).".into(),
            fig,
        );
    }

    // Joint reaction.
    if !bs.reaction.is_empty() || !b0.reaction.is_empty() {
        let comp = |s: &crate::data::Series, k: usize| -> Vec<f64> {
            s.reaction.iter().map(|r| if k < 3 { r.get(k).copied().unwrap_or(f64::NAN) } else { r.iter().map(|v| v * v).sum::<f64>().sqrt() }).collect()
        };
        let labels = ["Fx", "Fy", "Fz", "|F| (magnitude)"];
        // Components share one y range (a component that is zero then reads as zero, not as
        // magnified round-off); the magnitude starts at 0.
        let ext = |ks: &[usize]| {
            let vals: Vec<f64> = ks.iter().flat_map(|&k| comp(b0, k).into_iter().chain(comp(bs, k))).filter(|v| v.is_finite()).collect();
            let lo = vals.iter().copied().fold(0.0f64, f64::min);
            let hi = vals.iter().copied().fold(0.0f64, f64::max);
            let pad = 0.06 * (hi - lo).max(1e-9);
            (lo - if lo < 0.0 { pad } else { 0.0 }, hi + pad)
        };
        let ranges = [ext(&[0, 1, 2]), ext(&[0, 1, 2]), ext(&[0, 1, 2]), ext(&[3])];
        let panels: Vec<Panel> = (0..4)
            .map(|k| Panel {
                title: labels[k].into(),
                y_label: "force (N)".into(),
                lines: vec![
                    Line { xs: b0.time.clone(), ys: comp(b0, k), color: BASE, stroke: Stroke::Dashed, width: 2 },
                    Line { xs: bs.time.clone(), ys: comp(bs, k), color: BEST, stroke: Stroke::Solid, width: 2 },
                ],
                y_range: Some(ranges[k]),
                hline: Some(0.0),
            })
            .collect();
        let peak = |s: &crate::data::Series| comp(s, 3).iter().filter(|v| v.is_finite()).fold(0.0f64, |a, &v| a.max(v));
        let joint = out.study.joint.clone().map(|j| format!(" at joint '{j}'")).unwrap_or_default();
        let frame = out.study.frame.clone().map(|f| format!(", in the {f} frame")).unwrap_or_default();
        let fig = Panels {
            title: format!("Joint reaction force{joint} on motion '{m}'"),
            subtitle: format!("components{frame}; peak |F| {} N without → {} N with the device", fmt_num(peak(b0)), fmt_num(peak(bs))),
            x_label: "time (s)".into(),
            panels,
            columns: 2,
            panel_size: (560, 260),
            legend,
        };
        sink.add(
            format!("reaction_{mf}"),
            format!("Joint reaction force over motion '{m}'"),
            format!("Force components transmitted by the joint{joint}{frame}, without the device (dashed) and with the best design (solid)."),
            fig,
        );
    }
}
