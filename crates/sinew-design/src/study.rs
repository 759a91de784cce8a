//! A study compiled from its file: the model (with locks, welded loads and added wrap surfaces),
//! motions, device templates, design variables, objective and search. Every problem in the file
//! is collected with its line before anything runs.

use crate::device::body_force::BodyForce;
use crate::device::cable::Cable;
use crate::device::exotendon::Exotendon;
use crate::device::joint_assist::{Cuffs, JointAssist, Profile};
use crate::device::Device;
use crate::spec::*;
use sinew_analyses::motion::{map_table, States};
use sinew_analyses::preprocess::analysis_states;
use sinew_kinematics::path::CompiledPath;
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::math::spatial::{Mat3, Transform, Vec3};
use sinew_model::{GeometryPath, Model, MotionType, PathPoint, PathPointKind, PathWrap, Quadrant, WrapMethod, WrapObject, WrapShape};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Problems found in a study file, each with its line.
#[derive(Debug, thiserror::Error)]
#[error("{}", .problems.join("\n"))]
pub struct StudyError {
    /// `file:line: message` per problem.
    pub problems: Vec<String>,
}

pub use crate::search::Variable;

/// A motion ready for evaluation.
pub struct StudyMotion {
    /// Name.
    pub name: String,
    /// States (q, u) per row.
    pub states: States,
    /// Time window.
    pub time_range: Option<(f64, f64)>,
}

/// A compiled study.
pub struct Study {
    /// Name.
    pub name: String,
    /// Study file.
    pub file: PathBuf,
    /// The model (locks, loads and study wraps applied).
    pub model: Model,
    /// Effort exponent.
    pub exponent: f64,
    /// Reserve optimal force, if reserves are used.
    pub reserve_optimal_force: Option<f64>,
    /// Motions.
    pub motions: Vec<StudyMotion>,
    /// Device templates.
    pub devices: Vec<DeviceSpec>,
    /// Variables.
    pub variables: Vec<Variable>,
    /// Objective.
    pub objective: ObjectiveSpec,
    /// Search settings.
    pub search: SearchSpec,
    /// The file text (for `best.toml` and reports).
    pub text: String,
}

struct Ctx<'a> {
    file: &'a Path,
    text: &'a str,
    problems: Vec<String>,
}

impl Ctx<'_> {
    fn line(&self, span: std::ops::Range<usize>) -> usize {
        self.text[..span.start.min(self.text.len())].matches('\n').count() + 1
    }
    fn at<T>(&mut self, s: &Spanned<T>, msg: impl AsRef<str>) {
        let l = self.line(s.span());
        self.problems.push(format!("{}:{}: {}", self.file.display(), l, msg.as_ref()));
    }
}

fn parse_quadrant(q: &str) -> Option<Quadrant> {
    Some(match q {
        "all" | "" => Quadrant::All,
        "x" | "+x" => Quadrant::Axis { axis: 0, positive: true },
        "-x" => Quadrant::Axis { axis: 0, positive: false },
        "y" | "+y" => Quadrant::Axis { axis: 1, positive: true },
        "-y" => Quadrant::Axis { axis: 1, positive: false },
        "z" | "+z" => Quadrant::Axis { axis: 2, positive: true },
        "-z" => Quadrant::Axis { axis: 2, positive: false },
        _ => return None,
    })
}

impl Study {
    /// Reads and validates a study file.
    pub fn load(file: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(file).map_err(|e| StudyError { problems: vec![format!("{}: cannot read: {e}", file.display())] })?;
        Study::parse(text, file)
    }

