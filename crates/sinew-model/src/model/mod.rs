//! The immutable musculoskeletal model: bodies, joints, coordinates, constraints,
//! wrap surfaces, paths and force elements, all in SI units.
//!
//! Invariants (established by the loader or [`Model::validate`]):
//! - `bodies[0]` is ground; every other body is the child of exactly one joint;
//! - `joints` are in tree order: a joint's parent body is ground or the child of an earlier joint;
//! - `coordinates` are in tree order and each joint's coordinates are contiguous
//!   (`Joint::coords`), so a coordinate index is also its mobility index in `q`, `u` and `tau`.

pub mod body_actuator;
pub mod clutched_path_spring;
pub mod edit;
mod force_elements;
mod muscle;

pub use body_actuator::{PointActuator, TorqueActuator};
pub use clutched_path_spring::ClutchedPathSpringParams;
pub use force_elements::*;
pub use muscle::*;

use crate::ids::*;
use crate::math::function::Function;
use crate::math::spatial::{Mat3, Transform, Vec3};
use std::path::PathBuf;

/// A complete model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Model name (`<Model name=...>`).
    pub name: String,
    /// File the model was read from, if any.
    pub source: Option<PathBuf>,
    /// `.osim` document version the model was read from (e.g. 30000, 40000).
    pub document_version: u32,
    /// Gravity in ground, m/s^2.
    pub gravity_mps2: Vec3,
    /// Bodies; index 0 is ground.
    pub bodies: Vec<Body>,
    /// Joints in tree order.
    pub joints: Vec<Joint>,
    /// Coordinates in tree order (= mobility order).
    pub coordinates: Vec<Coordinate>,
    /// Kinematic constraints.
    pub constraints: Vec<Constraint>,
    /// Wrap surfaces attached to bodies.
    pub wrap_objects: Vec<WrapObject>,
    /// Force elements: muscles, springs, actuators.
    pub forces: Vec<Force>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// What the loader accepted as OpenSim does but a biomechanist should know (e.g. an inertia
    /// with a negative principal moment), each naming the file line and element.
    pub warnings: Vec<String>,
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mass centre in the body frame, m.
    pub mass_center_m: Vec3,
    /// Inertia about the mass centre, in body axes, kg m^2.
    pub inertia_com_kgm2: Mat3,
    /// The joint whose child this body is (`None` for ground).
    pub parent_joint: Option<JointId>,
}

/// A joint between a parent frame F (fixed in the parent body) and a child frame M
/// (fixed in the child body): `X_G,child = X_G,parent * X_PF * X_FM(q) * X_BM^-1`.
#[derive(Clone, Debug)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// OpenSim type name as written in the file (`CustomJoint`, `PinJoint`, ...).
    pub type_name: String,
    /// Mobilizer kind and its parameters.
    pub kind: JointKind,
    /// Parent body.
    pub parent: BodyId,
    /// Child body.
    pub child: BodyId,
    /// X_PF: the joint's parent frame F in the parent body.
    pub parent_frame: Transform,
    /// X_BM: the joint's child frame M in the child body.
    pub child_frame: Transform,
    /// The joint's coordinates, contiguous, in joint order.
    pub coords: std::ops::Range<u32>,
    /// Position in OpenSim's JointSet (file order; for old layouts, the order of the bodies that
    /// hold the joints), which `joint_names = ALL` of a JointReaction follows.
    pub set_index: u32,
}

impl Joint {
    /// Iterator over the joint's coordinate ids.
    pub fn coord_ids(&self) -> impl Iterator<Item = CoordId> {
        self.coords.clone().map(CoordId)
    }
    /// Number of mobilities (= coordinates).
    pub fn dof(&self) -> usize {
        (self.coords.end - self.coords.start) as usize
    }
}

