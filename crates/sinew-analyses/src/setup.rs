//! OpenSim tool setup files (`<InverseDynamicsTool>` and `<AnalyzeTool>` with
//! `StaticOptimization`, `JointReaction` and `MuscleAnalysis` analyses), parsed into plain
//! settings with every file path resolved as OpenSim resolves it: relative to the setup
//! file's folder (the tools change the working directory there before running).
//!
//! Everything in a setup either has a meaning here, is known to have no effect on the
//! results sinew writes (integrator settings of the AnalyzeTool, `in_degrees`, IPOPT
//! settings: sinew solves SO exactly, `input_directory`, a `<defaults>` block that no object
//! read after it depends on: [`TypeDefaults`]), or is an error naming the element and line. In
//! particular unknown elements, analysis types other than the three above, and options
//! sinew does not implement (`speeds_file`, `step_interval` other than 1 in MuscleAnalysis,
//! `use_model_force_set = false`, `forces_to_exclude` entries other than `Muscles`, body forces
//! at joints, controllers) are errors rather than silently ignored. `force_set_files` (with
//! `replace_force_set`) are read by [`sinew_model::io::osim::update_model_forces`].

use crate::setup_xml::{boolean, file_value, line_of, list, number, numbers, resolve, text, unknown};
use sinew_model::io::osim::xml::{describe, elements, err, parse_f64, XmlErr};
use sinew_model::Error;
use std::path::{Path, PathBuf};

/// A parsed setup file.
#[derive(Clone, Debug)]
pub enum ToolSetup {
    /// `<InverseDynamicsTool>`.
    InverseDynamics(InverseDynamicsSetup),
    /// `<AnalyzeTool>`.
    Analyze(AnalyzeSetup),
    /// `<ScaleTool>`.
    Scale(crate::scale::ScaleSetup),
    /// `<InverseKinematicsTool>`.
    InverseKinematics(crate::ik::InverseKinematicsSetup),
    /// `<IMUPlacer>` (OpenSense calibration).
    ImuPlacer(crate::imu::setup::ImuPlacerSetup),
    /// `<IMUInverseKinematicsTool>` (OpenSense IMU IK).
    ImuInverseKinematics(crate::imu::setup::ImuIkSetup),
    /// `<ForwardTool>` (run by `sinew_simulation`; parsed here with the other tools).
    Forward(ForwardSetup),
}

/// `<ForwardTool>` settings (OpenSim 4.6 defaults where an element is absent).
#[derive(Clone, Debug)]
pub struct ForwardSetup {
    /// The setup file.
    pub file: PathBuf,
    /// Tool name (`name` attribute): output files are `<name>_states.sto`.
    pub name: String,
    /// `model_file`, resolved.
    pub model_file: PathBuf,
    /// `results_directory`, resolved (default: the setup's folder).
    pub results_directory: PathBuf,
    /// `output_precision` (default 8).
    pub output_precision: usize,
    /// `initial_time`, s (default 0).
    pub initial_time_s: f64,
    /// `final_time`, s (default 1).
    pub final_time_s: f64,
    /// `solve_for_equilibrium_for_auxiliary_states` (default true).
    pub solve_for_equilibrium: bool,
    /// `maximum_number_of_integrator_steps` (default 20000).
    pub max_steps: usize,
    /// `maximum_integrator_step_size`, s (default 1).
    pub max_step_s: f64,
    /// `minimum_integrator_step_size`, s (default 1e-8).
    pub min_step_s: f64,
    /// `integrator_error_tolerance` (default 1e-5).
    pub accuracy: f64,
    /// `controls_file`, resolved.
    pub controls_file: Option<PathBuf>,
    /// `states_file` (initial states), resolved.
    pub states_file: Option<PathBuf>,
    /// The `<defaults>` block, if any.
    pub defaults: TypeDefaults,
    /// Elements accepted without effect, for the user.
    pub notes: Vec<String>,
    /// `force_set_files`, resolved (actuators added to the model, or replacing its forces).
    pub force_set_files: Vec<PathBuf>,
    /// `replace_force_set` (default false).
    pub replace_force_set: bool,
    /// `external_loads_file`, resolved.
    pub external_loads_file: Option<PathBuf>,
}

/// `<InverseDynamicsTool>` settings.
#[derive(Clone, Debug)]
pub struct InverseDynamicsSetup {
    /// The setup file.
    pub file: PathBuf,
    /// Tool name (`name` attribute).
    pub name: String,
    /// `model_file`, resolved.
    pub model_file: PathBuf,
    /// `results_directory`, resolved (default: the setup's folder).
    pub results_directory: PathBuf,
    /// `coordinates_file`, resolved.
    pub coordinates_file: PathBuf,
    /// `lowpass_cutoff_frequency_for_coordinates` if >= 0 (Hz).
    pub lowpass_hz: Option<f64>,
    /// `time_range`, s (default -inf..inf).
    pub time_range_s: (f64, f64),
    /// `forces_to_exclude` contains `Muscles`.
    pub exclude_muscles: bool,
    /// Where `forces_to_exclude` is (line, element), for errors found once the model is known.
    pub forces_to_exclude_at: (u32, String),
    /// `external_loads_file`, resolved.
    pub external_loads_file: Option<PathBuf>,
    /// `output_gen_force_file` (default `inverse_dynamics.sto`), a file name inside the results folder.
    pub output_gen_force_file: String,
    /// The `<defaults>` block, if any (checked against the model before it is loaded).
    pub defaults: TypeDefaults,
    /// Elements accepted but without effect, for the user.
    pub notes: Vec<String>,
}

