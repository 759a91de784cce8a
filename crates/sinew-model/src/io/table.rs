//! `.sto` / `.mot` tables: OpenSim's legacy `Storage` files (version 0/1,
//! including old SIMM-style motion headers) and `TimeSeriesTable` files
//! (`version=3`, scalar `double` columns), and the legacy `Storage` writer.
//!
//! Layout: header lines up to a line `endheader`, optional blank lines, one line
//! of column labels (tab separated; space separated also accepted) starting with
//! `time`, then one row per line of space- or tab-separated numbers.
//!
//! The reader is stricter than OpenSim where OpenSim would silently read
//! something else than the file says: every problem is an [`Error::Table`]
//! naming the file, the 1-based line and, for values, the column label.

use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// A time-indexed table read from (or to be written to) a `.sto`/`.mot` file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Table name: the `name` key, or the first header line that is not a key
    /// (e.g. `Static Optimization`, `inverse kinematics`).
    pub name: String,
    /// The raw header lines before `endheader` (without line terminators, and
    /// without the `endheader` line itself).
    pub header: Vec<String>,
    /// Whether angles are in degrees, resolved as OpenSim's `Storage` does:
    /// `inDegrees=yes|y` (case-insensitive) → degrees; in a version-0 file the
    /// line `Angles are in degrees.` also counts; and a version-0 file (no
    /// `version` key, as in old SIMM motions) whose name contains `.mot` is
    /// always read as degrees.
    pub in_degrees: bool,
    /// Column labels, excluding `time`.
    pub labels: Vec<String>,
    /// The time column (s), strictly increasing.
    pub time: Vec<f64>,
    /// Data, column-major: `columns[j][row]` belongs to `labels[j]`.
    pub columns: Vec<Vec<f64>>,
}

/// Keys of the standard legacy header that [`Table::write_storage`] writes
/// itself (and that are therefore not part of the description).
fn is_structural_key(key: &str) -> bool {
    matches!(key, "name" | "version" | "nRows" | "nr" | "datarows" | "nColumns" | "nc" | "datacolumns" | "inDegrees" | "DataType" | "OpenSimVersion")
}

/// Splits a trimmed header line into OpenSim's key (up to the first space, tab
/// or `=`) and the rest (after the following run of spaces, tabs and `=`).
fn header_key(line: &str) -> (&str, &str) {
    match line.find([' ', '\t', '=']) {
        Some(d) => (&line[..d], line[d..].trim_start_matches([' ', '\t', '='])),
        None => (line, ""),
    }
}

/// C `atoi`: optional sign and leading digits; anything else gives 0.
fn atoi(s: &str) -> i64 {
    let s = s.trim_start();
    let (neg, digits) = match s.as_bytes().first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let mut v: i64 = 0;
    for b in digits.bytes() {
        if !b.is_ascii_digit() {
            break;
        }
        v = v.saturating_mul(10).saturating_add((b - b'0') as i64);
    }
    if neg {
        -v
    } else {
        v
    }
}

/// What the header says, parsed the way `Storage::parseHeaders` does.
#[derive(Default)]
struct HeaderInfo {
    name: Option<String>,
    version: i64,
    in_degrees: bool,
    /// (value, line) of the last `nRows`/`nr`/`datarows`.
    rows: Option<(i64, usize)>,
    /// (value, line) of the last `nColumns`/`nc`/`datacolumns`.
    cols: Option<(i64, usize)>,
}

fn parse_header(lines: &[(usize, &str)]) -> HeaderInfo {
    let mut h = HeaderInfo::default();
    let mut first = true;
    for &(ln, raw) in lines {
        let line = raw.trim_matches([' ', '\t']);
        if line.is_empty() {
            continue;
        }
        let (key, rest) = header_key(line);
        match key {
            "name" => h.name = Some(rest.to_string()),
            "nr" | "nRows" | "datarows" => h.rows = Some((atoi(rest), ln)),
            "nc" | "nColumns" | "datacolumns" => h.cols = Some((atoi(rest), ln)),
            "version" => h.version = atoi(rest),
            "inDegrees" => {
                let v = rest.to_ascii_lowercase();
                h.in_degrees = v == "yes" || v == "y";
            }
            "Angles" if h.version == 0 => {
                if line == "Angles are in degrees." {
                    h.in_degrees = true;
                } else if line == "Angles are in radians." {
                    h.in_degrees = false;
                }
            }
            _ => {
                if first && !is_structural_key(key) && !matches!(key, "#" | "range" | "Range" | "units") {
                    h.name = Some(line.to_string());
                }
            }
        }
        first = false;
    }
    h
}

