//! A study compiled from its file: the model (with locks, welded loads and added wrap surfaces),
//! motions, device templates, design variables, objective and search. Every problem in the file
//! is collected with its line before anything runs; names are resolved to ids and `"$var"`
//! values to variable indices once, here.

use crate::check::{Checker, DeviceCx};
use crate::device::{Device, DeviceTemplate};
use crate::objective::Objective;
use crate::spec::*;
use sinew_analyses::external_loads::ExternalLoads;
use sinew_analyses::motion::{map_table, States};
use sinew_analyses::preprocess::analysis_states;
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::math::spatial::{Mat3, Transform, Vec3};
use sinew_model::{Model, MotionType, Quadrant, WrapObject, WrapShape};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;

/// Problems found in a study file, each `file:line: message`.
#[derive(Debug, thiserror::Error)]
#[error("{}", .problems.join("\n"))]
pub struct StudyError {
    /// `file:line: message` per problem.
    pub problems: Vec<String>,
}

pub use crate::search::Variable;

/// Size limits checked before anything large is allocated (a study file is untrusted input).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest study size in design-frames (designs x frames of all motions). Lifted by
    /// `[study] max_design_frames` or `sinew study --max-design-frames`.
    pub max_design_frames: u64,
    /// Largest generated motion, frames. Lifted by `[study] max_motion_frames` or
    /// `sinew study --max-motion-frames`.
    pub max_motion_frames: u64,
}

impl Default for Limits {
    /// 10^8 design-frames (about two hours of one core on the 401-frame shoulder model) and
    /// 10^6 frames per generated motion.
    fn default() -> Limits {
        Limits { max_design_frames: 100_000_000, max_motion_frames: 1_000_000 }
    }
}

/// A motion ready for evaluation.
pub struct StudyMotion {
    /// Name.
    pub name: String,
    /// States (q, u) per row.
    pub states: States,
    /// Time window.
    pub time_range: Option<(f64, f64)>,
    /// External loads (ground reactions) of the motion, if the study gives a file.
    pub external_loads: Option<Arc<ExternalLoads>>,
    /// The motion's EMG (`emg`, `emg_map`), if the study gives one.
    pub emg: Option<Arc<crate::emg::MotionEmg>>,
}

impl StudyMotion {
    /// Rows within the time window.
    pub fn frame_count(&self) -> usize {
        match self.time_range {
            Some((a, b)) => self.states.time.iter().filter(|t| **t >= a - 1e-12 && **t <= b + 1e-12).count(),
            None => self.states.time.len(),
        }
    }
}

/// The compiled search settings.
#[derive(Clone, Debug)]
pub struct Search {
    /// Strategy.
    pub kind: SearchKind,
    /// Random seed (GA, CMA-ES).
    pub seed: u64,
    /// CMA-ES evaluation budget.
    pub budget: usize,
    /// GA population.
    pub population: usize,
    /// GA generations.
    pub generations: usize,
    /// Excluded boxes: per box, (variable index, [lo, hi]).
    pub exclude: Vec<Vec<(usize, [f64; 2])>>,
}

impl Search {
    /// True if `x` lies in none of the excluded boxes.
    pub fn feasible(&self, x: &[f64]) -> bool {
        !self.exclude.iter().any(|b| b.iter().all(|(i, [lo, hi])| x[*i] >= *lo && x[*i] <= *hi))
    }
}