/// Mobilizer kinds (Simbody semantics, primer section 1.4).
#[derive(Clone, Debug)]
pub enum JointKind {
    /// No relative motion.
    Weld,
    /// Rotation about F's z axis.
    Pin,
    /// Translation along F's x axis.
    Slider,
    /// `R_x(q0) R_y(q1)`.
    Universal,
    /// Body-fixed XYZ rotation, u = q-dot.
    Gimbal,
    /// Body-fixed XYZ rotation; u = angular velocity of M in F, expressed in F.
    Ball,
    /// Rotation as Ball, then translation `(q3, q4, q5)` in F; u = (omega, v) in F.
    Free,
    /// `R_z(q0)`, translation `(q1, q2, 0)`.
    Planar,
    /// Ellipsoid mobilizer: rotation as Ball, origin on the ellipsoid `diag(radii) * R z`.
    Ellipsoid {
        /// Semi-axes, m.
        radii_m: Vec3,
    },
    /// `CustomJoint`: six transform axes.
    Custom(Box<SpatialTransform>),
    /// `ScapulothoracicJoint` (ellipsoid mobilizer + winging pin, primer section 1.4).
    Scapulothoracic {
        /// `thoracic_ellipsoid_radii_x_y_z`, m.
        radii_m: Vec3,
        /// `scapula_winging_axis_origin` (x, y), m.
        winging_origin_m: [f64; 2],
        /// `scapula_winging_axis_direction`, rad.
        winging_direction_rad: f64,
    },
}

/// The six transform axes of a `CustomJoint` (rotation1..3, translation1..3).
#[derive(Clone, Debug)]
pub struct SpatialTransform {
    /// rotation1, rotation2, rotation3, translation1, translation2, translation3.
    pub axes: [TransformAxis; 6],
}

/// One `TransformAxis`: a unit axis and a function of zero or more coordinates.
#[derive(Clone, Debug)]
pub struct TransformAxis {
    /// Unit axis (normalized, not orthogonalized). Rotation axes are in the frame
    /// after the previous rotations; translation axes are in F.
    pub axis: Vec3,
    /// Coordinates the function takes, in order.
    pub coords: Vec<CoordId>,
    /// The function giving the angle (rad) or displacement (m).
    pub function: Function,
}

/// What a coordinate measures (inferred as OpenSim 4.x does).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionType {
    /// An angle, rad (degrees in files with `inDegrees=yes`).
    Rotational,
    /// A distance, m.
    Translational,
    /// Any other function of the coordinate (kept in file units).
    Coupled,
}

/// A generalized coordinate.
#[derive(Clone, Debug)]
pub struct Coordinate {
    /// Name.
    pub name: String,
    /// Joint owning the coordinate.
    pub joint: JointId,
    /// Motion type.
    pub motion_type: MotionType,
    /// Default value (rad or m).
    pub default_value: f64,
    /// Default speed (rad/s or m/s).
    pub default_speed: f64,
    /// `[min, max]` range.
    pub range: [f64; 2],
    /// Clamped to the range in assembly (never in dynamics).
    pub clamped: bool,
    /// Locked at its default value.
    pub locked: bool,
    /// Prescribed function of time, present only if `prescribed` is true and a function is given.
    pub prescribed_function: Option<Function>,
    /// `is_free_to_satisfy_constraints`.
    pub free_to_satisfy_constraints: bool,
    /// Dependent coordinate of an enforced `CoordinateCouplerConstraint`.
    pub dependent: bool,
}

impl Coordinate {
    /// OpenSim's `isConstrained`: locked, prescribed or dependent.
    pub fn is_constrained(&self) -> bool {
        self.locked || self.prescribed_function.is_some() || self.dependent || self.free_to_satisfy_constraints
    }
}

/// A kinematic constraint.
#[derive(Clone, Debug)]
pub enum Constraint {
    /// `PointConstraint`: two stations coincide.
    Point {
        /// Name.
        name: String,
        /// First body.
        body1: BodyId,
        /// Station on body 1, m.
        location1_m: Vec3,
        /// Second body.
        body2: BodyId,
        /// Station on body 2, m.
        location2_m: Vec3,
    },
    /// `WeldConstraint`: two frames coincide.
    Weld {
        /// Name.
        name: String,
        /// First body.
        body1: BodyId,
        /// Frame on body 1.
        frame1: Transform,
        /// Second body.
        body2: BodyId,
        /// Frame on body 2.
        frame2: Transform,
    },
    /// `PointOnLineConstraint`: a station of the follower body stays on a line fixed in the
    /// line body (two equations: no motion normal to the line).
    PointOnLine {
        /// Name.
        name: String,
        /// Body holding the line.
        line_body: BodyId,
        /// Unit line direction in the line body frame.
        direction: Vec3,
        /// A point of the line in the line body frame, m.
        point_on_line_m: Vec3,
        /// Follower body.
        follower_body: BodyId,
        /// Station on the follower, in its body frame, m.
        point_on_follower_m: Vec3,
    },
    /// `CoordinateCouplerConstraint`: `q_dep = scale * f(q_indep)`.
    CoordinateCoupler {
        /// Name.
        name: String,
        /// Independent coordinates (function arguments).
        independent: Vec<CoordId>,
        /// Dependent coordinate.
        dependent: CoordId,
        /// Coupling function.
        function: Function,
        /// Scale factor.
        scale: f64,
    },
}

