//! `sinew inspect MODEL.osim`.

use anyhow::Result;
use sinew_model::io::osim::{load_osim_with, LoadOptions};
use sinew_model::{Constraint, ForceKind, JointKind, MotionType, PathPointKind, WrapShape};
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The `.osim` model.
    pub model: PathBuf,
    /// Read every muscle as this OpenSim class (e.g. `Thelen2003Muscle_Deprecated`), as OpenSim's renameType.
    #[arg(long)]
    pub muscle_type: Option<String>,
}

fn joint_kind(k: &JointKind) -> &'static str {
    match k {
        JointKind::Weld => "weld",
        JointKind::Pin => "pin",
        JointKind::Slider => "slider",
        JointKind::Universal => "universal",
        JointKind::Gimbal => "gimbal",
        JointKind::Ball => "ball",
        JointKind::Free => "free",
        JointKind::Planar => "planar",
        JointKind::Ellipsoid { .. } => "ellipsoid",
        JointKind::Custom(_) => "custom",
        JointKind::Scapulothoracic { .. } => "scapulothoracic",
    }
}

/// Prints the summary.
pub fn run(a: Args) -> Result<()> {
    let t0 = std::time::Instant::now();
    let m = load_osim_with(&a.model, &LoadOptions { muscle_type: a.muscle_type.clone() })?;
    super::common::warn_model(&m);
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    println!("model '{}' ({}; document version {}; loaded in {:.1} ms)", m.name, a.model.display(), m.document_version, load_ms);
    println!("gravity: {:?} m/s^2", m.gravity_mps2.as_slice());
    println!("\nbodies ({}):", m.bodies.len());
    for b in &m.bodies {
        println!("  {:<24} mass {:>9.4} kg   com [{:>8.4} {:>8.4} {:>8.4}] m", b.name, b.mass_kg, b.mass_center_m.x, b.mass_center_m.y, b.mass_center_m.z);
    }
    println!("\njoints ({}):", m.joints.len());
    for j in &m.joints {
        let coords: Vec<&str> = j.coord_ids().map(|c| m.coordinates[c.idx()].name.as_str()).collect();
        println!(
            "  {:<24} {:<20} {} -> {}   [{}]",
            j.name,
            format!("{} ({})", j.type_name, joint_kind(&j.kind)),
            m.bodies[j.parent.idx()].name,
            m.bodies[j.child.idx()].name,
            coords.join(", ")
        );
    }
    println!("\ncoordinates ({}):", m.coordinates.len());
    for c in &m.coordinates {
        let (unit, s) = match c.motion_type {
            MotionType::Rotational => ("deg", 180.0 / std::f64::consts::PI),
            MotionType::Translational => ("m", 1.0),
            MotionType::Coupled => ("(coupled)", 1.0),
        };
        let mut flags = Vec::new();
        if c.locked {
            flags.push("locked");
        }
        if c.clamped {
            flags.push("clamped");
        }
        if c.prescribed_function.is_some() {
            flags.push("prescribed");
        }
        if c.dependent {
            flags.push("dependent");
        }
        println!(
            "  {:<24} {:<13} default {:>9.3} range [{:>9.3}, {:>9.3}] {}  {}",
            c.name,
            format!("{:?}", c.motion_type).to_lowercase(),
            c.default_value * s,
            c.range[0] * s,
            c.range[1] * s,
            unit,
            flags.join(" ")
        );
    }
    println!("\nconstraints ({}):", m.constraints.len());
    for c in &m.constraints {
        match c {
            Constraint::Point { name, body1, body2, .. } => println!("  {name:<24} point  {} <-> {}", m.bodies[body1.idx()].name, m.bodies[body2.idx()].name),
            Constraint::Weld { name, body1, body2, .. } => println!("  {name:<24} weld   {} <-> {}", m.bodies[body1.idx()].name, m.bodies[body2.idx()].name),
            Constraint::CoordinateCoupler { name, independent, dependent, .. } => {
                let ind: Vec<&str> = independent.iter().map(|c| m.coordinates[c.idx()].name.as_str()).collect();
                println!("  {name:<24} coupler {} = f({})", m.coordinates[dependent.idx()].name, ind.join(", "))
            }
            Constraint::PointOnLine { name, line_body, follower_body, .. } => {
                println!("  {name:<24} point on line  {} on a line of {}", m.bodies[follower_body.idx()].name, m.bodies[line_body.idx()].name)
            }
        }
    }
    println!("\nwrap objects ({}):", m.wrap_objects.len());
    for w in &m.wrap_objects {
        let shape = match w.shape {
            WrapShape::Cylinder { radius_m, length_m } => format!("cylinder r={radius_m} m, length={length_m} m"),
            WrapShape::Sphere { radius_m } => format!("sphere r={radius_m} m"),
            WrapShape::Ellipsoid { dimensions_m } => format!("ellipsoid {:?} m", dimensions_m.as_slice()),
            WrapShape::Torus { inner_radius_m, outer_radius_m } => format!("torus r_in={inner_radius_m} m, r_out={outer_radius_m} m"),
        };
        println!("  {:<24} on {:<16} {}{}", w.name, m.bodies[w.body.idx()].name, shape, if w.active { "" } else { " (inactive)" });
    }
    let mut muscles = 0;
    let mut devices = 0;
    println!("\nmuscles:");
    for f in &m.forces {
        if let ForceKind::Muscle { path, params } = &f.kind {
            muscles += 1;
            let moving = path.points.iter().filter(|p| matches!(p.kind, PathPointKind::Moving { .. })).count();
            let cond = path.points.iter().filter(|p| matches!(p.kind, PathPointKind::Conditional { .. })).count();
            println!(
                "  {:<24} {:<30} Fmax {:>7.1} N  lopt {:.4} m  lts {:.4} m  {} points ({} moving, {} conditional), {} wraps{}",
                f.name,
                f.type_name,
                params.max_isometric_force_n,
                params.optimal_fiber_length_m,
                params.tendon_slack_length_m,
                path.points.len(),
                moving,
                cond,
                path.wraps.len(),
                if f.applies_force { "" } else { " (disabled)" }
            );
        }
    }
    println!("\ndevices, other actuators and passive forces:");
    for f in &m.forces {
        match &f.kind {
            ForceKind::PathSpring { path, resting_length_m, stiffness_npm, dissipation_spm } => {
                devices += 1;
                println!(
                    "  {:<24} PathSpring  k {stiffness_npm} N/m, rest {resting_length_m} m, dissipation {dissipation_spm} s/m, {} points, {} wraps",
                    f.name,
                    path.points.len(),
                    path.wraps.len()
                )
            }
            ForceKind::PathActuator { path, optimal_force_n, .. } => {
                devices += 1;
                println!("  {:<24} PathActuator optimal force {optimal_force_n} N, {} points, {} wraps", f.name, path.points.len(), path.wraps.len())
            }
            ForceKind::CoordinateActuator { coord, optimal_force, .. } => {
                devices += 1;
                println!("  {:<24} CoordinateActuator on {} optimal force {optimal_force}", f.name, m.coordinates[coord.idx()].name)
            }
            ForceKind::PointActuator(p) => {
                devices += 1;
                println!("  {:<24} PointActuator on {} optimal force {} N", f.name, m.bodies[p.body.idx()].name, p.optimal_force_n)
            }
            ForceKind::TorqueActuator(t) => {
                devices += 1;
                println!(
                    "  {:<24} TorqueActuator on {} / {} optimal force {} N m",
                    f.name,
                    m.bodies[t.body_a.idx()].name,
                    m.bodies[t.body_b.idx()].name,
                    t.optimal_force_nm
                )
            }
            ForceKind::Muscle { .. } => {}
            ForceKind::CoordinateLimit(p) => {
                devices += 1;
                println!("  {:<24} CoordinateLimitForce on {} [{}, {}]", f.name, m.coordinates[p.coord.idx()].name, p.lower_limit, p.upper_limit)
            }
            ForceKind::Bushing(p) => {
                devices += 1;
                println!("  {:<24} BushingForce {} <-> {}", f.name, m.bodies[p.body1.idx()].name, m.bodies[p.body2.idx()].name)
            }
            ForceKind::PointToPointSpring(p) => {
                devices += 1;
                println!(
                    "  {:<24} PointToPointSpring {} <-> {} k {} N/m, rest {} m",
                    f.name,
                    m.bodies[p.body1.idx()].name,
                    m.bodies[p.body2.idx()].name,
                    p.stiffness_npm,
                    p.rest_length_m
                )
            }
            ForceKind::HuntCrossley(p) => {
                devices += 1;
                let names: Vec<&str> = p.surfaces.iter().map(|s| s.name.as_str()).collect();
                println!("  {:<24} HuntCrossleyForce over {}", f.name, names.join(", "))
            }
            ForceKind::SpringGeneralized(p) => {
                devices += 1;
                println!(
                    "  {:<24} SpringGeneralizedForce on {} k {}, rest {}, viscosity {}",
                    f.name,
                    m.coordinates[p.coord.idx()].name,
                    p.stiffness,
                    p.rest_length,
                    p.viscosity
                )
            }
            ForceKind::ExpressionCoordinate(p) => {
                devices += 1;
                println!("  {:<24} ExpressionBasedCoordinateForce on {}: {}", f.name, m.coordinates[p.coord.idx()].name, p.expression.text)
            }
            ForceKind::Ligament { path, params } => {
                devices += 1;
                println!(
                    "  {:<24} Ligament rest {} m, pcsa force {} N, {} points, {} wraps",
                    f.name,
                    params.resting_length_m,
                    params.pcsa_force_n,
                    path.points.len(),
                    path.wraps.len()
                )
            }
            ForceKind::Prescribed(p) => {
                devices += 1;
                println!("  {:<24} PrescribedForce on {}", f.name, m.bodies[p.body.idx()].name)
            }
            ForceKind::ExpressionBushing(p) => {
                devices += 1;
                println!("  {:<24} ExpressionBasedBushingForce {} <-> {}", f.name, m.bodies[p.bushing.body1.idx()].name, m.bodies[p.bushing.body2.idx()].name)
            }
            ForceKind::SmoothSphereHalfSpace(p) => {
                devices += 1;
                println!(
                    "  {:<24} SmoothSphereHalfSpaceForce sphere on {} <-> half space on {}",
                    f.name,
                    m.bodies[p.sphere_body.idx()].name,
                    m.bodies[p.half_space_body.idx()].name
                )
            }
            ForceKind::ClutchedPathSpring { path, params } => {
                devices += 1;
                println!(
                    "  {:<24} ClutchedPathSpring k {} N/m, dissipation {} s/m, relaxation {} s, initial stretch {} m, {} points, {} wraps",
                    f.name,
                    params.stiffness_npm,
                    params.dissipation_spm,
                    params.relaxation_time_constant_s,
                    params.initial_stretch_m,
                    path.points.len(),
                    path.wraps.len()
                )
            }
        }
    }
    println!(
        "\ncounts: {} bodies, {} joints, {} coordinates ({} unlocked), {} constraints, {} wrap objects, {} muscles, {} devices/actuators/passive forces, {} markers",
        m.bodies.len(),
        m.joints.len(),
        m.coordinates.len(),
        m.coordinates.iter().filter(|c| !c.locked).count(),
        m.constraints.len(),
        m.wrap_objects.len(),
        muscles,
        devices,
        m.markers.len()
    );
    Ok(())
}
