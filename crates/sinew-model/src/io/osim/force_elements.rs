//! Readers of the state-dependent force elements: `CoordinateLimitForce`, `BushingForce`,
//! `PointToPointSpring`, `HuntCrossleyForce` (with the `ContactGeometrySet` it refers to).

use super::bodies::Builder;
use super::frames::FrameRef;
use super::xml::*;
use crate::math::spatial::{Transform, Vec3};
use crate::model::*;
use roxmltree::Node;

use super::forces::socket_or_prop as socket;

fn vec3_or_zero(node: Node, tag: &str) -> XResult<Vec3> {
    Ok(prop_vec3(node, tag)?.unwrap_or_else(Vec3::zeros))
}

/// `CoordinateLimitForce`; rotational values converted from per-degree to per-radian.
pub fn coordinate_limit(b: &Builder, f: Node) -> XResult<CoordinateLimitForceParams> {
    let cn = prop_text(f, "coordinate").filter(|s| !s.is_empty()).ok_or_else(|| err(f, "CoordinateLimitForce without <coordinate>"))?;
    let coord = b.coord(f, cn)?;
    // OpenSim: w = pi/180 for rotational coordinates; limits and transition scale by w,
    // stiffness and damping (given per degree) by 1/w.
    let w = if b.coordinates[coord.idx()].motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
    let p = CoordinateLimitForceParams {
        coord,
        upper_limit: w * prop_f64_or(f, "upper_limit", 0.0)?,
        upper_stiffness: prop_f64_or(f, "upper_stiffness", 1.0)? / w,
        lower_limit: w * prop_f64_or(f, "lower_limit", 0.0)?,
        lower_stiffness: prop_f64_or(f, "lower_stiffness", 1.0)? / w,
        damping: prop_f64_or(f, "damping", 0.001)? / w,
        transition: w * prop_f64_or(f, "transition", 0.1)?,
        compute_dissipation_energy: prop_bool(f, "compute_dissipation_energy")?.unwrap_or(false),
    };
    for (tag, v) in [
        ("upper_limit", p.upper_limit),
        ("lower_limit", p.lower_limit),
        ("upper_stiffness", p.upper_stiffness),
        ("lower_stiffness", p.lower_stiffness),
        ("damping", p.damping),
        ("transition", p.transition),
    ] {
        if !v.is_finite() {
            return Err(err(f, format!("<{tag}> must be finite, is {v}")));
        }
    }
    if p.upper_limit < p.lower_limit {
        return Err(err(f, format!("upper_limit is below lower_limit ({} < {})", p.upper_limit / w, p.lower_limit / w)));
    }
    if p.transition <= 0.0 {
        return Err(err(f, "transition must be greater than zero"));
    }
    Ok(p)
}

/// The two frames of a `TwoFrameLinker` (4.x sockets `frame1`/`frame2` with owned offset
/// frames, or 3.x `body_1`/`location_body_1`/`orientation_body_1`...).
fn linker_frames(b: &mut Builder, f: Node, owner: &str) -> XResult<(FrameRef, FrameRef)> {
    b.frames.add_owned_frames(owner, f)?;
    if let (Some(s1), Some(s2)) = (socket(f, "frame1", "frame1"), socket(f, "frame2", "frame2")) {
        return Ok((b.frame(f, owner, s1)?, b.frame(f, owner, s2)?));
    }
    let b1 = prop_text(f, "body_1").filter(|s| !s.is_empty()).ok_or_else(|| err(f, "needs frame1/frame2 (or body_1/body_2)"))?;
    let b2 = prop_text(f, "body_2").filter(|s| !s.is_empty()).ok_or_else(|| err(f, "needs frame1/frame2 (or body_1/body_2)"))?;
    let mut f1 = b.frame(f, owner, b1)?;
    let mut f2 = b.frame(f, owner, b2)?;
    f1.in_body = f1.in_body.compose(&Transform::from_xyz_euler(vec3_or_zero(f, "orientation_body_1")?, vec3_or_zero(f, "location_body_1")?));
    f2.in_body = f2.in_body.compose(&Transform::from_xyz_euler(vec3_or_zero(f, "orientation_body_2")?, vec3_or_zero(f, "location_body_2")?));
    Ok((f1, f2))
}

