//! Static optimization: per-frame muscle redundancy solved as a convex program.
pub mod solver;
pub mod static_optimization;

pub use static_optimization::*;
