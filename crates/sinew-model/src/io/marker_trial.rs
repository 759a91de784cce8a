//! A marker trial from either lab format: `.c3d` through [`super::c3d::C3dTrial`] (its markers,
//! in metres from `POINT:UNITS`), anything else as a `.trc` ([`MarkerTrajectories::read`]).

use super::c3d::{C3dError, C3dTrial};
use super::trc::{MarkerTrajectories, TrcError};
use std::path::Path;

/// Why a marker trial could not be read (the format's own error, which names the file).
#[derive(Debug, thiserror::Error)]
pub enum MarkerTrialError {
    /// A `.trc` file.
    #[error(transparent)]
    Trc(#[from] TrcError),
    /// A `.c3d` file.
    #[error(transparent)]
    C3d(#[from] C3dError),
}

/// True if `path` names a C3D file (extension `c3d`, any case).
pub fn is_c3d(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d"))
}

/// Reads the marker trajectories of a `.trc` or `.c3d` trial.
pub fn read_marker_trial(path: &Path) -> Result<MarkerTrajectories, MarkerTrialError> {
    if is_c3d(path) {
        Ok(C3dTrial::read(path)?.markers)
    } else {
        Ok(MarkerTrajectories::read(path)?)
    }
}
