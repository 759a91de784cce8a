//! OpenSim `ExternalLoads` files (an XML list of `ExternalForce` objects plus one `.mot`/`.sto`
//! data file) and the body wrenches they apply, as OpenSim 4.x computes them
//! (`Model/ExternalLoads.cpp`, `Model/ExternalForce.cpp`; primer section 7):
//!
//! - every force/point/torque identifier is a column-label **prefix** that must match exactly
//!   3 columns of the data file (file order: x, y, z);
//! - each column is interpolated in time by a natural cubic interpolating spline
//!   (`GCVSpline` degree 3, error variance 0) when the file has 4 or more rows, piecewise
//!   linearly for 2 or 3 rows, and as a constant for 1 row; outside the data's time range the
//!   functions extrapolate as OpenSim's do (no error);
//! - the force is re-expressed from `force_expressed_in_body` to ground; the point is given in
//!   `point_expressed_in_body` and converted to the applied body (the body origin if there is
//!   no point); the torque is **also** taken in `force_expressed_in_body`;
//! - the data are not filtered.
//!
//! The `datafile` is looked up as given (relative to the working directory of the run, which
//! the tools set to the setup file's folder) and then relative to the ExternalLoads file's
//! own folder, as `ExternalLoads::extendConnectToModel` does.

use sinew_dynamics::inverse::AppliedLoads;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::osim::xml::{child, elements, err, name, XmlErr};
use sinew_model::io::table::Table;
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::function::Function;
use sinew_model::math::spatial::Vec3;
use sinew_model::{BodyId, Error, Model};
use std::path::{Path, PathBuf};

/// One data column as a function of time.
#[derive(Clone, Debug)]
enum Curve {
    /// One data row.
    Constant(f64),
    /// Two or three rows: `PiecewiseLinearFunction`.
    Linear(Function),
    /// Four or more rows: natural cubic `GCVSpline`.
    Spline(DataSpline),
}

