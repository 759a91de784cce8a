//! OpenSim 4.6's ModelScaler: scale factors from marker-pair measurements and manual factors
//! (in `scaling_order`), then `Model::scale` on the in-memory [`Model`].
//!
//! What 4.6 scales, each by the factors of the body its frame is fixed to (`getScaleFactors` of
//! the base frame):
//! - body mass centres; joint parent and child frame translations (PhysicalOffsetFrame);
//! - CustomJoint translation functions other than `LinearFunction(1, 0)`, by
//!   `|axis| . s(parent body)` (wrapped in, or multiplied into, a `MultiplierFunction`);
//! - the `scale_factor` of a CoordinateCouplerConstraint whose dependent coordinate is
//!   translational (uniform factors only);
//! - fixed and conditional path point locations; each function of a MovingPathPoint by the
//!   factor of its axis (a `MultiplierFunction`);
//! - wrap object translations, and their sizes from the factors along the surface's own axes
//!   (cylinder radius by the mean of the x and y axis factors, length by z; ellipsoid
//!   dimensions per axis; sphere radius by the mean factor; torus radii by the x/y mean);
//! - marker locations;
//! - mass and inertia (`Body::scaleInertialProperties`): mass times `|sx sy sz|` unless
//!   `preserve_mass_distribution`; inertia by `s^2` (and the mass factor) for uniform factors,
//!   otherwise through OpenSim's cylinder approximation; then, for a subject mass > 0, every
//!   mass and inertia times `subject mass / total mass`;
//! - post-scale (`ActivationFiberLengthMuscle`, `Millard2012EquilibriumMuscle`, and the
//!   deprecated muscles): optimal fiber and tendon slack lengths times `L / L0`, the path length
//!   at the default pose after and before scaling (if `L0 > 0`); a `RigidTendonMuscle` keeps
//!   its lengths (4.6's `Muscle` has no post-scale); PathSpring and Ligament resting lengths
//!   the same way.
//!
//! The default pose is the coordinates' default values (4.6 assembles it; sinew requires the
//! default pose to satisfy the model's constraints and says so otherwise).

use super::setup::{ModelScalerSetup, ScalingStep};
use super::ScaleError;
use sinew_kinematics::path::{CompiledPath, PathData};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::ids::BodyId;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::math::function::Function;
use sinew_model::math::spatial::{Mat3, Vec3};
use sinew_model::model::*;
use std::path::Path;

/// A measurement's result.
#[derive(Clone, Debug)]
pub struct MeasurementResult {
    /// Measurement name.
    pub name: String,
    /// Per pair: (model distance in the default pose, mean trial distance), m.
    pub pairs: Vec<(f64, f64)>,
    /// Mean of `trial / model` over the pairs.
    pub factor: f64,
}

/// The scale factors of every body (index = body id; ground stays 1).
#[derive(Clone, Debug)]
pub struct ScaleFactors {
    /// Factors along the body's x, y, z axes.
    pub per_body: Vec<Vec3>,
    /// The measurements applied, in order.
    pub measurements: Vec<MeasurementResult>,
}

/// OpenSim's `MarkerData::findFrameRange`: the last frame at or before `t0` (else the first)
/// to the first frame from there at or after `t1` (else the last).
pub fn find_frame_range(time_s: &[f64], t0: f64, t1: f64) -> (usize, usize) {
    let n = time_s.len();
    let start = (0..n).rev().find(|&i| time_s[i] <= t0).unwrap_or(0);
    let end = (start..n).find(|&i| time_s[i] >= t1).unwrap_or(n.saturating_sub(1));
    (start, end)
}

/// Coordinates of the default pose; errors if it violates a coupler constraint (4.6 would
/// assemble) or the model has a constraint sinew cannot check here.
pub fn default_pose(model: &Model) -> Result<Vec<f64>, ScaleError> {
    let q = model.default_q();
    for c in &model.constraints {
        match c {
            Constraint::CoordinateCoupler { name, independent, dependent, function, scale } => {
                let x: Vec<f64> = independent.iter().map(|i| q[i.idx()]).collect();
                let want = scale * if x.len() == 1 { function.eval(x[0]).value } else { function.eval_multi(&x, &mut vec![0.0; x.len()]) };
                if (q[dependent.idx()] - want).abs() > 1e-12 {
                    return Err(ScaleError::Unsupported(format!(
                        "the default pose of model '{}' violates CoordinateCouplerConstraint '{name}' ({} = {} but the constraint gives {want}); OpenSim would assemble it, sinew scales only models whose default pose satisfies their constraints",
                        model.name, model.coordinates[dependent.idx()].name, q[dependent.idx()]
                    )));
                }
            }
            other => {
                return Err(ScaleError::Unsupported(format!(
                    "scaling a model with a {} constraint ('{}') is not supported",
                    constraint_kind(other),
                    other.name()
                )));
            }
        }
    }
    Ok(q)
}

