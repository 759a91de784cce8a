//! OpenSense orientation files: `.sto` tables of IMU orientations as quaternions, read as
//! OpenSim 4.6's `STOFileAdapter_<SimTK::Quaternion>` (`TimeSeriesTable_<Quaternion>`) reads them:
//!
//! ```text
//! DataRate=100.000000
//! DataType=Quaternion
//! version=3
//! OpenSimVersion=4.1
//! endheader
//! time    torso_imu                 pelvis_imu ...
//! 0       0.51,0.457,-0.669,0.288   0.515,0.457,-0.657,0.307 ...
//! ```
//!
//! Columns are tab separated; each cell holds the four components `w,x,y,z` separated by commas,
//! which are normalized as SimTK's `Quaternion(w, x, y, z)` normalizes them. A cell whose
//! components are `NaN` is a missing sample (`None`; OpenSense skips it). Deviation from 4.6:
//! SimTK turns an all-zero quaternion silently into the identity rotation and one of length below
//! machine epsilon into NaN; sinew refuses both, since neither is a measured orientation. Every
//! problem is an error naming the file, the line and, for a value, the row and the column.

use crate::math::spatial::Mat3;
use std::path::{Path, PathBuf};

/// A unit quaternion `[w, x, y, z]` (scalar first, as SimTK and OpenSense write it).
pub type Quat = [f64; 4];

/// IMU orientations over time, as quaternions of each sensor frame in the sensor's world frame.
#[derive(Clone, Debug)]
pub struct Orientations {
    /// The file read.
    pub path: PathBuf,
    /// The header's `key=value` lines (without `endheader`), in file order.
    pub metadata: Vec<(String, String)>,
    /// Column labels (IMU names, e.g. `pelvis_imu`), in file order.
    pub labels: Vec<String>,
    /// Time of each row, s (strictly increasing).
    pub time_s: Vec<f64>,
    /// Per row, per column: the normalized quaternion (`None`: missing, written as NaN).
    pub quaternions: Vec<Vec<Option<Quat>>>,
    /// 1-based file line of each row, for messages.
    pub lines: Vec<usize>,
}

/// An orientation file that cannot be read. (the shared lab-file error).
pub type OrientationsError = super::lab_file::LabFileError;

