//! Force elements, constraints and markers; a check that no unsupported mechanical
//! component is silently ignored.

use super::bodies::Builder;
use super::force_elements as fe;
use super::functions::parse_function;
use super::paths::read_path;
use super::xml::*;
use crate::ids::*;
use crate::math::spatial::{Transform, Vec3};
use crate::model::*;
use roxmltree::Node;

/// `appliesForce` (4.x) or the negation of `isDisabled` (old files).
fn applies_force(node: Node) -> XResult<bool> {
    if let Some(a) = prop_bool(node, "appliesForce")? {
        return Ok(a);
    }
    Ok(!prop_bool(node, "isDisabled")?.unwrap_or(false))
}

/// `isEnforced` (4.x) or the negation of `isDisabled`.
fn is_enforced(node: Node) -> XResult<bool> {
    if let Some(a) = prop_bool(node, "isEnforced")? {
        return Ok(a);
    }
    Ok(!prop_bool(node, "isDisabled")?.unwrap_or(false))
}

/// A 4.x socket value (`socket_<name>`) or an old-style property `<name>`.
pub(super) fn socket_or_prop<'a>(node: Node<'a, '_>, socket: &str, old: &str) -> Option<&'a str> {
    socket_text(node, socket).or_else(|| child(node, old).and_then(|c| c.text())).map(str::trim).filter(|s| !s.is_empty())
}