/// Where an AnalyzeTool takes its states from.
#[derive(Clone, Debug)]
pub enum AnalyzeInput {
    /// `coordinates_file` (filtered if `lowpass_hz`, splined, speeds from the spline).
    Coordinates {
        /// The file, resolved.
        path: PathBuf,
        /// `lowpass_cutoff_frequency_for_coordinates` if >= 0 (Hz).
        lowpass_hz: Option<f64>,
    },
    /// `states_file` (values and speeds used as given; takes precedence, as in OpenSim).
    States(PathBuf),
}

/// `<AnalyzeTool>` settings.
#[derive(Clone, Debug)]
pub struct AnalyzeSetup {
    /// The setup file.
    pub file: PathBuf,
    /// Tool name (the prefix of every result file).
    pub name: String,
    /// `model_file`, resolved.
    pub model_file: PathBuf,
    /// `results_directory`, resolved.
    pub results_directory: PathBuf,
    /// `output_precision` (default 8).
    pub output_precision: usize,
    /// `initial_time`, `final_time`, s.
    pub time_range_s: (f64, f64),
    /// States input.
    pub input: AnalyzeInput,
    /// `external_loads_file`, resolved.
    pub external_loads_file: Option<PathBuf>,
    /// `force_set_files`, resolved, in order (appended to the model's forces).
    pub force_set_files: Vec<PathBuf>,
    /// `replace_force_set`: the model's whole force set (muscles included) is removed first.
    pub replace_force_set: bool,
    /// The analyses that are `on`, in file order.
    pub analyses: Vec<AnalysisSetup>,
    /// The `<defaults>` block, if any (checked against the model before it is loaded).
    pub defaults: TypeDefaults,
    /// Elements accepted but without effect, for the user.
    pub notes: Vec<String>,
}

/// One analysis of an AnalyzeTool.
#[derive(Clone, Debug)]
pub enum AnalysisSetup {
    /// `<StaticOptimization>`.
    StaticOptimization {
        /// Analysis name (file infix).
        name: String,
        /// `activation_exponent` (default 2).
        activation_exponent: f64,
        /// `use_muscle_physiology` (default true).
        use_muscle_physiology: bool,
        /// `step_interval` (default 1).
        step_interval: usize,
    },
    /// `<JointReaction>`.
    JointReaction {
        /// Analysis name.
        name: String,
        /// `forces_file`, resolved.
        forces_file: Option<PathBuf>,
        /// `joint_names` (default `ALL`).
        joint_names: Vec<String>,
        /// `apply_on_bodies` (default `child`).
        apply_on_bodies: Vec<String>,
        /// `express_in_frame` (default `ground`).
        express_in_frame: Vec<String>,
        /// `step_interval` (default 1).
        step_interval: usize,
    },
    /// `<MuscleAnalysis>`.
    MuscleAnalysis {
        /// Analysis name.
        name: String,
        /// `muscle_list` (default `all`).
        muscle_list: Vec<String>,
        /// `moment_arm_coordinate_list` (default `all`).
        coordinate_list: Vec<String>,
        /// `compute_moments` (default false: no moment arms, as in OpenSim).
        compute_moments: bool,
        /// Where `muscle_list` and `moment_arm_coordinate_list` are (line, element; the analysis
        /// element if absent), for names found wrong once the model is known.
        lists_at: [(u32, String); 2],
    },
}

impl AnalysisSetup {
    /// The analysis name.
    pub fn name(&self) -> &str {
        match self {
            AnalysisSetup::StaticOptimization { name, .. } | AnalysisSetup::JointReaction { name, .. } | AnalysisSetup::MuscleAnalysis { name, .. } => name,
        }
    }
}

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

/// A `<defaults>` block (in a setup or an ExternalLoads file). OpenSim 4.6 registers each object
/// in it as the template of its type: every object of that type read afterwards (the model, the
/// forces of the same ExternalLoads file) takes the template's value for each property it omits.
/// sinew applies no templates, so [`TypeDefaults::check`] refuses an object that omits one of
/// its template's properties; when none does, the block has no effect and is only noted.
#[derive(Clone, Debug, Default)]
pub struct TypeDefaults {
    /// The file holding the block.
    pub file: PathBuf,
    /// Line of the `<defaults>` element (0: no block).
    pub line: u32,
    /// Per template: type name, the properties it sets (child element name, trimmed text of
    /// simple values), its line.
    pub templates: Vec<DefaultsTemplate>,
}

/// One `<defaults>` template: (type name, the (property, value) pairs it sets, its line).
pub type DefaultsTemplate = (String, Vec<(String, String)>, u32);

/// Template properties that change nothing in OpenSim 4.6 when an object omits them (checked
/// against its class defaults): `isDisabled` false is the default `appliesForce`; the
/// Thelen2003Muscle has no `Vmax`, `Vmax0` or `damping` (ignored) and defaults to controls
/// 0.01..1. `None`: any value.
const NO_EFFECT: &[(&str, &str, Option<f64>)] = &[
    ("*", "isDisabled", Some(0.0)),
    ("Thelen2003Muscle", "Vmax", None),
    ("Thelen2003Muscle", "Vmax0", None),
    ("Thelen2003Muscle", "damping", None),
    ("Thelen2003Muscle", "min_control", Some(0.01)),
    ("Thelen2003Muscle", "max_control", Some(1.0)),
];

fn no_effect(ty: &str, prop: &str, value: &str) -> bool {
    let v = match value.to_ascii_lowercase().as_str() {
        "false" => Some(0.0),
        "true" => Some(1.0),
        t => parse_f64(t),
    };
    NO_EFFECT.iter().any(|(t, p, want)| (*t == "*" || *t == ty) && *p == prop && want.is_none_or(|w| v == Some(w)))
}

