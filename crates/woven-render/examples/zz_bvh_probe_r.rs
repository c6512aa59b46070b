//! Temporary probe (helper R): CWBVH vs BVH2 ray throughput, coherent and incoherent rays.
use glam::{Affine3A, Vec3};
use std::time::Instant;
use woven_render::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    for (name, seg) in [("sphere4k", (64u32, 32u32)), ("sphere200k", (317, 317))] {
        for kind in [BvhKind::CwBvh, BvhKind::Bvh2] {
            let mut b = SceneBuilder::new();
            let m = b.add_mesh(Mesh::sphere(1.0, seg.0, seg.1).unwrap());
            let f = b.add_mesh(Mesh::rectangle(8.0, 8.0, 1, 1).unwrap());
            let mat = b.add_material(Material::Diffuse { reflectance: Vec3::splat(0.5), texture: None });
            b.add_instance(m, mat, Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0)));
            b.add_instance(f, mat, Affine3A::IDENTITY);
            b.set_camera(Camera::Perspective { look_at: LookAt { eye: Vec3::new(0.0, -5.0, 2.5), target: Vec3::new(0.0, 0.0, 0.6), up: Vec3::Z }, fov_y_degrees: 40.0 });
            b.set_bvh(kind);
            let scene = b.build().unwrap();
            // Rays: coherent (camera-like fan) and incoherent (from points near the sphere, random dirs).
            let mut state = 0x1234_5678_9abc_def0u64;
            let mut rnd = || { state ^= state << 13; state ^= state >> 7; state ^= state << 17; (state >> 40) as f32 / (1u64 << 24) as f32 };
            let eye = Vec3::new(0.0, -5.0, 2.5);
            let side = (n as f32).sqrt() as usize;
            let coh: Vec<(Vec3, Vec3)> = (0..side * side).map(|k| {
                let (i, j) = (k % side, k / side);
                let x = (i as f32 / side as f32 - 0.5) * 0.75; let y = (j as f32 / side as f32 - 0.5) * 0.75;
                (eye, (Vec3::new(0.0, 1.0, -0.38) + Vec3::X * x + Vec3::Z * y).normalize())
            }).collect();
            let inc: Vec<(Vec3, Vec3)> = (0..n).map(|_| {
                let p = Vec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0).normalize_or(Vec3::Z) * 1.01 + Vec3::Z;
                let d = Vec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0).normalize_or(Vec3::Z);
                (p, d)
            }).collect();
            for (rname, rays) in [("coherent", &coh), ("incoherent", &inc)] {
                let mut best_c = f64::INFINITY; let mut best_o = f64::INFINITY; let mut hits = 0usize;
                for _ in 0..reps {
                    let t0 = Instant::now();
                    hits = rays.iter().filter(|(o, d)| scene.hit_distance(*o, *d, f32::INFINITY).is_some()).count();
                    best_c = best_c.min(t0.elapsed().as_secs_f64());
                    let t0 = Instant::now();
                    let occ = rays.iter().filter(|(o, d)| scene.occluded(*o, *d, 3.0)).count();
                    std::hint::black_box(occ);
                    best_o = best_o.min(t0.elapsed().as_secs_f64());
                }
                println!("{name:11} {kind:?}: {rname:10} closest {:6.1} ns/ray  occluded(t<3) {:6.1} ns/ray  (hits {hits}/{})", best_c * 1e9 / rays.len() as f64, best_o * 1e9 / rays.len() as f64, rays.len());
            }
        }
    }
}