/// `BushingForce`.
pub fn bushing(b: &mut Builder, f: Node, owner: &str) -> XResult<BushingParams> {
    let (f1, f2) = linker_frames(b, f, owner)?;
    let p = BushingParams {
        body1: f1.body,
        frame1: f1.in_body,
        body2: f2.body,
        frame2: f2.in_body,
        rotational_stiffness: vec3_or_zero(f, "rotational_stiffness")?,
        translational_stiffness: vec3_or_zero(f, "translational_stiffness")?,
        rotational_damping: vec3_or_zero(f, "rotational_damping")?,
        translational_damping: vec3_or_zero(f, "translational_damping")?,
    };
    if p.body1 == p.body2 {
        return Err(err(f, "frame1 and frame2 are on the same body"));
    }
    Ok(p)
}

/// `PointToPointSpring`.
pub fn point_to_point_spring(b: &mut Builder, f: Node, owner: &str) -> XResult<PointToPointSpringParams> {
    b.frames.add_owned_frames(owner, f)?;
    let s1 = socket(f, "body1", "body1").ok_or_else(|| err(f, "PointToPointSpring without body1"))?;
    let s2 = socket(f, "body2", "body2").ok_or_else(|| err(f, "PointToPointSpring without body2"))?;
    let (f1, f2) = (b.frame(f, owner, s1)?, b.frame(f, owner, s2)?);
    if f1.body == f2.body {
        return Err(err(f, "body1 and body2 are on the same body"));
    }
    Ok(PointToPointSpringParams {
        body1: f1.body,
        // Simbody receives the points as base-body stations (the offset is ignored, as OpenSim).
        point1_m: vec3_or_zero(f, "point1")?,
        body2: f2.body,
        point2_m: vec3_or_zero(f, "point2")?,
        stiffness_npm: prop_f64_or(f, "stiffness", 1.0)?,
        rest_length_m: prop_f64_or(f, "rest_length", 0.0)?,
    })
}

/// One `ContactGeometry` of the model's `ContactGeometrySet`, by name.
fn contact_geometry(b: &Builder, user: Node, gname: &str) -> XResult<(BodyIdFrame, ContactShape)> {
    let set = child(b.model_node, "ContactGeometrySet");
    let g = set
        .map(set_objects)
        .unwrap_or_default()
        .into_iter()
        .find(|g| name(*g) == gname)
        .ok_or_else(|| err(user, format!("refers to contact geometry '{gname}', which the model's ContactGeometrySet does not have")))?;
    let owner = format!("/contactgeometryset/{gname}");
    let fr = socket(g, "frame", "body_name").ok_or_else(|| err(g, "contact geometry without a frame"))?;
    let fr = b.frame(g, &owner, fr)?;
    let x_fp = Transform::from_xyz_euler(vec3_or_zero(g, "orientation")?, vec3_or_zero(g, "location")?);
    let shape = match g.tag_name().name() {
        "ContactSphere" => {
            let r = prop_f64(g, "radius")?.ok_or_else(|| err(g, "ContactSphere without <radius>"))?;
            if r <= 0.0 || !r.is_finite() {
                return Err(err(g, format!("radius must be positive and finite, is {r}")));
            }
            ContactShape::Sphere { radius_m: r }
        }
        "ContactHalfSpace" => ContactShape::HalfSpace,
        "ContactMesh" => ContactShape::Mesh { file: prop_text(g, "filename").unwrap_or("").to_string() },
        other => return Err(err(g, format!("contact geometry type '{other}' is not supported (supported: ContactSphere, ContactHalfSpace, ContactMesh)"))),
    };
    Ok(((fr.body, fr.in_body.compose(&x_fp)), shape))
}

type BodyIdFrame = (crate::ids::BodyId, Transform);

/// `HuntCrossleyForce` (and `ElasticFoundationForce`, same layout): every `ContactParameters`
/// of `contact_parameters` with its geometries resolved.
pub fn contact_force(b: &Builder, f: Node) -> XResult<ContactForceParams> {
    let mut surfaces = Vec::new();
    let set =
        child(f, "contact_parameters").and_then(|c| elements(c).next()).or_else(|| elements(f).find(|c| c.attribute("name") == Some("contact_parameters")));
    for p in set.map(set_objects).unwrap_or_default() {
        let geoms = prop_text(p, "geometry").unwrap_or("");
        for gname in geoms.split_whitespace() {
            let ((body, frame_in_body), shape) = contact_geometry(b, p, gname)?;
            surfaces.push(ContactSurface {
                name: gname.to_string(),
                body,
                frame_in_body,
                shape,
                stiffness: prop_f64_or(p, "stiffness", 0.0)?,
                dissipation: prop_f64_or(p, "dissipation", 0.0)?,
                static_friction: prop_f64_or(p, "static_friction", 0.0)?,
                dynamic_friction: prop_f64_or(p, "dynamic_friction", 0.0)?,
                viscous_friction: prop_f64_or(p, "viscous_friction", 0.0)?,
            });
        }
    }
    Ok(ContactForceParams { surfaces, transition_velocity_mps: prop_f64_or(f, "transition_velocity", 0.01)? })
}

