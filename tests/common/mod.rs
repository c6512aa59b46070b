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

/// The names of the temporary files (`*.tmp`) in `dir`.
pub fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

/// Start `woven args...` with stdout and stderr captured.
pub fn spawn_woven(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait (up to two minutes, polling) until `woven render` writing into `dir` has reserved its
/// temporary output: it has then parsed the scene and handles signals.
pub fn wait_for_temporary(dir: &Path) {
    let t = std::time::Instant::now();
    while temporaries(dir).is_empty() {
        assert!(
            t.elapsed() < std::time::Duration::from_secs(120),
            "no temporary file in {}",
            dir.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Send signal `sig` (`libc::SIGINT`, ...) to `child`.
pub fn signal(child: &std::process::Child, sig: i32) {
    // SAFETY: kill(2) on the pid of a child this test started and has not waited for.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
    assert_eq!(r, 0, "kill failed");
}

/// Wait for `child`: its exit code (128 + n when killed by signal n), stdout, stderr, and its
/// peak resident set in bytes (`ru_maxrss`, the kernel's VmHWM of the process).
pub fn wait_with_peak(mut child: std::process::Child) -> (i32, String, String, u64) {
    use std::io::Read;
    let (mut out, mut err) = (String::new(), String::new());
    let mut so = child.stdout.take();
    let mut se = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut e = String::new();
        if let Some(se) = se.as_mut() {
            let _ = se.read_to_string(&mut e);
        }
        e
    });
    if let Some(so) = so.as_mut() {
        let _ = so.read_to_string(&mut out);
    }
    err.push_str(&reader.join().unwrap());
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid out-parameter; wait4 reaps this child only.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut ru) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let code = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        128 + libc::WTERMSIG(status)
    };
    assert!(!err.contains("panicked"), "panic: {err}");
    (code, out, err, ru.ru_maxrss as u64 * 1024)
}
