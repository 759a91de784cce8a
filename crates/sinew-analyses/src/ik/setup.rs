//! `<InverseKinematicsTool>` setup files, read as OpenSim 4.6 reads them (paths relative to the
//! setup's folder; defaults of `InverseKinematicsToolBase`).
//!
//! Quirks of 4.6 kept here and documented:
//! - an empty `<time_range/>` is what 4.6 makes of it (see [`EMPTY_TIME_RANGE_S`]);
//! - 4.6 writes the motion before creating `results_directory` (so a motion file inside a missing
//!   folder is not written while `run()` reports success); sinew creates the folder first.

use crate::setup_xml::{boolean, file_value, line_of, number, resolve, text};
use sinew_model::io::osim::xml::{describe, elements, err, parse_f64, XmlErr};
use std::path::{Path, PathBuf};

type Node<'a, 'input> = roxmltree::Node<'a, 'input>;

/// The time range 4.6 uses for an empty `<time_range/>` element (s): its list-property reader
/// keeps the property's default size-2 array but reads no values, which leaves `[-inf, 2]`
/// (checked by `scripts/make_ik_reference.py`, recorded in `tests/data/ik/facts.tsv`).
pub const EMPTY_TIME_RANGE_S: (f64, f64) = (f64::NEG_INFINITY, 2.0);

/// Where a coordinate task takes its target.
#[derive(Clone, Debug, PartialEq)]
pub enum CoordinateTaskValue {
    /// `default_value`: the coordinate's default value in the model.
    Default,
    /// `manual_value`: the task's `<value>` (rad or m: OpenSim uses it as is).
    Manual(f64),
    /// `from_file`: the column of `coordinate_file` with the coordinate's name.
    FromFile,
}

/// One entry of the `IKTaskSet`.
#[derive(Clone, Debug, PartialEq)]
pub enum IkTask {
    /// `<IKMarkerTask>`.
    Marker {
        /// Marker name.
        name: String,
        /// `<apply>` (default true).
        apply: bool,
        /// `<weight>` (default 1).
        weight: f64,
        /// Line in the setup.
        line: u32,
    },
    /// `<IKCoordinateTask>`.
    Coordinate {
        /// Coordinate name.
        name: String,
        /// `<apply>` (default true).
        apply: bool,
        /// `<weight>` (default 1).
        weight: f64,
        /// `<value_type>` and `<value>`.
        value: CoordinateTaskValue,
        /// Line in the setup.
        line: u32,
    },
}

/// `<InverseKinematicsTool>` settings.
#[derive(Clone, Debug)]
pub struct InverseKinematicsSetup {
    /// The setup file.
    pub file: PathBuf,
    /// Tool name (`name` attribute): prefix of the error and marker-location files.
    pub name: String,
    /// `model_file`, resolved (None if empty: the CLI's `--model` must give it).
    pub model_file: Option<PathBuf>,
    /// `results_directory`, resolved (default: the setup's folder).
    pub results_directory: PathBuf,
    /// `constraint_weight` (default Infinity: constraints enforced).
    pub constraint_weight: f64,
    /// `accuracy` (default 1e-5).
    pub accuracy: f64,
    /// The `IKTaskSet`, in file order.
    pub tasks: Vec<IkTask>,
    /// `marker_file`, resolved.
    pub marker_file: Option<PathBuf>,
    /// `coordinate_file`, resolved.
    pub coordinate_file: Option<PathBuf>,
    /// `time_range`, s (default -inf..inf; an empty element: [`EMPTY_TIME_RANGE_S`]).
    pub time_range_s: (f64, f64),
    /// `output_motion_file`, resolved against the setup's folder (None: not written).
    pub output_motion_file: Option<PathBuf>,
    /// `report_errors` (default true).
    pub report_errors: bool,
    /// `report_marker_locations` (default false).
    pub report_marker_locations: bool,
    /// Notes on elements read but without effect.
    pub notes: Vec<String>,
}

