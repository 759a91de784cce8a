//! Marker goal: a station fixed in a body tracks a measured position in ground.

use nalgebra::DMatrix;
use sinew_kinematics::{KinematicsData, NodeId};
use sinew_model::math::spatial::Vec3;

/// A model marker (station in a body) tracking a measured position.
#[derive(Clone, Debug)]
pub struct MarkerGoal {
    /// Marker name (messages and outputs).
    pub name: String,
    /// Tree node of the body carrying the marker.
    pub node: NodeId,
    /// Station in the body frame, m.
    pub station_m: Vec3,
    /// Measured position in ground, m; any NaN drops the marker from the frame.
    pub target_in_ground_m: Vec3,
    /// Weight (>= 0; 0 drops the marker as Simbody does).
    pub weight: f64,
}

impl MarkerGoal {
    /// The goal for the model marker `name` (its body's node and its station), target unset
    /// (NaN: inactive until a target is given); `None` if the model has no such marker.
    pub fn for_model_marker(model: &sinew_model::Model, tree: &sinew_kinematics::Tree, name: &str, weight: f64) -> Option<MarkerGoal> {
        let mk = model.markers.iter().find(|m| m.name == name)?;
        Some(MarkerGoal { name: name.to_string(), node: tree.node_of(mk.body), station_m: mk.location_m, target_in_ground_m: Vec3::repeat(f64::NAN), weight })
    }

    /// Model position of the marker in ground at the current pose, m.
    pub fn location_in_ground(&self, kin: &KinematicsData) -> Vec3 {
        kin.station_in_ground(self.node, &self.station_m)
    }

    /// Writes `s * (p - x)` into `r[0..3]` and `s * dp/dq_k` into the rows `row..row+3` of
    /// `j` for each mobility `k` of `chain` (the mobilities that move the node).
    pub(crate) fn fill(&self, kin: &KinematicsData, s: f64, chain: &[usize], r: &mut [f64], j: &mut DMatrix<f64>, row: usize) {
        let p = self.location_in_ground(kin);
        let e = p - self.target_in_ground_m;
        for a in 0..3 {
            r[a] = s * e[a];
        }
        for &k in chain {
            let col = kin.twist_v0[k] + kin.twist_w[k].cross(&p);
            for a in 0..3 {
                j[(row + a, k)] = s * col[a];
            }
        }
    }
}
