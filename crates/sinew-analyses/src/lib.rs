//! sinew layer 4: OpenSim-compatible analyses (MuscleAnalysis, inverse dynamics,
//! static optimization, joint reactions) and the motion preprocessing they share.

pub mod so;
