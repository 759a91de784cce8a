//! Actuator controls: constants, functions of time (OpenSim's `PrescribedController`) and
//! tables (a controls `.sto`, or OpenSim's `ControlSet` `.xml` of `ControlLinear` nodes),
//! linearly interpolated between nodes and held constant outside them, as OpenSim's
//! `ControlLinear` does without steps.
//!
//! Controls are indexed like [`crate::Simulator::actuator_names`]; an actuator without a
//! source has control 0 (OpenSim's value with no controller).

use crate::error::SimError;
use sinew_model::io::osim::functions::parse_function;
use sinew_model::io::osim::xml::legalize_tag_names;
use sinew_model::io::table::Table;
use sinew_model::math::function::Function;
use std::path::Path;
use std::sync::Arc;

/// What a feedback law sees at one derivative evaluation.
#[derive(Clone, Copy, Debug)]
pub struct FeedbackInputs<'a> {
    /// Time, s.
    pub time_s: f64,
    /// Coordinates (rad or m).
    pub q: &'a [f64],
    /// Speeds (rad/s or m/s).
    pub u: &'a [f64],
    /// Lengthening speed of each actuator's path, m/s (NaN for actuators without a path).
    pub lengthening_speed_mps: &'a [f64],
}

/// A feedback control law: adds its controls (indexed like the simulator's actuators) to
/// those of the open-loop sources, as OpenSim's controllers add theirs.
pub trait Feedback: Send + Sync + std::fmt::Debug {
    /// Adds this law's controls at the inputs `x` into `controls`.
    fn add_controls(&self, x: &FeedbackInputs, controls: &mut [f64]);
}

/// OpenSim's `ToyReflexController`: each muscle's control gets
/// `gain * max(0, L-dot) / (l_o v_max)` (stretch-velocity reflex).
#[derive(Clone, Debug)]
pub struct ToyReflex {
    /// Actuator indices.
    pub actuators: Vec<usize>,
    /// `gain`.
    pub gain: f64,
    /// Each actuator's maximum fibre speed `l_o v_max`, m/s.
    pub max_speed_mps: Vec<f64>,
}

impl Feedback for ToyReflex {
    fn add_controls(&self, x: &FeedbackInputs, controls: &mut [f64]) {
        for (&a, &vmax) in self.actuators.iter().zip(&self.max_speed_mps) {
            let v = x.lengthening_speed_mps[a];
            controls[a] += 0.5 * self.gain * (v.abs() + v) / vmax;
        }
    }
}

/// A PD law on one coordinate driving one actuator:
/// `control += kp (target - q) - kd u`.
#[derive(Clone, Debug)]
pub struct CoordinatePd {
    /// Actuator index.
    pub actuator: usize,
    /// Coordinate index.
    pub coordinate: usize,
    /// Target value (rad or m).
    pub target: f64,
    /// Proportional gain (control per rad or m).
    pub kp: f64,
    /// Derivative gain (control per rad/s or m/s).
    pub kd: f64,
}

impl Feedback for CoordinatePd {
    fn add_controls(&self, x: &FeedbackInputs, controls: &mut [f64]) {
        controls[self.actuator] += self.kp * (self.target - x.q[self.coordinate]) - self.kd * x.u[self.coordinate];
    }
}

/// Where one actuator's control comes from.
#[derive(Clone, Debug)]
pub enum ControlSource {
    /// Control 0.
    Zero,
    /// A constant.
    Constant(f64),
    /// A function of time (s).
    Function(Function),
    /// Piecewise-linear nodes `(time_s, value)`, held constant outside.
    Linear(Vec<(f64, f64)>),
    /// OpenSim's `ControlLinear` (a ControlSet `.xml`): nodes `(time_s, value)`, linear
    /// between nodes and linearly extrapolated from the end pairs (`extrapolate`, OpenSim's
    /// default), or with `use_steps` the value of node `i+1` on `(t_i, t_i+1]` (node `i`'s
    /// own value at exactly `t_i`) and the end values outside.
    ControlLinear {
        /// Nodes in time order.
        nodes: Vec<(f64, f64)>,
        /// `use_steps`.
        use_steps: bool,
        /// `extrapolate`.
        extrapolate: bool,
    },
}

