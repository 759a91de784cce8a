//! Marker (and coordinate / orientation) inverse kinematics as OpenSim 4.6's
//! `InverseKinematicsSolver` (Simbody `Assembler`) poses it.
//!
//! # The problem
//!
//! For coordinates `q` (rad or m), minimise the Simbody assembler's total goal
//!
//! ```text
//! F(q) = 1/2 sum_m w_m |p_m(q) - x_m|^2 / sum_m w_m          (Markers goal, weight 1)
//!      + sum_c w_c (q_c - v_c)^2 / 2                          (one QValue goal per coordinate task)
//!      + 1/2 sum_o w_o angle_o(q)^2 / sum_o w_o               (OrientationSensors goal, weight 1)
//! ```
//!
//! where the marker and orientation sums run over the goals that are *active in the current
//! frame* (finite target, weight > 0; Simbody skips NaN observations). Locked (and prescribed)
//! coordinates are held at the value given in the initial `q`; clamped free coordinates stay in
//! their `range` (OpenSim's `AssemblySolver` calls `restrictQ` for them); model constraints are
//! enforced exactly (OpenSim's `constraint_weight = Infinity`): `CoordinateCouplerConstraint`s by
//! eliminating their dependent coordinates (`q_dep = scale * f(q_indep)`, Jacobian by the chain
//! rule). Other constraint kinds are refused with [`IkError::UnsupportedConstraint`].
//!
//! # Use
//!
//! 1. Build the goals ([`Goal`]: [`MarkerGoal`], [`CoordinateGoal`], [`OrientationGoal`]) once.
//! 2. [`IkProblem::new`] checks them against the model and sizes every buffer once.
//! 3. Per frame: update targets through [`IkProblem::goals_mut`] (a NaN marker target drops the
//!    marker from that frame), then [`IkProblem::solve`] from an initial `q` (the previous frame's
//!    solution for warm start); a frame's solve does not allocate.
//! 4. Read the pose at the solution from [`IkProblem::kinematics`] (e.g. model marker locations),
//!    and per-goal errors from [`IkProblem::marker_squared_error`].
//!
//! ```text
//! let tree = Tree::new(&model);
//! let goals = names.iter().filter_map(|(n, w)| MarkerGoal::for_model_marker(&model, &tree, n, *w)).map(Goal::Marker).collect();
//! let mut ik = IkProblem::new(&model, &tree, goals, IkOptions { accuracy: 1e-5, ..IkOptions::default() })?;
//! let mut q = model.default_q();
//! for frame in frames {
//!     for (g, x) in ik.goals_mut().iter_mut().zip(frame) { g.as_marker_mut().unwrap().target_in_ground_m = x; }
//!     let report = ik.solve(&mut q)?;   // q: this frame's solution, next frame's start
//! }
//! ```
//!
//! The OpenSim tool around it (which markers, task value types, frames, output files) is
//! [`tool::run_inverse_kinematics`]; the setup file is [`setup::parse_inverse_kinematics`].
//!
//! Adding a goal kind: one new file with its struct, one arm in [`Goal`] (see `goal.rs`).

mod coordinate_goal;
mod goal;
mod marker_goal;
mod orientation_goal;
pub mod setup;
mod solver;
pub mod tool;

pub use coordinate_goal::CoordinateGoal;
pub use goal::{Goal, GoalGroup};
pub use marker_goal::MarkerGoal;
pub use orientation_goal::OrientationGoal;
pub use setup::{CoordinateTaskValue, IkTask, InverseKinematicsSetup};
pub use solver::{IkOptions, IkProblem, IkReport};

/// Errors building or solving an IK problem.
#[derive(Debug, thiserror::Error)]
pub enum IkError {
    /// A joint whose mobilizer speeds are not coordinate rates (Ball, Free, Ellipsoid).
    #[error("inverse kinematics: joint '{joint}' of type {kind} is not supported (its speeds are not coordinate rates)")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// OpenSim type name.
        kind: String,
    },
    /// A model constraint the solver cannot enforce.
    #[error("inverse kinematics: constraint '{name}' ({kind}) cannot be enforced; only CoordinateCouplerConstraint is supported")]
    UnsupportedConstraint {
        /// Constraint name.
        name: String,
        /// Constraint kind.
        kind: &'static str,
    },
    /// Coordinate couplers whose dependents feed each other in a loop.
    #[error("inverse kinematics: CoordinateCouplerConstraints form a cycle through coordinate '{coordinate}'")]
    CouplerCycle {
        /// A coordinate on the cycle.
        coordinate: String,
    },
    /// Two couplers drive the same dependent coordinate.
    #[error("inverse kinematics: coordinate '{coordinate}' is the dependent coordinate of more than one CoordinateCouplerConstraint")]
    DoublyDependent {
        /// The coordinate.
        coordinate: String,
    },
    /// A goal that does not fit the model.
    #[error("inverse kinematics: goal {index} ('{name}'): {reason}")]
    BadGoal {
        /// Index in the goal list.
        index: usize,
        /// Goal name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// `q` of the wrong length.
    #[error("inverse kinematics: q has {got} values, the model has {expected} coordinates")]
    WrongQLength {
        /// Model coordinates.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// A non-finite value in the initial q.
    #[error("inverse kinematics: initial value of coordinate '{coordinate}' is not finite")]
    NonFiniteQ {
        /// Coordinate name.
        coordinate: String,
    },
    /// The cost became non-finite (e.g. a spline evaluated far outside its data).
    #[error("inverse kinematics: the cost is not finite at the current pose")]
    NonFiniteCost,
}
