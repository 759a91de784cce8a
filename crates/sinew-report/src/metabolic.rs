//! Metabolic rate over time: one figure `metabolic_rate` (a panel per motion) of the total muscle
//! metabolic rate (`metabolic_total_w` of `series_<motion>.json`, W) with the best design and
//! without a device, drawn when the study scores the `metabolic_energy` metric (its objective, or
//! a term of a weighted objective).

use crate::data::StudyOutput;
use crate::figure::{fmt_num, render, LegendEntry, Line, Panel, Panels, Stroke, PALETTE};
use crate::plots::Plot;
use plotters::style::RGBColor;
use std::path::Path;

const BEST: RGBColor = PALETTE[0];
const NONE: RGBColor = RGBColor(85, 85, 85);

/// True if the study scores the `metabolic_energy` metric.
pub fn scores_metabolic_energy(out: &StudyOutput) -> bool {
    let m = "metabolic_energy";
    out.study.objective.as_deref() == Some(m) || out.results.objective == m || out.study.terms.iter().any(|(t, _)| t == m)
}

/// `∫ rate dt` by the trapezoid rule, J.
fn energy_j(t: &[f64], w: &[f64]) -> f64 {
    t.windows(2).zip(w.windows(2)).map(|(t, w)| 0.5 * (w[0] + w[1]) * (t[1] - t[0])).sum()
}

/// Draws `metabolic_rate` into `plots_dir`. `None` if the study does not score metabolic energy;
/// `Some(Err(warning))` if the series hold no metabolic rate or the plot cannot be drawn.
pub fn metabolic_plot(out: &StudyOutput, plots_dir: &Path) -> Option<Result<Plot, String>> {
    if !scores_metabolic_energy(out) {
        return None;
    }
    let mut panels = Vec::new();
    let mut energies = Vec::new();
    for s in &out.series {
        let (b, n) = (&s.best, &s.baseline);
        if b.metabolic_total_w.len() != b.time.len() || b.time.is_empty() {
            continue;
        }
        let mut lines = vec![Line { xs: b.time.clone(), ys: b.metabolic_total_w.clone(), color: BEST, stroke: Stroke::Solid, width: 2 }];
        let mut e = format!("{}: best {} J", s.motion, fmt_num(energy_j(&b.time, &b.metabolic_total_w)));
        if n.metabolic_total_w.len() == n.time.len() && !n.time.is_empty() {
            lines.push(Line { xs: n.time.clone(), ys: n.metabolic_total_w.clone(), color: NONE, stroke: Stroke::Dashed, width: 2 });
            e.push_str(&format!(", no device {} J", fmt_num(energy_j(&n.time, &n.metabolic_total_w))));
        }
        energies.push(e);
        panels.push(Panel { title: s.motion.clone(), y_label: "metabolic rate (W)".into(), lines, y_range: None, hline: Some(0.0) });
    }
    if panels.is_empty() {
        return Some(Err("the study scores metabolic_energy but no series_<motion>.json holds metabolic_total_w: the metabolic rate plot is missing".into()));
    }
    let fig = Panels {
        title: "Muscle metabolic rate".into(),
        subtitle: String::new(),
        x_label: "time (s)".into(),
        columns: panels.len().min(3),
        panels,
        panel_size: (420, 280),
        legend: vec![
            LegendEntry { color: BEST, stroke: Stroke::Solid, label: "best design".into() },
            LegendEntry { color: NONE, stroke: Stroke::Dashed, label: "no device".into() },
        ],
    };
    let name = "metabolic_rate".to_string();
    Some(render(&fig, plots_dir, &name).map_err(|e| format!("plot {name}: {e}")).map(|svg| Plot {
        name,
        title: "Muscle metabolic rate".into(),
        caption: format!(
            "Total metabolic rate of the muscles per frame (the study's Umberger2010 probe on the static-optimization activations, rigid tendons), with the best design and without a device; its integral is the metabolic_energy metric ({}).",
            energies.join("; ")
        ),
        svg,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid() {
        assert!((energy_j(&[0.0, 1.0, 3.0], &[2.0, 4.0, 0.0]) - 7.0).abs() < 1e-12);
    }
}