    /// Validates the text of a study file; `file` names it in messages, and relative paths in
    /// the text start from its folder (the working directory for a bare name like `<string>`).
    pub fn parse(text: String, file: &Path) -> Result<Study, StudyError> {
        let spec: StudySpec = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1).unwrap_or(0);
            StudyError { problems: vec![format!("{}:{}: {}", file.display(), line, e.message())] }
        })?;
        let mut cx = Ctx { file, text: &text, problems: Vec::new() };
        let dir = file.parent().unwrap_or(Path::new("."));
        let model_path = dir.join(spec.study.model.get_ref());
        let mut model = match load_osim(&model_path) {
            Ok(m) => m,
            Err(e) => {
                cx.at(&spec.study.model, format!("model: {e}"));
                return Err(StudyError { problems: cx.problems });
            }
        };
        for l in &spec.study.lock {
            match model.coord_id(l.get_ref()) {
                Some(c) => model.coordinates[c.idx()].locked = true,
                None => cx.at(l, format!("lock: the model has no coordinate '{}'", l.get_ref())),
            }
        }
        for l in &spec.load {
            let ls = l.get_ref();
            if !(ls.mass_kg > 0.0) {
                cx.at(l, format!("load mass must be > 0 kg, is {}", ls.mass_kg));
            }
            let inertia = Mat3::from_diagonal(&Vec3::from(ls.inertia_kgm2));
            if let Err(e) = sinew_model::model::edit::add_welded_load(&mut model, ls.body.get_ref(), ls.mass_kg, Vec3::from(ls.location_m), inertia) {
                cx.at(&ls.body, format!("load: {e}"));
            }
        }
        for w in &spec.wrap {
            let ws = w.get_ref();
            let Some(body) = model.body_id(ws.body.get_ref()) else {
                cx.at(&ws.body, format!("wrap '{}': the model has no body '{}'", ws.name, ws.body.get_ref()));
                continue;
            };
            let pos = |v: Option<f64>| v.filter(|x| *x > 0.0);
            let shape = match (ws.shape.as_str(), pos(ws.radius_m), pos(ws.length_m), ws.dimensions_m) {
                ("cylinder", Some(r), Some(l), _) => WrapShape::Cylinder { radius_m: r, length_m: l },
                ("sphere", Some(r), _, _) => WrapShape::Sphere { radius_m: r },
                ("ellipsoid", _, _, Some(d)) if d.iter().all(|x| *x > 0.0) => WrapShape::Ellipsoid { dimensions_m: Vec3::from(d) },
                (s, ..) => {
                    cx.at(w, format!("wrap '{}': shape '{s}' needs cylinder: radius_m and length_m > 0; sphere: radius_m > 0; ellipsoid: dimensions_m > 0", ws.name));
                    continue;
                }
            };
            let Some(quadrant) = parse_quadrant(ws.quadrant.as_deref().unwrap_or("all")) else {
                cx.at(w, format!("wrap '{}': quadrant must be all, +x, -x, +y, -y, +z or -z", ws.name));
                continue;
            };
            model.wrap_objects.push(WrapObject {
                name: ws.name.clone(),
                body,
                frame_in_body: Transform::from_xyz_euler(Vec3::from(ws.xyz_rotation_rad), Vec3::from(ws.translation_m)),
                shape,
                quadrant,
                active: true,
            });
        }
        let variables: Vec<Variable> = spec
            .variable
            .iter()
            .map(|v| {
                let vs = v.get_ref();
                if !(vs.range[0] <= vs.range[1]) || !vs.range.iter().all(|x| x.is_finite()) {
                    cx.at(v, format!("variable '{}': range [{}, {}] is not an ascending pair of numbers", vs.name, vs.range[0], vs.range[1]));
                }
                if vs.steps.is_some_and(|s| s < 2) {
                    cx.at(v, format!("variable '{}': steps must be >= 2", vs.name));
                }
                Variable { name: vs.name.clone(), lower: vs.range[0], upper: vs.range[1], steps: vs.steps }
            })
            .collect();
        // Devices: check names and that every bound value is valid over its variable's range.
        for d in &spec.device {
            check_device(&mut cx, &model, &variables, d);
        }
        // Objective.
        let obj = spec.objective.get_ref();
        const KINDS: [&str; 13] = ["effort", "muscle_effort", "device_force_squared", "joint_reaction_peak", "joint_reaction_rss", "max_activation_mean", "max_activation_peak", "muscle_energy", "device_energy", "device_peak_power", "device_interface_peak", "device_interface_pressure_peak", "weighted"];
        if !KINDS.contains(&obj.kind.as_str()) {
            cx.at(&spec.objective, format!("objective kind '{}' is not one of {}", obj.kind, KINDS.join(", ")));
        }
        let needs_joint = obj.kind.starts_with("joint_reaction") || obj.terms.iter().flatten().any(|(k, _)| k.starts_with("joint_reaction"));
        if needs_joint {
            match &obj.joint {
                Some(j) if model.joint_id(j.get_ref()).is_none() => cx.at(j, format!("objective: the model has no joint '{}'", j.get_ref())),
                None => cx.at(&spec.objective, "joint reaction objectives need `joint`"),
                _ => {}
            }
        }
        for (k, _) in obj.terms.iter().flatten() {
            if !KINDS.contains(&k.as_str()) || k == "weighted" {
                cx.at(&spec.objective, format!("weighted term '{k}' is not an objective kind"));
            }
        }
        // Search.
        let kind = spec.search.kind.as_deref().unwrap_or("grid");
        if !["grid", "ga", "cmaes"].contains(&kind) {
            cx.problems.push(format!("{}: [search] kind '{kind}' is not grid, ga or cmaes", file.display()));
        }
        if kind == "grid" && variables.iter().any(|v| v.steps.is_none()) {
            cx.problems.push(format!("{}: [search] grid needs `steps` on every variable", file.display()));
        }
        for ex in &spec.search.exclude {
            for k in ex.keys() {
                if !variables.iter().any(|v| &v.name == k) {
                    cx.problems.push(format!("{}: [search] exclude names no variable '{k}'", file.display()));
                }
            }
        }
        // Motions.
        if spec.motion.is_empty() {
            cx.problems.push(format!("{}: the study has no [[motion]]", file.display()));
        }
        let mut motions = Vec::new();
        for m in &spec.motion {
            if let Some(sm) = read_motion(&mut cx, &model, dir, m, spec.study.lowpass_hz) {
                motions.push(sm);
            }
        }
        if !cx.problems.is_empty() {
            return Err(StudyError { problems: cx.problems });
        }
        Ok(Study {
            name: spec.study.name.clone(),
            file: file.to_path_buf(),
            model,
            exponent: spec.study.exponent,
            reserve_optimal_force: spec.study.reserve_optimal_force,
            motions,
            devices: spec.device.iter().map(|d| d.get_ref().clone()).collect(),
            variables,
            objective: obj.clone(),
            search: spec.search.clone(),
            text,
        })
    }

    /// Binds a value for a design point `x` (variables in study order).
    pub fn value(&self, v: &Value, x: &[f64]) -> f64 {
        match v {
            Value::Number(n) => *n,
            Value::Var(s) => {
                let name = s.trim_start_matches('$');
                let i = self.variables.iter().position(|v| v.name == name).expect("validated");
                x[i]
            }
        }
    }

    /// The devices for design point `x`.
    pub fn devices_at(&self, tree: &Tree, x: &[f64]) -> Vec<Device> {
        self.devices.iter().map(|d| instantiate(self, tree, d, x)).collect()
    }
}

