//! Errors of environment files: always one line naming the file and the problem.

use thiserror::Error;

/// A problem with a map file (map image, map_server YAML, ...).
#[derive(Debug, Error, PartialEq)]
#[error("{origin}: {message}")]
pub struct EnvError {
    /// The file (or other origin) concerned.
    pub origin: String,
    /// What is wrong, in one line.
    pub message: String,
}

impl EnvError {
    /// An error about `origin`.
    pub fn new(origin: impl std::fmt::Display, message: impl Into<String>) -> Self {
        EnvError {
            origin: origin.to_string(),
            message: message.into().replace('\n', " "),
        }
    }
}
