//! sinew layers 5-6: devices attached to a model (exotendons, cables, ideal joint assistance,
//! body forces, hand-held loads), design objectives scored against the no-device baseline,
//! study files, and the design-space search (grid, genetic algorithm, CMA-ES).
pub mod device;
pub mod spec;
pub mod objective;
pub mod merge;
pub mod run;
pub mod runner;
pub mod study;
pub mod search;
