//! Static optimization: per-frame muscle redundancy solved as a convex program.
pub mod frame_solver;
pub mod solver;
pub mod static_optimization;

pub use frame_solver::FrameSolver;
pub use static_optimization::*;