/// A compiled study.
pub struct Study {
    /// Name.
    pub name: String,
    /// Study file, or the origin given to [`Study::from_toml_str`] (relative paths resolve
    /// against its folder).
    pub file: PathBuf,
    /// The model (locks, loads and study wraps applied).
    pub model: Model,
    /// Effort exponent.
    pub exponent: f64,
    /// Reserve optimal force, if reserves are used.
    pub reserve_optimal_force: Option<f64>,
    /// Motions.
    pub motions: Vec<StudyMotion>,
    /// Compiled devices.
    pub devices: Vec<DeviceTemplate>,
    /// Variables.
    pub variables: Vec<Variable>,
    /// Objective.
    pub objective: Objective,
    /// Search settings.
    pub search: Search,
    /// The file text (for `best.toml` and reports).
    pub text: String,
    /// The `[[subject]]` the model was scaled to, if the study has subjects.
    pub subject: Option<String>,
    /// Warnings of the IK solved for trial motions (markers ignored, frames not converged).
    pub warnings: Vec<String>,
    /// Metabolic probes for `metabolic_energy`: the model file's `<ProbeSet>` if it has an
    /// enabled probe, else an Umberger2010 probe with OpenSim's defaults on every muscle.
    pub metabolics: sinew_simulation::metabolics::ProbeSet,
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

/// The largest load a study accepts, kg (a sanity bound on hand-held and worn masses).
pub const MAX_LOAD_MASS_KG: f64 = 1000.0;

/// Accepted effort exponents (OpenSim's `activation_exponent`; the CLI refuses < 1 too).
pub const EXPONENT_RANGE: [f64; 2] = [1.0, 20.0];

impl Study {
    /// Reads and compiles a study file with the default [`Limits`].
    pub fn load(file: &Path) -> Result<Study, StudyError> {
        Study::load_with(file, Limits::default())
    }

