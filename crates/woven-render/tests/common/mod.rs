//! Helpers shared by woven-render's test files (each test file is its own crate, so a helper
//! one file does not use is not an error here).
#![allow(dead_code)]

use std::f32::consts::PI;

use glam::{Affine3A, Vec3};
use woven_render::*;

/// An orthographic camera 3 units above the origin looking down `−z` (`+y` up in the image),
/// `height` world units tall.
pub fn ortho_down(height: f32) -> Camera {
    Camera::Orthographic {
        look_at: LookAt {
            eye: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
        },
        height,
    }
}

/// `w × h` pixels, `spp` samples per pixel, 2 threads, everything else default.
pub fn settings(w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp,
        threads: Some(2),
        ..RenderSettings::default()
    }
}

/// Mean and standard error of the mean of `v`.
pub fn mean_and_se(v: &[f32]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Uniform random numbers in `[0, 1)` for a test: one stream of woven-render's own sampler.
pub fn uniform_stream(seed: u64) -> impl FnMut() -> f32 {
    let mut s = Sampler::new(seed, 0, 0, 0);
    move || s.next_1d()
}

/// A Lambertian material of reflectance `r` in every channel.
pub fn diffuse(r: f32) -> Material {
    Material::Diffuse {
        reflectance: Vec3::splat(r),
        texture: None,
    }
}

/// An orthographic camera 10 units above the origin looking down `−z`, `height` units tall.
pub fn top_ortho(height: f32) -> Camera {
    Camera::Orthographic {
        look_at: LookAt {
            eye: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
        },
        height,
    }
}

/// `w × h` pixels, `spp` samples per pixel, seed 11, rayon's global pool.
pub fn seeded_settings(w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp,
        seed: 11,
        ..RenderSettings::default()
    }
}

/// Renders `scene` with `s` (no cancel flag, no progress callback).
pub fn run(scene: &Scene, s: &RenderSettings) -> RenderOutput {
    render(scene, s, &RenderControl::default()).unwrap()
}

/// A unit sphere of `material` in a white furnace (constant environment of radiance 1).
pub fn furnace_scene(material: Material) -> Scene {
    let mut b = SceneBuilder::new();
    let m = b.add_mesh(Mesh::sphere(1.0, 96, 48).unwrap());
    let mat = b.add_material(material);
    b.add_instance(m, mat, Affine3A::IDENTITY);
    b.set_environment(Environment::Constant(Vec3::ONE));
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -5.0, 0.5),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 20.0,
    });
    b.build().unwrap()
}

/// A downward-facing disk light of radius `r` at height `h` over a diffuse plane.
pub fn disk_light_scene(r: f32, h: f32, le: f32, env: Option<Environment>) -> Scene {
    disk_light_scene_with(r, h, le, env, Affine3A::from_rotation_x(PI))
}

/// The same, with the disk (normal +z in object space) oriented by `orient`.
pub fn disk_light_scene_with(
    r: f32,
    h: f32,
    le: f32,
    env: Option<Environment>,
    orient: Affine3A,
) -> Scene {
    let mut b = SceneBuilder::new();
    let plane = b.add_mesh(Mesh::rectangle(8.0, 8.0, 1, 1).unwrap());
    let disk = b.add_mesh(Mesh::disk(r, 256).unwrap());
    let white = b.add_material(diffuse(0.5));
    let light = b.add_material(Material::Emission {
        radiance: Vec3::splat(le),
        two_sided: false,
    });
    b.add_instance(plane, white, Affine3A::IDENTITY);
    b.add_instance(
        disk,
        light,
        Affine3A::from_translation(Vec3::new(0.0, 0.0, h)) * orient,
    );
    if let Some(e) = env {
        b.set_environment(e);
    }
    b.set_camera(top_ortho(4.0));
    b.build().unwrap()
}

/// Both yarn families of `p` white and lossless: every colour 1, no absorption (a white
/// furnace's cloth; the caller sets AO floors and shadowing as its test needs).
pub fn make_white_lossless(p: &mut woven_core::WovenParams) {
    for f in [&mut p.warp, &mut p.weft] {
        let a = &mut f.appearance;
        a.spec_colour = Vec3::ONE;
        a.trans_colour = Vec3::ONE;
        a.body_reflection = Vec3::ONE;
        a.body_transmission = Vec3::ONE;
        a.sigma_spec_r = 0.0;
        a.sigma_body_r = 0.0;
    }
}
