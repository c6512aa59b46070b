//! The explicit-yarn reference's own cost: the plain close-up of `surface_vs_explicit` (same
//! cloth, camera and lights, 48×36 px, depth 8) rendered with the faithful tubes (ply and fibre
//! detail) and the smooth tubes, one after the other; prints µs per sample and rays per second
//! (camera-path and shadow rays). The program to run under a profiler:
//!
//! `cargo run --release -p woven-render --example reference_cost -- [faithful|smooth] [spp] [threads]`
//!
//! `valgrind --tool=callgrind target/release/examples/reference_cost faithful 2 1` gives the
//! per-function split (docs/performance.md, "Surface model against explicit yarns").

use std::time::Instant;

use glam::{Affine3A, Vec3};
use woven_core::{Preset, WovenParams};
use woven_core::{WeaveParams, WeavePattern};
use woven_render::*;

const SIZE: f32 = 2.0;

fn scene(fibre_detail: bool) -> Scene {
    let mut p = WovenParams::preset(Preset::CottonPlain, 8.0, 8.0);
    p.weave = WeaveParams::new(WeavePattern::plain(), 8.0, 8.0);
    p.fibre_detail = fibre_detail;
    let cloth = ExplicitYarnCloth::new(&p, &ClothLayout::new(SIZE, SIZE)).expect("cloth");
    let eye = Vec3::new(0.0, -1.0, 1.2);
    let mut b = SceneBuilder::new();
    cloth.add_to(&mut b, Affine3A::IDENTITY);
    b.add_light(Light::Point {
        position: eye + Vec3::new(0.25, 0.0, 0.15),
        intensity: Vec3::splat(2.0),
    });
    b.add_light(Light::Directional {
        to_light: Vec3::new(0.7, 0.4, 0.46),
        irradiance: Vec3::splat(1.5),
        angular_radius_degrees: 0.0,
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.05)));
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 28.0,
    });
    b.build().expect("scene")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which: Vec<bool> = match args.get(1).map(String::as_str) {
        Some("faithful") => vec![true],
        Some("smooth") => vec![false],
        _ => vec![true, false],
    };
    let spp: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(16);
    let threads: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2);
    println!("| tubes | spp | threads | µs/sample | Mrays/s | rays/sample |");
    println!("|---|---:|---:|---:|---:|---:|");
    for fibre in which {
        let sc = scene(fibre);
        let s = RenderSettings {
            width: 48,
            height: 36,
            spp,
            threads: Some(threads),
            ..RenderSettings::default()
        };
        let t0 = Instant::now();
        let out = render(&sc, &s, &RenderControl::default()).expect("render");
        let secs = t0.elapsed().as_secs_f64();
        let samples = (48 * 36 * spp) as f64;
        let rays = (out.stats.rays + out.stats.shadow_rays) as f64;
        println!(
            "| {} | {spp} | {threads} | {:.2} | {:.3} | {:.2} |",
            if fibre { "faithful" } else { "smooth" },
            secs / samples * 1e6,
            rays / secs / 1e6,
            rays / samples
        );
    }
}
