//! Rendering entry point: progressive passes of tiles over a rayon pool, a time budget, a
//! cancel flag and a progress callback.
//!
//! Determinism: every pixel sample `i` of pixel `(x, y)` uses its own [`Sampler`] seeded by
//! `(seed, x, y, i)`, the filter is importance-sampled (each pixel owns its samples), and each
//! pixel accumulates its samples in index order, so the image is bit-identical for any thread
//! count and tile size.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::error::RenderError;
use crate::film::{Aov, AovImage, Film, Filter};
use crate::integrator::{Counters, PathOptions, Primary, li};
use crate::sampler::Sampler;
use crate::scene::Scene;

/// Largest accepted image side.
pub const MAX_IMAGE_SIDE: u32 = 1 << 15;
/// Largest accepted pixel count (8192²; the accumulators take 32 bytes per pixel plus 8 per
/// AOV channel).
pub const MAX_PIXELS: u64 = 1 << 26;

/// What to render and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels (1 ..= 32768).
    pub width: u32,
    /// Image height in pixels (1 ..= 32768).
    pub height: u32,
    /// Samples per pixel (≥ 1).
    pub spp: u32,
    /// Maximum number of scattering bounces (0: only emitters seen directly).
    pub max_depth: u32,
    /// Seed of all random streams.
    pub seed: u64,
    /// Pixel filter.
    pub filter: Filter,
    /// Number of render threads (`None`: rayon's global pool).
    pub threads: Option<usize>,
    /// Stop starting new tiles after this long (the image keeps what was done).
    pub time_budget: Option<Duration>,
    /// AOVs to record beside the beauty image.
    pub aovs: Vec<Aov>,
    /// Tile side in pixels (1 ..= 4096); does not change the image.
    pub tile_size: u32,
    /// Maximum null events (ray passes through a null surface) per path and per shadow ray.
    pub max_null_events: u32,
    /// Bounce count from which Russian roulette may end paths.
    pub russian_roulette_depth: u32,
    /// Direct-lighting strategy (MIS by default; BSDF-only is a reference for tests).
    pub strategy: Strategy,
}

/// How direct light is estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Strategy {
    /// Next-event estimation and BSDF sampling combined by the power heuristic.
    #[default]
    Mis,
    /// BSDF sampling only (no shadow rays; delta lights contribute nothing): an unbiased
    /// reference for scenes without delta lights.
    BsdfOnly,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 640,
            height: 480,
            spp: 16,
            max_depth: 8,
            seed: 0,
            filter: Filter::default(),
            threads: None,
            time_budget: None,
            aovs: Vec::new(),
            tile_size: 32,
            max_null_events: 64,
            russian_roulette_depth: 3,
            strategy: Strategy::Mis,
        }
    }
}

/// Progress report (called from worker threads after each tile).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Index of the current pass (0-based).
    pub pass: u32,
    /// Samples per pixel completed by all earlier passes.
    pub samples_per_pixel_done: u32,
    /// Samples per pixel the current pass will have completed.
    pub samples_per_pixel_pass_end: u32,
    /// Samples per pixel requested.
    pub samples_per_pixel_target: u32,
    /// Tiles finished in the current pass.
    pub tiles_done: usize,
    /// Tiles per pass.
    pub tiles_total: usize,
    /// Time since the render started.
    pub elapsed: Duration,
}

/// Cancellation and progress reporting.
#[derive(Clone, Copy, Default)]
pub struct RenderControl<'a> {
    /// When set to `true`, no new tile starts; the image keeps what was done.
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each finished tile.
    pub progress: Option<&'a (dyn Fn(Progress) + Sync)>,
}

impl std::fmt::Debug for RenderControl<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderControl")
            .field("cancel", &self.cancel)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

/// Counters of a finished render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Closest-hit rays traced (camera and bounce rays, and shadow-walk segments are not
    /// included here).
    pub rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Samples whose radiance was NaN or infinite (recorded as black and counted).
    pub non_finite_dropped: u64,
    /// Wall time of the render.
    pub time: Duration,
    /// Passes fully completed.
    pub passes: u32,
    /// True when the cancel flag or the time budget stopped the render early.
    pub stopped_early: bool,
}