const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];

#[inline]
fn is_sep(c: u8) -> bool {
    c == b' ' || c == b'\t'
}

/// Scans the next space/tab-separated token of `line` from byte `*pos` and
/// parses it as a number. Returns `None` at the end of the line, else the token
/// and its value (`None` if it is not a number). Values are correctly rounded,
/// identical to `str::parse::<f64>`: plain decimals whose digits form an integer
/// ≤ 2^53 with a decimal exponent within ±22 are computed exactly on the spot
/// (one multiplication or division by an exact power of ten); anything else goes
/// to the standard parser.
#[inline(always)]
fn scan_value<'a>(line: &'a str, pos: &mut usize) -> Option<(&'a str, Option<f64>)> {
    let b = line.as_bytes();
    let n = b.len();
    let mut i = *pos;
    // Skip separators; runs of spaces (fixed-width columns) eight bytes at a time.
    loop {
        if i + 8 <= n {
            let w = u64::from_le_bytes(b[i..i + 8].try_into().unwrap()) ^ 0x2020_2020_2020_2020;
            if w == 0 {
                i += 8;
                continue;
            }
            i += (w.trailing_zeros() / 8) as usize; // first byte that is not a space
        } else {
            while i < n && b[i] == b' ' {
                i += 1;
            }
        }
        if i < n && b[i] == b'\t' {
            i += 1;
            continue;
        }
        break;
    }
    if i == n {
        *pos = n;
        return None;
    }
    let start = i;
    let neg = b[i] == b'-';
    if neg || b[i] == b'+' {
        i += 1;
    }
    let mut mant: u64 = 0;
    let mut overflow = false;
    let int_start = i;
    i = scan_digits(b, i, &mut mant, &mut overflow);
    let mut digits = i - int_start;
    let mut frac: i32 = 0;
    if i < n && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        i = scan_digits(b, i, &mut mant, &mut overflow);
        frac = (i - frac_start) as i32;
        digits += i - frac_start;
    }
    let mut ok = digits > 0 && !overflow;
    let mut exp: i32 = 0;
    if ok && i < n && (b[i] | 0x20) == b'e' {
        i += 1;
        let eneg = i < n && b[i] == b'-';
        if i < n && (b[i] == b'-' || b[i] == b'+') {
            i += 1;
        }
        let e0 = i;
        while i < n && b[i].is_ascii_digit() && i - e0 < 6 {
            exp = exp * 10 + (b[i] - b'0') as i32;
            i += 1;
        }
        ok = i > e0;
        if eneg {
            exp = -exp;
        }
    }
    if !(ok && (i == n || is_sep(b[i]))) {
        // Not a plain decimal: find the end of the token and use the standard parser.
        while i < n && !is_sep(b[i]) {
            i += 1;
        }
        *pos = i;
        let tok = &line[start..i];
        return Some((tok, tok.parse::<f64>().ok()));
    }
    *pos = i;
    // Split at ASCII bytes only, so the slice is valid UTF-8.
    let tok = &line[start..i];
    let e = exp - frac;
    let v = if mant == 0 {
        0.0
    } else if mant <= 1 << 53 && (0..=22).contains(&e) {
        mant as f64 * POW10[e as usize]
    } else if mant <= 1 << 53 && (-22..0).contains(&e) {
        mant as f64 / POW10[(-e) as usize]
    } else {
        return Some((tok, tok.parse::<f64>().ok()));
    };
    Some((tok, Some(if neg { -v } else { v })))
}

/// True if all eight bytes of `w` are ASCII digits.
#[inline]
fn all_digits(w: u64) -> bool {
    let hi = w & 0xF0F0_F0F0_F0F0_F0F0;
    let carry = w.wrapping_add(0x0606_0606_0606_0606) & 0xF0F0_F0F0_F0F0_F0F0;
    hi == 0x3030_3030_3030_3030 && carry == 0x3030_3030_3030_3030
}

/// Value of eight ASCII digits loaded little-endian (first digit in the lowest byte).
#[inline]
fn eight_digits(w: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 100 + (1_000_000 << 32);
    const MUL2: u64 = 1 + (10_000 << 32);
    let mut v = w.wrapping_sub(0x3030_3030_3030_3030);
    v = v.wrapping_mul(10).wrapping_add(v >> 8);
    ((v & MASK).wrapping_mul(MUL1).wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))) >> 32
}

