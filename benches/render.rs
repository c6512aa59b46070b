//! Criterion benchmarks of woven-render: closest-hit and shadow rays on a 200k-triangle mesh
//! (UV sphere 317×317 + ground), in rays/s, a whole single-threaded render of a diffuse scene,
//! and the Mitsuba cross-check scenes, in samples/s.
//!
//! `cargo bench --bench render -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Affine3A, Vec3};
use woven_render::*;

fn scene() -> Scene {
    let mut b = SceneBuilder::new();
    let sphere = b.add_mesh(Mesh::sphere(1.0, 317, 317).unwrap());
    let ground = b.add_mesh(Mesh::rectangle(20.0, 20.0, 1, 1).unwrap());
    let white = b.add_material(Material::Diffuse {
        reflectance: Vec3::splat(0.7),
        texture: None,
    });
    b.add_instance(
        sphere,
        white,
        Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0)),
    );
    b.add_instance(ground, white, Affine3A::IDENTITY);
    b.add_light(Light::Point {
        position: Vec3::new(2.0, -3.0, 4.0),
        intensity: Vec3::splat(30.0),
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.2)));
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -4.0, 2.0),
            target: Vec3::new(0.0, 0.0, 0.8),
            up: Vec3::Z,
        },
        fov_y_degrees: 60.0,
    });
    b.build().unwrap()
}

/// Primary rays of a `n × n` 60° pinhole camera.
fn primary_rays(n: u32) -> Vec<(Vec3, Vec3)> {
    let eye = Vec3::new(0.0, -4.0, 2.0);
    let fwd = (Vec3::new(0.0, 0.0, 0.8) - eye).normalize();
    let right = fwd.cross(Vec3::Z).normalize();
    let up = right.cross(fwd);
    let t = (30f32).to_radians().tan();
    let mut v = Vec::with_capacity((n * n) as usize);
    for y in 0..n {
        for x in 0..n {
            let sx = (2.0 * (x as f32 + 0.5) / n as f32 - 1.0) * t;
            let sy = (1.0 - 2.0 * (y as f32 + 0.5) / n as f32) * t;
            v.push((eye, (fwd + right * sx + up * sy).normalize()));
        }
    }
    v
}

