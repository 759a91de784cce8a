//! Mathematical building blocks of the model layer: rigid transforms, OpenSim's
//! function types, data splines and filters.

pub mod function;
pub mod spatial;