impl TypeDefaults {
    /// Reads a `<defaults>` element of `file`.
    pub fn parse(node: Node, file: &Path) -> TypeDefaults {
        let templates = elements(node)
            .map(|t| (t.tag_name().name().to_string(), elements(t).map(|p| (p.tag_name().name().to_string(), text(p).to_string())).collect(), line_of(t)))
            .collect();
        TypeDefaults { file: file.to_path_buf(), line: line_of(node), templates }
    }

    /// The one-line note for the user (`None` without a block).
    pub fn note(&self) -> Option<String> {
        (self.line > 0).then(|| {
            let types: Vec<&str> = self.templates.iter().map(|t| t.0.as_str()).collect();
            format!(
                "{}:{}: <defaults> ({}) has no effect here: no object read after it lacks a property its template would change",
                self.file.display(),
                self.line,
                if types.is_empty() { "empty".to_string() } else { types.join(", ") }
            )
        })
    }

    /// Errors at the first element of `doc` whose type has a template here and that omits one
    /// of the template's properties (OpenSim would fill it from the template), except the
    /// property values known to change nothing (`NO_EFFECT`).
    pub fn check(&self, doc: &roxmltree::Document) -> Result<(), XmlErr> {
        if self.templates.is_empty() {
            return Ok(());
        }
        for e in doc.descendants().filter(|e| e.is_element()) {
            // Templates inside a `<defaults>` block of the checked file itself are not objects.
            if e.ancestors().any(|a| a.tag_name().name() == "defaults") {
                continue;
            }
            for (ty, props, line) in &self.templates {
                if e.tag_name().name() != ty {
                    continue;
                }
                if let Some((p, _)) = props.iter().find(|(p, v)| !no_effect(ty, p, v) && elements(e).all(|c| c.tag_name().name() != p.as_str())) {
                    return Err(err(
                        e,
                        format!(
                            "this {ty} omits <{p}>, which the <defaults> template at {}:{line} sets: OpenSim 4.6 would take that value, sinew applies no templates; give <{p}> in the element",
                            self.file.display()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// [`TypeDefaults::check`] on an XML file (e.g. the model, before it is loaded).
    pub fn check_file(&self, path: &Path) -> Result<(), Error> {
        if self.templates.is_empty() {
            return Ok(());
        }
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        // Read as the model loader reads it: scoped (`::`) tag names, bounded nesting depth.
        let text = sinew_model::io::osim::xml::legalize_tag_names(&text);
        let doc = sinew_model::io::osim::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
        self.check(&doc).map_err(|e| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message })
    }
}

/// Elements both tools accept with the same meaning; `true` if `c` was one of them.
fn common_element(c: Node, path: &Path, defaults: &mut TypeDefaults, notes: &mut Vec<String>) -> bool {
    match c.tag_name().name() {
        "input_directory" => {
            notes.push(format!(
                "{}:{}: <input_directory> is ignored, as OpenSim 4.6 ignores it (files are found relative to the setup's folder)",
                path.display(),
                line_of(c)
            ));
            true
        }
        "defaults" => {
            *defaults = TypeDefaults::parse(c, path);
            true
        }
        _ => false,
    }
}

impl ToolSetup {
    /// Reads a setup file.
    pub fn read(path: &Path) -> Result<ToolSetup, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Self::parse(&text, path)
    }

    /// Parses setup text; `path` locates relative files and names errors.
    pub fn parse(text: &str, path: &Path) -> Result<ToolSetup, Error> {
        let doc = sinew_model::io::osim::xml::parse_document(text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
        parse_doc(&doc, path, &dir).map_err(|e| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message })
    }
}

fn parse_doc(doc: &roxmltree::Document, path: &Path, dir: &Path) -> Result<ToolSetup, XmlErr> {
    let root = doc.root_element();
    let tool = if root.tag_name().name() == "OpenSimDocument" {
        let tools: Vec<Node> = elements(root).collect();
        match tools.as_slice() {
            [t] => *t,
            [] => return Err(err(root, "no tool element inside <OpenSimDocument>")),
            [_, t, ..] => return Err(err(*t, "more than one tool in one setup file")),
        }
    } else {
        root
    };
    match tool.tag_name().name() {
        "InverseDynamicsTool" => parse_id(tool, path, dir).map(ToolSetup::InverseDynamics),
        "AnalyzeTool" => parse_analyze(tool, path, dir).map(ToolSetup::Analyze),
        "ScaleTool" => crate::scale::ScaleSetup::parse_tool(tool, path, dir).map(ToolSetup::Scale),
        "InverseKinematicsTool" => crate::ik::setup::parse_inverse_kinematics(tool, path, dir).map(ToolSetup::InverseKinematics),
        "IMUPlacer" => crate::imu::setup::parse_placer(tool, path, dir).map(ToolSetup::ImuPlacer),
        "IMUInverseKinematicsTool" => crate::imu::setup::parse_ik(tool, path, dir).map(ToolSetup::ImuInverseKinematics),
        "ForwardTool" => parse_forward(tool, path, dir).map(ToolSetup::Forward),
        other => Err(err(
            tool,
            format!(
                "<{other}> is not a tool sinew runs (supported: InverseDynamicsTool, AnalyzeTool, InverseKinematicsTool, IMUPlacer, IMUInverseKinematicsTool, ScaleTool, ForwardTool)"
            ),
        )),
    }
}

fn parse_forward(tool: Node, path: &Path, dir: &Path) -> Result<ForwardSetup, XmlErr> {
    let mut s = ForwardSetup {
        file: path.to_path_buf(),
        name: tool.attribute("name").unwrap_or("").to_string(),
        model_file: PathBuf::new(),
        results_directory: dir.to_path_buf(),
        output_precision: 8,
        initial_time_s: 0.0,
        final_time_s: 1.0,
        solve_for_equilibrium: true,
        max_steps: 20000,
        max_step_s: 1.0,
        min_step_s: 1e-8,
        accuracy: 1e-5,
        controls_file: None,
        states_file: None,
        defaults: TypeDefaults::default(),
        notes: Vec::new(),
        force_set_files: Vec::new(),
        replace_force_set: false,
        external_loads_file: None,
    };
    let mut setup_controls = None;
    let (mut model, mut model_at) = (None, tool);
    let positive = |c: Node| -> Result<f64, XmlErr> {
        let v = number(c)?;
        if !(v > 0.0 && v.is_finite()) {
            return Err(err(c, format!("must be positive, got {v}")));
        }
        Ok(v)
    };
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => (model, model_at) = (file_value(c), c),
            "results_directory" => s.results_directory = file_value(c).map_or_else(|| dir.to_path_buf(), |v| resolve(dir, &v)),
            "output_precision" => s.output_precision = number(c)?.clamp(1.0, 20.0) as usize,
            "initial_time" => s.initial_time_s = number(c)?,
            "final_time" => s.final_time_s = number(c)?,
            "solve_for_equilibrium_for_auxiliary_states" => s.solve_for_equilibrium = boolean(c)?,
            "maximum_number_of_integrator_steps" => s.max_steps = positive(c)? as usize,
            "maximum_integrator_step_size" => s.max_step_s = positive(c)?,
            "minimum_integrator_step_size" => s.min_step_s = positive(c)?,
            "integrator_error_tolerance" => s.accuracy = positive(c)?,
            "controls_file" => s.controls_file = file_value(c).map(|v| resolve(dir, &v)),
            "states_file" => s.states_file = file_value(c).map(|v| resolve(dir, &v)),
            "replace_force_set" => s.replace_force_set = boolean(c)?,
            "force_set_files" => s.force_set_files = list(c).iter().map(|v| resolve(dir, v)).collect(),
            "external_loads_file" => s.external_loads_file = file_value(c).map(|v| resolve(dir, &v)),
            "speeds_file" => {
                if file_value(c).is_some() && !list(c).is_empty() {
                    return Err(err(c, format!("<{}> is not supported by sinew's ForwardTool yet", c.tag_name().name())));
                }
            }
            "use_specified_dt" => {
                if boolean(c)? {
                    return Err(err(c, "use_specified_dt = true (steps at the controls' times) is not supported"));
                }
            }
            "AnalysisSet" => {
                if c.descendants().any(|n| n.has_tag_name("on") && text(n).eq_ignore_ascii_case("true")) {
                    s.notes.push(format!("{}:{}: the AnalysisSet's analyses are not run (only <name>_states.sto is written)", path.display(), line_of(c)));
                }
            }
            "ControllerSet" => {
                // Pre-4.0 setups: a ControlSetController with its controls_file (used when the
                // tool has none), a disabled CorrectionController; other controllers are refused.
                for obj in c.children().filter(|n| n.has_tag_name("objects")).flat_map(elements) {
                    let disabled = elements(obj).find(|n| n.has_tag_name("isDisabled")).map(boolean).transpose()?.unwrap_or(false)
                        || elements(obj).find(|n| n.has_tag_name("enabled")).map(boolean).transpose()?.map(|e| !e).unwrap_or(false);
                    match obj.tag_name().name() {
                        _ if disabled => {}
                        "ControlSetController" => {
                            setup_controls = elements(obj).find(|n| n.has_tag_name("controls_file")).and_then(file_value).map(|v| resolve(dir, &v));
                        }
                        other => {
                            return Err(err(obj, format!("<{other}> in the setup is not supported (a ControlSetController with a controls_file, the model's PrescribedControllers and controls_file are)")))
                        }
                    }
                }
            }
            _ if common_element(c, path, &mut s.defaults, &mut s.notes) => {}
            _ => return Err(unknown(c, "ForwardTool")),
        }
    }
    if s.controls_file.is_none() {
        s.controls_file = setup_controls;
    }
    let no_model = "no model_file given (OpenSim 4.6 cannot run this setup outside the GUI either, whose current model fills it in): name the model file";
    s.model_file = resolve(dir, &model.ok_or_else(|| err(model_at, no_model))?);
    if !(s.final_time_s > s.initial_time_s) {
        return Err(err(tool, format!("final_time {} is not after initial_time {}", s.final_time_s, s.initial_time_s)));
    }
    if s.min_step_s > s.max_step_s {
        return Err(err(tool, format!("minimum_integrator_step_size {} exceeds maximum_integrator_step_size {}", s.min_step_s, s.max_step_s)));
    }
    Ok(s)
}

fn parse_id(tool: Node, path: &Path, dir: &Path) -> Result<InverseDynamicsSetup, XmlErr> {
    let mut s = InverseDynamicsSetup {
        file: path.to_path_buf(),
        name: tool.attribute("name").unwrap_or("").to_string(),
        model_file: PathBuf::new(),
        results_directory: dir.to_path_buf(),
        coordinates_file: PathBuf::new(),
        lowpass_hz: None,
        time_range_s: (f64::NEG_INFINITY, f64::INFINITY),
        exclude_muscles: false,
        forces_to_exclude_at: (line_of(tool), describe(tool)),
        external_loads_file: None,
        output_gen_force_file: "inverse_dynamics.sto".into(),
        defaults: TypeDefaults::default(),
        notes: Vec::new(),
    };
    let (mut model, mut coords, mut model_at) = (None, None, tool);
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => (model, model_at) = (file_value(c), c),
            "results_directory" => s.results_directory = file_value(c).map_or_else(|| dir.to_path_buf(), |v| resolve(dir, &v)),
            "coordinates_file" => coords = file_value(c),
            "lowpass_cutoff_frequency_for_coordinates" => {
                let f = number(c)?;
                s.lowpass_hz = (f >= 0.0).then_some(f);
            }
            "time_range" => {
                let v = numbers(c, 2)?;
                if v[0].partial_cmp(&v[1]) == Some(std::cmp::Ordering::Greater) || v.iter().any(|x| x.is_nan()) {
                    return Err(err(c, format!("time_range start {} is after its end {}", v[0], v[1])));
                }
                s.time_range_s = (v[0], v[1]);
            }
            "forces_to_exclude" => {
                s.forces_to_exclude_at = (line_of(c), describe(c));
                for f in list(c) {
                    // Muscles are actuators; the other actuators apply nothing in OpenSim's ID
                    // (no controller: zero controls), and sinew's applies none.
                    if f.eq_ignore_ascii_case("muscles") || f.eq_ignore_ascii_case("actuators") {
                        s.exclude_muscles = true;
                    } else {
                        return Err(err(
                            c,
                            format!("forces_to_exclude entry '{f}' is not supported: sinew's inverse dynamics can only exclude 'Muscles' or 'Actuators'"),
                        ));
                    }
                }
            }
            "external_loads_file" => s.external_loads_file = file_value(c).map(|v| resolve(dir, &v)),
            "output_gen_force_file" => {
                if let Some(v) = file_value(c) {
                    s.output_gen_force_file = v;
                }
            }
            "joints_to_report_body_forces" => {
                if !list(c).is_empty() {
                    return Err(err(c, "joints_to_report_body_forces is not supported (equivalent body forces at joints are not computed)"));
                }
            }
            "output_body_forces_file" => {}
            "coordinates_in_degrees" => s.notes.push(format!(
                "{}:{}: <coordinates_in_degrees> is ignored, as OpenSim 4 ignores it (the file's inDegrees header decides)",
                path.display(),
                line_of(c)
            )),
            "output_precision" => s.notes.push(format!(
                "{}:{}: <output_precision> is ignored, as OpenSim 4.6's InverseDynamicsTool has no such property (it writes 8 decimals)",
                path.display(),
                line_of(c)
            )),
            _ if common_element(c, path, &mut s.defaults, &mut s.notes) => {}
            _ => return Err(unknown(c, "InverseDynamicsTool")),
        }
    }
    let no_model = "no model_file given (OpenSim 4.6 cannot run this setup outside the GUI either, whose current model fills it in): name the model file";
    s.model_file = resolve(dir, &model.ok_or_else(|| err(model_at, no_model))?);
    s.coordinates_file = resolve(dir, &coords.ok_or_else(|| err(tool, "no coordinates_file given"))?);
    Ok(s)
}

fn parse_analyze(tool: Node, path: &Path, dir: &Path) -> Result<AnalyzeSetup, XmlErr> {
    let mut s = AnalyzeSetup {
        file: path.to_path_buf(),
        name: tool.attribute("name").unwrap_or("").to_string(),
        model_file: PathBuf::new(),
        results_directory: dir.to_path_buf(),
        output_precision: 8,
        time_range_s: (0.0, 1.0),
        input: AnalyzeInput::States(PathBuf::new()),
        external_loads_file: None,
        force_set_files: Vec::new(),
        replace_force_set: false,
        analyses: Vec::new(),
        defaults: TypeDefaults::default(),
        notes: Vec::new(),
    };
    let (mut model, mut coords, mut states, mut lowpass) = (None, None, None, None);
    let note = |c: Node, why: &str| format!("{}:{}: <{}> is ignored: {why}", path.display(), line_of(c), c.tag_name().name());
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => model = file_value(c),
            "results_directory" => s.results_directory = file_value(c).map_or_else(|| dir.to_path_buf(), |v| resolve(dir, &v)),
            "output_precision" => {
                let p = number(c)?;
                if !((0.0..=30.0).contains(&p) && p.fract() == 0.0) {
                    return Err(err(c, format!("output_precision must be an integer from 0 to 30, is {p}")));
                }
                s.output_precision = p as usize;
            }
            "initial_time" => s.time_range_s.0 = number(c)?,
            "final_time" => s.time_range_s.1 = number(c)?,
            "coordinates_file" => coords = file_value(c),
            "states_file" => states = file_value(c),
            "speeds_file" => {
                if file_value(c).is_some() {
                    return Err(err(c, "speeds_file is not supported: give the speeds in a states_file, or let them be computed from the coordinates"));
                }
            }
            "lowpass_cutoff_frequency_for_coordinates" => lowpass = Some(number(c)?),
            "external_loads_file" => s.external_loads_file = file_value(c).map(|v| resolve(dir, &v)),
            "replace_force_set" => s.replace_force_set = boolean(c)?,
            "force_set_files" => s.force_set_files = list(c).iter().map(|v| resolve(dir, v)).collect(),
            "solve_for_equilibrium_for_auxiliary_states" => {
                if boolean(c)? {
                    s.notes.push(note(c, "muscle states do not enter the results sinew writes (SO forces, reactions on given forces, path kinematics)"));
                }
            }
            "maximum_number_of_integrator_steps" | "maximum_integrator_step_size" | "minimum_integrator_step_size" | "integrator_error_tolerance" => {}
            "ControllerSet" => {
                let objs = elements(c).find(|o| o.tag_name().name() == "objects");
                if let Some(o) = objs.and_then(|o| elements(o).next()) {
                    return Err(err(o, "controllers are not supported"));
                }
            }
            "AnalysisSet" => {
                for part in elements(c) {
                    match part.tag_name().name() {
                        "objects" => {
                            for a in elements(part) {
                                if let Some(a) = parse_analysis(a, dir)? {
                                    s.analyses.push(a);
                                }
                            }
                        }
                        "groups" => {}
                        _ => return Err(unknown(part, "AnalysisSet")),
                    }
                }
            }
            "external_loads_model_kinematics_file" | "lowpass_cutoff_frequency_for_load_kinematics" => {
                if c.tag_name().name() == "external_loads_model_kinematics_file" && file_value(c).is_some() {
                    return Err(err(c, "external_loads_model_kinematics_file is not supported (OpenSim 4 ignores it too; remove it)"));
                }
            }
            _ if common_element(c, path, &mut s.defaults, &mut s.notes) => {}
            _ => return Err(unknown(c, "AnalyzeTool")),
        }
    }
    s.model_file = resolve(dir, &model.ok_or_else(|| err(tool, "no model_file given"))?);
    s.input = match (states, coords) {
        (Some(st), _) => AnalyzeInput::States(resolve(dir, &st)),
        (None, Some(c)) => AnalyzeInput::Coordinates { path: resolve(dir, &c), lowpass_hz: lowpass.filter(|f| *f >= 0.0) },
        (None, None) => return Err(err(tool, "either a states_file or a coordinates_file must be given")),
    };
    if s.time_range_s.0.is_nan() || s.time_range_s.1.is_nan() || s.time_range_s.0 > s.time_range_s.1 {
        return Err(err(tool, format!("initial_time {} is after final_time {}", s.time_range_s.0, s.time_range_s.1)));
    }
    if s.analyses.is_empty() {
        return Err(err(tool, "no analysis is on"));
    }
    Ok(s)
}