fn rays(c: &mut Criterion) {
    let rays = primary_rays(256);
    let t0 = std::time::Instant::now();
    let s = scene();
    eprintln!(
        "{} triangles, scene build (BVH included) {:?}",
        s.triangle_count(),
        t0.elapsed()
    );
    let light = Vec3::new(2.0, -3.0, 4.0);
    let shadow: Vec<(Vec3, Vec3, f32)> = rays
        .iter()
        .filter_map(|&(o, d)| {
            let t = s.hit_distance(o, d, f32::INFINITY)?;
            let p = o + d * t * (1.0 - 1e-4);
            let l = light - p;
            let dist = l.length();
            Some((p, l / dist, dist * 0.9999))
        })
        .collect();
    let mut g = c.benchmark_group("rays");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function("closest_hit", |b| {
        b.iter(|| {
            let mut hits = 0u32;
            for &(o, d) in &rays {
                hits += s.hit_distance(o, d, f32::INFINITY).is_some() as u32;
            }
            black_box(hits)
        })
    });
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

fn whole_render(c: &mut Criterion) {
    let s = scene();
    let settings = RenderSettings {
        width: 64,
        height: 64,
        spp: 4,
        max_depth: 4,
        threads: Some(1),
        ..RenderSettings::default()
    };
    let mut g = c.benchmark_group("render_diffuse");
    g.throughput(Throughput::Elements(64 * 64 * 4));
    g.sample_size(10);
    g.bench_function("64x64x4spp_1thread", |b| {
        b.iter(|| black_box(render(&s, &settings, &RenderControl::default()).unwrap()))
    });
    g.finish();
}

/// The Mitsuba cross-check scenes (`examples/mitsuba_crosscheck.rs`: diffuse quad with a
/// point light, and the rough gold sphere and the 200k-triangle sphere on a floor under a
/// point light and a constant environment; path depth 7, box filter), 96 × 96 × 4 spp on one
/// thread.
fn mitsuba_scenes(c: &mut Criterion) {
    let diffuse = Material::Diffuse {
        reflectance: Vec3::new(0.8, 0.5, 0.2),
        texture: None,
    };
    let build = |meshes: Vec<(Mesh, Material)>,
                 env: Option<Vec3>,
                 light: Light,
                 eye: Vec3,
                 target: Vec3,
                 fov: f32| {
        let mut b = SceneBuilder::new();
        for (mesh, material) in meshes {
            let m = b.add_mesh(mesh);
            let mat = b.add_material(material);
            b.add_instance(m, mat, Affine3A::IDENTITY);
        }
        b.add_light(light);
        if let Some(e) = env {
            b.set_environment(Environment::Constant(e));
        }
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye,
                target,
                up: Vec3::Z,
            },
            fov_y_degrees: fov,
        });
        b.build().unwrap()
    };
    let sphere_scene = |sphere: Mesh, material: Material| {
        build(
            vec![
                (sphere, material),
                (Mesh::rectangle(8.0, 8.0, 1, 1).unwrap(), diffuse.clone()),
            ],
            Some(Vec3::splat(0.3)),
            Light::Point {
                position: Vec3::new(2.0, -2.0, 4.0),
                intensity: Vec3::splat(20.0),
            },
            Vec3::new(0.0, -5.0, 2.5),
            Vec3::new(0.0, 0.0, 0.6),
            40.0,
        )
    };
    let gold = Material::Conductor {
        eta: Vec3::new(0.143, 0.374, 1.442),
        k: Vec3::new(3.983, 2.385, 1.603),
        roughness: 0.3,
    };
    let white = Material::Diffuse {
        reflectance: Vec3::splat(0.7),
        texture: None,
    };
    let mut scenes = vec![(
        "diffuse_point".to_string(),
        build(
            vec![(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap(), diffuse.clone())],
            None,
            Light::Point {
                position: Vec3::new(0.5, 0.3, 1.5),
                intensity: Vec3::splat(4.0),
            },
            Vec3::new(0.0, -2.5, 3.5),
            Vec3::ZERO,
            45.0,
        ),
    )];
    scenes.push((
        "rough_conductor".to_string(),
        sphere_scene(Mesh::sphere(1.0, 64, 32).unwrap(), gold),
    ));
    scenes.push((
        "mesh_200k".to_string(),
        sphere_scene(Mesh::sphere(1.0, 317, 317).unwrap(), white),
    ));
    let settings = RenderSettings {
        width: 96,
        height: 96,
        spp: 4,
        max_depth: 7,
        threads: Some(1),
        filter: Filter::Box { radius: 0.5 },
        ..RenderSettings::default()
    };
    let mut g = c.benchmark_group("render_mitsuba_scenes");
    g.throughput(Throughput::Elements(96 * 96 * 4));
    g.sample_size(10);
    for (name, s) in &scenes {
        g.bench_function(name.as_str(), |b| {
            b.iter(|| black_box(render(s, &settings, &RenderControl::default()).unwrap()))
        });
    }
    g.finish();
}

/// The woven close-ups' lights and camera (shared by the surface/Lambert/explicit benches).
fn closeup_finish(mut b: SceneBuilder) -> Scene {
    b.add_light(Light::Point {
        position: Vec3::new(0.6, -0.4, 0.8),
        intensity: Vec3::splat(1.0),
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.1)));
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -0.35, 0.35),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 30.0,
    });
    b.build().unwrap()
}