/// Accumulates the decimal digits of `b` from `i` into `mant` (eight at a time
/// where possible), setting `overflow` if it no longer fits; returns the index
/// after the last digit.
#[inline]
fn scan_digits(b: &[u8], mut i: usize, mant: &mut u64, overflow: &mut bool) -> usize {
    let n = b.len();
    while i + 8 <= n {
        let w = u64::from_le_bytes(b[i..i + 8].try_into().unwrap());
        if !all_digits(w) {
            break;
        }
        match mant.checked_mul(100_000_000).and_then(|m| m.checked_add(eight_digits(w))) {
            Some(m) => *mant = m,
            None => *overflow = true,
        }
        i += 8;
    }
    while i < n && b[i].is_ascii_digit() {
        match mant.checked_mul(10).and_then(|m| m.checked_add((b[i] - b'0') as u64)) {
            Some(m) => *mant = m,
            None => *overflow = true,
        }
        i += 1;
    }
    i
}

/// Parses one whole token (test helper for [`scan_value`]).
#[cfg(test)]
fn parse_number(tok: &str) -> Option<f64> {
    let mut p = 0;
    match scan_value(tok, &mut p) {
        Some((t, v)) if t.len() == tok.len() => v,
        _ => tok.parse::<f64>().ok(),
    }
}

impl Table {
    /// Reads a `.sto`/`.mot` file (legacy `Storage` version 0/1, SIMM-style
    /// headers, or `TimeSeriesTable` version 3 with scalar columns).
    pub fn read(path: &Path) -> Result<Table> {
        Self::read_impl(path, false)
    }

    /// Like [`Table::read`], but accepts NaN data values (written as `nan`,
    /// `NaN`, …), which OpenSim itself writes for quantities it could not
    /// compute (e.g. MuscleAnalysis powers and velocities of a massless model).
    /// The time column must still be finite.
    pub fn read_allowing_nan(path: &Path) -> Result<Table> {
        Self::read_impl(path, true)
    }