fn constraint_kind(c: &Constraint) -> &'static str {
    match c {
        Constraint::Point { .. } => "PointConstraint",
        Constraint::Weld { .. } => "WeldConstraint",
        Constraint::PointOnLine { .. } => "PointOnLineConstraint",
        Constraint::CoordinateCoupler { .. } => "CoordinateCouplerConstraint",
    }
}

/// Computes the scale factors of `setup` for `model` (markers as they are after the
/// GenericModelMaker), reading the static trial `trial` when measurements are used.
/// `setup_file` names errors.
///
/// A body scale or manual scale naming no body of the model is ignored by OpenSim 4.6 (the
/// shipped gait2354 setup scales `patella_r`, which that model lacks): sinew records a note
/// naming the file, line and element in `notes`, or, with `strict`, returns that as an error.
pub fn compute_scale_factors(
    model: &Model,
    setup: &ModelScalerSetup,
    setup_file: &Path,
    trial: Option<&MarkerTrajectories>,
    strict: bool,
    notes: &mut Vec<String>,
) -> Result<ScaleFactors, ScaleError> {
    let at = |line: u32, element: &str, message: String| ScaleError::Setup { path: setup_file.to_path_buf(), line, element: element.to_string(), message };
    let mut per_body = vec![Vec3::repeat(1.0); model.bodies.len()];
    let mut measurements = Vec::new();
    let unknown = |name: &str, line: u32, element: &str| at(line, element, format!("model '{}' has no body '{name}'", model.name));
    // Names are checked before anything is computed, whatever the order.
    for m in setup.measurements.iter().filter(|m| m.apply) {
        for b in &m.bodies {
            if model.body_id(&b.body).is_none() {
                let e = unknown(&b.body, b.line, &format!("<BodyScale name=\"{}\">", b.body));
                if strict {
                    return Err(e);
                }
                notes.push(format!("{e}; ignored, as OpenSim 4.6 ignores it"));
            }
        }
    }
    for s in setup.manual_scales.iter().filter(|s| s.apply) {
        if model.body_id(&s.segment).is_none() {
            let e = unknown(&s.segment, s.line, "<Scale>");
            if strict {
                return Err(e);
            }
            notes.push(format!("{e}; ignored, as OpenSim 4.6 ignores it"));
        }
        if !s.factors.iter().all(|f| f.is_finite()) {
            return Err(at(s.line, "<Scale>", format!("scale factors of '{}' must be finite", s.segment)));
        }
    }
    let tree = Tree::new(model);
    let mut kin = KinematicsData::new(&tree);
    let q = default_pose(model)?;
    kin.update_positions(&tree, &q);
    for step in &setup.scaling_order {
        match step {
            ScalingStep::Measurements => {
                for m in setup.measurements.iter().filter(|m| m.apply) {
                    let element = format!("<Measurement name=\"{}\">", m.name);
                    let trial = trial.ok_or_else(|| at(setup.line, "<ModelScaler>", "measurements are used but <marker_file> is not set".into()))?;
                    if m.pairs.is_empty() {
                        // 4.6 warns and skips a measurement without pairs.
                        continue;
                    }
                    let mut pairs = Vec::new();
                    let mut factor = 0.0;
                    for ([a, b], line) in &m.pairs {
                        let model_m = {
                            let mk = |n: &str| {
                                model.markers.iter().find(|k| k.name == n).ok_or_else(|| {
                                    at(
                                        *line,
                                        &element,
                                        format!("marker '{n}' of this measurement is not a marker of model '{}' (nor of the marker set file)", model.name),
                                    )
                                })
                            };
                            let (ma, mb) = (mk(a)?, mk(b)?);
                            let pa = kin.station_in_ground(tree.node_of(ma.body), &ma.location_m);
                            let pb = kin.station_in_ground(tree.node_of(mb.body), &mb.location_m);
                            (pa - pb).norm()
                        };
                        let trial_m = trial_distance(trial, a, b, setup.time_range_s).map_err(|msg| at(*line, &element, msg))?;
                        if !(model_m > 0.0) {
                            return Err(at(*line, &element, format!("markers '{a}' and '{b}' coincide on the model: no scale factor follows")));
                        }
                        factor += trial_m / model_m;
                        pairs.push((model_m, trial_m));
                    }
                    factor /= m.pairs.len() as f64;
                    for bs in &m.bodies {
                        let Some(b) = model.body_id(&bs.body) else { continue };
                        for k in 0..3 {
                            if bs.axes[k] {
                                per_body[b.idx()][k] = factor;
                            }
                        }
                    }
                    measurements.push(MeasurementResult { name: m.name.clone(), pairs, factor });
                }
            }
            ScalingStep::ManualScale => {
                for s in setup.manual_scales.iter().filter(|s| s.apply) {
                    let Some(b) = model.body_id(&s.segment) else { continue };
                    per_body[b.idx()] = Vec3::new(s.factors[0], s.factors[1], s.factors[2]);
                }
            }
        }
    }
    Ok(ScaleFactors { per_body, measurements })
}

