//! The contact cuffs' node forces in the report: per motion and cuff, a heat map of each contact
//! node's normal force (node x time) of the best design, read from the `<device>/<slot>/normal_N`
//! columns of `interfaces_<motion>.csv` (written by `sinew study` for designs with a
//! `contact_cuff` device; slots `<body>_n<k>` are the nodes of the cuff on `<body>`). Folders
//! without such columns give no section. This module reads files only.

use crate::contour::Surface;
use crate::figure::{fmt_num, render, Heatmap};
use crate::html::esc;
use crate::{ReportError, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One cuff's node normal forces over a motion.
#[derive(Clone, Debug, PartialEq)]
pub struct CuffNodes {
    /// Device name.
    pub device: String,
    /// The cuff's limb body (the slot names' prefix before `_n<k>`).
    pub cuff: String,
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Node numbers `k` (ascending).
    pub nodes: Vec<usize>,
    /// `normal_n[i][j]`: normal force of node `nodes[j]` at `time[i]`, N.
    pub normal_n: Vec<Vec<f64>>,
}

/// Motions with an `interfaces_<motion>.csv` in `dir`, sorted, with their files.
fn interface_files(dir: &Path) -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let motion = name.strip_prefix("interfaces_")?.strip_suffix(".csv")?.to_string();
            Some((motion, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// (device, cuff body).
type CuffKey = (String, String);
/// (node number, CSV column).
type NodeColumn = (usize, usize);

/// Splits a `<device>/<cuff>_n<k>/normal_N` column name.
fn node_column(h: &str) -> Option<(&str, &str, usize)> {
    let rest = h.strip_suffix("/normal_N")?;
    let (device, slot) = rest.rsplit_once('/')?;
    let (cuff, k) = slot.rsplit_once("_n")?;
    Some((device, cuff, k.parse().ok()?))
}

/// The cuffs' node normal forces of an `interfaces_<motion>.csv` text (`path` names it in
/// errors, with the line); empty when it has no contact nodes.
pub fn parse_cuff_nodes(text: &str, path: &Path) -> Result<Vec<CuffNodes>> {
    let bad = |m: String| ReportError::Parse { path: path.to_path_buf(), message: m };
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    if head.first() != Some(&"time") {
        return Err(bad("line 1: the first column must be `time`".into()));
    }
    let mut cuffs: Vec<(CuffKey, Vec<NodeColumn>)> = Vec::new();
    for (c, h) in head.iter().enumerate() {
        if let Some((d, cuff, k)) = node_column(h) {
            let key = (d.to_string(), cuff.to_string());
            match cuffs.iter_mut().find(|(kk, _)| *kk == key) {
                Some((_, v)) => v.push((k, c)),
                None => cuffs.push((key, vec![(k, c)])),
            }
        }
    }
    if cuffs.is_empty() {
        return Ok(Vec::new());
    }
    let mut out: Vec<CuffNodes> = cuffs
        .iter_mut()
        .map(|((device, cuff), cols)| {
            cols.sort();
            CuffNodes { device: device.clone(), cuff: cuff.clone(), time: Vec::new(), nodes: cols.iter().map(|(k, _)| *k).collect(), normal_n: Vec::new() }
        })
        .collect();
    for (li, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let num = |c: usize| -> Result<f64> {
            let s = cells.get(c).ok_or_else(|| bad(format!("line {}: {} columns, the header has {}", li + 2, cells.len(), head.len())))?;
            s.trim().parse::<f64>().map_err(|_| bad(format!("line {}: column `{}` is not a number: '{s}'", li + 2, head[c])))
        };
        let t = num(0)?;
        for (o, (_, cols)) in out.iter_mut().zip(&cuffs) {
            o.time.push(t);
            o.normal_n.push(cols.iter().map(|(_, c)| num(*c)).collect::<Result<Vec<f64>>>()?);
        }
    }
    Ok(out)
}

fn file_safe(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// The heat map of one cuff's node normal forces (x time, y node).
pub fn node_force_heatmap(motion: &str, c: &CuffNodes) -> Heatmap {
    let peak = c.normal_n.iter().flatten().copied().filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    Heatmap {
        title: format!("Contact node normal forces: {} cuff on {} ({motion})", c.device, c.cuff),
        subtitle: format!("best design; {} nodes x {} frames; peak {} N", c.nodes.len(), c.time.len(), fmt_num(peak)),
        x_label: "time (s)".into(),
        y_label: "node".into(),
        surface: Surface {
            xs: c.time.clone(),
            ys: c.nodes.iter().map(|k| *k as f64).collect(),
            z: c.normal_n.iter().map(|r| r.iter().map(|v| if v.is_finite() { v.max(0.0) } else { f64::NAN }).collect()).collect(),
        },
        value_label: "normal force (N)".into(),
        level: None,
        marker: None,
        points: vec![],
        points_label: String::new(),
        value_range: Some((0.0, if peak > 0.0 { peak } else { 1.0 })),
        missing_label: "grey: no value".into(),
    }
}

/// The report section: per motion and cuff, the node-force heat map rendered into
/// `dir/plots/contact_nodes_<motion>_<device>_<cuff>.{svg,png}` and inlined (figure id
/// `contact-nodes-<motion>-<device>-<cuff>`); empty without contact nodes. Unreadable files are
/// noted in the section.
pub fn report_section(dir: &Path) -> String {
    let mut figs = String::new();
    let mut notes = String::new();
    let plots_dir = dir.join("plots");
    for (motion, path) in interface_files(dir) {
        let cuffs = std::fs::read_to_string(&path).map_err(crate::io_err(&path)).and_then(|t| parse_cuff_nodes(&t, &path));
        let cuffs = match cuffs {
            Ok(c) => c,
            Err(e) => {
                let _ = writeln!(notes, "<div class=\"warn\">Contact node forces of <code>{}</code> not shown: {}</div>", esc(&motion), esc(&e.to_string()));
                continue;
            }
        };
        for c in &cuffs {
            let name = format!("contact_nodes_{}_{}_{}", file_safe(&motion), file_safe(&c.device), file_safe(&c.cuff));
            let fig = node_force_heatmap(&motion, c);
            let svg = std::fs::create_dir_all(&plots_dir).map_err(crate::io_err(&plots_dir)).and_then(|_| render(&fig, &plots_dir, &name));
            match svg {
                Ok(svg) => {
                    let svg = svg.find("<svg").map(|i| &svg[i..]).unwrap_or(&svg);
                    let svg = svg.replacen("<svg", &format!("<svg role=\"img\" aria-label=\"{}\"", esc(&fig.title)), 1);
                    let _ = writeln!(
                        figs,
                        "<figure id=\"{}\" class=\"plot\">\n{svg}\n<figcaption><b>{}.</b> Normal force of each contact node of the cuff (N, along the exoskeleton cuff's inward normal; its pressure is this over the node area), per frame of the best design, from the <code>normal_N</code> columns of <code>interfaces_{}.csv</code>. <span class=\"files\">(plots/{name}.png, plots/{name}.svg)</span></figcaption>\n</figure>",
                        esc(&name.replace('_', "-")),
                        esc(&fig.title),
                        esc(&motion)
                    );
                }
                Err(e) => {
                    let _ = writeln!(notes, "<div class=\"warn\">{}: {}</div>", esc(&name), esc(&e.to_string()));
                }
            }
        }
    }
    if figs.is_empty() && notes.is_empty() {
        return String::new();
    }
    let mut h = String::from("<h2 id=\"contact-nodes\">Contact node forces</h2>\n");
    h.push_str(
        "<p class=\"meta\">Node forces around each contact cuff over the motion (one row per node, numbered around the cuff's arc, ring by ring).</p>\n",
    );
    h.push_str(&notes);
    h.push_str(&figs);
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_node_columns_by_cuff() {
        let text = "time,exo/forearm_n2/fx_N,exo/forearm_n2/normal_N,exo/forearm_n1/normal_N,exo/humerus_n1/normal_N,band/p1_humerus/fx_N\n0,1,2,3,4,5\n0.5,1,6,7,8,9\n";
        let c = parse_cuff_nodes(text, Path::new("interfaces_m.csv")).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].device.as_str(), c[0].cuff.as_str(), c[0].nodes.clone()), ("exo", "forearm", vec![1, 2]));
        assert_eq!(c[0].normal_n, vec![vec![3.0, 2.0], vec![7.0, 6.0]]);
        assert_eq!(c[1].normal_n, vec![vec![4.0], vec![8.0]]);
        assert_eq!(c[0].time, vec![0.0, 0.5]);
        assert!(parse_cuff_nodes("time,band/p1/fx_N\n0,1\n", Path::new("x.csv")).unwrap().is_empty());
        let e = parse_cuff_nodes("time,exo/a_n1/normal_N\n0,1\n0.1,x\n", Path::new("interfaces_m.csv")).unwrap_err().to_string();
        assert!(e.contains("interfaces_m.csv") && e.contains("line 3") && e.contains("exo/a_n1/normal_N"), "{e}");
    }
}
