//! Errors of the model layer: every message names the file and the element,
//! line or row at fault.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// A problem with a model or motion file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The XML is not well formed.
    #[error("{path}: malformed XML: {message}")]
    Xml {
        /// File that failed.
        path: PathBuf,
        /// Parser message (with line and column).
        message: String,
    },
    /// An element of a model file is invalid, unsupported or refers to something missing.
    #[error("{path}:{line}: {element}: {message}")]
    Model {
        /// File that failed.
        path: PathBuf,
        /// 1-based line of the element.
        line: u32,
        /// Element description, e.g. `<PathPoint name="TRIlong-P1">`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A table (`.sto`/`.mot`) is invalid.
    #[error("{path}:{line}: {message}")]
    Table {
        /// File that failed.
        path: PathBuf,
        /// 1-based line in the file.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A motion does not fit the model it is used with.
    #[error("{path}: {message}")]
    Motion {
        /// Motion file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Any other invalid input (e.g. a builder misuse).
    #[error("{0}")]
    Invalid(String),
}
