//! The report of a study over several `[[subject]]`s: `DIR/report.html` from `DIR/subjects.csv`
//! (as `sinew study` writes it: `subject,design_id,score,failed_frames` per design and subject,
//! then `robust,<id>,<worst score>,<subject>`), with per subject the number of designs, the best
//! score and the robust design's score (an inline SVG bar chart and a table), and a link to each
//! subject's own `report.html`.

use crate::figure::fmt_num;
use crate::html::esc;
use crate::{io_err, ReportError, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One subject's summary.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectSummary {
    /// Subject name (its output folder).
    pub name: String,
    /// Designs evaluated.
    pub designs: usize,
    /// The lowest score with no failed frame, and its design id.
    pub best: Option<(usize, f64)>,
    /// The robust design's score on this subject.
    pub robust_score: Option<f64>,
}

/// What `subjects.csv` says.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectsTable {
    /// Per subject, in file order.
    pub subjects: Vec<SubjectSummary>,
    /// The robust design: id, worst score, the subject where it is worst.
    pub robust: Option<(usize, f64, String)>,
}

impl SubjectsTable {
    /// Parses `subjects.csv` text; `path` names it in errors (with the line).
    pub fn parse(text: &str, path: &Path) -> Result<SubjectsTable> {
        let bad = |line: usize, message: String| ReportError::Parse { path: path.to_path_buf(), message: format!("line {line}: {message}") };
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim() == "subject,design_id,score,failed_frames" => {}
            _ => return Err(bad(1, "expected the header subject,design_id,score,failed_frames".into())),
        }
        let mut rows: Vec<(String, usize, f64, String)> = Vec::new();
        for (i, l) in lines {
            if l.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = l.split(',').collect();
            if f.len() != 4 {
                return Err(bad(i + 1, format!("expected 4 fields, found {}", f.len())));
            }
            let id = f[1].parse::<usize>().map_err(|_| bad(i + 1, format!("design_id '{}' is not an integer", f[1])))?;
            let score = f[2].parse::<f64>().map_err(|_| bad(i + 1, format!("score '{}' is not a number", f[2])))?;
            rows.push((f[0].to_string(), id, score, f[3].to_string()));
        }
        let robust = rows.iter().find(|r| r.0 == "robust").map(|r| (r.1, r.2, r.3.clone()));
        let mut subjects: Vec<SubjectSummary> = Vec::new();
        for (name, id, score, failed) in rows.iter().filter(|r| r.0 != "robust") {
            let ok = failed == "0" && score.is_finite();
            let s = match subjects.iter_mut().position(|s| &s.name == name) {
                Some(k) => &mut subjects[k],
                None => {
                    subjects.push(SubjectSummary { name: name.clone(), designs: 0, best: None, robust_score: None });
                    subjects.last_mut().unwrap()
                }
            };
            s.designs += 1;
            if ok && s.best.is_none_or(|b| *score < b.1) {
                s.best = Some((*id, *score));
            }
            if robust.as_ref().is_some_and(|r| r.0 == *id) {
                s.robust_score = Some(*score);
            }
        }
        Ok(SubjectsTable { subjects, robust })
    }
}

/// A horizontal bar chart (inline SVG) of the robust design's score per subject (the best score
/// where there is no robust design).
fn bars_svg(t: &SubjectsTable) -> String {
    let vals: Vec<(String, f64)> = t.subjects.iter().filter_map(|s| s.robust_score.or(s.best.map(|b| b.1)).map(|v| (s.name.clone(), v))).collect();
    let max = vals.iter().map(|v| v.1.abs()).fold(0.0, f64::max);
    let (w, row) = (520.0, 28.0);
    let h = row * vals.len() as f64 + 10.0;
    let mut o = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" role=\"img\">");
    for (i, (name, v)) in vals.iter().enumerate() {
        let y = 5.0 + i as f64 * row;
        let len = if max > 0.0 { 330.0 * v.abs() / max } else { 0.0 };
        let _ = write!(
            o,
            "<text x=\"100\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"13\">{}</text><rect x=\"110\" y=\"{y:.1}\" width=\"{len:.1}\" height=\"{:.1}\" fill=\"#3b6ea8\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\">{}</text>",
            y + row * 0.6,
            esc(name),
            row * 0.7,
            115.0 + len,
            y + row * 0.6,
            esc(&fmt_num(*v))
        );
    }
    o.push_str("</svg>");
    o
}

/// The subjects report's HTML.
pub fn subjects_html(t: &SubjectsTable, study_name: &str) -> String {
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{0} — subjects</title><style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:right}}td:first-child,th:first-child{{text-align:left}}</style></head><body><h1>{0}: {1} subjects</h1>",
        esc(study_name),
        t.subjects.len()
    );
    match &t.robust {
        Some((id, s, worst)) => {
            let _ = write!(
                o,
                "<p>Robust design (best in the worst case over the subjects): <b>{id}</b>, worst score {} on subject '{}'.</p>",
                esc(&fmt_num(*s)),
                esc(worst)
            );
        }
        None => o.push_str("<p>No design solved every frame of every subject.</p>"),
    }
    o.push_str("<h2>Robust design's score per subject</h2>");
    o.push_str(&bars_svg(t));
    o.push_str(
        "<h2>Subjects</h2><table><tr><th>subject</th><th>designs</th><th>best design</th><th>best score</th><th>robust design's score</th><th>report</th></tr>",
    );
    for s in &t.subjects {
        let (bid, bs) = s.best.map_or(("–".to_string(), "–".to_string()), |(i, v)| (i.to_string(), fmt_num(v)));
        let _ = write!(
            o,
            "<tr><td>{0}</td><td>{1}</td><td>{2}</td><td>{3}</td><td>{4}</td><td><a href=\"{5}/report.html\">{0}/report.html</a></td></tr>",
            esc(&s.name),
            s.designs,
            bid,
            esc(&bs),
            esc(&s.robust_score.map_or("–".into(), fmt_num)),
            esc(&s.name)
        );
    }
    o.push_str("</table></body></html>\n");
    o
}

/// Writes `dir/report.html` for a study over subjects from `dir/subjects.csv`.
pub fn write_subjects_report(dir: &Path, study_name: &str) -> Result<PathBuf> {
    let csv = dir.join("subjects.csv");
    let text = std::fs::read_to_string(&csv).map_err(io_err(&csv))?;
    let table = SubjectsTable::parse(&text, &csv)?;
    let path = dir.join("report.html");
    std::fs::write(&path, subjects_html(&table, study_name)).map_err(io_err(&path))?;
    Ok(path)
}
