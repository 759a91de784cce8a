//! Wrap objects and `GeometryPath`s (points, conditional and moving points, path wraps).

use super::bodies::Builder;
use super::functions::function_prop;
use super::xml::*;
use crate::ids::*;
use crate::math::function::Function;
use crate::math::spatial::{Transform, Vec3};
use crate::model::*;
use roxmltree::Node;

/// Reads the `WrapObjectSet` of ground and of every body.
pub fn read_wrap_objects(b: &mut Builder) -> XResult<()> {
    for (i, node) in b.body_nodes.clone().into_iter().enumerate() {
        let Some(node) = node else { continue };
        let Some(set) = child(node, "WrapObjectSet") else { continue };
        for w in set_objects(set) {
            let wo = read_wrap_object(w, BodyId(i as u32))?;
            if b.wrap_objects.iter().any(|o| o.name == wo.name) {
                return Err(err(w, format!("duplicate wrap object name '{}'", wo.name)));
            }
            b.wrap_objects.push(wo);
        }
    }
    Ok(())
}

fn positive(node: Node, tag: &str, default: f64) -> XResult<f64> {
    let v = prop_f64_or(node, tag, default)?;
    if !(v > 0.0) || !v.is_finite() {
        return Err(err(node, format!("<{tag}> must be a positive number, is {v}")));
    }
    Ok(v)
}

fn read_wrap_object(w: Node, body: BodyId) -> XResult<WrapObject> {
    let shape = match w.tag_name().name() {
        "WrapCylinder" => WrapShape::Cylinder { radius_m: positive(w, "radius", 1.0)?, length_m: positive(w, "length", 1.0)? },
        "WrapSphere" => WrapShape::Sphere { radius_m: positive(w, "radius", 0.05)? },
        "WrapEllipsoid" => {
            let d = prop_vec3(w, "dimensions")?.unwrap_or_else(|| Vec3::new(0.05, 0.05, 0.05));
            if d.iter().any(|v| !(*v > 0.0) || !v.is_finite()) {
                return Err(err(w, "<dimensions> must be three positive numbers"));
            }
            WrapShape::Ellipsoid { dimensions_m: d }
        }
        "WrapTorus" => WrapShape::Torus { inner_radius_m: positive(w, "inner_radius", 0.01)?, outer_radius_m: positive(w, "outer_radius", 0.05)? },
        other => return Err(err(w, format!("wrap object type '{other}' is not supported (supported: WrapCylinder, WrapSphere, WrapEllipsoid, WrapTorus)"))),
    };
    let rot = prop_vec3(w, "xyz_body_rotation")?.unwrap_or_else(Vec3::zeros);
    let tr = prop_vec3(w, "translation")?.unwrap_or_else(Vec3::zeros);
    let q = prop_text(w, "quadrant").unwrap_or("all");
    let quadrant = match q {
        "" | "all" | "Unassigned" | "unassigned" => Quadrant::All,
        "x" | "+x" | "X" | "+X" => Quadrant::Axis { axis: 0, positive: true },
        "-x" | "-X" => Quadrant::Axis { axis: 0, positive: false },
        "y" | "+y" | "Y" | "+Y" => Quadrant::Axis { axis: 1, positive: true },
        "-y" | "-Y" => Quadrant::Axis { axis: 1, positive: false },
        "z" | "+z" | "Z" | "+Z" => Quadrant::Axis { axis: 2, positive: true },
        "-z" | "-Z" => Quadrant::Axis { axis: 2, positive: false },
        other => return Err(err(w, format!("quadrant '{other}' is not one of all, x, +x, -x, y, +y, -y, z, +z, -z"))),
    };
    Ok(WrapObject {
        name: name(w).to_string(),
        body,
        frame_in_body: Transform::from_xyz_euler(rot, tr),
        shape,
        quadrant,
        active: prop_bool(w, "active")?.unwrap_or(true),
    })
}