fn var_range(vars: &[Variable], v: &Value) -> Option<(f64, f64)> {
    match v {
        Value::Number(n) => Some((*n, *n)),
        Value::Var(s) => s.strip_prefix('$').and_then(|n| vars.iter().find(|v| v.name == n)).map(|v| (v.lower, v.upper)),
    }
}

fn check_value(cx: &mut Ctx, d: &Spanned<DeviceSpec>, vars: &[Variable], what: &str, v: &Option<Value>, required: bool, min_exclusive: Option<f64>) {
    let name = d.get_ref().name.clone();
    match v {
        None if required => cx.at(d, format!("device '{name}': `{what}` is required")),
        None => {}
        Some(v) => match var_range(vars, v) {
            None => cx.at(d, format!("device '{name}': `{what}` refers to an undefined variable {v:?} (write \"$name\" for a [[variable]])")),
            Some((lo, _)) => {
                if let Some(m) = min_exclusive {
                    if !(lo > m) {
                        cx.at(d, format!("device '{name}': `{what}` must be > {m} over its whole range, lowest value is {lo}"));
                    }
                }
            }
        },
    }
}

/// Every device point names a model body and only defined variables.
fn check_points(cx: &mut Ctx, model: &Model, vars: &[Variable], ds: &DeviceSpec) {
    for p in &ds.point {
        let ps = p.get_ref();
        if model.body_id(ps.body.get_ref()).is_none() {
            cx.at(&ps.body, format!("device '{}': the model has no body '{}'", ds.name, ps.body.get_ref()));
        }
        for c in &ps.location_m {
            if var_range(vars, c).is_none() {
                cx.at(p, format!("device '{}': location refers to an undefined variable {c:?}", ds.name));
            }
        }
        if let Some(a) = ps.contact_area_m2 {
            if !(a.is_finite() && a > 0.0) {
                cx.at(p, format!("device '{}': contact_area_m2 must be a positive area, got {a}", ds.name));
            }
        }
    }
}

