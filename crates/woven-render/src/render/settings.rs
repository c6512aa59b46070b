//! What to render and how: image size, samples, depth, filter, threads, AOVs.

use std::time::Duration;

use super::error::RenderError;
use crate::film::{Aov, Filter};

/// Largest accepted image side.
pub const MAX_IMAGE_SIDE: u32 = 1 << 15;
/// Largest accepted pixel count (8192²; the accumulators take 128 bytes per pixel plus 40 per
/// AOV channel, see [`crate::film::ExactSum`]).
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
    /// The part of the image to render (`None`: all of it). The camera keeps the full image's
    /// pixel coordinates, so the pixels of a crop are those of the full render.
    pub crop: Option<Crop>,
    /// The sample indices of every pixel to render, `first..end` within `0..spp` (`None`:
    /// `0..spp`). The random streams are keyed by the sample index and the film sums exactly
    /// ([`crate::film::ExactSum`]), so ranges rendered apart and summed give the full render.
    pub sample_range: Option<(u32, u32)>,
}

/// A rectangle of pixels `x0..x1` × `y0..y1` (ends exclusive) of the full image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Crop {
    /// First column.
    pub x0: u32,
    /// First row (0 is the top row).
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Crop {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }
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
            crop: None,
            sample_range: None,
        }
    }
}

impl RenderSettings {
    /// The rendered rectangle: the crop, or the whole image.
    pub fn region(&self) -> Crop {
        self.crop.unwrap_or(Crop {
            x0: 0,
            y0: 0,
            x1: self.width,
            y1: self.height,
        })
    }

    /// The rendered sample indices of every pixel: the sample range, or `0..spp`.
    pub fn samples(&self) -> (u32, u32) {
        self.sample_range.unwrap_or((0, self.spp))
    }

    pub(super) fn validate(&self) -> Result<(), RenderError> {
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
        if let Some(c) = self.crop
            && (c.x0 >= c.x1 || c.y0 >= c.y1 || c.x1 > self.width || c.y1 > self.height)
        {
            return bad("crop", "must be a non-empty rectangle inside the image");
        }
        if let Some((a, b)) = self.sample_range
            && (a >= b || b > self.spp)
        {
            return bad("sample_range", "must be a non-empty range inside 0..spp");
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
