//! The report of a hybrid study's output folder (`[study] evaluation = "hybrid"`): `results.csv`
//! (one row per design), `best.toml`, and the time series `series_best.csv` (the best design)
//! and `series_no_device.csv` (the human alone) that `sinew study` writes
//! (`sinew_design::hybrid_series`). Plots, best design solid and no device dashed: per strap the
//! force on the exoskeleton and the relative displacement per axis of the human segment's
//! frame, the controller torques, the joint reaction force magnitudes, and the activations of
//! the most active muscles. `report.html` inlines them with the results table.

use crate::figure::{render, LegendEntry, Line, Panel, Panels, Stroke, PALETTE};
use crate::html::esc;
use crate::plots::Plot;
use crate::{io_err, Report, ReportError, Result};
use plotters::style::RGBColor;
use std::fmt::Write as _;
use std::path::Path;

const BEST: RGBColor = PALETTE[0];
const NONE: RGBColor = RGBColor(85, 85, 85);
/// Muscles drawn in the activation figure.
const MAX_ACTIVATIONS: usize = 12;

/// True if `dir` holds a hybrid study's output (`series_best.csv`).
pub fn is_hybrid_output(dir: &Path) -> bool {
    dir.join("series_best.csv").is_file()
}

/// A CSV time series: column names and columns (the first is `time_s`).
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Column names.
    pub names: Vec<String>,
    /// Columns.
    pub columns: Vec<Vec<f64>>,
}