/// Mean distance between two trial markers over the frames of `time_range_s`
/// (`findFrameRange`); errors name the file, the data row and the marker.
fn trial_distance(trial: &MarkerTrajectories, a: &str, b: &str, time_range_s: (f64, f64)) -> Result<f64, String> {
    let file = trial.path.display();
    let ia = trial.marker_index(a).ok_or_else(|| format!("marker '{a}' of this measurement is not in the static trial {file}"))?;
    let ib = trial.marker_index(b).ok_or_else(|| format!("marker '{b}' of this measurement is not in the static trial {file}"))?;
    if time_range_s.0 > time_range_s.1 {
        return Err(format!("time_range starts ({} s) after it ends ({} s)", time_range_s.0, time_range_s.1));
    }
    let (i0, i1) = find_frame_range(&trial.time_s, time_range_s.0, time_range_s.1);
    let mut sum = 0.0;
    for i in i0..=i1 {
        let row = &trial.positions_m[i];
        match (row[ia], row[ib]) {
            (Some(pa), Some(pb)) => sum += (pb - pa).norm(),
            (pa, _) => {
                let missing = if pa.is_none() { a } else { b };
                return Err(format!(
                    "{file}: data row {} (frame {}, t = {} s) has no position (NaN) for marker '{missing}', inside the averaged time range; OpenSim 4.6 would skip the whole measurement",
                    i + 1,
                    trial.frame[i],
                    trial.time_s[i]
                ));
            }
        }
    }
    Ok(sum / (i1 - i0 + 1) as f64)
}

/// What [`scale_model`] changed besides the model, for the report.
#[derive(Clone, Debug, Default)]
pub struct ScaleReport {
    /// Total mass before the subject-mass correction, kg.
    pub mass_after_geometry_kg: f64,
    /// The subject-mass factor applied to all masses and inertias (1 if none).
    pub mass_factor: f64,
    /// Per path force: (force index, path length at the default pose before, after), m.
    pub path_lengths_m: Vec<(usize, f64, f64)>,
}

fn path_lengths(model: &Model, q: &[f64]) -> Vec<(usize, f64)> {
    let tree = Tree::new(model);
    let mut kin = KinematicsData::new(&tree);
    kin.update_positions(&tree, q);
    let mut out = Vec::new();
    for (i, f) in model.forces.iter().enumerate() {
        if let Some(p) = f.kind.path() {
            let cp = CompiledPath::new(model, &tree, p);
            let mut d = PathData::new(&cp, tree.nu);
            d.compute_geometry(model, &cp, &kin, q);
            out.push((i, d.length_m));
        }
    }
    out
}

fn scale_function(f: &mut Function, s: f64) {
    match f {
        Function::Multiplier { scale, .. } => *scale *= s,
        other => {
            let inner = std::mem::replace(other, Function::Constant(0.0));
            *other = Function::Multiplier { scale: s, inner: Box::new(inner) };
        }
    }
}

/// Local scale of a surface axis: `|column_k(R) (.) s|`.
fn axis_scale(r: &Mat3, k: usize, s: &Vec3) -> f64 {
    r.column(k).component_mul(s).norm()
}

