//! Helpers shared by the CLI's integration tests (each test file includes this module and uses
//! part of it).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// A fresh directory for test file `test`'s case `name` (per process, under the temp dir).
pub fn temp_dir(test: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("woven-cli-{test}-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The path of `assets/scenes/<name>`.
pub fn asset_scene(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(name)
        .to_string_lossy()
        .to_string()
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

/// The value of EXR attribute `k` (the test fails without it).
pub fn attr<'a>(attrs: &'a [(String, String)], k: &str) -> &'a str {
    attrs
        .iter()
        .find(|(n, _)| n == k)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {k}"))
}
