//! C3D motion-capture files (read with the `c3dio` crate): marker trajectories as
//! [`MarkerTrajectories`] (the `.trc` equivalent, in metres), analog channels by label with
//! their rate and scaling, and force platforms (types 2, 3 and 4) turned into a ground
//! reaction table in OpenSim's external-loads `.mot` layout.
//!
//! Conventions:
//! - positions are converted to metres from `POINT:UNITS` (`mm`, `cm`, `m`); a point whose
//!   residual is negative (the C3D "invalid" flag) or that is not finite is `None`;
//! - frame `i` (0-based) has time `(first_frame - 1 + i) / POINT:RATE` and the frame number
//!   `first_frame + i` (`first_frame` is the header's 1-based first frame); analog sample `k`
//!   has time `(first_frame - 1) / POINT:RATE + k / ANALOG:RATE`;
//! - analog values are `(raw - ANALOG:OFFSET) * ANALOG:SCALE * ANALOG:GEN_SCALE`, as c3dio
//!   computes them;
//! - force platforms follow the C3D specification as ezc3d (the library OpenSim's
//!   `C3DFileAdapter` uses) evaluates it: the plate axes from `FORCE_PLATFORM:CORNERS`
//!   (x along corner 1 − corner 2, y from corner 1 − corner 4, z = x × y), the plate centre at
//!   the corners' mean, `FORCE_PLATFORM:ORIGIN` negated when its z is positive, type 4 signals
//!   multiplied by `CAL_MATRIX` (column-major, as the specification stores it), and the
//!   centre of pressure and free moment from the moment about the plate centre. Forces are
//!   those the plate measures (as ezc3d returns them), in the lab frame of the C3D file.

use super::table::Table;
use super::trc::MarkerTrajectories;
use crate::math::spatial::Vec3;
use std::path::{Path, PathBuf};

/// A C3D file that cannot be read or converted.
#[derive(Debug, thiserror::Error)]
pub enum C3dError {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// c3dio refused the file.
    #[error("{path}: not a readable C3D file: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// c3dio's description.
        message: String,
    },
    /// A parameter or value is invalid (`element` names the parameter, marker, channel or
    /// plate; `frame` is 1-based when given).
    #[error("{path}: {element}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is at fault (e.g. `POINT:UNITS`, `force plate 2`).
        element: String,
        /// What is wrong.
        message: String,
    },
}

/// Analog channels of a C3D file, already scaled.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalogChannels {
    /// `ANALOG:RATE`, Hz.
    pub rate_hz: f64,
    /// `ANALOG:LABELS`.
    pub labels: Vec<String>,
    /// `ANALOG:UNITS` (empty strings where absent).
    pub units: Vec<String>,
    /// `ANALOG:SCALE` per channel.
    pub scales: Vec<f64>,
    /// `ANALOG:GEN_SCALE`.
    pub gen_scale: f64,
    /// Time of each sample, s.
    pub time_s: Vec<f64>,
    /// Column-major scaled values: `values[channel][sample]`.
    pub values: Vec<Vec<f64>>,
}

impl AnalogChannels {
    /// Index of the channel labelled `label`.
    pub fn channel_index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// One force platform's parameters, in metres and the plate's own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ForcePlate {
    /// `FORCE_PLATFORM:TYPE` (1 to 4).
    pub plate_type: u8,
    /// Corners in the lab frame, m.
    pub corners_m: [Vec3; 4],
    /// `ORIGIN` (negated if its z was positive), m, plate frame.
    pub origin_m: Vec3,
    /// 0-based analog channel indices (6 for types 2 and 4, 8 for type 3).
    pub channels: Vec<usize>,
    /// `CAL_MATRIX` for type 4 (row i, column j as in the specification's matrix).
    pub cal_matrix: Option<[[f64; 6]; 6]>,
}

/// Everything sinew takes from one C3D file.
#[derive(Clone, Debug)]
pub struct C3dTrial {
    /// The file read.
    pub path: PathBuf,
    /// Marker trajectories, m.
    pub markers: MarkerTrajectories,
    /// Analog channels.
    pub analog: AnalogChannels,
    /// Force platforms.
    pub plates: Vec<ForcePlate>,
    /// Metres per unit of the file's positions.
    pub metres_per_unit: f64,
}

