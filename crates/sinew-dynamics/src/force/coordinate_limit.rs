//! `CoordinateLimitForce` (primer-simulation section 3.5): a spring-damper that ramps in
//! beyond the coordinate's limits with a smooth quintic step.

use super::ForceSink;
use sinew_model::CoordinateLimitForceParams;

/// SimTK `Function::Step`: 0 at `x <= x0`, 1 at `x >= x1`, `10s^3 - 15s^4 + 6s^5` between.
fn step_up(x: f64, x0: f64, x1: f64) -> f64 {
    if x <= x0 {
        return 0.0;
    }
    if x >= x1 {
        return 1.0;
    }
    let s = (x - x0) / (x1 - x0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// Generalized force on the coordinate at value `q` (rad or m) and speed `qdot`, N m or N.
pub fn generalized_force(p: &CoordinateLimitForceParams, q: f64, qdot: f64) -> f64 {
    let up = step_up(q, p.upper_limit, p.upper_limit + p.transition);
    let low = 1.0 - step_up(q, p.lower_limit - p.transition, p.lower_limit);
    -p.upper_stiffness * up * (q - p.upper_limit) + p.lower_stiffness * low * (p.lower_limit - q) - p.damping * (up + low) * qdot
}

/// Applies the force to the coordinate's mobility (a coordinate index is its mobility index).
pub fn apply(p: &CoordinateLimitForceParams, q: &[f64], u: &[f64], sink: &mut impl ForceSink) {
    let c = p.coord.idx();
    sink.mobility_force(c, generalized_force(p, q[c], u[c]));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_inside_and_linear_beyond_transition() {
        let p = CoordinateLimitForceParams {
            coord: sinew_model::CoordId(0),
            upper_limit: 1.0,
            upper_stiffness: 10.0,
            lower_limit: -1.0,
            lower_stiffness: 20.0,
            damping: 0.5,
            transition: 0.1,
            compute_dissipation_energy: false,
        };
        assert_eq!(generalized_force(&p, 0.0, 3.0), 0.0);
        assert!((generalized_force(&p, 1.5, 0.0) + 5.0).abs() < 1e-12);
        assert!((generalized_force(&p, -1.5, 2.0) - (10.0 - 1.0)).abs() < 1e-12);
        assert!((step_up(0.5, 0.0, 1.0) - 0.5).abs() < 1e-15);
    }
}
