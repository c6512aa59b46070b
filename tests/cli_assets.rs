//! Every asset scene renders at a tiny size (32 x 24, 16 spp) without NaN, and its mean matches
//! the committed value in `tests/cli_assets_expected.txt` within 5 %. At 16 spp the spread of
//! the noisiest scene's mean (the back-lit curtain) over seeds stays well inside that, so a new
//! random stream alone does not trip the test; a model or renderer change of a few percent does.
//!
//! The expected means were generated once with `WOVEN_REGENERATE=1 cargo test --release --test
//! cli_assets` (which also rewrites `assets/patterns/picture.png` from [`picture`]); rerun it
//! only when a change of the model or the renderer is meant to change the images.

mod common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use common::repo;
use woven_cli::convert::{Overrides, load};
use woven_cli::image_io::{read_grey_png, write_grey_png};
use woven_render::{RenderControl, render};

fn regenerate() -> bool {
    std::env::var_os("WOVEN_REGENERATE").is_some()
}

/// The Fig. 15 picture, made by code: 256 x 256 grey levels (a background ramp in four
/// bands, a light disc, a dark ring and a dark diagonal bar).
pub fn picture() -> Vec<u8> {
    let n = 256usize;
    let mut px = vec![0u8; n * n];
    for y in 0..n {
        for x in 0..n {
            let (fx, fy) = (x as f32 / n as f32 - 0.5, y as f32 / n as f32 - 0.5);
            let r = (fx * fx + fy * fy).sqrt();
            let mut g = 0.15 + 0.7 * (x as f32 / n as f32);
            if r < 0.22 {
                g = 0.95;
            }
            if (0.28..0.34).contains(&r) {
                g = 0.05;
            }
            if (fx - fy).abs() < 0.04 && r > 0.36 {
                g = 0.3;
            }
            px[y * n + x] = (g.clamp(0.0, 1.0) * 255.0) as u8;
        }
    }
    px
}

#[test]
fn the_committed_picture_is_the_generated_one() {
    let path = repo("assets/patterns/picture.png");
    let want = picture();
    if regenerate() {
        write_grey_png(&path, 256, 256, &want).unwrap();
    }
    let (w, h, got) = read_grey_png(&path).unwrap();
    assert_eq!((w, h), (256, 256));
    assert!(
        got == want,
        "assets/patterns/picture.png differs from picture()"
    );
}

fn expected_path() -> PathBuf {
    repo("tests/cli_assets_expected.txt")
}

fn read_expected() -> BTreeMap<String, [f64; 3]> {
    let text = std::fs::read_to_string(expected_path()).unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            let v = |i: usize| f[i].parse::<f64>().unwrap();
            (f[0].to_string(), [v(1), v(2), v(3)])
        })
        .collect()
}

#[test]
fn every_asset_scene_renders_and_matches_its_mean() {
    let dir = repo("assets/scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 10, "{scenes:?}");
    let expected = read_expected();
    let mut measured = BTreeMap::new();
    let ov = Overrides {
        spp: Some(16),
        resolution: Some((32, 24)),
        threads: Some(2),
        ..Overrides::default()
    };
    for p in &scenes {
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        let loaded = load(p, &ov).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let out = render(&loaded.scene, &loaded.settings, &RenderControl::default()).unwrap();
        let mut mean = [0.0f64; 3];
        for px in &out.film.beauty {
            for c in 0..3 {
                assert!(px[c].is_finite(), "{name}: non-finite pixel");
                mean[c] += px[c] as f64;
            }
        }
        let n = out.film.beauty.len() as f64;
        mean = mean.map(|m| m / n);
        assert!(mean.iter().sum::<f64>() > 0.0, "{name}: black image");
        assert_eq!(out.stats.non_finite_dropped, 0, "{name}");
        measured.insert(name.clone(), mean);
        if regenerate() {
            continue;
        }
        let want = expected
            .get(&name)
            .unwrap_or_else(|| panic!("{name}: no expected mean; run WOVEN_REGENERATE=1 cargo test --release --test cli_assets"));
        for c in 0..3 {
            let tol = 0.05 * want[c].abs().max(1e-3);
            assert!(
                (mean[c] - want[c]).abs() <= tol,
                "{name}: mean {mean:?}, expected {want:?} (5 %)"
            );
        }
    }
    if regenerate() {
        let mut s = String::from(
            "# Mean RGB of each asset scene at 32x24, 16 spp (tests/cli_assets.rs). Generated once.\n",
        );
        for (k, v) in &measured {
            s.push_str(&format!("{k} {:.6} {:.6} {:.6}\n", v[0], v[1], v[2]));
        }
        std::fs::write(expected_path(), s).unwrap();
    }
}