impl Constraint {
    /// Constraint name.
    pub fn name(&self) -> &str {
        match self {
            Constraint::Point { name, .. }
            | Constraint::Weld { name, .. }
            | Constraint::CoordinateCoupler { name, .. }
            | Constraint::PointOnLine { name, .. } => name,
        }
    }
    /// Number of scalar equations.
    pub fn equation_count(&self) -> usize {
        match self {
            Constraint::Point { .. } => 3,
            Constraint::Weld { .. } => 6,
            Constraint::CoordinateCoupler { .. } => 1,
            Constraint::PointOnLine { .. } => 2,
        }
    }
}

/// Shape of a wrap surface, in its own frame (cylinder and torus axis = local z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WrapShape {
    /// `WrapCylinder`, centred, spanning z in `[-length/2, length/2]`.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Length, m.
        length_m: f64,
    },
    /// `WrapSphere` centred at the origin.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
    /// `WrapEllipsoid` with semi-axes `dimensions_m`.
    Ellipsoid {
        /// Semi-axes, m.
        dimensions_m: Vec3,
    },
    /// `WrapTorus` around local z.
    Torus {
        /// Tube radius, m.
        inner_radius_m: f64,
        /// Centre-circle radius, m.
        outer_radius_m: f64,
    },
}

/// Side restriction of a wrap surface (`quadrant`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quadrant {
    /// `all` / unassigned: no restriction.
    All,
    /// Only the side where coordinate `axis` (0 = x, 1 = y, 2 = z) has sign `positive ? + : -`.
    Axis {
        /// 0, 1 or 2.
        axis: u8,
        /// True for `+x` etc.
        positive: bool,
    },
}

/// A wrap surface fixed to a body.
#[derive(Clone, Debug)]
pub struct WrapObject {
    /// Name.
    pub name: String,
    /// Body carrying the surface.
    pub body: BodyId,
    /// Pose of the surface frame in the body frame.
    pub frame_in_body: Transform,
    /// Shape.
    pub shape: WrapShape,
    /// Side restriction.
    pub quadrant: Quadrant,
    /// Inactive surfaces are ignored.
    pub active: bool,
}

/// Ellipsoid wrapping method of a `PathWrap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMethod {
    /// `hybrid` (default).
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

/// A `PathWrap`: use a wrap object on a range of path points.
#[derive(Clone, Debug)]
pub struct PathWrap {
    /// The surface.
    pub wrap: WrapId,
    /// Ellipsoid method.
    pub method: WrapMethod,
    /// 1-based indices into the full point list; values < 1 mean first/last point.
    pub range: [i32; 2],
}

/// Where a path point sits.
#[derive(Clone, Debug)]
pub enum PathPointKind {
    /// Fixed station, m in the body frame.
    Fixed {
        /// Location in the body frame, m.
        location_m: Vec3,
    },
    /// Active only while `range[0] - 1e-5 <= q <= range[1] + 1e-5`.
    Conditional {
        /// Location in the body frame, m.
        location_m: Vec3,
        /// Controlling coordinate.
        coord: CoordId,
        /// Active range.
        range: [f64; 2],
    },
    /// Location `frame * (fx(q), fy(q), fz(q))`, q clamped to its range for the position.
    Moving {
        /// Controlling coordinate.
        coord: CoordId,
        /// Functions of the coordinate for x, y, z (in the point's frame, m).
        functions: Box<[Function; 3]>,
        /// The point's frame in the body frame (identity unless attached to an offset frame).
        frame_in_body: Transform,
    },
}

/// A path point on a body.
#[derive(Clone, Debug)]
pub struct PathPoint {
    /// Name.
    pub name: String,
    /// Body carrying the point.
    pub body: BodyId,
    /// Kind and location.
    pub kind: PathPointKind,
}

