//! Muscle state dynamics as OpenSim 4.6 integrates them: first-order activation
//! (`MuscleFirstOrderActivationDynamicModel`) and the fibre-length state of a compliant
//! tendon (`Thelen2003Muscle::calcFiberVelocityInfo`), reusing the force laws of
//! `sinew_dynamics::muscle`. Lengths in m, speeds in m/s, forces in N.

use crate::error::SimError;
use sinew_dynamics::muscle::curves::{self, SmoothSegmentedFunction};
use sinew_dynamics::muscle::millard2012::Millard2012;
use sinew_dynamics::muscle::thelen2003::Thelen2003;
use sinew_dynamics::muscle::{CompiledMuscle, MuscleOptions};
use sinew_model::{MuscleLaw, MuscleParams};

/// `MuscleFirstOrderActivationDynamicModel` (Thelen2003Muscle's activation, OpenSim 4.6):
/// `da/dt = (u - a) / τ` with the activation clamped to [a_min, 1],
/// `τ = τ_a (0.5 + 1.5 a)` if `u > a` else `τ_d / (0.5 + 1.5 a)`; the excitation is used as
/// the controller gives it (not clamped).
#[derive(Clone, Copy, Debug)]
pub struct FirstOrderActivation {
    /// Activation time constant, s.
    pub tau_activation_s: f64,
    /// Deactivation time constant, s.
    pub tau_deactivation_s: f64,
    /// Minimum activation.
    pub minimum_activation: f64,
}

impl FirstOrderActivation {
    /// Activation derivative, 1/s, for activation `a` and excitation `u`.
    pub fn derivative(&self, a: f64, u: f64) -> f64 {
        let a = a.max(self.minimum_activation).min(1.0);
        let tau = if u > a { self.tau_activation_s * (0.5 + 1.5 * a) } else { self.tau_deactivation_s / (0.5 + 1.5 * a) };
        (u - a) / tau
    }
}

/// OpenSim's `MuscleFixedWidthPennationModel` angle.
#[derive(Clone, Copy, Debug)]
struct FixedWidth {
    phi_opt: f64,
    phi_max: f64,
    height: f64,
    sin_max: f64,
    l_min: f64,
}

impl FixedWidth {
    fn new(lo: f64, phi_opt: f64, phi_max: f64) -> Self {
        let height = lo * phi_opt.sin();
        let sin_max = phi_max.sin();
        let l_min = if phi_max > 2.0097183471152322e-14 { height / sin_max } else { 0.01 * lo };
        FixedWidth { phi_opt, phi_max, height, sin_max, l_min }
    }
    fn angle(&self, l: f64) -> f64 {
        if self.phi_opt > f64::EPSILON {
            if l > self.l_min {
                let s = self.height / l;
                if s < self.sin_max {
                    s.asin()
                } else {
                    self.phi_max
                }
            } else {
                self.phi_max
            }
        } else {
            0.0
        }
    }
}

/// One muscle's state dynamics.
#[derive(Clone, Debug)]
pub enum MuscleDynamics {
    /// `Thelen2003Muscle` with its compliant tendon: states activation and fibre length.
    Thelen {
        /// The force law (curves, force-velocity inversion).
        law: Box<Thelen2003>,
        /// Activation dynamics.
        activation: FirstOrderActivation,
        /// Max isometric force, N.
        fmax_n: f64,
        /// Optimal fibre length, m.
        lo_m: f64,
        /// Tendon slack length, m.
        lts_m: f64,
        /// Max contraction velocity, optimal fibre lengths / s.
        vmax: f64,
        /// Pennation model.
        penn: PennationHandle,
        /// `default_activation`.
        default_activation: f64,
        /// `default_fiber_length`, m.
        default_fiber_length_m: f64,
    },
    /// `Millard2012EquilibriumMuscle`: activation (unless `ignore_activation_dynamics`) and
    /// fibre length (unless `ignore_tendon_compliance`) states; the compliant tendon with
    /// fibre damping solves the damped equilibrium for the fibre velocity.
    Millard {
        /// The force law (curves, minimum fibre length, rigid-tendon state).
        law: Box<Millard2012>,
        /// Activation dynamics.
        activation: FirstOrderActivation,
        /// Constants of the compliant-tendon equilibrium.
        c: MillardConstants,
        /// Inverse force-velocity curve (undamped compliant tendon only).
        fv_inverse: Option<Box<SmoothSegmentedFunction>>,
    },
}

