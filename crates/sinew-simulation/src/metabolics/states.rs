//! Muscle samples from states (forward-simulation or CMC `*_states.sto`) and controls, as
//! OpenSim 4.6 realizes a state: activation clamped to `[minimum_activation, 1]`, fibre length
//! clamped to its minimum, fibre velocity from the muscle's state derivative (Millard2012's
//! damped or undamped equilibrium, Thelen2003's inverted force-velocity relation; 0 for a
//! clamped fibre), rigid tendons from the path's lengthening speed.

use super::{MetabolicsError, MuscleSample, ProbeSet};
use crate::muscle::MuscleDynamics;
use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::table::Table;
use sinew_model::{ForceKind, Model, MotionType};

/// One model muscle compiled for sampling.
#[derive(Clone, Debug)]
struct Entry {
    name: String,
    path: Option<usize>,
    dynamics: MuscleDynamics,
    lo_m: f64,
    vmax: f64,
    fmax_n: f64,
    /// Millard2012 `fiber_damping` after OpenSim's load-time adjustment.
    damping: f64,
    /// Thelen pennation: `l_o sin φ_o` and `sin φ_max`.
    height_m: f64,
    sin_max: f64,
}

/// Compiled sampler: model tree, paths and each muscle's state dynamics (immutable).
#[derive(Clone, Debug)]
pub struct StateSampler {
    tree: Tree,
    paths: PathSet,
    muscles: Vec<Entry>,
}

/// Per-thread buffers of a [`StateSampler`].
#[derive(Clone, Debug)]
pub struct SamplerData {
    kin: KinematicsData,
    path_data: Vec<PathData>,
    zdot: Vec<f64>,
}

/// Where a muscle's states are in a states table.
#[derive(Clone, Debug)]
struct MuscleColumns {
    /// Column of each state in [`MuscleDynamics::state_names`] order.
    states: Vec<usize>,
    /// Column of the excitation in the controls table, if any.
    control: Option<usize>,
}

impl StateSampler {
    /// Compiles the model's muscles; muscle classes without simulated state dynamics are
    /// refused by name.
    pub fn new(model: &Model) -> Result<Self, MetabolicsError> {
        let tree = Tree::new(model);
        let paths = PathSet::new(model, &tree);
        let mut muscles = Vec::new();
        for (i, f) in model.forces.iter().enumerate() {
            if let ForceKind::Muscle { params, .. } = &f.kind {
                let dynamics = MuscleDynamics::new(&f.name, params)?;
                let (height_m, sin_max) = match &params.law {
                    sinew_model::MuscleLaw::Thelen2003(t) => {
                        (params.optimal_fiber_length_m * params.pennation_angle_at_optimal_rad.sin(), t.maximum_pennation_angle_rad.sin())
                    }
                    _ => (0.0, 1.0),
                };
                let damping = match &params.law {
                    sinew_model::MuscleLaw::Millard2012(m) => {
                        let mut m = m.clone();
                        m.apply_load_time_adjustments(params.ignore_tendon_compliance);
                        m.fiber_damping
                    }
                    _ => 0.0,
                };
                muscles.push(Entry {
                    name: f.name.clone(),
                    path: paths.index_of(sinew_model::ForceId(i as u32)),
                    dynamics,
                    lo_m: params.optimal_fiber_length_m,
                    vmax: params.max_contraction_velocity,
                    fmax_n: params.max_isometric_force_n,
                    damping,
                    height_m,
                    sin_max,
                });
            }
        }
        Ok(StateSampler { tree, paths, muscles })
    }

    /// Per-thread buffers.
    pub fn data(&self) -> SamplerData {
        let nu = self.tree.nu;
        SamplerData { kin: KinematicsData::new(&self.tree), path_data: self.paths.paths.iter().map(|p| PathData::new(p, nu)).collect(), zdot: vec![0.0; 4] }
    }

