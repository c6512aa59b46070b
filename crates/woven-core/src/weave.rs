//! The geometric half of the model: weave patterns, centrelines, pattern mapping, parallax,
//! inter-yarn shadowing and the double-layer attenuation (paper §4.1, §5.2, §5.3, §6.2, §6.3).
//!
//! Per hit: build a [`mapping::MeshPoint`] (UV, `dP/dU`, `dP/dV`, geometric normal in the local
//! shading frame), call [`mapping::WeaveGeometry::resolve`] with `wo` → a yarn point or a gap;
//! for each light sample [`mapping::WeaveGeometry::visible`] (flat mesh) or
//! [`mapping::WeaveGeometry::visible_from`] (curved meshes, the renderer supplies the second
//! mesh point); forward lobes multiply [`attenuation::double_layer`].
//!
//! ```
//! use glam::{Vec2, Vec3};
//! use woven_core::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
//! use woven_core::weave::pattern::WeavePattern;
//! use woven_core::PatternResult;
//!
//! let geometry = WeaveGeometry::new(WeaveParams::new(WeavePattern::plain(), 8.0, 8.0)).unwrap();
//! let p = MeshPoint::flat(Vec2::new(0.3, 0.7), 1.0, 1.0);
//! let wo = Vec3::new(0.3, 0.1, 0.95).normalize();
//! match geometry.resolve(&p, wo) {
//!     PatternResult::Yarn(hit) => {
//!         assert!(hit.s.abs() <= 1.0);
//!         let _lit = geometry.visible(&p, wo, &hit, Vec3::new(-0.5, 0.0, 0.87).normalize());
//!     }
//!     PatternResult::Gap => { /* continue the ray unchanged */ }
//! }
//! ```

pub mod arc_length;
pub mod attenuation;
mod context;
pub mod hit;
pub mod mapping;
pub mod parallax;
pub mod params;
pub mod pattern;
mod probes;
pub mod profile;
mod refine;
pub mod shadow;
#[cfg(test)]
mod tests;
mod walk;
mod window;
mod yarn_top;

pub use probes::FamilySolution;
