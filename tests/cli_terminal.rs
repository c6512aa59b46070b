//! The terminal side: a closed or full stdout is not a panic; SIGINT and SIGTERM stop a render
//! gently once (image written, 130 / 143) and at once the second time (outputs untouched); an
//! empty or unlit scene, or a camera that sees no surface, is a warning. Each case is the real binary in a fresh directory.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{
    asset_scene, attr, signal, spawn_woven, temp_dir, temporaries, wait_for_temporary,
    wait_with_peak, woven,
};
use woven_cli::image_io::read_exr;

fn dir(name: &str) -> PathBuf {
    temp_dir("terminal", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_closed_stdout_pipe_exits_quietly() {
    // The reading end is closed before woven writes anything: every write fails with EPIPE.
    let mut child = Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(["validate", &asset_scene("materials.toml")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    // As a user types it.
    let sh = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "set -o pipefail; '{}' validate '{}' | head -1",
            env!("CARGO_BIN_EXE_woven"),
            asset_scene("materials.toml")
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&sh.stderr);
    assert_eq!(sh.status.code(), Some(0), "{err}");
    assert!(String::from_utf8_lossy(&sh.stdout).contains("valid"));
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_full_stdout_or_stderr_is_an_error_not_a_panic() {
    let d = dir("full");
    let full = || {
        fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let out = Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(["validate", &asset_scene("materials.toml")])
        .stdout(full())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot write to standard output") && !err.contains("panicked"),
        "{err}"
    );
    // A render with both streams full still writes its files, and does not exit 101.
    let exr = d.join("f.exr");
    let st = Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(["render", &asset_scene("materials.toml"), "-o", s(&exr)])
        .args(["--spp", "1", "--resolution", "16x12"])
        .stdout(full())
        .stderr(full())
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(2));
    assert!(exr.is_file() && d.join("f.png").is_file());
    // An error message into a full stderr.
    let st = Command::new(env!("CARGO_BIN_EXE_woven"))
        .args(["validate", "missing.toml"])
        .stderr(full())
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(2));
}

/// Start a long render of the materials scene into `d/<name>.exr` and wait until it has
/// reserved its output (it then handles signals); 16x12 pixels are one tile, so the tile in
/// flight is the whole current pass.
fn long_render(d: &Path, name: &str) -> std::process::Child {
    let exr = d.join(format!("{name}.exr"));
    let child = spawn_woven(&[
        "render",
        &asset_scene("materials.toml"),
        "-o",
        s(&exr),
        "--spp",
        "1048576",
        "--resolution",
        "16x12",
        "--threads",
        "1",
    ]);
    wait_for_temporary(d);
    child
}

#[test]
fn sigterm_is_a_gentle_stop_with_exit_143() {
    let d = dir("sigterm");
    let child = long_render(&d, "t");
    std::thread::sleep(Duration::from_millis(1500));
    let t = Instant::now();
    signal(&child, libc::SIGTERM);
    let (code, _, err, _) = wait_with_peak(child);
    assert_eq!(code, 143, "{err}");
    assert!(err.contains("stopped by SIGTERM"), "{err}");
    assert!(t.elapsed() < Duration::from_secs(60));
    let (_, _, _, attrs) = read_exr(&d.join("t.exr")).unwrap();
    assert_eq!(attr(&attrs, "woven.stopped_early"), "true");
    assert!(attr(&attrs, "woven.samples").parse::<u32>().unwrap() >= 1);
    assert!(d.join("t.png").is_file());
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
}

#[test]
fn a_second_signal_quits_at_once_without_touching_the_output() {
    let d = dir("twice");
    fs::write(d.join("o.exr"), "the previous render").unwrap();
    let child = long_render(&d, "o");
    std::thread::sleep(Duration::from_millis(1000));
    // Back to back: the first asks for a gentle stop, the second arrives while the tile in
    // flight (a whole pass, about as long as the render so far) is still running.
    signal(&child, libc::SIGINT);
    signal(&child, libc::SIGTERM);
    let (code, _, err, _) = wait_with_peak(child);
    assert_eq!(code, 143, "{err}");
    assert_eq!(fs::read(d.join("o.exr")).unwrap(), b"the previous render");
    assert!(!d.join("o.png").exists());
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
}

#[test]
fn empty_and_unlit_scenes_are_warnings() {
    let d = dir("warn");
    let scene = d.join("empty.toml");
    fs::write(&scene, "[render]\nresolution = [8, 6]\nspp = 1\n").unwrap();
    let (code, out, _) = woven(&["validate", s(&scene)]);
    assert_eq!(code, 0);
    assert!(
        out.contains("warning: the scene has no [[shape]]")
            && out.contains("no [[light]], no emission material and no [environment]"),
        "{out}"
    );
    let (code, _, err) = woven(&["render", s(&scene), "-o", s(&d.join("e.exr"))]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning:") && err.contains("will be black"),
        "{err}"
    );
    // A lit cuboid behind the camera: nothing in view.
    let behind = d.join("behind.toml");
    fs::write(
        &behind,
        "[render]\nresolution = [8, 6]\nspp = 1\n\n[camera]\nposition = [0, -3, 1]\n\
         look_at = [0, 0, 1]\n\n[material.m]\n\n[[shape]]\nkind = 'cuboid'\nmaterial = 'm'\n\
         translate = [0, -6, 1]\n\n[[light]]\nkind = 'point'\nposition = [0, -2, 3]\n\
         intensity = [10, 10, 10]\n",
    )
    .unwrap();
    let (code, out, _) = woven(&["validate", s(&behind)]);
    assert_eq!(code, 0);
    assert!(out.contains("warning: the camera sees no surface"), "{out}");
    let (code, _, err) = woven(&["render", s(&behind), "-o", s(&d.join("b.exr"))]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning:") && err.contains("sees no surface"),
        "{err}"
    );
    // A lit scene in view has no warning.
    let (_, out, _) = woven(&["validate", &asset_scene("materials.toml")]);
    assert!(!out.contains("warning"), "{out}");
}
