//! Split renders: `woven render --crop` / `--samples` parts merged by `woven merge` equal the
//! single render bit for bit in every channel (woven cloth, AOVs, crops off the tile grid,
//! sample ranges off the pass boundaries, other thread counts); mismatched, partial,
//! overlapping and incomplete sets of parts are refused with the file and what differs.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{asset_scene, temp_dir, woven};
use woven_cli::image_io::read_exr;
use woven_cli::merge::merge;
use woven_cli::part::{BUILD_KEY, PartFile};

const W: u32 = 40;
const H: u32 = 30;
const SPP: &str = "12";
/// Off the 32-pixel tile grid and off the pass boundaries 1, 3, 7.
const CROPS: [&str; 4] = ["0,0,17,11", "17,0,40,11", "0,11,17,30", "17,11,40,30"];
const RANGES: [&str; 3] = ["0..2", "2..5", "5..12"];
/// The default AOVs plus woven ones, so that every kind of channel is compared.
const AOVS: &str = "albedo,normal,depth,uv,tau,s,yarn_id,gap";

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `woven render SCENE` at the test's size and samples, with `extra` flags, to `out`.
fn render(scene: &str, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "render",
        scene,
        "-o",
        s(out),
        "--no-png",
        "-q",
        "--resolution",
        "40x30",
        "--spp",
        SPP,
        "--aov",
        AOVS,
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = woven(&args);
    assert_eq!(code, 0, "{err}");
}

/// The 12 parts (4 crops x 3 sample ranges) of `scene` in `d`, rendered with 2 threads.
fn parts(scene: &str, d: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for (i, c) in CROPS.iter().enumerate() {
        for (j, r) in RANGES.iter().enumerate() {
            let p = d.join(format!("part-{i}-{j}.exr"));
            render(scene, &p, &["--crop", c, "--samples", r, "--threads", "2"]);
            v.push(p);
        }
    }
    v
}

fn merge_files(parts: &[PathBuf], out: &Path) -> (i32, String) {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["-o", s(out)]);
    let (code, _, err) = woven(&args);
    (code, err)
}

#[test]
fn four_crops_by_three_sample_ranges_merge_into_the_single_render_bit_for_bit() {
    let d = temp_dir("split", "exact");
    let scene = asset_scene("default.toml");
    let full = d.join("full.exr");
    render(&scene, &full, &["--threads", "1"]);
    let parts = parts(&scene, &d);
    let merged = d.join("merged.exr");
    let (code, err) = merge_files(&parts, &merged);
    assert_eq!(code, 0, "{err}");
    let (w, h, a, _) = read_exr(&full).unwrap();
    let (mw, mh, b, attrs) = read_exr(&merged).unwrap();
    assert_eq!((w, h), (W as usize, H as usize));
    assert_eq!((mw, mh), (w, h));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    let merged_names: Vec<&str> = b.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, merged_names);
    // Beauty, alpha, the 3 default AOVs and 5 woven ones: 4 + 3 + 3 + 1 + 2 + 1 + 1 + 1 + 1.
    assert_eq!(names.len(), 17, "{names:?}");
    for ((n, x), (_, y)) in a.iter().zip(&b) {
        let differ = x
            .iter()
            .zip(y)
            .filter(|(p, q)| p.to_bits() != q.to_bits())
            .count();
        assert_eq!(differ, 0, "channel {n}: {differ} pixels differ");
    }
    // The image is not trivial: the cloth is lit and varies.
    let r = &a.iter().find(|(n, _)| n == "R").unwrap().1;
    assert!(r.iter().any(|&v| v > 0.01) && r.iter().any(|&v| v != r[0]));
    assert_eq!(common::attr(&attrs, "woven.samples"), SPP);
    // A one-part "split" (the whole image) merges into the very same file.
    let whole = d.join("whole.exr");
    render(&scene, &whole, &["--crop", "0,0,40,30", "--threads", "1"]);
    let again = d.join("again.exr");
    let (code, err) = merge_files(&[whole], &again);
    assert_eq!(code, 0, "{err}");
    assert_eq!(fs::read(&again).unwrap(), fs::read(&merged).unwrap());
    fs::remove_dir_all(d).unwrap();
}

