//! # woven-cli
//!
//! The `woven` command line as a library: `run()` parses arguments, reads TOML scenes and
//! writes EXR/PNG images. `anyhow` lives here, at the edge, and nowhere else.

#![deny(missing_docs)]

pub mod diag;
pub mod weaves;
pub mod wif;

use std::process::ExitCode;

/// Run the command line with the process arguments; exit code 2 on a user error.
pub fn run() -> ExitCode {
    ExitCode::SUCCESS
}
