//! What to render and how: image size, samples, depth, filter, threads, AOVs.

use std::time::Duration;

use super::error::RenderError;
use crate::film::{Aov, Filter};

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

impl RenderSettings {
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
