//! `Bhargava2004MuscleMetabolicsProbe` as OpenSim 4.6 computes it
//! (`Simulation/Model/Bhargava2004MuscleMetabolicsProbe.cpp`), in W per muscle:
//! activation heat `m (A_s u_s + A_f u_f)` and maintenance heat `m g(l̃) (M_s u_s + M_f u_f)`
//! with the recruited fibres `u_s = r sin(π u / 2)`, `u_f = (1 - r)(1 - cos(π u / 2))` and the
//! fibre-length dependence `g` (`normalized_fiber_length_dependence_on_maintenance_rate`, a
//! function of the normalized fibre length); shortening heat `-α v` with `α = 0.25 F_total`
//! when shortening, 0 when lengthening (or, with `use_force_dependent_shortening_prop_constant`,
//! `0.16 a f_L F_max + 0.18 F_total` and `0.157 F_total`); mechanical work `-F_active v` (only
//! shortening unless `include_negative_mechanical_work`); `forbid_negative_total_power` raises
//! the shortening heat so a muscle's total is not negative; the heat is at least 1 W/kg with
//! `enforce_minimum_heat_rate_per_muscle` (when all three heat terms are on).

use super::{f64_in, Ctx, MetabolicsError, MuscleSample, ProbeSet};
use sinew_model::math::function::Function;
use std::f64::consts::PI;

/// A Bhargava2004 probe's options (OpenSim property names) and muscle parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Bhargava2004 {
    /// `activation_rate_on`.
    pub activation_rate_on: bool,
    /// `maintenance_rate_on`.
    pub maintenance_rate_on: bool,
    /// `shortening_rate_on`.
    pub shortening_rate_on: bool,
    /// `basal_rate_on`.
    pub basal_rate_on: bool,
    /// `mechanical_work_rate_on`.
    pub mechanical_work_rate_on: bool,
    /// `enforce_minimum_heat_rate_per_muscle`.
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// `normalized_fiber_length_dependence_on_maintenance_rate` (default: piecewise linear
    /// through (0, 0.5), (0.5, 0.5), (1, 1), (1.5, 0), (2, 0)).
    pub maintenance_length_dependence: Function,
    /// `use_force_dependent_shortening_prop_constant`.
    pub use_force_dependent_shortening_prop_constant: bool,
    /// `basal_coefficient`, W/kg^exponent.
    pub basal_coefficient: f64,
    /// `basal_exponent`.
    pub basal_exponent: f64,
    /// `muscle_effort_scaling_factor`.
    pub muscle_effort_scaling_factor: f64,
    /// `include_negative_mechanical_work`.
    pub include_negative_mechanical_work: bool,
    /// `forbid_negative_total_power`.
    pub forbid_negative_total_power: bool,
    /// `report_total_metabolics_only`.
    pub report_total_metabolics_only: bool,
    /// The muscle parameter set, in file order.
    pub muscles: Vec<BhargavaMuscle>,
}

/// One `Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter`.
#[derive(Clone, Debug, PartialEq)]
pub struct BhargavaMuscle {
    /// Muscle name.
    pub name: String,
    /// Index among the model's muscles.
    pub muscle: usize,
    /// `ratio_slow_twitch_fibers`.
    pub ratio_slow_twitch_fibers: f64,
    /// Mass used, kg.
    pub muscle_mass_kg: f64,
    /// `activation_constant_slow_twitch`, W/kg.
    pub activation_constant_slow_twitch: f64,
    /// `activation_constant_fast_twitch`, W/kg.
    pub activation_constant_fast_twitch: f64,
    /// `maintenance_constant_slow_twitch`, W/kg.
    pub maintenance_constant_slow_twitch: f64,
    /// `maintenance_constant_fast_twitch`, W/kg.
    pub maintenance_constant_fast_twitch: f64,
}