/// A `GeometryPath`: ordered points plus wrap surfaces.
#[derive(Clone, Debug, Default)]
pub struct GeometryPath {
    /// All points in order (active or not).
    pub points: Vec<PathPoint>,
    /// Wraps in order.
    pub wraps: Vec<PathWrap>,
}

/// A force element.
#[derive(Clone, Debug)]
pub struct Force {
    /// Name.
    pub name: String,
    /// OpenSim type name as written in the file.
    pub type_name: String,
    /// `appliesForce` (false for old `isDisabled=true`).
    pub applies_force: bool,
    /// Kind and parameters.
    pub kind: ForceKind,
}

/// Force element kinds.
#[derive(Clone, Debug)]
pub enum ForceKind {
    /// A muscle along a path.
    Muscle {
        /// Path.
        path: GeometryPath,
        /// Parameters and force law (boxed: the largest variant by far).
        params: Box<MuscleParams>,
    },
    /// `PathSpring`: `T = k max(0, L - L0) (1 + d L-dot)`.
    PathSpring {
        /// Path.
        path: GeometryPath,
        /// Resting length, m.
        resting_length_m: f64,
        /// Stiffness, N/m.
        stiffness_npm: f64,
        /// Dissipation, s/m.
        dissipation_spm: f64,
    },
    /// `PathActuator`: tension `control * optimal_force`.
    PathActuator {
        /// Path.
        path: GeometryPath,
        /// Optimal force, N.
        optimal_force_n: f64,
        /// Control bounds.
        control_range: [f64; 2],
    },
    /// `CoordinateActuator`: generalized force `control * optimal_force`.
    CoordinateActuator {
        /// Driven coordinate.
        coord: CoordId,
        /// Optimal force (N or N m).
        optimal_force: f64,
        /// Control bounds.
        control_range: [f64; 2],
    },
    /// `CoordinateLimitForce`: spring-damper beyond a coordinate's limits.
    CoordinateLimit(Box<CoordinateLimitForceParams>),
    /// `BushingForce`: linear 6-DOF spring-damper between two frames.
    Bushing(Box<BushingParams>),
    /// `PointToPointSpring`: linear spring between two stations.
    PointToPointSpring(Box<PointToPointSpringParams>),
    /// `HuntCrossleyForce`: Hertz contact with Hunt-Crossley dissipation and friction.
    HuntCrossley(Box<ContactForceParams>),
    /// `SpringGeneralizedForce`: linear spring-damper on a coordinate.
    SpringGeneralized(Box<SpringGeneralizedForceParams>),
    /// `ExpressionBasedCoordinateForce`: generalized force from an expression of q and q-dot.
    ExpressionCoordinate(Box<ExpressionCoordinateForceParams>),
    /// `Ligament`: passive path force with a force-length curve.
    Ligament {
        /// Path.
        path: GeometryPath,
        /// Resting length, force scale and curve.
        params: Box<LigamentParams>,
    },
    /// `PrescribedForce`: force, point and torque as functions of time.
    Prescribed(Box<PrescribedForceParams>),
    /// `ExpressionBasedBushingForce`: bushing with expression stiffness.
    ExpressionBushing(Box<ExpressionBushingParams>),
    /// `PointActuator`: force `control * optimal_force` at a body point.
    PointActuator(PointActuator),
    /// `TorqueActuator`: torque `control * optimal_force` between two bodies.
    TorqueActuator(TorqueActuator),
    /// `SmoothSphereHalfSpaceForce`: smoothed sphere/half-space contact.
    SmoothSphereHalfSpace(Box<SmoothSphereHalfSpaceParams>),
    /// `ClutchedPathSpring`: a path spring with a `stretch` state engaged by its control.
    ClutchedPathSpring {
        /// Path.
        path: GeometryPath,
        /// Stiffness, dissipation, relaxation, initial stretch, control range.
        params: Box<ClutchedPathSpringParams>,
    },
}