/// `SmoothSphereHalfSpaceForce` (OpenSim 4.6): sockets `sphere` (a ContactSphere) and
/// `half_space` (a ContactHalfSpace) of the model's `ContactGeometrySet`, by path or name.
pub fn smooth_sphere_half_space(b: &Builder, f: Node) -> XResult<SmoothSphereHalfSpaceParams> {
    let geometry = |sock: &str| -> XResult<(BodyIdFrame, ContactShape)> {
        let path = socket(f, sock, sock).ok_or_else(|| err(f, format!("SmoothSphereHalfSpaceForce without socket '{sock}'")))?;
        let gname = path.trim_end_matches('/').rsplit('/').next().unwrap_or(path);
        contact_geometry(b, f, gname)
    };
    let ((sphere_body, x_bs), sphere) = geometry("sphere")?;
    let ContactShape::Sphere { radius_m } = sphere else {
        return Err(err(f, "socket 'sphere' must name a ContactSphere"));
    };
    let ((half_space_body, half_space_in_body), half) = geometry("half_space")?;
    if half != ContactShape::HalfSpace {
        return Err(err(f, "socket 'half_space' must name a ContactHalfSpace"));
    }
    let transition_velocity_mps = prop_f64_or(f, "transition_velocity", 0.01)?;
    if !(transition_velocity_mps > 0.0 && transition_velocity_mps.is_finite()) {
        return Err(err(f, format!("transition_velocity must be positive and finite, is {transition_velocity_mps}")));
    }
    let dissipation = prop_f64_or(f, "dissipation", 0.0)?;
    let hunt_crossley_smoothing = prop_f64_or(f, "hunt_crossley_smoothing", 50.0)?;
    // The Hunt-Crossley smoothing multiplies 2/(3 dissipation): with both zero Simbody's force is
    // 0 * inf = NaN, so the pair is refused here instead of giving NaN forces.
    if dissipation == 0.0 && hunt_crossley_smoothing == 0.0 {
        return Err(err(f, "hunt_crossley_smoothing must be non-zero when dissipation is 0 (OpenSim's force is NaN then)"));
    }
    Ok(SmoothSphereHalfSpaceParams {
        sphere_body,
        // Simbody takes the sphere location only (its orientation does not matter).
        sphere_centre_m: x_bs.translation_m,
        radius_m,
        half_space_body,
        half_space_in_body,
        stiffness: prop_f64_or(f, "stiffness", 1.0)?,
        dissipation,
        static_friction: prop_f64_or(f, "static_friction", 0.0)?,
        dynamic_friction: prop_f64_or(f, "dynamic_friction", 0.0)?,
        viscous_friction: prop_f64_or(f, "viscous_friction", 0.0)?,
        transition_velocity_mps,
        constant_contact_force: prop_f64_or(f, "constant_contact_force", 1e-5)?,
        hertz_smoothing: prop_f64_or(f, "hertz_smoothing", 300.0)?,
        hunt_crossley_smoothing,
    })
}

/// Parses a Lepton expression property with the given variables; errors name the element.
fn expression_prop(node: Node, tag: &str, variables: &[&str]) -> XResult<crate::math::expression::Expression> {
    let c = child(node, tag);
    let text = c.and_then(|c| c.text()).map(str::trim).filter(|t| !t.is_empty()).unwrap_or("0");
    crate::math::expression::Expression::parse(text, variables).map_err(|e| err(c.unwrap_or(node), format!("'{text}': {e}")))
}

fn coordinate_of(b: &Builder, f: Node) -> XResult<crate::ids::CoordId> {
    let cn = prop_text(f, "coordinate").filter(|s| !s.is_empty()).ok_or_else(|| err(f, format!("{} without <coordinate>", tag_name(f))))?;
    b.coord(f, cn)
}