impl Bhargava2004 {
    /// Reads the probe element of `ctx`.
    pub(crate) fn parse(ctx: &Ctx, set: &ProbeSet) -> Result<Self, MetabolicsError> {
        let curve_tag = "normalized_fiber_length_dependence_on_maintenance_rate";
        let maintenance_length_dependence = match ctx.node.children().find(|n| n.has_tag_name(curve_tag)) {
            None => Function::piecewise_linear(vec![0.0, 0.5, 1.0, 1.5, 2.0], vec![0.5, 0.5, 1.0, 0.0, 0.0]).expect("default curve"),
            Some(n) => {
                let Some(f) = n.children().find(|c| c.is_element()) else {
                    return Err(ctx.bad(n, format!("<{curve_tag}> has no function")));
                };
                sinew_model::io::osim::functions::parse_function(f).map_err(|e| ctx.bad(f, format!("<{curve_tag}>: {} {}", e.element, e.message)))?
            }
        };
        let mut p = Bhargava2004 {
            activation_rate_on: ctx.bool_prop("activation_rate_on", true)?,
            maintenance_rate_on: ctx.bool_prop("maintenance_rate_on", true)?,
            shortening_rate_on: ctx.bool_prop("shortening_rate_on", true)?,
            basal_rate_on: ctx.bool_prop("basal_rate_on", true)?,
            mechanical_work_rate_on: ctx.bool_prop("mechanical_work_rate_on", true)?,
            enforce_minimum_heat_rate_per_muscle: ctx.bool_prop("enforce_minimum_heat_rate_per_muscle", true)?,
            maintenance_length_dependence,
            use_force_dependent_shortening_prop_constant: ctx.bool_prop("use_force_dependent_shortening_prop_constant", false)?,
            basal_coefficient: ctx.f64_prop("basal_coefficient", 1.2)?,
            basal_exponent: ctx.f64_prop("basal_exponent", 1.0)?,
            muscle_effort_scaling_factor: ctx.f64_prop("muscle_effort_scaling_factor", 1.0)?,
            include_negative_mechanical_work: ctx.bool_prop("include_negative_mechanical_work", true)?,
            forbid_negative_total_power: ctx.bool_prop("forbid_negative_total_power", true)?,
            report_total_metabolics_only: ctx.bool_prop("report_total_metabolics_only", true)?,
            muscles: Vec::new(),
        };
        let params = super::parameter_elements(
            ctx.node,
            "Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameterSet",
            "Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter",
        );
        for n in params {
            let c = super::read_muscle_parameter(ctx, n, set)?;
            p.muscles.push(BhargavaMuscle {
                name: c.name,
                muscle: c.muscle,
                ratio_slow_twitch_fibers: c.ratio_slow_twitch_fibers,
                muscle_mass_kg: c.muscle_mass_kg,
                activation_constant_slow_twitch: f64_in(ctx, n, "activation_constant_slow_twitch", 40.0)?,
                activation_constant_fast_twitch: f64_in(ctx, n, "activation_constant_fast_twitch", 133.0)?,
                maintenance_constant_slow_twitch: f64_in(ctx, n, "maintenance_constant_slow_twitch", 74.0)?,
                maintenance_constant_fast_twitch: f64_in(ctx, n, "maintenance_constant_fast_twitch", 111.0)?,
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
            let e = self.muscle_rate_w(mm, set.constants[mm.muscle].max_isometric_force_n, &samples[mm.muscle]);
            out[start] += e;
            if !self.report_total_metabolics_only {
                out.push(e);
            }
        }
    }

    /// One muscle's metabolic rate, W.
    pub fn muscle_rate_w(&self, mm: &BhargavaMuscle, fmax_n: f64, s: &MuscleSample) -> f64 {
        let k = self.muscle_effort_scaling_factor;
        let activation = k * s.activation;
        let excitation = k * s.excitation;
        let active = k * s.active_fiber_force_n;
        let total_force = active + s.passive_fiber_force_n;
        let v = s.fiber_velocity_mps;
        let r = mm.ratio_slow_twitch_fibers;
        let u_slow = r * (PI / 2.0 * excitation).sin();
        let u_fast = (1.0 - r) * (1.0 - (PI / 2.0 * excitation).cos());
        let f_iso = activation * s.active_force_length_multiplier * fmax_n;
        let mass = mm.muscle_mass_kg;
        let (mut a_dot, mut m_dot, mut s_dot, mut w_dot) = (0.0, 0.0, 0.0, 0.0);
        if self.forbid_negative_total_power || self.activation_rate_on {
            a_dot = mass * (mm.activation_constant_slow_twitch * u_slow + mm.activation_constant_fast_twitch * u_fast);
        }
        if self.forbid_negative_total_power || self.maintenance_rate_on {
            let g = self.maintenance_length_dependence.eval(s.normalized_fiber_length).value;
            m_dot = mass * g * (mm.maintenance_constant_slow_twitch * u_slow + mm.maintenance_constant_fast_twitch * u_fast);
        }
        if self.forbid_negative_total_power || self.shortening_rate_on {
            let alpha = if self.use_force_dependent_shortening_prop_constant {
                if v <= 0.0 {
                    0.16 * f_iso + 0.18 * total_force
                } else {
                    0.157 * total_force
                }
            } else if v <= 0.0 {
                0.25 * total_force
            } else {
                0.0
            };
            s_dot = -alpha * v;
        }
        if self.forbid_negative_total_power || self.mechanical_work_rate_on {
            w_dot = if self.include_negative_mechanical_work || v <= 0.0 { -active * v } else { 0.0 };
        }
        if self.forbid_negative_total_power {
            let total = a_dot + m_dot + s_dot + w_dot;
            if total < 0.0 {
                s_dot -= total;
            }
        }
        super::sum_heat_and_work(
            &[(self.activation_rate_on, a_dot), (self.maintenance_rate_on, m_dot), (self.shortening_rate_on, s_dot)],
            self.enforce_minimum_heat_rate_per_muscle.then_some(mass),
            self.mechanical_work_rate_on.then_some(w_dot),
        )
    }
}
