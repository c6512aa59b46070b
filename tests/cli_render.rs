//! End to end: `woven render` writes an EXR (beauty + AOV channels + metadata) and a PNG;
//! Ctrl-C and the time budget stop the render early and the image is still written (signals in
//! detail: `cli_terminal.rs`).

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{
    asset_scene, attr, signal, spawn_woven, temp_dir, temporaries, wait_for_temporary,
    wait_with_peak, woven,
};
use woven_cli::image_io::read_exr;

fn out_dir(name: &str) -> PathBuf {
    temp_dir("render", name)
}

/// `woven render assets/scenes/materials.toml -o <exr> <args>`: (exit code, stdout, stderr).
fn render_materials(exr: &Path, args: &[&str]) -> (i32, String, String) {
    let scene = asset_scene("materials.toml");
    let mut all = vec!["render", &scene, "-o", exr.to_str().unwrap()];
    all.extend_from_slice(args);
    woven(&all)
}

#[test]
fn render_writes_exr_with_aovs_and_metadata_and_a_png() {
    let d = out_dir("exr");
    let exr = d.join("m.exr");
    let png = d.join("m.png");
    let args = [
        "--png",
        png.to_str().unwrap(),
        "--spp",
        "4",
        "--resolution",
        "40x30",
        "--aov",
        "albedo,normal,depth",
        "--seed",
        "3",
    ];
    let (code, stdout, stderr) = render_materials(&exr, &args);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("Msamples/s")
            && stdout.contains("Mrays/s")
            && stdout.contains("non-finite dropped"),
        "{stdout}"
    );
    let (w, h, ch, attrs) = read_exr(&exr).unwrap();
    assert_eq!((w, h), (40, 30));
    let names: Vec<&str> = ch.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "albedo.B", "albedo.G", "albedo.R"
        ]
    );
    assert_eq!(attr(&attrs, "woven.samples"), "4");
    assert_eq!(attr(&attrs, "woven.seed"), "3");
    assert_eq!(attr(&attrs, "woven.stopped_early"), "false");
    // The floor and the balls fill the lower half: alpha 1 there, depth positive, unit normals.
    let get = |n: &str| &ch.iter().find(|(c, _)| c == n).unwrap().1;
    let k = 28 * w + 20;
    assert_eq!(get("A")[k], 1.0);
    assert!(get("Z")[k] > 0.0);
    let nl = (get("N.X")[k].powi(2) + get("N.Y")[k].powi(2) + get("N.Z")[k].powi(2)).sqrt();
    assert!((nl - 1.0).abs() < 1e-3, "{nl}");
    assert!(png.is_file());
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
}

#[test]
fn ctrl_c_stops_the_render_and_the_image_is_written() {
    let d = out_dir("ctrlc");
    let exr = d.join("c.exr");
    let child = spawn_woven(&[
        "render",
        &asset_scene("materials.toml"),
        "-o",
        exr.to_str().unwrap(),
        "--no-png",
        "--spp",
        "1048576",
        "--resolution",
        "64x48",
        "--threads",
        "1",
        "-q",
    ]);
    wait_for_temporary(&d);
    std::thread::sleep(Duration::from_millis(1500));
    let t = Instant::now();
    signal(&child, libc::SIGINT);
    let (code, _, stderr, _) = wait_with_peak(child);
    // 130 = 128 + SIGINT, as shells expect of an interrupted command.
    assert_eq!(code, 130, "{stderr}");
    assert!(stderr.contains("stopped by SIGINT"), "{stderr}");
    assert!(t.elapsed() < Duration::from_secs(60));
    let (_, _, _, attrs) = read_exr(&exr).unwrap();
    assert_eq!(attr(&attrs, "woven.stopped_early"), "true");
    let n: u32 = attr(&attrs, "woven.samples").parse().unwrap();
    assert!(n < 1048576, "{n}");
}

#[test]
fn the_time_budget_stops_the_render() {
    let d = out_dir("time");
    let exr = d.join("t.exr");
    let t = Instant::now();
    let args = [
        "--no-png",
        "--spp",
        "1048576",
        "--resolution",
        "32x24",
        "--time",
        "1",
    ];
    let (code, stdout, stderr) = render_materials(&exr, &args);
    assert_eq!(code, 0, "{stderr}");
    assert!(t.elapsed() < Duration::from_secs(30));
    let (_, _, _, attrs) = read_exr(&exr).unwrap();
    assert_eq!(attr(&attrs, "woven.stopped_early"), "true");
    assert!(stdout.contains("(time budget)"), "{stdout}");
}
