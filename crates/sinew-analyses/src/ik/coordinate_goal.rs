//! Coordinate goal: a coordinate tracks a value (OpenSim `IKCoordinateTask`, Simbody `QValue`).

use sinew_model::CoordId;

/// A coordinate tracking a target value; cost `weight * (q - target)^2 / 2`.
#[derive(Clone, Debug)]
pub struct CoordinateGoal {
    /// Coordinate name (messages).
    pub name: String,
    /// The coordinate.
    pub coordinate: CoordId,
    /// Target value, rad or m (NaN drops the goal from the frame).
    pub target: f64,
    /// Weight (>= 0).
    pub weight: f64,
}
