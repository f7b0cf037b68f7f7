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

/// A number for one-line messages: as Rust writes it between 10^-6 and 10^15, else in
/// scientific notation (written out, 5e-324 has 327 digits and 1e300 has 301).
///
/// ```
/// use bugnav_mapio::error::compact;
/// assert_eq!(compact(0.05), "0.05");
/// assert_eq!(compact(1960000000000.0), "1960000000000");
/// assert_eq!(compact(5e-324), "5e-324");
/// assert_eq!(compact(f64::INFINITY), "inf");
/// ```
pub fn compact(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-6..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
