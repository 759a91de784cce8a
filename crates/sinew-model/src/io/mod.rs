//! File formats: `.osim` models, `.sto`/`.mot` tables and `.trc` marker trajectories.

pub mod anc;
pub mod c3d;
pub mod osim;
pub mod table;
pub mod trc;
