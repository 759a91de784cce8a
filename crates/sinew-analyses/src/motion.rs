//! Coordinate trajectories: mapping `.mot`/`.sto` columns onto a model's coordinates
//! (OpenSim naming rules, degree conversion of rotational coordinates) and the
//! per-frame states (q, u) the analyses consume.

use sinew_model::io::table::Table;
use sinew_model::math::data_spline::DataSpline;
use sinew_model::{Model, MotionType};
use std::path::{Path, PathBuf};

/// What a coordinate missing from a coordinates file is set to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissingCoordinate {
    /// 0 (OpenSim's AnalyzeTool: `formCompleteStorages`).
    Zero,
    /// The coordinate's default value (OpenSim's InverseDynamicsTool).
    Default,
}

/// States per frame: time, coordinate values and speeds in model order (rad, m, rad/s, m/s).
#[derive(Clone, Debug, Default)]
pub struct States {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// q per frame (nu values each).
    pub q: Vec<Vec<f64>>,
    /// u per frame (nu values each).
    pub u: Vec<Vec<f64>>,
}

impl States {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }
    /// True if there are no frames.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// A coordinate-valued column found in a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnRole {
    /// Value of a coordinate.
    Value(usize),
    /// Speed of a coordinate.
    Speed(usize),
    /// A state of another component (muscle activation, fibre length): ignored.
    OtherState,
}

/// Maps a column label to a coordinate role: `<coord>`, `<coord>/value`, `/jointset/<joint>/<coord>/value`
/// or `/speed`; `/forceset/...` states are recognized and ignored; anything else is `None`.
pub fn column_role(model: &Model, label: &str) -> Option<ColumnRole> {
    if let Some(i) = model.coord_id(label) {
        return Some(ColumnRole::Value(i.idx()));
    }
    let parts: Vec<&str> = label.split('/').filter(|s| !s.is_empty()).collect();
    if label.starts_with("/forceset/") || label.starts_with("/controllerset/") {
        return Some(ColumnRole::OtherState);
    }
    if let Some(base) = label.strip_suffix("_u") {
        if let Some(i) = model.coord_id(base) {
            return Some(ColumnRole::Speed(i.idx()));
        }
    }
    if parts.len() >= 2 {
        let (coord, last) = (parts[parts.len() - 2], parts[parts.len() - 1]);
        if let Some(i) = model.coord_id(coord) {
            let ok_joint = parts.len() < 3 || model.joints[model.coordinates[i.idx()].joint.idx()].name == parts[parts.len() - 3] || parts.len() == 2;
            if ok_joint {
                match last {
                    "value" => return Some(ColumnRole::Value(i.idx())),
                    "speed" => return Some(ColumnRole::Speed(i.idx())),
                    _ => {}
                }
            }
        }
    }
    None
}

/// Error for a motion that does not fit a model.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct MotionError {
    /// Motion file.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// Columns of a table mapped onto a model: per coordinate the value column and (optional) speed column,
/// converted to radians for rotational coordinates when the table is in degrees.
pub struct MappedMotion {
    /// Time, s.
    pub time: Vec<f64>,
    /// Per coordinate: values over time, if present in the file.
    pub values: Vec<Option<Vec<f64>>>,
    /// Per coordinate: speeds over time, if present in the file.
    pub speeds: Vec<Option<Vec<f64>>>,
}

/// Largest coordinate value or speed a motion file may hold (in its own units: degrees, rad, m,
/// or per second); larger values are errors.
pub const MAX_COORDINATE_MAGNITUDE: f64 = 1e6;

/// Maps a table onto a model. Every column must name a coordinate (or be another
/// component's state in a states file); anything else is an error naming the column.
pub fn map_table(model: &Model, table: &Table, path: &Path) -> Result<MappedMotion, MotionError> {
    map_table_with(model, table, path, false)
}

