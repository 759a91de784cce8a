//! `SpringGeneralizedForce`: `tau = -k (q - q_rest) - eta q-dot` on one coordinate's mobility.

use super::ForceSink;
use sinew_model::SpringGeneralizedForceParams;

/// Applies the spring's generalized force.
pub fn apply(p: &SpringGeneralizedForceParams, q: &[f64], u: &[f64], sink: &mut impl ForceSink) {
    let c = p.coord.idx();
    sink.mobility_force(c, -p.stiffness * (q[c] - p.rest_length) - p.viscosity * u[c]);
}
