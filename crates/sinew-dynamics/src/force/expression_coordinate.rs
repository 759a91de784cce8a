//! `ExpressionBasedCoordinateForce`: generalized force = expression(q, qdot) on one coordinate.

use super::ForceSink;
use sinew_model::ExpressionCoordinateForceParams;

/// Applies the expression's value to the coordinate's mobility.
pub fn apply(p: &ExpressionCoordinateForceParams, q: &[f64], u: &[f64], sink: &mut impl ForceSink) {
    let c = p.coord.idx();
    sink.mobility_force(c, p.expression.eval(&[q[c], u[c]]));
}