/// The woven close-up of the model's default look (parallax and shadowing on) and the same
/// scene with a Lambertian cloth: the per-sample cost ratio of the woven material (issue goal:
/// at most 1.5x). Plus the same woven scene with 1024² and 16384² random patterns (cost must
/// not depend on the pattern size).
fn woven_render(c: &mut Criterion) {
    use std::sync::Arc;
    use woven_core::WeavePattern;
    use woven_core::{WovenMaterial, WovenParams};
    let closeup = |cloth: Material| {
        let mut b = SceneBuilder::new();
        let quad = b.add_mesh(Mesh::rectangle(1.0, 1.0, 1, 1).unwrap());
        let m = b.add_material(cloth);
        b.add_instance(quad, m, glam::Affine3A::IDENTITY);
        closeup_finish(b)
    };
    let woven = |pattern: WeavePattern| {
        let tiles = 16.0 / pattern.width() as f32;
        Material::Woven(Arc::new(
            WovenMaterial::new(WovenParams::new(pattern, tiles, tiles)).unwrap(),
        ))
    };
    let random = |n: usize| {
        WeavePattern::from_fn(n, n, |i, j| {
            let mut x = (i as u64) << 32 ^ j as u64 ^ 0x2545F4914F6CDD1D;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D049BB133111EB);
            (x ^ (x >> 31)) & 1 == 1
        })
        .unwrap()
    };
    let scenes = [
        (
            "lambert_cloth",
            closeup(Material::Diffuse {
                reflectance: Vec3::splat(0.5),
                texture: None,
            }),
        ),
        ("woven_plain_2x2", closeup(woven(WeavePattern::plain()))),
        ("woven_random_1024", closeup(woven(random(1024)))),
        ("woven_random_16384", closeup(woven(random(16384)))),
    ];
    let settings = RenderSettings {
        width: 64,
        height: 64,
        spp: 4,
        max_depth: 4,
        threads: Some(1),
        ..RenderSettings::default()
    };
    let mut g = c.benchmark_group("render_woven_closeup");
    g.throughput(Throughput::Elements(64 * 64 * 4));
    g.sample_size(10);
    for (name, s) in &scenes {
        g.bench_function(*name, |b| {
            b.iter(|| black_box(render(s, &settings, &RenderControl::default()).unwrap()))
        });
    }
    g.finish();
}

/// The same plain close-up (1 × 1 cloth, 8 × 8 plain tiles, default appearance) rendered with
/// the surface model on a quad and as explicit tubes ([`ExplicitYarnCloth`], 16 vertices per
/// ring, 8 rings per cell) on the same footprint, single-threaded: samples/s of each, so the
/// speed ratio comes from one process and one machine state. Also prints Mrays/s per mode.
fn explicit_vs_surface(c: &mut Criterion) {
    use std::sync::Arc;
    use woven_core::WeavePattern;
    use woven_core::{WovenMaterial, WovenParams};
    let params = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
    let surface = {
        let mut b = SceneBuilder::new();
        let quad = b.add_mesh(Mesh::rectangle(1.0, 1.0, 1, 1).unwrap());
        let m = b.add_material(Material::Woven(Arc::new(
            WovenMaterial::new(params.clone()).unwrap(),
        )));
        b.add_instance(quad, m, Affine3A::IDENTITY);
        closeup_finish(b)
    };
    let explicit = {
        let cloth = ExplicitYarnCloth::new(&params, &ClothLayout::new(1.0, 1.0)).unwrap();
        let mut b = SceneBuilder::new();
        cloth.add_to(&mut b, Affine3A::IDENTITY);
        closeup_finish(b)
    };
    let settings = RenderSettings {
        width: 64,
        height: 64,
        spp: 4,
        max_depth: 8,
        threads: Some(1),
        ..RenderSettings::default()
    };
    for (name, s) in [("surface", &surface), ("explicit", &explicit)] {
        let out = render(s, &settings, &RenderControl::default()).unwrap();
        let secs = out.stats.time.as_secs_f64();
        eprintln!(
            "{name}: {} triangles, {:.0} samples/s, {:.3} Mrays/s ({} rays + {} shadow rays)",
            s.triangle_count(),
            (64 * 64 * 4) as f64 / secs,
            (out.stats.rays + out.stats.shadow_rays) as f64 / secs / 1e6,
            out.stats.rays,
            out.stats.shadow_rays
        );
    }
    let mut g = c.benchmark_group("render_explicit_vs_surface");
    g.throughput(Throughput::Elements(64 * 64 * 4));
    g.sample_size(10);
    for (name, s) in [("surface_plain", &surface), ("explicit_plain", &explicit)] {
        g.bench_function(name, |b| {
            b.iter(|| black_box(render(s, &settings, &RenderControl::default()).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    rays,
    whole_render,
    mitsuba_scenes,
    woven_render,
    explicit_vs_surface
);
criterion_main!(benches);
