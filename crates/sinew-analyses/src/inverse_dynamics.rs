//! Inverse dynamics as OpenSim's InverseDynamicsTool computes it: net generalized forces
//! `tau = M(q) q-ddot + C(q, q-dot) - gravity` from the splined coordinates, ignoring
//! kinematic constraints (the dependent coordinate of a coupler gets its own force) and
//! with muscles excluded.

use crate::preprocess::PreparedMotion;
use sinew_dynamics::inverse::{inverse_dynamics, AppliedLoads, DynamicsData};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::{Model, MotionType};

/// Generalized forces per frame.
#[derive(Clone, Debug)]
pub struct InverseDynamicsResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Column labels: `<coordinate>_moment` (rotational) or `<coordinate>_force`.
    pub labels: Vec<String>,
    /// tau per frame, N m or N, coordinate order.
    pub tau: Vec<Vec<f64>>,
}

/// OpenSim's ID column labels.
pub fn id_labels(model: &Model) -> Vec<String> {
    model.coordinates.iter().map(|c| format!("{}_{}", c.name, if c.motion_type == MotionType::Rotational { "moment" } else { "force" })).collect()
}

/// A per-frame filler of applied loads: `(time_s, kinematics, q, u, loads)`.
pub type LoadsFiller<'a> = dyn FnMut(f64, &KinematicsData, &[f64], &[f64], &mut AppliedLoads) + 'a;

/// Runs ID at every sample time in `range`; `loads` (external forces, devices) are
/// subtracted as applied forces when given (a closure filling them per frame).
pub fn run_inverse_dynamics(
    model: &Model,
    tree: &Tree,
    motion: &PreparedMotion,
    range: Option<(f64, f64)>,
    mut loads: Option<&mut LoadsFiller<'_>>,
) -> InverseDynamicsResult {
    let nu = tree.nu;
    let times = motion.times_in(range);
    let mut kin = KinematicsData::new(tree);
    let mut dyn_data = DynamicsData::new(tree);
    let mut applied = AppliedLoads::new(tree);
    let (mut q, mut u, mut udot) = (vec![0.0; nu], vec![0.0; nu], vec![0.0; nu]);
    let mut tau = Vec::with_capacity(times.len());
    for &t in &times {
        motion.state_at(t, &mut q, &mut u, &mut udot);
        kin.update_positions(tree, &q);
        kin.update_velocities(tree, &u);
        let mut out = vec![0.0; nu];
        let l = match loads.as_mut() {
            Some(f) => {
                applied.clear();
                f(t, &kin, &q, &u, &mut applied);
                Some(&applied)
            }
            None => None,
        };
        inverse_dynamics(tree, &kin, &q, &u, &udot, true, l, &mut dyn_data, &mut out);
        tau.push(out);
    }
    InverseDynamicsResult { time: times, labels: id_labels(model), tau }
}
