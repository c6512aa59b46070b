//! The `woven` command-line renderer: everything lives in `woven_cli`.

fn main() -> std::process::ExitCode {
    woven_cli::run()
}
