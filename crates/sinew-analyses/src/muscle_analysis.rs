//! MuscleAnalysis: path length, lengthening speed and moment arms of every muscle
//! over a motion, as OpenSim's `MuscleAnalysis` reports them.

use crate::motion::States;
use sinew_kinematics::constraints::CouplingSolver;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::Model;

/// How moment arms are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MomentArmMethod {
    /// OpenSim's generalized-force method: `C^T J^T F(T = 1)` (exact only for exact tangency).
    GeneralizedForce,
    /// Minus the central-difference derivative of the path length along the coupling vector.
    LengthDerivative,
}

/// Per-frame path results of a set of paths.
#[derive(Clone, Debug)]
pub struct MuscleAnalysis {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Path names (column labels).
    pub names: Vec<String>,
    /// Length per frame and path, m.
    pub length_m: Vec<Vec<f64>>,
    /// Lengthening speed per frame and path, m/s.
    pub speed_mps: Vec<Vec<f64>>,
    /// Coordinates the moment arms are about (model coordinate indices).
    pub coords: Vec<usize>,
    /// Moment arm per coordinate, frame and path, m (or dimensionless for translations).
    pub moment_arm_m: Vec<Vec<Vec<f64>>>,
}

/// Options of [`run_muscle_analysis`].
#[derive(Clone, Debug)]
pub struct MuscleAnalysisOptions {
    /// Coordinates to report moment arms about.
    pub coords: Vec<usize>,
    /// Moment-arm method.
    pub method: MomentArmMethod,
    /// Only muscles (true, as OpenSim's MuscleAnalysis) or every path force.
    pub muscles_only: bool,
}

/// Every coordinate, in model order: what OpenSim's MuscleAnalysis reports moment arms about
/// for `moment_arm_coordinate_list = all`, locked ones included. For a locked coordinate
/// OpenSim's `MomentArmSolver::computeCouplingVector` removes that coordinate's own lock (in the
/// solver's private state) before projecting its unit speed onto the remaining constraints and
/// locks, so its moment arm is the generalized force of the unit tension on it plus what the
/// model's constraints couple to it; [`run_muscle_analysis`] does the same. OpenSim's removed lock
/// stays removed in that private state for the later coordinates and frames, which matters when
/// the locked coordinate's speed enters a model constraint (e.g. a locked knee whose patella
/// coordinate is coupled to it): replayed too, so the coordinate order of the list matters.
pub fn all_coordinates(model: &Model) -> Vec<usize> {
    (0..model.nq()).collect()
}

/// Indices of the unlocked coordinates, in model order.
pub fn unlocked_coordinates(model: &Model) -> Vec<usize> {
    model.coordinates.iter().enumerate().filter(|(_, c)| !c.locked).map(|(i, _)| i).collect()
}

/// Runs the analysis over every frame of `states`.
pub fn run_muscle_analysis(model: &Model, tree: &Tree, paths: &PathSet, states: &States, opts: &MuscleAnalysisOptions) -> MuscleAnalysis {
    let sel: Vec<usize> = (0..paths.paths.len())
        .filter(|&i| !opts.muscles_only || matches!(model.forces[paths.force[i].idx()].kind, sinew_model::ForceKind::Muscle { .. }))
        .collect();
    let names = sel.iter().map(|&i| model.forces[paths.force[i].idx()].name.clone()).collect();
    let mut kin = KinematicsData::new(tree);
    let mut data: Vec<PathData> = sel.iter().map(|&i| PathData::new(&paths.paths[i], tree.nu)).collect();
    let mut coupling = CouplingSolver::new();
    let mut cvec = vec![vec![0.0; tree.nu]; opts.coords.len()];
    let n = states.len();
    let mut out = MuscleAnalysis {
        time: states.time.clone(),
        names,
        length_m: vec![vec![0.0; sel.len()]; n],
        speed_mps: vec![vec![0.0; sel.len()]; n],
        coords: opts.coords.clone(),
        moment_arm_m: vec![vec![vec![0.0; sel.len()]; n]; opts.coords.len()],
    };
    let mut qpert = vec![0.0; tree.nu];
    let mut kin2 = KinematicsData::new(tree);
    // OpenSim's MomentArmSolver unlocks a locked coordinate in its private state before that
    // coordinate's moment arm and never locks it again, so from then on (later coordinates of the
    // list, later frames) the lock is gone. With model constraints that can change a coupling
    // vector: replayed here in the list's order. `moves[ci]` false: the constraints leave the
    // coordinate no motion, which OpenSim writes as NaN (0/0).
    let replay_unlocks = !model.constraints.is_empty() && opts.coords.iter().any(|&c| model.coordinates[c].locked);
    let mut unlocked = vec![false; model.nq()];
    let mut locks: Vec<usize> = Vec::with_capacity(model.nq());
    let mut moves = vec![true; opts.coords.len()];
    for f in 0..n {
        let q = &states.q[f];
        let u = &states.u[f];
        kin.update_positions(tree, q);
        kin.update_velocities(tree, u);
        if replay_unlocks {
            for (ci, &c) in opts.coords.iter().enumerate() {
                unlocked[c] |= model.coordinates[c].locked;
                locks.clear();
                locks.extend(
                    (0..model.nq())
                        .filter(|&i| i != c && ((model.coordinates[i].locked && !unlocked[i]) || model.coordinates[i].prescribed_function.is_some())),
                );
                moves[ci] = coupling.coupling_with_locks(model, tree, &kin, q, c, &locks, &mut cvec[ci]);
            }
        } else {
            coupling.coupling_many(model, tree, &kin, q, &opts.coords, &mut cvec);
        }
        for (k, &pi) in sel.iter().enumerate() {
            let p = &paths.paths[pi];
            let d = &mut data[k];
            d.compute_geometry(model, p, &kin, q);
            d.compute_speed(model, p, &kin, q, u);
            out.length_m[f][k] = d.length_m;
            out.speed_mps[f][k] = d.lengthening_speed_mps;
            if opts.method == MomentArmMethod::GeneralizedForce {
                d.compute_forces(model, tree, p, &kin, q);
                for ci in 0..opts.coords.len() {
                    out.moment_arm_m[ci][f][k] = if moves[ci] { cvec[ci].iter().zip(&d.unit_generalized_force).map(|(a, b)| a * b).sum() } else { f64::NAN };
                }
            }
        }
        if opts.method == MomentArmMethod::LengthDerivative {
            let h = 1e-6;
            for ci in 0..opts.coords.len() {
                let mut lp = vec![0.0; sel.len()];
                for (sign, store) in [(1.0, true), (-1.0, false)] {
                    for j in 0..tree.nu {
                        qpert[j] = q[j] + sign * h * cvec[ci][j];
                    }
                    kin2.update_positions(tree, &qpert);
                    for (k, &pi) in sel.iter().enumerate() {
                        let mut d = data[k].clone();
                        d.compute_geometry(model, &paths.paths[pi], &kin2, &qpert);
                        if store {
                            lp[k] = d.length_m;
                        } else {
                            out.moment_arm_m[ci][f][k] = -(lp[k] - d.length_m) / (2.0 * h);
                        }
                    }
                }
            }
        }
    }
    out
}
