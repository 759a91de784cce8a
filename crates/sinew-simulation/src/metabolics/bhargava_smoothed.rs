//! `Bhargava2004SmoothedMuscleMetabolics` as OpenSim 4.6 computes it
//! (`Simulation/Model/Bhargava2004SmoothedMuscleMetabolics.cpp`): a model component (not a
//! probe; found anywhere in the model file) with Bhargava's terms where the velocity, power
//! and heat-rate conditionals are optionally smoothed (`use_smoothing`, `smoothing_type`
//! `tanh` or `huber`, `velocity_smoothing`, `power_smoothing`, `heat_rate_smoothing`). The
//! fibre-length dependence of the maintenance heat is fixed (piecewise linear through
//! (0, 0.5), (0.5, 0.5), (1, 1), (1.5, 0), (10, 0)); the basal rate is always in the total;
//! the mechanical work and the minimum heat rate are always on; the fibre velocity carries
//! 4.6's `eps = 1e-16` in the shortening terms. Muscles by socket (`socket_muscle`); muscles
//! that apply no force are skipped, as 4.6 does. Outputs here: `<name>_TOTAL`
//! (`total_metabolic_rate`) and `<name>_<muscle>` (`muscle_metabolic_rate`).

use super::{bool_in, f64_in, Ctx, MetabolicsError, MuscleSample, ProbeSet};
use sinew_model::math::function::Function;
use std::f64::consts::PI;

/// How the conditionals are smoothed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Smoothing {
    /// `use_smoothing = false`: sharp conditionals.
    None,
    /// `smoothing_type = tanh`.
    Tanh,
    /// `smoothing_type = huber` (tanh for the shortening constant, as 4.6).
    Huber,
}

/// A Bhargava2004SmoothedMuscleMetabolics component.
#[derive(Clone, Debug, PartialEq)]
pub struct Bhargava2004Smoothed {
    /// `enforce_minimum_heat_rate_per_muscle`.
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// `use_force_dependent_shortening_prop_constant`.
    pub use_force_dependent_shortening_prop_constant: bool,
    /// `basal_coefficient`.
    pub basal_coefficient: f64,
    /// `basal_exponent`.
    pub basal_exponent: f64,
    /// `muscle_effort_scaling_factor`.
    pub muscle_effort_scaling_factor: f64,
    /// `include_negative_mechanical_work`.
    pub include_negative_mechanical_work: bool,
    /// `forbid_negative_total_power`.
    pub forbid_negative_total_power: bool,
    /// Smoothing.
    pub smoothing: Smoothing,
    /// `velocity_smoothing`.
    pub velocity_smoothing: f64,
    /// `power_smoothing`.
    pub power_smoothing: f64,
    /// `heat_rate_smoothing`.
    pub heat_rate_smoothing: f64,
    /// The fixed maintenance fibre-length dependence.
    pub length_dependence: Function,
    /// Muscle parameters (muscles that apply force), in file order.
    pub muscles: Vec<super::bhargava::BhargavaMuscle>,
}

