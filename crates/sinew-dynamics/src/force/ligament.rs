//! Tensions of the passive path forces from their path length and lengthening speed:
//! `PathSpring` (`k max(0, L - L0)(1 + d L-dot)`) and `Ligament` (`F f(L / L0)` if L > L0).

use sinew_model::ForceKind;

/// Tension (N) of a passive path force of length `length_m` lengthening at `speed_mps`;
/// `None` for any other kind (muscles and actuators need a control or state).
pub fn path_tension(kind: &ForceKind, length_m: f64, speed_mps: f64) -> Option<f64> {
    match kind {
        ForceKind::PathSpring { resting_length_m, stiffness_npm, dissipation_spm, .. } => {
            Some(stiffness_npm * (length_m - resting_length_m).max(0.0) * (1.0 + dissipation_spm * speed_mps))
        }
        ForceKind::Ligament { params, .. } => {
            let l0 = params.resting_length_m;
            Some(if length_m > l0 { params.pcsa_force_n * params.force_length_curve.eval(length_m / l0).value } else { 0.0 })
        }
        _ => None,
    }
}
