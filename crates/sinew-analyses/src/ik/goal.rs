//! The typed goal list of an IK problem: one arm per kind of goal, each in its own file.
//!
//! A goal contributes `rows()` residuals. Markers and orientations are normalised within
//! their group (Simbody's `Markers` / `OrientationSensors` divide by the sum of the active
//! weights); coordinate goals are not.

use super::{CoordinateGoal, MarkerGoal, OrientationGoal};

/// One goal of an IK problem.
#[derive(Clone, Debug)]
pub enum Goal {
    /// A model station tracking a measured position (Simbody `Markers`).
    Marker(MarkerGoal),
    /// A coordinate tracking a value (Simbody `QValue`, OpenSim `IKCoordinateTask`).
    Coordinate(CoordinateGoal),
    /// A body-fixed sensor frame tracking a measured orientation (Simbody `OrientationSensors`,
    /// OpenSense IMU IK).
    Orientation(OrientationGoal),
}

/// Normalisation group of a goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalGroup {
    /// Divided by the sum of the active marker weights.
    Markers,
    /// Divided by the sum of the active orientation weights.
    Orientations,
    /// Not normalised.
    Single,
}

impl Goal {
    /// Number of residual rows.
    pub fn rows(&self) -> usize {
        match self {
            Goal::Marker(_) | Goal::Orientation(_) => 3,
            Goal::Coordinate(_) => 1,
        }
    }
    /// Normalisation group.
    pub fn group(&self) -> GoalGroup {
        match self {
            Goal::Marker(_) => GoalGroup::Markers,
            Goal::Orientation(_) => GoalGroup::Orientations,
            Goal::Coordinate(_) => GoalGroup::Single,
        }
    }
    /// Weight (>= 0).
    pub fn weight(&self) -> f64 {
        match self {
            Goal::Marker(g) => g.weight,
            Goal::Coordinate(g) => g.weight,
            Goal::Orientation(g) => g.weight,
        }
    }
    /// True if the goal takes part in the current frame (weight > 0 and a finite target).
    pub fn active(&self) -> bool {
        match self {
            Goal::Marker(g) => g.weight > 0.0 && g.target_in_ground_m.iter().all(|v| v.is_finite()),
            Goal::Coordinate(g) => g.weight > 0.0 && g.target.is_finite(),
            Goal::Orientation(g) => g.weight > 0.0 && g.target_in_ground.iter().all(|v| v.is_finite()),
        }
    }
    /// Name for messages.
    pub fn name(&self) -> &str {
        match self {
            Goal::Marker(g) => &g.name,
            Goal::Coordinate(g) => &g.name,
            Goal::Orientation(g) => &g.name,
        }
    }
    /// The marker goal, if this is one.
    pub fn as_marker(&self) -> Option<&MarkerGoal> {
        match self {
            Goal::Marker(g) => Some(g),
            _ => None,
        }
    }
    /// The marker goal, mutably.
    pub fn as_marker_mut(&mut self) -> Option<&mut MarkerGoal> {
        match self {
            Goal::Marker(g) => Some(g),
            _ => None,
        }
    }
    /// The coordinate goal, mutably.
    pub fn as_coordinate_mut(&mut self) -> Option<&mut CoordinateGoal> {
        match self {
            Goal::Coordinate(g) => Some(g),
            _ => None,
        }
    }
    /// The orientation goal, mutably.
    pub fn as_orientation_mut(&mut self) -> Option<&mut OrientationGoal> {
        match self {
            Goal::Orientation(g) => Some(g),
            _ => None,
        }
    }
}