fn check_device(cx: &mut Ctx, model: &Model, vars: &[Variable], d: &Spanned<DeviceSpec>) {
    let ds = d.get_ref();
    let path_kind = matches!(ds.kind.as_str(), "exotendon" | "cable");
    if path_kind {
        if ds.point.len() < 2 {
            cx.at(d, format!("device '{}': a path needs at least 2 points", ds.name));
        }
        check_points(cx, model, vars, ds);
        for w in &ds.wraps {
            if model.wrap_id(w.get_ref().name()).is_none() {
                cx.at(w, format!("device '{}': no wrap object '{}' in the model or the study's [[wrap]]s", ds.name, w.get_ref().name()));
            }
            if let WrapUse::Ranged { range, method, .. } = w.get_ref() {
                let n = ds.point.len() as i32;
                if range.iter().any(|r| *r == 0 || *r > n || *r < -1) || (range[0] > 0 && range[1] > 0 && range[0] > range[1]) {
                    cx.at(w, format!("device '{}': wrap range {range:?} is not within the path's points 1..{n} (-1 = first/last)", ds.name));
                }
                if method.as_deref().is_some_and(|m| !["hybrid", "midpoint", "axial"].contains(&m)) {
                    cx.at(w, format!("device '{}': wrap method {method:?} is not hybrid, midpoint or axial", ds.name));
                }
            }
        }
    }
    match ds.kind.as_str() {
        "exotendon" => {
            check_value(cx, d, vars, "stiffness_npm", &ds.stiffness_npm, true, Some(0.0));
            check_value(cx, d, vars, "rest_length_m", &ds.rest_length_m, true, Some(0.0));
            check_value(cx, d, vars, "dissipation_spm", &ds.dissipation_spm, false, None);
        }
        "cable" => {
            if ds.tension_profile.is_none() {
                check_value(cx, d, vars, "optimal_force_n", &ds.optimal_force_n, true, Some(0.0));
            }
        }
        "joint_assist" => {
            if !ds.point.is_empty() {
                if ds.point.len() != 2 {
                    cx.at(d, format!("device '{}': joint_assist cuffs are `point = [proximal attachment, distal cuff]` (2 points), got {}", ds.name, ds.point.len()));
                }
                check_points(cx, model, vars, ds);
                if let Some(cid) = ds.coordinate.as_ref().and_then(|c| model.coord_id(c.get_ref())) {
                    if model.coordinates[cid.idx()].motion_type != MotionType::Rotational {
                        cx.at(d, format!("device '{}': cuffs need a rotational coordinate", ds.name));
                    }
                }
            }
            match &ds.coordinate {
                Some(c) if model.coord_id(c.get_ref()).is_none() => cx.at(c, format!("device '{}': the model has no coordinate '{}'", ds.name, c.get_ref())),
                None => cx.at(d, format!("device '{}': joint_assist needs `coordinate`", ds.name)),
                _ => {}
            }
            match ds.profile.as_deref() {
                Some("angle") | Some("time") if ds.table.as_ref().is_some_and(|t| t.len() >= 2 && t.windows(2).all(|w| w[1][0] > w[0][0])) => check_value(cx, d, vars, "gain", &ds.gain, false, None),
                Some("angle") | Some("time") => cx.at(d, format!("device '{}': profile needs `table` with >= 2 rows of ascending x", ds.name)),
                Some("id_fraction") | Some("gravity_compensation") => check_value(cx, d, vars, "gain", &ds.gain, true, None),
                other => cx.at(d, format!("device '{}': profile {other:?} is not angle, time, id_fraction or gravity_compensation", ds.name)),
            }
        }
        "body_force" => {
            match &ds.body {
                Some(b) if model.body_id(b.get_ref()).is_none() => cx.at(b, format!("device '{}': the model has no body '{}'", ds.name, b.get_ref())),
                None => cx.at(d, format!("device '{}': body_force needs `body`", ds.name)),
                _ => {}
            }
            if ds.location_m.is_none() || ds.direction.is_none() {
                cx.at(d, format!("device '{}': body_force needs `location_m` and `direction`", ds.name));
            }
            if ds.force_n.is_none() && ds.table.is_none() {
                cx.at(d, format!("device '{}': body_force needs `force_n` or a time `table`", ds.name));
            }
        }
        other => cx.at(d, format!("device '{}': kind '{other}' is not exotendon, cable, joint_assist or body_force", ds.name)),
    }
}

