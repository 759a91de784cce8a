//! `ForceSet` files (`force_set_files` of OpenSim's tools: residual and reserve actuators),
//! read against a finished model and appended to its forces, as `AbstractTool::updateModelForces`
//! does. Objects take missing properties from the file's `<defaults>` objects of their type.
//!
//! Supported objects: `CoordinateActuator`, `PointActuator`, `TorqueActuator` (what the
//! residual/reserve files of OpenSim's gait pipelines hold); anything else is an error naming
//! the file, line and element.

use super::forces::read_scalar_actuator;
use super::xml::{child, elements, err, name, prop_bool, XResult};
use crate::error::{Error, Result};
use crate::model::{Force, Model};
use roxmltree::Node;
use std::path::Path;

/// `appliesForce`, else the negation of the old `isDisabled`, from the object or its prototype.
fn applies_force(f: Node, proto: Option<Node>) -> XResult<bool> {
    for n in std::iter::once(f).chain(proto) {
        if let Some(a) = prop_bool(n, "appliesForce")? {
            return Ok(a);
        }
        if let Some(d) = prop_bool(n, "isDisabled")? {
            return Ok(!d);
        }
    }
    Ok(true)
}

fn parse(doc: &roxmltree::Document, model: &Model) -> XResult<Vec<Force>> {
    let root = doc.root_element();
    let set = match root.tag_name().name() {
        "OpenSimDocument" => elements(root)
            .find(|c| matches!(c.tag_name().name(), "ForceSet" | "ActuatorSet"))
            .ok_or_else(|| err(root, "no <ForceSet> element: this is not a force-set file"))?,
        "ForceSet" | "ActuatorSet" => root,
        other => return Err(err(root, format!("expected <OpenSimDocument> or <ForceSet>, found <{other}>: this is not a force-set file"))),
    };
    let defaults = child(set, "defaults");
    let mut out: Vec<Force> = Vec::new();
    for part in elements(set) {
        match part.tag_name().name() {
            "defaults" | "groups" => {}
            "objects" => {
                for f in elements(part) {
                    let type_name = f.tag_name().name();
                    if !matches!(type_name, "CoordinateActuator" | "PointActuator" | "TorqueActuator") {
                        return Err(err(f, format!("force type '{type_name}' in a force-set file is not supported (supported there: CoordinateActuator, PointActuator, TorqueActuator)")));
                    }
                    let proto = defaults.and_then(|d| elements(d).find(|p| p.tag_name().name() == type_name));
                    let fname = name(f).to_string();
                    if out.iter().chain(&model.forces).any(|o| o.name == fname) {
                        return Err(err(f, format!("force '{fname}' is already in model '{}' or earlier in this file", model.name)));
                    }
                    let kind = read_scalar_actuator(f, proto, model)?;
                    out.push(Force { name: fname, type_name: type_name.to_string(), applies_force: applies_force(f, proto)?, kind });
                }
            }
            other => return Err(err(part, format!("unknown element <{other}> in <ForceSet> (expected objects, groups, defaults)"))),
        }
    }
    Ok(out)
}

/// Reads a force-set file for `model`: the forces it defines, in file order (not yet added).
///
/// Errors name the file, line and element: unreadable file, malformed XML, an unsupported
/// object type, a coordinate or body the model does not have, a duplicate force name.
pub fn read_force_set_file(path: &Path, model: &Model) -> Result<Vec<Force>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    let text = super::xml::legalize_tag_names(&text);
    let doc = super::xml::parse_document(&text).map_err(|e| Error::Xml { path: path.to_path_buf(), message: e.to_string() })?;
    parse(&doc, model).map_err(|e| Error::Model { path: path.to_path_buf(), line: e.line, element: e.element, message: e.message })
}

/// Applies a tool's `replace_force_set` and `force_set_files` to a model, as
/// `AbstractTool::updateModelForces`: with `replace` the whole force set (muscles included) is
/// removed first; then each file's forces are appended in order.
pub fn update_model_forces(model: &mut Model, replace: bool, files: &[std::path::PathBuf]) -> Result<()> {
    if replace {
        model.forces.clear();
    }
    for f in files {
        let forces = read_force_set_file(f, model)?;
        model.forces.extend(forces);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::osim::parse_osim;
    use crate::model::ForceKind;

    const MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
 <BodySet><objects><Body name="pelvis"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>
 <JointSet><objects><PinJoint name="pin"><socket_parent_frame>g</socket_parent_frame><socket_child_frame>p</socket_child_frame>
  <coordinates><Coordinate name="q"/></coordinates><frames>
  <PhysicalOffsetFrame name="g"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
  <PhysicalOffsetFrame name="p"><socket_parent>/bodyset/pelvis</socket_parent></PhysicalOffsetFrame></frames></PinJoint></objects></JointSet>
</Model></OpenSimDocument>"#;

    fn file(objects: &str) -> String {
        format!(
            "<OpenSimDocument Version=\"30000\">\n<ForceSet name=\"r\">\n<defaults>\n<TorqueActuator name=\"default\"><optimal_force>300</optimal_force><axis>1 0 0</axis></TorqueActuator>\n</defaults>\n<objects>\n{objects}\n</objects>\n</ForceSet>\n</OpenSimDocument>"
        )
    }

    fn read(text: &str) -> Result<Vec<Force>> {
        let model = parse_osim(MODEL, Path::new("m.osim")).unwrap();
        let d = std::env::temp_dir().join(format!("sinew_forceset_{}_{}", std::process::id(), text.len()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("acts.xml");
        std::fs::write(&p, text).unwrap();
        read_force_set_file(&p, &model)
    }

    #[test]
    fn reads_actuators_with_defaults_and_names_bad_references() {
        let ok = read(&file(
            "<PointActuator name=\"FX\"><isDisabled>false</isDisabled><body>pelvis</body><point>1 0 0</point><direction>0 2 0</direction><force_is_global>true</force_is_global></PointActuator>\n<TorqueActuator name=\"MX\"><bodyA>pelvis</bodyA><bodyB>ground</bodyB></TorqueActuator>\n<CoordinateActuator name=\"r\"><coordinate>q</coordinate><max_control>5</max_control></CoordinateActuator>",
        ))
        .unwrap();
        assert_eq!(ok.len(), 3);
        let ForceKind::PointActuator(p) = &ok[0].kind else { panic!() };
        assert_eq!((p.direction.y, p.force_is_global, p.point_m.x, p.optimal_force_n), (1.0, true, 1.0, 1.0));
        let ForceKind::TorqueActuator(t) = &ok[1].kind else { panic!() };
        assert_eq!((t.axis.x, t.optimal_force_nm, t.torque_is_global, t.body_b.0), (1.0, 300.0, true, 0));
        let ForceKind::CoordinateActuator { control_range, .. } = &ok[2].kind else { panic!() };
        assert_eq!(*control_range, [f64::NEG_INFINITY, 5.0]);
        let e = read(&file("<PointActuator name=\"FX\">\n<body>torso</body></PointActuator>")).unwrap_err().to_string();
        assert!(e.contains("acts.xml:8:") && e.contains("'torso'"), "{e}");
        let e = read(&file("<CoordinateActuator name=\"r\">\n<coordinate>knee</coordinate></CoordinateActuator>")).unwrap_err().to_string();
        assert!(e.contains("acts.xml:8:") && e.contains("'knee'"), "{e}");
        let e = read(&file("<Thelen2003Muscle name=\"m\"/>")).unwrap_err().to_string();
        assert!(e.contains("acts.xml:7:") && e.contains("Thelen2003Muscle"), "{e}");
    }
}