impl Bhargava2004Smoothed {
    /// Reads the component element of `ctx`; muscles from each parameter's `socket_muscle`.
    pub(crate) fn parse(ctx: &Ctx, set: &ProbeSet, model: &sinew_model::Model) -> Result<Self, MetabolicsError> {
        let use_smoothing = ctx.bool_prop("use_smoothing", false)?;
        let kind = ctx.text("smoothing_type").unwrap_or("tanh").trim();
        let smoothing = match (use_smoothing, kind) {
            (false, _) => Smoothing::None,
            (true, "tanh") => Smoothing::Tanh,
            (true, "huber") => Smoothing::Huber,
            (true, other) => return Err(ctx.bad(ctx.node, format!("smoothing_type '{other}' is not tanh or huber"))),
        };
        let mut p = Bhargava2004Smoothed {
            enforce_minimum_heat_rate_per_muscle: ctx.bool_prop("enforce_minimum_heat_rate_per_muscle", true)?,
            use_force_dependent_shortening_prop_constant: ctx.bool_prop("use_force_dependent_shortening_prop_constant", false)?,
            basal_coefficient: ctx.f64_prop("basal_coefficient", 1.2)?,
            basal_exponent: ctx.f64_prop("basal_exponent", 1.0)?,
            muscle_effort_scaling_factor: ctx.f64_prop("muscle_effort_scaling_factor", 1.0)?,
            include_negative_mechanical_work: ctx.bool_prop("include_negative_mechanical_work", true)?,
            forbid_negative_total_power: ctx.bool_prop("forbid_negative_total_power", true)?,
            smoothing,
            velocity_smoothing: ctx.f64_prop("velocity_smoothing", 10.0)?,
            power_smoothing: ctx.f64_prop("power_smoothing", 10.0)?,
            heat_rate_smoothing: ctx.f64_prop("heat_rate_smoothing", 10.0)?,
            length_dependence: Function::piecewise_linear(vec![0.0, 0.5, 1.0, 1.5, 10.0], vec![0.5, 0.5, 1.0, 0.0, 0.0]).expect("fixed curve"),
            muscles: Vec::new(),
        };
        let params = ctx
            .node
            .children()
            .filter(|n| n.has_tag_name("muscle_parameters"))
            .flat_map(|l| l.children().filter(|n| n.has_tag_name("Bhargava2004SmoothedMuscleMetabolics_MuscleParameters")));
        for n in params {
            let label = n.attribute("name").unwrap_or("").to_string();
            let socket = super::child_text(n, "socket_muscle").unwrap_or("").trim();
            let muscle_name = socket.rsplit('/').next().unwrap_or("");
            let Some(muscle) = set.muscles.iter().position(|m| m == muscle_name) else {
                return Err(MetabolicsError::UnknownMuscle { file: ctx.file.into(), line: ctx.line(n), probe: ctx.probe.clone(), muscle: socket.to_string() });
            };
            let applies = model.forces.iter().find(|f| f.name == muscle_name).map(|f| f.applies_force).unwrap_or(true);
            if !applies {
                continue;
            }
            let ratio = f64_in(ctx, n, "ratio_slow_twitch_fibers", 0.5)?;
            if !(0.0..=1.0).contains(&ratio) {
                return Err(ctx.bad(n, format!("muscle '{label}': ratio_slow_twitch_fibers {ratio} is not in [0, 1]")));
            }
            let mass = if bool_in(ctx, n, "use_provided_muscle_mass", false)? {
                let m = f64_in(ctx, n, "provided_muscle_mass", f64::NAN)?;
                if !(m > 0.0) {
                    return Err(ctx.bad(n, format!("muscle '{label}': provided_muscle_mass must be a positive number (kg)")));
                }
                m
            } else {
                let c = &set.constants[muscle];
                (c.max_isometric_force_n / f64_in(ctx, n, "specific_tension", 0.25e6)?) * f64_in(ctx, n, "density", 1059.7)? * c.optimal_fiber_length_m
            };
            p.muscles.push(super::bhargava::BhargavaMuscle {
                name: label,
                muscle,
                ratio_slow_twitch_fibers: ratio,
                muscle_mass_kg: mass,
                activation_constant_slow_twitch: f64_in(ctx, n, "activation_constant_slow_twitch", 40.0)?,
                activation_constant_fast_twitch: f64_in(ctx, n, "activation_constant_fast_twitch", 133.0)?,
                maintenance_constant_slow_twitch: f64_in(ctx, n, "maintenance_constant_slow_twitch", 74.0)?,
                maintenance_constant_fast_twitch: f64_in(ctx, n, "maintenance_constant_fast_twitch", 111.0)?,
            });
        }
        Ok(p)
    }

    /// 4.6's conditional: `left` where `cond <= 0`, else `right` (smoothed when on).
    fn conditional(&self, cond: f64, left: f64, right: f64, smoothing: f64, direction: f64) -> f64 {
        match self.smoothing {
            Smoothing::None => {
                if cond <= 0.0 {
                    left
                } else {
                    right
                }
            }
            Smoothing::Tanh => tanh_conditional(cond, left, right, smoothing),
            Smoothing::Huber => {
                let offset = if direction == 1.0 { left } else { right };
                let scale = (right - left) / cond;
                let delta = 1.0;
                let state = direction * cond;
                let shift = 0.5 * (1.0 / smoothing);
                let y = smoothing * (state + shift);
                let f = if y < 0.0 {
                    offset
                } else if y <= delta {
                    0.5 * y * y + offset
                } else {
                    delta * (y - 0.5 * delta) + offset
                };
                scale * (f / smoothing + offset * (1.0 - 1.0 / smoothing))
            }
        }
    }