impl Series {
    /// Parses a series CSV (header line, then numbers); errors name the line and column.
    pub fn parse(text: &str, path: &Path) -> Result<Series> {
        let perr = |message: String| ReportError::Parse { path: path.to_path_buf(), message };
        let mut lines = text.lines();
        let names: Vec<String> = lines.next().ok_or_else(|| perr("empty file".into()))?.split(',').map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some("time_s") {
            return Err(perr("line 1: the first column must be time_s".into()));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (i, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let cells: Vec<&str> = l.split(',').collect();
            if cells.len() != names.len() {
                return Err(perr(format!("line {}: {} values for {} columns", i + 2, cells.len(), names.len())));
            }
            for (k, c) in cells.iter().enumerate() {
                let v: f64 = c.trim().parse().map_err(|_| perr(format!("line {}: column '{}': '{}' is not a number", i + 2, names[k], c.trim())))?;
                columns[k].push(v);
            }
        }
        Ok(Series { names, columns })
    }

    /// The column named `n`.
    pub fn column(&self, n: &str) -> Option<&[f64]> {
        self.names.iter().position(|x| x == n).map(|k| self.columns[k].as_slice())
    }

    fn time(&self) -> &[f64] {
        &self.columns[0]
    }
}

fn read(path: &Path) -> Result<Option<Series>> {
    match std::fs::read_to_string(path) {
        Ok(t) => Series::parse(&t, path).map(Some),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(ReportError::Io { path: path.to_path_buf(), source }),
    }
}

fn line(s: &Series, col: &str, color: RGBColor, stroke: Stroke) -> Option<Line> {
    s.column(col).map(|ys| Line { xs: s.time().to_vec(), ys: ys.to_vec(), color, stroke, width: 2 })
}

/// Panels of the columns `cols` (title, column), best solid and no device dashed.
fn panels(best: &Series, none: Option<&Series>, cols: &[(String, String)], y_label: &str) -> Vec<Panel> {
    cols.iter()
        .filter_map(|(title, c)| {
            let mut lines: Vec<Line> = line(best, c, BEST, Stroke::Solid).into_iter().collect();
            if lines.is_empty() {
                return None;
            }
            if let Some(n) = none.and_then(|n| line(n, c, NONE, Stroke::Dashed)) {
                lines.push(n);
            }
            Some(Panel { title: title.clone(), y_label: y_label.into(), lines, y_range: None, hline: Some(0.0) })
        })
        .collect()
}

fn figure(name: &str, title: &str, caption: &str, panels: Vec<Panel>, columns: usize, with_none: bool, plots_dir: &Path) -> Result<Option<Plot>> {
    if panels.is_empty() {
        return Ok(None);
    }
    let mut legend = vec![LegendEntry { color: BEST, stroke: Stroke::Solid, label: "best design".into() }];
    if with_none {
        legend.push(LegendEntry { color: NONE, stroke: Stroke::Dashed, label: "no device".into() });
    }
    let fig = Panels { title: title.into(), subtitle: String::new(), x_label: "time (s)".into(), panels, columns, panel_size: (340, 230), legend };
    let svg = render(&fig, plots_dir, name)?;
    Ok(Some(Plot { name: name.into(), title: title.into(), caption: caption.into(), svg }))
}

/// The plots of a hybrid output folder (see the module documentation).
pub fn hybrid_plots(best: &Series, none: Option<&Series>, plots_dir: &Path) -> Result<Vec<Plot>> {
    let mut out = Vec::new();
    let straps: Vec<String> = best.names.iter().filter_map(|n| n.strip_suffix("_force_x_n").map(str::to_string)).collect();
    let mut force = Vec::new();
    let mut disp = Vec::new();
    for s in &straps {
        for a in ["x", "y", "z"] {
            force.push((format!("{s} force {a}"), format!("{s}_force_{a}_n")));
            disp.push((format!("{s} displacement {a}"), format!("{s}_disp_{a}_m")));
        }
    }
    let cap =
        "Force of each strap on the exoskeleton segment per axis of the human segment's frame (x fore-aft, y vertical, z lateral) over the best design's run.";
    out.extend(figure("hybrid_strap_forces", "Strap forces", cap, panels(best, None, &force, "force (N)"), 3, false, plots_dir)?);
    let cap = "Relative displacement of each strap's exoskeleton point from its human point, per axis of the human segment's frame.";
    out.extend(figure("hybrid_strap_displacement", "Strap relative displacement", cap, panels(best, None, &disp, "displacement (m)"), 3, false, plots_dir)?);
    let torques: Vec<(String, String)> = best.names.iter().filter_map(|n| n.strip_suffix("_torque_nm").map(|c| (c.to_string(), n.clone()))).collect();
    let cap = "Each controller's torque on its actuated coordinate.";
    out.extend(figure("hybrid_controller_torques", "Controller torques", cap, panels(best, None, &torques, "torque (N m)"), 3, false, plots_dir)?);
    let reactions: Vec<(String, String)> = best.names.iter().filter_map(|n| n.strip_suffix("_fmag_n").map(|c| (c.to_string(), n.clone()))).collect();
    let cap = "Magnitude of each requested joint reaction force (on the child, sinew's JointReaction on every force of the hybrid loop), with the device and without.";
    out.extend(figure("hybrid_joint_reactions", "Joint reaction forces", cap, panels(best, none, &reactions, "force (N)"), 2, none.is_some(), plots_dir)?);
    let mut acts: Vec<(f64, String)> = best
        .names
        .iter()
        .zip(&best.columns)
        .filter(|(n, _)| n.starts_with("act_") && !n.starts_with("act_reserve_"))
        .map(|(n, c)| (c.iter().map(|v| v.abs()).sum::<f64>() / c.len().max(1) as f64, n.clone()))
        .collect();
    acts.sort_by(|a, b| b.0.total_cmp(&a.0));
    let acts: Vec<(String, String)> = acts.into_iter().take(MAX_ACTIVATIONS).map(|(_, n)| (n.trim_start_matches("act_").to_string(), n)).collect();
    let cap = "Activations of the most active muscles and actuators (largest mean activation with the device), with the device and without.";
    out.extend(figure("hybrid_activations", "Activations", cap, panels(best, none, &acts, "activation"), 4, none.is_some(), plots_dir)?);
    Ok(out)
}

/// Draws the hybrid plots into `dir/plots/` and writes `dir/report.html`.
pub fn write_hybrid_report(dir: &Path) -> Result<Report> {
    let bpath = dir.join("series_best.csv");
    let best = read(&bpath)?.ok_or_else(|| ReportError::Parse { path: bpath.clone(), message: "missing".into() })?;
    let none = read(&dir.join("series_no_device.csv"))?;
    let plots_dir = dir.join("plots");
    std::fs::create_dir_all(&plots_dir).map_err(io_err(&plots_dir))?;
    let plots = hybrid_plots(&best, none.as_ref(), &plots_dir)?;
    let mut warnings = Vec::new();
    if none.is_none() {
        warnings.push("no series_no_device.csv: the plots show the best design only".to_string());
    }
    let results = std::fs::read_to_string(dir.join("results.csv")).unwrap_or_default();
    let best_toml = std::fs::read_to_string(dir.join("best.toml")).unwrap_or_default();
    let mut h = String::new();
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("study");
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sinew hybrid study report: {}</title>\n<style>body{{font-family:sans-serif;max-width:1200px;margin:auto;padding:0 16px}} figure{{border:1px solid #ddd;padding:10px;margin:16px 0}} figure svg{{width:100%;height:auto}} table{{border-collapse:collapse;font-size:0.85em}} td,th{{border:1px solid #ddd;padding:2px 6px}} pre{{background:#f6f8fa;padding:10px}}</style>\n</head>\n<body>\n",
        esc(name)
    );
    let _ = writeln!(h, "<h1>Hybrid study <code>{}</code></h1>", esc(name));
    for w in &warnings {
        let _ = writeln!(h, "<p><b>Note:</b> {}</p>", esc(w));
    }
    let _ = writeln!(h, "<h2 id=\"best\">Best design</h2>\n<pre>{}</pre>", esc(&best_toml));
    let _ = writeln!(h, "<h2 id=\"results\">Designs</h2>\n<table>");
    for (i, l) in results.lines().enumerate() {
        let tag = if i == 0 { "th" } else { "td" };
        let cells: String = l.split(',').map(|c| format!("<{tag}>{}</{tag}>", esc(c))).collect();
        let _ = writeln!(h, "<tr>{cells}</tr>");
    }
    let _ = writeln!(h, "</table>\n<h2 id=\"plots\">Time series</h2>");
    for p in &plots {
        let _ = writeln!(h, "<figure id=\"{}\"><h3>{}</h3>{}<figcaption>{}</figcaption></figure>", esc(&p.name), esc(&p.title), p.svg, esc(&p.caption));
    }
    let _ = writeln!(h, "</body>\n</html>");
    let path = dir.join("report.html");
    std::fs::write(&path, h).map_err(io_err(&path))?;
    let plot_files = plots.iter().flat_map(|p| [plots_dir.join(format!("{}.svg", p.name)), plots_dir.join(format!("{}.png", p.name))]).collect();
    Ok(Report { html: path, plot_files, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    const BEST: &str = "time_s,femur_force_x_n,femur_force_y_n,femur_force_z_n,femur_disp_x_m,femur_disp_y_m,femur_disp_z_m,hip_assist_torque_nm,knee_r_on_tibia_r_in_ground_fx_n,knee_r_on_tibia_r_in_ground_fy_n,knee_r_on_tibia_r_in_ground_fz_n,knee_r_on_tibia_r_in_ground_fmag_n,act_rect_fem_r,act_reserve_pelvis_tx\n\
0,1,2,3,0.001,0.002,0.003,5,10,20,30,37.4,0.1,3\n\
0.1,-1,2,3,-0.001,0.002,0.003,6,11,21,31,39.0,0.2,3\n";
    const NONE: &str = "time_s,knee_r_on_tibia_r_in_ground_fmag_n,act_rect_fem_r\n0,40,0.2\n0.1,41,0.3\n";

    #[test]
    fn hybrid_report_draws_each_series() {
        let dir = std::env::temp_dir().join(format!("sinew_hybrid_report_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("series_best.csv"), BEST).unwrap();
        std::fs::write(dir.join("series_no_device.csv"), NONE).unwrap();
        std::fs::write(dir.join("results.csv"), "id,x,score\n0,1,2\n").unwrap();
        assert!(is_hybrid_output(&dir));
        let r = crate::write_report(&dir).unwrap();
        let html = std::fs::read_to_string(&r.html).unwrap();
        for name in ["hybrid_strap_forces", "hybrid_strap_displacement", "hybrid_controller_torques", "hybrid_joint_reactions", "hybrid_activations"] {
            assert!(html.contains(&format!("id=\"{name}\"")), "{name} missing");
            assert!(dir.join("plots").join(format!("{name}.svg")).is_file());
        }
        // Reserves are not drawn among the activations.
        assert!(!html.contains(">reserve_pelvis_tx<"));
        assert!(r.warnings.is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_series_names_line_and_column() {
        let e = Series::parse("time_s,a\n0,1\n0.1,x\n", Path::new("series_best.csv")).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("'a'"), "{e}");
        let e = Series::parse("t,a\n0,1\n", Path::new("s.csv")).unwrap_err().to_string();
        assert!(e.contains("time_s"), "{e}");
        let e = Series::parse("time_s,a\n0,1,2\n", Path::new("s.csv")).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
    }
}