/// Why a data column cannot be turned into a [`Curve`].
#[derive(Debug, thiserror::Error)]
enum CurveError {
    /// The data file has no rows.
    #[error("the data file has no rows")]
    NoRows,
    /// Two or three rows that do not make a piecewise-linear function.
    #[error(transparent)]
    Linear(#[from] sinew_model::math::function::FunctionError),
    /// Four or more rows that do not make a cubic data spline.
    #[error(transparent)]
    Spline(#[from] sinew_model::math::data_spline::SplineError),
}

impl Curve {
    fn new(time: &[f64], y: &[f64]) -> Result<Curve, CurveError> {
        Ok(match time.len() {
            0 => return Err(CurveError::NoRows),
            1 => Curve::Constant(y[0]),
            2 | 3 => Curve::Linear(Function::piecewise_linear(time.to_vec(), y.to_vec())?),
            _ => Curve::Spline(DataSpline::natural_cubic(time, y)?),
        })
    }

    #[inline]
    fn eval(&self, t: f64) -> f64 {
        match self {
            Curve::Constant(v) => *v,
            Curve::Linear(f) => f.eval(t).value,
            Curve::Spline(s) => s.eval(t, 0),
        }
    }

    /// [`Self::eval`] with the knot interval of `t` found (`DataSpline::interval`; every
    /// spline of one ExternalLoads has the data file's times as knots); `t` not NaN.
    #[inline]
    fn eval_in(&self, l: usize, t: f64) -> f64 {
        match self {
            Curve::Spline(s) => s.eval_in(l, t, 0),
            other => other.eval(t),
        }
    }
}

/// Three columns (x, y, z) of the data file.
#[derive(Clone, Debug)]
struct Vec3Curve {
    /// Column labels, for reporting.
    labels: [String; 3],
    curves: [Curve; 3],
}

impl Vec3Curve {
    #[inline]
    fn eval(&self, t: f64) -> Vec3 {
        Vec3::new(self.curves[0].eval(t), self.curves[1].eval(t), self.curves[2].eval(t))
    }
}

/// One `ExternalForce`.
#[derive(Clone, Debug)]
pub struct ExternalForce {
    /// Name of the `ExternalForce` object.
    pub name: String,
    /// Body the force and torque act on (`applied_to_body`).
    pub applied_to: BodyId,
    /// Frame of the force and torque vectors (`force_expressed_in_body`, default ground).
    pub force_expressed_in: BodyId,
    /// Frame of the application point (`point_expressed_in_body`, default ground).
    pub point_expressed_in: BodyId,
    force: Option<Vec3Curve>,
    point: Option<Vec3Curve>,
    torque: Option<Vec3Curve>,
}

impl ExternalForce {
    /// Force (N), point (m) and torque (N m) at time `t` in their data frames, as given by
    /// the data file (zero vectors for parts the force does not specify).
    pub fn data_at(&self, t: f64) -> (Vec3, Option<Vec3>, Vec3) {
        let f = self.force.as_ref().map_or_else(Vec3::zeros, |c| c.eval(t));
        let p = self.point.as_ref().map(|c| c.eval(t));
        let m = self.torque.as_ref().map_or_else(Vec3::zeros, |c| c.eval(t));
        (f, p, m)
    }

    /// Labels of this force's columns in OpenSim's force reporter (`ExternalForce::getRecordLabels`):
    /// `<applied body>_<name>_Fx/Fy/Fz` if it gives a force, `_px/py/pz` if a point, `_Tx/Ty/Tz`
    /// if a torque.
    pub fn record_labels(&self, model: &Model) -> Vec<String> {
        let prefix = format!("{}_{}", model.bodies[self.applied_to.idx()].name, self.name);
        let mut out = Vec::new();
        for (given, part) in [(self.force.is_some(), "F"), (self.point.is_some(), "p"), (self.torque.is_some(), "T")] {
            if given {
                out.extend(["x", "y", "z"].iter().map(|a| format!("{prefix}_{part}{a}")));
            }
        }
        out
    }

    /// Appends this force's record values at time `t` and the pose of `kin`, in the order of
    /// [`Self::record_labels`]: force (N) and torque (N m) in ground, point (m) in the applied body.
    pub fn record_values(&self, t: f64, tree: &Tree, kin: &KinematicsData, out: &mut Vec<f64>) {
        let r_force = kin.node_pose[tree.node_of(self.force_expressed_in).idx()].rotation;
        if let Some(c) = &self.force {
            out.extend((r_force * c.eval(t)).iter());
        }
        if let Some(c) = &self.point {
            let p_g = kin.node_pose[tree.node_of(self.point_expressed_in).idx()].apply(&c.eval(t));
            out.extend(kin.node_pose[tree.node_of(self.applied_to).idx()].apply_inverse(&p_g).iter());
        }
        if let Some(c) = &self.torque {
            out.extend((r_force * c.eval(t)).iter());
        }
    }

    /// Force (0), point (1) or torque (2) columns, if given.
    fn part(&self, part: usize) -> Option<&Vec3Curve> {
        [&self.force, &self.point, &self.torque][part].as_ref()
    }

    /// The data columns used (force, point, torque), for reporting.
    pub fn columns(&self) -> Vec<&str> {
        [&self.force, &self.point, &self.torque].iter().filter_map(|c| c.as_ref()).flat_map(|c| c.labels.iter().map(|s| s.as_str())).collect()
    }
}

/// A loaded `ExternalLoads` file with its data.
#[derive(Clone, Debug)]
pub struct ExternalLoads {
    /// `name` attribute of `<ExternalLoads>` (may be empty).
    pub name: String,
    /// The XML file.
    pub source: PathBuf,
    /// The data file actually read.
    pub data_file: PathBuf,
    /// Forces that apply (`appliesForce` true), in file order.
    pub forces: Vec<ExternalForce>,
    /// First and last time of the data, s.
    pub data_time_range_s: (f64, f64),
    /// Things OpenSim accepts but ignores (e.g. `external_loads_model_kinematics_file`).
    pub warnings: Vec<String>,
}

fn to_error(path: &Path, e: XmlErr) -> Error {
    Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message }
}

/// True for a property value OpenSim treats as "not given".
fn unassigned(s: &str) -> bool {
    let s = s.trim();
    s.is_empty() || s == "Unassigned"
}

/// Resolves a body name as `ExternalForce::extendConnectToModel` does: a component path
/// relative to the model (`/bodyset/b`, `bodyset/b`, `/ground`) or a body name.
fn resolve_body(model: &Model, value: &str) -> Option<BodyId> {
    let v = value.trim();
    let stripped = v.trim_start_matches("./").trim_start_matches('/');
    let n = stripped.strip_prefix("bodyset/").unwrap_or(stripped);
    model.body_id(n)
}

impl ExternalLoads {
    /// Reads an ExternalLoads XML file and its data file for `model`. A relative `datafile`
    /// is looked up in `cwd` first (the run's working directory), then next to the XML file.
    ///
    /// Errors name the file and XML line: file not found, malformed XML, an unknown element,
    /// a body that is not in the model, an identifier that does not match exactly 3 columns
    /// (naming the columns it matched), a force with neither force nor torque, a point
    /// without a force.
    pub fn load(path: &Path, model: &Model, cwd: &Path) -> Result<ExternalLoads, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let doc = sinew_model::io::osim::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
        Self::build(&doc, path, model, cwd).map_err(|e| to_error(path, e))
    }

