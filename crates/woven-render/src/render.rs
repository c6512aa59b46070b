//! Rendering entry point: progressive passes of tiles over a rayon pool, a time budget, a
//! cancel flag and a progress callback.
//!
//! Determinism: every pixel sample `i` of pixel `(x, y)` uses its own [`crate::sampler::Sampler`] seeded by
//! `(seed, x, y, i)`, the filter is importance-sampled (each pixel owns its samples), and each
//! pixel sums its samples exactly ([`crate::film::ExactSum`]), so the image is bit-identical
//! for any thread count and tile size, and a crop or a sample range of it
//! ([`RenderSettings::crop`], [`RenderSettings::sample_range`]) holds the very sums of the full
//! render: parts merge into it bit for bit.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

mod error;
mod settings;
mod tile;

pub use error::RenderError;
pub use settings::{Crop, MAX_IMAGE_SIDE, MAX_PIXELS, RenderSettings, Strategy};

use crate::film::{AovImage, ExactSum, Film, alpha, mean};
use crate::integrator::PathOptions;
use crate::scene::Scene;
use tile::{Tile, render_tile};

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
    let region = s.region();
    let (first, last) = s.samples();
    let (w, h) = (region.width(), region.height());
    let npix = w as usize * h as usize;
    let aov_ch: usize = s.aovs.iter().map(|a| a.channels()).sum();
    let ch = 3 + aov_ch;
    let mut sums = vec![ExactSum::ZERO; npix * ch];
    let mut hits = vec![0u32; npix];
    let mut counts = vec![0u32; npix];
    let mut tiles = Vec::new();
    let ts = s.tile_size;
    for y0 in (region.y0..region.y1).step_by(ts as usize) {
        for x0 in (region.x0..region.x1).step_by(ts as usize) {
            tiles.push(Tile {
                x0,
                y0,
                w: ts.min(region.x1 - x0),
                h: ts.min(region.y1 - y0),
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
    let target = last - first;
    let mut done = first;
    let mut pass = 0u32;
    let mut pass_spp = 1u32;
    while done < last {
        let end = done.saturating_add(pass_spp).min(last);
        let tiles_done = AtomicUsize::new(0);
        // Each finished tile is folded into the film at once (under a lock; the sums are exact,
        // so the order does not matter): only the tiles in flight hold extra sums.
        let film = Mutex::new((&mut sums, &mut hits, &mut counts, &mut stats));
        tiles.par_iter().for_each(|tile| {
            if should_stop() {
                stop.store(true, Ordering::Relaxed);
                return;
            }
            let r = if s.aovs.is_empty() {
                render_tile::<false>(scene, s, &opts, *tile, done, end, aov_ch)
            } else {
                render_tile::<true>(scene, s, &opts, *tile, done, end, aov_ch)
            };
            {
                let mut guard = film.lock().unwrap_or_else(|e| e.into_inner());
                let (sums, hits, counts, stats) = &mut *guard;
                let t = r.tile;
                for j in 0..t.h {
                    for i in 0..t.w {
                        let k = (t.y0 + j - region.y0) as usize * w as usize
                            + (t.x0 + i - region.x0) as usize;
                        let lk = (j * t.w + i) as usize;
                        for c in 0..ch {
                            sums[k * ch + c].add(&r.sums[lk * ch + c]);
                        }
                        hits[k] += r.hits[lk];
                        counts[k] += end - done;
                    }
                }
                stats.rays += r.counters.rays;
                stats.shadow_rays += r.counters.shadow_rays;
                stats.non_finite_dropped += r.non_finite;
            }
            let n = tiles_done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = control.progress {
                p(Progress {
                    pass,
                    samples_per_pixel_done: done - first,
                    samples_per_pixel_pass_end: end - first,
                    samples_per_pixel_target: target,
                    tiles_done: n,
                    tiles_total: tiles.len(),
                    elapsed: start.elapsed(),
                });
            }
        });
        let complete = tiles_done.load(Ordering::Relaxed) == tiles.len();
        if !complete {
            stats.stopped_early = true;
            break;
        }
        stats.passes += 1;
        pass += 1;
        done = end;
        pass_spp = pass_spp.saturating_mul(2);
        if done < last && should_stop() {
            stats.stopped_early = true;
            break;
        }
    }

    // Resolve.
    let beauty: Vec<[f32; 4]> = (0..npix)
        .map(|k| {
            let c = counts[k];
            let px = &sums[k * ch..k * ch + 3];
            [
                mean(&px[0], c),
                mean(&px[1], c),
                mean(&px[2], c),
                alpha(hits[k], c),
            ]
        })
        .collect();
    let mut aovs = Vec::with_capacity(s.aovs.len());
    let mut off = 3;
    for a in &s.aovs {
        let n = a.channels();
        let mut data = vec![0.0f32; npix * n];
        for k in 0..npix {
            for c in 0..n {
                data[k * n + c] = mean(&sums[k * ch + off + c], counts[k]);
            }
        }
        aovs.push(AovImage {
            aov: *a,
            channels: n,
            data,
        });
        off += n;
    }
    stats.time = start.elapsed();
    RenderOutput {
        samples_per_pixel_reached: counts.iter().copied().min().unwrap_or(0),
        film: Film {
            width: w,
            height: h,
            x0: region.x0,
            y0: region.y0,
            beauty,
            aovs,
            samples: counts,
            sums,
            hits,
        },
        stats,
    }
}
