//! sinew layer 3: multibody dynamics and muscle force laws.

pub mod muscle;
