//! Locating the test data committed with the repository (`testdata/` at the repository root):
//! OpenSim's models, motions and setups and OpenSim 4.6 outputs on them, each with a provenance
//! record in `testdata/PROVENANCE.tsv` (written by `scripts/import_testdata.py`).
//!
//! The data are part of the repository, so a test that needs them and does not find them fails:
//! it is never skipped or reported as passed.

use std::path::PathBuf;

/// The repository root (two levels above this crate's manifest).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("..")
}

/// The repository's `testdata/` folder.
pub fn testdata_dir() -> PathBuf {
    repo_root().join("testdata")
}

fn required(sub: &str) -> PathBuf {
    let dir = testdata_dir().join(sub);
    if !dir.is_dir() {
        panic!(
            "test data folder {} is missing: it is part of the repository (restore it with `git checkout -- testdata` or `python3 scripts/import_testdata.py`)",
            dir.display()
        );
    }
    dir
}

/// `testdata/opensim-reference`: opensim-core test models and OpenSim 4.6 outputs on them.
/// Panics (failing the calling test) if the folder is missing.
pub fn opensim_reference() -> PathBuf {
    required("opensim-reference")
}

/// `testdata/opensim-models`: models, pipelines and tutorial data of opensim-org/opensim-models.
/// Panics (failing the calling test) if the folder is missing.
pub fn opensim_models() -> PathBuf {
    required("opensim-models")
}