/// OpenSim 4.6's `Body::scaleInertialProperties(scaleFactors, scaleMass)`.
pub fn scale_inertial_properties(body: &mut Body, s: &Vec3, scale_mass: bool) {
    let unscaled_mass = body.mass_kg;
    let mass_factor = (s[0] * s[1] * s[2]).abs();
    if scale_mass {
        body.mass_kg *= mass_factor;
    }
    let mass = body.mass_kg;
    let mut i = body.inertia_com_kgm2;
    let eq = |a: f64, b: f64| is_numerically_equal(a, b);
    if mass <= f64::EPSILON {
        i *= 0.0;
    } else if eq(s[0], s[1]) && eq(s[1], s[2]) {
        if scale_mass {
            i *= mass_factor;
        }
        i *= s[0] * s[0];
    } else {
        let axis = if i[(0, 0)] <= i[(1, 1)] {
            if i[(0, 0)] <= i[(2, 2)] {
                0
            } else {
                2
            }
        } else if i[(1, 1)] <= i[(2, 2)] {
            1
        } else {
            2
        };
        let term = 2.0 * i[(axis, axis)] / unscaled_mass;
        let radius = if term < 0.0 { 0.0 } else { term.sqrt() };
        let oa = if axis == 0 { 1 } else { 0 };
        let term = 12.0 * (i[(oa, oa)] - 0.25 * unscaled_mass * radius * radius) / unscaled_mass;
        let mut length = if term < 0.0 { 0.0 } else { term.sqrt() };
        length *= s[axis];
        let (a, b) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let rad_sqr = radius * s[a] * radius * s[b];
        let side = mass * ((length * length / 12.0) + 0.25 * rad_sqr);
        for k in 0..3 {
            i[(k, k)] = if k == axis { 0.5 * mass * rad_sqr } else { side };
        }
        for (r, c) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
            i[(r, c)] *= s[r] * s[c];
        }
        if scale_mass {
            for (r, c) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
                i[(r, c)] *= mass_factor;
            }
        }
    }
    body.inertia_com_kgm2 = i;
}

/// SimTK's `isNumericallyEqual(a, b)` at the default tolerance (`SignificantReal`, relative to
/// the larger magnitude when it exceeds 1).
fn is_numerically_equal(a: f64, b: f64) -> bool {
    let tol = f64::EPSILON.powf(7.0 / 8.0);
    let scale = a.abs().max(b.abs());
    if scale <= 1.0 {
        (a - b).abs() <= tol
    } else {
        (a - b).abs() <= tol * scale
    }
}

