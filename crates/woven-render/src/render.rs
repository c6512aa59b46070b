//! Rendering entry point: progressive passes of tiles over a rayon pool, a time budget, a
//! cancel flag and a progress callback.
//!
//! Determinism: every pixel sample `i` of pixel `(x, y)` uses its own [`crate::sampler::Sampler`] seeded by
//! `(seed, x, y, i)`, the filter is importance-sampled (each pixel owns its samples), and each
//! pixel accumulates its samples in index order, so the image is bit-identical for any thread
//! count and tile size.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

mod error;
mod settings;
mod tile;

pub use error::RenderError;
pub use settings::{MAX_IMAGE_SIDE, MAX_PIXELS, RenderSettings, Strategy};

use crate::film::{AovImage, Film};
use crate::integrator::PathOptions;
use crate::scene::Scene;
use tile::{Tile, TileResult, render_tile};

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
