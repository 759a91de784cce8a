//! `Umberger2010MuscleMetabolicsProbe` as OpenSim 4.6 computes it
//! (`Simulation/Model/Umberger2010MuscleMetabolicsProbe.cpp`).
//!
//! Per muscle (W/kg, times the muscle mass): activation-maintenance heat
//! `S A^0.6 (128 (1 - r) + 25)` (above optimal length `0.4 h + 0.6 h f_L`), shortening heat
//! (slow and fast fibres, `α_s = 100 / (v_max / 2.5)`, `α_f = 153 / v_max`, slow part capped at
//! 100 W/kg; lengthening `4.0 α_s ṽ` with `include_negative_mechanical_work`, else `0.3 α_s ṽ`),
//! times `f_L` above optimal length, and mechanical work `-F_active v / m` (only shortening
//! unless `include_negative_mechanical_work`). `A = u` when `u > a`, else `(u + a) / 2`; `ṽ` is
//! the fibre velocity in optimal fibre lengths per second. The 4.6 defaults carry Uchida et al.
//! (2016)'s modifications: `use_Bhargava_recruitment_model` (the slow-twitch ratio replaced by
//! the recruited share `u_s / (u_s + u_f)`), `include_negative_mechanical_work` and
//! `forbid_negative_total_power` (the shortening heat raised so the muscle's total is not
//! negative). The heat rate is at least 1 W/kg with `enforce_minimum_heat_rate_per_muscle`.
//! Muscle mass: `provided_muscle_mass`, or `F_max / specific_tension · density · l_o`.

use super::{Ctx, MetabolicsError, MuscleSample, ProbeSet};
use std::f64::consts::PI;

/// An Umberger2010 probe's options (OpenSim property names) and muscle parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Umberger2010 {
    /// `activation_maintenance_rate_on`.
    pub activation_maintenance_rate_on: bool,
    /// `shortening_rate_on`.
    pub shortening_rate_on: bool,
    /// `basal_rate_on`.
    pub basal_rate_on: bool,
    /// `mechanical_work_rate_on`.
    pub mechanical_work_rate_on: bool,
    /// `enforce_minimum_heat_rate_per_muscle` (heat rate at least 1 W/kg).
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// `aerobic_factor` S (1.5 aerobic, 1.0 anaerobic).
    pub aerobic_factor: f64,
    /// `basal_coefficient`, W/kg^exponent.
    pub basal_coefficient: f64,
    /// `basal_exponent`.
    pub basal_exponent: f64,
    /// `muscle_effort_scaling_factor` (scales activation, excitation and active force).
    pub muscle_effort_scaling_factor: f64,
    /// `use_Bhargava_recruitment_model` (Uchida 2016).
    pub use_bhargava_recruitment_model: bool,
    /// `include_negative_mechanical_work` (Uchida 2016).
    pub include_negative_mechanical_work: bool,
    /// `forbid_negative_total_power` (Uchida 2016).
    pub forbid_negative_total_power: bool,
    /// `report_total_metabolics_only`.
    pub report_total_metabolics_only: bool,
    /// The muscle parameter set, in file order.
    pub muscles: Vec<UmbergerMuscle>,
}

/// One `Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter`.
#[derive(Clone, Debug, PartialEq)]
pub struct UmbergerMuscle {
    /// Muscle name.
    pub name: String,
    /// Index of the muscle among the model's muscles.
    pub muscle: usize,
    /// `ratio_slow_twitch_fibers` in [0, 1].
    pub ratio_slow_twitch_fibers: f64,
    /// Mass used, kg (provided, or from specific tension and density).
    pub muscle_mass_kg: f64,
}

impl Umberger2010 {
    /// Reads the probe element of `ctx`; muscle names resolved against `set.muscles`.
    pub(crate) fn parse(ctx: &Ctx, set: &ProbeSet) -> Result<Self, MetabolicsError> {
        let mut p = Umberger2010 {
            activation_maintenance_rate_on: ctx.bool_prop("activation_maintenance_rate_on", true)?,
            shortening_rate_on: ctx.bool_prop("shortening_rate_on", true)?,
            basal_rate_on: ctx.bool_prop("basal_rate_on", true)?,
            mechanical_work_rate_on: ctx.bool_prop("mechanical_work_rate_on", true)?,
            enforce_minimum_heat_rate_per_muscle: ctx.bool_prop("enforce_minimum_heat_rate_per_muscle", true)?,
            aerobic_factor: ctx.f64_prop("aerobic_factor", 1.5)?,
            basal_coefficient: ctx.f64_prop("basal_coefficient", 1.2)?,
            basal_exponent: ctx.f64_prop("basal_exponent", 1.0)?,
            muscle_effort_scaling_factor: ctx.f64_prop("muscle_effort_scaling_factor", 1.0)?,
            use_bhargava_recruitment_model: ctx.bool_prop("use_Bhargava_recruitment_model", true)?,
            include_negative_mechanical_work: ctx.bool_prop("include_negative_mechanical_work", true)?,
            forbid_negative_total_power: ctx.bool_prop("forbid_negative_total_power", true)?,
            report_total_metabolics_only: ctx.bool_prop("report_total_metabolics_only", true)?,
            muscles: Vec::new(),
        };
        let set_tag = "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet";
        let param_tag = "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter";
        let params = super::parameter_elements(ctx.node, set_tag, param_tag);
        for n in params {
            let c = super::read_muscle_parameter(ctx, n, set)?;
            p.muscles.push(UmbergerMuscle {
                name: c.name,
                muscle: c.muscle,
                ratio_slow_twitch_fibers: c.ratio_slow_twitch_fibers,
                muscle_mass_kg: c.muscle_mass_kg,
            });
        }
        Ok(p)
    }

