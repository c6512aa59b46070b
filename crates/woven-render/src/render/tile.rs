//! One rendering task: every pixel sample of a rectangle of pixels.

use glam::{Vec2, Vec3};

use super::settings::RenderSettings;
use crate::film::ExactSum;
use crate::integrator::{Counters, PathOptions, Primary, li};
use crate::sampler::Sampler;
use crate::scene::Scene;

/// A rectangle of pixels rendered by one task.
#[derive(Clone, Copy)]
pub(crate) struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
}

/// What a task returns: the tile's exact sums per pixel (beauty RGB, then the AOV channels)
/// and its hit counts (the alpha sums).
pub(crate) struct TileResult {
    pub tile: Tile,
    pub sums: Vec<ExactSum>,
    pub hits: Vec<u32>,
    pub counters: Counters,
    pub non_finite: u64,
}

/// Renders the samples `from..to` of every pixel of `t`. `AOV`: whether any AOV is recorded
/// (without, the path loop keeps only the alpha of its primary-hit record).
pub(crate) fn render_tile<const AOV: bool>(
    scene: &Scene,
    s: &RenderSettings,
    opts: &PathOptions,
    t: Tile,
    from: u32,
    to: u32,
    aov_ch: usize,
) -> TileResult {
    let n = (t.w * t.h) as usize;
    let ch = 3 + aov_ch;
    let mut sums = vec![ExactSum::ZERO; n * ch];
    let mut hits = vec![0u32; n];
    let mut counters = Counters::default();
    let mut non_finite = 0u64;
    let aspect = s.width as f32 / s.height as f32;
    let camera = scene.camera.prepare(&scene.basis, aspect);
    for j in 0..t.h {
        for i in 0..t.w {
            let (x, y) = (t.x0 + i, t.y0 + j);
            let lk = (j * t.w + i) as usize;
            // The pixel's beauty sums, kept on the stack over its samples and stored once.
            let mut acc = [ExactSum::ZERO; 3];
            let mut hit = 0u32;
            for si in from..to {
                let mut sampler = Sampler::new(s.seed, x, y, si);
                let off = s.filter.sample(sampler.next_2d());
                let film = Vec2::new(
                    (x as f32 + 0.5 + off.x) / s.width as f32,
                    (y as f32 + 0.5 + off.y) / s.height as f32,
                );
                // A pinhole or orthographic camera ignores the lens sample: skip its two numbers.
                let u_lens = if camera.uses_lens() {
                    sampler.next_2d()
                } else {
                    sampler.skip::<2>();
                    Vec2::ZERO
                };
                let (o, d) = camera.generate_ray(film, u_lens);
                let mut primary = Primary::default();
                let mut l = li::<AOV>(scene, o, d, &mut sampler, opts, &mut counters, &mut primary);
                if !l.is_finite() {
                    non_finite += 1;
                    l = Vec3::ZERO;
                }
                acc[0].add_f32(l.x);
                acc[1].add_f32(l.y);
                acc[2].add_f32(l.z);
                hit += primary.hit as u32;
                if !AOV {
                    continue;
                }
                let mut c = lk * ch + 3;
                for a in &s.aovs {
                    let v = primary.aov(*a);
                    for &vv in v.iter().take(a.channels()) {
                        if vv.is_finite() {
                            sums[c].add_f32(vv);
                        }
                        c += 1;
                    }
                }
            }
            sums[lk * ch..lk * ch + 3].copy_from_slice(&acc);
            hits[lk] = hit;
        }
    }
    TileResult {
        tile: t,
        sums,
        hits,
        counters,
        non_finite,
    }
}
