//! Parameters of the non-muscle force elements that depend on the state (springs, limits,
//! bushings, contact). Their force laws live in `sinew-dynamics` (`force/`).

use crate::ids::{BodyId, CoordId};
use crate::math::expression::Expression;
use crate::math::function::Function;
use crate::math::spatial::{Transform, Vec3};

/// `CoordinateLimitForce`: a stiff spring-damper that acts beyond a coordinate's limits.
/// Stored in coordinate units (rad or m); the file's per-degree values are converted
/// (OpenSim: limits, transition, stiffness and damping of rotational coordinates are in degrees).
#[derive(Clone, Debug, PartialEq)]
pub struct CoordinateLimitForceParams {
    /// The limited coordinate.
    pub coord: CoordId,
    /// Upper limit, rad or m.
    pub upper_limit: f64,
    /// Stiffness above the upper limit, N m/rad or N/m.
    pub upper_stiffness: f64,
    /// Lower limit, rad or m.
    pub lower_limit: f64,
    /// Stiffness below the lower limit, N m/rad or N/m.
    pub lower_stiffness: f64,
    /// Damping beyond the limits, N m s/rad or N s/m.
    pub damping: f64,
    /// Width over which the stiffness ramps in (smooth quintic step), rad or m.
    pub transition: f64,
    /// `compute_dissipation_energy` (adds a state in OpenSim; no effect on the force).
    pub compute_dissipation_energy: bool,
}

/// `BushingForce`: linear 6-DOF spring-damper between frame 1 (F) and frame 2 (M).
#[derive(Clone, Debug, PartialEq)]
pub struct BushingParams {
    /// Body of frame 1.
    pub body1: BodyId,
    /// Frame 1 in its body.
    pub frame1: Transform,
    /// Body of frame 2.
    pub body2: BodyId,
    /// Frame 2 in its body.
    pub frame2: Transform,
    /// Stiffness per body-fixed XYZ angle of frame 2 in frame 1, N m/rad.
    pub rotational_stiffness: Vec3,
    /// Stiffness per translation of frame 2's origin in frame 1 axes, N/m.
    pub translational_stiffness: Vec3,
    /// Damping per angle rate, N m s/rad.
    pub rotational_damping: Vec3,
    /// Damping per translation rate, N s/m.
    pub translational_damping: Vec3,
}

/// `PointToPointSpring`: linear spring between two stations.
#[derive(Clone, Debug, PartialEq)]
pub struct PointToPointSpringParams {
    /// First body.
    pub body1: BodyId,
    /// Point on body 1 in body 1's frame, m. As OpenSim (Simbody `TwoPointLinearSpring`),
    /// the `point1` value is taken in the base body even if `body1` names an offset frame.
    pub point1_m: Vec3,
    /// Second body.
    pub body2: BodyId,
    /// Point on body 2 in body 2's frame, m (same convention).
    pub point2_m: Vec3,
    /// Stiffness, N/m.
    pub stiffness_npm: f64,
    /// Rest length, m.
    pub rest_length_m: f64,
}

/// Shape of a contact surface, in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactShape {
    /// `ContactSphere` centred at the frame origin.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
    /// `ContactHalfSpace`: the solid region x > 0 of its frame (outward normal -x).
    HalfSpace,
    /// `ContactMesh` (only parsed: Hunt-Crossley ignores mesh contacts, as Simbody does).
    Mesh {
        /// Mesh file as written in the model.
        file: String,
    },
}

/// One contact surface of a contact force with its material parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSurface {
    /// Name of the `ContactGeometry`.
    pub name: String,
    /// Body carrying the surface.
    pub body: BodyId,
    /// Pose of the surface frame in the body frame.
    pub frame_in_body: Transform,
    /// Shape.
    pub shape: ContactShape,
    /// `stiffness`: Hertz modulus, Pa (Hunt-Crossley) or per-area spring constant, N/m^3
    /// (elastic foundation).
    pub stiffness: f64,
    /// `dissipation`, s/m.
    pub dissipation: f64,
    /// `static_friction` coefficient.
    pub static_friction: f64,
    /// `dynamic_friction` coefficient.
    pub dynamic_friction: f64,
    /// `viscous_friction`, s/m.
    pub viscous_friction: f64,
}

