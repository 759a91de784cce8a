//! sinew layer 4: OpenSim-compatible analyses (MuscleAnalysis, inverse dynamics,
//! static optimization, joint reactions) and the motion preprocessing they share.

pub mod analyze_tool;
pub mod applied_forces;
pub mod emg;
pub mod external_loads;
pub mod ik;
pub mod imu;
pub mod inverse_dynamics;
pub mod joint_reaction;
pub mod joint_reaction_analysis;
pub mod motion;
pub mod muscle_analysis;
pub mod preprocess;
pub mod scale;
pub mod setup;
mod setup_xml;
pub mod so;