    /// The conditional 4.6 uses for the force-dependent shortening constant (tanh whenever
    /// smoothing is on).
    fn tanh_or_sharp(&self, cond: f64, left: f64, right: f64, smoothing: f64) -> f64 {
        match self.smoothing {
            Smoothing::None => {
                if cond <= 0.0 {
                    left
                } else {
                    right
                }
            }
            _ => tanh_conditional(cond, left, right, smoothing),
        }
    }

    /// Appends TOTAL (basal included) then each muscle's rate, W.
    pub(crate) fn evaluate(&self, set: &ProbeSet, samples: &[MuscleSample], out: &mut Vec<f64>) {
        let start = out.len();
        out.push(self.basal_coefficient * set.body_mass_kg.powf(self.basal_exponent));
        for mm in &self.muscles {
            let e = self.muscle_rate_w(mm, set.constants[mm.muscle].max_isometric_force_n, &samples[mm.muscle]);
            out[start] += e;
            out.push(e);
        }
    }

    /// One muscle's metabolic rate, W.
    pub fn muscle_rate_w(&self, mm: &super::bhargava::BhargavaMuscle, fmax_n: f64, s: &MuscleSample) -> f64 {
        let k = self.muscle_effort_scaling_factor;
        let activation = k * s.activation;
        let excitation = k * s.excitation;
        let active = k * s.active_fiber_force_n;
        let total_force = active + s.passive_fiber_force_n;
        let v = s.fiber_velocity_mps;
        let r = mm.ratio_slow_twitch_fibers;
        let u_slow = r * (PI / 2.0 * excitation).sin();
        let u_fast = (1.0 - r) * (1.0 - (PI / 2.0 * excitation).cos());
        let eps = 1e-16;
        let f_iso = activation * s.active_force_length_multiplier * fmax_n;
        let mass = mm.muscle_mass_kg;
        let a_dot = mass * (mm.activation_constant_slow_twitch * u_slow + mm.activation_constant_fast_twitch * u_fast);
        let g = self.length_dependence.eval(s.normalized_fiber_length).value;
        let m_dot = mass * g * (mm.maintenance_constant_slow_twitch * u_slow + mm.maintenance_constant_fast_twitch * u_fast);
        let alpha = if self.use_force_dependent_shortening_prop_constant {
            self.tanh_or_sharp(v + eps, 0.16 * f_iso + 0.18 * total_force, 0.157 * total_force, self.velocity_smoothing)
        } else {
            self.conditional(v + eps, 0.25 * total_force, 0.0, self.velocity_smoothing, -1.0)
        };
        let mut s_dot = -alpha * (v + eps);
        let w_dot =
            if self.include_negative_mechanical_work { -active * v } else { self.conditional(v + eps, -active * v, 0.0, self.velocity_smoothing, -1.0) };
        if self.forbid_negative_total_power {
            let total = a_dot + m_dot + s_dot + w_dot;
            if self.smoothing != Smoothing::None {
                s_dot -= self.conditional(-total, 0.0, total, self.power_smoothing, 1.0);
            } else if total < 0.0 {
                s_dot -= total;
            }
        }
        let mut heat = a_dot + m_dot + s_dot;
        if self.smoothing != Smoothing::None {
            if self.enforce_minimum_heat_rate_per_muscle {
                heat = self.conditional(-heat + mass, heat, mass, self.heat_rate_smoothing, 1.0);
            }
        } else if self.enforce_minimum_heat_rate_per_muscle && heat < mass {
            heat = mass;
        }
        heat + w_dot
    }
}

fn tanh_conditional(cond: f64, left: f64, right: f64, smoothing: f64) -> f64 {
    let b = 0.5 + 0.5 * (smoothing * cond).tanh();
    left + (-left + right) * b
}