/// Ground reactions of one plate at one analog sample, lab frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSample {
    /// Force, N.
    pub force_n: Vec3,
    /// Centre of pressure, m.
    pub cop_m: Vec3,
    /// Free moment about the centre of pressure, N·m.
    pub free_moment_nm: Vec3,
    /// Moment about the plate centre, N·m, lab frame.
    pub moment_at_centre_nm: Vec3,
}

fn units_to_metres(u: &str) -> Option<f64> {
    match u.trim() {
        "mm" => Some(1e-3),
        "cm" => Some(1e-2),
        "m" => Some(1.0),
        _ => None,
    }
}

/// One parameter of a C3D parameter section, as stored.
struct RawParameter {
    /// Group name (upper case).
    group: String,
    /// Parameter name (upper case).
    name: String,
    /// Element type: -1 char, 1 byte, 2 integer, 4 float.
    ty: i8,
    /// Dimensions as c3dio keeps them (zeros, and ones of numbers, dropped).
    dims: Vec<usize>,
    /// Byte range of the data in the file.
    data: std::ops::Range<usize>,
}

/// The processor format (1 Intel, 2 DEC, 3 MIPS) and the parameters of C3D `bytes`, walked as
/// c3dio 0.8 walks them (the section from block 2 up to the data block, records chained by
/// unsigned offsets), with every index checked; `Err` says what c3dio would read out of bounds.
fn raw_parameters(bytes: &[u8]) -> Result<(u8, Vec<RawParameter>), String> {
    if bytes.len() < 512 {
        return Err(format!("{} bytes: shorter than the 512-byte header", bytes.len()));
    }
    let pblock = bytes[0] as usize;
    if pblock == 0 || bytes.len() < 512 * pblock {
        return Err(format!("parameter block {pblock} is not in the file"));
    }
    let processor = bytes[512 * (pblock - 1) + 3].wrapping_sub(83);
    if !(1..=3).contains(&processor) {
        return Err(format!("unknown processor type {}", bytes[512 * (pblock - 1) + 3]));
    }
    let u16_at = |b: &[u8]| if processor == 3 { u16::from_be_bytes([b[0], b[1]]) } else { u16::from_le_bytes([b[0], b[1]]) } as usize;
    let dblock = u16_at(&bytes[16..18]);
    if dblock < 3 || bytes.len() < 512 * dblock {
        return Err(format!("data block {dblock} is not in the file (or leaves no parameter section)"));
    }
    let sec = &bytes[512..512 * (dblock - 1)];
    let oob = |what: &str, at: usize| format!("parameter section: {what} at byte {} runs past its end", 512 + at);
    let get = |r: std::ops::Range<usize>, what: &str| sec.get(r.clone()).ok_or_else(|| oob(what, r.start));
    let mut groups: Vec<(i8, String)> = Vec::new();
    let mut params: Vec<(i8, RawParameter)> = Vec::new();
    let mut index = 4;
    // Each record's successor starts after its name, so the walk ends within the section.
    while index + 1 < sec.len() {
        let id = sec[index + 1] as i8;
        if id == 0 {
            break;
        }
        // c3dio takes `abs()` of the signed name length and group id, which overflows for -128.
        if sec[index] as i8 == i8::MIN || id == i8::MIN {
            return Err(format!("parameter section: record at byte {} has a name length or id of -128", 512 + index));
        }
        let len = (sec[index] as i8).unsigned_abs() as usize;
        // As c3dio: bytes as Latin-1 characters; parameter names upper-cased, group names not.
        let raw_name: String = get(index + 2..index + 2 + len, "a name")?.iter().map(|&b| b as char).collect();
        let off = index + 2 + len;
        let next = u16_at(get(off..off + 2, "an offset")?) + off;
        let mut i = off + 2;
        if id < 0 {
            groups.push((id.unsigned_abs() as i8, raw_name));
        } else {
            let name = raw_name.to_ascii_uppercase();
            let ty = *get(i..i + 1, "a type")?.first().unwrap_or(&0) as i8;
            if !matches!(ty, -1 | 1 | 2 | 4) {
                return Err(format!("parameter section: parameter {name} has type {ty}"));
            }
            let nd = *get(i + 1..i + 2, "a dimension count")?.first().unwrap_or(&0) as usize;
            // As c3dio counts elements: zero dimensions (and, except for characters, ones) are
            // dropped, and no dimension left means one element.
            let dims: Vec<usize> = get(i + 2..i + 2 + nd, "dimensions")?.iter().map(|&d| d as usize).filter(|&d| d != 0 && (ty == -1 || d != 1)).collect();
            let n: usize = dims.iter().product();
            let first = i + 2 + nd;
            let end = first + n * ty.unsigned_abs() as usize;
            get(first..end, "data")?;
            params.push((id, RawParameter { group: String::new(), name, ty, dims, data: 512 + first..512 + end }));
            i = end;
        }
        let dl = *get(i..i + 1, "a description length")?.first().unwrap_or(&0) as usize;
        get(i + 1..i + 1 + dl, "a description")?;
        index = next;
    }
    // c3dio then adds each of its required groups the file does not declare, with the ids after
    // the largest declared one (in its order), so a parameter of an undeclared id can land in,
    // say, FORCE_PLATFORM.
    const REQUIRED_GROUPS: [&str; 8] = ["POINT", "ANALOG", "FORCE_PLATFORM", "EVENT", "EVENT_CONTEXT", "TRIAL", "MANUFACTURER", "SEG"];
    let mut max_id = groups.iter().map(|g| g.0).max().unwrap_or(0);
    for required in REQUIRED_GROUPS {
        if !groups.iter().any(|g| g.1 == required) {
            max_id = max_id.checked_add(1).ok_or_else(|| "parameter section: group ids leave no room for the required groups (id 127 in use)".to_string())?;
            groups.push((max_id, required.to_string()));
        }
    }
    let out = params
        .into_iter()
        .map(|(id, mut p)| {
            // c3dio keeps the last group of an id.
            p.group = groups.iter().rfind(|g| g.0 == id).map(|g| g.1.clone()).unwrap_or_default();
            p
        })
        .collect();
    Ok((processor, out))
}