impl ForceKind {
    /// True for the non-path kinds whose force follows from (q, u, t) alone.
    pub fn is_state_force(&self) -> bool {
        matches!(
            self,
            ForceKind::CoordinateLimit(_)
                | ForceKind::Bushing(_)
                | ForceKind::PointToPointSpring(_)
                | ForceKind::HuntCrossley(_)
                | ForceKind::SpringGeneralized(_)
                | ForceKind::ExpressionCoordinate(_)
                | ForceKind::Prescribed(_)
                | ForceKind::ExpressionBushing(_)
                | ForceKind::SmoothSphereHalfSpace(_)
        )
    }
    /// The path, for path-based forces.
    pub fn path(&self) -> Option<&GeometryPath> {
        match self {
            ForceKind::Muscle { path, .. } | ForceKind::PathSpring { path, .. } | ForceKind::PathActuator { path, .. } => Some(path),
            ForceKind::CoordinateActuator { .. } | ForceKind::PointActuator(_) | ForceKind::TorqueActuator(_) => None,
            ForceKind::CoordinateLimit(_) | ForceKind::Bushing(_) | ForceKind::PointToPointSpring(_) | ForceKind::HuntCrossley(_) => None,
            ForceKind::Ligament { path, .. } | ForceKind::ClutchedPathSpring { path, .. } => Some(path),
            ForceKind::SpringGeneralized(_) | ForceKind::ExpressionCoordinate(_) | ForceKind::Prescribed(_) | ForceKind::ExpressionBushing(_) => None,
            ForceKind::SmoothSphereHalfSpace(_) => None,
        }
    }
}

/// A marker fixed to a body.
#[derive(Clone, Debug)]
pub struct Marker {
    /// Name.
    pub name: String,
    /// Body.
    pub body: BodyId,
    /// Location in the body frame, m.
    pub location_m: Vec3,
}

impl Model {
    /// Number of coordinates (= mobilities).
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }
    /// Body id by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(|i| BodyId(i as u32))
    }
    /// Coordinate id by name.
    pub fn coord_id(&self, name: &str) -> Option<CoordId> {
        self.coordinates.iter().position(|c| c.name == name).map(|i| CoordId(i as u32))
    }
    /// Joint id by name.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(|i| JointId(i as u32))
    }
    /// Force id by name.
    pub fn force_id(&self, name: &str) -> Option<ForceId> {
        self.forces.iter().position(|f| f.name == name).map(|i| ForceId(i as u32))
    }
    /// Wrap object id by name.
    pub fn wrap_id(&self, name: &str) -> Option<WrapId> {
        self.wrap_objects.iter().position(|w| w.name == name).map(|i| WrapId(i as u32))
    }
    /// Ids of the muscles that apply force, in force-set order.
    pub fn muscles(&self) -> impl Iterator<Item = ForceId> + '_ {
        self.forces.iter().enumerate().filter(|(_, f)| f.applies_force && matches!(f.kind, ForceKind::Muscle { .. })).map(|(i, _)| ForceId(i as u32))
    }
    /// Ids of the forces that apply force and act from the state alone (no control):
    /// the passive elements OpenSim's inverse dynamics, SO and joint reactions include.
    pub fn state_forces(&self) -> impl Iterator<Item = ForceId> + '_ {
        self.forces.iter().enumerate().filter(|(_, f)| f.applies_force && f.kind.is_state_force()).map(|(i, _)| ForceId(i as u32))
    }
    /// Ids of every path-based force that applies force (muscles, springs, path actuators).
    pub fn path_forces(&self) -> impl Iterator<Item = ForceId> + '_ {
        self.forces.iter().enumerate().filter(|(_, f)| f.applies_force && f.kind.path().is_some()).map(|(i, _)| ForceId(i as u32))
    }
    /// The chain of joints from ground to `body`, root first.
    pub fn joint_chain(&self, body: BodyId) -> Vec<JointId> {
        let mut chain = Vec::new();
        let mut b = body;
        while let Some(j) = self.bodies[b.idx()].parent_joint {
            chain.push(j);
            b = self.joints[j.idx()].parent;
        }
        chain.reverse();
        chain
    }
    /// True if `ancestor` is `body` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: BodyId, body: BodyId) -> bool {
        let mut b = body;
        loop {
            if b == ancestor {
                return true;
            }
            match self.bodies[b.idx()].parent_joint {
                Some(j) => b = self.joints[j.idx()].parent,
                None => return false,
            }
        }
    }
    /// Default coordinate values (rad or m), in coordinate order.
    pub fn default_q(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.default_value).collect()
    }
}
