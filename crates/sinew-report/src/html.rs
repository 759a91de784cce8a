//! The self-contained `report.html`: inline CSS and SVG, no scripts, no external resources.

use crate::data::StudyOutput;
use crate::figure::fmt_num;
use crate::plots::Plot;
use std::fmt::Write as _;

/// Escapes text for HTML element content and attribute values.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// A number with 4 significant digits (and `–` for NaN).
fn num(v: f64) -> String {
    fmt_num(v)
}

/// A percent change of a ratio (`0.78` -> `−22%`).
fn pct(ratio: f64) -> String {
    if !ratio.is_finite() {
        return "–".into();
    }
    let p = (ratio - 1.0) * 100.0;
    if p.abs() < 0.05 {
        "±0%".into()
    } else if p < 0.0 {
        format!("−{:.1}%", -p)
    } else {
        format!("+{p:.1}%")
    }
}

const CSS: &str = r#"
:root { --fg: #1b1b1b; --muted: #5a5a5a; --line: #d9d9d9; --accent: #1f77b4; --good: #1a7f37; --bad: #b42318; }
* { box-sizing: border-box; }
body { margin: 0; font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: var(--fg); background: #f6f7f9; line-height: 1.45; }
main { max-width: 1360px; margin: 0 auto; padding: 20px 28px 60px; background: #fff; }
h1 { font-size: 1.7em; margin: 0.2em 0 0.1em; }
h2 { font-size: 1.3em; border-bottom: 2px solid var(--line); padding-bottom: 4px; margin-top: 1.8em; }
h3 { font-size: 1.08em; margin: 0 0 6px; }
.meta { color: var(--muted); margin: 0 0 0.6em; }
.cards { display: flex; flex-wrap: wrap; gap: 12px; margin: 14px 0; }
.card { border: 1px solid var(--line); border-radius: 6px; padding: 10px 14px; min-width: 170px; }
.card .k { color: var(--muted); font-size: 0.85em; }
.card .v { font-size: 1.35em; font-weight: bold; }
.good { color: var(--good); } .bad { color: var(--bad); }
table { border-collapse: collapse; margin: 8px 0 14px; font-size: 0.93em; }
th, td { border: 1px solid var(--line); padding: 4px 9px; text-align: right; }
th { background: #f0f2f5; } td.l, th.l { text-align: left; }
tr.best td { background: #fff6d6; font-weight: bold; }
.warn { border-left: 5px solid #e0a800; background: #fff8e1; padding: 8px 14px; margin: 12px 0; }
.warn li { margin: 2px 0; }
figure { margin: 18px 0 28px; border: 1px solid var(--line); border-radius: 6px; padding: 12px; }
figure svg { display: block; width: 100%; height: auto; }
figure.narrow svg { max-width: 980px; }
figcaption { color: var(--muted); font-size: 0.9em; margin-top: 6px; }
code, pre { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.88em; }
pre { background: #f6f8fa; border: 1px solid var(--line); padding: 12px; overflow-x: auto; }
nav a { margin-right: 14px; color: var(--accent); text-decoration: none; }
"#;

/// The report page.
pub fn report_html(out: &StudyOutput, plots: &[Plot], warnings: &[String]) -> String {
    let res = &out.results;
    let st = &out.study;
    let name = st.name.clone().unwrap_or_else(|| out.dir.file_name().and_then(|n| n.to_str()).unwrap_or("study").to_string());
    let objective = st.objective.clone().unwrap_or_else(|| res.objective.clone());
    let best = out.best_design();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>sinew study report: {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n",
        esc(&name)
    );
    let _ = writeln!(h, "<h1>Design study <code>{}</code></h1>", esc(&name));
    let mut meta =
        vec![format!("{} search", esc(&st.search)), format!("{} designs evaluated", res.designs.len()), format!("objective <code>{}</code>", esc(&objective))];
    if let Some(j) = &st.joint {
        meta.push(format!("joint <code>{}</code>", esc(j)));
    }
    meta.push(format!(
        "motion{} {}",
        if res.motions.len() == 1 { "" } else { "s" },
        res.motions.iter().map(|m| format!("<code>{}</code>", esc(m))).collect::<Vec<_>>().join(", ")
    ));
    if let Some(m) = &st.model {
        meta.push(format!("model <code>{}</code>", esc(m)));
    }
    let _ = writeln!(h, "<p class=\"meta\">{}</p>", meta.join(" · "));
    let level = out.no_device_score();
    match level {
        Some(1.0) => {
            let _ = writeln!(h, "<p class=\"meta\">Scores are normalized: the objective with the device divided by its value without a device, so <b>1 = no device</b> and lower is better.</p>");
        }
        Some(l) => {
            let _ = writeln!(h, "<p class=\"meta\">Lower scores are better; without a device the score is <b>{}</b>.</p>", num(l));
        }
        None => {
            let _ = writeln!(h, "<p class=\"meta\">Lower scores are better.</p>");
        }
    }
    let _ = writeln!(
        h,
        "<nav><a href=\"#best\">Best design</a><a href=\"#plots\">Plots</a><a href=\"#top\">Top designs</a><a href=\"#settings\">Study settings</a></nav>"
    );

    // Warnings.
    let mut notes: Vec<String> = warnings.iter().map(|w| esc(w)).collect();
    if let Some(b) = best {
        for (mi, m) in res.motions.iter().enumerate() {
            let f = b.motions.get(mi).map(|c| c.failed_frames).unwrap_or(0.0);
            if f > 0.0 {
                let n = out.series.iter().find(|s| &s.motion == m).map(|s| s.best.time.len()).unwrap_or(0);
                let of = if n > 0 { format!(" of {n}") } else { String::new() };
                notes.push(format!("The best design has {} failed frames{of} on motion <code>{}</code>: static optimization found no solution there, so its score is less certain.", num(f), esc(m)));
            }
        }
    } else {
        notes.push("No design has a finite score.".into());
    }
    let nonfinite = res.designs.iter().filter(|d| !d.score.is_finite()).count();
    if nonfinite > 0 {
        notes.push(format!("{nonfinite} designs have no finite score (drawn grey in the cost surfaces)."));
    }
    if !st.is_iterative() && !st.variables.is_empty() && st.variables.iter().all(|v| v.steps.is_some()) {
        let expected: usize = st.variables.iter().map(|v| v.steps.unwrap_or(1)).product();
        if res.designs.len() < expected {
            notes.push(format!("results.csv holds {} of the grid's {expected} designs (a shard, or excluded regions).", res.designs.len()));
        }
    }
    if !notes.is_empty() {
        let _ = writeln!(h, "<div class=\"warn\"><b>Notes</b><ul>{}</ul></div>", notes.iter().map(|n| format!("<li>{n}</li>")).collect::<String>());
    }

    // Best design.
    let _ = writeln!(h, "<h2 id=\"best\">Best design</h2>");
    if let Some(b) = best {
        let cls = match level {
            Some(l) if b.score < l => "good",
            Some(_) => "bad",
            None => "",
        };
        let _ = writeln!(h, "<div class=\"cards\">");
        let _ = writeln!(h, "<div class=\"card\"><div class=\"k\">design</div><div class=\"v\">#{}</div></div>", b.id);
        let _ = writeln!(
            h,
            "<div class=\"card\"><div class=\"k\">score ({} = no device)</div><div class=\"v {cls}\">{}</div></div>",
            level.map(num).unwrap_or_else(|| "?".into()),
            num(b.score)
        );
        if let Some(l) = level.filter(|l| *l != 0.0) {
            let _ = writeln!(
                h,
                "<div class=\"card\"><div class=\"k\">change of {} vs no device</div><div class=\"v {cls}\">{}</div></div>",
                esc(&objective),
                pct(b.score / l)
            );
        }
        let _ = writeln!(h, "<div class=\"card\"><div class=\"k\">failed frames</div><div class=\"v\">{}</div></div>", num(b.failed_frames()));
        let _ = writeln!(h, "</div>");
        let _ =
            writeln!(h, "<table id=\"best-variables\"><tr><th class=\"l\">variable</th><th>value</th><th class=\"l\">unit</th><th>range searched</th></tr>");
        for (i, v) in res.variables.iter().enumerate() {
            let info = st.variable(v);
            let unit = info.and_then(|i| i.unit.clone()).unwrap_or_default();
            let range = info
                .and_then(|i| i.range)
                .map(|r| format!("{} … {}{}", num(r[0]), num(r[1]), info.and_then(|i| i.steps).map(|s| format!(" ({s} steps)")).unwrap_or_default()))
                .unwrap_or_default();
            let _ = writeln!(
                h,
                "<tr><td class=\"l\"><code>{}</code></td><td>{}</td><td class=\"l\">{}</td><td>{}</td></tr>",
                esc(v),
                num(b.x[i]),
                esc(&unit),
                range
            );
        }
        let _ = writeln!(h, "</table>");
        let _ = writeln!(h, "<table id=\"best-motions\"><tr><th class=\"l\">motion</th><th>{0} with device</th><th>{0} without</th><th>score</th><th>effort ratio</th><th>failed frames</th></tr>", esc(&objective));
        for (mi, m) in res.motions.iter().enumerate() {
            if let Some(c) = b.motions.get(mi) {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"l\"><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(m),
                    num(c.value),
                    num(c.baseline),
                    num(c.score),
                    num(c.effort_ratio),
                    num(c.failed_frames)
                );
            }
        }
        let _ = writeln!(h, "</table>");
        for s in &out.series {
            let mut keys: Vec<&String> = s.baseline_metrics.keys().chain(s.best_metrics.keys()).collect();
            keys.sort();
            keys.dedup();
            if keys.is_empty() {
                continue;
            }
            let _ = writeln!(h, "<h3>All metrics on motion <code>{}</code></h3>", esc(&s.motion));
            let _ = writeln!(h, "<table class=\"metrics\"><tr><th class=\"l\">metric</th><th>no device</th><th>best design</th><th>change</th></tr>");
            for k in keys {
                let a = s.baseline_metrics.get(k).copied().flatten().unwrap_or(f64::NAN);
                let b = s.best_metrics.get(k).copied().flatten().unwrap_or(f64::NAN);
                let ch = if a.is_finite() && b.is_finite() && a != 0.0 { pct(b / a) } else { "–".into() };
                let _ = writeln!(h, "<tr><td class=\"l\"><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td></tr>", esc(k), num(a), num(b), ch);
            }
            let _ = writeln!(h, "</table>");
            let peaks = s.best.interface_peaks();
            if !peaks.is_empty() {
                let _ = writeln!(h, "<h3>Device interface loads on motion <code>{}</code></h3>", esc(&s.motion));
                let _ = writeln!(h, "<p class=\"meta\">Force each device applies at its attachments, via points (straps, brackets), wrap surfaces and exoskeleton cuffs with the best design; per frame in <code>interfaces_{}.csv</code>.</p>", esc(&s.motion));
                let _ = writeln!(h, "<table id=\"interfaces\"><tr><th class=\"l\">device</th><th class=\"l\">where</th><th>peak |F| (N)</th><th>at t (s)</th><th>mean |F| (N)</th><th>peak pressure (kPa)</th></tr>");
                for (d, slot, peak, at, mean, pressure) in peaks {
                    let p = pressure.map(num).unwrap_or_else(|| "–".into());
                    let _ = writeln!(
                        h,
                        "<tr><td class=\"l\"><code>{}</code></td><td class=\"l\"><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{p}</td></tr>",
                        esc(&d),
                        esc(&slot),
                        num(peak),
                        num(at),
                        num(mean)
                    );
                }
                let _ = writeln!(h, "</table>");
            }
        }
    } else {
        let _ = writeln!(h, "<p>No design has a finite score.</p>");
    }

    // Plots.
    let _ = writeln!(h, "<h2 id=\"plots\">Plots</h2>");
    let _ = writeln!(h, "<p class=\"meta\">Each plot is also written as PNG and SVG to <code>plots/</code> beside this report.</p>");
    if plots.is_empty() {
        let _ = writeln!(h, "<p>No plots.</p>");
    }
    for p in plots {
        let svg = p.svg.find("<svg").map(|i| &p.svg[i..]).unwrap_or(&p.svg);
        let svg = svg.replacen("<svg", &format!("<svg role=\"img\" aria-label=\"{}\"", esc(&p.title)), 1);
        let narrow = if p.name.starts_with("surface_") || p.name.starts_with("failed_frames_") { " narrow" } else { "" };
        let _ = writeln!(
            h,
            "<figure id=\"plot-{0}\" class=\"plot{narrow}\">\n{svg}\n<figcaption><b>{1}.</b> {2} <span class=\"files\">(plots/{0}.png, plots/{0}.svg)</span></figcaption>\n</figure>",
            esc(&p.name),
            esc(&p.title),
            esc(&p.caption),
        );
    }

    // 3-D view (crate::viewer), when the folder holds view frames.
    h.push_str(&crate::viewer::report_section(&out.dir));

    // Contact cuffs' node forces (crate::contact), when the interfaces have contact nodes.
    h.push_str(&crate::contact::report_section(&out.dir));

    // Top designs.
    let ranked = res.ranked();
    let _ = writeln!(h, "<h2 id=\"top\">Top {} designs</h2>", ranked.len().min(10));
    let _ = write!(h, "<table id=\"top-designs\"><tr><th>rank</th><th>design</th>");
    for i in 0..res.variables.len() {
        let _ = write!(h, "<th>{}</th>", esc(&out.variable_label(i)));
    }
    let _ = write!(h, "<th>score</th>");
    for m in &res.motions {
        if res.motions.len() > 1 {
            let _ = write!(h, "<th>{} score</th>", esc(m));
        }
        let _ = write!(h, "<th>{0} {1}</th><th>{0} effort ratio</th><th>{0} failed frames</th>", esc(m), esc(&res.objective));
    }
    let _ = writeln!(h, "</tr>");
    for (k, d) in ranked.iter().take(10).enumerate() {
        let cls = if best.is_some_and(|b| b.id == d.id) { " class=\"best\"" } else { "" };
        let _ = write!(h, "<tr{cls}><td>{}</td><td>{}</td>", k + 1, d.id);
        for x in &d.x {
            let _ = write!(h, "<td>{}</td>", num(*x));
        }
        let _ = write!(h, "<td>{}</td>", num(d.score));
        for c in &d.motions {
            if res.motions.len() > 1 {
                let _ = write!(h, "<td>{}</td>", num(c.score));
            }
            let _ = write!(h, "<td>{}</td><td>{}</td><td>{}</td>", num(c.value), num(c.effort_ratio), num(c.failed_frames));
        }
        let _ = writeln!(h, "</tr>");
    }
    let _ = writeln!(h, "</table>");

    // Settings.
    let _ = writeln!(h, "<h2 id=\"settings\">Study settings</h2>");
    if st.text.is_empty() {
        let _ = writeln!(h, "<p>No study.toml in the output folder.</p>");
    } else {
        let _ = writeln!(h, "<p class=\"meta\">The study file as run (<code>study.toml</code>; relative paths are relative to the original file).</p>");
        let _ = writeln!(h, "<pre id=\"study-toml\">{}</pre>", esc(&st.text));
    }
    let _ = writeln!(h, "<p class=\"meta\">Generated by <code>sinew report</code> {}.</p>", env!("CARGO_PKG_VERSION"));
    h.push_str("</main>\n</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes() {
        assert_eq!(esc("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }

    #[test]
    fn percent() {
        assert_eq!(pct(0.78), "−22.0%");
        assert_eq!(pct(1.0), "±0%");
        assert_eq!(pct(1.25), "+25.0%");
    }
}