    /// Samples of every model muscle at coordinates `q`, speeds `u` (model coordinate
    /// order), muscle states `z[k]` (muscle `k`'s states in its `state_names` order) and
    /// excitations `excitation[k]`, written to `out` (one per muscle). Errors are
    /// `(muscle, message)` where OpenSim would throw.
    pub fn sample(
        &self,
        model: &Model,
        data: &mut SamplerData,
        q: &[f64],
        u: &[f64],
        z: &[Vec<f64>],
        excitation: &[f64],
        out: &mut [MuscleSample],
    ) -> Result<(), (String, String)> {
        data.kin.update_positions(&self.tree, q);
        data.kin.update_velocities(&self.tree, u);
        for (k, m) in self.muscles.iter().enumerate() {
            let Some(path) = m.path else {
                out[k] = MuscleSample::default();
                continue;
            };
            let pd = &mut data.path_data[path];
            let cp = &self.paths.paths[path];
            pd.compute_geometry(model, cp, &data.kin, q);
            let speed = if m.dynamics.needs_speed() {
                pd.compute_speed(model, cp, &data.kin, q, u);
                pd.lengthening_speed_mps
            } else {
                0.0
            };
            let length = pd.length_m;
            let e = excitation[k];
            let zk = &z[k];
            let err = |msg: &str| (m.name.clone(), msg.to_string());
            let zdot = &mut data.zdot[..zk.len()];
            m.dynamics.evaluate(zk, length, speed, e, zdot).map_err(err)?;
            out[k] = match &m.dynamics {
                MuscleDynamics::Millard { law, activation, .. } => {
                    let names = m.dynamics.state_names();
                    let a_raw = names.iter().position(|s| *s == "activation").map(|i| zk[i]).unwrap_or(e);
                    let a = a_raw.max(activation.minimum_activation).min(1.0);
                    match names.iter().position(|s| *s == "fiber_length") {
                        None => super::sample_of_rigid_state(&law.rigid_tendon_state(length, speed, a_raw), e),
                        Some(i) => {
                            let l_min = law.minimum_fiber_length_m();
                            let lce = zk[i].max(l_min);
                            let l_n = lce / m.lo_m;
                            let fal = law.active_force_length().value(l_n);
                            let fpe = law.fiber_force_length().value(l_n);
                            let v = zdot[i];
                            let clamped = (lce <= l_min && v <= 0.0) || lce < l_min;
                            let (v, active, passive) = if clamped {
                                (0.0, 0.0, 0.0)
                            } else {
                                let v_n = v / (m.lo_m * m.vmax);
                                let fv = law.force_velocity().value(v_n);
                                (v, m.fmax_n * (a * fal * fv), m.fmax_n * fpe + m.fmax_n * m.damping * v_n)
                            };
                            MuscleSample {
                                activation: a,
                                excitation: e,
                                normalized_fiber_length: l_n,
                                fiber_velocity_mps: v,
                                active_force_length_multiplier: fal,
                                active_fiber_force_n: active,
                                passive_fiber_force_n: passive,
                            }
                        }
                    }
                }
                MuscleDynamics::Thelen { law, activation, lts_m, .. } => {
                    // Thelen2003Muscle: active force from the force equilibrium along the tendon.
                    let a = zk[0].max(activation.minimum_activation).min(1.0);
                    let l_min = law.minimum_fiber_length_m();
                    let lce = zk[1].max(l_min);
                    let l_n = lce / m.lo_m;
                    let s = if lce > 0.0 { m.height_m / lce } else { 1.0 };
                    let cos = if s < m.sin_max { s.asin().cos() } else { m.sin_max.asin().cos() };
                    let fse = law.tendon_force_length((length - lce * cos) / lts_m);
                    let fal = law.active_force_length(l_n);
                    let fpe = law.passive_force_length(l_n);
                    let v = zdot[1];
                    let active = if v == 0.0 && lce <= l_min { 0.0 } else { m.fmax_n * (fse / cos - fpe) };
                    MuscleSample {
                        activation: a,
                        excitation: e,
                        normalized_fiber_length: l_n,
                        fiber_velocity_mps: v,
                        active_force_length_multiplier: fal,
                        active_fiber_force_n: active,
                        passive_fiber_force_n: m.fmax_n * fpe,
                    }
                }
            };
        }
        Ok(())
    }

    /// Names of the model's muscles (sample order).
    pub fn muscle_names(&self) -> impl Iterator<Item = &str> {
        self.muscles.iter().map(|m| m.name.as_str())
    }
}

/// Probe values for every row of a states table (ProbeReporter's `<name>_probes.sto` rows).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeTable {
    /// Column labels (without `time`).
    pub labels: Vec<String>,
    /// Row times, s.
    pub time_s: Vec<f64>,
    /// One row of values per time, W.
    pub rows: Vec<Vec<f64>>,
}

