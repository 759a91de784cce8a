//! Scores of a hybrid run, as a design study compares devices (seed 003's objectives): muscle
//! effort, peak strap force and relative displacement per axis, peak controller torque; and
//! the gain each controller exposes as a design variable.

use super::controller::{ControlLaw, Controller};
use super::HybridResult;

/// Objectives of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Objectives {
    /// `∫ sum_i a_i^2 dt` over the recruited muscles and actuators (trapezoid rule), s.
    pub effort_integral: f64,
    /// Per strap, the largest |force| on the exoskeleton per axis, N.
    pub peak_strap_force_n: Vec<[f64; 3]>,
    /// Per strap, the largest |relative displacement| per axis, m.
    pub peak_displacement_m: Vec<[f64; 3]>,
    /// Per controller, the largest |torque|, N m.
    pub peak_controller_torque_nm: Vec<f64>,
}

impl Objectives {
    /// Scores a run.
    pub fn of(r: &HybridResult) -> Objectives {
        let effort: Vec<f64> = r.activation.iter().map(|a| a.iter().map(|x| x * x).sum()).collect();
        let effort_integral = r.time_s.windows(2).zip(effort.windows(2)).map(|(t, e)| 0.5 * (t[1] - t[0]) * (e[0] + e[1])).sum();
        let ns = r.strap_names.len();
        let mut f = vec![[0.0f64; 3]; ns];
        let mut d = vec![[0.0f64; 3]; ns];
        for row in &r.straps {
            for (k, s) in row.iter().enumerate() {
                for a in 0..3 {
                    f[k][a] = f[k][a].max(s.force_on_exo_n[a].abs());
                    d[k][a] = d[k][a].max(s.displacement_m[a].abs());
                }
            }
        }
        let mut tq = vec![0.0f64; r.controller_names.len()];
        for row in &r.controller_torque_nm {
            for (k, v) in row.iter().enumerate() {
                tq[k] = tq[k].max(v.abs());
            }
        }
        Objectives { effort_integral, peak_strap_force_n: f, peak_displacement_m: d, peak_controller_torque_nm: tq }
    }
}

impl Controller {
    /// The law's gain as a design variable: interference `gain_m`, assistance `fraction`, PD
    /// `kp`, profile: its peak torque (N m; the shape kept).
    pub fn set_gain(&mut self, value: f64) {
        match &mut self.law {
            ControlLaw::InterferenceReduction { gain_m, .. } => *gain_m = value,
            ControlLaw::Assistance { fraction, .. } => *fraction = value,
            ControlLaw::Pd { kp, .. } => *kp = value,
            ControlLaw::Profile { torque_nm, .. } => {
                let peak = torque_nm.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if peak > 0.0 {
                    torque_nm.iter_mut().for_each(|t| *t *= value / peak);
                }
            }
        }
    }
}
