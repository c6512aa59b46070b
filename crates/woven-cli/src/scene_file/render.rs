//! `[render]` as written: one table of settings, no kinds.

use super::{Opt, RemovedKey, descs};

descs! {
    /// `[render]`.
    pub struct RenderDesc {
        /// `[width, height]` pixels (exactly two numbers).
        pub resolution: Opt<Vec<u32>>,
        /// Samples per pixel.
        pub spp: Opt<u32>,
        /// Time budget in seconds.
        pub time: Opt<f64>,
        /// Maximum bounces.
        pub max_depth: Opt<u32>,
        /// Seed.
        pub seed: Opt<u64>,
        /// `box`, `tent`, `gaussian`.
        pub filter: Opt<String>,
        /// Filter radius (box, tent) or sigma (gaussian), pixels.
        pub filter_radius: Opt<f32>,
        /// Threads (0 = all cores).
        pub threads: Opt<u32>,
        /// AOV names.
        pub aov: Opt<Vec<String>>,
        /// PNG exposure in stops.
        pub exposure: Opt<f32>,
        /// PNG tone curve: `filmic`, `srgb`.
        pub tonemap: Opt<String>,
        /// Default EXR output path (relative to the scene file).
        pub output: Opt<String>,
    }
}

/// Keys `[render]` had once, refused by name.
pub const REMOVED_KEYS: &[RemovedKey] = &[RemovedKey {
    key: "engine",
    why: "woven has one path tracer",
}];
