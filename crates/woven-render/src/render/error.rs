//! Why a render could not start.

use std::fmt;

/// A render could not start.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RenderError {
    /// Width, height or spp is zero, or the image is too large.
    BadSettings {
        /// Which setting.
        what: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The local thread pool could not be created.
    ThreadPool(String),
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::BadSettings { what, reason } => {
                write!(f, "render setting {what}: {reason}")
            }
            RenderError::ThreadPool(e) => write!(f, "could not create the thread pool: {e}"),
        }
    }
}

impl std::error::Error for RenderError {}
