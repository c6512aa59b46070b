//! The geometric half of the model: weave patterns, centrelines, pattern mapping, parallax,
//! inter-yarn shadowing and the double-layer attenuation (paper §4.1, §5.2, §5.3, §6.2, §6.3;
//! docs/model.md §3, §6–§8).
//!
//! One file per stage, each below the ones that use it:
//!
//! * [`pattern`]: the binary weave matrix, its presets, transition index and weavability;
//! * [`profile`] and [`arc_length`]: a yarn's centreline `Y(x)` (paper Eq. 1) and its length;
//! * [`hit`]: what goes in ([`hit::MeshPoint`]) and what comes out (a yarn hit or a gap);
//! * [`params`]: the parameters, with the parallax modes and yarn-top models;
//! * `context`: the per-hit context the solvers share (cell coordinates along the ray);
//! * `window`, `yarn_top`, `walk`, `refine`, [`parallax`]: the parallax solver — the
//!   over/under window of a piece, the yarn-top models, the bracketed walk, its refinement, and
//!   the modes that put them together;
//! * [`mapping`]: [`mapping::WeaveGeometry`], parallax + pattern mapping to a yarn hit;
//! * [`shadow`]: the four-step shadow test on the same walk;
//! * [`attenuation`]: the double-layer attenuation of the forward lobes (paper Eq. 4).

pub(crate) mod arc_length;
pub(crate) mod attenuation;
mod context;
pub(crate) mod hit;
pub(crate) mod mapping;
pub(crate) mod parallax;
pub(crate) mod params;
pub(crate) mod pattern;
pub(crate) mod profile;
mod refine;
pub(crate) mod shadow;
#[cfg(test)]
mod tests;
mod walk;
mod window;
mod yarn_top;