/// A profile table with its moments multiplied by `gain`.
fn scaled(table: &[[f64; 2]], gain: f64) -> Vec<[f64; 2]> {
    table.iter().map(|[x, y]| [*x, y * gain]).collect()
}

fn instantiate(study: &Study, tree: &Tree, d: &DeviceSpec, x: &[f64]) -> Device {
    let model = &study.model;
    let val = |v: &Option<Value>, default: f64| v.as_ref().map(|v| study.value(v, x)).unwrap_or(default);
    let v3 = |v: &Vec3Spec| Vec3::new(study.value(&v[0], x), study.value(&v[1], x), study.value(&v[2], x));
    let path = || {
        let gp = GeometryPath {
            points: d
                .point
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let ps = p.get_ref();
                    PathPoint { name: format!("{}-P{}", d.name, i + 1), body: model.body_id(ps.body.get_ref()).unwrap(), kind: PathPointKind::Fixed { location_m: v3(&ps.location_m) } }
                })
                .collect(),
            wraps: d
                .wraps
                .iter()
                .map(|w| {
                    let (range, method) = match w.get_ref() {
                        WrapUse::Name(_) => ([-1, -1], WrapMethod::Hybrid),
                        WrapUse::Ranged { range, method, .. } => (
                            *range,
                            match method.as_deref() {
                                Some("midpoint") => WrapMethod::Midpoint,
                                Some("axial") => WrapMethod::Axial,
                                _ => WrapMethod::Hybrid,
                            },
                        ),
                    };
                    PathWrap { wrap: model.wrap_id(w.get_ref().name()).unwrap(), method, range }
                })
                .collect(),
        };
        CompiledPath::new(model, tree, &gp)
    };
    match d.kind.as_str() {
        "exotendon" => Device::Exotendon(Exotendon {
            name: d.name.clone(),
            path: path(),
            stiffness_npm: val(&d.stiffness_npm, 0.0),
            rest_length_m: val(&d.rest_length_m, 1.0),
            dissipation_spm: val(&d.dissipation_spm, 0.0),
        }),
        "cable" => Device::Cable(Cable { name: d.name.clone(), path: path(), optimal_force_n: val(&d.optimal_force_n, 1.0), tension_profile: d.tension_profile.clone() }),
        "joint_assist" => {
            let c = model.coord_id(d.coordinate.as_ref().unwrap().get_ref()).unwrap().idx();
            let profile = match d.profile.as_deref() {
                Some("angle") => Profile::Angle(scaled(d.table.as_ref().unwrap(), val(&d.gain, 1.0))),
                Some("time") => Profile::Time(scaled(d.table.as_ref().unwrap(), val(&d.gain, 1.0))),
                Some("id_fraction") => Profile::IdFraction(val(&d.gain, 0.0)),
                _ => Profile::GravityCompensation(val(&d.gain, 0.0)),
            };
            let cuffs = (d.point.len() == 2).then(|| {
                let at = |k: usize| {
                    let ps = d.point[k].get_ref();
                    (tree.node_of(model.body_id(ps.body.get_ref()).unwrap()), v3(&ps.location_m))
                };
                Cuffs { proximal: at(0), distal: at(1) }
            });
            Device::JointAssist(JointAssist { name: d.name.clone(), coord: c, rotational: model.coordinates[c].motion_type == MotionType::Rotational, profile, cuffs })
        }
        _ => {
            let b = model.body_id(d.body.as_ref().unwrap().get_ref()).unwrap();
            let dir = v3(d.direction.as_ref().unwrap());
            Device::BodyForce(BodyForce {
                name: d.name.clone(),
                node: tree.node_of(b),
                location_m: v3(d.location_m.as_ref().unwrap()),
                direction: if dir.norm() > 0.0 { dir.normalize() } else { dir },
                magnitude: match (&d.force_n, &d.table) {
                    (Some(f), _) => Ok(study.value(f, x)),
                    (None, Some(t)) => Err(t.clone()),
                    _ => Ok(0.0),
                },
            })
        }
    }
}