/// `HuntCrossleyForce` (or `ElasticFoundationForce`): the surfaces of its parameter sets
/// in listing order; every pair of them interacts.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactForceParams {
    /// Surfaces with their parameters.
    pub surfaces: Vec<ContactSurface>,
    /// `transition_velocity`: slip speed of peak static friction, m/s.
    pub transition_velocity_mps: f64,
}

/// `SpringGeneralizedForce`: `tau = -k (q - q_rest) - eta q-dot` on one coordinate (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct SpringGeneralizedForceParams {
    /// The coordinate.
    pub coord: CoordId,
    /// `stiffness`, N m/rad or N/m.
    pub stiffness: f64,
    /// `rest_length`, rad or m.
    pub rest_length: f64,
    /// `viscosity`, N m s/rad or N s/m.
    pub viscosity: f64,
}

/// `ExpressionBasedCoordinateForce`: generalized force = expression of `q` and `qdot`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpressionCoordinateForceParams {
    /// The coordinate.
    pub coord: CoordId,
    /// The expression in the variables `q` (rad or m) and `qdot`, giving N m or N.
    pub expression: Expression,
}

/// `Ligament` parameters (its path is in the `ForceKind::Ligament` arm): tension
/// `pcsa_force * f(L / resting_length)` when `L > resting_length`, else 0.
#[derive(Clone, Debug, PartialEq)]
pub struct LigamentParams {
    /// `resting_length`, m (> 0).
    pub resting_length_m: f64,
    /// `pcsa_force`: force scale, N.
    pub pcsa_force_n: f64,
    /// `force_length_curve` of the normalized length (default: OpenSim's 13-knot SimmSpline).
    pub force_length_curve: Function,
}

/// `PrescribedForce`: force, application point and torque as functions of time on one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PrescribedForceParams {
    /// Body of the frame.
    pub body: BodyId,
    /// The frame in its body.
    pub frame_in_body: Transform,
    /// `forceIsGlobal`: force and torque in ground (else in the frame).
    pub force_is_global: bool,
    /// `pointIsGlobal`: the point is in ground (else in the frame).
    pub point_is_global: bool,
    /// `forceFunctions` x, y, z of time (N), if given.
    pub force: Option<Box<[Function; 3]>>,
    /// `pointFunctions` x, y, z of time (m), if given (else the frame origin).
    pub point: Option<Box<[Function; 3]>>,
    /// `torqueFunctions` x, y, z of time (N m), if given.
    pub torque: Option<Box<[Function; 3]>>,
}

/// `ExpressionBasedBushingForce`: the linear bushing's frames and damping (its stiffness
/// fields are zero) plus moment and force expressions of the deflections
/// `theta_x, theta_y, theta_z, delta_x, delta_y, delta_z`; the elastic part is `-expr`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpressionBushingParams {
    /// Frames and damping.
    pub bushing: BushingParams,
    /// `Mx_expression`, `My_expression`, `Mz_expression` (N m), `Fx_expression`,
    /// `Fy_expression`, `Fz_expression` (N).
    pub expressions: Box<[Expression; 6]>,
}

/// `SmoothSphereHalfSpaceForce` (OpenSim 4.6, Simbody `SmoothSphereHalfSpaceForce`): smoothed
/// Hertz + Hunt-Crossley contact with Stribeck friction between one sphere and one half space.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothSphereHalfSpaceParams {
    /// Body carrying the `sphere` socket's ContactSphere.
    pub sphere_body: BodyId,
    /// Sphere centre in the sphere body's frame, m.
    pub sphere_centre_m: Vec3,
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Body carrying the `half_space` socket's ContactHalfSpace.
    pub half_space_body: BodyId,
    /// Half-space frame in its body's frame (solid region x > 0 of that frame).
    pub half_space_in_body: Transform,
    /// `stiffness`, Pa.
    pub stiffness: f64,
    /// `dissipation`, s/m.
    pub dissipation: f64,
    /// `static_friction` coefficient.
    pub static_friction: f64,
    /// `dynamic_friction` coefficient.
    pub dynamic_friction: f64,
    /// `viscous_friction`, s/m.
    pub viscous_friction: f64,
    /// `transition_velocity`, m/s.
    pub transition_velocity_mps: f64,
    /// `constant_contact_force`: smoothing constant added under the square roots (m^2 and m^2/s^2).
    pub constant_contact_force: f64,
    /// `hertz_smoothing`, 1/m.
    pub hertz_smoothing: f64,
    /// `hunt_crossley_smoothing`, s/m.
    pub hunt_crossley_smoothing: f64,
}