/// Reads the `ConstraintSet`.
pub fn read_constraints(b: &mut Builder) -> XResult<()> {
    let Some(set) = child(b.model_node, "ConstraintSet") else { return Ok(()) };
    for c in set_objects(set) {
        let cname = name(c).to_string();
        let owner = format!("/constraintset/{cname}");
        if !is_enforced(c)? {
            continue;
        }
        let con = match c.tag_name().name() {
            "PointConstraint" => {
                let b1 = socket_or_prop(c, "body_1", "body_1").ok_or_else(|| err(c, "PointConstraint without body_1"))?;
                let b2 = socket_or_prop(c, "body_2", "body_2").ok_or_else(|| err(c, "PointConstraint without body_2"))?;
                let f1 = b.frame(c, &owner, b1)?;
                let f2 = b.frame(c, &owner, b2)?;
                let l1 = prop_vec3(c, "location_body_1")?.unwrap_or_else(Vec3::zeros);
                let l2 = prop_vec3(c, "location_body_2")?.unwrap_or_else(Vec3::zeros);
                Constraint::Point { name: cname, body1: f1.body, location1_m: f1.in_body.apply(&l1), body2: f2.body, location2_m: f2.in_body.apply(&l2) }
            }
            "WeldConstraint" => {
                b.frames.add_owned_frames(&owner, c)?;
                let (f1, f2) = if let (Some(s1), Some(s2)) = (socket_or_prop(c, "frame1", "frame1"), socket_or_prop(c, "frame2", "frame2")) {
                    (b.frame(c, &owner, s1)?, b.frame(c, &owner, s2)?)
                } else {
                    let b1 = prop_text(c, "body_1").ok_or_else(|| err(c, "WeldConstraint without frame1/body_1"))?;
                    let b2 = prop_text(c, "body_2").ok_or_else(|| err(c, "WeldConstraint without frame2/body_2"))?;
                    let t = |k: &str| prop_vec3(c, k).map(|v| v.unwrap_or_else(Vec3::zeros));
                    let mut f1 = b.frame(c, &owner, b1)?;
                    let mut f2 = b.frame(c, &owner, b2)?;
                    f1.in_body = f1.in_body.compose(&Transform::from_xyz_euler(t("orientation_body_1")?, t("location_body_1")?));
                    f2.in_body = f2.in_body.compose(&Transform::from_xyz_euler(t("orientation_body_2")?, t("location_body_2")?));
                    (f1, f2)
                };
                Constraint::Weld { name: cname, body1: f1.body, frame1: f1.in_body, body2: f2.body, frame2: f2.in_body }
            }
            "CoordinateCouplerConstraint" => {
                let fnode = object_prop(c, "coupled_coordinates_function").ok_or_else(|| err(c, "CoordinateCouplerConstraint without coupled_coordinates_function"))?;
                let function = parse_function(fnode)?;
                let indep_names = prop_text(c, "independent_coordinate_names").unwrap_or("");
                let independent = indep_names.split_whitespace().map(|n| b.coord(c, n)).collect::<XResult<Vec<_>>>()?;
                if independent.is_empty() {
                    return Err(err(c, "CoordinateCouplerConstraint without independent coordinates"));
                }
                let dep_name = prop_text(c, "dependent_coordinate_name").ok_or_else(|| err(c, "CoordinateCouplerConstraint without dependent_coordinate_name"))?;
                let dependent = b.coord(c, dep_name)?;
                if function.arg_count() != independent.len() && independent.len() > 1 {
                    return Err(err(c, "coupling function argument count differs from the independent coordinates"));
                }
                b.coordinates[dependent.idx()].dependent = true;
                Constraint::CoordinateCoupler { name: cname, independent, dependent, function, scale: prop_f64_or(c, "scale_factor", 1.0)? }
            }
            "PointOnLineConstraint" => {
                let lb = socket_or_prop(c, "line_body", "line_body").ok_or_else(|| err(c, "PointOnLineConstraint without line_body"))?;
                let fb = socket_or_prop(c, "follower_body", "follower_body").ok_or_else(|| err(c, "PointOnLineConstraint without follower_body"))?;
                let fl = b.frame(c, &owner, lb)?;
                let ff = b.frame(c, &owner, fb)?;
                let dir = prop_vec3(c, "line_direction_vec")?.unwrap_or_else(|| Vec3::new(1.0, 0.0, 0.0));
                if dir.norm() == 0.0 || !dir.norm().is_finite() {
                    // (NaN components fail the second test)
                    return Err(err(c, "line_direction_vec must be finite and not zero"));
                }
                let pl = prop_vec3(c, "point_on_line")?.unwrap_or_else(Vec3::zeros);
                let pf = prop_vec3(c, "point_on_follower")?.unwrap_or_else(Vec3::zeros);
                Constraint::PointOnLine {
                    name: cname,
                    line_body: fl.body,
                    direction: fl.in_body.rotation * dir.normalize(),
                    point_on_line_m: fl.in_body.apply(&pl),
                    follower_body: ff.body,
                    point_on_follower_m: ff.in_body.apply(&pf),
                }
            }
            other => return Err(err(c, format!("constraint type '{other}' is not supported (supported: PointConstraint, WeldConstraint, CoordinateCouplerConstraint, PointOnLineConstraint)"))),
        };
        b.constraints.push(con);
    }
    Ok(())
}

fn control_range(node: Node, default: [f64; 2]) -> XResult<[f64; 2]> {
    Ok([prop_f64_or(node, "min_control", default[0])?, prop_f64_or(node, "max_control", default[1])?])
}

fn required(node: Node, tag: &str) -> XResult<f64> {
    let v = prop_f64(node, tag)?.ok_or_else(|| err(node, format!("<{tag}> must be given")))?;
    if !v.is_finite() {
        return Err(err(node, format!("<{tag}> must be finite, is {v}")));
    }
    Ok(v)
}

/// Coordinate and body lookups for the actuator reader (the model being read, or a finished
/// [`Model`] when a force-set file is appended to it).
pub trait ComponentNames {
    /// Coordinate by name, or an error at `node`.
    fn coordinate(&self, node: Node, name: &str) -> XResult<CoordId>;
    /// Body (or ground) by name or component path (`/bodyset/pelvis`, `/ground`), or an error at `node`.
    fn body(&self, node: Node, name: &str) -> XResult<BodyId>;
}

impl ComponentNames for Builder<'_, '_> {
    fn coordinate(&self, node: Node, name: &str) -> XResult<CoordId> {
        self.coord(node, name)
    }
    fn body(&self, node: Node, name: &str) -> XResult<BodyId> {
        Builder::body(self, node, strip_body_path(name))
    }
}

