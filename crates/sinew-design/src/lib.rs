//! sinew layers 5-6: devices attached to a model (exotendons, cables, ideal joint assistance,
//! body forces, hand-held loads), design objectives scored against the no-device baseline,
//! study files, and the design-space search (grid, genetic algorithm, CMA-ES).
//!
//! Embedding: `Study::from_toml_str(text, origin)` (or `Study::load(path)`) compiles a study,
//! `runner::Engine::new(study)` builds its caches, `Engine::evaluate(x)` scores one design, and
//! `run::run_study` runs the search; `output` writes the results.
mod check;
pub mod contact;
pub mod device;
pub mod emg;
pub mod hybrid_series;
pub mod hybrid_study;
pub mod merge;
pub mod objective;
pub mod output;
pub mod run;
pub mod runner;
pub mod search;
pub mod spec;
pub mod study;
pub mod subject;
pub mod trial;
pub mod view_frames;

pub use check::DeviceCx;