/// Constants of a Millard2012EquilibriumMuscle's state dynamics.
#[derive(Clone, Copy, Debug)]
pub struct MillardConstants {
    fmax_n: f64,
    lo_m: f64,
    lts_m: f64,
    vmax: f64,
    damping: f64,
    l_min_m: f64,
    penn: FixedWidth,
    rigid_tendon: bool,
    activation_state: bool,
    default_activation: f64,
    default_fiber_length_m: f64,
}

/// Opaque fixed-width pennation model of a muscle.
#[derive(Clone, Copy, Debug)]
pub struct PennationHandle(FixedWidth);

impl MuscleDynamics {
    /// Compiles the state dynamics of a muscle; kinds and modes OpenSim integrates that
    /// sinew does not yet are refused by name.
    pub fn new(name: &str, params: &MuscleParams) -> Result<Self, SimError> {
        let unsupported =
            |message: &str| SimError::UnsupportedForce { force: name.to_string(), type_name: law_name(&params.law).into(), message: message.into() };
        match &params.law {
            MuscleLaw::Thelen2003(t) => {
                if params.ignore_tendon_compliance {
                    return Err(unsupported("ignore_tendon_compliance is not simulated for Thelen2003Muscle"));
                }
                if params.ignore_activation_dynamics {
                    return Err(unsupported("ignore_activation_dynamics is not simulated yet"));
                }
                let compiled = CompiledMuscle::try_new(params, MuscleOptions::default()).map_err(|e| unsupported(&e.to_string()))?;
                let law = compiled.as_thelen().expect("Thelen2003 law").clone();
                Ok(MuscleDynamics::Thelen {
                    law: Box::new(law),
                    activation: FirstOrderActivation {
                        tau_activation_s: t.activation_time_constant_s,
                        tau_deactivation_s: t.deactivation_time_constant_s,
                        minimum_activation: t.minimum_activation,
                    },
                    fmax_n: params.max_isometric_force_n,
                    lo_m: params.optimal_fiber_length_m,
                    lts_m: params.tendon_slack_length_m,
                    vmax: params.max_contraction_velocity,
                    penn: PennationHandle(FixedWidth::new(params.optimal_fiber_length_m, params.pennation_angle_at_optimal_rad, t.maximum_pennation_angle_rad)),
                    default_activation: t.default_activation,
                    default_fiber_length_m: t.default_fiber_length_m.unwrap_or(params.optimal_fiber_length_m),
                })
            }
            MuscleLaw::Millard2012(m) => {
                // The parameters as OpenSim adjusts them at load (damping below 0.001 is 0; an
                // undamped compliant muscle gets classic-Hill curve slopes).
                let mut m = m.clone();
                m.apply_load_time_adjustments(params.ignore_tendon_compliance);
                let fv_inverse = if !params.ignore_tendon_compliance && !(m.fiber_damping > 0.0) {
                    Some(curves::force_velocity_inverse_curve(&m.force_velocity).map_err(|e| unsupported(&format!("ForceVelocityInverseCurve: {e}")))?)
                } else {
                    None
                };
                let compiled = CompiledMuscle::try_new(params, MuscleOptions::default()).map_err(|e| unsupported(&e.to_string()))?;
                let law = compiled.as_millard().expect("Millard2012 law").clone();
                let l_min_m = law.minimum_fiber_length_m();
                Ok(MuscleDynamics::Millard {
                    activation: FirstOrderActivation {
                        tau_activation_s: m.activation_time_constant_s,
                        tau_deactivation_s: m.deactivation_time_constant_s,
                        minimum_activation: if params.ignore_activation_dynamics { 0.01 } else { m.minimum_activation },
                    },
                    c: MillardConstants {
                        fmax_n: params.max_isometric_force_n,
                        lo_m: params.optimal_fiber_length_m,
                        lts_m: params.tendon_slack_length_m,
                        vmax: params.max_contraction_velocity,
                        damping: m.fiber_damping,
                        l_min_m,
                        penn: FixedWidth::new(params.optimal_fiber_length_m, params.pennation_angle_at_optimal_rad, m.maximum_pennation_angle_rad),
                        rigid_tendon: params.ignore_tendon_compliance,
                        activation_state: !params.ignore_activation_dynamics,
                        default_activation: m.default_activation,
                        default_fiber_length_m: m.default_fiber_length_m.unwrap_or(params.optimal_fiber_length_m),
                    },
                    law: Box::new(law),
                    fv_inverse: fv_inverse.map(Box::new),
                })
            }
            _ => Err(unsupported("state dynamics of this muscle class are not simulated yet")),
        }
    }