/// Evaluates every probe of `probes` on each row of `states` (file name `states_file`) with
/// the excitations of `controls` (per actuator name, linear in time between rows as OpenSim's
/// ControlLinear; `None`: zero excitations, as a model without controllers).
/// State columns are accepted by path (`/jointset/<joint>/<coord>/value`, `.../speed`,
/// `/forceset/<muscle>/activation`) or by the pre-4.0 names (`<coord>`, `<coord>_u`,
/// `<muscle>.activation`); every state variable of a probed muscle and every coordinate must
/// have a column. Degrees are converted when the header says `inDegrees=yes`.
pub fn evaluate_states(
    model: &Model,
    probes: &ProbeSet,
    states: &Table,
    states_file: &str,
    controls: Option<(&Table, &str)>,
) -> Result<ProbeTable, MetabolicsError> {
    let sampler = StateSampler::new(model)?;
    let nq = model.coordinates.len();
    let used = probes.used_muscles();
    // Coordinate columns.
    let mut q_cols = Vec::with_capacity(nq);
    let mut u_cols = Vec::with_capacity(nq);
    for c in &model.coordinates {
        let joint = &model.joints[c.joint.idx()].name;
        q_cols.push(find_column(states, states_file, &format!("/jointset/{joint}/{}/value", c.name), std::slice::from_ref(&c.name))?);
        u_cols.push(find_column(states, states_file, &format!("/jointset/{joint}/{}/speed", c.name), &[format!("{}_u", c.name)])?);
    }
    // Muscle columns (only muscles a probe uses need them).
    let mut cols: Vec<MuscleColumns> = Vec::new();
    for (k, m) in sampler.muscles.iter().enumerate() {
        let mut c = MuscleColumns { states: Vec::new(), control: None };
        if used.contains(&k) {
            for s in m.dynamics.state_names() {
                c.states.push(find_column(states, states_file, &format!("/forceset/{}/{s}", m.name), &[format!("{}.{s}", m.name)])?);
            }
            if let Some((ct, _)) = controls {
                c.control = ct.column_index(&m.name).or_else(|| ct.column_index(&format!("/forceset/{}", m.name)));
            }
        }
        cols.push(c);
    }
    let labels = probes.labels();
    let mut out = ProbeTable { labels, time_s: Vec::new(), rows: Vec::new() };
    let mut data = sampler.data();
    let mut q = vec![0.0; nq];
    let mut u = vec![0.0; nq];
    let mut z: Vec<Vec<f64>> = sampler.muscles.iter().map(|m| vec![0.0; m.dynamics.state_count()]).collect();
    let mut exc = vec![0.0; sampler.muscles.len()];
    let mut samples = vec![MuscleSample::default(); sampler.muscles.len()];
    let mut values = Vec::new();
    let non_finite =
        |file: &str, row: usize, label: &str| MetabolicsError::BadInput { file: file.into(), message: format!("row {row}: column '{label}' is not finite") };
    for row in 0..states.time.len() {
        let t = states.time[row];
        if !t.is_finite() {
            return Err(non_finite(states_file, row + 1, "time"));
        }
        for (i, c) in model.coordinates.iter().enumerate() {
            let scale = if states.in_degrees && c.motion_type == MotionType::Rotational { 1f64.to_radians() } else { 1.0 };
            q[i] = states.columns[q_cols[i]][row] * scale;
            u[i] = states.columns[u_cols[i]][row] * scale;
            for (j, v) in [(q_cols[i], q[i]), (u_cols[i], u[i])] {
                if !v.is_finite() {
                    return Err(non_finite(states_file, row + 1, &states.labels[j]));
                }
            }
        }
        for (k, c) in cols.iter().enumerate() {
            for (j, &col) in c.states.iter().enumerate() {
                let v = states.columns[col][row];
                if !v.is_finite() {
                    return Err(non_finite(states_file, row + 1, &states.labels[col]));
                }
                z[k][j] = v;
            }
            if !used.contains(&k) {
                sampler.muscles[k].dynamics.default_state(&mut z[k]);
            }
            exc[k] = match (controls, c.control) {
                (Some((ct, cf)), Some(col)) => {
                    let v = interpolate(&ct.time, &ct.columns[col], t);
                    if !v.is_finite() {
                        return Err(MetabolicsError::BadInput { file: cf.into(), message: format!("control '{}' at t = {t} s is not finite", ct.labels[col]) });
                    }
                    v
                }
                _ => 0.0,
            };
        }
        sampler.sample(model, &mut data, &q, &u, &z, &exc, &mut samples).map_err(|(muscle, message)| MetabolicsError::MuscleState {
            file: states_file.into(),
            row: row + 1,
            time_s: t,
            muscle,
            message,
        })?;
        probes.evaluate(&samples, &mut values);
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(MetabolicsError::BadInput {
                file: states_file.into(),
                message: format!("row {}: probe value '{}' is not finite", row + 1, out.labels[i]),
            });
        }
        out.time_s.push(t);
        out.rows.push(values.clone());
    }
    Ok(out)
}

fn find_column(t: &Table, file: &str, path: &str, aliases: &[String]) -> Result<usize, MetabolicsError> {
    if let Some(i) = t.column_index(path) {
        return Ok(i);
    }
    for a in aliases {
        if let Some(i) = t.column_index(a) {
            return Ok(i);
        }
    }
    let mut tried = vec![path.to_string()];
    tried.extend(aliases.iter().cloned());
    Err(MetabolicsError::MissingColumn { file: file.into(), state: path.into(), tried: tried.join(", ") })
}

/// Linear interpolation of `y(t)` (held constant outside the range; the last of equal times).
fn interpolate(time: &[f64], y: &[f64], t: f64) -> f64 {
    if time.is_empty() {
        return f64::NAN;
    }
    if t <= time[0] {
        return y[0];
    }
    let n = time.len();
    if t >= time[n - 1] {
        return y[n - 1];
    }
    let i = time.partition_point(|&x| x <= t);
    let (t0, t1) = (time[i - 1], time[i]);
    if t == t0 || t1 <= t0 {
        return y[i - 1];
    }
    y[i - 1] + (y[i] - y[i - 1]) * (t - t0) / (t1 - t0)
}
