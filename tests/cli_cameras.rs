//! Named cameras: `[camera.<name>]` beside `[camera]`, chosen with `--camera NAME`; errors name
//! the camera's keys, and an unknown name lists the scene's cameras.

mod common;

use common::{temp_dir, woven};
use woven_cli::convert::{Overrides, load};
use woven_render::{RenderControl, render};

const SCENE: &str = "[render]\nresolution = [24, 18]\nspp = 4\n\
    [camera]\nposition = [0, -4, 3]\nlook_at = [0, 0, 0]\n\
    [camera.closeup]\nposition = [0, -1.8, 0.6]\nlook_at = [0, 0, 0]\nfov = 20\n\
    [camera.top]\nkind = 'orthographic'\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nup = [0, 1, 0]\nheight = 3\n\
    [material.m]\nkind = 'diffuse'\n[[light]]\nkind = 'point'\nposition = [0, -2, 3]\nintensity = [20, 20, 20]\n\
    [[shape]]\nkind = 'sphere'\nmaterial = 'm'\n";

fn mean_with(dir: &std::path::Path, camera: Option<&str>) -> f64 {
    let p = dir.join("s.toml");
    std::fs::write(&p, SCENE).unwrap();
    let ov = Overrides {
        camera: camera.map(str::to_string),
        ..Overrides::default()
    };
    let l = load(&p, &ov).unwrap_or_else(|e| panic!("{e}"));
    let out = render(&l.scene, &l.settings, &RenderControl::default()).unwrap();
    out.film.beauty.iter().map(|p| p[0] as f64).sum::<f64>() / out.film.beauty.len() as f64
}

#[test]
fn a_named_camera_is_chosen_by_name() {
    let d = temp_dir("cameras", "chosen");
    let (default, closeup, top) = (
        mean_with(&d, None),
        mean_with(&d, Some("closeup")),
        mean_with(&d, Some("top")),
    );
    // The close-up fills the frame with the lit sphere; the far default view does not.
    assert!(closeup > 2.0 * default, "{default} {closeup}");
    assert!(top > 0.0 && top != default, "{top} {default}");
    // The command line takes the same name.
    let out = d.join("c.exr");
    let (code, _, err) = woven(&[
        "render",
        d.join("s.toml").to_str().unwrap(),
        "--camera",
        "closeup",
        "-o",
        out.to_str().unwrap(),
        "--no-png",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_file());
}

#[test]
fn an_unknown_camera_lists_the_cameras_and_bad_keys_name_the_camera() {
    let d = temp_dir("cameras", "bad");
    let p = d.join("s.toml");
    std::fs::write(&p, SCENE).unwrap();
    let (code, _, err) = woven(&["render", p.to_str().unwrap(), "--camera", "wide", "-q"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no camera `[camera.wide]`"), "{err}");
    assert!(err.contains("closeup, top"), "{err}");
    std::fs::write(&p, SCENE.replace("fov = 20", "fov = 500")).unwrap();
    let (code, _, err) = woven(&["render", p.to_str().unwrap(), "--camera", "closeup", "-q"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`camera.closeup.fov`"), "{err}");
    std::fs::write(&p, SCENE.replace("fov = 20", "fvo = 20")).unwrap();
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`camera.closeup.fvo`"), "{err}");
}
