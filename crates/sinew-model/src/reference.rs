//! Locating the read-only OpenSim reference data (`../shared/opensim-reference` beside the
//! repository) for conformance tests and benchmarks.
//!
//! The folder is found from the environment variable `SINEW_SHARED` (the `shared` folder)
//! or relative to the repository root. When `SINEW_REQUIRE_REFERENCE=1` (set by `.ci/run`),
//! a missing folder is a hard failure instead of a skip.

use std::path::PathBuf;

/// The repository root (two levels above this crate's manifest).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("..")
}

/// `opensim-reference` folder, if present.
pub fn opensim_reference_dir() -> Option<PathBuf> {
    let shared = std::env::var_os("SINEW_SHARED").map(PathBuf::from).unwrap_or_else(|| repo_root().join("..").join("shared"));
    let dir = shared.join("opensim-reference");
    if dir.is_dir() {
        Some(dir)
    } else {
        if std::env::var("SINEW_REQUIRE_REFERENCE").as_deref() == Ok("1") {
            panic!("SINEW_REQUIRE_REFERENCE=1 but the OpenSim reference folder {} does not exist", dir.display());
        }
        None
    }
}

/// The reference folder, or `None` after printing why the calling test is skipped.
pub fn reference_or_skip(test: &str) -> Option<PathBuf> {
    let d = opensim_reference_dir();
    if d.is_none() {
        eprintln!("SKIPPED {test}: ../shared/opensim-reference not found (set SINEW_SHARED to the shared folder)");
    }
    d
}
