//! # woven-cli
//!
//! The `woven` command line as a library: [`run`] parses arguments, reads TOML scenes and
//! writes EXR/PNG images. `anyhow` lives here, at the edge, and nowhere else.
//!
//! Data flow: [`args`] (clap) → [`scene_file`] (TOML into spanned `*Desc` types) → [`convert`]
//! (validation, paths, meshes via [`mesh_io`], patterns via [`weaves`], [`wif`] and
//! [`image_pattern`], woven materials) → `woven_render::render` → [`image_io`] (EXR + PNG).
//! Every user-facing problem is a [`diag::Diagnostic`] naming file, line, column and key.
//! Before anything is built, [`outputs`] checks and reserves every file a command writes and
//! [`budget`] estimates the render's peak memory against the budget; [`term`] owns stdout,
//! stderr and the signals. A split render's parts (`--crop`, `--samples`) carry the header and
//! exact sums of [`part`]; [`merge`] combines them into the single render's image.
//!
//! ```
//! use woven_cli::diag::SourceFile;
//! use woven_cli::scene_file::parse_scene_text;
//! let src = SourceFile::new("s.toml", "[render]\nspq = 4\n");
//! let err = parse_scene_text(&src).unwrap_err().to_string();
//! assert!(err.contains("s.toml:2:1") && err.contains("did you mean `spp`?"));
//! ```

#![deny(missing_docs)]

pub mod args;
pub mod budget;
pub mod cloth;
pub mod commands;
pub mod convert;
pub mod diag;
pub mod image_io;
pub mod image_pattern;
pub mod merge;
pub mod mesh_io;
pub mod outputs;
pub mod part;
pub mod scene_file;
pub mod sha256;
pub mod smooth_normals;
pub mod term;
pub mod user_error;
pub mod weaves;
pub mod wif;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;

/// Run the command line with the process arguments; exit code 2 on a user error.
pub fn run() -> ExitCode {
    run_with(std::env::args_os())
}

/// Run with explicit arguments (the first is the program name). Exit code 0 on success, 2 on
/// any error (bad arguments, bad input files, unwritable outputs, a full stdout), 130 or 143
/// when SIGINT or SIGTERM stopped a render (see [`term`]); errors go to stderr.
pub fn run_with<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match args::Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    term::install_signal_handlers();
    let result = match &cli.command {
        args::Command::Render(a) => commands::render_cmd(a),
        args::Command::Validate(a) => commands::validate_cmd(a),
        args::Command::Pattern(a) => commands::pattern_cmd(a),
        args::Command::Yarns(a) => commands::yarns_cmd(a),
        args::Command::Merge(a) => merge::merge_cmd(a),
        args::Command::Cloth(a) => commands::cloth_cmd(a),
    };
    let code = match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(s) = e.downcast_ref::<commands::Stopped>() {
                note!("{s}");
                return ExitCode::from(s.code);
            }
            if commands::is_user_error(&e) {
                note!("{e}");
            } else {
                note!("error: {e:#}");
            }
            ExitCode::from(2)
        }
    };
    // A closed stdout pipe is not an error (`woven validate s.toml | head -1`); a full one is.
    if let Some(e) = term::stdout_error() {
        note!("error: cannot write to standard output: {e}");
        return ExitCode::from(2);
    }
    code
}
