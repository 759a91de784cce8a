//! `.trc` marker trajectories (motion-capture marker positions over time, tab separated), read
//! as OpenSim's `TRCFileAdapter` reads them:
//!
//! ```text
//! PathFileType  4  (X/Y/Z)  trial.trc
//! DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
//! 60.00     60.00       151        41          mm     60.00         1                   151
//! Frame#  Time  R.ASIS        L.ASIS ...
//!               X1  Y1  Z1    X2  Y2  Z2 ...
//! (blank line)
//! 1       0.000 617.2 1055.3 170.8 ...
//! ```
//!
//! Positions are converted to metres from the file's `Units` (`mm`, `cm` or `m`). A marker that
//! is missing in a frame (its three fields empty, or `NaN`) is `None` for that frame. Every
//! problem is an error naming the file, the line and, for a value, the marker and column.

use crate::math::spatial::Vec3;
use std::path::{Path, PathBuf};

/// Marker trajectories of one trial.
#[derive(Clone, Debug)]
pub struct MarkerTrajectories {
    /// The file read.
    pub path: PathBuf,
    /// `DataRate`, Hz.
    pub data_rate_hz: f64,
    /// `Units` as written (`mm`, `cm` or `m`).
    pub units: String,
    /// Marker names, in column order.
    pub marker_names: Vec<String>,
    /// `Frame#` of each row.
    pub frame: Vec<i64>,
    /// Time of each row, s (strictly increasing).
    pub time_s: Vec<f64>,
    /// Per row, per marker: the position in the lab frame, m (`None`: not seen in that frame).
    pub positions_m: Vec<Vec<Option<Vec3>>>,
}

/// A `.trc` file that cannot be read. (the shared lab-file error).
pub type TrcError = super::lab_file::LabFileError;

impl MarkerTrajectories {
    /// Reads a `.trc` file.
    pub fn read(path: &Path) -> Result<MarkerTrajectories, TrcError> {
        let text = super::lab_file::read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses `.trc` text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<MarkerTrajectories, TrcError> {
        let err = |line: usize, message: String| TrcError::format(path, line, message);
        let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
        let line = |i: usize| lines.get(i).copied().ok_or_else(|| err(i + 1, "the file ends inside the header (a .trc header has 5 lines)".into()));
        if !line(0)?.starts_with("PathFileType") {
            return Err(err(1, "not a .trc file: the first line must start with PathFileType".into()));
        }
        // As TRCFileAdapter (`IO::eraseEmptyElements`): empty fields of the key and value lines
        // are dropped, so values separated by runs of tabs (Rajagopal's walking trial) line up.
        let keys: Vec<&str> = line(1)?.split('\t').map(str::trim).filter(|t| !t.is_empty()).collect();
        let values: Vec<&str> = line(2)?.split('\t').map(str::trim).filter(|t| !t.is_empty()).collect();
        let value_of = |key: &str| keys.iter().position(|k| k.eq_ignore_ascii_case(key)).and_then(|i| values.get(i).copied());
        let data_rate_hz = match value_of("DataRate").map(str::parse::<f64>) {
            Some(Ok(r)) if r.is_finite() && r > 0.0 => r,
            Some(_) => return Err(err(3, "DataRate must be a positive number".into())),
            None => return Err(err(2, "the header has no DataRate".into())),
        };
        let units = value_of("Units").ok_or_else(|| err(2, "the header has no Units".into()))?.to_string();
        let scale = match units.as_str() {
            "mm" => 1e-3,
            "cm" => 1e-2,
            "m" => 1.0,
            other => return Err(err(3, format!("Units '{other}' is not one of mm, cm, m"))),
        };
        let declared_markers = value_of("NumMarkers").map(str::parse::<usize>);
        let names_line = line(3)?;
        let mut cols = names_line.split('\t');
        if cols.next().map(str::trim) != Some("Frame#") || cols.next().map(str::trim) != Some("Time") {
            return Err(err(4, "the marker line must start with Frame# and Time".into()));
        }
        let marker_names: Vec<String> = cols.map(str::trim).filter(|c| !c.is_empty()).map(String::from).collect();
        if let Some(Ok(n)) = declared_markers {
            if n != marker_names.len() {
                return Err(err(4, format!("NumMarkers says {n} but the marker line names {}", marker_names.len())));
            }
        }
        for (k, name) in marker_names.iter().enumerate() {
            if marker_names[..k].contains(name) {
                return Err(err(4, format!("marker '{name}' is named twice")));
            }
        }
        let nm = marker_names.len();
        let (mut frame, mut time_s, mut positions_m) = (Vec::new(), Vec::new(), Vec::new());
        for (i, raw) in lines.iter().enumerate().skip(5) {
            let ln = i + 1;
            if raw.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = raw.split('\t').map(str::trim).collect();
            let f: i64 = fields[0].parse().map_err(|_| err(ln, format!("Frame# '{}' is not an integer", fields[0])))?;
            let t: f64 = match fields.get(1).map(|s| s.parse::<f64>()) {
                Some(Ok(t)) if t.is_finite() => t,
                _ => return Err(err(ln, format!("frame {f}: the time '{}' is not a finite number", fields.get(1).unwrap_or(&"")))),
            };
            if let Some(&prev) = time_s.last() {
                if !(t > prev) {
                    return Err(err(ln, format!("frame {f}: time {t} s does not increase (the previous row is at {prev} s)")));
                }
            }
            if fields.len() > 2 + 3 * nm && fields[2 + 3 * nm..].iter().any(|s| !s.is_empty()) {
                return Err(err(ln, format!("frame {f}: {} values for {nm} markers (3 each)", fields.len() - 2)));
            }
            let mut row = Vec::with_capacity(nm);
            for (m, name) in marker_names.iter().enumerate() {
                let mut xyz = [f64::NAN; 3];
                let mut empty = 0;
                for (k, v) in xyz.iter_mut().enumerate() {
                    let s = fields.get(2 + 3 * m + k).copied().unwrap_or("");
                    if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                        empty += 1;
                        continue;
                    }
                    *v = s.parse::<f64>().map_err(|_| err(ln, format!("frame {f}, marker '{name}', column {}: '{s}' is not a number", 3 + 3 * m + k)))?;
                    if !v.is_finite() {
                        return Err(err(ln, format!("frame {f}, marker '{name}', column {}: '{s}' is not finite", 3 + 3 * m + k)));
                    }
                }
                row.push(match empty {
                    0 => Some(Vec3::new(xyz[0], xyz[1], xyz[2]) * scale),
                    3 => None,
                    _ => return Err(err(ln, format!("frame {f}, marker '{name}': only {} of its 3 coordinates are given", 3 - empty))),
                });
            }
            frame.push(f);
            time_s.push(t);
            positions_m.push(row);
        }
        if time_s.is_empty() {
            return Err(err(lines.len().max(1), "the file has no data rows".into()));
        }
        Ok(MarkerTrajectories { path: path.to_path_buf(), data_rate_hz, units, marker_names, frame, time_s, positions_m })
    }

