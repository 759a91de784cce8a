//! Motion preprocessing shared by the ID tool and static optimization, as OpenSim does it:
//! optional low-pass filter (pad, resample, 3rd-order Butterworth forward and backward),
//! degree conversion of rotational coordinates, and one natural quintic interpolating
//! spline per coordinate (q, q-dot and q-ddot from the same spline).

use crate::motion::{MappedMotion, MissingCoordinate, MotionError};
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::filter::preprocess_like_opensim;
use sinew_model::Model;
use std::path::Path;

/// Coordinates as functions of time, sampled at `time`.
pub struct PreparedMotion {
    /// Sample times (after padding/resampling when filtered), s.
    pub time: Vec<f64>,
    /// One spline per coordinate, or a constant for coordinates missing from the file.
    pub coords: Vec<CoordinateCurve>,
}

/// A coordinate's trajectory.
pub enum CoordinateCurve {
    /// Natural quintic spline through the (filtered) samples.
    Spline(DataSpline),
    /// Constant value (coordinate missing from the file).
    Constant(f64),
}

impl CoordinateCurve {
    /// Derivative `d` (0 = value) at time t.
    pub fn eval(&self, t: f64, d: usize) -> f64 {
        match self {
            CoordinateCurve::Spline(s) => s.eval(t, d),
            CoordinateCurve::Constant(v) => {
                if d == 0 {
                    *v
                } else {
                    0.0
                }
            }
        }
    }
}

impl PreparedMotion {
    /// Filters (if `lowpass_hz` is given) and splines a mapped coordinates file.
    pub fn new(model: &Model, motion: &MappedMotion, lowpass_hz: Option<f64>, missing: MissingCoordinate, path: &Path) -> Result<Self, MotionError> {
        let present: Vec<usize> = (0..model.nq()).filter(|&c| motion.values[c].is_some()).collect();
        let cols: Vec<Vec<f64>> = present.iter().map(|&c| motion.values[c].clone().unwrap()).collect();
        let err = |m: String| MotionError { path: path.to_path_buf(), message: m };
        if motion.time.len() < 4 {
            return Err(err(format!("a motion needs at least 4 rows to be splined, this one has {}", motion.time.len())));
        }
        let (time, cols) = preprocess_like_opensim(&motion.time, &cols, lowpass_hz).map_err(|e| err(e.to_string()))?;
        let mut coords: Vec<CoordinateCurve> = (0..model.nq())
            .map(|c| {
                CoordinateCurve::Constant(match missing {
                    MissingCoordinate::Zero => 0.0,
                    MissingCoordinate::Default => model.coordinates[c].default_value,
                })
            })
            .collect();
        // A constant column's interpolating spline is that constant (skip the spline fit); the
        // others share GCVSPL's factorisations (same knots).
        let mut varying = Vec::new();
        for (k, &c) in present.iter().enumerate() {
            if cols[k].iter().all(|v| *v == cols[k][0]) {
                coords[c] = CoordinateCurve::Constant(cols[k][0]);
            } else {
                varying.push(k);
            }
        }
        let refs: Vec<&[f64]> = varying.iter().map(|&k| cols[k].as_slice()).collect();
        let splines = DataSpline::natural_quintic_columns(&time, &refs)
            .map_err(|e| err(format!("coordinate '{}': {}", model.coordinates[present[varying[e.column]]].name, e.source)))?;
        for (s, &k) in splines.into_iter().zip(&varying) {
            coords[present[k]] = CoordinateCurve::Spline(s);
        }
        Ok(PreparedMotion { time, coords })
    }

    /// q, u and u-dot at time t into the given buffers.
    pub fn state_at(&self, t: f64, q: &mut [f64], u: &mut [f64], udot: &mut [f64]) {
        for (c, curve) in self.coords.iter().enumerate() {
            q[c] = curve.eval(t, 0);
            u[c] = curve.eval(t, 1);
            udot[c] = curve.eval(t, 2);
        }
    }

    /// Sample times within `[t0, t1]`.
    pub fn times_in(&self, range: Option<(f64, f64)>) -> Vec<f64> {
        let (a, b) = range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        self.time.iter().copied().filter(|t| *t >= a && *t <= b).collect()
    }
}

impl PreparedMotion {
    /// States at every sample time as OpenSim's AnalyzeTool forms them: q from the spline,
    /// u from its derivative, then the coupler constraints assembled.
    pub fn states(&self, model: &Model) -> crate::motion::States {
        let nu = model.nq();
        let mut st = crate::motion::States { time: self.time.clone(), q: Vec::with_capacity(self.time.len()), u: Vec::with_capacity(self.time.len()) };
        let mut udot = vec![0.0; nu];
        for &t in &self.time {
            let (mut q, mut u) = (vec![0.0; nu], vec![0.0; nu]);
            self.state_at(t, &mut q, &mut u, &mut udot);
            crate::motion::assemble_couplers(model, &mut q, &mut u);
            st.q.push(q);
            st.u.push(u);
        }
        st
    }
}

/// States for an analysis from a mapped file: a states file with a speed column for every
/// coordinate value (and no filter) is used as is; otherwise the coordinates are filtered
/// (if asked) and splined as OpenSim's AnalyzeTool does.
pub fn analysis_states(model: &Model, motion: &MappedMotion, lowpass_hz: Option<f64>, path: &Path) -> Result<crate::motion::States, MotionError> {
    let has_all_speeds = (0..model.nq()).all(|c| motion.values[c].is_none() || motion.speeds[c].is_some());
    if lowpass_hz.is_none() && has_all_speeds && motion.speeds.iter().any(|s| s.is_some()) {
        return motion.states(model, MissingCoordinate::Zero, path);
    }
    Ok(PreparedMotion::new(model, motion, lowpass_hz, MissingCoordinate::Zero, path)?.states(model))
}