    /// Appends TOTAL (and BASAL and per-muscle values unless total only), W.
    pub(crate) fn evaluate(&self, set: &ProbeSet, samples: &[MuscleSample], out: &mut Vec<f64>) {
        let start = out.len();
        let basal = if self.basal_rate_on { self.basal_coefficient * set.body_mass_kg.powf(self.basal_exponent) } else { 0.0 };
        out.push(basal);
        if !self.report_total_metabolics_only {
            out.push(basal);
        }
        for mm in &self.muscles {
            let e =
                self.muscle_rate_w(mm, set.constants[mm.muscle].optimal_fiber_length_m, set.constants[mm.muscle].max_contraction_velocity, &samples[mm.muscle]);
            out[start] += e;
            if !self.report_total_metabolics_only {
                out.push(e);
            }
        }
    }

    /// One muscle's metabolic rate, W.
    pub fn muscle_rate_w(&self, mm: &UmbergerMuscle, lo_m: f64, vmax: f64, s: &MuscleSample) -> f64 {
        let k = self.muscle_effort_scaling_factor;
        let activation = k * s.activation;
        let excitation = k * s.excitation;
        let mut active_force = k * s.active_fiber_force_n;
        let l_n = s.normalized_fiber_length;
        let v = s.fiber_velocity_mps;
        let v_n = v / lo_m;
        let a_dep = if excitation > activation { excitation } else { (excitation + activation) / 2.0 };
        let f_iso = s.active_force_length_multiplier;
        let mut r = mm.ratio_slow_twitch_fibers;
        if self.use_bhargava_recruitment_model {
            let u_slow = r * (0.5 * PI * excitation).sin();
            let u_fast = (1.0 - r) * (1.0 - (0.5 * PI * excitation).cos());
            r = if excitation == 0.0 { 1.0 } else { u_slow / (u_slow + u_fast) };
        }
        let s_f = self.aerobic_factor;
        let mut am = 0.0;
        if self.forbid_negative_total_power || self.activation_maintenance_rate_on {
            let h = 128.0 * (1.0 - r) + 25.0;
            am = if l_n <= 1.0 { s_f * a_dep.powf(0.6) * h } else { s_f * a_dep.powf(0.6) * (0.4 * h + 0.6 * h * f_iso) };
        }
        let mut sh = 0.0;
        if self.forbid_negative_total_power || self.shortening_rate_on {
            let v_fast = vmax;
            let v_slow = vmax / 2.5;
            let alpha_fast = 153.0 / v_fast;
            let alpha_slow = 100.0 / v_slow;
            if v_n <= 0.0 {
                let slow = (-alpha_slow * v_n).min(100.0);
                let fast = alpha_fast * v_n * (1.0 - r);
                sh = s_f * a_dep.powi(2) * (slow * r - fast);
            } else {
                let c = if self.include_negative_mechanical_work { 4.0 } else { 0.3 };
                sh = s_f * a_dep * (c * alpha_slow * v_n);
            }
            if l_n > 1.0 {
                sh *= f_iso;
            }
        }
        if active_force < 0.0 {
            active_force = 0.0;
        }
        let mut work = 0.0;
        if self.forbid_negative_total_power || self.mechanical_work_rate_on {
            work = if self.include_negative_mechanical_work || v <= 0.0 { -active_force * v } else { 0.0 };
            work /= mm.muscle_mass_kg;
        }
        if self.forbid_negative_total_power {
            let total = am + sh + work;
            if total < 0.0 {
                sh -= total;
            }
        }
        let e = super::sum_heat_and_work(
            &[(self.activation_maintenance_rate_on, am), (self.shortening_rate_on, sh)],
            self.enforce_minimum_heat_rate_per_muscle.then_some(1.0),
            self.mechanical_work_rate_on.then_some(work),
        );
        e * mm.muscle_mass_kg
    }
}