    /// Number of state variables.
    pub fn state_count(&self) -> usize {
        self.state_names().len()
    }

    /// State variable names (suffixes of `/forceset/<muscle>/`), in OpenSim's order.
    pub fn state_names(&self) -> &'static [&'static str] {
        match self {
            MuscleDynamics::Thelen { .. } => &["activation", "fiber_length"],
            MuscleDynamics::Millard { c, .. } => match (c.activation_state, c.rigid_tendon) {
                (true, false) => &["activation", "fiber_length"],
                (true, true) => &["activation"],
                (false, false) => &["fiber_length"],
                (false, true) => &[],
            },
        }
    }

    /// Whether the muscle's tension needs the path's lengthening speed.
    pub fn needs_speed(&self) -> bool {
        matches!(self, MuscleDynamics::Millard { c, .. } if c.rigid_tendon)
    }

    /// Default state (`default_activation`, `default_fiber_length`).
    pub fn default_state(&self, z: &mut [f64]) {
        match self {
            MuscleDynamics::Thelen { default_activation, default_fiber_length_m, .. } => {
                z[0] = *default_activation;
                z[1] = *default_fiber_length_m;
            }
            MuscleDynamics::Millard { c, .. } => {
                let mut k = 0;
                if c.activation_state {
                    z[k] = c.default_activation;
                    k += 1;
                }
                if !c.rigid_tendon {
                    z[k] = c.default_fiber_length_m;
                }
            }
        }
    }

    /// Tension and state derivatives (`zdot`, same layout as the states) for states `z`, MTU
    /// length `length_m`, lengthening speed `speed_mps` (used by rigid tendons only) and
    /// excitation `u`. Errors (as strings for the step report) where OpenSim throws or would
    /// produce non-finite velocities (90-degree pennation).
    pub fn evaluate(&self, z: &[f64], length_m: f64, speed_mps: f64, excitation: f64, zdot: &mut [f64]) -> Result<f64, &'static str> {
        match self {
            MuscleDynamics::Millard { law, activation, c, fv_inverse } => {
                let (a_state, lce_state) = match (c.activation_state, c.rigid_tendon) {
                    (true, false) => (z[0], z[1]),
                    (true, true) => (z[0], f64::NAN),
                    (false, false) => (excitation, z[0]),
                    (false, true) => (excitation, f64::NAN),
                };
                let a = a_state.max(activation.minimum_activation).min(1.0);
                let mut k = 0;
                if c.activation_state {
                    zdot[0] = activation.derivative(a, excitation);
                    k = 1;
                }
                if c.rigid_tendon {
                    return Ok(law.rigid_tendon_state(length_m, speed_mps, a_state).tendon_force_n);
                }
                let lce = lce_state.max(c.l_min_m);
                let lce_n = lce / c.lo_m;
                let phi = c.penn.angle(lce);
                let cosphi = phi.cos();
                let tl_n = (length_m - lce * cosphi) / c.lts_m;
                let fal = law.active_force_length().value(lce_n);
                let fpe = law.fiber_force_length().value(lce_n);
                let fse = law.tendon_force_length().value(tl_n);
                if !(cosphi > 2.0097183471152322e-14) {
                    return Err("pennation angle is 90 degrees");
                }
                let v_n = match fv_inverse {
                    // Undamped: f_V from the equilibrium, ṽ from the inverse curve (OpenSim throws
                    // on the singular cases).
                    Some(inv) => {
                        if !(a > 2.0097183471152322e-14) {
                            return Err("activation is 0, causing a singularity");
                        }
                        if !(fal > 2.0097183471152322e-14) {
                            return Err("active-force-length factor is 0, causing a singularity");
                        }
                        inv.value((fse / cosphi - fpe) / (a * fal))
                    }
                    None => damped_fiber_velocity(law, c, a, fal, fpe, fse, cosphi).ok_or("fibre velocity Newton iteration did not converge")?,
                };
                let mut dlce = v_n * c.lo_m * c.vmax;
                if (lce <= c.l_min_m && dlce <= 0.0) || lce < c.l_min_m {
                    dlce = 0.0;
                }
                zdot[k] = dlce;
                Ok(fse * c.fmax_n)
            }
            MuscleDynamics::Thelen { law, activation, fmax_n, lo_m, lts_m, vmax, penn, .. } => {
                // OpenSim 4.6: the activation is clamped to [a_min, 1] and the fibre length to
                // the pennation model's minimum; a fibre at its minimum that would shorten
                // further is held (velocity 0).
                let a = z[0].max(activation.minimum_activation).min(1.0);
                let lce = z[1].max(penn.0.l_min);
                let phi = penn.0.angle(lce);
                // cos(0) is exactly 1 (unpennated muscles skip the call).
                let cosphi = if phi == 0.0 { 1.0 } else { phi.cos() };
                let tl = length_m - lce * cosphi;
                let fse = law.tendon_force_length(tl / lts_m);
                let fal = law.active_force_length(lce / lo_m);
                let fpe = law.passive_force_length(lce / lo_m);
                let afalfv = fse / cosphi - fpe;
                let mut dlce_n = law.norm_fiber_velocity(a, fal, afalfv);
                if z[1] <= penn.0.l_min && dlce_n <= 0.0 {
                    dlce_n = 0.0;
                }
                if !dlce_n.is_finite() {
                    return Err("fibre velocity is not finite (pennation at 90 degrees or no active force)");
                }
                zdot[0] = activation.derivative(z[0], excitation);
                zdot[1] = dlce_n * vmax * lo_m;
                Ok(fse * fmax_n)
            }
        }
    }

    /// Fibre length in equilibrium at MTU length `length_m` moving at `speed_mps` (m/s), as
    /// OpenSim 4.6's `equilibrateMuscles` with the state's speeds: Thelen2003Muscle's
    /// `initMuscleState` (Newton steps on the force error with step halving, the MTU speed
    /// shared between fibre and tendon by their stiffnesses in series, the force-velocity
    /// multiplier lagged one iteration; force tolerance 1e-8 F_max, 20 iterations; a fibre
    /// reaching its minimum length stays there). At zero speed, and for Millard2012 muscles,
    /// the static equilibrium [`Self::equilibrate`]: 4.6 initializes Millard fibres statically
    /// whatever the speed (`computeInitialFiberEquilibrium` passes `solveForVelocity = false`,
    /// and `true` reaches `estimateMuscleFiberState` as its `staticSolution` flag;
    /// `tests/conformance_thelen_speed_equilibrium.rs`).
    pub fn equilibrate_moving(&self, z: &mut [f64], length_m: f64, speed_mps: f64) -> Result<(), String> {
        let MuscleDynamics::Thelen { law, fmax_n, lo_m, lts_m, vmax, penn, .. } = self else {
            return self.equilibrate(z, length_m);
        };
        if speed_mps == 0.0 {
            return self.equilibrate(z, length_m);
        }
        if !speed_mps.is_finite() || !length_m.is_finite() {
            return Err(format!("MTU length {length_m} m or speed {speed_mps} m/s is not finite"));
        }
        const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
        let sqrt_eps = f64::EPSILON.sqrt();
        let (ma, ml, dml) = (z[0], length_m, speed_mps);
        let (tsl, ofl, fiso, vmax) = (*lts_m, *lo_m, *fmax_n, *vmax);
        let p = &penn.0;
        let vol = p.height;
        let tol = (1e-8 * fiso).max(SIGNIFICANT_REAL * 10.0);
        let max_iter = 20;
        // Initial guess: the tendon 1% beyond slack.
        let l_min_at = (p.l_min * p.l_min - vol * vol).max(0.0).sqrt();
        let tl0 = tsl * 1.01;
        let l_at = ml - tl0;
        let mut lce = if l_at >= l_min_at { (vol * vol + l_at * l_at).sqrt() } else { p.l_min };
        #[derive(Default)]
        struct St {
            phi: f64,
            cosphi: f64,
            tl: f64,
            lce_n: f64,
            tl_n: f64,
            fse: f64,
            fal: f64,
            fpe: f64,
            fv: f64,
            fm: f64,
            ferr: f64,
            dfm_at_dlce: f64,
            dfm_at_dlce_at: f64,
            dft_dtl: f64,
            dft_dlce: f64,
        }
        let mut st = St::default();
        let position = |st: &mut St, lce: f64| {
            st.phi = p.angle(lce);
            st.cosphi = st.phi.cos();
            st.tl = ml - lce * st.cosphi;
            st.lce_n = lce / ofl;
            st.tl_n = st.tl / tsl;
        };
        let multipliers = |st: &mut St| {
            st.fse = law.tendon_force_length(st.tl_n);
            st.fal = law.active_force_length(st.lce_n);
            st.fpe = law.passive_force_length(st.lce_n);
        };
        let force_error = |st: &mut St| {
            st.fm = (ma * st.fal * st.fv + st.fpe) * fiso;
            st.ferr = st.fm * st.cosphi - st.fse * fiso;
        };
        let partials = |st: &mut St, lce: f64| {
            let dfm_dlce = ((ma * st.fv) * law.active_force_length_derivative(st.lce_n) + law.passive_force_length_derivative(st.lce_n)) * fiso * (1.0 / ofl);
            let (t1, t2) = (vol * vol, lce * lce);
            let dcosphi_dlce = t1 / (t2 * lce * (1.0 - t1 / t2).powf(0.5));
            st.dfm_at_dlce = dfm_dlce * st.cosphi + st.fm * dcosphi_dlce;
            st.dfm_at_dlce_at = st.dfm_at_dlce * st.cosphi;
            let dfse = law.tendon_force_length_derivative(st.tl_n);
            st.dft_dtl = dfse * (fiso / tsl);
            let r = vol / lce;
            let dphi_dlce = -vol / (lce * lce * (1.0 - r * r).powf(0.5));
            let dtl_dlce = -st.phi.cos() + lce * st.phi.sin() * dphi_dlce;
            st.dft_dlce = dfse * dtl_dlce * (fiso / tsl);
        };
        let velocity = |st: &mut St| -> Result<(), String> {
            let dtl = if (st.dfm_at_dlce_at + st.dft_dtl).abs() > SIGNIFICANT_REAL && st.tl > tsl {
                (st.dfm_at_dlce_at / (st.dfm_at_dlce_at + st.dft_dtl)) * dml
            } else {
                dml
            };
            let dlce_n = (dml - dtl) * st.cosphi / (vmax * ofl);
            st.fv = law
                .force_velocity_newton_with(ma, st.fal, dlce_n, tol, 100)
                .ok_or_else(|| format!("force-velocity inversion did not converge (normalized fibre velocity {dlce_n})"))?;
            Ok(())
        };
        position(&mut st, lce);
        multipliers(&mut st);
        st.fv = 1.0;
        partials(&mut st, lce);
        velocity(&mut st)?;
        force_error(&mut st);
        partials(&mut st, lce);
        let (mut ferr_prev, mut lce_prev) = (st.ferr, lce);
        let mut iter = 0;
        while st.ferr.abs() > tol && iter < max_iter {
            let dferr_dlce = st.dfm_at_dlce - st.dft_dlce;
            let mut h = 1.0;
            while st.ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / dferr_dlce;
                if delta.abs() > SIGNIFICANT_REAL {
                    lce = lce_prev + delta;
                } else {
                    let sign = if delta > 0.0 {
                        1.0
                    } else if delta < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    lce = lce_prev - sign * sqrt_eps;
                    h = 0.0;
                }
                if lce < p.l_min {
                    lce = p.l_min;
                }
                position(&mut st, lce);
                multipliers(&mut st);
                force_error(&mut st);
                if !st.ferr.is_finite() {
                    return Err(format!("force error not finite at fibre length {lce} m"));
                }
                if h <= sqrt_eps {
                    break;
                }
                h *= 0.5;
            }
            ferr_prev = st.ferr;
            lce_prev = lce;
            partials(&mut st, lce);
            velocity(&mut st)?;
            iter += 1;
        }
        if st.ferr.abs() < tol || lce <= p.l_min {
            z[1] = lce.max(p.l_min);
            return Ok(());
        }
        Err(format!("no equilibrium within {max_iter} iterations (force error {:e} N) at MTU length {ml} m, speed {dml} m/s", st.ferr))
    }

    /// Fibre length in equilibrium with the tendon at activation `z[0]` and MTU length
    /// `length_m`, written to `z[1]`, as OpenSim's `equilibrateMuscles` does at rest: the
    /// fibre force along the tendon `(a f_AL + f_PE) F_max cos φ` equals the tendon force, with
    /// the force-velocity multiplier at zero fibre velocity (1). OpenSim stops its Newton
    /// iteration at 1e-8 F_max; this root is bracketed and bisected to rounding.
    pub fn equilibrate(&self, z: &mut [f64], length_m: f64) -> Result<(), String> {
        match self {
            MuscleDynamics::Thelen { law, lo_m, lts_m, penn, .. } => {
                let a = z[0];
                let g = |lce: f64| {
                    let phi = penn.0.angle(lce);
                    let c = phi.cos();
                    let tl = length_m - lce * c;
                    let n = lce / lo_m;
                    (a * law.active_force_length(n) + law.passive_force_length(n)) * c - law.tendon_force_length(tl / lts_m)
                };
                // Bracket: at the minimum fibre length the tendon is longest; at the length
                // that leaves the tendon at its slack length the tendon force is zero.
                let mut lo = penn.0.l_min.max(1e-6 * lo_m);
                let along = (length_m - lts_m).max(0.0);
                let mut hi = (penn.0.height * penn.0.height + along * along).sqrt().max(lo);
                let (glo, ghi) = (g(lo), g(hi));
                if !(glo <= 0.0) {
                    return Err(format!("no equilibrium: fibre force exceeds tendon force at the minimum fibre length {lo} m (MTU length {length_m} m)"));
                }
                if !(ghi >= 0.0) {
                    // Slack or beyond: extend the upper end until the fibre side wins.
                    let mut h = hi.max(*lo_m);
                    let mut ok = false;
                    for _ in 0..60 {
                        h *= 1.5;
                        if g(h) >= 0.0 {
                            ok = true;
                            break;
                        }
                    }
                    if !ok {
                        return Err(format!("no equilibrium fibre length for MTU length {length_m} m"));
                    }
                    hi = h;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if g(mid) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                z[1] = 0.5 * (lo + hi);
                Ok(())
            }
            MuscleDynamics::Millard { law, c, .. } => {
                if c.rigid_tendon {
                    return Ok(());
                }
                let k = usize::from(c.activation_state);
                // OpenSim's static equilibrium (computeFiberEquilibrium without velocity): the
                // activation state as given, zero fibre velocity (f_V = 1, no damping force).
                let a = if c.activation_state { z[0] } else { f64::NAN };
                if !a.is_finite() {
                    return Err("ignore_activation_dynamics: equilibrium needs the excitation".into());
                }
                let g = |lce: f64| {
                    let c_phi = c.penn.angle(lce).cos();
                    let n = lce / c.lo_m;
                    (a * law.active_force_length().value(n) + law.fiber_force_length().value(n)) * c_phi
                        - law.tendon_force_length().value((length_m - lce * c_phi) / c.lts_m)
                };
                let mut lo = c.l_min_m;
                if g(lo) >= 0.0 {
                    // The fibre at its lower bound already out-pulls the tendon (OpenSim:
                    // Warning_FiberAtLowerBound, the minimum fibre length).
                    z[k] = lo;
                    return Ok(());
                }
                let mut hi = (length_m.max(c.lo_m)).max(lo * 2.0);
                let mut ok = g(hi) >= 0.0;
                for _ in 0..60 {
                    if ok {
                        break;
                    }
                    hi *= 1.5;
                    ok = g(hi) >= 0.0;
                }
                if !ok {
                    return Err(format!("no equilibrium fibre length for MTU length {length_m} m"));
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if g(mid) > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                z[k] = 0.5 * (lo + hi);
                Ok(())
            }
        }
    }
}

/// Normalized fibre velocity solving OpenSim's damped equilibrium
/// `F_max (a f_AL f_V(v) + f_PE + β v) cos φ = F_max f_SE` (strictly increasing in v, so the
/// root is unique): Newton's method safeguarded by bisection, to 1e-12 F_max (OpenSim stops its
/// Newton iteration at 1e-10 F_max).
fn damped_fiber_velocity(law: &Millard2012, c: &MillardConstants, a: f64, fal: f64, fpe: f64, fse: f64, cosphi: f64) -> Option<f64> {
    let fv = law.force_velocity();
    let err = |v: f64| {
        let (f, df) = fv.value_and_derivative(v);
        ((a * fal * f + fpe + c.damping * v) * cosphi - fse, (a * fal * df + c.damping) * cosphi)
    };
    let tol = 1e-12;
    // Bracket the root: err is increasing, at least with slope beta cos(phi).
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    let mut e_lo = err(lo).0;
    let mut e_hi = err(hi).0;
    let mut n = 0;
    while e_lo > 0.0 && n < 200 {
        lo *= 2.0;
        e_lo = err(lo).0;
        n += 1;
    }
    while e_hi < 0.0 && n < 400 {
        hi *= 2.0;
        e_hi = err(hi).0;
        n += 1;
    }
    if !(e_lo <= 0.0 && e_hi >= 0.0) {
        return None;
    }
    let mut v = 0.0f64.clamp(lo, hi);
    for _ in 0..200 {
        let (e, de) = err(v);
        if !e.is_finite() {
            return None;
        }
        if e.abs() <= tol {
            return Some(v);
        }
        if e > 0.0 {
            hi = v;
        } else {
            lo = v;
        }
        let mut next = v - e / de;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if next == v {
            return Some(v);
        }
        v = next;
    }
    Some(v)
}

fn law_name(law: &MuscleLaw) -> &'static str {
    match law {
        MuscleLaw::Thelen2003(_) => "Thelen2003Muscle",
        MuscleLaw::Thelen2003Deprecated(_) => "Thelen2003Muscle_Deprecated",
        MuscleLaw::Millard2012(_) => "Millard2012EquilibriumMuscle",
        MuscleLaw::RigidTendon(_) => "RigidTendonMuscle",
        MuscleLaw::Schutte1993Deprecated(_) => "Schutte1993Muscle_Deprecated",
        MuscleLaw::Delp1990Deprecated(_) => "Delp1990Muscle_Deprecated",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn activation_rate_is_zero_at_steady_state_and_signs_follow_excitation() {
        let m = FirstOrderActivation { tau_activation_s: 0.01, tau_deactivation_s: 0.04, minimum_activation: 0.01 };
        let a = 0.5;
        assert_eq!(m.derivative(a, a), 0.0);
        // Rise with tau_a (0.5 + 1.5 a), fall with tau_d / (0.5 + 1.5 a).
        assert!((m.derivative(a, 1.0) - 0.5 / (0.01 * 1.25)).abs() < 1e-12);
        assert!((m.derivative(a, 0.0) + 0.5 / (0.04 / 1.25)).abs() < 1e-12);
        // Activation below the minimum is clamped up.
        assert_eq!(m.derivative(0.0, 0.5), m.derivative(0.01, 0.5));
    }
}
