//! The geometric half of the model: weave patterns, centrelines, pattern mapping, parallax,
//! inter-yarn shadowing and the double-layer attenuation (paper §4.1, §5.2, §5.3, §6.2, §6.3).

pub mod hit;
pub mod layer;
pub mod mapping;
pub mod parallax;
pub mod pattern;
pub mod profile;
pub mod shadow;
