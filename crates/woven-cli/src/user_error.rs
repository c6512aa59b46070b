//! The error of bad user input (a scene, a pattern, a flag): exit code 2.

use crate::diag::Diagnostics;

/// A user error (bad input): exit code 2.
#[derive(Debug)]
pub struct UserError(pub String);

impl std::fmt::Display for UserError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UserError {}

impl From<Diagnostics> for UserError {
    fn from(d: Diagnostics) -> Self {
        UserError(d.to_string())
    }
}
