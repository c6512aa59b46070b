//! Ray-query benchmark of woven-render's acceleration structure: closest hits
//! (`Scene::hit_distance`: traversal and triangle test only, no hit reconstruction) and shadow
//! rays (`Scene::occluded`, any hit), in rays/s, on
//!
//! - `sphere200k`: a 200,000-triangle UV sphere on a ground quad (the Mitsuba cross-check's
//!   mesh scene): camera rays, then diffuse-like bounce rays from the hits (random hemisphere
//!   directions, many escaping) and shadow rays from the hits to a point light;
//! - `quad`: one 2-triangle quad, the same three ray kinds.
//!
//! The scene build time is printed to stderr.
//!
//! `cargo bench --bench accel -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Affine3A, Vec3};
use woven_render::*;

const EYE: Vec3 = Vec3::new(0.0, -4.0, 2.0);
const TARGET: Vec3 = Vec3::new(0.0, 0.0, 0.8);
const LIGHT: Vec3 = Vec3::new(2.0, -3.0, 4.0);

fn scene(sphere: bool) -> Scene {
    let mut b = SceneBuilder::new();
    let white = b.add_material(Material::Diffuse {
        reflectance: Vec3::splat(0.7),
        texture: None,
    });
    if sphere {
        let s = b.add_mesh(Mesh::sphere(1.0, 400, 250).unwrap());
        b.add_instance(
            s,
            white,
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0)),
        );
        let ground = b.add_mesh(Mesh::rectangle(20.0, 20.0, 1, 1).unwrap());
        b.add_instance(ground, white, Affine3A::IDENTITY);
    } else {
        let quad = b.add_mesh(Mesh::rectangle(3.0, 3.0, 1, 1).unwrap());
        b.add_instance(quad, white, Affine3A::IDENTITY);
    }
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: EYE,
            target: TARGET,
            up: Vec3::Z,
        },
        fov_y_degrees: 60.0,
    });
    b.build().unwrap()
}

/// A uniform direction from `s` (fixed seed: every run sees the same rays).
fn sphere_dir(s: &mut Sampler) -> Vec3 {
    let z = 1.0 - 2.0 * s.next_1d();
    let phi = std::f32::consts::TAU * s.next_1d();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Camera rays of an `n × n` 60° pinhole camera, bounce rays (`(origin, direction)`) and
/// shadow rays (`(origin, direction, tmax)`) from their hits in `s`.
#[allow(clippy::type_complexity)]
fn rays(s: &Scene, n: u32) -> (Vec<(Vec3, Vec3)>, Vec<(Vec3, Vec3)>, Vec<(Vec3, Vec3, f32)>) {
    let fwd = (TARGET - EYE).normalize();
    let right = fwd.cross(Vec3::Z).normalize();
    let up = right.cross(fwd);
    let t = (30.0f32).to_radians().tan();
    let mut camera = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let sx = (2.0 * (x as f32 + 0.5) / n as f32 - 1.0) * t;
            let sy = (1.0 - 2.0 * (y as f32 + 0.5) / n as f32) * t;
            camera.push((EYE, (fwd + right * sx + up * sy).normalize()));
        }
    }
    let mut rng = Sampler::new(0x9e37_79b9_7f4a_7c15, 0, 0, 0);
    let (mut bounce, mut shadow) = (Vec::new(), Vec::new());
    for &(o, d) in &camera {
        let Some(h) = s.closest_hit(o, d) else {
            continue;
        };
        let n = h.geometric_normal;
        let n = if n.dot(d) > 0.0 { -n } else { n };
        let p = h.position + n * 1e-4;
        let w = sphere_dir(&mut rng);
        bounce.push((p, if w.dot(n) < 0.0 { -w } else { w }));
        let l = LIGHT - p;
        let dist = l.length();
        shadow.push((p, l / dist, dist * 0.9999));
    }
    (camera, bounce, shadow)
}

fn accel(c: &mut Criterion) {
    for (scene_name, sphere) in [("sphere200k", true), ("quad", false)] {
        let t0 = std::time::Instant::now();
        let s = scene(sphere);
        eprintln!(
            "{scene_name}: {} triangles, build {:?}",
            s.triangle_count(),
            t0.elapsed()
        );
        let (camera, bounce, shadow) = rays(&s, 128);
        let mut g = c.benchmark_group(format!("accel_{scene_name}"));
        for (kind_name, set) in [("camera", &camera), ("bounce", &bounce)] {
            g.throughput(Throughput::Elements(set.len() as u64));
            g.bench_function(kind_name, |b| {
                b.iter(|| {
                    let mut hits = 0u32;
                    for &(o, d) in set.iter() {
                        hits += s.hit_distance(o, d, f32::INFINITY).is_some() as u32;
                    }
                    black_box(hits)
                })
            });
        }
        g.throughput(Throughput::Elements(shadow.len() as u64));
        g.bench_function("shadow", |b| {
            b.iter(|| {
                let mut occluded = 0u32;
                for &(o, d, t) in &shadow {
                    occluded += s.occluded(o, d, t) as u32;
                }
                black_box(occluded)
            })
        });
        g.finish();
    }
}

criterion_group!(benches, accel);
criterion_main!(benches);
