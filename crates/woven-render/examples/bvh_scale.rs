//! BVH build at scale: a UV sphere of `SEGMENTS_U × SEGMENTS_V × 2` triangles (default 2500 ×
//! 2000: 10 M), timed in two steps, tessellation (`Mesh::sphere`) and scene build
//! (`SceneBuilder::build`: world-space copy and the BVH), and the same for 400 × 250 (200 k).
//!
//! `cargo run --release -p woven-render --example bvh_scale [SEGMENTS_U SEGMENTS_V]`
//! (peak memory: run it under `/usr/bin/time -f %M`).

use std::time::Instant;

use glam::{Affine3A, Vec3};
use woven_render::{Camera, LookAt, Material, Mesh, SceneBuilder};

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (u, v) = match args[..] {
        [u, v] => (u, v),
        _ => (2500, 2000),
    };
    let t = Instant::now();
    let mesh = Mesh::sphere(1.0, u, v).expect("a valid sphere");
    let tessellate = t.elapsed().as_secs_f64();
    let mut b = SceneBuilder::new();
    let m = b.add_material(Material::Diffuse {
        reflectance: Vec3::splat(0.7),
        texture: None,
    });
    let id = b.add_mesh(mesh);
    b.add_instance(id, m, Affine3A::IDENTITY);
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -4.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 35.0,
    });
    let t = Instant::now();
    let scene = b.build().expect("a valid scene");
    let build = t.elapsed().as_secs_f64();
    println!(
        "{u}x{v}: {} triangles, tessellation {tessellate:.2} s, scene build (BVH) {build:.2} s",
        scene.triangle_count()
    );
}