fn read_motion(cx: &mut Ctx, model: &Model, dir: &Path, m: &Spanned<MotionSpec>, lowpass: Option<f64>) -> Option<StudyMotion> {
    let ms = m.get_ref();
    let range = ms.time_range.map(|r| (r[0], r[1]));
    if let Some(f) = &ms.file {
        let p = dir.join(f);
        if !p.is_file() {
            cx.at(m, format!("motion '{}': file {} does not exist", ms.name, p.display()));
            return None;
        }
        let states = Table::read(&p)
            .map_err(|e| e.to_string())
            .and_then(|t| map_table(model, &t, &p).map_err(|e| e.to_string()))
            .and_then(|mm| analysis_states(model, &mm, lowpass, &p).map_err(|e| e.to_string()));
        return match states {
            Ok(states) => Some(StudyMotion { name: ms.name.clone(), states, time_range: range }),
            Err(e) => {
                cx.at(m, format!("motion '{}': {e}", ms.name));
                None
            }
        };
    }
    let Some(duration) = ms.duration_s.filter(|d| *d > 0.0) else {
        cx.at(m, format!("motion '{}': needs `file`, or `duration_s` > 0 and [[motion.coordinate]] trajectories", ms.name));
        return None;
    };
    let rate = ms.rate_hz.unwrap_or(100.0);
    let n = (duration * rate).round() as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let mut values: Vec<Option<Vec<f64>>> = vec![None; model.nq()];
    for c in &ms.coordinate {
        let cs = c.get_ref();
        let Some(id) = model.coord_id(cs.name.get_ref()) else {
            cx.at(&cs.name, format!("motion '{}': the model has no coordinate '{}'", ms.name, cs.name.get_ref()));
            continue;
        };
        let scale = if model.coordinates[id.idx()].motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
        let col: Vec<f64> = match (&cs.constant, &cs.min_jerk, &cs.cosine) {
            (Some(v), None, None) => vec![v * scale; n],
            (None, Some(pts), None) if pts.len() >= 2 => time.iter().map(|t| min_jerk(pts, t / duration) * scale).collect(),
            (None, None, Some([a, b])) => time.iter().map(|t| (a + (b - a) * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / duration).cos())) * scale).collect(),
            _ => {
                cx.at(c, format!("motion '{}': coordinate '{}' needs exactly one of constant, min_jerk (>= 2 values), cosine", ms.name, cs.name.get_ref()));
                continue;
            }
        };
        values[id.idx()] = Some(col);
    }
    // Coordinates not given keep their default value.
    for (i, v) in values.iter_mut().enumerate() {
        if v.is_none() {
            *v = Some(vec![model.coordinates[i].default_value; n]);
        }
    }
    let mapped = sinew_analyses::motion::MappedMotion { time, values, speeds: vec![None; model.nq()] };
    match analysis_states(model, &mapped, None, Path::new(&ms.name)) {
        Ok(states) => Some(StudyMotion { name: ms.name.clone(), states, time_range: range }),
        Err(e) => {
            cx.at(m, format!("motion '{}': {e}", ms.name));
            None
        }
    }
}

/// Minimum-jerk interpolation through equally spaced way points at normalized time `s` in [0, 1].
pub fn min_jerk(points: &[f64], s: f64) -> f64 {
    let segs = (points.len() - 1) as f64;
    let x = (s.clamp(0.0, 1.0) * segs).min(segs - 1e-12);
    let k = x.floor() as usize;
    let tau = x - k as f64;
    let shape = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
    points[k] + (points[k + 1] - points[k]) * shape
}
