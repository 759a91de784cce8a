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
        let (time, cols) = preprocess_like_opensim(&motion.time, &cols, lowpass_hz).map_err(err)?;
        let mut coords: Vec<CoordinateCurve> = (0..model.nq())
            .map(|c| {
                CoordinateCurve::Constant(match missing {
                    MissingCoordinate::Zero => 0.0,
                    MissingCoordinate::Default => model.coordinates[c].default_value,
                })
            })
            .collect();
        for (k, &c) in present.iter().enumerate() {
            let s = DataSpline::natural_quintic(&time, &cols[k]).map_err(|m| err(format!("coordinate '{}': {m}", model.coordinates[c].name)))?;
            coords[c] = CoordinateCurve::Spline(s);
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