#[test]
fn mismatched_partial_overlapping_and_incomplete_parts_are_refused() {
    let d = temp_dir("split", "refused");
    let scene = asset_scene("default.toml");
    // Two crops (left, right) x two ranges.
    let part = |name: &str, crop: &str, range: &str, extra: &[&str]| {
        let p = d.join(name);
        let mut args = vec!["--crop", crop, "--samples", range];
        args.extend_from_slice(extra);
        render(&scene, &p, &args);
        p
    };
    let l0 = part("l0.exr", "0,0,20,30", "0..4", &[]);
    let l1 = part("l1.exr", "0,0,20,30", "4..12", &[]);
    let r0 = part("r0.exr", "20,0,40,30", "0..6", &[]);
    let r1 = part("r1.exr", "20,0,40,30", "6..12", &[]);
    let out = d.join("out.exr");
    let good = [l0.clone(), l1.clone(), r0.clone(), r1.clone()];
    assert_eq!(merge_files(&good, &out).0, 0);
    let refused = |set: &[PathBuf], wants: &[&str]| {
        let _ = fs::remove_file(&out);
        let (code, err) = merge_files(set, &out);
        assert_eq!(code, 2, "{err}");
        for w in wants {
            assert!(err.contains(w), "`{w}` not in: {err}");
        }
        assert!(!out.exists());
    };
    // Other settings: another seed.
    let seed = part("seed.exr", "20,0,40,30", "6..12", &["--seed", "7"]);
    refused(
        &[l0.clone(), l1.clone(), r0.clone(), seed],
        &["seed.exr", "different settings", "seed=7", "seed=0"],
    );
    // Another camera of the same scene file (`--camera`).
    let cams = d.join("cams.toml");
    let text = fs::read_to_string(&scene).unwrap();
    fs::write(
        &cams,
        text.replace(
            "[environment]",
            "[camera.close]\nposition = [0.1, -0.6, 0.6]\nlook_at = [0.08, -0.12, 0.3]\n\n[environment]",
        ),
    )
    .unwrap();
    let cam_part = |name: &str, crop: &str, range: &str, extra: &[&str]| {
        let p = d.join(name);
        let mut args = vec!["--crop", crop, "--samples", range];
        args.extend_from_slice(extra);
        render(cams.to_str().unwrap(), &p, &args);
        p
    };
    let c = [
        cam_part("c0.exr", "0,0,20,30", "0..12", &[]),
        cam_part("c1.exr", "20,0,40,30", "0..12", &["--camera", "close"]),
    ];
    refused(
        &c,
        &[
            "c1.exr",
            "different settings",
            "camera=close",
            "camera=[camera]",
        ],
    );
    // Another scene: the same file with one more comment line.
    let copy = d.join("copy.toml");
    let text = fs::read_to_string(&scene).unwrap();
    fs::write(&copy, format!("{text}\n# another scene file\n")).unwrap();
    let other = d.join("other.exr");
    render(
        s(&copy),
        &other,
        &["--crop", "20,0,40,30", "--samples", "6..12"],
    );
    refused(
        &[l0.clone(), l1.clone(), r0.clone(), other],
        &["other.exr", "different scene", "woven.scene_sha256"],
    );
    // Another build: the same part with another build line in its header.
    let mut files: Vec<PartFile> = good.iter().map(|p| PartFile::read(p).unwrap()).collect();
    assert!(merge(&files).is_ok());
    for (k, v) in &mut files[3].meta {
        if k == BUILD_KEY {
            v.push_str("-other");
        }
    }
    let e = merge(&files).unwrap_err();
    assert!(
        e.contains("r1.exr") && e.contains("different woven build"),
        "{e}"
    );
    // Overlapping sample ranges, a missing range, a missing crop, overlapping crops.
    let over = part("over.exr", "20,0,40,30", "5..12", &[]);
    refused(
        &[l0.clone(), l1.clone(), r0.clone(), over],
        &["r0.exr", "over.exr", "both hold samples 5..6", "20,0,40,30"],
    );
    refused(
        &[l0.clone(), l1.clone(), r0.clone()],
        &[
            "samples 6..12 of the pixels 20,0,40,30 are in no part",
            "r0.exr",
        ],
    );
    refused(
        &[l0.clone(), l1.clone()],
        &["600 of the 40x30 pixels uncovered", "pixel (20, 0)"],
    );
    let wide = part("wide.exr", "10,0,40,30", "0..12", &[]);
    refused(
        &[l0.clone(), l1.clone(), wide],
        &["wide.exr", "overlap in the pixels 10,0,20,30"],
    );
    // A part that stopped early (time budget) is refused, not merged.
    let early = d.join("early.exr");
    let (code, _, err) = woven(&[
        "render",
        &scene,
        "-o",
        s(&early),
        "--no-png",
        "-q",
        "--resolution",
        "40x30",
        "--spp",
        "1048576",
        "--samples",
        "0..1048576",
        "--crop",
        "0,0,8,8",
        "--time",
        "0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    refused(
        &[early],
        &["early.exr", "stopped early", "woven.stopped_early = true"],
    );
    // A plain render is not a part; the output may not be one of the parts.
    let plain = d.join("plain.exr");
    render(&scene, &plain, &[]);
    refused(&[plain], &["plain.exr", "not a part of a split render"]);
    let (code, err) = merge_files(&good, &l0);
    assert_eq!(code, 2);
    assert!(err.contains("is an input of this command"), "{err}");
    // Crops and ranges outside the image are refused before rendering.
    let (code, _, err) = woven(&[
        "render",
        &scene,
        "-o",
        s(&out),
        "--resolution",
        "40x30",
        "--crop",
        "0,0,41,30",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--crop") && err.contains("outside the 40x30 image"),
        "{err}"
    );
    let (code, _, err) = woven(&[
        "render",
        &scene,
        "-o",
        s(&out),
        "--spp",
        "8",
        "--samples",
        "4..9",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--samples") && err.contains("past the 8 samples"),
        "{err}"
    );
    fs::remove_dir_all(d).unwrap();
}