    fn read_impl(path: &Path, allow_nan: bool) -> Result<Table> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        match std::str::from_utf8(&bytes) {
            Ok(text) => Self::parse_impl(text, path, allow_nan),
            Err(e) => {
                let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&c| c == b'\n').count();
                Err(table_err(path, line, "the file is not UTF-8 text".into()))
            }
        }
    }

    /// Parses the text of a table file; `path` is used in error messages and to
    /// recognise `.mot` files (for the version-0 degrees rule).
    pub fn parse(text: &str, path: &Path) -> Result<Table> {
        Self::parse_impl(text, path, false)
    }

    fn parse_impl(text: &str, path: &Path, allow_nan: bool) -> Result<Table> {
        let err = |line: usize, message: String| table_err(path, line, message);
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));

        // ---- header
        let mut header_lines: Vec<(usize, &str)> = Vec::new();
        let mut endheader = None;
        for (ln, line) in lines.by_ref() {
            if header_key(line.trim_matches([' ', '\t'])).0 == "endheader" {
                endheader = Some(ln);
                break;
            }
            header_lines.push((ln, line));
        }
        let Some(endheader_ln) = endheader else {
            // Point at the label line if the header runs into it.
            let label_line = header_lines.iter().find(|(_, l)| l.split_whitespace().next() == Some("time") && l.split_whitespace().count() > 1);
            return Err(match label_line {
                Some(&(ln, _)) => err(ln, "missing `endheader` line before the column labels".into()),
                None => {
                    let last = header_lines.last().map_or(1, |(ln, _)| *ln);
                    err(last, "missing `endheader` line: the file ends inside the header".into())
                }
            });
        };
        let info = parse_header(&header_lines);
        let file_name = path.file_name().map(|f| f.to_string_lossy().to_lowercase()).unwrap_or_default();
        let in_degrees = info.in_degrees || (info.version < 1 && file_name.contains(".mot"));

        // ---- column labels (after optional blank lines)
        let mut last_ln = endheader_ln;
        let (label_ln, label_line) = loop {
            match lines.next() {
                Some((ln, l)) if l.trim().is_empty() => last_ln = ln,
                Some(x) => break x,
                None => return Err(err(last_ln, "no column labels after `endheader`".into())),
            }
        };
        let mut all_labels: Vec<&str> = if label_line.contains('\t') {
            label_line.split('\t').map(|s| s.trim()).filter(|s| !s.is_empty()).collect()
        } else {
            label_line.split_whitespace().collect()
        };
        match all_labels.first() {
            Some(&"time") => {}
            first => {
                let msg = match (first, all_labels.iter().position(|&l| l == "time")) {
                    (_, Some(k)) => format!("missing `time` column: `time` must be the first column label, found it at position {}", k + 1),
                    (Some(f), None) => format!("missing `time` column: the first column label is `{f}`"),
                    (None, None) => "missing `time` column: the label line is empty".to_string(),
                };
                return Err(err(label_ln, msg));
            }
        }
        all_labels.remove(0);
        let labels: Vec<String> = all_labels.iter().map(|s| s.to_string()).collect();
        let ncol = labels.len();
        let legacy = info.version <= 1;
        if legacy {
            if let Some((nc, ln)) = info.cols {
                if nc > 0 && nc as usize != ncol + 1 {
                    return Err(err(ln, format!("header says {nc} columns but the label line (line {label_ln}) has {}", ncol + 1)));
                }
            }
        }

        // ---- rows
        let cap = info.rows.map_or(64, |(r, _)| r.clamp(0, 1_000_000) as usize);
        let mut time: Vec<f64> = Vec::with_capacity(cap);
        let mut columns: Vec<Vec<f64>> = (0..ncol).map(|_| Vec::with_capacity(cap)).collect();
        let mut prev: Option<(f64, usize)> = None;
        for (ln, line) in lines {
            let mut toks = Tokens { s: line, pos: 0 };
            let Some(ttok) = toks.next() else { continue }; // blank line
            let t = parse_value(ttok, "time", ln, false, &err)?;
            let ttok = ttok.0;
            if let Some((tp, lp)) = prev {
                if t <= tp {
                    let what = if t == tp { "repeats" } else { "is before" };
                    return Err(err(ln, format!("column `time`: time {ttok} {what} the time {tp} on line {lp}; times must be strictly increasing")));
                }
            }
            prev = Some((t, ln));
            let mut count = 0usize;
            for tok in toks {
                if count == ncol {
                    let found = Tokens { s: line, pos: 0 }.count();
                    return Err(err(ln, format!("row has {found} values, expected {} (time + {ncol} columns)", ncol + 1)));
                }
                let v = parse_value(tok, &labels[count], ln, allow_nan, &err)?;
                columns[count].push(v);
                count += 1;
            }
            if count != ncol {
                let missing = labels[count..].iter().take(3).map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ");
                return Err(err(
                    ln,
                    format!(
                        "row has {} values, expected {} (time + {ncol} columns); missing from column {missing}{}",
                        count + 1,
                        ncol + 1,
                        if ncol - count > 3 { ", …" } else { "" }
                    ),
                ));
            }
            time.push(t);
        }
        // `nRows` is only a hint: OpenSim reads the rows that are there, and opensim-core's own
        // std files declare 302 rows while holding 301, so a mismatch is not an error.
        let _ = &info.rows;

        Ok(Table { name: info.name.unwrap_or_default(), header: header_lines.iter().map(|(_, l)| l.to_string()).collect(), in_degrees, labels, time, columns })
    }

    /// The column with this label (`"time"` gives the time column), if any.
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        if label == "time" {
            return Some(&self.time);
        }
        self.column_index(label).map(|j| self.columns[j].as_slice())
    }

    /// Index into [`Table::labels`] / [`Table::columns`] of the first column with
    /// this label.
    pub fn column_index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// File format version from the header's `version` key (0 if absent).
    pub fn version(&self) -> i64 {
        let lines: Vec<(usize, &str)> = self.header.iter().enumerate().map(|(i, l)| (i + 1, l.as_str())).collect();
        parse_header(&lines).version
    }

    /// The header lines that are neither the name line nor one of the keys the
    /// legacy writer produces itself (`version`, `nRows`, `nColumns`,
    /// `inDegrees`, their aliases, `DataType`, `OpenSimVersion`): OpenSim's
    /// "description", written between `inDegrees=` and `endheader`.
    pub fn description_lines(&self) -> Vec<&str> {
        let mut out = Vec::new();
        let mut first = true;
        for raw in &self.header {
            let line = raw.trim_matches([' ', '\t']);
            if line.is_empty() {
                out.push(raw.as_str());
                continue;
            }
            let (key, _) = header_key(line);
            let is_name_line = first && !is_structural_key(key) && !matches!(key, "#" | "range" | "Range" | "units");
            first = false;
            if is_structural_key(key) || is_name_line {
                continue;
            }
            out.push(raw.as_str());
        }
        out
    }

    /// Writes the table in OpenSim's legacy `Storage` format (`Storage::print`):
    /// the name, `version=1`, `nRows`, `nColumns` (including time), `inDegrees`,
    /// the description lines, `endheader`, the tab-separated labels, and one row
    /// per line with every number printed as C `%{8+precision}.{precision}lf`,
    /// separated by tabs. NaN or infinite values are refused with an error (the
    /// reader would refuse them too).
    pub fn write_storage(&self, path: &Path, precision: usize) -> Result<()> {
        self.write_storage_impl(path, precision, false)
    }

    /// Like [`Table::write_storage`], but writes NaN data values as `nan` (as OpenSim's
    /// MuscleAnalysis does for a quantity it cannot compute; [`Table::read_allowing_nan`]
    /// reads them back). Infinite values and a NaN time are still refused.
    pub fn write_storage_allowing_nan(&self, path: &Path, precision: usize) -> Result<()> {
        self.write_storage_impl(path, precision, true)
    }

    fn write_storage_impl(&self, path: &Path, precision: usize, allow_nan: bool) -> Result<()> {
        let text = self.to_storage_string(path, precision, allow_nan)?;
        std::fs::write(path, text).map_err(|source| Error::Io { path: path.to_path_buf(), source })
    }

    /// The text [`Table::write_storage`] writes to `path`, or an error naming the output line.
    fn to_storage_string(&self, path: &Path, precision: usize, allow_nan: bool) -> Result<String> {
        let n = self.time.len();
        if self.columns.len() != self.labels.len() {
            return Err(table_err(path, 1, format!("{} labels but {} columns", self.labels.len(), self.columns.len())));
        }
        for (label, c) in self.labels.iter().zip(&self.columns) {
            if c.len() != n {
                return Err(table_err(path, 1, format!("column `{label}` has {} rows, the time column {n}", c.len())));
            }
        }
        if let Some(l) = self.labels.iter().find(|l| l.is_empty() || l.contains(['\t', '\n', '\r', ' '])) {
            return Err(table_err(path, 1, format!("column label `{l}` is empty or contains white space")));
        }
        if self.name.contains(['\n', '\r']) {
            return Err(table_err(path, 1, "the table name contains a line break".into()));
        }
        let width = 8 + precision;
        let desc = self.description_lines();
        let mut s = String::with_capacity((n + 10) * (self.labels.len() + 1) * (width + 1) + 256);
        let _ =
            write!(s, "{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\n", self.name, n, self.labels.len() + 1, if self.in_degrees { "yes" } else { "no" });
        for d in &desc {
            s.push_str(d);
            s.push('\n');
        }
        s.push_str("endheader\ntime");
        for l in &self.labels {
            s.push('\t');
            s.push_str(l);
        }
        s.push('\n');
        let first_row_line = 5 + desc.len() + 3;
        for row in 0..n {
            let t = self.time[row];
            if !t.is_finite() {
                return Err(table_err(path, first_row_line + row, format!("column `time`, row {row}: value is {t}; refusing to write it")));
            }
            super::fixed_decimal::push_fixed(&mut s, t, width, precision);
            for (label, c) in self.labels.iter().zip(&self.columns) {
                let v = c[row];
                if allow_nan && v.is_nan() {
                    let _ = write!(s, "\t{:>width$}", "nan");
                    continue;
                }
                if !v.is_finite() {
                    return Err(table_err(
                        path,
                        first_row_line + row,
                        format!("column `{label}` at time {t}: value is {v}; refusing to write a non-finite number"),
                    ));
                }
                s.push('\t');
                super::fixed_decimal::push_fixed(&mut s, v, width, precision);
            }
            s.push('\n');
        }
        Ok(s)
    }
}

