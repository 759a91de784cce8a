//! Static optimization: per-frame muscle redundancy solved as a convex program.
pub mod solver;