impl ControlSource {
    /// Value at time `t_s`.
    pub fn value(&self, t_s: f64) -> f64 {
        match self {
            ControlSource::Zero => 0.0,
            ControlSource::Constant(v) => *v,
            ControlSource::Function(f) => f.eval(t_s).value,
            ControlSource::Linear(nodes) => linear(nodes, t_s),
            ControlSource::ControlLinear { nodes, use_steps, extrapolate } => control_linear(nodes, *use_steps, *extrapolate, t_s),
        }
    }
}

/// Straight line through `(t1, v1)` and `(t2, v2)` at `t` (`v1` if the times coincide).
fn interpolate(t1: f64, v1: f64, t2: f64, v2: f64, t: f64) -> f64 {
    if t2 == t1 {
        v1
    } else {
        v1 + (v2 - v1) * (t - t1) / (t2 - t1)
    }
}

/// `ControlLinear::getControlValue` of OpenSim 4.6.
fn control_linear(nodes: &[(f64, f64)], use_steps: bool, extrapolate: bool, t: f64) -> f64 {
    let n = nodes.len();
    if n == 0 {
        return 0.0;
    }
    // Index of the last node at or before t (-1 before the first).
    let after = nodes.partition_point(|p| p.0 <= t);
    let linear_ends = !use_steps && extrapolate && n >= 2;
    if after == 0 {
        return if linear_ends { interpolate(nodes[0].0, nodes[0].1, nodes[1].0, nodes[1].1, t) } else { nodes[0].1 };
    }
    let i = after - 1;
    if i >= n - 1 {
        return if linear_ends { interpolate(nodes[n - 2].0, nodes[n - 2].1, nodes[n - 1].0, nodes[n - 1].1, t) } else { nodes[n - 1].1 };
    }
    if !use_steps {
        interpolate(nodes[i].0, nodes[i].1, nodes[i + 1].0, nodes[i + 1].1, t)
    } else if t == nodes[i].0 {
        nodes[i].1
    } else {
        nodes[i + 1].1
    }
}

fn linear(nodes: &[(f64, f64)], t: f64) -> f64 {
    match nodes.len() {
        0 => 0.0,
        1 => nodes[0].1,
        n => {
            if t <= nodes[0].0 {
                return nodes[0].1;
            }
            if t >= nodes[n - 1].0 {
                return nodes[n - 1].1;
            }
            let k = nodes.partition_point(|p| p.0 <= t).clamp(1, n - 1);
            let (t0, v0) = nodes[k - 1];
            let (t1, v1) = nodes[k];
            if t1 > t0 {
                v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            } else {
                v1
            }
        }
    }
}

/// The controls of every actuator of a simulator (same order as its actuators).
#[derive(Clone, Debug)]
pub struct Controls {
    /// One source per actuator.
    pub sources: Vec<ControlSource>,
    /// Feedback laws, added after the sources.
    pub feedback: Vec<Arc<dyn Feedback>>,
    /// Loads given as functions of time and pose (OpenSim's `ExternalLoads`), applied at every
    /// evaluation.
    pub external: Vec<Arc<dyn ExternalLoad>>,
}

/// A load that follows time and the pose, e.g. measured ground reactions (OpenSim's
/// `ExternalForce`s): adds body wrenches (ground frame, moments about the ground origin) and
/// mobility forces into `loads`. Must not allocate (it runs in every derivative evaluation).
pub trait ExternalLoad: Send + Sync + std::fmt::Debug {
    /// Adds this load at time `t_s`, s, for the kinematics `kin` (positions and velocities
    /// of the evaluated state).
    fn apply(&self, t_s: f64, tree: &sinew_kinematics::Tree, kin: &sinew_kinematics::KinematicsData, loads: &mut sinew_dynamics::inverse::AppliedLoads);
}