/// As [`map_table`]; with `allow_extra_columns`, columns naming no coordinate are ignored
/// (OpenSim's `StatesTrajectory::createFromStatesTable(..., allowExtraColumns = true)`).
pub fn map_table_with(model: &Model, table: &Table, path: &Path, allow_extra_columns: bool) -> Result<MappedMotion, MotionError> {
    let nu = model.nq();
    let mut values: Vec<Option<Vec<f64>>> = vec![None; nu];
    let mut speeds: Vec<Option<Vec<f64>>> = vec![None; nu];
    let mut unknown = Vec::new();
    for (j, label) in table.labels.iter().enumerate() {
        let scale = |i: usize| -> f64 {
            if table.in_degrees && model.coordinates[i].motion_type == MotionType::Rotational {
                std::f64::consts::PI / 180.0
            } else {
                1.0
            }
        };
        match column_role(model, label) {
            Some(ColumnRole::Value(i)) => {
                let s = scale(i);
                values[i] = Some(table.columns[j].iter().map(|v| v * s).collect());
            }
            Some(ColumnRole::Speed(i)) => {
                let s = scale(i);
                speeds[i] = Some(table.columns[j].iter().map(|v| v * s).collect());
            }
            Some(ColumnRole::OtherState) => {}
            None => unknown.push(format!("'{label}' (column {})", j + 2)),
        }
    }
    // A value no coordinate can take (finite, but beyond any joint angle or translation) would
    // overflow the splines and be blamed on the time column; name its row and column instead.
    for (j, label) in table.labels.iter().enumerate() {
        if !matches!(column_role(model, label), Some(ColumnRole::Value(_) | ColumnRole::Speed(_))) {
            continue;
        }
        if let Some((r, v)) = table.columns[j].iter().enumerate().find(|(_, v)| v.abs() > MAX_COORDINATE_MAGNITUDE) {
            return Err(MotionError {
                path: path.to_path_buf(),
                message: format!(
                    "column '{label}' (column {}), data row {} (time {} s): value {v:e} is beyond +-{MAX_COORDINATE_MAGNITUDE:e} (degrees, rad or m): no coordinate moves that far",
                    j + 2,
                    r + 1,
                    table.time[r]
                ),
            });
        }
    }
    if !unknown.is_empty() && !allow_extra_columns {
        return Err(MotionError {
            path: path.to_path_buf(),
            message: format!("column(s) {} name no coordinate of model '{}'", unknown.join(", "), model.name),
        });
    }
    if model.nq() > 0 && values.iter().all(|v| v.is_none()) {
        return Err(MotionError { path: path.to_path_buf(), message: format!("no column names a coordinate of model '{}'", model.name) });
    }
    Ok(MappedMotion { time: table.time.clone(), values, speeds })
}

impl MappedMotion {
    /// States at the file's rows: q from the columns (missing ones per `missing`), u from
    /// speed columns where present, else from the derivative of a natural quintic spline of q
    /// (OpenSim's GCVSpline of degree 5 with zero variance).
    pub fn states(&self, model: &Model, missing: MissingCoordinate, path: &Path) -> Result<States, MotionError> {
        let n = self.time.len();
        let nu = model.nq();
        let mut q = vec![vec![0.0; nu]; n];
        let mut u = vec![vec![0.0; nu]; n];
        for c in 0..nu {
            match &self.values[c] {
                Some(col) => {
                    for r in 0..n {
                        q[r][c] = col[r];
                    }
                    match &self.speeds[c] {
                        Some(s) => {
                            for r in 0..n {
                                u[r][c] = s[r];
                            }
                        }
                        None if n >= 2 => {
                            let sp = DataSpline::natural_quintic(&self.time, col)
                                .map_err(|m| MotionError { path: path.to_path_buf(), message: format!("coordinate '{}': {m}", model.coordinates[c].name) })?;
                            for r in 0..n {
                                u[r][c] = sp.eval(self.time[r], 1);
                            }
                        }
                        None => {}
                    }
                }
                None => {
                    let v = match missing {
                        MissingCoordinate::Zero => 0.0,
                        MissingCoordinate::Default => model.coordinates[c].default_value,
                    };
                    for row in q.iter_mut() {
                        row[c] = v;
                    }
                }
            }
        }
        for (qr, ur) in q.iter_mut().zip(u.iter_mut()) {
            assemble_couplers(model, qr, ur);
        }
        Ok(States { time: self.time.clone(), q, u })
    }
}

/// Satisfies every `CoordinateCouplerConstraint` by setting the dependent coordinate (and its
/// speed) from the independent ones, as OpenSim's assembly does for these constraints.
/// Point and weld constraints are assumed satisfied by the input.
pub fn assemble_couplers(model: &Model, q: &mut [f64], u: &mut [f64]) {
    for c in &model.constraints {
        if let sinew_model::Constraint::CoordinateCoupler { independent, dependent, function, scale, .. } = c {
            let mut x = [0.0; 6];
            let mut g = [0.0; 6];
            let n = independent.len().min(6);
            for (k, i) in independent.iter().enumerate().take(6) {
                x[k] = q[i.idx()];
            }
            let v = function.eval_multi(&x[..n], &mut g[..n]);
            q[dependent.idx()] = scale * v;
            u[dependent.idx()] = scale * independent.iter().take(6).enumerate().map(|(k, i)| g[k] * u[i.idx()]).sum::<f64>();
        }
    }
}

/// Error reading a motion: a file/format problem or a motion that does not fit the model.
#[derive(Debug, thiserror::Error)]
pub enum ReadMotionError {
    /// File or format error.
    #[error(transparent)]
    File(#[from] sinew_model::Error),
    /// The motion does not fit the model.
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// Reads a motion or states file and maps it onto a model.
pub fn read_motion(model: &Model, path: &Path) -> Result<MappedMotion, ReadMotionError> {
    let table = Table::read(path)?;
    Ok(map_table(model, &table, path)?)
}
