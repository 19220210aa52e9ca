//! The core's one error type: which argument is wrong and why. The Python bindings map it to
//! `sdfast.SdfastError` (a `ValueError`) in one place.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// The argument at fault, as the caller named it (`points`, `max_speed`, `uav[1]` ...).
    pub argument: String,
    pub message: String,
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn new(argument: impl Into<String>, message: impl Into<String>) -> Self {
        Error {
            argument: argument.into(),
            message: message.into(),
        }
    }
}

/// `Err(Error::new(argument, message))`.
pub fn fail<T>(argument: impl Into<String>, message: impl Into<String>) -> Result<T> {
    Err(Error::new(argument, message))
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.argument, self.message)
    }
}

impl std::error::Error for Error {}
