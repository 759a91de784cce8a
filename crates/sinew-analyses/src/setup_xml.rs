//! Element readers shared by the setup-file parsers (`setup.rs`, `ik/setup.rs`,
//! `scale/setup.rs`, `imu/setup.rs`): text, numbers, booleans, file properties and lines, each
//! error naming the element and its line.

use sinew_model::io::osim::xml::{err, parse_f64, XmlErr};
use std::path::{Path, PathBuf};

pub(crate) type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

/// The element's text, trimmed (empty if none).
pub(crate) fn text<'a>(n: Node<'a, '_>) -> &'a str {
    n.text().unwrap_or("").trim()
}

/// An OpenSim file property: `None` if empty or `Unassigned`.
pub(crate) fn file_value(n: Node) -> Option<String> {
    let t = text(n);
    (!t.is_empty() && t != "Unassigned").then(|| t.to_string())
}

/// A file property resolved against `dir` (`None` if empty or `Unassigned`).
pub(crate) fn file_path(dir: &Path, n: Node) -> Option<PathBuf> {
    file_value(n).map(|t| resolve(dir, &t))
}

/// One number (`inf`/`-inf` allowed as OpenSim writes them; NaN refused).
pub(crate) fn number(n: Node) -> Result<f64, XmlErr> {
    let t = text(n);
    parse_f64(t).filter(|v| !v.is_nan()).ok_or_else(|| err(n, format!("'{t}' is not a number")))
}

/// Exactly `count` whitespace-separated numbers (NaN refused).
pub(crate) fn numbers(n: Node, count: usize) -> Result<Vec<f64>, XmlErr> {
    let v: Vec<f64> = text(n)
        .split_whitespace()
        .map(|t| parse_f64(t).filter(|x| !x.is_nan()).ok_or_else(|| err(n, format!("'{t}' is not a number"))))
        .collect::<Result<_, _>>()?;
    if v.len() != count {
        return Err(err(n, format!("expected {count} numbers, found {}", v.len())));
    }
    Ok(v)
}

/// `true` or `false` (any case).
pub(crate) fn boolean(n: Node) -> Result<bool, XmlErr> {
    match text(n).to_ascii_lowercase().as_str() {
        "true" => Ok(true),
        "false" => Ok(false),
        o => Err(err(n, format!("'{o}' is not true or false"))),
    }
}

/// Whitespace-separated names.
pub(crate) fn list(n: Node) -> Vec<String> {
    text(n).split_whitespace().map(str::to_string).collect()
}

/// 1-based line of the element's start.
pub(crate) fn line_of(n: Node) -> u32 {
    n.document().text_pos_at(n.range().start).row
}

/// `value` as a path, relative ones against `dir`.
pub(crate) fn resolve(dir: &Path, value: &str) -> PathBuf {
    let p = PathBuf::from(value);
    if p.is_absolute() {
        p
    } else {
        dir.join(p)
    }
}

/// The error for an element `<owner>` does not take.
pub(crate) fn unknown(n: Node, owner: &str) -> XmlErr {
    err(n, format!("<{}> in <{owner}> is not an option sinew supports (and not one OpenSim 4.6 reads there)", n.tag_name().name()))
}
