//! Renders the Mitsuba 3 cross-check scenes with woven-render and writes, per scene, the
//! meshes as OBJ, the image as PFM and one JSON line (mean per channel, render seconds).
//!
//! Driven by `scripts/mitsuba_crosscheck.py` (not part of CI):
//! `cargo run --release --example mitsuba_crosscheck -- OUT_DIR [WIDTH SPP THREADS [SCENE]]`
//! (`SCENE`: render only the scene of that name, e.g. for a callgrind profile, `all` for every
//! scene).
//! Depth: `max_depth` here counts scattering bounces; Mitsuba's `max_depth` also counts the
//! camera ray, so the script passes `max_depth + 1` to Mitsuba.

use glam::{Affine3A, Vec3};
use std::io::Write;
use std::time::Instant;
use woven_render::*;

const MAX_DEPTH: u32 = 7;

struct CrossScene {
    name: &'static str,
    meshes: Vec<(String, Mesh, Material)>,
    lights: Vec<Light>,
    env: Option<Vec3>,
    eye: Vec3,
    target: Vec3,
    fov_y: f32,
}

/// User + system CPU time of this process so far (Linux `/proc/self/stat`, 100 ticks/s;
/// NaN elsewhere): on a shared machine the CPU time of a render is steadier than its wall time.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (tick(11) + tick(12)) / 100.0
}

fn write_obj(path: &std::path::Path, mesh: &Mesh) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    for p in &mesh.positions {
        writeln!(f, "v {} {} {}", p.x, p.y, p.z)?;
    }
    if let Some(n) = &mesh.normals {
        for v in n {
            writeln!(f, "vn {} {} {}", v.x, v.y, v.z)?;
        }
    }
    for t in &mesh.indices {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        if mesh.normals.is_some() {
            writeln!(f, "f {a}//{a} {b}//{b} {c}//{c}")?;
        } else {
            writeln!(f, "f {a} {b} {c}")?;
        }
    }
    Ok(())
}

fn write_pfm(path: &std::path::Path, w: u32, h: u32, px: &[[f32; 4]]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(f, "PF\n{w} {h}\n-1.0\n")?;
    // PFM stores the bottom row first.
    for y in (0..h).rev() {
        for x in 0..w {
            let p = px[(y * w + x) as usize];
            for c in &p[..3] {
                f.write_all(&c.to_le_bytes())?;
            }
        }
    }
    Ok(())
}

fn scenes() -> Vec<CrossScene> {
    let quad = || Mesh::rectangle(4.0, 4.0, 1, 1).expect("quad");
    let diffuse = Material::Diffuse {
        reflectance: Vec3::new(0.8, 0.5, 0.2),
        texture: None,
    };
    let top = Vec3::new(0.0, -2.5, 3.5);
    vec![
        CrossScene {
            name: "diffuse_point",
            meshes: vec![("quad".into(), quad(), diffuse.clone())],
            lights: vec![Light::Point {
                position: Vec3::new(0.5, 0.3, 1.5),
                intensity: Vec3::splat(4.0),
            }],
            env: None,
            eye: top,
            target: Vec3::ZERO,
            fov_y: 45.0,
        },
        CrossScene {
            name: "diffuse_env",
            meshes: vec![("quad".into(), quad(), diffuse.clone())],
            lights: vec![],
            env: Some(Vec3::new(1.0, 0.9, 0.8)),
            eye: top,
            target: Vec3::ZERO,
            fov_y: 45.0,
        },
        CrossScene {
            name: "rough_conductor",
            meshes: vec![
                (
                    "sphere".into(),
                    Mesh::sphere(1.0, 64, 32).expect("sphere"),
                    Material::Conductor {
                        eta: Vec3::new(0.143, 0.374, 1.442),
                        k: Vec3::new(3.983, 2.385, 1.603),
                        roughness: 0.3,
                    },
                ),
                (
                    "floor".into(),
                    Mesh::rectangle(8.0, 8.0, 1, 1).expect("floor"),
                    diffuse.clone(),
                ),
            ],
            lights: vec![Light::Point {
                position: Vec3::new(2.0, -2.0, 4.0),
                intensity: Vec3::splat(20.0),
            }],
            env: Some(Vec3::splat(0.3)),
            eye: Vec3::new(0.0, -5.0, 2.5),
            target: Vec3::new(0.0, 0.0, 0.6),
            fov_y: 40.0,
        },
        CrossScene {
            name: "mesh_200k",
            meshes: vec![
                (
                    "sphere".into(),
                    Mesh::sphere(1.0, 317, 317).expect("sphere"),
                    Material::Diffuse {
                        reflectance: Vec3::splat(0.7),
                        texture: None,
                    },
                ),
                (
                    "floor".into(),
                    Mesh::rectangle(8.0, 8.0, 1, 1).expect("floor"),
                    diffuse,
                ),
            ],
            lights: vec![Light::Point {
                position: Vec3::new(2.0, -2.0, 4.0),
                intensity: Vec3::splat(20.0),
            }],
            env: Some(Vec3::splat(0.3)),
            eye: Vec3::new(0.0, -5.0, 2.5),
            target: Vec3::new(0.0, 0.0, 0.6),
            fov_y: 40.0,
        },
        // The woven close-up of `benches/render.rs::woven_render` (plain 2×2, default look):
        // rendered only when named (`SCENE` = `woven_closeup`), for callgrind profiles; Mitsuba
        // has no such material, so the script never asks for it.
        CrossScene {
            name: WOVEN_CLOSEUP,
            meshes: vec![(
                "cloth".into(),
                Mesh::rectangle(1.0, 1.0, 1, 1).expect("cloth"),
                woven_plain(),
            )],
            lights: vec![Light::Point {
                position: Vec3::new(0.6, -0.4, 0.8),
                intensity: Vec3::splat(1.0),
            }],
            env: Some(Vec3::splat(0.1)),
            eye: Vec3::new(0.0, -0.35, 0.35),
            target: Vec3::ZERO,
            fov_y: 30.0,
        },
    ]
}