/// Parses one analysis; `None` if it is off.
fn parse_analysis(a: Node, dir: &Path) -> Result<Option<AnalysisSetup>, XmlErr> {
    let kind = a.tag_name().name();
    if kind == "InverseDynamics" {
        return Err(err(a, "the InverseDynamics analysis is not supported: use an InverseDynamicsTool setup (OpenSim 4.6 cannot run this analysis either: unregistered type, and a crash once registered)"));
    }
    if !matches!(kind, "StaticOptimization" | "JointReaction" | "MuscleAnalysis") {
        return Err(err(a, format!("analysis type {kind} is not supported (supported: StaticOptimization, JointReaction, MuscleAnalysis)")));
    }
    let name = a.attribute("name").unwrap_or(kind).to_string();
    let mut on = true;
    let mut exponent = 2.0;
    let (mut physiology, mut step_interval) = (true, 1usize);
    let (mut forces_file, mut joints, mut on_bodies, mut frames) = (None, vec!["ALL".to_string()], vec!["child".to_string()], vec!["ground".to_string()]);
    let (mut muscles, mut coords, mut moments) = (vec!["all".to_string()], vec!["all".to_string()], false);
    let mut lists_at = [(line_of(a), describe(a)), (line_of(a), describe(a))];
    for c in elements(a) {
        match (kind, c.tag_name().name()) {
            (_, "on") => on = boolean(c)?,
            (_, "start_time") | (_, "end_time") | (_, "in_degrees") => {}
            (_, "step_interval") => {
                let v = number(c)?;
                if !(v >= 1.0 && v.fract() == 0.0 && v < 1e9) {
                    return Err(err(c, format!("step_interval must be a positive integer, is {v}")));
                }
                if kind == "MuscleAnalysis" && v != 1.0 {
                    return Err(err(c, format!("step_interval {v} is not supported in MuscleAnalysis (only 1: every frame)")));
                }
                step_interval = v as usize;
            }
            ("StaticOptimization", "use_model_force_set") => {
                if !boolean(c)? {
                    return Err(err(c, "use_model_force_set = false is not supported (use the CLI's --reserves auto for coordinate actuators)"));
                }
            }
            ("StaticOptimization", "use_muscle_physiology") => physiology = boolean(c)?,
            ("StaticOptimization", "activation_exponent") => {
                exponent = number(c)?;
                if !(exponent >= 1.0 && exponent.is_finite()) {
                    return Err(err(c, format!("activation_exponent must be >= 1, is {exponent}")));
                }
            }
            // IPOPT settings: sinew solves each frame's convex program exactly.
            ("StaticOptimization", "optimizer_convergence_criterion") | ("StaticOptimization", "optimizer_max_iterations") => {}
            ("JointReaction", "forces_file") => forces_file = file_value(c).map(|v| resolve(dir, &v)),
            ("JointReaction", "joint_names") => joints = list(c),
            ("JointReaction", "apply_on_bodies") => on_bodies = list(c),
            ("JointReaction", "express_in_frame") => frames = list(c),
            ("MuscleAnalysis", "muscle_list") => (muscles, lists_at[0]) = (list(c), (line_of(c), describe(c))),
            ("MuscleAnalysis", "moment_arm_coordinate_list") => (coords, lists_at[1]) = (list(c), (line_of(c), describe(c))),
            ("MuscleAnalysis", "compute_moments") => moments = boolean(c)?,
            _ => return Err(unknown(c, kind)),
        }
    }
    if !on {
        return Ok(None);
    }
    Ok(Some(match kind {
        "StaticOptimization" => AnalysisSetup::StaticOptimization { name, activation_exponent: exponent, use_muscle_physiology: physiology, step_interval },
        "JointReaction" => {
            AnalysisSetup::JointReaction { name, forces_file, joint_names: joints, apply_on_bodies: on_bodies, express_in_frame: frames, step_interval }
        }
        _ => AnalysisSetup::MuscleAnalysis { name, muscle_list: muscles, coordinate_list: coords, compute_moments: moments, lists_at },
    }))
}

