//! Helpers shared by the CLI's integration tests: paths in the repository, a fresh directory
//! per test case, running the `woven` binary, and loading a scene's woven parameters. Each test
//! file includes this module and uses part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use woven_core::WovenParams;

/// The path of `rel` in the repository (`assets/scenes/plain.toml`, `docs/scene-format.md`).
pub fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The path of `assets/scenes/<name>`, as a string for a command line.
pub fn asset_scene(name: &str) -> String {
    repo("assets/scenes")
        .join(name)
        .to_string_lossy()
        .to_string()
}

/// A fresh directory for test file `test`'s case `name` (per process, under the temp dir).
pub fn temp_dir(test: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("woven-cli-{test}-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `woven args...`; returns (exit code, stdout, stderr), and fails the test if it
/// panicked.
pub fn woven(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        stderr,
    )
}

/// Load the scene file `path` as `woven render` does; the parameters of its first woven
/// material, or the problems found.
pub fn first_woven_params(path: &Path) -> Result<WovenParams, String> {
    match woven_cli::convert::load(path, &woven_cli::convert::Overrides::default()) {
        Ok(l) => Ok(l.woven[0].params.clone()),
        Err(d) => Err(d.to_string()),
    }
}

/// The value of EXR attribute `k` (the test fails without it).
pub fn attr<'a>(attrs: &'a [(String, String)], k: &str) -> &'a str {
    attrs
        .iter()
        .find(|(n, _)| n == k)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {k}"))
}
