//! The error type shared by the line-oriented lab file readers (`.trc`, orientation `.sto`,
//! `.anc`): either the file cannot be read, or a line of it is invalid.

use std::path::{Path, PathBuf};

/// A lab data file that cannot be read: the message names the file and, for content errors,
/// the 1-based line.
#[derive(Debug, thiserror::Error)]
pub enum LabFileError {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The content is invalid.
    #[error("{path}:{line}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong (naming the row and the column where there is one).
        message: String,
    },
}

impl LabFileError {
    /// A content error at 1-based `line` of `path`.
    pub fn format(path: &Path, line: usize, message: String) -> LabFileError {
        LabFileError::Format { path: path.to_path_buf(), line, message }
    }
}

/// Reads a whole text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, LabFileError> {
    std::fs::read_to_string(path).map_err(|source| LabFileError::Io { path: path.to_path_buf(), source })
}