/// Parses an `<InverseKinematicsTool>` element of setup `path` (folder `dir`).
pub fn parse_inverse_kinematics(tool: Node, path: &Path, dir: &Path) -> Result<InverseKinematicsSetup, XmlErr> {
    let mut s = InverseKinematicsSetup {
        file: path.to_path_buf(),
        name: tool.attribute("name").unwrap_or("").to_string(),
        model_file: None,
        results_directory: dir.to_path_buf(),
        constraint_weight: f64::INFINITY,
        accuracy: 1e-5,
        tasks: Vec::new(),
        marker_file: None,
        coordinate_file: None,
        time_range_s: (f64::NEG_INFINITY, f64::INFINITY),
        output_motion_file: None,
        report_errors: true,
        report_marker_locations: false,
        notes: Vec::new(),
    };
    for c in elements(tool) {
        match c.tag_name().name() {
            "model_file" => s.model_file = file_value(c).map(|v| resolve(dir, &v)),
            "results_directory" => s.results_directory = file_value(c).map_or_else(|| dir.to_path_buf(), |v| resolve(dir, &v)),
            "input_directory" => {
                if file_value(c).is_some() {
                    s.notes.push(format!("{}:{}: <input_directory> is ignored, as OpenSim 4.6 ignores it", path.display(), line_of(c)));
                }
            }
            "constraint_weight" => {
                let w = number(c)?;
                if !(w > 0.0) {
                    return Err(err(c, format!("constraint_weight {w} must be positive (or Inf)")));
                }
                s.constraint_weight = w;
            }
            "accuracy" => {
                let a = number(c)?;
                if !(a > 0.0 && a.is_finite()) {
                    return Err(err(c, format!("accuracy {a} must be a positive number")));
                }
                s.accuracy = a;
            }
            "IKTaskSet" => s.tasks = parse_tasks(c)?,
            "marker_file" => s.marker_file = file_value(c).map(|v| resolve(dir, &v)),
            "coordinate_file" => s.coordinate_file = file_value(c).map(|v| resolve(dir, &v)),
            "time_range" => {
                let toks: Vec<&str> = text(c).split_whitespace().collect();
                s.time_range_s = match toks.as_slice() {
                    [] => EMPTY_TIME_RANGE_S,
                    [a, b] => {
                        let p = |t: &str| parse_f64(t).ok_or_else(|| err(c, format!("'{t}' is not a number")));
                        let (a, b) = (p(a)?, p(b)?);
                        if !(a <= b) {
                            return Err(err(c, format!("time_range start {a} is after its end {b}")));
                        }
                        (a, b)
                    }
                    _ => return Err(err(c, format!("expected 2 numbers, found {}", toks.len()))),
                };
            }
            "output_motion_file" => s.output_motion_file = file_value(c).map(|v| resolve(dir, &v)),
            "report_errors" => s.report_errors = boolean(c)?,
            "report_marker_locations" => s.report_marker_locations = boolean(c)?,
            other => return Err(err(c, format!("<{other}> in <InverseKinematicsTool> is not an option OpenSim 4.6 reads there"))),
        }
    }
    Ok(s)
}

fn parse_tasks(set: Node) -> Result<Vec<IkTask>, XmlErr> {
    let mut out = Vec::new();
    for c in elements(set) {
        match c.tag_name().name() {
            "objects" => {
                for t in elements(c) {
                    out.push(parse_task(t)?);
                }
            }
            "groups" => {}
            other => return Err(err(c, format!("<{other}> in <IKTaskSet> is not expected"))),
        }
    }
    Ok(out)
}

/// One `<IKMarkerTask>` or `<IKCoordinateTask>` of an `IKTaskSet` (IK's and the marker placer's).
pub(crate) fn parse_task(t: Node) -> Result<IkTask, XmlErr> {
    let name = t.attribute("name").unwrap_or("").to_string();
    if name.is_empty() {
        return Err(err(t, "task without a name"));
    }
    let (mut apply, mut weight, mut value_type, mut value) = (true, 1.0, "default_value".to_string(), 0.0);
    let is_coord = match t.tag_name().name() {
        "IKMarkerTask" => false,
        "IKCoordinateTask" => true,
        other => return Err(err(t, format!("<{other}> is not an IK task (IKMarkerTask, IKCoordinateTask)"))),
    };
    for c in elements(t) {
        match c.tag_name().name() {
            "apply" => apply = boolean(c)?,
            "weight" => {
                weight = number(c)?;
                if !(weight >= 0.0 && weight.is_finite()) {
                    return Err(err(c, format!("weight {weight} must be a finite non-negative number")));
                }
            }
            "value_type" if is_coord => value_type = text(c).to_ascii_lowercase(),
            "value" if is_coord => value = number(c)?,
            other => return Err(err(c, format!("<{other}> is not a property of {}", describe(t)))),
        }
    }
    let line = line_of(t);
    Ok(if is_coord {
        let value = match value_type.as_str() {
            "default_value" => CoordinateTaskValue::Default,
            "manual_value" => CoordinateTaskValue::Manual(value),
            "from_file" => CoordinateTaskValue::FromFile,
            o => return Err(err(t, format!("value_type '{o}' is not default_value, manual_value or from_file"))),
        };
        IkTask::Coordinate { name, apply, weight, value, line }
    } else {
        IkTask::Marker { name, apply, weight, line }
    })
}

#[cfg(test)]
mod tests {
    use crate::setup::ToolSetup;
    use std::path::Path;

    use super::*;