impl ComponentNames for Model {
    fn coordinate(&self, node: Node, name: &str) -> XResult<CoordId> {
        self.coord_id(name.trim()).ok_or_else(|| err(node, format!("refers to coordinate '{}', which model '{}' does not have", name.trim(), self.name)))
    }
    fn body(&self, node: Node, name: &str) -> XResult<BodyId> {
        let n = strip_body_path(name);
        self.body_id(n).ok_or_else(|| {
            let all: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
            err(node, format!("refers to body '{n}', which model '{}' does not have (bodies: {})", self.name, all.join(", ")))
        })
    }
}

/// `pelvis` from `pelvis`, `./bodyset/pelvis`, `/bodyset/pelvis` or `bodyset/pelvis`; `ground` from `/ground`.
fn strip_body_path(name: &str) -> &str {
    let v = name.trim().trim_start_matches("./").trim_start_matches('/');
    v.strip_prefix("bodyset/").unwrap_or(v)
}

/// Reads a `CoordinateActuator`, `PointActuator` or `TorqueActuator`. Properties missing from
/// `f` are taken from `proto` (the document's `<defaults>` object of that type) if given, else
/// OpenSim's defaults (optimal force 1, controls unbounded, direction x, axis z,
/// `torque_is_global` true, `point_is_global` and `force_is_global` false).
pub fn read_scalar_actuator(f: Node, proto: Option<Node>, names: &dyn ComponentNames) -> XResult<ForceKind> {
    let src = |tag: &str| if child(f, tag).is_some() { f } else { proto.filter(|d| child(*d, tag).is_some()).unwrap_or(f) };
    let at = |tag: &str| child(src(tag), tag).unwrap_or(f);
    let text = |tag: &str| prop_text(src(tag), tag).filter(|t| !t.is_empty() && *t != "Unassigned");
    let flag = |tag: &str, default: bool| -> XResult<bool> { Ok(prop_bool(src(tag), tag)?.unwrap_or(default)) };
    let vec = |tag: &str, default: Vec3| -> XResult<Vec3> { Ok(prop_vec3(src(tag), tag)?.unwrap_or(default)) };
    let control_range = [prop_f64_or(src("min_control"), "min_control", f64::NEG_INFINITY)?, prop_f64_or(src("max_control"), "max_control", f64::INFINITY)?];
    let optimal = prop_f64_or(src("optimal_force"), "optimal_force", 1.0)?;
    let kind = f.tag_name().name();
    let unit_of = |tag: &str, v: Vec3| {
        crate::model::body_actuator::unit(v).ok_or_else(|| err(at(tag), format!("{kind} <{tag}> must be a non-zero vector, is {} {} {}", v.x, v.y, v.z)))
    };
    let body = |tag: &str| -> XResult<BodyId> {
        let n = text(tag).ok_or_else(|| err(f, format!("{kind} without <{tag}>")))?;
        names.body(at(tag), n)
    };
    Ok(match kind {
        "CoordinateActuator" => {
            let cn = text("coordinate").ok_or_else(|| err(f, "CoordinateActuator without <coordinate>"))?;
            ForceKind::CoordinateActuator { coord: names.coordinate(at("coordinate"), cn)?, optimal_force: optimal, control_range }
        }
        "PointActuator" => {
            let b = body("body")?;
            if b.0 == 0 {
                return Err(err(at("body"), "PointActuator <body> must be a body of the BodySet, not ground (OpenSim throws too)"));
            }
            ForceKind::PointActuator(PointActuator {
                body: b,
                point_m: vec("point", Vec3::zeros())?,
                point_is_global: flag("point_is_global", false)?,
                direction: unit_of("direction", vec("direction", Vec3::x())?)?,
                force_is_global: flag("force_is_global", false)?,
                optimal_force_n: optimal,
                control_range,
            })
        }
        "TorqueActuator" => ForceKind::TorqueActuator(TorqueActuator {
            body_a: body("bodyA")?,
            body_b: body("bodyB")?,
            axis: unit_of("axis", vec("axis", Vec3::z())?)?,
            torque_is_global: flag("torque_is_global", true)?,
            optimal_force_nm: optimal,
            control_range,
        }),
        other => return Err(err(f, format!("'{other}' is not a CoordinateActuator, PointActuator or TorqueActuator"))),
    })
}

