//! File formats: `.osim` models and `.sto`/`.mot` tables.

pub mod osim;
pub mod table;