/// A 4-byte float in the processor format (1 Intel, 2 DEC: words swapped and a quarter of the
/// IEEE value, 3 MIPS big-endian).
fn f32_of(processor: u8, b: &[u8]) -> f32 {
    match processor {
        1 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        2 => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        _ => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// The values and dimensions of the float parameter `group:name` of C3D `bytes` (Intel, DEC or
/// MIPS processor formats). `None` if absent, not a float parameter, or the section is malformed.
fn find_float_parameter(bytes: &[u8], group: &str, name: &str) -> Option<(Vec<f32>, Vec<usize>)> {
    let (processor, params) = raw_parameters(bytes).ok()?;
    // c3dio keeps the last of parameters with the same name.
    let p = params.into_iter().rfind(|p| p.group == group && p.name == name)?;
    if p.ty != 4 {
        return None;
    }
    let vals = bytes.get(p.data)?.chunks_exact(4).map(|b| f32_of(processor, b)).collect();
    Some((vals, p.dims))
}

/// Parameters c3dio 0.8 reads as scalars (indexing their first element, or two for
/// `FORCE_PLATFORM:ZERO`): present but shorter, they would make it panic.
const SCALAR_PARAMETERS: &[(&str, &str, usize)] = &[
    ("ANALOG", "USED", 1),
    ("ANALOG", "GEN_SCALE", 1),
    ("ANALOG", "RATE", 1),
    ("ANALOG", "BITS", 1),
    ("POINT", "FRAMES", 1),
    ("POINT", "LONG_FRAMES", 1),
    ("POINT", "USED", 1),
    ("POINT", "RATE", 1),
    ("POINT", "SCALE", 1),
    ("FORCE_PLATFORM", "USED", 1),
    ("FORCE_PLATFORM", "ZERO", 2),
    ("EVENT", "USED", 1),
    ("EVENT_CONTEXT", "USED", 1),
    ("SEG", "MARKER_DIAMETER", 1),
    ("SEG", "ACC_FACTOR", 1),
    ("SEG", "NOISE_FACTOR", 1),
    ("SEG", "RESIDUAL_ERROR_FACTOR", 1),
    ("SEG", "INTERSECTION_LIMIT", 1),
];

/// Checks what c3dio 0.8 would otherwise panic on: the parameter section must be readable,
/// scalar parameters must hold their elements, and force platforms need `FORCE_PLATFORM:CHANNEL`.
fn precheck(bytes: &[u8], path: &Path) -> Result<(), C3dError> {
    let ferr = |element: String, message: &str| C3dError::Format { path: path.to_path_buf(), element, message: message.into() };
    let (processor, params) = raw_parameters(bytes).map_err(|message| C3dError::Parse { path: path.to_path_buf(), message })?;
    // c3dio sizes its point and analog grids from the header before it looks at the data:
    // bound them by the file's size (a point takes at least 8 bytes, a sample 2).
    let u16_at = |i: usize| if processor == 3 { u16::from_be_bytes([bytes[i], bytes[i + 1]]) } else { u16::from_le_bytes([bytes[i], bytes[i + 1]]) } as usize;
    let (markers, first, last) = (u16_at(2), u16_at(6), u16_at(8));
    let frames = (last as u16).wrapping_sub(first as u16).wrapping_add(1) as usize;
    let budget = bytes.len() + 8_000_000;
    if frames * markers * 8 > budget {
        return Err(ferr("header".into(), &format!("{frames} frames of {markers} points do not fit in a {}-byte file", bytes.len())));
    }
    let first_number = |g: &str, n: &str| -> Option<f64> {
        let p = params.iter().rfind(|p| p.group == g && p.name == n)?;
        let b = bytes.get(p.data.clone())?;
        match p.ty {
            1 => b.first().map(|&v| v as f64),
            2 if b.len() >= 2 => Some(if processor == 3 { i16::from_be_bytes([b[0], b[1]]) } else { i16::from_le_bytes([b[0], b[1]]) } as f64),
            4 if b.len() >= 4 => Some(f32_of(processor, b) as f64),
            _ => None,
        }
    };
    // c3dio turns the signed counts into sizes (`as usize`): a negative one asks for a huge vector.
    for (g, n) in [("EVENT", "USED"), ("EVENT_CONTEXT", "USED"), ("ANALOG", "USED"), ("POINT", "USED"), ("FORCE_PLATFORM", "USED")] {
        if first_number(g, n).is_some_and(|v| v < 0.0) {
            return Err(ferr(format!("{g}:{n}"), "must not be negative"));
        }
    }
    // c3dio reads each event's time from the header's 512 bytes (4 bytes each from byte 304).
    if first_number("EVENT", "USED").is_some_and(|v| v > 52.0) {
        return Err(ferr("EVENT:USED".into(), "more than 52 events: the C3D reader (c3dio 0.8) cannot read them"));
    }
    let used = first_number("ANALOG", "USED").unwrap_or(0.0).max(0.0) as usize;
    let (per_frame, per_channel) = (u16_at(4), u16_at(18));
    if used * per_channel > 0 && (per_frame != used * per_channel || frames * per_frame * 2 > budget) {
        return Err(ferr(
            "header".into(),
            &format!("{per_frame} analog samples per frame do not match ANALOG:USED {used} x {per_channel} per channel, or do not fit in the file"),
        ));
    }
    for p in &params {
        let n = p.data.len() / (p.ty.unsigned_abs().max(1) as usize);
        if let Some(&(_, _, need)) = SCALAR_PARAMETERS.iter().find(|s| s.0 == p.group && s.1 == p.name) {
            if p.ty == -1 || n < need {
                return Err(ferr(format!("{}:{}", p.group, p.name), &format!("must hold at least {need} number(s)")));
            }
        }
    }
    let has = |g: &str, n: &str| params.iter().any(|p| p.group == g && p.name == n);
    let plates = first_number("FORCE_PLATFORM", "USED").is_some_and(|v| v != 0.0);
    if plates && !has("FORCE_PLATFORM", "CHANNEL") {
        return Err(ferr("FORCE_PLATFORM:CHANNEL".into(), "missing while FORCE_PLATFORM:USED is not zero"));
    }
    Ok(())
}

fn parse_error(path: &Path, e: c3dio::C3dParseError) -> C3dError {
    C3dError::Parse { path: path.to_path_buf(), message: format!("{e:?}") }
}

impl C3dTrial {
    /// Reads a C3D file.
    pub fn read(path: &Path) -> Result<C3dTrial, C3dError> {
        let bytes = std::fs::read(path).map_err(|source| C3dError::Io { path: path.to_path_buf(), source })?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses C3D bytes; `path` names them in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<C3dTrial, C3dError> {
        let ferr = |element: &str, message: String| C3dError::Format { path: path.to_path_buf(), element: element.into(), message };
        // c3dio indexes slices by header and parameter values: what is known to make it panic is
        // refused first, and any other panic is contained.
        precheck(bytes, path)?;
        let parsed = std::panic::catch_unwind(|| c3dio::C3d::from_bytes(bytes).map_err(Box::new));
        let c3d = match parsed {
            Ok(r) => r.map_err(|e| parse_error(path, *e))?,
            Err(_) => return Err(C3dError::Parse { path: path.to_path_buf(), message: "corrupt file (the C3D reader failed on it)".into() }),
        };
        let pts = &c3d.points;
        let units: String = pts.units.iter().collect::<String>().trim().trim_matches('\0').to_string();
        let n_frames = pts.rows();
        let n_markers = pts.cols();
        let metres_per_unit = if n_markers == 0 && units.is_empty() {
            1e-3
        } else {
            units_to_metres(&units).ok_or_else(|| ferr("POINT:UNITS", format!("unknown unit `{units}` (expected mm, cm or m)")))?
        };
        let rate = pts.frame_rate as f64;
        if n_frames > 0 && !(rate > 0.0 && rate.is_finite()) {
            return Err(ferr("POINT:RATE", format!("must be positive, got {rate}")));
        }
        let first = pts.first_frame.max(1) as f64;
        let mut labels: Vec<String> = pts.labels.iter().map(|l| l.trim().to_string()).collect();
        labels.resize(n_markers, String::new());
        for (j, l) in labels.iter_mut().enumerate() {
            if l.is_empty() {
                *l = format!("marker{}", j + 1);
            }
        }
        let mut positions_m = Vec::with_capacity(n_frames);
        let mut time_s = Vec::with_capacity(n_frames);
        let mut frame = Vec::with_capacity(n_frames);
        for i in 0..n_frames {
            let row = &pts.points[i];
            positions_m.push(
                row.iter()
                    .map(|p| {
                        let v = Vec3::new(p.point[0] as f64, p.point[1] as f64, p.point[2] as f64) * metres_per_unit;
                        (p.residual >= 0.0 && v.iter().all(|x| x.is_finite())).then_some(v)
                    })
                    .collect(),
            );
            time_s.push((first - 1.0 + i as f64) / rate);
            frame.push(first as i64 + i as i64);
        }
        let markers = MarkerTrajectories {
            path: path.to_path_buf(),
            data_rate_hz: if n_frames > 0 { rate } else { 0.0 },
            units: units.clone(),
            marker_names: labels,
            frame,
            time_s,
            positions_m,
        };
        // Analog.
        let an = &c3d.analog;
        let n_ch = an.cols();
        let n_samples = an.rows();
        let arate = an.rate as f64;
        if n_samples > 0 && !(arate > 0.0 && arate.is_finite()) {
            return Err(ferr("ANALOG:RATE", format!("must be positive, got {arate}")));
        }
        let mut alabels: Vec<String> = an.labels.iter().map(|l| l.trim().to_string()).collect();
        alabels.resize(n_ch, String::new());
        for (j, l) in alabels.iter_mut().enumerate() {
            if l.is_empty() {
                *l = format!("channel{}", j + 1);
            }
        }
        let mut aunits: Vec<String> = an.units.iter().map(|l| l.trim().to_string()).collect();
        aunits.resize(n_ch, String::new());
        let t0 = if rate > 0.0 { (first - 1.0) / rate } else { 0.0 };
        let mut values: Vec<Vec<f64>> = (0..n_ch).map(|_| Vec::with_capacity(n_samples)).collect();
        for k in 0..n_samples {
            let row = &an.analog[k];
            for j in 0..n_ch {
                values[j].push(row[j]);
            }
        }
        let analog = AnalogChannels {
            rate_hz: if n_samples > 0 { arate } else { 0.0 },
            labels: alabels,
            units: aunits,
            scales: an.scales.iter().map(|&s| s as f64).collect(),
            gen_scale: an.gen_scale as f64,
            time_s: (0..n_samples).map(|k| t0 + k as f64 / arate).collect(),
            values,
        };
        // Force platforms.
        let mut plates = Vec::new();
        for (i, fp) in c3d.forces.force_platforms.iter().enumerate() {
            let name = format!("force plate {}", i + 1);
            let plate_type = match fp.plate_type {
                c3dio::ForcePlatformType::Type1 => 1,
                c3dio::ForcePlatformType::Type2 => 2,
                c3dio::ForcePlatformType::Type3 => 3,
                c3dio::ForcePlatformType::Type4 => 4,
            };
            let corners: &[[f32; 3]; 4] = &fp.corners;
            let corners_m = corners.map(|c| Vec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * metres_per_unit);
            let o: &[f32; 3] = &fp.origin;
            let mut origin_m = Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64) * metres_per_unit;
            if origin_m.z > 0.0 {
                origin_m = -origin_m;
            }
            let nch = if plate_type == 3 { 8 } else { 6 };
            let mut channels = Vec::with_capacity(nch);
            for &c in &fp.channels[..nch] {
                if c == 0 || c as usize > n_ch {
                    return Err(ferr(&name, format!("FORCE_PLATFORM:CHANNEL {c} is not an analog channel (1..={n_ch})")));
                }
                channels.push(c as usize - 1);
            }
            let cal_matrix = if plate_type == 4 {
                // c3dio 0.8 loses type-4 matrices (it appends them after the plates), so
                // CAL_MATRIX is read from the parameter section here. The specification stores
                // one 6 x 6 matrix per plate, column-major: element (r, c) at r + 6 c.
                let (vals, dims) = find_float_parameter(bytes, "FORCE_PLATFORM", "CAL_MATRIX")
                    .ok_or_else(|| ferr(&name, "type 4 plate without a readable FORCE_PLATFORM:CAL_MATRIX".into()))?;
                let skip = dims.first().copied().unwrap_or(6) * dims.get(1).copied().unwrap_or(6);
                if dims.len() < 2 || dims[0] != 6 || dims[1] != 6 || vals.len() < skip * (i + 1) {
                    return Err(ferr(&name, format!("FORCE_PLATFORM:CAL_MATRIX has dimensions {dims:?}; 6 x 6 x (plates) expected")));
                }
                let mut cal = [[0.0; 6]; 6];
                for (r, row) in cal.iter_mut().enumerate() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v = vals[skip * i + c * 6 + r] as f64;
                    }
                }
                Some(cal)
            } else {
                None
            };
            plates.push(ForcePlate { plate_type, corners_m, origin_m, channels, cal_matrix });
        }
        Ok(C3dTrial { path: path.to_path_buf(), markers, analog, plates, metres_per_unit })
    }

    /// Rotation from plate to lab (columns: the plate's x, y, z axes in the lab frame).
    fn plate_axes(p: &ForcePlate) -> Option<[Vec3; 3]> {
        let x = p.corners_m[0] - p.corners_m[1];
        let y0 = p.corners_m[0] - p.corners_m[3];
        let z = x.cross(&y0);
        let y = z.cross(&x);
        let (nx, ny, nz) = (x.norm(), y.norm(), z.norm());
        if !(nx > 0.0 && ny > 0.0 && nz > 0.0) {
            return None;
        }
        Some([x / nx, y / ny, z / nz])
    }

    /// Ground reactions of plate `plate` (0-based) at analog sample `k`; `None` when the
    /// vertical (plate z) force is below `min_force_n` in magnitude (COP undefined).
    pub fn plate_sample(&self, plate: usize, k: usize, min_force_n: f64) -> Result<Option<PlateSample>, C3dError> {
        let p = &self.plates[plate];
        let name = || format!("force plate {}", plate + 1);
        let axes = Self::plate_axes(p).ok_or_else(|| C3dError::Format {
            path: self.path.clone(),
            element: name(),
            message: "FORCE_PLATFORM:CORNERS do not span a plane".into(),
        })?;
        let ch = |j: usize| self.analog.values[p.channels[j]][k];
        // Force (N) and moment (N·unit) in the plate frame, about the sensor origin.
        let to_m = self.metres_per_unit;
        let (f, m_sensor) = match p.plate_type {
            2 | 4 => {
                let mut d = [0.0; 6];
                for (j, v) in d.iter_mut().enumerate() {
                    *v = ch(j);
                }
                if let Some(cal) = &p.cal_matrix {
                    let mut out = [0.0; 6];
                    for r in 0..6 {
                        out[r] = (0..6).map(|c| cal[r][c] * d[c]).sum();
                    }
                    d = out;
                }
                (Vec3::new(d[0], d[1], d[2]), Vec3::new(d[3], d[4], d[5]) * to_m)
            }
            3 => {
                let c: Vec<f64> = (0..8).map(ch).collect();
                let f = Vec3::new(c[0] + c[1], c[2] + c[3], c[4] + c[5] + c[6] + c[7]);
                let (a, b) = (p.origin_m.x, p.origin_m.y);
                let m = Vec3::new(b * (c[4] + c[5] - c[6] - c[7]), a * (c[5] + c[6] - c[4] - c[7]), b * (c[1] - c[0]) + a * (c[2] - c[3]));
                // The type-3 ORIGIN's x and y are the sensors' offsets; its z the depth of the
                // sensor plane below the top: the moment about the top centre adds f × (0, 0, z).
                (f, m + f.cross(&Vec3::new(0.0, 0.0, p.origin_m.z)))
            }
            t => {
                return Err(C3dError::Format {
                    path: self.path.clone(),
                    element: name(),
                    message: format!("force plate type {t} is not supported (2, 3 and 4 are)"),
                })
            }
        };
        // Moment about the plate centre: M_c = M_o + f × r_o (r_o: origin vector, plate frame).
        let r_o = if p.plate_type == 3 { Vec3::zeros() } else { p.origin_m };
        let m_c = m_sensor + f.cross(&r_o);
        if !(f.z.abs() >= min_force_n) || f.z == 0.0 {
            return Ok(None);
        }
        let cop = Vec3::new(-m_c.y / f.z, m_c.x / f.z, 0.0);
        // Moment about the COP (only its plate-z component is non-zero).
        let tz = m_c - cop.cross(&f);
        let rot = |v: Vec3| axes[0] * v.x + axes[1] * v.y + axes[2] * v.z;
        let centre = (p.corners_m[0] + p.corners_m[1] + p.corners_m[2] + p.corners_m[3]) / 4.0;
        Ok(Some(PlateSample { force_n: rot(f), cop_m: rot(cop) + centre, free_moment_nm: rot(tz), moment_at_centre_nm: rot(m_c) }))
    }

    /// The ground reactions of every plate at every analog sample as an OpenSim external-loads
    /// table: per plate `n` (1-based) the columns `ground_force_n_vx/vy/vz` (N),
    /// `ground_force_n_px/py/pz` (COP, m) and `ground_torque_n_x/y/z` (free moment, N·m), lab
    /// frame. Samples whose vertical plate force is below `min_force_n` are written as zero
    /// force and moment with the COP at the plate centre.
    pub fn grf_table(&self, min_force_n: f64) -> Result<Table, C3dError> {
        if self.plates.is_empty() {
            return Err(C3dError::Format { path: self.path.clone(), element: "FORCE_PLATFORM:USED".into(), message: "the file has no force platforms".into() });
        }
        let n = self.analog.time_s.len();
        let mut labels = Vec::new();
        let mut columns: Vec<Vec<f64>> = Vec::new();
        for (i, p) in self.plates.iter().enumerate() {
            let id = i + 1;
            for s in ["vx", "vy", "vz", "px", "py", "pz"] {
                labels.push(format!("ground_force_{id}_{s}"));
            }
            for s in ["x", "y", "z"] {
                labels.push(format!("ground_torque_{id}_{s}"));
            }
            let centre = (p.corners_m[0] + p.corners_m[1] + p.corners_m[2] + p.corners_m[3]) / 4.0;
            let mut cols: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(n)).collect();
            for k in 0..n {
                let s = self.plate_sample(i, k, min_force_n)?;
                let (f, c, t) = match s {
                    Some(s) => (s.force_n, s.cop_m, s.free_moment_nm),
                    None => (Vec3::zeros(), centre, Vec3::zeros()),
                };
                for (j, v) in [f.x, f.y, f.z, c.x, c.y, c.z, t.x, t.y, t.z].into_iter().enumerate() {
                    if !v.is_finite() {
                        return Err(C3dError::Format {
                            path: self.path.clone(),
                            element: format!("force plate {id}"),
                            message: format!("analog sample {} (t = {} s): {} is {v}", k + 1, self.analog.time_s[k], labels[labels.len() - 9 + j]),
                        });
                    }
                    cols[j].push(v);
                }
            }
            columns.extend(cols);
        }
        Ok(Table { name: "ground_reactions".into(), header: Vec::new(), in_degrees: false, labels, time: self.analog.time_s.clone(), columns })
    }
}
