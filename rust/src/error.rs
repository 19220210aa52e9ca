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

/// A number as a message shows it: plain when that is short, else in exponent form as Python
/// writes it (`1e+300`, `2.5e-07`).
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        return format!("{v}");
    }
    let text = format!("{v:e}");
    match text.split_once('e') {
        Some((mantissa, exp)) if !exp.starts_with('-') => format!("{mantissa}e+{exp}"),
        _ => text,
    }
}
