//! One module per subcommand.

pub mod common;
pub mod inspect;
pub mod inverse_dynamics;
pub mod muscle_analysis;
pub mod static_optimization;