impl Controls {
    /// All controls zero.
    pub fn zero(n_actuators: usize) -> Self {
        Controls { sources: vec![ControlSource::Zero; n_actuators], feedback: Vec::new(), external: Vec::new() }
    }

    /// Adds the feedback laws' controls at `x` (after [`Self::evaluate`]).
    pub fn add_feedback(&self, x: &FeedbackInputs, out: &mut [f64]) {
        for f in &self.feedback {
            f.add_controls(x, out);
        }
    }

    /// Writes the controls at time `t_s` into `out` (length = number of actuators).
    pub fn evaluate(&self, t_s: f64, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.sources) {
            *o = s.value(t_s);
        }
    }

    /// Sets actuator `name`'s source; an unknown name is an error naming `source_name`.
    pub fn set(&mut self, actuators: &[String], source_name: &str, name: &str, source: ControlSource) -> Result<(), SimError> {
        match actuators.iter().position(|a| a == name) {
            Some(i) => {
                self.sources[i] = source;
                Ok(())
            }
            None => Err(SimError::UnknownActuator { source_name: source_name.to_string(), name: name.to_string(), known: actuators.join(", ") }),
        }
    }

    /// Reads the enabled controllers of an `.osim` model file (its `ControllerSet`):
    /// `PrescribedController` (each actuator of its `actuator_list` gets the function of the same
    /// index in its `ControlFunctions`) and `ToyReflexController` (a [`ToyReflex`];
    /// `max_speed_mps(i)` gives actuator i's `l_o v_max`, None for an actuator that is not a
    /// muscle). Other controller classes are refused by name.
    pub fn add_model_controllers(&mut self, actuators: &[String], max_speed_mps: &dyn Fn(usize) -> Option<f64>, osim: &Path) -> Result<(), SimError> {
        let file = osim.display().to_string();
        let text = std::fs::read_to_string(osim).map_err(|e| SimError::BadInput { file: file.clone(), message: e.to_string() })?;
        let text = legalize_tag_names(&text);
        let doc = roxmltree::Document::parse(&text).map_err(|e| SimError::BadInput { file: file.clone(), message: format!("malformed XML: {e}") })?;
        let Some(set) = doc.descendants().find(|n| n.has_tag_name("ControllerSet")) else { return Ok(()) };
        let Some(objects) = set.children().find(|n| n.has_tag_name("objects")) else { return Ok(()) };
        for c in objects.children().filter(|n| n.is_element()) {
            let line = doc.text_pos_at(c.range().start).row;
            let cname = c.attribute("name").unwrap_or("");
            let enabled = c.children().find(|n| n.has_tag_name("enabled")).and_then(|n| n.text()).map(|t| t.trim() != "false").unwrap_or(true);
            if !enabled {
                continue;
            }
            let names: Vec<String> = c
                .children()
                .find(|n| n.has_tag_name("actuator_list"))
                .and_then(|n| n.text())
                .map(|t| t.split_whitespace().map(str::to_string).collect())
                // 4.x list socket: actuator paths (`/forceset/clutch`), named by their last part.
                .or_else(|| {
                    c.children()
                        .find(|n| n.has_tag_name("socket_actuators"))
                        .and_then(|n| n.text())
                        .map(|t| t.split_whitespace().map(|p| p.rsplit('/').next().unwrap_or(p).to_string()).collect())
                })
                .unwrap_or_default();
            match c.tag_name().name() {
                "PrescribedController" => {}
                "ToyReflexController" => {
                    let gain_text = c.children().find(|n| n.has_tag_name("gain")).and_then(|n| n.text()).unwrap_or("1");
                    let gain = gain_text.trim().parse::<f64>().ok().filter(|g| g.is_finite()).ok_or_else(|| SimError::BadInput {
                        file: file.clone(),
                        message: format!("line {line}: ToyReflexController '{cname}': gain '{}' is not a finite number", gain_text.trim()),
                    })?;
                    let mut reflex = ToyReflex { actuators: Vec::new(), gain, max_speed_mps: Vec::new() };
                    for n in &names {
                        let Some(i) = actuators.iter().position(|a| a == n) else {
                            return Err(SimError::UnknownActuator {
                                source_name: format!("{file}: ToyReflexController '{cname}'"),
                                name: n.clone(),
                                known: actuators.join(", "),
                            });
                        };
                        let Some(v) = max_speed_mps(i) else {
                            return Err(SimError::BadInput {
                                file,
                                message: format!("line {line}: ToyReflexController '{cname}': actuator '{n}' is not a muscle"),
                            });
                        };
                        reflex.actuators.push(i);
                        reflex.max_speed_mps.push(v);
                    }
                    self.feedback.push(Arc::new(reflex));
                    continue;
                }
                other => {
                    return Err(SimError::BadInput {
                        file,
                        message: format!("line {line}: <{other} name=\"{cname}\">: only PrescribedController and ToyReflexController are simulated"),
                    })
                }
            }
            let funcs: Vec<roxmltree::Node> = c
                .descendants()
                .find(|n| n.has_tag_name("FunctionSet"))
                .and_then(|fs| fs.children().find(|n| n.has_tag_name("objects")))
                .map(|o| o.children().filter(|n| n.is_element()).collect())
                .unwrap_or_default();
            if funcs.len() != names.len() {
                return Err(SimError::BadInput {
                    file,
                    message: format!("line {line}: PrescribedController '{cname}': {} actuators but {} control functions", names.len(), funcs.len()),
                });
            }
            for (name, f) in names.iter().zip(funcs) {
                let func = parse_function(f)
                    .map_err(|e| SimError::BadInput { file: file.clone(), message: format!("line {}: {}: {}", e.line, e.element, e.message) })?;
                self.set(actuators, &format!("{file}: PrescribedController '{cname}'"), name, ControlSource::Function(func))?;
            }
        }
        Ok(())
    }

    /// Reads a controls file: a `.sto`/`.mot` table (columns named by actuator, optionally
    /// with OpenSim's `.excitation` suffix), or an OpenSim `ControlSet` `.xml` whose
    /// `ControlLinear` objects are named `<actuator>.excitation` (or the actuator name).
    pub fn add_file(&mut self, actuators: &[String], path: &Path) -> Result<(), SimError> {
        let file = path.display().to_string();
        let is_xml = path.extension().map(|e| e.eq_ignore_ascii_case("xml")).unwrap_or(false);
        if is_xml {
            return self.add_control_set_xml(actuators, path);
        }
        let table = Table::read(path).map_err(|e| SimError::BadInput { file: file.clone(), message: e.to_string() })?;
        for (j, label) in table.labels.iter().enumerate() {
            let name = label.strip_suffix(".excitation").unwrap_or(label);
            let nodes: Vec<(f64, f64)> = table.time.iter().copied().zip(table.columns[j].iter().copied()).collect();
            if let Some((row, _)) = nodes.iter().enumerate().find(|(_, p)| !p.1.is_finite()) {
                return Err(SimError::BadInput { file, message: format!("row {}: column '{label}' is not finite", row + 1) });
            }
            self.set(actuators, &file, name, ControlSource::Linear(nodes))?;
        }
        Ok(())
    }

    fn add_control_set_xml(&mut self, actuators: &[String], path: &Path) -> Result<(), SimError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SimError::BadInput { file: file.clone(), message: e.to_string() })?;
        let doc = roxmltree::Document::parse(&text).map_err(|e| SimError::BadInput { file: file.clone(), message: format!("malformed XML: {e}") })?;
        let mut any = false;
        for c in doc.descendants().filter(|n| n.has_tag_name("ControlLinear")) {
            any = true;
            let line = doc.text_pos_at(c.range().start).row;
            let label = c.attribute("name").unwrap_or("");
            let name = label.strip_suffix(".excitation").unwrap_or(label);
            let mut nodes = Vec::new();
            if let Some(x) = c.children().find(|n| n.has_tag_name("x_nodes")) {
                for node in x.descendants().filter(|n| n.has_tag_name("ControlLinearNode")) {
                    let get = |tag: &str| -> Result<f64, SimError> {
                        let t = node.children().find(|n| n.has_tag_name(tag)).and_then(|n| n.text()).unwrap_or("");
                        t.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| SimError::BadInput {
                            file: file.clone(),
                            message: format!(
                                "line {}: ControlLinear '{label}': <{tag}> '{}' is not a finite number",
                                doc.text_pos_at(node.range().start).row,
                                t.trim()
                            ),
                        })
                    };
                    nodes.push((get("t")?, get("value")?));
                }
            }
            if nodes.windows(2).any(|w| w[1].0 < w[0].0) {
                return Err(SimError::BadInput { file, message: format!("line {line}: ControlLinear '{label}': node times decrease") });
            }
            let flag = |tag: &str, default: bool| -> Result<bool, SimError> {
                match c.children().find(|n| n.has_tag_name(tag)).and_then(|n| n.text()).map(str::trim) {
                    None | Some("") => Ok(default),
                    Some(v) if v.eq_ignore_ascii_case("true") => Ok(true),
                    Some(v) if v.eq_ignore_ascii_case("false") => Ok(false),
                    Some(v) => Err(SimError::BadInput {
                        file: file.clone(),
                        message: format!("line {line}: ControlLinear '{label}': <{tag}> '{v}' is not true or false"),
                    }),
                }
            };
            let (use_steps, extrapolate) = (flag("use_steps", false)?, flag("extrapolate", true)?);
            self.set(actuators, &file, name, ControlSource::ControlLinear { nodes, use_steps, extrapolate })?;
        }
        if !any {
            return Err(SimError::BadInput { file, message: "no ControlLinear controls in the file".into() });
        }
        Ok(())
    }
}

