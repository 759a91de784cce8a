//! sinew layer 2: kinematics of a [`sinew_model::Model`]: body poses and velocities,
//! Jacobians, constraint Jacobians, and muscle/device paths (length, lengthening speed,
//! generalized force per unit tension, moment arms) with wrapping.
//!
//! The immutable [`Tree`] is compiled once per model (joints expanded into Simbody-like
//! mobilizers, with massless intermediate nodes where a joint is a chain, such as the
//! `ScapulothoracicJoint`). Per-thread results and scratch live in [`KinematicsData`].

pub mod constraints;
pub mod forward;
pub mod mobilizer;
pub mod path;
pub mod tree;

pub use forward::KinematicsData;
pub use tree::{NodeId, Tree};
