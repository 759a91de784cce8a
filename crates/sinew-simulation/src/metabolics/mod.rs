//! Muscle metabolic energy rate as OpenSim 4.6's probes compute it.
//!
//! The model's `<ProbeSet>` is read from the `.osim` text ([`ProbeSet::from_osim`]); each probe
//! kind is one file and one [`ProbeKind`] arm. A probe is evaluated on one
//! [`MuscleSample`] per model muscle (activation, excitation, fibre length and velocity, the
//! force-length / force-velocity multipliers and the active fibre force, as OpenSim's
//! `Muscle::get*` return them); [`states`] fills the samples from forward-simulation states
//! (compliant tendons: fibre velocity from the muscle's state derivative) and
//! [`rigid_tendon_sample`] from a prescribed motion with rigid tendons (static optimization).
//! Values and labels are those ProbeReporter writes: `<probe>_TOTAL`, `<probe>_BASAL`, then
//! `<probe>_<muscle>` per muscle parameter set entry (only `_TOTAL` with
//! `report_total_metabolics_only`).

pub mod bhargava;
pub mod bhargava_smoothed;
pub mod states;
pub mod umberger;

use sinew_dynamics::muscle::CompiledMuscle;
use sinew_model::{ForceKind, Model};
use thiserror::Error;

pub use bhargava::Bhargava2004;
pub use bhargava_smoothed::Bhargava2004Smoothed;
pub use umberger::Umberger2010;