    fn build(doc: &roxmltree::Document, path: &Path, model: &Model, cwd: &Path) -> Result<ExternalLoads, XmlErr> {
        let root = doc.root_element();
        let (version, node) = match root.tag_name().name() {
            "OpenSimDocument" => {
                let v =
                    root.attribute("Version").and_then(|v| v.trim().parse::<u32>().ok()).ok_or_else(|| err(root, "missing or invalid Version attribute"))?;
                (v, child(root, "ExternalLoads").ok_or_else(|| err(root, "no <ExternalLoads> element: this is not an ExternalLoads file"))?)
            }
            "ExternalLoads" => (20301, root),
            other => return Err(err(root, format!("expected <OpenSimDocument> or <ExternalLoads>, found <{other}>: this is not an ExternalLoads file"))),
        };
        if version < 20301 {
            return Err(err(root, format!("document version {version}: the pre-2.3.1 ExternalLoads layout (PrescribedForce sets) is not supported; re-save the file with OpenSim 3 or 4")));
        }
        let mut warnings = Vec::new();
        let mut datafile: Option<(roxmltree::Node, String)> = None;
        let mut force_nodes = Vec::new();
        for c in elements(node) {
            match c.tag_name().name() {
                "datafile" => datafile = Some((c, c.text().unwrap_or("").trim().to_string())),
                "objects" => {
                    for f in elements(c) {
                        if f.tag_name().name() != "ExternalForce" {
                            return Err(err(f, format!("only ExternalForce objects are supported in an ExternalLoads file, not {} (OpenSim 4.6 refuses it too: \"Attempting to append invalid object of type {}\")", f.tag_name().name(), f.tag_name().name())));
                        }
                        force_nodes.push(f);
                    }
                }
                "groups" => {}
                "external_loads_model_kinematics_file" => {
                    if !unassigned(c.text().unwrap_or("")) {
                        warnings.push(format!(
                            "{}: <external_loads_model_kinematics_file> is ignored (OpenSim 4 no longer re-expresses points with it; results may differ from OpenSim 3)",
                            path.display()
                        ));
                    }
                }
                "lowpass_cutoff_frequency_for_load_kinematics" => {}
                "defaults" => {
                    // OpenSim fills properties the ExternalForces below omit from these templates.
                    let d = crate::setup::TypeDefaults::parse(c, path);
                    d.check(doc)?;
                    warnings.extend(d.note());
                }
                other => return Err(err(c, format!("unknown element <{other}> in <ExternalLoads> (expected objects, groups, datafile, defaults)"))),
            }
        }
        let (dnode, dname) = datafile.ok_or_else(|| err(node, "no <datafile>: the ExternalLoads file must name its data file"))?;
        if unassigned(&dname) {
            return Err(err(dnode, "<datafile> is empty: the ExternalLoads file must name its data file"));
        }
        let given = PathBuf::from(&dname);
        let xml_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let candidates: Vec<PathBuf> = if given.is_absolute() { vec![given.clone()] } else { vec![cwd.join(&given), xml_dir.join(&given)] };
        let data_file = candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
            let tried: Vec<String> = candidates.iter().map(|p| format!("'{}'", p.display())).collect();
            err(dnode, format!("data file '{dname}' not found (looked for {})", tried.join(" and ")))
        })?;
        let table = Table::read(&data_file).map_err(|e| err(dnode, format!("cannot read the data file: {e}")))?;
        if table.time.is_empty() {
            return Err(err(dnode, format!("data file '{}' has no rows", data_file.display())));
        }
        let mut labels = vec!["time".to_string()];
        labels.extend(table.labels.iter().cloned());
        // First pass: which columns the forces use (every other check and its error as in the
        // second pass). Their splines are then fitted together, one factorisation per trial of
        // the smoothing parameter for all of them (bit-identical to fitting each alone).
        let mut used: Vec<usize> = Vec::new();
        for f in &force_nodes {
            Self::read_force(*f, model, &labels, &data_file, &mut |i| {
                used.push(i);
                Ok(Curve::Constant(0.0))
            })?;
        }
        used.sort_unstable();
        used.dedup();
        let column = |i: usize| -> &[f64] {
            if i == 0 {
                &table.time
            } else {
                &table.columns[i - 1]
            }
        };
        let mut fitted: Vec<Option<Curve>> = vec![None; labels.len()];
        if table.time.len() >= 4 && used.len() > 1 {
            let refs: Vec<&[f64]> = used.iter().map(|&i| column(i)).collect();
            // On an error the second pass fits the columns one by one and reports it there.
            if let Ok(splines) = DataSpline::natural_cubic_columns(&table.time, &refs) {
                for (&i, s) in used.iter().zip(splines) {
                    fitted[i] = Some(Curve::Spline(s));
                }
            }
        }
        let mut forces = Vec::new();
        for f in force_nodes {
            let mut curve = |i: usize| match fitted[i].clone() {
                Some(c) => Ok(c),
                None => Curve::new(&table.time, column(i)),
            };
            if let Some(ef) = Self::read_force(f, model, &labels, &data_file, &mut curve)? {
                forces.push(ef);
            }
        }
        let n = table.time.len();
        Ok(ExternalLoads {
            name: name(node).to_string(),
            source: path.to_path_buf(),
            data_file,
            forces,
            data_time_range_s: (table.time[0], table.time[n - 1]),
            warnings,
        })
    }

    /// One `ExternalForce`; `curve(i)` gives the time function of label `i` (0: time).
    fn read_force(
        f: roxmltree::Node,
        model: &Model,
        labels: &[String],
        data_file: &Path,
        curve: &mut dyn FnMut(usize) -> Result<Curve, CurveError>,
    ) -> Result<Option<ExternalForce>, XmlErr> {
        let mut applies = true;
        let mut body: Option<(roxmltree::Node, String)> = None;
        let mut force_in = None;
        let mut point_in = None;
        let (mut fid, mut pid, mut tid) = (None, None, None);
        for c in elements(f) {
            let text = c.text().unwrap_or("").trim().to_string();
            let flag = |c: roxmltree::Node| -> Result<bool, XmlErr> {
                match text.to_ascii_lowercase().as_str() {
                    "true" | "1" => Ok(true),
                    "false" | "0" => Ok(false),
                    o => Err(err(c, format!("'{o}' is not true or false"))),
                }
            };
            match c.tag_name().name() {
                "appliesForce" => applies = flag(c)?,
                "isDisabled" => applies = !flag(c)?,
                "applied_to_body" => body = Some((c, text)),
                "force_expressed_in_body" => force_in = Some((c, text)),
                "point_expressed_in_body" => point_in = Some((c, text)),
                "force_identifier" => fid = Some((c, text)),
                "point_identifier" => pid = Some((c, text)),
                "torque_identifier" => tid = Some((c, text)),
                "data_source_name" => {} // overwritten by the ExternalLoads datafile in OpenSim
                other => {
                    return Err(err(
                        c,
                        format!("unknown element <{other}> in <ExternalForce> (expected applied_to_body, force_expressed_in_body, point_expressed_in_body, force_identifier, point_identifier, torque_identifier, data_source_name, appliesForce)"),
                    ))
                }
            }
        }
        let fname = name(f).to_string();
        let bodies_list = || model.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>().join(", ");
        let (bnode, bname) = body.ok_or_else(|| err(f, "no <applied_to_body>"))?;
        let applied_to = resolve_body(model, &bname).ok_or_else(|| {
            err(bnode, format!("body '{bname}' (applied_to_body of ExternalForce '{fname}') is not in model '{}' (bodies: {})", model.name, bodies_list()))
        })?;
        let frame = |v: Option<(roxmltree::Node, String)>, prop: &str| -> Result<BodyId, XmlErr> {
            match v {
                None => Ok(BodyId(0)),
                Some((n, s)) if s.is_empty() => Err(err(n, format!("<{prop}> is empty"))),
                Some((n, s)) => resolve_body(model, &s).ok_or_else(|| {
                    err(n, format!("body '{s}' ({prop} of ExternalForce '{fname}') is not in model '{}' (bodies: {}); OpenSim would warn and assume ground, sinew refuses", model.name, bodies_list()))
                }),
            }
        };
        let force_expressed_in = frame(force_in, "force_expressed_in_body")?;
        let (fid, pid, tid) = (fid.filter(|(_, s)| !unassigned(s)), pid.filter(|(_, s)| !unassigned(s)), tid.filter(|(_, s)| !unassigned(s)));
        if fid.is_none() && tid.is_none() {
            return Err(err(f, format!("ExternalForce '{fname}' has neither a force_identifier nor a torque_identifier")));
        }
        if let (None, Some((pnode, _))) = (&fid, &pid) {
            return Err(err(*pnode, format!("ExternalForce '{fname}' specifies a point but no force")));
        }
        let point_expressed_in = if pid.is_some() { frame(point_in, "point_expressed_in_body")? } else { BodyId(0) };
        let mut columns = |v: Option<(roxmltree::Node, String)>, what: &str| -> Result<Option<Vec3Curve>, XmlErr> {
            let Some((n, id)) = v else { return Ok(None) };
            let found: Vec<usize> = labels.iter().enumerate().filter(|(_, l)| l.starts_with(id.as_str())).map(|(i, _)| i).collect();
            if found.len() != 3 {
                let shown: Vec<String> = found.iter().map(|&i| format!("'{}'", labels[i])).collect();
                return Err(err(
                    n,
                    format!(
                        "{what} identifier '{id}' of ExternalForce '{fname}' must match exactly 3 columns of '{}' (labels starting with it, e.g. '{id}x', '{id}y', '{id}z'); found {}{}",
                        data_file.display(),
                        found.len(),
                        if shown.is_empty() { String::new() } else { format!(": {}", shown.join(", ")) }
                    ),
                ));
            }
            let mut curves = Vec::with_capacity(3);
            for &i in &found {
                curves.push(curve(i).map_err(|m| err(n, format!("column '{}' of '{}': {m}", labels[i], data_file.display())))?);
            }
            let curves: [Curve; 3] = curves.try_into().expect("three curves");
            Ok(Some(Vec3Curve { labels: [labels[found[0]].clone(), labels[found[1]].clone(), labels[found[2]].clone()], curves }))
        };
        let force = columns(fid, "force")?;
        let point = columns(pid, "point")?;
        let torque = columns(tid, "torque")?;
        if !applies {
            return Ok(None);
        }
        Ok(Some(ExternalForce { name: fname, applied_to, force_expressed_in, point_expressed_in, force, point, torque }))
    }

    /// Adds every force's body wrench at time `t` to `loads` (kinematics at the current
    /// positions). Allocation-free.
    pub fn apply(&self, t: f64, tree: &Tree, kin: &KinematicsData, loads: &mut AppliedLoads) {
        self.apply_with(|_, f, part| f.part(part).map_or_else(Vec3::zeros, |c| c.eval(t)), tree, kin, loads);
    }

    /// Number of vectors [`Self::data_into`] writes (force, point and torque per force).
    pub fn data_len(&self) -> usize {
        3 * self.forces.len()
    }

    /// The data at time `t` (s), before any frame change: per force its force (N), point (m)
    /// and torque (N m) in their data frames (zero for parts it does not give), into
    /// `out[3k..3k + 3]`. With [`Self::apply_data`] the same loads as [`Self::apply`], bit for
    /// bit, so a caller can keep the data of a time it evaluates again.
    pub fn data_into(&self, t: f64, out: &mut [Vec3]) {
        // The splines share the data file's times as knots: one interval search for all.
        let spline = self.forces.iter().flat_map(|f| (0..3).filter_map(move |p| f.part(p))).flat_map(|c| c.curves.iter()).find_map(|c| match c {
            Curve::Spline(s) => Some(s),
            _ => None,
        });
        let l = spline.filter(|_| !t.is_nan()).map(|s| s.interval(t));
        for (k, f) in self.forces.iter().enumerate() {
            for part in 0..3 {
                out[3 * k + part] = match (f.part(part), l) {
                    (None, _) => Vec3::zeros(),
                    (Some(c), Some(l)) => Vec3::new(c.curves[0].eval_in(l, t), c.curves[1].eval_in(l, t), c.curves[2].eval_in(l, t)),
                    (Some(c), None) => c.eval(t),
                };
            }
        }
    }

    /// [`Self::apply`] with the data of [`Self::data_into`] at the time.
    pub fn apply_data(&self, data: &[Vec3], tree: &Tree, kin: &KinematicsData, loads: &mut AppliedLoads) {
        self.apply_with(|k, _, part| data[3 * k + part], tree, kin, loads);
    }

    /// The loads, with `value(k, force, part)` the data vector of force `k`'s part (0 force,
    /// 1 point, 2 torque) at the time.
    fn apply_with(&self, value: impl Fn(usize, &ExternalForce, usize) -> Vec3, tree: &Tree, kin: &KinematicsData, loads: &mut AppliedLoads) {
        for (k, f) in self.forces.iter().enumerate() {
            let node = tree.node_of(f.applied_to);
            let r_force = kin.node_pose[tree.node_of(f.force_expressed_in).idx()].rotation;
            if f.force.is_some() {
                let force_g = r_force * value(k, f, 0);
                let point_g = match &f.point {
                    // X_G,point_frame * p: the same ground point as the point converted into the
                    // applied body and mapped back to ground.
                    Some(_) => kin.node_pose[tree.node_of(f.point_expressed_in).idx()].apply(&value(k, f, 1)),
                    None => kin.node_pose[node.idx()].translation_m,
                };
                loads.add_point_force(node, &point_g, &force_g);
            }
            if f.torque.is_some() {
                loads.node_wrench[node.idx()].m += r_force * value(k, f, 2);
            }
        }
    }

    /// Warning text if `[t0, t1]` (s) is not inside the data's time range (OpenSim
    /// extrapolates the data functions there without notice).
    pub fn range_warning(&self, t0: f64, t1: f64) -> Option<String> {
        let (a, b) = self.data_time_range_s;
        (t0 < a - 1e-9 || t1 > b + 1e-9).then(|| {
            format!("{}: the analysis spans {t0} to {t1} s but the external-load data '{}' cover {a} to {b} s; the loads are extrapolated outside the data, as OpenSim does", self.source.display(), self.data_file.display())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::io::osim::parse_osim;

    const MODEL: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="pend">
 <Ground name="ground"/>
 <gravity>0 -9.80665 0</gravity>
 <BodySet name="bodyset"><objects>
  <Body name="rod"><mass>2</mass><mass_center>0 -0.5 0</mass_center><inertia>0.1 0.01 0.1 0 0 0</inertia></Body>
 </objects></BodySet>
 <JointSet name="jointset"><objects>
  <PinJoint name="pin">
   <socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>rod_offset</socket_child_frame>
   <coordinates><Coordinate name="q"><default_value>0</default_value></Coordinate></coordinates>
   <frames>
    <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
    <PhysicalOffsetFrame name="rod_offset"><socket_parent>/bodyset/rod</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
   </frames>
  </PinJoint>
 </objects></JointSet>
</Model></OpenSimDocument>"#;

    fn xml(body: &str, fid: &str, point_in: &str) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
 <ExternalLoads name="loads">
  <objects>
   <ExternalForce name="push">
    <applied_to_body>{body}</applied_to_body>
    <force_expressed_in_body>ground</force_expressed_in_body>
    <point_expressed_in_body>{point_in}</point_expressed_in_body>
    <force_identifier>{fid}</force_identifier>
    <point_identifier>p</point_identifier>
    <torque_identifier>m</torque_identifier>
    <data_source_name>Unassigned</data_source_name>
   </ExternalForce>
  </objects>
  <groups/>
  <datafile>push.mot</datafile>
 </ExternalLoads>
</OpenSimDocument>"#
        )
    }

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sinew_extloads_{tag}_{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn write_data(dir: &Path, rows: usize) {
        let mut s = format!("push\nversion=1\nnRows={rows}\nnColumns=10\ninDegrees=no\nendheader\ntime\tfx\tfy\tfz\tpx\tpy\tpz\tmx\tmy\tmz\n");
        for r in 0..rows {
            let t = r as f64 * 0.1;
            s += &format!("{t}\t{}\t0\t0\t0\t{}\t0\t0\t0\t{}\n", 10.0 + t, -1.0 - t * t, 2.0 * t);
        }
        std::fs::write(dir.join("push.mot"), s).unwrap();
    }

    #[test]
    fn force_point_and_torque_in_ground_and_body() {
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let tree = Tree::new(&model);
        let d = temp_dir("ok");
        write_data(&d, 6);
        for point_in in ["ground", "rod"] {
            let p = d.join(format!("loads_{point_in}.xml"));
            std::fs::write(&p, xml("rod", "f", point_in)).unwrap();
            // The datafile is found next to the XML even if the working directory is elsewhere.
            let el = ExternalLoads::load(&p, &model, Path::new("/nonexistent")).unwrap();
            assert_eq!(el.forces.len(), 1);
            assert_eq!(el.forces[0].columns(), vec!["fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz"]);
            let q = [0.3];
            let mut kin = KinematicsData::new(&tree);
            kin.update_positions(&tree, &q);
            let mut loads = AppliedLoads::new(&tree);
            let t = 0.25;
            el.apply(t, &tree, &kin, &mut loads);
            // Cubic spline through quadratic / linear data reproduces them (natural end
            // conditions aside, the data here are linear in fx and mz, and py is quadratic).
            let fx = 10.0 + t;
            let mz = 2.0 * t;
            let w = loads.node_wrench[1];
            assert!((w.f - Vec3::new(fx, 0.0, 0.0)).norm() < 1e-12, "{:?}", w.f);
            let py = el.forces[0].data_at(t).1.unwrap().y;
            let p_g = if point_in == "ground" { Vec3::new(0.0, py, 0.0) } else { kin.node_pose[1].apply(&Vec3::new(0.0, py, 0.0)) };
            let expect_m = p_g.cross(&Vec3::new(fx, 0.0, 0.0)) + Vec3::new(0.0, 0.0, mz);
            assert!((w.m - expect_m).norm() < 1e-12, "{:?} vs {:?}", w.m, expect_m);
        }
    }

    /// The data path (`data_into` + `apply_data`, the forward command's time-keyed cache) gives
    /// the loads of `apply` bit for bit, for every row count (constant, linear, spline curves),
    /// inside, outside and at the knots; and the jointly fitted splines equal single fits.
    #[test]
    fn data_path_is_bit_identical_to_apply() {
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let tree = Tree::new(&model);
        let mut kin = KinematicsData::new(&tree);
        kin.update_positions(&tree, &[0.7]);
        for rows in [1usize, 2, 3, 4, 9] {
            let d = temp_dir(&format!("data{rows}"));
            write_data(&d, rows);
            let p = d.join("l.xml");
            std::fs::write(&p, xml("rod", "f", "rod")).unwrap();
            let el = ExternalLoads::load(&p, &model, &d).unwrap();
            let mut data = vec![Vec3::zeros(); el.data_len()];
            for t in [-0.3, 0.0, 0.1, 0.1234567, 0.35, 0.8, 5.0] {
                let mut a = AppliedLoads::new(&tree);
                el.apply(t, &tree, &kin, &mut a);
                el.data_into(t, &mut data);
                let mut b = AppliedLoads::new(&tree);
                el.apply_data(&data, &tree, &kin, &mut b);
                for (wa, wb) in a.node_wrench.iter().zip(&b.node_wrench) {
                    for (x, y) in wa.f.iter().chain(wa.m.iter()).zip(wb.f.iter().chain(wb.m.iter())) {
                        assert_eq!(x.to_bits(), y.to_bits(), "rows {rows}, t {t}");
                    }
                }
            }
            if rows >= 4 {
                let table = Table::read(&d.join("push.mot")).unwrap();
                let Curve::Spline(joint) = &el.forces[0].force.as_ref().unwrap().curves[0] else { panic!("spline expected") };
                assert!(*joint == DataSpline::natural_cubic(&table.time, &table.columns[0]).unwrap());
            }
        }
    }

    #[test]
    fn row_count_selects_the_interpolant() {
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        for rows in [1usize, 2, 3, 5] {
            let d = temp_dir(&format!("rows{rows}"));
            write_data(&d, rows);
            let p = d.join("l.xml");
            std::fs::write(&p, xml("/bodyset/rod", "f", "ground")).unwrap();
            let el = ExternalLoads::load(&p, &model, &d).unwrap();
            let (f, _, _) = el.forces[0].data_at(0.05);
            let expect = if rows == 1 { 10.0 } else { 10.05 };
            assert!((f.x - expect).abs() < 1e-12, "{rows} rows: {}", f.x);
        }
    }

    #[test]
    fn load_balancing_gravity_gives_zero_inverse_dynamics() {
        use crate::inverse_dynamics::run_inverse_dynamics;
        use crate::motion::{MappedMotion, MissingCoordinate};
        use crate::preprocess::PreparedMotion;
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let tree = Tree::new(&model);
        let d = temp_dir("balance");
        // m g upward at the rod's mass centre (point in the rod frame), plus a torque that the
        // ID must report with the opposite sign.
        let mut s = "push\nversion=1\nnRows=5\nnColumns=10\ninDegrees=no\nendheader\ntime\tfx\tfy\tfz\tpx\tpy\tpz\tmx\tmy\tmz\n".to_string();
        for r in 0..5 {
            s += &format!("{}\t0\t{}\t0\t0\t-0.5\t0\t0\t0\t1.5\n", r as f64 * 0.25, 2.0 * 9.80665);
        }
        std::fs::write(d.join("push.mot"), s).unwrap();
        let p = d.join("l.xml");
        std::fs::write(&p, xml("rod", "f", "rod")).unwrap();
        let el = ExternalLoads::load(&p, &model, &d).unwrap();
        let time: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let mapped = MappedMotion { time: time.clone(), values: vec![Some(vec![0.3; 11])], speeds: vec![None] };
        let prepared = PreparedMotion::new(&model, &mapped, None, MissingCoordinate::Default, Path::new("still.mot")).unwrap();
        let mut f = |t: f64, kin: &KinematicsData, _q: &[f64], _u: &[f64], loads: &mut AppliedLoads| el.apply(t, &tree, kin, loads);
        let id = run_inverse_dynamics(&model, &tree, &prepared, None, Some(&mut f));
        for row in &id.tau {
            assert!((row[0] + 1.5).abs() < 1e-12, "tau {} (expected -1.5 N m: gravity balanced, external torque opposed)", row[0]);
        }
    }

    #[test]
    fn welded_mass_equals_its_weight_as_an_external_force_when_static() {
        use crate::inverse_dynamics::run_inverse_dynamics;
        use crate::motion::{MappedMotion, MissingCoordinate};
        use crate::preprocess::PreparedMotion;
        use sinew_model::math::spatial::Mat3;
        use sinew_model::model::edit::{add_welded_load, solid_sphere_inertia};
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let (m, c) = (5.0, Vec3::new(0.03, -0.9, 0.01));
        let mut heavy = model.clone();
        add_welded_load(&mut heavy, "rod", m, c, solid_sphere_inertia(m, 0.06)).unwrap();
        assert_ne!(heavy.bodies[1].inertia_com_kgm2, Mat3::zeros());
        let d = temp_dir("weld");
        let mut s = "w\nversion=1\nnRows=4\nnColumns=10\ninDegrees=no\nendheader\ntime\tfx\tfy\tfz\tpx\tpy\tpz\tmx\tmy\tmz\n".to_string();
        for r in 0..4 {
            s += &format!("{}\t0\t{}\t0\t{}\t{}\t{}\t0\t0\t0\n", r as f64 * 0.5, -m * 9.80665, c.x, c.y, c.z);
        }
        std::fs::write(d.join("push.mot"), s).unwrap();
        let p = d.join("l.xml");
        std::fs::write(&p, xml("rod", "f", "rod")).unwrap();
        let el = ExternalLoads::load(&p, &model, &d).unwrap();
        let time: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let mapped = MappedMotion { time, values: vec![Some(vec![0.7; 11])], speeds: vec![None] };
        let run = |model: &Model, loads: Option<&ExternalLoads>| {
            let tree = Tree::new(model);
            let prepared = PreparedMotion::new(model, &mapped, None, MissingCoordinate::Default, Path::new("still.mot")).unwrap();
            match loads {
                Some(el) => {
                    let mut f = |t: f64, kin: &KinematicsData, _q: &[f64], _u: &[f64], l: &mut AppliedLoads| el.apply(t, &tree, kin, l);
                    run_inverse_dynamics(model, &tree, &prepared, None, Some(&mut f)).tau
                }
                None => run_inverse_dynamics(model, &tree, &prepared, None, None).tau,
            }
        };
        let (with_mass, with_force) = (run(&heavy, None), run(&model, Some(&el)));
        for (a, b) in with_mass.iter().zip(&with_force) {
            assert!((a[0] - b[0]).abs() < 1e-12 * a[0].abs().max(1.0), "welded {} vs external {}", a[0], b[0]);
        }
    }

    #[test]
    fn bad_inputs_name_the_problem() {
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let d = temp_dir("bad");
        write_data(&d, 4);
        let p = d.join("l.xml");
        std::fs::write(&p, xml("hand", "f", "ground")).unwrap();
        let e = ExternalLoads::load(&p, &model, &d).unwrap_err().to_string();
        assert!(e.contains("'hand'") && e.contains("l.xml:6:"), "{e}");
        std::fs::write(&p, xml("rod", "ground_force_v", "ground")).unwrap();
        let e = ExternalLoads::load(&p, &model, &d).unwrap_err().to_string();
        assert!(e.contains("'ground_force_v'") && e.contains("found 0") && e.contains("l.xml:9:"), "{e}");
        std::fs::write(&p, xml("rod", "f", "ground").replace("push.mot", "missing.mot")).unwrap();
        let e = ExternalLoads::load(&p, &model, &d).unwrap_err().to_string();
        assert!(e.contains("'missing.mot' not found"), "{e}");
        let e = ExternalLoads::load(&d.join("nope.xml"), &model, &d).unwrap_err().to_string();
        assert!(e.contains("nope.xml") && e.contains("cannot read"), "{e}");
    }

    #[test]
    fn defaults_block_is_noted_or_refused_when_a_force_depends_on_it() {
        let model = parse_osim(MODEL, Path::new("pend.osim")).unwrap();
        let d = temp_dir("defaults");
        write_data(&d, 4);
        let p = d.join("l.xml");
        let with = |template: &str| xml("rod", "f", "ground").replace("<objects>", &format!("<defaults>{template}</defaults>\n  <objects>"));
        std::fs::write(&p, with(r#"<CoordinateActuator name="default"><optimal_force>300</optimal_force></CoordinateActuator>"#)).unwrap();
        let el = ExternalLoads::load(&p, &model, &d).unwrap();
        assert_eq!(el.forces.len(), 1);
        assert!(el.warnings.iter().any(|w| w.contains("l.xml:4: <defaults> (CoordinateActuator) has no effect")), "{:?}", el.warnings);
        // A template for ExternalForce that sets a property the force omits would change it.
        std::fs::write(&p, with(r#"<ExternalForce name="default"><isDisabled>true</isDisabled></ExternalForce>"#)).unwrap();
        let e = ExternalLoads::load(&p, &model, &d).unwrap_err().to_string();
        assert!(e.contains("l.xml:6:") && e.contains("<ExternalForce name=\"push\">") && e.contains("omits <isDisabled>"), "{e}");
    }
}
