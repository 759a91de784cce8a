//! sinew layer 4: OpenSim-compatible analyses (MuscleAnalysis, inverse dynamics,
//! static optimization, joint reactions) and the motion preprocessing they share.

pub mod inverse_dynamics;
pub mod joint_reaction;
pub mod motion;
pub mod muscle_analysis;
pub mod preprocess;
pub mod so;