/// Name of the profiling-only woven scene.
const WOVEN_CLOSEUP: &str = "woven_closeup";

/// The woven material of the close-up: plain weave, 8 × 8 tiles on the unit cloth.
fn woven_plain() -> Material {
    use woven_core::WeavePattern;
    use woven_core::{WovenMaterial, WovenParams};
    let pattern = WeavePattern::plain();
    let tiles = 16.0 / pattern.width() as f32;
    Material::Woven(std::sync::Arc::new(
        WovenMaterial::new(WovenParams::new(pattern, tiles, tiles)).expect("woven material"),
    ))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("crosscheck"));
    let width: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(512);
    let spp: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(64);
    let threads: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(2);
    let only = args.get(5).cloned().filter(|n| n != "all");
    std::fs::create_dir_all(&out).expect("create output dir");
    for s in scenes() {
        if only.as_deref().is_some_and(|n| n != s.name)
            || (only.is_none() && s.name == WOVEN_CLOSEUP)
        {
            continue;
        }
        let mut b = SceneBuilder::new();
        for (name, mesh, material) in &s.meshes {
            write_obj(&out.join(format!("{}_{name}.obj", s.name)), mesh).expect("write obj");
            let m = b.add_mesh(mesh.clone());
            let mat = b.add_material(material.clone());
            b.add_instance(m, mat, Affine3A::IDENTITY);
        }
        for l in &s.lights {
            b.add_light(*l);
        }
        if let Some(e) = s.env {
            b.set_environment(Environment::Constant(e));
        }
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: s.eye,
                target: s.target,
                up: Vec3::Z,
            },
            fov_y_degrees: s.fov_y,
        });
        let scene = b.build().expect("scene");
        let settings = RenderSettings {
            width,
            height: width,
            spp,
            max_depth: MAX_DEPTH,
            threads: Some(threads),
            filter: Filter::Box { radius: 0.5 },
            ..RenderSettings::default()
        };
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let r = render(&scene, &settings, &RenderControl::default()).expect("render");
        let secs = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let n = r.film.beauty.len() as f64;
        let mut mean = [0.0f64; 3];
        for p in &r.film.beauty {
            for c in 0..3 {
                mean[c] += p[c] as f64 / n;
            }
        }
        write_pfm(
            &out.join(format!("{}_woven.pfm", s.name)),
            width,
            width,
            &r.film.beauty,
        )
        .expect("write pfm");
        let (e, t) = (s.eye, s.target);
        let lights: Vec<String> = s
            .lights
            .iter()
            .map(|l| match l {
                Light::Point {
                    position: p,
                    intensity: i,
                } => {
                    format!("[{},{},{},{},{},{}]", p.x, p.y, p.z, i.x, i.y, i.z)
                }
                _ => "null".into(),
            })
            .collect();
        let env = s
            .env
            .map_or("null".into(), |e| format!("[{},{},{}]", e.x, e.y, e.z));
        let meshes: Vec<String> = s
            .meshes
            .iter()
            .map(|(name, _, m)| {
                let mat = match m {
                    Material::Diffuse { reflectance: r, .. } => {
                        format!("{{\"type\":\"diffuse\",\"rgb\":[{},{},{}]}}", r.x, r.y, r.z)
                    }
                    Material::Conductor { eta, k, roughness } => format!(
                        "{{\"type\":\"conductor\",\"eta\":[{},{},{}],\"k\":[{},{},{}],\"alpha\":{}}}",
                        eta.x, eta.y, eta.z, k.x, k.y, k.z, roughness
                    ),
                    _ => "null".into(),
                };
                format!("{{\"obj\":\"{}_{name}.obj\",\"material\":{mat}}}", s.name)
            })
            .collect();
        println!(
            "{{\"name\":\"{}\",\"seconds\":{secs},\"cpu_seconds\":{cpu},\"mean\":[{},{},{}],\"width\":{width},\"spp\":{spp},\"max_depth\":{MAX_DEPTH},\"eye\":[{},{},{}],\"target\":[{},{},{}],\"fov_y\":{},\"lights\":[{}],\"env\":{env},\"meshes\":[{}],\"triangles\":{},\"rays\":{}}}",
            s.name,
            mean[0],
            mean[1],
            mean[2],
            e.x,
            e.y,
            e.z,
            t.x,
            t.y,
            t.z,
            s.fov_y,
            lights.join(","),
            meshes.join(","),
            scene.triangle_count(),
            r.stats.rays + r.stats.shadow_rays,
        );
    }
}