/// Reads the path of a path-based force element (`GeometryPath` child, 4.5+ `<GeometryPath name="path">`,
/// or the 1.x `MusclePointSet`/`MuscleWrapSet` directly in the force).
pub fn read_path(b: &Builder, force: Node, owner_path: &str) -> XResult<GeometryPath> {
    let gp = elements(force).find(|c| c.tag_name().name() == "GeometryPath").or_else(|| object_prop(force, "path"));
    let holder = gp.unwrap_or(force);
    let point_set = child(holder, "PathPointSet").or_else(|| child(holder, "MusclePointSet"));
    let wrap_set = child(holder, "PathWrapSet").or_else(|| child(holder, "MuscleWrapSet"));
    let Some(point_set) = point_set else {
        return Err(err(force, "has no path (no GeometryPath/PathPointSet)"));
    };
    let path_owner = format!("{owner_path}/path");
    let mut path = GeometryPath::default();
    for p in set_objects(point_set) {
        path.points.push(read_point(b, p, &path_owner)?);
    }
    if path.points.len() < 2 {
        return Err(err(point_set, format!("a path needs at least 2 points, has {}", path.points.len())));
    }
    if let Some(ws) = wrap_set {
        for w in set_objects(ws) {
            if !matches!(w.tag_name().name(), "PathWrap" | "MuscleWrap") {
                return Err(err(w, "expected a <PathWrap>"));
            }
            let wname = prop_text(w, "wrap_object").unwrap_or("");
            let wrap = b
                .wrap_objects
                .iter()
                .position(|o| o.name == wname)
                .map(|i| WrapId(i as u32))
                .ok_or_else(|| err(w, format!("refers to wrap object '{wname}', which the model does not have")))?;
            let method = match prop_text(w, "method").unwrap_or("hybrid") {
                "hybrid" | "" => WrapMethod::Hybrid,
                "midpoint" => WrapMethod::Midpoint,
                "axial" => WrapMethod::Axial,
                other => return Err(err(w, format!("method '{other}' is not hybrid, midpoint or axial"))),
            };
            let range = match child(w, "range") {
                Some(r) => {
                    let v = numbers(r)?;
                    if v.len() != 2 {
                        return Err(err(r, "range needs 2 numbers"));
                    }
                    [v[0] as i32, v[1] as i32]
                }
                None => [-1, -1],
            };
            path.wraps.push(PathWrap { wrap, method, range });
        }
    }
    Ok(path)
}

fn point_frame(b: &Builder, p: Node, owner: &str) -> XResult<(BodyId, Transform)> {
    if let Some(s) = socket_text(p, "parent_frame") {
        let f = b.frame(p, owner, s)?;
        return Ok((f.body, f.in_body));
    }
    if let Some(bn) = prop_text(p, "body") {
        return Ok((b.body(p, bn)?, Transform::identity()));
    }
    Err(err(p, "path point without a body (socket_parent_frame or <body>)"))
}

fn read_point(b: &Builder, p: Node, owner: &str) -> XResult<PathPoint> {
    let (body, frame) = point_frame(b, p, owner)?;
    let loc = prop_vec3(p, "location")?.unwrap_or_else(Vec3::zeros);
    let kind = match p.tag_name().name() {
        "PathPoint" | "MusclePoint" => PathPointKind::Fixed { location_m: frame.apply(&loc) },
        "ConditionalPathPoint" | "MuscleViaPoint" => {
            let cname = socket_text(p, "coordinate")
                .map(|t| t.rsplit('/').next().unwrap_or("").to_string())
                .or_else(|| prop_text(p, "coordinate").map(String::from))
                .ok_or_else(|| err(p, "ConditionalPathPoint without a coordinate"))?;
            let coord = b.coord(p, &cname)?;
            let r = prop_vec(p, "range", 2)?.unwrap_or(vec![0.0, 0.0]);
            PathPointKind::Conditional { location_m: frame.apply(&loc), coord, range: [r[0], r[1]] }
        }
        "MovingPathPoint" | "MovingMusclePoint" => {
            let mut coord: Option<CoordId> = None;
            let mut functions: Vec<Function> = Vec::new();
            for (fprop, old_prop) in [("x_location", "XAttachment"), ("y_location", "YAttachment"), ("z_location", "ZAttachment")].iter() {
                let f = match function_prop(p, fprop)? {
                    Some(f) => Some(f),
                    None => function_prop(p, old_prop)?,
                };
                let old = format!("{}_coordinate", &fprop[..1]);
                let cn = socket_text(p, &old)
                    .or_else(|| child(p, &old).and_then(|c| c.text()))
                    .map(|t| t.trim().rsplit('/').next().unwrap_or("").to_string())
                    .filter(|s| !s.is_empty());
                if let Some(cn) = cn {
                    let c = b.coord(p, &cn)?;
                    if coord.is_some_and(|c0| c0 != c) {
                        return Err(err(p, "MovingPathPoint coordinates must all be the same coordinate"));
                    }
                    coord = Some(c);
                }
                functions.push(f.unwrap_or(Function::Constant(0.0)));
            }
            let coord = coord.ok_or_else(|| err(p, "MovingPathPoint without a coordinate"))?;
            let functions: [Function; 3] = functions.try_into().expect("three axes");
            PathPointKind::Moving { coord, functions: Box::new(functions), frame_in_body: frame }
        }
        other => return Err(err(p, format!("path point type '{other}' is not supported (supported: PathPoint, ConditionalPathPoint, MovingPathPoint)"))),
    };
    Ok(PathPoint { name: name(p).to_string(), body, kind })
}
