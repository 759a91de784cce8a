//! One module per subcommand.

pub mod bench;
pub mod common;
pub mod emg;
pub mod forward;
pub mod hybrid;
pub mod imu;
pub mod inspect;
pub mod inverse_dynamics;
pub mod inverse_kinematics;
pub mod joint_reaction;
pub mod metabolics;
pub mod muscle_analysis;
pub mod report;
pub mod run_tool;
pub mod scale;
pub mod static_optimization;
pub mod study;
pub mod study_merge;
pub mod view;