/// The path OpenSim's `Storage::printResult` writes for a result named `name` in `dir`:
/// `dir/name.sto`, except that a name containing a `.` keeps what follows the last dot as its
/// "extension" and gets no `.sto` (OpenSim quirk, primer Q7).
pub fn result_path(dir: &Path, name: &str) -> PathBuf {
    let file = Path::new(name).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| name.to_string());
    if file.contains('.') {
        dir.join(file)
    } else {
        dir.join(format!("{file}.sto"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_paths_and_rejects_unsupported_options() {
        let p = Path::new("cases/run/setup.xml");
        let id = r#"<OpenSimDocument Version="40000"><InverseDynamicsTool name="x">
            <model_file> m.osim </model_file><results_directory>out</results_directory>
            <coordinates_file>../q.mot</coordinates_file><time_range>0 1</time_range>
            <forces_to_exclude>Muscles</forces_to_exclude><lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
            <output_gen_force_file>x_id</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>"#;
        let ToolSetup::InverseDynamics(s) = ToolSetup::parse(id, p).unwrap() else { panic!() };
        assert_eq!(s.model_file, Path::new("cases/run/m.osim"));
        assert_eq!(s.coordinates_file, Path::new("cases/run/../q.mot"));
        assert_eq!(s.results_directory, Path::new("cases/run/out"));
        assert_eq!(s.lowpass_hz, Some(6.0));
        assert!(s.exclude_muscles);
        assert_eq!(result_path(&s.results_directory, &s.output_gen_force_file), Path::new("cases/run/out/x_id.sto"));
        assert_eq!(result_path(Path::new("d"), "run_0.4_StaticOptimization_activation"), Path::new("d/run_0.4_StaticOptimization_activation"));
        let ToolSetup::InverseDynamics(a) = ToolSetup::parse(&id.replace("<forces_to_exclude>Muscles", "<forces_to_exclude>Actuators"), p).unwrap() else {
            panic!()
        };
        assert!(a.exclude_muscles);
        let bad = id.replace("<forces_to_exclude>Muscles", "<forces_to_exclude>knee_spring");
        let e = ToolSetup::parse(&bad, p).unwrap_err().to_string();
        assert!(e.contains("setup.xml:4:") && e.contains("'knee_spring'"), "{e}");
        let bad = id.replace("<time_range>0 1</time_range>", "<time_range>0 1</time_range>\n<use_fancy_mode>true</use_fancy_mode>");
        let e = ToolSetup::parse(&bad, p).unwrap_err().to_string();
        assert!(e.contains("setup.xml:4:") && e.contains("use_fancy_mode"), "{e}");
        let an = r#"<OpenSimDocument Version="40000"><AnalyzeTool name="a"><model_file>m.osim</model_file>
            <coordinates_file>q.mot</coordinates_file><AnalysisSet><objects>
            <Kinematics name="k"><on>true</on></Kinematics></objects></AnalysisSet></AnalyzeTool></OpenSimDocument>"#;
        let e = ToolSetup::parse(an, p).unwrap_err().to_string();
        assert!(e.contains(":3:") && e.contains("Kinematics"), "{e}");
    }

    #[test]
    fn input_directory_and_defaults_are_accepted_and_defaults_checked() {
        let p = Path::new("run/setup.xml");
        let id = r#"<OpenSimDocument Version="20302"><InverseDynamicsTool name="x">
            <input_directory> </input_directory><output_precision>4</output_precision>
            <defaults><CoordinateActuator name="default"><optimal_force>300</optimal_force></CoordinateActuator></defaults>
            <model_file>m.osim</model_file><coordinates_file>q.mot</coordinates_file></InverseDynamicsTool></OpenSimDocument>"#;
        let ToolSetup::InverseDynamics(s) = ToolSetup::parse(id, p).unwrap() else { panic!() };
        assert_eq!(s.notes.len(), 2, "{:?}", s.notes);
        assert!(s.notes[0].contains("setup.xml:2: <input_directory>") && s.notes[1].contains("<output_precision>"), "{:?}", s.notes);
        assert_eq!(s.defaults.templates, vec![("CoordinateActuator".to_string(), vec![("optimal_force".to_string(), "300".to_string())], 3)]);
        assert!(s.defaults.note().unwrap().contains("setup.xml:3: <defaults> (CoordinateActuator)"));
        // A model whose actuator gives the property: no effect. One that omits it: an error at its line.
        let ok = roxmltree::Document::parse("<Model>\n<CoordinateActuator name=\"a\"><optimal_force>1</optimal_force></CoordinateActuator></Model>").unwrap();
        s.defaults.check(&ok).unwrap();
        let bad = roxmltree::Document::parse(
            "<Model>\n<PointActuator name=\"p\"/>\n<CoordinateActuator name=\"hip\"><coordinate>q</coordinate></CoordinateActuator></Model>",
        )
        .unwrap();
        let e = s.defaults.check(&bad).unwrap_err();
        assert_eq!((e.line, e.element.as_str()), (3, "<CoordinateActuator name=\"hip\">"));
        assert!(e.message.contains("omits <optimal_force>") && e.message.contains("setup.xml:3"), "{}", e.message);
        // Template values known to change nothing are not required (gait2392's setups carry them).
        let mut thelen = s.defaults.clone();
        let props = [("isDisabled", "false"), ("Vmax", "10"), ("min_control", "0.01000000"), ("max_control", "1")];
        thelen.templates = vec![("Thelen2003Muscle".into(), props.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect(), 3)];
        let model =
            roxmltree::Document::parse("<Model><Thelen2003Muscle name=\"m\"><max_isometric_force>1</max_isometric_force></Thelen2003Muscle></Model>").unwrap();
        thelen.check(&model).unwrap();
        thelen.templates[0].1[2].1 = "0.2".into();
        assert!(thelen.check(&model).unwrap_err().message.contains("omits <min_control>"));
        // The AnalyzeTool takes the same elements.
        let an = r#"<OpenSimDocument Version="20302"><AnalyzeTool name="a"><defaults/><input_directory>x</input_directory><model_file>m.osim</model_file>
            <coordinates_file>q.mot</coordinates_file><AnalysisSet><objects>
            <MuscleAnalysis name="ma"><on>true</on></MuscleAnalysis></objects></AnalysisSet></AnalyzeTool></OpenSimDocument>"#;
        let ToolSetup::Analyze(a) = ToolSetup::parse(an, p).unwrap() else { panic!() };
        assert!(a.notes[0].contains("<input_directory>") && a.defaults.note().unwrap().contains("(empty)"), "{:?}", a.notes);
        // An empty model_file is named with its line.
        let e = ToolSetup::parse(&id.replace("<model_file>m.osim</model_file>", "\n<model_file />"), p).unwrap_err().to_string();
        assert!(e.contains("setup.xml:5:") && e.contains("<model_file>") && e.contains("no model_file"), "{e}");
    }

    #[test]
    fn reads_force_sets_loads_and_so_jr_options() {
        let p = Path::new("cases/run/setup.xml");
        let an = r#"<OpenSimDocument Version="40000"><AnalyzeTool name="a"><model_file>m.osim</model_file>
            <replace_force_set>true</replace_force_set><force_set_files> r1.xml ../r2.xml </force_set_files>
            <external_loads_file>grf.xml</external_loads_file><coordinates_file>q.mot</coordinates_file><AnalysisSet><objects>
            <StaticOptimization name="so"><step_interval>10</step_interval><use_muscle_physiology>false</use_muscle_physiology></StaticOptimization>
            <JointReaction name="jr"><step_interval>5</step_interval></JointReaction>
            </objects></AnalysisSet></AnalyzeTool></OpenSimDocument>"#;
        let ToolSetup::Analyze(s) = ToolSetup::parse(an, p).unwrap() else { panic!() };
        assert!(s.replace_force_set);
        assert_eq!(s.force_set_files, vec![PathBuf::from("cases/run/r1.xml"), PathBuf::from("cases/run/../r2.xml")]);
        assert_eq!(s.external_loads_file, Some(PathBuf::from("cases/run/grf.xml")));
        assert!(matches!(s.analyses[0], AnalysisSetup::StaticOptimization { use_muscle_physiology: false, step_interval: 10, .. }));
        assert!(matches!(s.analyses[1], AnalysisSetup::JointReaction { step_interval: 5, .. }));
        let bad = an.replace("<step_interval>10</step_interval>", "<step_interval>0</step_interval>");
        let e = ToolSetup::parse(&bad, p).unwrap_err().to_string();
        assert!(e.contains("setup.xml:4:") && e.contains("positive integer"), "{e}");
    }

    #[test]
    fn forward_tool_setup_and_its_empty_model_file() {
        let p = Path::new("/data/setup.xml");
        // The shipped Models/BouncingBlock/run_forward_bouncingBlock.xml leaves <model_file/>
        // empty (the GUI fills it in); OpenSim 4.6 cannot run it either.
        let shipped = r#"<OpenSimDocument Version="30000"><ForwardTool name="bouncing_block"><model_file/>
            <replace_force_set>false</replace_force_set><force_set_files/><results_directory>./Results</results_directory>
            <output_precision>8</output_precision><initial_time>0</initial_time><final_time>2</final_time>
            <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
            <maximum_number_of_integrator_steps>20000</maximum_number_of_integrator_steps>
            <maximum_integrator_step_size>1</maximum_integrator_step_size><minimum_integrator_step_size>1e-008</minimum_integrator_step_size>
            <integrator_error_tolerance>1e-005</integrator_error_tolerance><AnalysisSet name="Analyses"><objects/><groups/></AnalysisSet>
            <ControllerSet name="Controllers"><objects/><groups/></ControllerSet><external_loads_file/><states_file/>
            <use_specified_dt>false</use_specified_dt></ForwardTool></OpenSimDocument>"#;
        let e = ToolSetup::parse(shipped, p).unwrap_err().to_string();
        assert!(e.contains("setup.xml:1") && e.contains("<model_file") && e.contains("no model_file given"), "{e}");
        let named = shipped.replace("<model_file/>", "<model_file>bouncing_block.osim</model_file>");
        match ToolSetup::parse(&named, p).unwrap() {
            ToolSetup::Forward(f) => {
                assert_eq!(f.model_file, Path::new("/data/bouncing_block.osim"));
                assert_eq!(f.results_directory, Path::new("/data/./Results"));
                assert_eq!((f.initial_time_s, f.final_time_s, f.accuracy, f.min_step_s, f.max_steps), (0.0, 2.0, 1e-5, 1e-8, 20000));
                assert!(!f.solve_for_equilibrium && f.states_file.is_none() && f.controls_file.is_none());
            }
            _ => panic!("not a ForwardTool"),
        }
        let bad = named.replace("<final_time>2</final_time>", "<final_time>0</final_time>");
        assert!(ToolSetup::parse(&bad, p).unwrap_err().to_string().contains("final_time 0 is not after initial_time 0"));
        let bad = named.replace("<use_specified_dt>false", "<use_specified_dt>true");
        assert!(ToolSetup::parse(&bad, p).unwrap_err().to_string().contains("use_specified_dt"));
    }
}