    fn parse(body: &str) -> Result<InverseKinematicsSetup, String> {
        let text = format!("<OpenSimDocument Version=\"30000\">\n<InverseKinematicsTool name=\"trial\">\n{body}\n</InverseKinematicsTool>\n</OpenSimDocument>");
        match ToolSetup::parse(&text, Path::new("runs/ik.xml")) {
            Ok(ToolSetup::InverseKinematics(s)) => Ok(s),
            Ok(_) => Err("other tool".into()),
            Err(e) => Err(e.to_string()),
        }
    }

    #[test]
    fn defaults_paths_tasks_and_time_ranges() {
        let s = parse("<model_file>m.osim</model_file><marker_file>../t.trc</marker_file>").unwrap();
        assert_eq!(s.name, "trial");
        assert_eq!(s.model_file.as_deref(), Some(Path::new("runs/m.osim")));
        assert_eq!(s.marker_file.as_deref(), Some(Path::new("runs/../t.trc")));
        assert_eq!(s.results_directory, Path::new("runs"));
        assert_eq!((s.accuracy, s.constraint_weight, s.report_errors, s.report_marker_locations), (1e-5, f64::INFINITY, true, false));
        assert_eq!(s.time_range_s, (f64::NEG_INFINITY, f64::INFINITY));
        assert!(s.output_motion_file.is_none() && s.coordinate_file.is_none());
        // 4.6 quirk: an empty <time_range/> is [-inf, 2].
        assert_eq!(parse("<time_range/>").unwrap().time_range_s, EMPTY_TIME_RANGE_S);
        assert_eq!(parse("<time_range> 0.4 1.6</time_range>").unwrap().time_range_s, (0.4, 1.6));
        let s = parse(
            "<constraint_weight>Inf</constraint_weight><accuracy>1e-005</accuracy><results_directory>out</results_directory>
             <IKTaskSet name=\"t\"><objects>
               <IKMarkerTask name=\"A\"><apply> true </apply><weight> 10.0 </weight></IKMarkerTask>
               <IKMarkerTask name=\"B\"><apply>false</apply></IKMarkerTask>
               <IKCoordinateTask name=\"q1\"><weight>1000</weight><value_type>default_value</value_type><value>0</value></IKCoordinateTask>
               <IKCoordinateTask name=\"q2\"><value_type>manual_value</value_type><value>0.5</value></IKCoordinateTask>
               <IKCoordinateTask name=\"q3\"><value_type>from_file</value_type></IKCoordinateTask>
             </objects><groups/></IKTaskSet>
             <output_motion_file>./out/x_ik.mot</output_motion_file><report_marker_locations>true</report_marker_locations>",
        )
        .unwrap();
        assert_eq!(s.constraint_weight, f64::INFINITY);
        assert_eq!(s.accuracy, 1e-5);
        assert_eq!(s.results_directory, Path::new("runs/out"));
        assert_eq!(s.output_motion_file.as_deref(), Some(Path::new("runs/./out/x_ik.mot")));
        assert!(s.report_marker_locations);
        assert_eq!(s.tasks.len(), 5);
        assert_eq!(s.tasks[0], IkTask::Marker { name: "A".into(), apply: true, weight: 10.0, line: 5 });
        assert!(matches!(&s.tasks[1], IkTask::Marker { apply: false, weight, .. } if *weight == 1.0));
        assert!(matches!(&s.tasks[2], IkTask::Coordinate { value: CoordinateTaskValue::Default, weight, .. } if *weight == 1000.0));
        assert!(matches!(&s.tasks[3], IkTask::Coordinate { value: CoordinateTaskValue::Manual(v), .. } if *v == 0.5));
        assert!(matches!(&s.tasks[4], IkTask::Coordinate { value: CoordinateTaskValue::FromFile, .. }));
    }

    #[test]
    fn bad_setups_name_line_and_element() {
        let e = parse("<accuracy>fast</accuracy>").unwrap_err();
        assert!(e.contains("ik.xml") && e.contains(":3") && e.contains("'fast'"), "{e}");
        let e = parse("<time_range>2 1</time_range>").unwrap_err();
        assert!(e.contains("after its end"), "{e}");
        let e = parse("<IKTaskSet><objects><IKMarkerTask name=\"A\"><weight>-1</weight></IKMarkerTask></objects></IKTaskSet>").unwrap_err();
        assert!(e.contains("weight -1"), "{e}");
        let e = parse("<IKTaskSet><objects><IKCoordinateTask name=\"q\"><value_type>spline</value_type></IKCoordinateTask></objects></IKTaskSet>").unwrap_err();
        assert!(e.contains("'spline'"), "{e}");
        let e = parse("<optimizer_algorithm>ipopt</optimizer_algorithm>").unwrap_err();
        assert!(e.contains("optimizer_algorithm"), "{e}");
    }
}