impl Orientations {
    /// Reads an orientation `.sto` file.
    pub fn read(path: &Path) -> Result<Orientations, OrientationsError> {
        let text = super::lab_file::read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses orientation `.sto` text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Orientations, OrientationsError> {
        let err = |line: usize, message: String| OrientationsError::format(path, line, message);
        let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
        if lines.iter().all(|l| l.trim().is_empty()) {
            return Err(err(1, "the file is empty (an orientation .sto needs a header, endheader, a label line and data rows)".into()));
        }
        let end = lines.iter().position(|l| l.trim() == "endheader").ok_or_else(|| err(1, "no 'endheader' line: not an OpenSim .sto file".into()))?;
        let mut metadata = Vec::new();
        for (i, l) in lines[..end].iter().enumerate() {
            if let Some((k, v)) = l.split_once('=') {
                metadata.push((k.trim().to_string(), v.trim().to_string()));
            } else if !l.trim().is_empty() {
                metadata.push((l.trim().to_string(), String::new()));
            }
            if l.split_once('=').is_some_and(|(k, v)| k.trim() == "DataType" && v.trim() != "Quaternion") {
                return Err(err(
                    i + 1,
                    format!("DataType is '{}', not Quaternion: this is not an orientation file", l.split_once('=').map_or("", |p| p.1.trim())),
                ));
            }
        }
        let mut rest = lines.iter().enumerate().skip(end + 1).filter(|(_, l)| !l.trim().is_empty());
        let (label_i, label_line) = rest.next().ok_or_else(|| err(end + 1, "the file ends after endheader: no label line and no data rows".into()))?;
        let mut cols = label_line.split('\t').map(str::trim);
        if cols.next() != Some("time") {
            return Err(err(label_i + 1, "the label line must start with 'time'".into()));
        }
        let labels: Vec<String> = cols.map(String::from).collect();
        for (k, name) in labels.iter().enumerate() {
            if name.is_empty() {
                return Err(err(label_i + 1, format!("column {} has an empty label", k + 2)));
            }
            if labels[..k].contains(name) {
                return Err(err(label_i + 1, format!("column '{name}' is named twice")));
            }
        }
        if labels.is_empty() {
            return Err(err(label_i + 1, "the label line names no IMU column".into()));
        }
        let (mut time_s, mut quaternions, mut row_lines) = (Vec::new(), Vec::new(), Vec::new());
        for (i, raw) in rest {
            let ln = i + 1;
            let row = time_s.len() + 1;
            let mut fields: Vec<&str> = raw.split('\t').map(str::trim).collect();
            // Trailing empty fields (a tab at the end of the line) are not values.
            while fields.len() > labels.len() + 1 && fields.last() == Some(&"") {
                fields.pop();
            }
            let t = match crate::io::osim::xml::parse_f64(fields[0]) {
                Some(t) if t.is_finite() => t,
                _ => return Err(err(ln, format!("row {row}: the time '{}' is not a finite number", fields[0]))),
            };
            if let Some(&prev) = time_s.last() {
                if !(t > prev) {
                    return Err(err(ln, format!("row {row}: time {t} s does not increase (the previous row is at {prev} s)")));
                }
            }
            if fields.len() != labels.len() + 1 {
                return Err(err(ln, format!("row {row} (time {t} s): {} values for {} IMU columns", fields.len() - 1, labels.len())));
            }
            let mut q_row = Vec::with_capacity(labels.len());
            for (c, (cell, label)) in fields[1..].iter().zip(&labels).enumerate() {
                let at = || format!("row {row} (time {t} s), column {} '{label}'", c + 2);
                let comps: Vec<&str> = cell.split(',').map(str::trim).collect();
                if comps.len() != 4 {
                    return Err(err(ln, format!("{}: '{cell}' has {} components; a quaternion has 4 (w,x,y,z)", at(), comps.len())));
                }
                let mut q = [0.0; 4];
                for (v, s) in q.iter_mut().zip(&comps) {
                    *v = crate::io::osim::xml::parse_f64(s).ok_or_else(|| err(ln, format!("{}: '{s}' is not a number", at())))?;
                }
                if q.iter().any(|v| v.is_nan()) {
                    q_row.push(None);
                    continue;
                }
                if q.iter().any(|v| v.is_infinite()) {
                    return Err(err(ln, format!("{}: '{cell}' is not finite", at())));
                }
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                if norm < f64::EPSILON {
                    return Err(err(
                        ln,
                        format!("{}: the quaternion '{cell}' has length {norm:e}, not an orientation (OpenSim would read it as the identity or as NaN)", at()),
                    ));
                }
                q_row.push(Some(q.map(|v| v / norm)));
            }
            time_s.push(t);
            quaternions.push(q_row);
            row_lines.push(ln);
        }
        if time_s.is_empty() {
            return Err(err(lines.len().max(1), "the file has no data rows".into()));
        }
        Ok(Orientations { path: path.to_path_buf(), metadata, labels, time_s, quaternions, lines: row_lines })
    }

    /// Index of a column by label.
    pub fn column_index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|n| n == label)
    }

    /// The header value of `key`, if present.
    pub fn metadata_value(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// Rotation matrix of a unit quaternion `[w, x, y, z]` (SimTK `Rotation(Quaternion)`).
pub fn quat_to_rotation(q: &Quat) -> Mat3 {
    let [w, x, y, z] = *q;
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let (wx, wy, wz, xy, xz, yz) = (w * x, w * y, w * z, x * y, x * z, y * z);
    Mat3::new(
        ww + xx - yy - zz,
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        ww - xx + yy - zz,
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        ww - xx - yy + zz,
    )
}

/// Unit quaternion `[w, x, y, z]` with `w >= 0` of a rotation matrix (SimTK
/// `convertRotationToQuaternion`: from the trace or the largest diagonal element).
pub fn rotation_to_quat(r: &Mat3) -> Quat {
    let tr = r[(0, 0)] + r[(1, 1)] + r[(2, 2)];
    let mut q = if tr >= r[(0, 0)] && tr >= r[(1, 1)] && tr >= r[(2, 2)] {
        [1.0 + tr, r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]]
    } else {
        let i = if r[(0, 0)] >= r[(1, 1)] && r[(0, 0)] >= r[(2, 2)] {
            0
        } else if r[(1, 1)] >= r[(2, 2)] {
            1
        } else {
            2
        };
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let mut q = [0.0; 4];
        q[0] = r[(k, j)] - r[(j, k)];
        q[i + 1] = 1.0 + r[(i, i)] - r[(j, j)] - r[(k, k)];
        q[j + 1] = r[(i, j)] + r[(j, i)];
        q[k + 1] = r[(k, i)] + r[(i, k)];
        q
    };
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let s = if q[0] < 0.0 { -1.0 / norm } else { 1.0 / norm };
    for v in &mut q {
        *v *= s;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "DataRate=100.000000\nDataType=Quaternion\nversion=3\nOpenSimVersion=4.1\nendheader\ntime\ta_imu\tb_imu\n";

    fn parse(body: &str) -> Result<Orientations, OrientationsError> {
        Orientations::parse(&format!("{HEADER}{body}"), Path::new("o.sto"))
    }

    #[test]
    fn reads_and_normalizes_quaternions_and_missing_cells() {
        let o = parse("0\t2,0,0,0\t0.5,0.5,0.5,0.5\t\r\n0.01\tnan,nan,nan,nan\t0,1,0,0\n").unwrap();
        assert_eq!(o.labels, ["a_imu", "b_imu"]);
        assert_eq!(o.time_s, [0.0, 0.01]);
        assert_eq!(o.quaternions[0][0], Some([1.0, 0.0, 0.0, 0.0]));
        assert_eq!(o.quaternions[1][0], None);
        assert_eq!(o.metadata_value("DataRate"), Some("100.000000"));
        assert_eq!(o.lines, [7, 8]);
    }

    #[test]
    fn errors_name_line_row_and_column() {
        let e = parse("0\t1,0,0,0\t1,0,0\n").unwrap_err().to_string();
        assert!(e.contains("o.sto:7:") && e.contains("row 1") && e.contains("column 3 'b_imu'") && e.contains("3 components"), "{e}");
        let e = parse("0\t1,0,0,0\t1,0,0,0\n0.01\t1,x,0,0\t1,0,0,0\n").unwrap_err().to_string();
        assert!(e.contains("o.sto:8:") && e.contains("row 2") && e.contains("'a_imu'") && e.contains("'x'"), "{e}");
        let e = parse("0\t0,0,0,0\t1,0,0,0\n").unwrap_err().to_string();
        assert!(e.contains("row 1") && e.contains("'a_imu'") && e.contains("length"), "{e}");
        let e = parse("0\t1,0,0,0\n").unwrap_err().to_string();
        assert!(e.contains("1 values for 2 IMU columns"), "{e}");
        let e = parse("0\t1,0,0,0\t1,0,0,0\n0\t1,0,0,0\t1,0,0,0\n").unwrap_err().to_string();
        assert!(e.contains("does not increase"), "{e}");
        let e = parse("").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let e = Orientations::parse("", Path::new("o.sto")).unwrap_err().to_string();
        assert!(e.contains("o.sto:1:") && e.contains("empty"), "{e}");
        let e = Orientations::parse(&HEADER.replace("Quaternion", "double"), Path::new("o.sto")).unwrap_err().to_string();
        assert!(e.contains("o.sto:2:") && e.contains("not Quaternion"), "{e}");
    }

    #[test]
    fn quaternion_round_trip() {
        for q in [[0.5105588968224414, 0.4570645371936038, -0.6688411554744984, 0.2882240976375608], [0.0, 0.6, 0.0, 0.8], [0.1, -0.9, 0.3, 0.3]] {
            let n = q.iter().map(|v: &f64| v * v).sum::<f64>().sqrt();
            let q = q.map(|v| v / n);
            let r = quat_to_rotation(&q);
            assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-14);
            let back = rotation_to_quat(&r);
            let s = if q[0] < 0.0 { -1.0 } else { 1.0 };
            for k in 0..4 {
                assert!((back[k] - s * q[k]).abs() < 1e-14, "{q:?} {back:?}");
            }
        }
    }
}
