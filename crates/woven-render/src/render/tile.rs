//! One rendering task: every pixel sample of a rectangle of pixels.

use glam::{Vec2, Vec3};

use super::settings::RenderSettings;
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

/// What a task returns: the tile's sums per pixel (beauty RGBA, then the AOV channels).
pub(crate) struct TileResult {
    pub tile: Tile,
    pub beauty: Vec<[f64; 4]>,
    pub aov: Vec<f64>,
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
    let mut beauty = vec![[0.0f64; 4]; n];
    let mut aov = vec![0.0f64; n * aov_ch];
    let mut counters = Counters::default();
    let mut non_finite = 0u64;
    let aspect = s.width as f32 / s.height as f32;
    let camera = scene.camera.prepare(&scene.basis, aspect);
    for j in 0..t.h {
        for i in 0..t.w {
            let (x, y) = (t.x0 + i, t.y0 + j);
            let lk = (j * t.w + i) as usize;
            // The pixel's sums, kept in registers over its samples and stored once (the same
            // additions in the same order as accumulating in place).
            let mut acc = beauty[lk];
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
                acc[0] += l.x as f64;
                acc[1] += l.y as f64;
                acc[2] += l.z as f64;
                acc[3] += if primary.hit { 1.0 } else { 0.0 };
                if !AOV {
                    continue;
                }
                let mut c = lk * aov_ch;
                for a in &s.aovs {
                    let v = primary.aov(*a);
                    for &vv in v.iter().take(a.channels()) {
                        aov[c] += if vv.is_finite() { vv as f64 } else { 0.0 };
                        c += 1;
                    }
                }
            }
            beauty[lk] = acc;
        }
    }
    TileResult {
        tile: t,
        beauty,
        aov,
        counters,
        non_finite,
    }
}