#[cfg(test)]
mod control_linear_tests {
    use super::*;

    #[test]
    fn control_linear_follows_opensim_semantics() {
        let nodes = vec![(0.0, 1.0), (1.0, 3.0), (2.0, 2.0)];
        // Linear, extrapolated from the end pairs.
        assert_eq!(control_linear(&nodes, false, true, 0.5), 2.0);
        assert_eq!(control_linear(&nodes, false, true, -1.0), -1.0);
        assert_eq!(control_linear(&nodes, false, true, 3.0), 1.0);
        // Not extrapolated: the end values.
        assert_eq!(control_linear(&nodes, false, false, -1.0), 1.0);
        assert_eq!(control_linear(&nodes, false, false, 3.0), 2.0);
        // Steps: node i+1's value on (t_i, t_i+1], node i's at exactly t_i, end values outside.
        assert_eq!(control_linear(&nodes, true, true, 0.0), 1.0);
        assert_eq!(control_linear(&nodes, true, true, 1e-9), 3.0);
        assert_eq!(control_linear(&nodes, true, true, 1.0), 3.0);
        assert_eq!(control_linear(&nodes, true, true, 1.5), 2.0);
        assert_eq!(control_linear(&nodes, true, true, 2.0), 2.0);
        assert_eq!(control_linear(&nodes, true, true, -0.5), 1.0);
        assert_eq!(control_linear(&nodes, true, true, 5.0), 2.0);
        assert_eq!(control_linear(&[(0.0, 4.0)], false, true, 7.0), 4.0);
    }
}
