//! Muscle parameters as read from `.osim` files (the force laws live in `sinew-dynamics`).

/// Parameters common to all muscles, plus the law-specific ones.
#[derive(Clone, Debug)]
pub struct MuscleParams {
    /// `max_isometric_force`, N.
    pub max_isometric_force_n: f64,
    /// `optimal_fiber_length`, m.
    pub optimal_fiber_length_m: f64,
    /// `tendon_slack_length`, m.
    pub tendon_slack_length_m: f64,
    /// `pennation_angle_at_optimal`, rad.
    pub pennation_angle_at_optimal_rad: f64,
    /// `max_contraction_velocity`, optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
    /// `[min_control, max_control]` after OpenSim's defaults and upgrades.
    pub control_range: [f64; 2],
    /// `ignore_tendon_compliance`.
    pub ignore_tendon_compliance: bool,
    /// The force law.
    pub law: MuscleLaw,
}

/// Which muscle class, and its class-specific parameters.
#[derive(Clone, Debug)]
pub enum MuscleLaw {
    /// `Thelen2003Muscle`.
    Thelen2003,
    /// `Thelen2003Muscle_Deprecated`.
    Thelen2003Deprecated,
    /// `Millard2012EquilibriumMuscle`.
    Millard2012,
    /// `RigidTendonMuscle`.
    RigidTendon,
}
