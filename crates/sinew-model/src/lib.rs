//! sinew layer 1: the immutable musculoskeletal [`Model`], the OpenSim function
//! types it is built from, and the file formats (`.osim` models, `.sto`/`.mot` tables).
//!
//! Nothing in this crate computes kinematics or dynamics; it only describes a
//! model. The [`Model`] is immutable after loading and is shared read-only
//! (`&Model`) by every thread; per-thread scratch lives in the higher layers.

pub mod alloc_counter;
pub mod error;
pub mod ids;
pub mod io;
pub mod math;
pub mod model;
pub mod reference;

pub use error::{Error, Result};
pub use ids::{BodyId, CoordId, ForceId, JointId, WrapId};
pub use model::*;