/// Reads the `ForceSet` (or old `ActuatorSet`).
pub fn read_forces(b: &mut Builder) -> XResult<()> {
    let sets: Vec<Node> = crate::io::osim::xml::elements(b.model_node).filter(|c| matches!(c.tag_name().name(), "ForceSet" | "ActuatorSet")).collect();
    for set in sets {
        for f in set_objects(set) {
            let fname = name(f).to_string();
            let owner = format!("/forceset/{fname}");
            let type_name = f.tag_name().name().to_string();
            let kind = match type_name.as_str() {
                "Thelen2003Muscle" | "Thelen2003Muscle_Deprecated" | "Millard2012EquilibriumMuscle" | "RigidTendonMuscle" | "Schutte1993Muscle_Deprecated" | "Delp1990Muscle_Deprecated" => {
                    let class = b.muscle_type.clone().unwrap_or_else(|| type_name.clone());
                    let params = parse_muscle(f, &class, b.version)?;
                    ForceKind::Muscle { path: read_path(b, f, &owner)?, params: Box::new(params) }
                }
                "PathSpring" => {
                    let resting = required(f, "resting_length")?;
                    let k = required(f, "stiffness")?;
                    let d = required(f, "dissipation")?;
                    if resting < 0.0 || k < 0.0 {
                        return Err(err(f, "resting_length and stiffness must be >= 0"));
                    }
                    ForceKind::PathSpring { path: read_path(b, f, &owner)?, resting_length_m: resting, stiffness_npm: k, dissipation_spm: d }
                }
                "PathActuator" => ForceKind::PathActuator {
                    path: read_path(b, f, &owner)?,
                    optimal_force_n: prop_f64_or(f, "optimal_force", 1.0)?,
                    control_range: control_range(f, [f64::NEG_INFINITY, f64::INFINITY])?,
                },
                "CoordinateActuator" | "PointActuator" | "TorqueActuator" => read_scalar_actuator(f, None, &*b)?,
                "CoordinateLimitForce" => ForceKind::CoordinateLimit(Box::new(fe::coordinate_limit(b, f)?)),
                "BushingForce" => ForceKind::Bushing(Box::new(fe::bushing(b, f, &owner)?)),
                "PointToPointSpring" => ForceKind::PointToPointSpring(Box::new(fe::point_to_point_spring(b, f, &owner)?)),
                "HuntCrossleyForce" => ForceKind::HuntCrossley(Box::new(fe::contact_force(b, f)?)),
                "SpringGeneralizedForce" => ForceKind::SpringGeneralized(Box::new(fe::spring_generalized(b, f)?)),
                "ExpressionBasedCoordinateForce" => ForceKind::ExpressionCoordinate(Box::new(fe::expression_coordinate(b, f)?)),
                "Ligament" => ForceKind::Ligament { params: Box::new(fe::ligament(f)?), path: read_path(b, f, &owner)? },
                "PrescribedForce" => ForceKind::Prescribed(Box::new(fe::prescribed(b, f, &owner)?)),
                "ExpressionBasedBushingForce" => ForceKind::ExpressionBushing(Box::new(fe::expression_bushing(b, f, &owner)?)),
                "SmoothSphereHalfSpaceForce" => ForceKind::SmoothSphereHalfSpace(Box::new(fe::smooth_sphere_half_space(b, f)?)),
                "ClutchedPathSpring" => ForceKind::ClutchedPathSpring { params: Box::new(clutched_path_spring(f)?), path: read_path(b, f, &owner)? },
                other => return Err(err(f, format!("force type '{other}' is not supported (supported: Thelen2003Muscle, Thelen2003Muscle_Deprecated, Millard2012EquilibriumMuscle, RigidTendonMuscle, Schutte1993Muscle_Deprecated, Delp1990Muscle_Deprecated, PathSpring, PathActuator, CoordinateActuator, PointActuator, TorqueActuator, CoordinateLimitForce, BushingForce, PointToPointSpring, HuntCrossleyForce, SpringGeneralizedForce, ExpressionBasedCoordinateForce, Ligament, PrescribedForce, ExpressionBasedBushingForce, SmoothSphereHalfSpaceForce, ClutchedPathSpring)"))),
            };
            if b.forces.iter().any(|o| o.name == fname) {
                return Err(err(f, format!("duplicate force name '{fname}'")));
            }
            let applies = match &kind {
                // Muscles take appliesForce from their `<defaults>` prototype too.
                ForceKind::Muscle { params, .. } => params.applies_force,
                _ => applies_force(f)?,
            };
            b.forces.push(Force { name: fname, type_name, applies_force: applies, kind });
        }
    }
    Ok(())
}