/// Errors of reading or evaluating metabolic probes (file, probe, muscle, row named).
#[derive(Debug, Error)]
pub enum MetabolicsError {
    /// The model file's XML cannot be parsed.
    #[error("{file}: {message}")]
    Xml {
        /// File.
        file: String,
        /// Parser message.
        message: String,
    },
    /// A probe property is malformed or out of range.
    #[error("{file}: line {line}: probe '{probe}': {message}")]
    BadProperty {
        /// File.
        file: String,
        /// Line of the element.
        line: u32,
        /// Probe name.
        probe: String,
        /// What is wrong.
        message: String,
    },
    /// A probe's muscle parameter names a muscle the model lacks (OpenSim 4.6 warns and
    /// disables the whole probe; sinew refuses).
    #[error("{file}: line {line}: probe '{probe}' names muscle '{muscle}', which the model lacks")]
    UnknownMuscle {
        /// File.
        file: String,
        /// Line of the parameter element.
        line: u32,
        /// Probe name.
        probe: String,
        /// The unknown muscle.
        muscle: String,
    },
    /// A probe class or option sinew does not evaluate.
    #[error("{file}: line {line}: probe '{probe}' ({class}): {message}")]
    Unsupported {
        /// File.
        file: String,
        /// Line.
        line: u32,
        /// Probe name.
        probe: String,
        /// OpenSim class.
        class: String,
        /// What is not supported.
        message: String,
    },
    /// Bad states / controls input (file, row, column).
    #[error("{file}: {message}")]
    BadInput {
        /// File.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A states table lacks a column the muscles need.
    #[error("{file}: no column for state '{state}' (looked for {tried})")]
    MissingColumn {
        /// File.
        file: String,
        /// State variable path.
        state: String,
        /// Labels tried, comma separated.
        tried: String,
    },
    /// A muscle's state cannot be evaluated (as OpenSim would throw).
    #[error("{file}: row {row} (t = {time_s} s): muscle '{muscle}': {message}")]
    MuscleState {
        /// File.
        file: String,
        /// Data row, 1-based.
        row: usize,
        /// Time, s.
        time_s: f64,
        /// Muscle.
        muscle: String,
        /// Why.
        message: String,
    },
    /// The model cannot be compiled for evaluation.
    #[error(transparent)]
    Sim(#[from] crate::SimError),
}

/// One muscle's quantities at one state, as OpenSim's `Muscle` getters return them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleSample {
    /// `getActivation` (clamped to `[minimum_activation, 1]`).
    pub activation: f64,
    /// `getControl` (the excitation).
    pub excitation: f64,
    /// `getNormalizedFiberLength` (fibre length / optimal fibre length).
    pub normalized_fiber_length: f64,
    /// `getFiberVelocity`, m/s (negative when shortening).
    pub fiber_velocity_mps: f64,
    /// `getActiveForceLengthMultiplier`.
    pub active_force_length_multiplier: f64,
    /// `getActiveFiberForce`, N.
    pub active_fiber_force_n: f64,
    /// `getPassiveFiberForce`, N.
    pub passive_fiber_force_n: f64,
}

/// Constant properties of a muscle that the probes use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleConstants {
    /// `max_isometric_force`, N.
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length`, m.
    pub optimal_fiber_length_m: f64,
    /// `max_contraction_velocity`, optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
}

/// One probe of the model's ProbeSet.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Probe name (`name` attribute).
    pub name: String,
    /// `gain` (multiplies every output).
    pub gain: f64,
    /// The probe's kind and parameters.
    pub kind: ProbeKind,
}

/// Probe kinds sinew evaluates (one file each).
#[derive(Clone, Debug, PartialEq)]
pub enum ProbeKind {
    /// `Umberger2010MuscleMetabolicsProbe`.
    Umberger2010(Umberger2010),
    /// `Bhargava2004MuscleMetabolicsProbe`.
    Bhargava2004(Bhargava2004),
    /// `Bhargava2004SmoothedMuscleMetabolics` (a model component, reported after the probes).
    Bhargava2004Smoothed(Bhargava2004Smoothed),
}

impl ProbeKind {
    /// OpenSim class name.
    pub fn class_name(&self) -> &'static str {
        match self {
            ProbeKind::Umberger2010(_) => "Umberger2010MuscleMetabolicsProbe",
            ProbeKind::Bhargava2004(_) => "Bhargava2004MuscleMetabolicsProbe",
            ProbeKind::Bhargava2004Smoothed(_) => "Bhargava2004SmoothedMuscleMetabolics",
        }
    }
}

/// The enabled probes of a model, muscles resolved to indices of [`ProbeSet::muscles`].
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSet {
    /// Enabled probes in file order (disabled probes are not reported, as ProbeReporter).
    pub probes: Vec<Probe>,
    /// Names of the model's muscles, in model order (the index space of the samples).
    pub muscles: Vec<String>,
    /// Constants of each model muscle.
    pub constants: Vec<MuscleConstants>,
    /// Total mass of the model's bodies, kg (`calcSystemMass`, for basal rates).
    pub body_mass_kg: f64,
}

impl ProbeSet {
    /// Reads the `<ProbeSet>` of a model file's text `text` (file name `file` for errors),
    /// resolving muscle names against `model` (the same file loaded).
    pub fn from_osim(text: &str, file: &str, model: &Model) -> Result<Self, MetabolicsError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| MetabolicsError::Xml { file: file.into(), message: e.to_string() })?;
        let mut muscles = Vec::new();
        let mut constants = Vec::new();
        for f in &model.forces {
            if let ForceKind::Muscle { params, .. } = &f.kind {
                muscles.push(f.name.clone());
                constants.push(MuscleConstants {
                    max_isometric_force_n: params.max_isometric_force_n,
                    optimal_fiber_length_m: params.optimal_fiber_length_m,
                    max_contraction_velocity: params.max_contraction_velocity,
                });
            }
        }
        let body_mass_kg = model.bodies.iter().map(|b| b.mass_kg).sum();
        let mut set = ProbeSet { probes: Vec::new(), muscles, constants, body_mass_kg };
        let objects = doc.descendants().find(|n| n.has_tag_name("ProbeSet")).and_then(|ps| ps.children().find(|n| n.has_tag_name("objects")));
        for node in objects.iter().flat_map(|o| o.children().filter(|n| n.is_element())) {
            let ctx = Ctx { file, doc: &doc, node, probe: node.attribute("name").unwrap_or("").to_string() };
            if !ctx.bool_prop("enabled", true)? {
                continue;
            }
            let class = node.tag_name().name();
            let operation = ctx.text("probe_operation").unwrap_or("value").trim().to_string();
            if operation != "value" {
                return Err(ctx.unsupported(class, &format!("probe_operation '{operation}' (only 'value' is evaluated on states)")));
            }
            let gain = ctx.f64_prop("gain", 1.0)?;
            let kind = match class {
                "Umberger2010MuscleMetabolicsProbe" => ProbeKind::Umberger2010(Umberger2010::parse(&ctx, &set)?),
                "Bhargava2004MuscleMetabolicsProbe" => ProbeKind::Bhargava2004(Bhargava2004::parse(&ctx, &set)?),
                _ => return Err(ctx.unsupported(class, "probe class not evaluated by sinew")),
            };
            set.probes.push(Probe { name: ctx.probe.clone(), gain, kind });
        }
        // Smoothed Bhargava components, wherever they are in the model.
        for node in doc.descendants().filter(|n| n.has_tag_name("Bhargava2004SmoothedMuscleMetabolics")) {
            let ctx = Ctx { file, doc: &doc, node, probe: node.attribute("name").unwrap_or("").to_string() };
            let kind = ProbeKind::Bhargava2004Smoothed(Bhargava2004Smoothed::parse(&ctx, &set, model)?);
            set.probes.push(Probe { name: ctx.probe.clone(), gain: 1.0, kind });
        }
        Ok(set)
    }

    /// Column labels as ProbeReporter writes them (without `time`).
    pub fn labels(&self) -> Vec<String> {
        let mut out = Vec::new();
        for p in &self.probes {
            out.push(format!("{}_TOTAL", p.name));
            let (total_only, names): (bool, Vec<&str>) = match &p.kind {
                ProbeKind::Umberger2010(u) => (u.report_total_metabolics_only, u.muscles.iter().map(|m| m.name.as_str()).collect()),
                ProbeKind::Bhargava2004(b) => (b.report_total_metabolics_only, b.muscles.iter().map(|m| m.name.as_str()).collect()),
                ProbeKind::Bhargava2004Smoothed(b) => {
                    out.extend(b.muscles.iter().map(|m| format!("{}_{}", p.name, m.name)));
                    continue;
                }
            };
            if !total_only {
                out.push(format!("{}_BASAL", p.name));
                for m in names {
                    out.push(format!("{}_{m}", p.name));
                }
            }
        }
        out
    }

    /// Evaluates every probe on `samples` (one per model muscle, model order), appending the
    /// values in [`labels`](Self::labels) order to `out` (cleared first), W.
    pub fn evaluate(&self, samples: &[MuscleSample], out: &mut Vec<f64>) {
        out.clear();
        for p in &self.probes {
            let start = out.len();
            match &p.kind {
                ProbeKind::Umberger2010(u) => u.evaluate(self, samples, out),
                ProbeKind::Bhargava2004(b) => b.evaluate(self, samples, out),
                ProbeKind::Bhargava2004Smoothed(b) => b.evaluate(self, samples, out),
            }
            for v in &mut out[start..] {
                *v *= p.gain;
            }
        }
    }

    /// Indices (into the model's muscles) of the muscles any probe uses.
    pub fn used_muscles(&self) -> Vec<usize> {
        let mut used = vec![false; self.muscles.len()];
        for p in &self.probes {
            match &p.kind {
                ProbeKind::Umberger2010(u) => u.muscles.iter().for_each(|m| used[m.muscle] = true),
                ProbeKind::Bhargava2004(b) => b.muscles.iter().for_each(|m| used[m.muscle] = true),
                ProbeKind::Bhargava2004Smoothed(b) => b.muscles.iter().for_each(|m| used[m.muscle] = true),
            }
        }
        used.iter().enumerate().filter(|(_, &u)| u).map(|(i, _)| i).collect()
    }
}

/// Reading context of one probe element (for the kinds' parsers).
pub struct Ctx<'a, 'input> {
    file: &'a str,
    doc: &'a roxmltree::Document<'input>,
    node: roxmltree::Node<'a, 'input>,
    probe: String,
}

impl<'a, 'input> Ctx<'a, 'input> {
    fn line(&self, n: roxmltree::Node) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    fn text(&self, tag: &str) -> Option<&'a str> {
        child_text(self.node, tag)
    }

    fn bad(&self, n: roxmltree::Node, message: String) -> MetabolicsError {
        MetabolicsError::BadProperty { file: self.file.into(), line: self.line(n), probe: self.probe.clone(), message }
    }

    fn unsupported(&self, class: &str, message: &str) -> MetabolicsError {
        MetabolicsError::Unsupported {
            file: self.file.into(),
            line: self.line(self.node),
            probe: self.probe.clone(),
            class: class.into(),
            message: message.into(),
        }
    }

    fn bool_prop(&self, tag: &str, default: bool) -> Result<bool, MetabolicsError> {
        bool_in(self, self.node, tag, default)
    }

    fn f64_prop(&self, tag: &str, default: f64) -> Result<f64, MetabolicsError> {
        f64_in(self, self.node, tag, default)
    }
}

/// The parameters every muscle-parameter element of a metabolics probe has.
pub(crate) struct MuscleParameter {
    pub(crate) name: String,
    pub(crate) muscle: usize,
    pub(crate) ratio_slow_twitch_fibers: f64,
    pub(crate) muscle_mass_kg: f64,
}

/// Reads a `*_MetabolicMuscleParameter` element: the muscle (must exist in the model),
/// `ratio_slow_twitch_fibers` in [0, 1], and the mass (`provided_muscle_mass` when
/// `use_provided_muscle_mass`, else `F_max / specific_tension · density · l_o`).
pub(crate) fn read_muscle_parameter(ctx: &Ctx, n: roxmltree::Node, set: &ProbeSet) -> Result<MuscleParameter, MetabolicsError> {
    let name = n.attribute("name").unwrap_or("").to_string();
    let Some(muscle) = set.muscles.iter().position(|m| *m == name) else {
        return Err(MetabolicsError::UnknownMuscle { file: ctx.file.into(), line: ctx.line(n), probe: ctx.probe.clone(), muscle: name });
    };
    let ratio = f64_in(ctx, n, "ratio_slow_twitch_fibers", 0.5)?;
    if !(0.0..=1.0).contains(&ratio) {
        return Err(ctx.bad(n, format!("muscle '{name}': ratio_slow_twitch_fibers {ratio} is not in [0, 1]")));
    }
    let mass = if bool_in(ctx, n, "use_provided_muscle_mass", false)? {
        let m = f64_in(ctx, n, "provided_muscle_mass", f64::NAN)?;
        if !(m > 0.0) {
            return Err(ctx.bad(n, format!("muscle '{name}': provided_muscle_mass must be a positive number (kg)")));
        }
        m
    } else {
        let sigma = f64_in(ctx, n, "specific_tension", 0.25e6)?;
        let rho = f64_in(ctx, n, "density", 1059.7)?;
        if !(sigma > 0.0) || !(rho > 0.0) {
            return Err(ctx.bad(n, format!("muscle '{name}': specific_tension and density must be positive")));
        }
        let c = &set.constants[muscle];
        (c.max_isometric_force_n / sigma) * rho * c.optimal_fiber_length_m
    };
    Ok(MuscleParameter { name, muscle, ratio_slow_twitch_fibers: ratio, muscle_mass_kg: mass })
}

/// The elements `<set_tag><objects><param_tag .../>...` of a probe, in file order.
pub(crate) fn parameter_elements<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    set_tag: &'a str,
    param_tag: &'a str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> + 'a {
    node.children()
        .filter(move |n| n.has_tag_name(set_tag))
        .flat_map(|s| s.children().filter(|n| n.has_tag_name("objects")))
        .flat_map(move |o| o.children().filter(move |n| n.has_tag_name(param_tag)))
}

fn child_text<'a, 'input>(node: roxmltree::Node<'a, 'input>, tag: &str) -> Option<&'a str> {
    node.children().find(|n| n.has_tag_name(tag)).map(|n| n.text().unwrap_or(""))
}

fn bool_in(ctx: &Ctx, node: roxmltree::Node, tag: &str, default: bool) -> Result<bool, MetabolicsError> {
    match node.children().find(|n| n.has_tag_name(tag)) {
        None => Ok(default),
        Some(n) => match n.text().unwrap_or("").trim() {
            "true" => Ok(true),
            "false" => Ok(false),
            other => Err(ctx.bad(n, format!("<{tag}> is '{other}', not true or false"))),
        },
    }
}

fn f64_in(ctx: &Ctx, node: roxmltree::Node, tag: &str, default: f64) -> Result<f64, MetabolicsError> {
    match node.children().find(|n| n.has_tag_name(tag)) {
        None => Ok(default),
        Some(n) => {
            let t = n.text().unwrap_or("").trim();
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(ctx.bad(n, format!("<{tag}> is '{t}', not a finite number"))),
            }
        }
    }
}

/// The sample of a rigid-tendon muscle (OpenSim's `ignore_tendon_compliance`, as static
/// optimization assumes) at MTU length `length_m`, lengthening speed `speed_mps` and
/// activation `activation` (also the excitation, as SO assumes): fibre length from the path,
/// fibre velocity `L̇ cos φ` (0 for a slack tendon or a clamped fibre), with the muscle's own
/// compiled force law `law`.
pub fn rigid_tendon_sample(law: &CompiledMuscle, length_m: f64, speed_mps: f64, activation: f64) -> MuscleSample {
    sample_of_rigid_state(&law.rigid_tendon_state(length_m, speed_mps, activation), activation)
}

/// The sample of a rigid-tendon state at excitation `excitation`.
pub(crate) fn sample_of_rigid_state(st: &sinew_dynamics::muscle::RigidTendonState, excitation: f64) -> MuscleSample {
    MuscleSample {
        activation: st.activation,
        excitation,
        normalized_fiber_length: st.normalized_fiber_length,
        fiber_velocity_mps: st.fiber_velocity_mps,
        active_force_length_multiplier: st.active_force_length_multiplier,
        active_fiber_force_n: st.active_fiber_force_n,
        passive_fiber_force_n: st.passive_fiber_force_n,
    }
}

/// Metabolic rate of a prescribed motion with rigid tendons (static optimization): each model
/// muscle `k` with `muscles[k] = Some((law, length_m, lengthening_speed_mps, activation))` is
/// sampled by [`rigid_tendon_sample`] (activation = excitation = the SO activation); muscles
/// given `None` (not in the SO problem) are at rest (activation and excitation 0). Returns the
/// total rate (W, with the probe's basal rate) of the set's first probe, and writes each model
/// muscle's rate (W) to `per_muscle_w`. `samples` is a buffer of one entry per model muscle.
pub fn rigid_tendon_rates(
    probes: &ProbeSet,
    muscles: &[Option<(&CompiledMuscle, f64, f64, f64)>],
    samples: &mut [MuscleSample],
    per_muscle_w: &mut [f64],
) -> f64 {
    for (s, m) in samples.iter_mut().zip(muscles) {
        *s = match m {
            Some((law, l, v, a)) => rigid_tendon_sample(law, *l, *v, *a),
            None => MuscleSample::default(),
        };
    }
    probes.rates_by_muscle(samples, per_muscle_w)
}

impl ProbeSet {
    /// A set of one Umberger2010 probe named `metabolics` over every model muscle with
    /// OpenSim 4.6's defaults (Uchida 2016's modifications on, `ratio_slow_twitch_fibers`
    /// 0.5, masses from specific tension 0.25 MPa and density 1059.7 kg/m^3), except
    /// `basal_rate_on = false`: the rate of the muscles alone. For models without a probe.
    pub fn default_umberger(model: &Model) -> Self {
        let empty = ProbeSet::from_osim("<OpenSimDocument/>", "", model).expect("an empty document parses");
        let muscles = empty
            .muscles
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let c = &empty.constants[k];
                umberger::UmbergerMuscle {
                    name: name.clone(),
                    muscle: k,
                    ratio_slow_twitch_fibers: 0.5,
                    muscle_mass_kg: (c.max_isometric_force_n / 0.25e6) * 1059.7 * c.optimal_fiber_length_m,
                }
            })
            .collect();
        let u = Umberger2010 {
            activation_maintenance_rate_on: true,
            shortening_rate_on: true,
            basal_rate_on: false,
            mechanical_work_rate_on: true,
            enforce_minimum_heat_rate_per_muscle: true,
            aerobic_factor: 1.5,
            basal_coefficient: 1.2,
            basal_exponent: 1.0,
            muscle_effort_scaling_factor: 1.0,
            use_bhargava_recruitment_model: true,
            include_negative_mechanical_work: true,
            forbid_negative_total_power: true,
            report_total_metabolics_only: false,
            muscles,
        };
        ProbeSet { probes: vec![Probe { name: "metabolics".into(), gain: 1.0, kind: ProbeKind::Umberger2010(u) }], ..empty }
    }

    /// The model file's probes if it has an enabled one, else [`ProbeSet::default_umberger`].
    pub fn from_osim_or_default(text: &str, file: &str, model: &Model) -> Result<Self, MetabolicsError> {
        let set = ProbeSet::from_osim(text, file, model)?;
        Ok(if set.probes.is_empty() { ProbeSet::default_umberger(model) } else { set })
    }

    /// The first probe's total rate (W, basal included, gain applied) on `samples`, and each
    /// model muscle's rate (W; 0 for muscles the probe does not list) in `per_muscle_w`.
    /// Allocation-free.
    pub fn rates_by_muscle(&self, samples: &[MuscleSample], per_muscle_w: &mut [f64]) -> f64 {
        per_muscle_w.iter_mut().for_each(|v| *v = 0.0);
        let Some(p) = self.probes.first() else {
            return 0.0;
        };
        match &p.kind {
            ProbeKind::Umberger2010(u) => {
                let basal = if u.basal_rate_on { u.basal_coefficient * self.body_mass_kg.powf(u.basal_exponent) } else { 0.0 };
                let mut total = basal * p.gain;
                for mm in &u.muscles {
                    let c = &self.constants[mm.muscle];
                    let e = u.muscle_rate_w(mm, c.optimal_fiber_length_m, c.max_contraction_velocity, &samples[mm.muscle]) * p.gain;
                    per_muscle_w[mm.muscle] += e;
                    total += e;
                }
                total
            }
            ProbeKind::Bhargava2004(b) => {
                let basal = if b.basal_rate_on { b.basal_coefficient * self.body_mass_kg.powf(b.basal_exponent) } else { 0.0 };
                let mut total = basal * p.gain;
                for mm in &b.muscles {
                    let e = b.muscle_rate_w(mm, self.constants[mm.muscle].max_isometric_force_n, &samples[mm.muscle]) * p.gain;
                    per_muscle_w[mm.muscle] += e;
                    total += e;
                }
                total
            }
            ProbeKind::Bhargava2004Smoothed(b) => {
                let mut total = b.basal_coefficient * self.body_mass_kg.powf(b.basal_exponent);
                for mm in &b.muscles {
                    let e = b.muscle_rate_w(mm, self.constants[mm.muscle].max_isometric_force_n, &samples[mm.muscle]);
                    per_muscle_w[mm.muscle] += e;
                    total += e;
                }
                total
            }
        }
    }
}

/// One muscle's metabolic rate from its heat terms `(on, rate)` and its mechanical work rate, as
/// OpenSim's Umberger2010 and Bhargava2004 probes sum them: when every heat term is on, their sum
/// (raised to `minimum_heat_rate` when that is given) counts; otherwise only the terms that are on
/// count. `work_rate` is added when the probe's work rate is on. Units are the caller's (W, or
/// W/kg before the Umberger probe's mass scaling).
pub(crate) fn sum_heat_and_work(heat_terms: &[(bool, f64)], minimum_heat_rate: Option<f64>, work_rate: Option<f64>) -> f64 {
    let all_on = heat_terms.iter().all(|&(on, _)| on);
    let mut e = 0.0;
    if all_on {
        let mut heat = heat_terms[0].1;
        for &(_, rate) in &heat_terms[1..] {
            heat += rate;
        }
        if let Some(minimum) = minimum_heat_rate {
            if heat < minimum {
                heat = minimum;
            }
        }
        e += heat;
    } else {
        for &(on, rate) in heat_terms {
            if on {
                e += rate;
            }
        }
    }
    if let Some(w) = work_rate {
        e += w;
    }
    e
}