    /// Reads and compiles a study file; `limits` unless the file lifts them.
    pub fn load_with(file: &Path, limits: Limits) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| StudyError { problems: vec![format!("{}: cannot read the study file: {}", file.display(), io_reason(&e))] })?;
        Study::from_toml_str_with(&text, file, limits)
    }

    /// Compiles a study from its TOML text; `origin` names it in messages and its folder
    /// resolves the relative model and motion paths.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Study, StudyError> {
        Study::from_toml_str_with(text, origin, Limits::default())
    }

    /// [`Study::from_toml_str`] with explicit limits (the file's own `max_*` keys win). A study
    /// with `[[subject]]`s is an error here: compile it with [`Study::load_subjects_with`].
    pub fn from_toml_str_with(text: &str, origin: &Path, limits: Limits) -> Result<Study, StudyError> {
        Study::compile(text, origin, limits, None)
    }

    /// Reads a study file and compiles it once per `[[subject]]` (the model scaled to each, in
    /// file order), or once if it has none.
    pub fn load_subjects_with(file: &Path, limits: Limits) -> Result<Vec<Study>, StudyError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| StudyError { problems: vec![format!("{}: cannot read the study file: {}", file.display(), io_reason(&e))] })?;
        Study::from_toml_str_subjects(&text, file, limits)
    }

    /// [`Study::load_subjects_with`] on TOML text.
    pub fn from_toml_str_subjects(text: &str, origin: &Path, limits: Limits) -> Result<Vec<Study>, StudyError> {
        let n = toml::from_str::<toml::Table>(text).ok().and_then(|t| t.get("subject").and_then(|s| s.as_array()).map(|a| a.len())).unwrap_or(0);
        if n == 0 {
            return Ok(vec![Study::compile(text, origin, limits, None)?]);
        }
        (0..n).map(|i| Study::compile(text, origin, limits, Some(i))).collect()
    }

    fn compile(text: &str, origin: &Path, limits: Limits, subject: Option<usize>) -> Result<Study, StudyError> {
        let file = origin;
        crate::device::read_kinds(text);
        if crate::hybrid_study::is_hybrid_study(text) {
            let problem = "evaluation = \"hybrid\": compile this study with sinew_design::hybrid_study::HybridStudy (as `sinew study` does)";
            return Err(StudyError { problems: vec![format!("{}: {problem}", file.display())] });
        }
        let spec: StudySpec = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1).unwrap_or(0);
            StudyError { problems: vec![format!("{}:{}: {}", file.display(), line, e.message())] }
        })?;
        let limits = Limits {
            max_design_frames: spec.study.max_design_frames.unwrap_or(limits.max_design_frames),
            max_motion_frames: spec.study.max_motion_frames.unwrap_or(limits.max_motion_frames),
        };
        let mut cx = Checker { origin: file, text, problems: Vec::new() };
        let dir = file.parent().unwrap_or(Path::new("."));
        let model_path = dir.join(spec.study.model.get_ref());
        let mut model = match load_osim(&model_path) {
            Ok(m) => m,
            Err(e) => {
                cx.at(&spec.study.model, format!("model: {e}"));
                return Err(StudyError { problems: cx.problems });
            }
        };
        let mut subject_name = None;
        match (subject, spec.subject.as_slice()) {
            (None, []) => {}
            (None, subs) => {
                cx.at(&subs[0], format!("this study has {} [[subject]]s: compile it with Study::load_subjects_with (as `sinew study` does)", subs.len()));
                return Err(StudyError { problems: cx.problems });
            }
            (Some(i), subs) => {
                let sub = subs[i].get_ref();
                let mut names: Vec<&str> = subs.iter().map(|s| s.get_ref().name.get_ref().as_str()).collect();
                names.sort_unstable();
                if names.windows(2).any(|w| w[0] == w[1]) || sub.name.get_ref().is_empty() || sub.name.get_ref().contains(['/', '\\']) {
                    cx.at(&sub.name, "subject names must be distinct, non-empty and without path separators (they name output folders)");
                }
                if let Err(problems) = crate::subject::apply_subject(&mut model, sub) {
                    for (span, m) in problems {
                        cx.at_span(span, m);
                    }
                    return Err(StudyError { problems: cx.problems });
                }
                subject_name = Some(sub.name.get_ref().clone());
            }
        }
        let st = &spec.study;
        let exponent = *st.exponent.get_ref();
        if !(EXPONENT_RANGE[0]..=EXPONENT_RANGE[1]).contains(&exponent) {
            cx.at(&st.exponent, format!("[study] exponent must be a number from {} to {}, got {exponent}", EXPONENT_RANGE[0], EXPONENT_RANGE[1]));
        }
        for (key, v) in [("reserve_optimal_force", &st.reserve_optimal_force), ("lowpass_hz", &st.lowpass_hz)] {
            if let Some(v) = v {
                if !(v.get_ref().is_finite() && *v.get_ref() > 0.0) {
                    cx.at(v, format!("[study] {key} must be a finite number > 0, got {}", v.get_ref()));
                }
            }
        }
        for l in &st.lock {
            match model.coord_id(l.get_ref()) {
                Some(c) => model.coordinates[c.idx()].locked = true,
                None => cx.at(l, format!("lock: the model has no coordinate '{}'", l.get_ref())),
            }
        }
        for l in &spec.load {
            let ls = l.get_ref();
            if !(ls.mass_kg > 0.0 && ls.mass_kg <= MAX_LOAD_MASS_KG) {
                cx.at(l, format!("load on '{}': mass_kg must be > 0 and <= {MAX_LOAD_MASS_KG} kg, is {}", ls.body.get_ref(), ls.mass_kg));
                continue;
            }
            if !ls.location_m.iter().all(|v| v.is_finite()) || !ls.inertia_kgm2.iter().all(|v| v.is_finite() && *v >= 0.0) {
                cx.at(l, format!("load on '{}': location_m must be finite and inertia_kgm2 finite and >= 0", ls.body.get_ref()));
                continue;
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
            if !ws.translation_m.iter().chain(&ws.xyz_rotation_rad).all(|v| v.is_finite()) {
                cx.at(w, format!("wrap '{}': translation_m and xyz_rotation_rad must be finite", ws.name));
                continue;
            }
            let pos = |v: Option<f64>| v.filter(|x| x.is_finite() && *x > 0.0);
            let shape = match (ws.shape.as_str(), pos(ws.radius_m), pos(ws.length_m), ws.dimensions_m) {
                ("cylinder", Some(r), Some(l), _) => WrapShape::Cylinder { radius_m: r, length_m: l },
                ("sphere", Some(r), _, _) => WrapShape::Sphere { radius_m: r },
                ("ellipsoid", _, _, Some(d)) if d.iter().all(|x| x.is_finite() && *x > 0.0) => WrapShape::Ellipsoid { dimensions_m: Vec3::from(d) },
                (s, ..) => {
                    cx.at(
                        w,
                        format!("wrap '{}': shape '{s}' needs cylinder: radius_m and length_m > 0; sphere: radius_m > 0; ellipsoid: dimensions_m > 0", ws.name),
                    );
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
        let variables = read_variables(&mut cx, &spec.variable);
        // Devices: names resolved, every value checked over its variable's range.
        let mut devices = Vec::new();
        {
            let mut dcx = DeviceCx { ck: &mut cx, model: &model, vars: &variables };
            for d in &spec.device {
                if let Some(t) = d.get_ref().kind().compile(&mut dcx, d) {
                    devices.push(t);
                }
            }
        }
        for (i, d) in spec.device.iter().enumerate() {
            let name = d.get_ref().kind().name();
            if spec.device[..i].iter().any(|e| e.get_ref().kind().name() == name) {
                cx.at(d, format!("device name '{name}' is used twice"));
            }
        }
        // A chained contact cuff (`carried_by`) needs an earlier rigid contact cuff with a harness.
        if devices.len() == spec.device.len() {
            for (i, (t, d)) in devices.iter().zip(&spec.device).enumerate() {
                let DeviceTemplate::ContactCuff(c) = t else { continue };
                let Some(name) = c.carried_by() else { continue };
                let ok = devices[..i].iter().any(|e| matches!(e, DeviceTemplate::ContactCuff(e) if e.kind_name() == name && e.has_harness()));
                if !ok {
                    cx.at(d, format!("device '{}': `carried_by = \"{name}\"` must name an earlier contact cuff with a harness", c.kind_name()));
                }
            }
        }
        // Contact recruitment has no SO control columns: an SO-controlled device beside a
        // contact cuff would fail every frame, so it is refused here by name.
        if devices.len() == spec.device.len() {
            if let Some(cuff) = devices.iter().find(|t| matches!(t, DeviceTemplate::ContactCuff(_))) {
                for (t, d) in devices.iter().zip(&spec.device) {
                    if t.kind().controls() > 0 {
                        cx.at(
                            d,
                            format!(
                                "device '{}': an SO-controlled device cannot be combined with the contact cuff '{}' (contact recruitment has no SO control columns; give it a prescribed profile, e.g. `tension_profile`)",
                                t.kind().name(),
                                cuff.kind().name()
                            ),
                        );
                    }
                }
            }
        }
        let objective = read_objective(&mut cx, &model, &spec.objective);
        let search = read_search(&mut cx, &spec.search, &variables);
        // Motions.
        if spec.motion.is_empty() {
            cx.file("the study has no [[motion]]");
        }
        let mut motions = Vec::new();
        let mut warnings = Vec::new();
        for m in &spec.motion {
            let lowpass = spec.study.lowpass_hz.as_ref().map(|l| *l.get_ref());
            if let Some(mut sm) = read_motion(&mut cx, &model, &model_path, dir, m, lowpass, &limits, &mut warnings) {
                sm.emg = crate::emg::read_motion_emg(&mut cx, &model, &model_path, dir, m.get_ref(), &sm);
                motions.push(sm);
            }
        }
        if cx.problems.is_empty() {
            check_size(&mut cx, &variables, &search, &motions, &limits);
        }
        let metabolics = match std::fs::read_to_string(&model_path).map_err(|e| e.to_string()).and_then(|t| {
            sinew_simulation::metabolics::ProbeSet::from_osim_or_default(&t, &model_path.display().to_string(), &model).map_err(|e| e.to_string())
        }) {
            Ok(p) => Some(p),
            Err(e) => {
                cx.at(&spec.study.model, format!("metabolic probes: {e}"));
                None
            }
        };
        if !cx.problems.is_empty() {
            return Err(StudyError { problems: cx.problems });
        }
        Ok(Study {
            name: spec.study.name.clone(),
            file: file.to_path_buf(),
            model,
            exponent,
            reserve_optimal_force: spec.study.reserve_optimal_force.as_ref().map(|r| *r.get_ref()),
            motions,
            devices,
            variables,
            objective: objective.expect("no problems"),
            search,
            text: text.to_string(),
            subject: subject_name,
            warnings,
            metabolics: metabolics.expect("no problems"),
        })
    }

    /// The devices for design point `x` (variables in study order).
    pub fn devices_at(&self, tree: &Tree, x: &[f64]) -> Vec<Device> {
        self.devices.iter().map(|d| d.kind().bind(&self.model, tree, x)).collect()
    }

    /// Number of designs the search evaluates at most.
    pub fn design_count(&self) -> u128 {
        design_count(&self.variables, &self.search)
    }
}

/// The OS reason of an I/O error without its `(os error N)` suffix repeated by callers.
fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

fn read_variables(cx: &mut Checker, specs: &[Spanned<VariableSpec>]) -> Vec<Variable> {
    let mut vars: Vec<Variable> = Vec::new();
    for v in specs {
        let vs = v.get_ref();
        if vars.iter().any(|w| w.name == vs.name) {
            cx.at(v, format!("variable '{}' is defined twice", vs.name));
            continue;
        }
        if !vs.range.iter().all(|x| x.is_finite()) || vs.range[0] > vs.range[1] {
            cx.at(v, format!("variable '{}': range [{}, {}] is not an ascending pair of finite numbers", vs.name, vs.range[0], vs.range[1]));
        }
        let steps = vs.steps.as_ref().and_then(|s| match s.get_ref() {
            toml::Value::Integer(i) if *i >= 2 => Some(*i as u64),
            other => {
                cx.at(s, format!("variable '{}': steps must be a whole number >= 2, got {other}", vs.name));
                None
            }
        });
        // Each axis is also bounded by the study size check; clamp so that no axis is allocated
        // before it (the check reports the real count).
        vars.push(Variable { name: vs.name.clone(), lower: vs.range[0], upper: vs.range[1], steps: steps.map(|s| s.min(usize::MAX as u64) as usize) });
    }
    vars
}

fn read_objective(cx: &mut Checker, model: &Model, o: &Spanned<ObjectiveSpec>) -> Option<Objective> {
    let obj = o.get_ref();
    let terms: Vec<(Metric, f64)> = match obj.kind {
        ObjectiveKind::Metric(m) => {
            if obj.terms.is_some() {
                cx.at(o, "`terms` need kind = \"weighted\"");
            }
            vec![(m, 1.0)]
        }
        ObjectiveKind::Weighted => {
            let t = obj.terms.clone().unwrap_or_default();
            if t.is_empty() {
                cx.at(o, "a weighted objective needs `terms = [[\"metric\", weight], ...]`");
            } else if t.iter().any(|(_, w)| !w.is_finite()) {
                cx.at(o, format!("weighted objective: every weight must be a finite number, got {:?}", t.iter().map(|(_, w)| *w).collect::<Vec<_>>()));
            } else if t.iter().all(|(_, w)| *w == 0.0) {
                cx.at(o, "weighted objective: all weights are 0 (every design would score 0)");
            }
            t
        }
    };
    let mut joint = None;
    if terms.iter().any(|(m, _)| m.needs_joint()) {
        match &obj.joint {
            Some(j) => match model.joint_id(j.get_ref()) {
                Some(id) => joint = Some((id, obj.frame.clone().unwrap_or_else(|| "ground".into()))),
                None => cx.at(j, format!("objective: the model has no joint '{}'", j.get_ref())),
            },
            None => cx.at(o, "joint reaction objectives need `joint`"),
        }
        if let (Some((id, frame)), Some(j)) = (&joint, &obj.joint) {
            if sinew_analyses::joint_reaction::resolve_frame(model, *id, frame).is_none() {
                cx.at(j, format!("objective: frame '{frame}' is not ground, child, parent or a body of the model"));
            }
        }
    }
    Some(Objective { kind: obj.kind, terms, ratio: obj.ratio.unwrap_or(true), joint })
}

fn read_search(cx: &mut Checker, s: &SearchSpec, vars: &[Variable]) -> Search {
    if s.kind == SearchKind::Grid && vars.iter().any(|v| v.steps.is_none()) {
        let names: Vec<&str> = vars.iter().filter(|v| v.steps.is_none()).map(|v| v.name.as_str()).collect();
        cx.file(format!("[search] grid needs `steps` on every variable (missing on {})", names.join(", ")));
    }
    let mut whole = |key: &str, v: &Option<Spanned<toml::Value>>, min: i64, default: u64| -> u64 {
        match v {
            None => default,
            Some(s) => match s.get_ref() {
                toml::Value::Integer(i) if *i >= min => *i as u64,
                other => {
                    cx.at(s, format!("[search] {key} must be a whole number >= {min}, got {other}"));
                    default
                }
            },
        }
    };
    let seed = whole("seed", &s.seed, 0, 0);
    let budget = whole("budget", &s.budget, 1, 400) as usize;
    let population = whole("population", &s.population, 1, 40) as usize;
    let generations = whole("generations", &s.generations, 1, 30) as usize;
    let mut exclude = Vec::new();
    for ex in &s.exclude {
        let mut b = Vec::new();
        for (k, r) in ex {
            match vars.iter().position(|v| &v.name == k) {
                Some(i) if r.iter().all(|x| !x.is_nan()) => b.push((i, *r)),
                Some(_) => cx.file(format!("[search] exclude '{k}': NaN bound")),
                None => cx.file(format!("[search] exclude names no variable '{k}'")),
            }
        }
        exclude.push(b);
    }
    Search { kind: s.kind, seed, budget, population, generations, exclude }
}

/// Designs the search evaluates at most (grid: the product of the steps; GA: population x
/// generations; CMA-ES: the budget), without overflow.
fn design_count(vars: &[Variable], s: &Search) -> u128 {
    match s.kind {
        SearchKind::Grid => {
            vars.iter().map(|v| if v.upper > v.lower { v.steps.unwrap_or(1).max(1) as u128 } else { 1 }).fold(1u128, |a, b| a.saturating_mul(b))
        }
        SearchKind::Ga => (s.population as u128).saturating_mul(s.generations as u128 + 1),
        SearchKind::Cmaes => s.budget as u128,
    }
}

fn check_size(cx: &mut Checker, vars: &[Variable], s: &Search, motions: &[StudyMotion], limits: &Limits) {
    let designs = design_count(vars, s);
    let frames: u128 = motions.iter().map(|m| m.frame_count() as u128).sum();
    let size = designs.saturating_mul(frames.max(1));
    if size > limits.max_design_frames as u128 {
        cx.file(format!(
            "the study has {designs} designs x {frames} frames = {size} design-frames, more than the limit of {} (set `max_design_frames` in [study] or pass --max-design-frames to run it anyway)",
            limits.max_design_frames
        ));
    }
}

#[allow(clippy::too_many_arguments)]
fn read_motion(
    cx: &mut Checker,
    model: &Model,
    model_path: &Path,
    dir: &Path,
    m: &Spanned<MotionSpec>,
    lowpass: Option<f64>,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Option<StudyMotion> {
    let ms = m.get_ref();
    let range = ms.time_range.map(|r| (r[0], r[1]));
    if let Some((a, b)) = range {
        if !(a.is_finite() && b.is_finite() && a < b) {
            cx.at(m, format!("motion '{}': time_range [{a}, {b}] is not an ascending pair of finite times", ms.name));
            return None;
        }
    }
    let key_problems = crate::trial::check_keys(ms, m.span());
    if !key_problems.is_empty() {
        for (span, msg) in key_problems {
            cx.at_span(span, msg);
        }
        return None;
    }
    let external_loads = match &ms.external_loads {
        Some(f) => match ExternalLoads::load(&dir.join(f), model, dir) {
            Ok(el) => Some(Arc::new(el)),
            Err(e) => {
                cx.at(m, format!("motion '{}': external_loads: {e}", ms.name));
                return None;
            }
        },
        None => None,
    };
    if let Some(crate::trial::TrialSource { trial, .. }) = crate::trial::source(ms) {
        let states = match crate::trial::solve(model, model_path, dir, ms, range) {
            Ok((mapped, w)) => {
                warnings.extend(w);
                analysis_states(model, &mapped, lowpass, Path::new(trial.get_ref()))
            }
            Err((span, msg)) => {
                cx.at_span(span, msg);
                return None;
            }
        };
        return match states {
            Ok(states) => Some(StudyMotion { name: ms.name.clone(), states, time_range: range, external_loads, emg: None }),
            Err(e) => {
                cx.at(trial, format!("motion '{}': {e}", ms.name));
                None
            }
        };
    }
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
            Ok(states) => Some(StudyMotion { name: ms.name.clone(), states, time_range: range, external_loads, emg: None }),
            Err(e) => {
                cx.at(m, format!("motion '{}': {e}", ms.name));
                None
            }
        };
    }
    let Some(duration) = ms.duration_s.filter(|d| d.is_finite() && *d > 0.0) else {
        cx.at(m, format!("motion '{}': needs `file`, or a finite `duration_s` > 0 and [[motion.coordinate]] trajectories", ms.name));
        return None;
    };
    let rate = ms.rate_hz.unwrap_or(100.0);
    if !(rate.is_finite() && rate > 0.0) {
        cx.at(m, format!("motion '{}': rate_hz must be a finite number > 0, got {rate}", ms.name));
        return None;
    }
    let frames = (duration * rate).round() + 1.0;
    if frames.is_nan() || frames > limits.max_motion_frames as f64 {
        cx.at(m, format!(
            "motion '{}': duration_s = {duration} at rate_hz = {rate} is {frames} frames, more than the limit of {} (set `max_motion_frames` in [study] or pass --max-motion-frames to generate it anyway)",
            ms.name, limits.max_motion_frames
        ));
        return None;
    }
    let n = frames as usize;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let mut values: Vec<Option<Vec<f64>>> = vec![None; model.nq()];
    for c in &ms.coordinate {
        let cs = c.get_ref();
        let Some(id) = model.coord_id(cs.name.get_ref()) else {
            cx.at(&cs.name, format!("motion '{}': the model has no coordinate '{}'", ms.name, cs.name.get_ref()));
            continue;
        };
        let scale = if model.coordinates[id.idx()].motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
        let values_given = cs.constant.iter().chain(cs.min_jerk.iter().flatten()).chain(cs.cosine.iter().flatten());
        if values_given.clone().any(|v| !v.is_finite()) {
            cx.at(c, format!("motion '{}': coordinate '{}' has a value that is not a finite number", ms.name, cs.name.get_ref()));
            continue;
        }
        let col: Vec<f64> = match (&cs.constant, &cs.min_jerk, &cs.cosine) {
            (Some(v), None, None) => vec![v * scale; n],
            (None, Some(pts), None) if pts.len() >= 2 => time.iter().map(|t| min_jerk(pts, t / duration) * scale).collect(),
            (None, None, Some([a, b])) => {
                time.iter().map(|t| (a + (b - a) * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t / duration).cos())) * scale).collect()
            }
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
        Ok(states) => Some(StudyMotion { name: ms.name.clone(), states, time_range: range, external_loads, emg: None }),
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
