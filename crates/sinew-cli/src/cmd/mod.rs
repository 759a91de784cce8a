//! One module per subcommand.

pub mod bench;
pub mod common;
pub mod emg;
pub mod inspect;
pub mod inverse_dynamics;
pub mod joint_reaction;
pub mod muscle_analysis;
pub mod report;
pub mod run_tool;
pub mod static_optimization;
pub mod study;
pub mod study_merge;
