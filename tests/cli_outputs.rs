//! What `woven` writes and where: an output never replaces an input, a special file, or the
//! other output; unwritable directories fail before rendering; an image with no full pass
//! goes to a `.partial` name; extensions mean their format; the same command writes the same
//! bytes. Every case runs the real binary on files in a fresh directory.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{asset_scene, attr, repo, temp_dir, temporaries, woven};
use woven_cli::image_io::read_exr;

fn dir(name: &str) -> PathBuf {
    temp_dir("outputs", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small scene in `d` that reads the picture pattern `pattern.png` (copied beside it).
fn scene_with_picture(d: &Path) -> PathBuf {
    fs::copy(repo("assets/patterns/picture.png"), d.join("pattern.png")).unwrap();
    let scene = d.join("s.toml");
    fs::write(
        &scene,
        "[render]\nresolution = [16, 12]\nspp = 1\n\n[camera]\nposition = [0, -3, 1]\n\
         look_at = [0, 0, 0]\n\n[material.cloth]\nkind = 'woven'\n\
         pattern = { image = 'pattern.png', size = [32, 32] }\n\n[[shape]]\nkind = 'rectangle'\n\
         material = 'cloth'\n\n[[light]]\nkind = 'point'\nposition = [0, -2, 3]\n\
         intensity = [10, 10, 10]\n",
    )
    .unwrap();
    scene
}

#[test]
fn an_output_that_is_an_input_is_refused_with_its_location() {
    let d = dir("input");
    let scene = scene_with_picture(&d);
    let before = fs::read(d.join("pattern.png")).unwrap();
    // `--png` names the pattern picture through `..`: the same file, compared canonically.
    fs::create_dir_all(d.join("sub")).unwrap();
    let png = d.join("sub/../pattern.png");
    let t = Instant::now();
    let (code, _, err) = woven(&[
        "render",
        s(&scene),
        "-o",
        s(&d.join("out.exr")),
        "--png",
        s(&png),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("is an input of this command")
            && err.contains("s.toml:11:")
            && err.contains("material.cloth.pattern.image"),
        "{err}"
    );
    assert!(t.elapsed() < Duration::from_secs(20));
    assert_eq!(fs::read(d.join("pattern.png")).unwrap(), before);
    assert!(!d.join("out.exr").exists() && temporaries(&d).is_empty());
    // The source of `woven pattern` is an input too.
    let (code, _, err) = woven(&["pattern", s(&d.join("pattern.png")), "-o", s(&png)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("is an input of this command (the source)"),
        "{err}"
    );
    assert_eq!(fs::read(d.join("pattern.png")).unwrap(), before);
    // `woven yarns scene.toml -o` the mesh that scene reads.
    fs::create_dir_all(d.join("scenes")).unwrap();
    fs::create_dir_all(d.join("meshes")).unwrap();
    fs::copy(
        repo("assets/scenes/curved.toml"),
        d.join("scenes/curved.toml"),
    )
    .unwrap();
    fs::copy(repo("assets/meshes/drape.obj"), d.join("meshes/drape.obj")).unwrap();
    let mesh = fs::read(d.join("meshes/drape.obj")).unwrap();
    let (code, _, err) = woven(&[
        "yarns",
        s(&d.join("scenes/curved.toml")),
        "-o",
        s(&d.join("meshes/drape.obj")),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("curved.toml:35:8: shape[0].path"), "{err}");
    assert_eq!(fs::read(d.join("meshes/drape.obj")).unwrap(), mesh);
}

#[test]
fn special_files_and_directories_are_refused_before_rendering() {
    let d = dir("special");
    let fifo = d.join("f.exr");
    let _ = fs::remove_file(&fifo);
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    fs::create_dir_all(d.join("dir.exr")).unwrap();
    let scene = asset_scene("materials.toml");
    for (path, what) in [(fifo.clone(), "a FIFO"), (d.join("dir.exr"), "a directory")] {
        let (code, _, err) = woven(&["render", &scene, "-o", s(&path), "--no-png"]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(&format!("is {what}")), "{err}");
    }
    // A device named as the preview.
    let (code, _, err) = woven(&["pattern", "plain", "-o", "/dev/null"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("extension .png"), "{err}");
    use std::os::unix::fs::FileTypeExt;
    assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(temporaries(&d).is_empty());
}

#[test]
fn the_exr_and_its_preview_must_be_different_files_with_their_own_extensions() {
    let d = dir("clash");
    let scene = asset_scene("materials.toml");
    let exr = d.join("x.exr");
    let (pic, jpg, png) = (d.join("pic.png"), d.join("p.jpg"), d.join("p.png"));
    let cases: [(&[&str], &str); 4] = [
        (&["-o", s(&exr), "--png", s(&exr)], "--png"),
        (&["-o", s(&pic)], "extension .exr"),
        (&["-o", s(&exr), "--png", s(&jpg)], "extension .png"),
        (
            &["-o", s(&exr), "--png", s(&png), "--no-png"],
            "cannot be used",
        ),
    ];
    for (args, want) in cases {
        let mut all = vec!["render", scene.as_str()];
        all.extend_from_slice(args);
        let (code, _, err) = woven(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
    for (cmd, out, want) in [
        ("pattern", "x.jpg", ".png"),
        ("pattern", "x.exr", ".png"),
        ("yarns", "x.ply", ".obj"),
    ] {
        let (code, _, err) = woven(&[cmd, "plain", "-o", s(&d.join(out))]);
        assert_eq!(code, 2, "{cmd} {out}: {err}");
        assert!(err.contains(&format!("extension {want}")), "{err}");
    }
}

#[test]
fn an_unwritable_directory_fails_in_milliseconds_not_after_the_render() {
    let d = dir("readonly");
    let ro = d.join("ro");
    fs::create_dir_all(&ro).unwrap();
    fs::copy(repo("assets/scenes/materials.toml"), d.join("m.toml")).unwrap();
    let out = ro.join("o.exr");
    let scene = d.join("m.toml");
    // A long render (2^20 spp) that must never start.
    let args = ["render", s(&scene), "-o", s(&out), "--spp", "1048576"];
    let root = String::from_utf8(Command::new("id").arg("-u").output().unwrap().stdout)
        .unwrap()
        .trim()
        == "0";
    let t = Instant::now();
    let output = if root {
        // Root writes anywhere: run as `nobody`, for whom the root-owned 0755 directory is
        // read-only (the scene and the binary stay readable).
        let mut perm = fs::metadata(&d).unwrap().permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o755);
        fs::set_permissions(&d, perm.clone()).unwrap();
        fs::set_permissions(&ro, perm).unwrap();
        Command::new("setpriv")
            .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(env!("CARGO_BIN_EXE_woven"))
            .args(args)
            .output()
            .unwrap()
    } else {
        let mut perm = fs::metadata(&ro).unwrap().permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o555);
        fs::set_permissions(&ro, perm).unwrap();
        Command::new(env!("CARGO_BIN_EXE_woven"))
            .args(args)
            .output()
            .unwrap()
    };
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot write in") && err.contains("Permission denied"),
        "{err}"
    );
    assert_eq!(err.matches("Permission denied").count(), 1, "{err}");
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    assert!(fs::read_dir(&ro).unwrap().count() == 0);
}

#[test]
fn no_full_pass_writes_a_partial_name_and_keeps_the_old_output() {
    let d = dir("partial");
    let exr = d.join("t.exr");
    fs::write(&exr, "the previous render").unwrap();
    let args = [
        "render",
        &asset_scene("materials.toml"),
        "-o",
        s(&exr),
        "--spp",
        "1048576",
        "--resolution",
        "64x48",
        "--time",
        "0.000001",
    ];
    let (code, _, err) = woven(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("ran out before one full pass") && err.contains("t.partial.exr"),
        "{err}"
    );
    assert_eq!(fs::read(&exr).unwrap(), b"the previous render");
    let (_, _, _, attrs) = read_exr(&d.join("t.partial.exr")).unwrap();
    assert_eq!(attr(&attrs, "woven.samples"), "0");
    assert_eq!(attr(&attrs, "woven.stopped_early"), "true");
    assert!(d.join("t.partial.png").is_file());
    assert!(temporaries(&d).is_empty());
}

#[test]
fn the_same_command_writes_the_same_bytes() {
    let d = dir("bytes");
    let run = |name: &str, extra: &[&str]| {
        let exr = d.join(format!("{name}.exr"));
        let mut args = vec![
            "render".to_string(),
            asset_scene("materials.toml"),
            "-o".into(),
            s(&exr).into(),
            "--spp".into(),
            "2".into(),
            "--resolution".into(),
            "48x36".into(),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        let refs: Vec<&str> = args.iter().map(|a| a.as_str()).collect();
        let (code, _, err) = woven(&refs);
        assert_eq!(code, 0, "{err}");
        exr
    };
    let (a, b) = (run("a", &[]), run("b", &[]));
    let cmp = Command::new("cmp").arg(&a).arg(&b).status().unwrap();
    assert!(cmp.success(), "{} and {} differ", a.display(), b.display());
    let cmp = Command::new("cmp")
        .arg(a.with_extension("png"))
        .arg(b.with_extension("png"))
        .status()
        .unwrap();
    assert!(cmp.success());
    let (_, _, _, attrs) = read_exr(&a).unwrap();
    assert!(attrs.iter().all(|(k, _)| k != "woven.seconds"));
    // `--timings` adds the render time.
    let t = run("t", &["--timings"]);
    let (_, _, _, attrs) = read_exr(&t).unwrap();
    assert!(attr(&attrs, "woven.seconds").parse::<f64>().is_ok());
    assert!(temporaries(&d).is_empty());
}