/// Applies OpenSim 4.6's `Model::scale(state, scaleSet, preserveMassDist, finalMass)` to
/// `model`; `subject_mass_kg <= 0` keeps the scaled masses.
pub fn scale_model(model: &mut Model, factors: &ScaleFactors, preserve_mass_distribution: bool, subject_mass_kg: f64) -> Result<ScaleReport, ScaleError> {
    let s = &factors.per_body;
    if s.len() != model.bodies.len() {
        return Err(ScaleError::Unsupported(format!("{} scale factors for {} bodies", s.len(), model.bodies.len())));
    }
    let q = default_pose(model)?;
    let before = path_lengths(model, &q);
    let unit = |b: BodyId| s[b.idx()] == Vec3::repeat(1.0);
    // Bodies: mass centres.
    for (i, b) in model.bodies.iter_mut().enumerate() {
        b.mass_center_m = b.mass_center_m.component_mul(&s[i]);
    }
    // Joints: offset frames, translation functions, joints whose own geometry would scale.
    let motion: Vec<MotionType> = model.coordinates.iter().map(|c| c.motion_type).collect();
    for j in model.joints.iter_mut() {
        let sp = s[j.parent.idx()];
        j.parent_frame.translation_m = j.parent_frame.translation_m.component_mul(&sp);
        j.child_frame.translation_m = j.child_frame.translation_m.component_mul(&s[j.child.idx()]);
        match &mut j.kind {
            JointKind::Custom(st) => {
                for ax in st.axes[3..].iter_mut() {
                    if let Function::Linear(c) = &ax.function {
                        if c.len() == 2 && c[0] == 1.0 && c[1] == 0.0 {
                            continue;
                        }
                    }
                    let f = ax.axis.abs().dot(&sp);
                    scale_function(&mut ax.function, f);
                    if ax.coords.is_empty() {
                        // As the reader holds a coordinate-free axis: the constant value.
                        ax.function = Function::Constant(ax.function.eval(0.0).value);
                    }
                }
            }
            JointKind::Ellipsoid { .. } | JointKind::Scapulothoracic { .. } if sp != Vec3::repeat(1.0) => {
                return Err(ScaleError::Unsupported(format!("scaling a {} ('{}') is not supported", j.type_name, j.name)));
            }
            _ => {}
        }
    }
    for c in model.constraints.iter_mut() {
        if let Constraint::CoordinateCoupler { name, dependent, scale, .. } = c {
            if motion[dependent.idx()] != MotionType::Translational {
                continue;
            }
            let j = &model.joints[model.coordinates[dependent.idx()].joint.idx()];
            let f = s[j.parent.idx()];
            if f[0] != f[1] || f[0] != f[2] {
                return Err(ScaleError::Unsupported(format!(
                    "CoordinateCouplerConstraint '{name}': non-uniform scaling of a coupler constraint is not implemented (as in OpenSim 4.6)"
                )));
            }
            *scale *= f[0];
        }
    }
    // Paths.
    for force in model.forces.iter_mut() {
        let name = force.name.clone();
        let path = match &mut force.kind {
            ForceKind::Muscle { path, .. } | ForceKind::PathSpring { path, .. } | ForceKind::PathActuator { path, .. } | ForceKind::Ligament { path, .. } => {
                path
            }
            ForceKind::Bushing(b) if !(unit(b.body1) && unit(b.body2)) => {
                return Err(ScaleError::Unsupported(format!("scaling the BushingForce '{name}' is not supported")));
            }
            _ => continue,
        };
        for p in path.points.iter_mut() {
            let f = s[p.body.idx()];
            match &mut p.kind {
                PathPointKind::Fixed { location_m } | PathPointKind::Conditional { location_m, .. } => *location_m = location_m.component_mul(&f),
                PathPointKind::Moving { functions, frame_in_body, .. } => {
                    if *frame_in_body != sinew_model::math::spatial::Transform::identity() && f != Vec3::repeat(1.0) {
                        return Err(ScaleError::Unsupported(format!(
                            "MovingPathPoint '{}' of '{name}' on an offset frame: scaling it is not supported",
                            p.name
                        )));
                    }
                    for (k, func) in functions.iter_mut().enumerate() {
                        scale_function(func, f[k]);
                    }
                }
            }
        }
    }
    // Wrap objects.
    for w in model.wrap_objects.iter_mut() {
        let f = s[w.body.idx()];
        let r = w.frame_in_body.rotation;
        w.frame_in_body.translation_m = w.frame_in_body.translation_m.component_mul(&f);
        w.shape = match w.shape {
            WrapShape::Cylinder { radius_m, length_m } => {
                WrapShape::Cylinder { radius_m: radius_m * ((axis_scale(&r, 0, &f) + axis_scale(&r, 1, &f)) * 0.5), length_m: length_m * axis_scale(&r, 2, &f) }
            }
            WrapShape::Ellipsoid { dimensions_m } => WrapShape::Ellipsoid {
                dimensions_m: Vec3::new(
                    dimensions_m[0] * axis_scale(&r, 0, &f),
                    dimensions_m[1] * axis_scale(&r, 1, &f),
                    dimensions_m[2] * axis_scale(&r, 2, &f),
                ),
            },
            WrapShape::Sphere { radius_m } => WrapShape::Sphere { radius_m: radius_m * (f.sum() / 3.0) },
            WrapShape::Torus { inner_radius_m, outer_radius_m } => {
                let k = (axis_scale(&r, 0, &f) + axis_scale(&r, 1, &f)) * 0.5;
                WrapShape::Torus { inner_radius_m: inner_radius_m * k, outer_radius_m: outer_radius_m * k }
            }
        };
    }
    for m in model.markers.iter_mut() {
        m.location_m = m.location_m.component_mul(&s[m.body.idx()]);
    }
    // Inertial properties, then the subject mass.
    for (i, b) in model.bodies.iter_mut().enumerate().skip(1) {
        scale_inertial_properties(b, &s[i], !preserve_mass_distribution);
    }
    let total: f64 = model.bodies.iter().skip(1).map(|b| b.mass_kg).sum();
    let mut report = ScaleReport { mass_after_geometry_kg: total, mass_factor: 1.0, path_lengths_m: Vec::new() };
    if subject_mass_kg > 0.0 && total > 0.0 {
        let k = subject_mass_kg / total;
        for b in model.bodies.iter_mut().skip(1) {
            b.mass_kg *= k;
            b.inertia_com_kgm2 *= k;
        }
        report.mass_factor = k;
    }
    // Post-scale.
    let after = path_lengths(model, &q);
    for ((i, l0), (_, l1)) in before.into_iter().zip(after) {
        report.path_lengths_m.push((i, l0, l1));
        if !(l0 > 0.0) {
            continue;
        }
        let k = l1 / l0;
        match &mut model.forces[i].kind {
            ForceKind::Muscle { params, .. } if !matches!(params.law, MuscleLaw::RigidTendon(_)) => {
                params.optimal_fiber_length_m *= k;
                params.tendon_slack_length_m *= k;
            }
            ForceKind::PathSpring { resting_length_m, .. } => *resting_length_m *= k,
            ForceKind::Ligament { params, .. } => params.resting_length_m *= k,
            _ => {}
        }
    }
    Ok(report)
}
