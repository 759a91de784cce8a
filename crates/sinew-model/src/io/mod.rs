//! File formats: `.osim` models, `.sto`/`.mot` tables, `.trc` marker trajectories and OpenSense
//! orientation `.sto` files (quaternions).

pub mod anc;
pub mod c3d;
pub mod fixed_decimal;
pub mod lab_file;
pub mod marker_trial;
pub mod orientations;
pub mod osim;
pub mod table;
pub mod trc;
pub mod vtp;
