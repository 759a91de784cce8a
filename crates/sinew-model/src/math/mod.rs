//! Mathematical building blocks of the model layer: rigid transforms, OpenSim's
//! function types, data splines and filters.

pub mod butterworth;
pub mod cholesky;
pub mod data_spline;
pub mod expression;
pub mod filter;
pub mod function;
pub mod pivoted;
pub mod spatial;