/// A `ClutchedPathSpring`'s parameters, checked as 4.6's `extendFinalizeFromProperties`
/// (stiffness, dissipation and initial stretch given or defaulted, finite and >= 0; the
/// relaxation time constant > 0, where 4.6 only refuses < 0 and would divide by 0).
fn clutched_path_spring(f: Node) -> XResult<ClutchedPathSpringParams> {
    let at = |tag: &str| child(f, tag).unwrap_or(f);
    let k = required(f, "stiffness")?;
    let d = required(f, "dissipation")?;
    let tau = prop_f64_or(f, "relaxation_time_constant", 0.001)?;
    let s0 = prop_f64_or(f, "initial_stretch", 0.0)?;
    for (tag, v) in [("stiffness", k), ("dissipation", d), ("initial_stretch", s0)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(err(at(tag), format!("ClutchedPathSpring '{}' <{tag}> must be finite and >= 0, is {v}", name(f))));
        }
    }
    if !(tau.is_finite() && tau > 0.0) {
        return Err(err(
            at("relaxation_time_constant"),
            format!("ClutchedPathSpring '{}' <relaxation_time_constant> must be finite and > 0, is {tau}", name(f)),
        ));
    }
    Ok(ClutchedPathSpringParams {
        stiffness_npm: k,
        dissipation_spm: d,
        relaxation_time_constant_s: tau,
        initial_stretch_m: s0,
        control_range: control_range(f, [0.0, 1.0])?,
    })
}

/// Reads the `MarkerSet`.
pub fn read_markers(b: &mut Builder) -> XResult<()> {
    let Some(set) = child(b.model_node, "MarkerSet") else { return Ok(()) };
    for m in set_objects(set) {
        let owner = format!("/markerset/{}", name(m));
        let fr = match socket_or_prop(m, "parent_frame", "body") {
            Some(s) => b.frame(m, &owner, s)?,
            None => return Err(err(m, "marker without a body")),
        };
        let loc = prop_vec3(m, "location")?.unwrap_or_else(Vec3::zeros);
        b.markers.push(Marker { name: name(m).to_string(), body: fr.body, location_m: fr.in_body.apply(&loc) });
    }
    Ok(())
}

/// Rejects model-level components that would change the mechanics but are not supported.
pub fn check_other_sets(b: &Builder) -> XResult<()> {
    for c in elements(b.model_node) {
        match c.tag_name().name() {
            "ContactGeometrySet" | "ControllerSet" | "ProbeSet" => {}
            "components" => {
                for comp in elements(c) {
                    // An IMU (OpenSense) is a sensor on a frame: it applies nothing.
                    if comp.tag_name().name() != "PhysicalOffsetFrame" && comp.tag_name().name() != "IMU" {
                        return Err(err(comp, format!("model component type '{}' is not supported", comp.tag_name().name())));
                    }
                }
            }
            _ => {}
        }
    }
    let _ = ForceId(0);
    Ok(())
}
