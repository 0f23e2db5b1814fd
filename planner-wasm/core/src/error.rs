//! The one error type of the core: every failure names where it happened and what is wrong.

use std::fmt;

/// An error with the file (or input) it concerns, the place inside it, and a plain explanation.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// The file or input name ("rocketbox_male.urdf", "problem.json", "pose 3").
    pub source: String,
    /// Where inside it: an element, a line, a joint name. Empty when it concerns the whole input.
    pub location: String,
    /// What is wrong, in plain words.
    pub message: String,
}

impl Error {
    /// A new error about `source` at `location`.
    pub fn new(
        source: impl Into<String>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error {
            source: source.into(),
            location: location.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.source.is_empty(), self.location.is_empty()) {
            (false, false) => write!(f, "{}: {}: {}", self.source, self.location, self.message),
            (false, true) => write!(f, "{}: {}", self.source, self.message),
            (true, false) => write!(f, "{}: {}", self.location, self.message),
            (true, true) => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for Error {}

/// Result with the core's error.
pub type Result<T> = std::result::Result<T, Error>;