/// `SpringGeneralizedForce`.
pub fn spring_generalized(b: &Builder, f: Node) -> XResult<SpringGeneralizedForceParams> {
    Ok(SpringGeneralizedForceParams {
        coord: coordinate_of(b, f)?,
        stiffness: prop_f64_or(f, "stiffness", 0.0)?,
        rest_length: prop_f64_or(f, "rest_length", 0.0)?,
        viscosity: prop_f64_or(f, "viscosity", 0.0)?,
    })
}

/// `ExpressionBasedCoordinateForce` (variables `q`, `qdot`).
pub fn expression_coordinate(b: &Builder, f: Node) -> XResult<ExpressionCoordinateForceParams> {
    Ok(ExpressionCoordinateForceParams { coord: coordinate_of(b, f)?, expression: expression_prop(f, "expression", &["q", "qdot"])? })
}

/// `Ligament` parameters (the path is read by the caller).
pub fn ligament(f: Node) -> XResult<LigamentParams> {
    let resting = prop_f64(f, "resting_length")?.ok_or_else(|| err(f, "<resting_length> must be given"))?;
    if resting <= 0.0 || !resting.is_finite() {
        return Err(err(f, format!("resting_length must be positive and finite, is {resting}")));
    }
    let curve = match super::functions::function_prop(f, "force_length_curve")? {
        Some(c) => c,
        // OpenSim's default is the RigidTendonMuscle passive force-length spline.
        None => RigidTendonParams::default().passive_force_length_curve,
    };
    Ok(LigamentParams { resting_length_m: resting, pcsa_force_n: prop_f64_or(f, "pcsa_force", 0.0)?, force_length_curve: curve })
}

/// Three functions of a `FunctionSet` property (`None` if absent or empty).
fn function_triple(f: Node, prop: &str) -> XResult<Option<Box<[crate::math::function::Function; 3]>>> {
    let Some(set) = object_prop(f, prop).or_else(|| elements(f).find(|c| c.attribute("name") == Some(prop))) else { return Ok(None) };
    let funcs = set_objects(set);
    match funcs.len() {
        0 => Ok(None),
        3 => Ok(Some(Box::new([
            super::functions::parse_function(funcs[0])?,
            super::functions::parse_function(funcs[1])?,
            super::functions::parse_function(funcs[2])?,
        ]))),
        n => Err(err(set, format!("{prop} needs 3 functions (x, y, z), has {n}"))),
    }
}

/// `PrescribedForce`.
pub fn prescribed(b: &mut Builder, f: Node, owner: &str) -> XResult<PrescribedForceParams> {
    b.frames.add_owned_frames(owner, f)?;
    let s = socket(f, "frame", "body").ok_or_else(|| err(f, "PrescribedForce without a frame"))?;
    let fr = b.frame(f, owner, s)?;
    Ok(PrescribedForceParams {
        body: fr.body,
        frame_in_body: fr.in_body,
        force_is_global: prop_bool(f, "forceIsGlobal")?.unwrap_or(true),
        point_is_global: prop_bool(f, "pointIsGlobal")?.unwrap_or(false),
        force: function_triple(f, "forceFunctions")?,
        point: function_triple(f, "pointFunctions")?,
        torque: function_triple(f, "torqueFunctions")?,
    })
}

/// `ExpressionBasedBushingForce`.
pub fn expression_bushing(b: &mut Builder, f: Node, owner: &str) -> XResult<ExpressionBushingParams> {
    let (f1, f2) = linker_frames(b, f, owner)?;
    if f1.body == f2.body {
        return Err(err(f, "frame1 and frame2 are on the same body"));
    }
    let vars = ["theta_x", "theta_y", "theta_z", "delta_x", "delta_y", "delta_z"];
    let e = |tag: &str| expression_prop(f, tag, &vars);
    Ok(ExpressionBushingParams {
        bushing: BushingParams {
            body1: f1.body,
            frame1: f1.in_body,
            body2: f2.body,
            frame2: f2.in_body,
            rotational_stiffness: Vec3::zeros(),
            translational_stiffness: Vec3::zeros(),
            rotational_damping: vec3_or_zero(f, "rotational_damping")?,
            translational_damping: vec3_or_zero(f, "translational_damping")?,
        },
        expressions: Box::new([e("Mx_expression")?, e("My_expression")?, e("Mz_expression")?, e("Fx_expression")?, e("Fy_expression")?, e("Fz_expression")?]),
    })
}