/// The space/tab-separated tokens of a line with their numeric values.
struct Tokens<'a> {
    s: &'a str,
    pos: usize,
}

impl<'a> Iterator for Tokens<'a> {
    type Item = (&'a str, Option<f64>);
    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        scan_value(self.s, &mut self.pos)
    }
}

fn table_err(path: &Path, line: usize, message: String) -> Error {
    Error::Table { path: path.to_path_buf(), line, message }
}

/// Parses one value of column `label`, refusing text, infinities and (unless
/// `allow_nan`) NaN.
#[inline(always)]
fn parse_value((tok, value): (&str, Option<f64>), label: &str, line: usize, allow_nan: bool, err: &dyn Fn(usize, String) -> Error) -> Result<f64> {
    match value {
        Some(v) if v.is_finite() || (allow_nan && v.is_nan()) => Ok(v),
        _ => Err(value_error(tok, value, label, line, err)),
    }
}

#[cold]
#[inline(never)]
fn value_error(tok: &str, value: Option<f64>, label: &str, line: usize, err: &dyn Fn(usize, String) -> Error) -> Error {
    match value {
        Some(v) if v.is_nan() => err(line, format!("column `{label}`: NaN value `{tok}`")),
        Some(_) => err(line, format!("column `{label}`: infinite value `{tok}`")),
        None => err(line, format!("column `{label}`: `{tok}` is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> Self {
            let d = std::env::temp_dir().join(format!("sinew-table-{}-{tag}", std::process::id()));
            std::fs::create_dir_all(&d).unwrap();
            TempDir(d)
        }
        fn file(&self, name: &str, text: &str) -> PathBuf {
            let p = self.0.join(name);
            std::fs::write(&p, text).unwrap();
            p
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Reads `text` as a file and returns the error's (line, message).
    fn read_err(name: &str, text: &str) -> (usize, String) {
        let dir = TempDir::new(&name.replace('.', "_"));
        let p = dir.file(name, text);
        match Table::read(&p) {
            Err(Error::Table { path, line, message }) => {
                assert_eq!(path, p);
                let shown = Error::Table { path: path.clone(), line, message: message.clone() }.to_string();
                assert!(shown.contains(name) && shown.contains(&format!(":{line}:")), "{shown}");
                (line, message)
            }
            other => panic!("expected a table error, got {other:?}"),
        }
    }

    const GOOD: &str = "Static Optimization\nversion=1\nnRows=3\nnColumns=3\ninDegrees=no\nendheader\ntime\ta\tb\n\
                        0.0\t1.0\t2.0\n0.5\t1.5\t2.5\n1.0\t-1e-3\t3\n";

    #[test]
    fn reads_legacy_storage() {
        let dir = TempDir::new("good");
        let t = Table::read(&dir.file("x.sto", GOOD)).unwrap();
        assert_eq!(t.name, "Static Optimization");
        assert_eq!(t.labels, ["a", "b"]);
        assert_eq!(t.time, [0.0, 0.5, 1.0]);
        assert_eq!(t.column("b").unwrap(), [2.0, 2.5, 3.0]);
        assert_eq!(t.column("a").unwrap()[2], -1e-3);
        assert!(t.column("c").is_none());
        assert!(!t.in_degrees);
        assert_eq!(t.version(), 1);
        assert_eq!(t.header.len(), 5);
        assert!(t.description_lines().is_empty());
    }

    #[test]
    fn reads_simm_and_version3_headers() {
        let dir = TempDir::new("variants");
        // Old SIMM header without version: a .mot is in degrees; blank lines after
        // endheader; space-separated rows; datarows/datacolumns keys.
        let simm = "inverse kinematics\nnRows=2\nnColumns=2\n\n# SIMM Motion File Header:\nname inverse kinematics\n\
                    datacolumns 2\ndatarows 2\notherdata 1\nrange 0.000000 1.000000\nendheader\n\n\n\
                    time\tq\n 0.0   10.0\n 1.0   20.0  \n\n";
        let t = Table::read(&dir.file("ik.mot", simm)).unwrap();
        assert!(t.in_degrees);
        assert_eq!(t.name, "inverse kinematics");
        assert_eq!(t.column("q").unwrap(), [10.0, 20.0]);
        assert_eq!(t.version(), 0);
        // The same header as .sto: radians.
        assert!(!Table::read(&dir.file("ik.sto", simm)).unwrap().in_degrees);
        // inDegrees=Y, nr/nc keys.
        let t = Table::read(&dir.file("y.sto", "a\nversion=1\nnr=1\nnc=2\ninDegrees=Y\nendheader\ntime q\n0 1\n")).unwrap();
        assert!(t.in_degrees);
        // Version 3 (TimeSeriesTable): header metadata, DataType, stale nRows ignored.
        let v3 = "header line\ninDegrees=yes\nnRows=99\nDataType=double\nversion=3\nOpenSimVersion=4.6\nendheader\n\
                  time\t/jointset/j/q/value\t/jointset/j/q/speed\n0\t0.1\t1.5\n0.01\t0.2\t2.5\n";
        let t = Table::read(&dir.file("v3.sto", v3)).unwrap();
        assert!(t.in_degrees);
        assert_eq!(t.version(), 3);
        assert_eq!(t.labels, ["/jointset/j/q/value", "/jointset/j/q/speed"]);
        assert_eq!(t.column("/jointset/j/q/speed").unwrap(), [1.5, 2.5]);
        // A version-0 .sto with the SIMM sentence.
        let t = Table::read(&dir.file("a.sto", "x\nAngles are in degrees.\nendheader\ntime q\n0 1\n")).unwrap();
        assert!(t.in_degrees);
        // CRLF line ends.
        let t = Table::read(&dir.file("crlf.sto", &GOOD.replace('\n', "\r\n"))).unwrap();
        assert_eq!(t.column("b").unwrap(), [2.0, 2.5, 3.0]);
    }

    #[test]
    fn error_non_numeric_value() {
        let (line, msg) = read_err("bad.sto", &GOOD.replace("1.5", "abc"));
        assert_eq!(line, 9);
        assert!(msg.contains("`a`") && msg.contains("`abc` is not a number"), "{msg}");
    }

    #[test]
    fn error_nan_value() {
        let (line, msg) = read_err("nan.sto", &GOOD.replace("2.5", "NaN"));
        assert_eq!(line, 9);
        assert!(msg.contains("`b`") && msg.contains("NaN"), "{msg}");
        let (_, msg) = read_err("inf.sto", &GOOD.replace("2.5", "-inf"));
        assert!(msg.contains("`b`") && msg.contains("infinite"), "{msg}");
        // OpenSim's own results may hold NaN: accepted on request, but not in time.
        let dir = TempDir::new("nan_ok");
        let t = Table::read_allowing_nan(&dir.file("n.sto", &GOOD.replace("2.5", "nan"))).unwrap();
        assert!(t.column("b").unwrap()[1].is_nan());
        assert!(Table::read_allowing_nan(&dir.file("t.sto", &GOOD.replace("\n0.5\t", "\nnan\t"))).is_err());
        // ... and written on request as `nan` (round trip); the plain writer refuses it.
        let out = dir.0.join("w.sto");
        t.write_storage_allowing_nan(&out, 4).unwrap();
        let back = Table::read_allowing_nan(&out).unwrap();
        assert!(back.column("b").unwrap()[1].is_nan() && back.column("a").unwrap() == t.column("a").unwrap());
        assert!(t.write_storage(&out, 4).is_err());
    }

    #[test]
    fn error_wrong_value_count() {
        let (line, msg) = read_err("short.sto", &GOOD.replace("0.5\t1.5\t2.5", "0.5\t1.5"));
        assert_eq!(line, 9);
        assert!(msg.contains("row has 2 values, expected 3") && msg.contains("`b`"), "{msg}");
        let (line, msg) = read_err("long.sto", &GOOD.replace("0.5\t1.5\t2.5", "0.5\t1.5\t2.5\t7\t8"));
        assert_eq!(line, 9);
        assert!(msg.contains("row has 5 values, expected 3"), "{msg}");
    }

    #[test]
    fn error_time_not_increasing() {
        let (line, msg) = read_err("dec.sto", &GOOD.replace("\n1.0\t", "\n0.25\t"));
        assert_eq!(line, 10);
        assert!(msg.contains("`time`") && msg.contains("is before") && msg.contains("line 9"), "{msg}");
        let (line, msg) = read_err("rep.sto", &GOOD.replace("\n1.0\t", "\n0.5\t"));
        assert_eq!(line, 10);
        assert!(msg.contains("repeats"), "{msg}");
    }

    #[test]
    fn error_missing_endheader() {
        let (line, msg) = read_err("noend.sto", &GOOD.replace("endheader\n", ""));
        assert_eq!(line, 6);
        assert!(msg.contains("missing `endheader`") && msg.contains("column labels"), "{msg}");
        let (line, msg) = read_err("noend2.sto", "just a name\nversion=1\n");
        assert_eq!(line, 2);
        assert!(msg.contains("missing `endheader`"), "{msg}");
    }

    #[test]
    fn error_missing_time_column() {
        let (line, msg) = read_err("notime.sto", &GOOD.replace("time\ta\tb", "t\ta\tb"));
        assert_eq!(line, 7);
        assert!(msg.contains("missing `time` column") && msg.contains("`t`"), "{msg}");
        let (_, msg) = read_err("timelater.sto", &GOOD.replace("time\ta\tb", "a\ttime\tb"));
        assert!(msg.contains("position 2"), "{msg}");
        let (line, msg) = read_err("nolabels.sto", "x\nendheader\n\n");
        assert_eq!(line, 3);
        assert!(msg.contains("no column labels"), "{msg}");
    }

    #[test]
    fn error_header_counts() {
        // nRows is a hint (opensim-core's own std files get it wrong): the rows present are read.
        let dir = TempDir::new("nrows");
        let t = Table::read(&dir.file("nrows.sto", &GOOD.replace("nRows=3", "nRows=4"))).unwrap();
        assert_eq!(t.time.len(), 3);
        let (line, msg) = read_err("ncols.sto", &GOOD.replace("nColumns=3", "nColumns=5"));
        assert_eq!(line, 4);
        assert!(msg.contains("5 columns"), "{msg}");
    }

    #[test]
    fn missing_file_is_io_error() {
        assert!(matches!(Table::read(Path::new("/nonexistent/dir/x.sto")), Err(Error::Io { .. })));
    }

    #[test]
    fn writer_layout_and_round_trip() {
        let dir = TempDir::new("write");
        let mut t = Table::read(&dir.file("in.sto", GOOD)).unwrap();
        t.header.push(String::new());
        t.header.push("This file contains results.".into());
        let out = dir.0.join("out.sto");
        t.write_storage(&out, 8).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        let expect = "Static Optimization\nversion=1\nnRows=3\nnColumns=3\ninDegrees=no\n\nThis file contains results.\n\
                      endheader\ntime\ta\tb\n      0.00000000\t      1.00000000\t      2.00000000\n\
                      \x20     0.50000000\t      1.50000000\t      2.50000000\n      1.00000000\t     -0.00100000\t      3.00000000\n";
        assert_eq!(text, expect);
        let back = Table::read(&out).unwrap();
        assert_eq!((back.time, back.columns), (t.time.clone(), t.columns.clone()));

        // Non-finite values are refused, naming the column and the output line.
        t.columns[1][1] = f64::NAN;
        match t.write_storage(&dir.0.join("nan.sto"), 8) {
            Err(Error::Table { line, message, .. }) => {
                assert_eq!(line, 11);
                assert!(message.contains("`b`") && message.contains("NaN"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        t.columns[1][1] = f64::INFINITY;
        assert!(t.write_storage(&dir.0.join("inf.sto"), 8).is_err());
    }

    #[test]
    fn fast_number_parser_is_exact() {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..20_000 {
            let r = next();
            let mant = (r >> 11) as f64 / (1u64 << 53) as f64;
            let e = (r % 40) as i32 - 20;
            let v = (mant - 0.5) * 10f64.powi(e);
            for s in [format!("{v:.8}"), format!("{v:.20}"), format!("{v:e}"), format!("{v}"), format!("{:.3}", v * 1e6)] {
                assert_eq!(parse_number(&s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits), "{s}");
            }
        }
        for s in ["1", "-0", "-0.00000000", "+5.", ".5", "1e5", "1E-5", "5e", "1e+", "--1", "1.2.3", "abc", "inf", "NaN", ""] {
            assert_eq!(parse_number(s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits), "{s}");
        }
    }

    #[test]
    fn reads_fast() {
        let mut s = String::from("t\nversion=1\nnRows=400\nnColumns=81\ninDegrees=no\nendheader\ntime");
        for j in 0..80 {
            let _ = write!(s, "\tc{j}");
        }
        s.push('\n');
        for i in 0..400 {
            let _ = write!(s, "{:16.8}", i as f64 * 0.01);
            for j in 0..80 {
                let _ = write!(s, "\t{:16.8}", ((i * 80 + j) as f64 * 0.37).sin());
            }
            s.push('\n');
        }
        let p = Path::new("fast.sto");
        let t0 = std::time::Instant::now();
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t1 = std::time::Instant::now();
            let t = Table::parse(&s, p).unwrap();
            best = best.min(t1.elapsed().as_secs_f64());
            assert_eq!(t.columns.len(), 80);
        }
        println!("400 x 80 table parsed in {:.3} ms (best of 5; total {:?})", best * 1e3, t0.elapsed());
    }
}
