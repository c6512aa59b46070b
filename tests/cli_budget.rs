//! Memory and size limits before work starts: the estimate against the measured peak of a real
//! render, an over-budget render refused at once, the total-pixel cap and a malformed
//! `resolution` named by their key or flag.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{spawn_woven, temp_dir, wait_with_peak, woven};
use woven_cli::budget;
use woven_cli::convert::{self, Overrides};

fn dir(name: &str) -> PathBuf {
    temp_dir("budget", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A lit scene with one shape (`shape` is the body of its `[[shape]]`) at `w`x`h`.
fn scene(d: &Path, name: &str, w: u32, h: u32, shape: &str) -> PathBuf {
    let p = d.join(format!("{name}.toml"));
    fs::write(
        &p,
        format!(
            "[render]\nresolution = [{w}, {h}]\nspp = 1\n\n[camera]\nposition = [0, -3, 1]\n\
             look_at = [0, 0, 0]\n\n[material.m]\nalbedo = [0.5, 0.5, 0.5]\n\n[[shape]]\n\
             {shape}\nmaterial = 'm'\n\n[[light]]\nkind = 'point'\nposition = [0, -2, 3]\n\
             intensity = [10, 10, 10]\n"
        ),
    )
    .unwrap();
    p
}

fn estimate(path: &Path, ov: &Overrides) -> u64 {
    let parsed = convert::parse(path).unwrap();
    let (settings, _) = convert::settings(&parsed, ov).unwrap();
    budget::estimate(&parsed, &settings).total()
}

#[test]
fn the_memory_estimate_is_within_the_measured_peak() {
    let d = dir("peak");
    let cases = [
        (
            "small",
            scene(
                &d,
                "small",
                320,
                240,
                "kind = 'sphere'\nsegments = [128, 64]",
            ),
        ),
        ("film", scene(&d, "film", 1024, 1024, "kind = 'cuboid'")),
        // A part of a split render with a sample range also writes its exact sums.
        ("part", scene(&d, "part", 512, 512, "kind = 'cuboid'")),
        (
            "mesh",
            scene(
                &d,
                "mesh",
                64,
                48,
                "kind = 'sphere'\nsegments = [1024, 1024]",
            ),
        ),
    ];
    let mut table = String::from("scene    estimate MiB   peak MiB   estimate/peak\n");
    for (name, path) in &cases {
        let part = *name == "part";
        let ov = Overrides {
            spp: part.then_some(2),
            samples: part.then_some((0, 1)),
            ..Overrides::default()
        };
        let est = estimate(path, &ov);
        let exr = d.join(format!("{name}.exr"));
        let mut args = vec!["render", s(path), "-o", s(&exr), "--threads", "1", "-q"];
        if part {
            args.extend(["--spp", "2", "--samples", "0..1"]);
        }
        let child = spawn_woven(&args);
        let (code, _, err, peak) = wait_with_peak(child);
        assert_eq!(code, 0, "{err}");
        let ratio = est as f64 / peak as f64;
        table.push_str(&format!(
            "{name:8} {:12.1} {:10.1} {ratio:15.2}\n",
            est as f64 / 1048576.0,
            peak as f64 / 1048576.0
        ));
        assert!((0.67..=1.5).contains(&ratio), "{name}: {ratio}\n{table}");
    }
    println!("{table}");
}

#[test]
fn an_over_budget_render_is_refused_before_anything_is_built() {
    let d = dir("over");
    // A documented-legal sphere of 4096 x 4096 segments: about 11 GiB.
    let p = scene(
        &d,
        "huge",
        64,
        48,
        "kind = 'sphere'\nsegments = [4096, 4096]",
    );
    let exr = d.join("huge.exr");
    fs::write(&exr, "the previous render").unwrap();
    for cmd in ["validate", "render"] {
        let t = Instant::now();
        let mut args = vec![cmd, s(&p), "--max-memory", "2G"];
        if cmd == "render" {
            args.extend(["-o", s(&exr)]);
        }
        let (code, _, err) = woven(&args);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("the render would need about")
                && err.contains("GiB")
                && err.contains("over 2.0 GiB (--max-memory)"),
            "{err}"
        );
        assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
    }
    assert_eq!(fs::read(&exr).unwrap(), b"the previous render");
    assert!(estimate(&p, &Overrides::default()) > 10 << 30);
    // Within the budget, validate prints the estimate.
    let small = scene(&d, "small", 64, 48, "kind = 'cuboid'");
    let (code, out, err) = woven(&["validate", s(&small), "--max-memory", "1G"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("memory estimate: ") && out.contains("MiB"),
        "{out}"
    );
    let (code, _, err) = woven(&["validate", s(&small), "--max-memory", "lots"]);
    assert_eq!(code, 2);
    assert!(err.contains("not a size"), "{err}");
}

#[test]
fn the_pixel_cap_and_the_resolution_shape_name_their_key_or_flag() {
    let d = dir("pixels");
    let p = scene(&d, "big", 16384, 16384, "kind = 'cuboid'");
    let (code, _, err) = woven(&["validate", s(&p)]);
    assert_eq!(code, 2);
    assert!(
        err.contains("big.toml:2:14") && err.contains("render.resolution") && err.contains("2^26"),
        "{err}"
    );
    let ok = scene(&d, "ok", 64, 48, "kind = 'cuboid'");
    let (code, _, err) = woven(&[
        "render",
        s(&ok),
        "--resolution",
        "16384x8192",
        "-o",
        s(&d.join("x.exr")),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--resolution") && err.contains("2^26"),
        "{err}"
    );
    let three = d.join("three.toml");
    fs::write(&three, "[render]\nresolution = [64, 48, 3]\n").unwrap();
    let (code, _, err) = woven(&["validate", s(&three)]);
    assert_eq!(code, 2);
    assert!(
        err.contains("three.toml:2:14") && err.contains("3 numbers given"),
        "{err}"
    );
}

#[test]
fn a_stretched_repeat_that_would_make_parallax_slow_is_refused() {
    let d = dir("repeat");
    let p = d.join("r.toml");
    let body = |r: &str| {
        format!(
            "[material.cloth]\nkind = 'woven'\npattern = {{ name = 'twill2/2' }}\n\
             repeat = {r}\n\n[[shape]]\nkind = 'rectangle'\nmaterial = 'cloth'\n\n\
             [[light]]\nkind = 'point'\nposition = [0, -2, 3]\nintensity = [10, 10, 10]\n"
        )
    };
    fs::write(&p, body("[1e-4, 5]")).unwrap();
    let (code, _, err) = woven(&["validate", s(&p)]);
    assert_eq!(code, 2);
    assert!(
        err.contains("r.toml:4:10")
            && err.contains("material.cloth.repeat")
            && err.contains("at most 100"),
        "{err}"
    );
    fs::write(&p, body("[0.05, 5]")).unwrap();
    let (code, _, err) = woven(&["validate", s(&p)]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn an_over_budget_yarn_mesh_is_refused_before_tessellating() {
    let d = dir("yarns");
    let obj = d.join("y.obj");
    let t = Instant::now();
    let (code, _, err) = woven(&[
        "yarns",
        "twill2/2",
        "-o",
        s(&obj),
        "--repeat",
        "64",
        "--max-memory",
        "100M",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("the yarn mesh would need about 1.2 GiB") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(t.elapsed() < Duration::from_secs(10));
    assert!(!obj.exists());
    let (code, out, err) = woven(&["yarns", "twill2/2", "-o", s(&obj), "--max-memory", "100M"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("triangles") && obj.is_file(), "{out}");
}