/// The result of [`render`].
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOutput {
    /// Beauty RGBA and AOVs.
    pub film: Film,
    /// Samples every pixel has (the minimum over pixels).
    pub samples_per_pixel_reached: u32,
    /// Counters.
    pub stats: RenderStats,
}

impl RenderSettings {
    fn validate(&self) -> Result<(), RenderError> {
        let bad = |what, reason| Err(RenderError::BadSettings { what, reason });
        if self.width == 0 || self.width > MAX_IMAGE_SIDE {
            return bad("width", "must be in 1..=32768");
        }
        if self.height == 0 || self.height > MAX_IMAGE_SIDE {
            return bad("height", "must be in 1..=32768");
        }
        if self.width as u64 * self.height as u64 > MAX_PIXELS {
            return bad("width × height", "must be at most 2^26 pixels");
        }
        if self.spp == 0 {
            return bad("spp", "must be >= 1");
        }
        if self.tile_size == 0 || self.tile_size > 4096 {
            return bad("tile_size", "must be in 1..=4096");
        }
        if !self.filter.validate() {
            return bad("filter", "radius / sigma must be finite and in (0, 64]");
        }
        if self.threads == Some(0) {
            return bad("threads", "must be >= 1");
        }
        let mut seen = Vec::new();
        for a in &self.aovs {
            if seen.contains(a) {
                return bad("aovs", "an AOV is listed twice");
            }
            seen.push(*a);
        }
        Ok(())
    }
}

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

/// Renders `scene`. Errors only on invalid settings or a failed thread pool; cancellation and
/// the time budget end the render early with what was done.
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    control: &RenderControl<'_>,
) -> Result<RenderOutput, RenderError> {
    settings.validate()?;
    match settings.threads {
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| RenderError::ThreadPool(e.to_string()))?;
            Ok(pool.install(|| render_inner(scene, settings, control)))
        }
        None => Ok(render_inner(scene, settings, control)),
    }
}

