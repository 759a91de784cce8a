//! sinew layer 3: multibody dynamics (inverse dynamics, mass matrix, constrained forward
//! dynamics, joint reactions) and muscle force laws.

pub mod constrained_system;
pub mod force;
pub mod inverse;
pub mod muscle;
pub mod spatial;