    /// Index of a marker by name.
    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.marker_names.iter().position(|n| n == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t2\t2\tmm\nFrame#\tTime\tA\t\t\tB\t\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n";

    #[test]
    fn header_values_separated_by_runs_of_tabs() {
        let text = HEADER.replace("100\t100\t2\t2\tmm", "  100.0\t\t  100.0\t\t 2\t\t 2\t\t mm") + "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
        let t = MarkerTrajectories::parse(&text, Path::new("t.trc")).unwrap();
        assert_eq!((t.data_rate_hz, t.units.as_str(), t.time_s.len()), (100.0, "mm", 2));
    }

    fn parse(body: &str) -> Result<MarkerTrajectories, TrcError> {
        MarkerTrajectories::parse(&format!("{HEADER}{body}"), Path::new("t.trc"))
    }

    #[test]
    fn reads_positions_in_metres_and_missing_markers() {
        let m = parse("1\t0.00\t1000\t2000\t-3000\t\t\t\n2\t0.01\t1\t2\t3\t4\t5\t6\t\n").unwrap();
        assert_eq!(m.marker_names, ["A", "B"]);
        assert_eq!(m.time_s, [0.0, 0.01]);
        assert_eq!(m.positions_m[0][0], Some(Vec3::new(1.0, 2.0, -3.0)));
        assert_eq!(m.positions_m[0][1], None);
        assert_eq!(m.positions_m[1][1], Some(Vec3::new(0.004, 0.005, 0.006)));
    }

    #[test]
    fn errors_name_line_frame_marker_and_column() {
        let e = parse("1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\tx\t3\t4\t5\t6\n").unwrap_err().to_string();
        assert!(e.contains("t.trc:8:") && e.contains("frame 2, marker 'A', column 4") && e.contains("'x'"), "{e}");
        let e = parse("1\t0.01\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n").unwrap_err().to_string();
        assert!(e.contains("t.trc:8:") && e.contains("does not increase"), "{e}");
        let e = parse("1\t0.00\t1\t2\t\t4\t5\t6\n").unwrap_err().to_string();
        assert!(e.contains("t.trc:7:") && e.contains("marker 'A': only 2 of its 3"), "{e}");
        let e = parse("1\t0.00\t1\t2\t3\t4\t5\t6\t7\n").unwrap_err().to_string();
        assert!(e.contains("7 values for 2 markers"), "{e}");
        let e = parse("").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let e = MarkerTrajectories::parse(&HEADER.replace("\tmm\n", "\tinch\n"), Path::new("t.trc")).unwrap_err().to_string();
        assert!(e.contains("t.trc:3:") && e.contains("'inch'"), "{e}");
        let e = MarkerTrajectories::parse(&HEADER.replace("\t2\tmm", "\t3\tmm"), Path::new("t.trc")).unwrap_err().to_string();
        assert!(e.contains("NumMarkers says 3"), "{e}");
    }
}