fn render_inner(scene: &Scene, s: &RenderSettings, control: &RenderControl<'_>) -> RenderOutput {
    let start = Instant::now();
    let (w, h) = (s.width, s.height);
    let npix = w as usize * h as usize;
    let aov_ch: usize = s.aovs.iter().map(|a| a.channels()).sum();
    let mut beauty = vec![[0.0f64; 4]; npix];
    let mut aov = vec![0.0f64; npix * aov_ch];
    let mut counts = vec![0u32; npix];
    let mut tiles = Vec::new();
    let ts = s.tile_size;
    for y0 in (0..h).step_by(ts as usize) {
        for x0 in (0..w).step_by(ts as usize) {
            tiles.push(Tile {
                x0,
                y0,
                w: ts.min(w - x0),
                h: ts.min(h - y0),
            });
        }
    }
    let opts = PathOptions {
        max_depth: s.max_depth,
        max_null_events: s.max_null_events,
        rr_depth: s.russian_roulette_depth,
        bsdf_only: s.strategy == Strategy::BsdfOnly,
    };
    let mut stats = RenderStats::default();
    let stop = AtomicBool::new(false);
    let should_stop = || {
        stop.load(Ordering::Relaxed)
            || control.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
            || s.time_budget.is_some_and(|b| start.elapsed() >= b)
    };
    let mut done = 0u32;
    let mut pass = 0u32;
    let mut pass_spp = 1u32;
    while done < s.spp {
        let end = done.saturating_add(pass_spp).min(s.spp);
        let tiles_done = AtomicUsize::new(0);
        let results: Vec<TileResult> = tiles
            .par_iter()
            .filter_map(|tile| {
                if should_stop() {
                    stop.store(true, Ordering::Relaxed);
                    return None;
                }
                let r = if s.aovs.is_empty() {
                    render_tile::<false>(scene, s, &opts, *tile, done, end, aov_ch)
                } else {
                    render_tile::<true>(scene, s, &opts, *tile, done, end, aov_ch)
                };
                let n = tiles_done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = control.progress {
                    p(Progress {
                        pass,
                        samples_per_pixel_done: done,
                        samples_per_pixel_pass_end: end,
                        samples_per_pixel_target: s.spp,
                        tiles_done: n,
                        tiles_total: tiles.len(),
                        elapsed: start.elapsed(),
                    });
                }
                Some(r)
            })
            .collect();
        let complete = results.len() == tiles.len();
        for r in results {
            let t = r.tile;
            for j in 0..t.h {
                for i in 0..t.w {
                    let k = (t.y0 + j) as usize * w as usize + (t.x0 + i) as usize;
                    let lk = (j * t.w + i) as usize;
                    for (acc, v) in beauty[k].iter_mut().zip(r.beauty[lk]) {
                        *acc += v;
                    }
                    for c in 0..aov_ch {
                        aov[k * aov_ch + c] += r.aov[lk * aov_ch + c];
                    }
                    counts[k] += end - done;
                }
            }
            stats.rays += r.counters.rays;
            stats.shadow_rays += r.counters.shadow_rays;
            stats.non_finite_dropped += r.non_finite;
        }
        if !complete {
            stats.stopped_early = true;
            break;
        }
        stats.passes += 1;
        pass += 1;
        done = end;
        pass_spp = pass_spp.saturating_mul(2);
        if done < s.spp && should_stop() {
            stats.stopped_early = true;
            break;
        }
    }

    // Resolve.
    let beauty_out: Vec<[f32; 4]> = beauty
        .iter()
        .zip(&counts)
        .map(|(b, &c)| {
            let inv = if c > 0 { 1.0 / c as f64 } else { 0.0 };
            [
                (b[0] * inv) as f32,
                (b[1] * inv) as f32,
                (b[2] * inv) as f32,
                (b[3] * inv) as f32,
            ]
        })
        .collect();
    let mut aovs = Vec::with_capacity(s.aovs.len());
    let mut off = 0;
    for a in &s.aovs {
        let ch = a.channels();
        let mut data = vec![0.0f32; npix * ch];
        for k in 0..npix {
            let inv = if counts[k] > 0 {
                1.0 / counts[k] as f64
            } else {
                0.0
            };
            for c in 0..ch {
                data[k * ch + c] = (aov[k * aov_ch + off + c] * inv) as f32;
            }
        }
        aovs.push(AovImage {
            aov: *a,
            channels: ch,
            data,
        });
        off += ch;
    }
    stats.time = start.elapsed();
    RenderOutput {
        samples_per_pixel_reached: counts.iter().copied().min().unwrap_or(0),
        film: Film {
            width: w,
            height: h,
            beauty: beauty_out,
            aovs,
            samples: counts,
        },
        stats,
    }
}

/// The value of AOV `a` for a sample whose camera path recorded `primary` (the first
/// `a.channels()` entries are used).
#[inline]
pub(crate) fn aov_value(a: Aov, primary: &Primary) -> [f32; 3] {
    match a {
        Aov::Albedo => primary.albedo.to_array(),
        Aov::Normal => primary.normal.to_array(),
        Aov::Depth => [primary.depth, 0.0, 0.0],
        Aov::Uv => [primary.uv.x, primary.uv.y, 0.0],
        Aov::YarnNormal => primary.woven.yarn_normal.to_array(),
        Aov::YarnFamily => [primary.woven.family, 0.0, 0.0],
        Aov::YarnId => [primary.woven.yarn_id, 0.0, 0.0],
        Aov::LateralPhase => [primary.woven.s, 0.0, 0.0],
        Aov::Attenuation => [primary.woven.tau, 0.0, 0.0],
        Aov::GapMask => [primary.gap, 0.0, 0.0],
        Aov::UvOffset => [primary.woven.uv_offset.x, primary.woven.uv_offset.y, 0.0],
    }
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
                    let v = aov_value(*a, &primary);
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
