//! `[render] engine` and `woven render --engine`: the key parses both ways, a bad value is an
//! error naming file, line and key (and listing the accepted values), the flag overrides the key,
//! and the two engines write the same EXR pixels, bit for bit.

mod common;

use std::path::{Path, PathBuf};

use common::{asset_scene, attr, temp_dir, woven};

use woven_cli::convert::{ENGINE_NAMES, Overrides, convert, engine_name};
use woven_cli::diag::SourceFile;
use woven_cli::image_io::read_exr;
use woven_cli::scene_file::parse_scene_text;
use woven_render::Engine;

const BASE: &str = "[camera]\nposition = [0, -3, 2]\n\n[material.m]\nkind = 'diffuse'\n\n[[shape]]\nkind = 'sphere'\nmaterial = 'm'\n";

fn dir(name: &str) -> PathBuf {
    temp_dir("engine", name)
}

/// The engine a scene text converts to, or the diagnostics as text.
fn engine_of(text: &str, ov: &Overrides) -> Result<Engine, String> {
    let src = SourceFile::new(Path::new("scene.toml"), text.to_string());
    let desc = parse_scene_text(&src).map_err(|d| d.to_string())?;
    convert(&src, &desc, ov)
        .map(|l| l.settings.engine)
        .map_err(|d| d.to_string())
}

#[test]
fn the_key_parses_both_ways_and_defaults_to_wide() {
    let none = Overrides::default();
    assert_eq!(engine_of(BASE, &none), Ok(Engine::Wide));
    assert_eq!(Engine::default(), Engine::Wide);
    for (name, engine) in [("wide", Engine::Wide), ("scalar", Engine::Scalar)] {
        let text = format!("[render]\nengine = '{name}'\n{BASE}");
        assert_eq!(engine_of(&text, &none), Ok(engine), "{name}");
        assert_eq!(engine_name(engine), name);
    }
    assert_eq!(ENGINE_NAMES, ["wide", "scalar"]);
}

#[test]
fn the_override_wins_over_the_key() {
    for (key, flag) in [
        ("wide", Engine::Scalar),
        ("scalar", Engine::Wide),
        ("scalar", Engine::Scalar),
    ] {
        let text = format!("[render]\nengine = '{key}'\n{BASE}");
        let ov = Overrides {
            engine: Some(flag),
            ..Overrides::default()
        };
        assert_eq!(engine_of(&text, &ov), Ok(flag), "key {key}, flag {flag:?}");
    }
    // Without a key the flag still applies.
    let ov = Overrides {
        engine: Some(Engine::Scalar),
        ..Overrides::default()
    };
    assert_eq!(engine_of(BASE, &ov), Ok(Engine::Scalar));
}

#[test]
fn a_bad_value_names_file_line_and_key_and_lists_the_accepted_values() {
    let d = dir("bad");
    let p = d.join("scene.toml");
    for (value, near) in [("'scaler'", Some("scalar")), ("'simd'", None)] {
        std::fs::write(&p, format!("[render]\nspp = 4\nengine = {value}\n{BASE}")).unwrap();
        let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("scene.toml:3:10: `render.engine`"),
            "expected 3:10 `render.engine` in:\n{err}"
        );
        assert!(err.contains("`wide`, `scalar`"), "{err}");
        if let Some(n) = near {
            assert!(err.contains(&format!("did you mean `{n}`?")), "{err}");
        }
    }
    // A wrong type is refused at the value too.
    std::fs::write(&p, format!("[render]\nengine = 8\n{BASE}")).unwrap();
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scene.toml:2:10: `render.engine`"), "{err}");
    // The scene's bad value is reported even when the flag would override it.
    std::fs::write(&p, format!("[render]\nengine = 'fast'\n{BASE}")).unwrap();
    let exr = d.join("x.exr");
    let (code, _, err) = woven(&[
        "render",
        p.to_str().unwrap(),
        "-o",
        exr.to_str().unwrap(),
        "--no-png",
        "--engine",
        "wide",
        "-q",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scene.toml:2:10: `render.engine`"), "{err}");
    assert!(!exr.exists());
    // A bad flag value is refused by the argument parser, listing the accepted ones.
    let (code, _, err) = woven(&["render", p.to_str().unwrap(), "--engine", "simd"]);
    assert_ne!(code, 0, "{err}");
    assert!(
        err.contains("--engine") && err.contains("wide") && err.contains("scalar"),
        "{err}"
    );
}

/// Render an asset scene with `--engine <engine>`; returns (channels, attributes).
type Channels = Vec<(String, Vec<f32>)>;
fn render_with(
    scene: &str,
    engine: &str,
    d: &Path,
    size: &str,
) -> (Channels, Vec<(String, String)>) {
    let exr = d.join(format!("{engine}.exr"));
    let (code, _, err) = woven(&[
        "render",
        &asset_scene(scene),
        "-o",
        exr.to_str().unwrap(),
        "--no-png",
        "-q",
        "--spp",
        "4",
        "--resolution",
        size,
        "--seed",
        "5",
        "--threads",
        "2",
        "--aov",
        "albedo,normal,depth",
        "--engine",
        engine,
    ]);
    assert_eq!(code, 0, "{scene} --engine {engine}: {err}");
    let (_, _, ch, attrs) = read_exr(&exr).unwrap();
    (ch, attrs)
}

fn engines_write_identical_pixels(scene: &str, size: &str) {
    let d = dir(scene.trim_end_matches(".toml"));
    let (wide, wide_attrs) = render_with(scene, "wide", &d, size);
    let (scalar, scalar_attrs) = render_with(scene, "scalar", &d, size);
    assert_eq!(attr(&wide_attrs, "woven.engine"), "wide");
    assert_eq!(attr(&scalar_attrs, "woven.engine"), "scalar");
    let names = |c: &Channels| c.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&wide), names(&scalar));
    assert!(
        wide.iter().any(|(n, _)| n == "R") && wide.len() == 11,
        "{:?}",
        names(&wide)
    );
    for ((name, w), (_, s)) in wide.iter().zip(&scalar) {
        assert_eq!(w.len(), s.len(), "{scene} {name}");
        for (i, (a, b)) in w.iter().zip(s).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{scene} channel {name} sample {i}: wide {a} scalar {b}"
            );
        }
    }
    // The image is not trivial: the beauty varies over the frame (so equality means something).
    let r = &wide.iter().find(|(n, _)| n == "R").unwrap().1;
    let (lo, hi) = r
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    assert!(hi > lo && hi > 0.0, "{scene}: flat image {lo}..{hi}");
}

#[test]
fn the_engines_write_identical_exr_pixels_for_diffuse_metal_and_glass() {
    engines_write_identical_pixels("materials.toml", "40x30");
}

#[test]
fn the_engines_write_identical_exr_pixels_for_woven_cloth() {
    engines_write_identical_pixels("plain.toml", "24x18");
}
