//! # woven-core
//!
//! The maths of the texture-free surface model for woven fabrics of Khattar, Zhu, Yan and
//! Montazeri: a binary weave pattern becomes implicit warp and weft yarns (curved cylinders) on
//! any UV-mapped mesh, with ply and fibre detail from two small 1D cross-section textures, the
//! four-lobe BYSDF, double-layer attenuation, parallax with delta transmission through yarn gaps
//! and inter-yarn shadowing.
//!
//! `#![no_std]` unless the `std` feature is on (it is by default); `alloc` is required (patterns
//! are bit-packed in a `Vec<u64>`).
//!
//! Conventions (frames, direction names, units) are stated once in [`frame`] and [`bsdf`].
//!
//! ## Using it from a renderer
//!
//! Build one [`woven::WovenMaterial`] per fabric (this bakes the textures and tables, once);
//! then, per path vertex on the fabric mesh, with every vector in the hit's local shading frame
//! (`z` = shading normal; `wo` towards the camera, `wi` towards the light):
//!
//! 1. [`woven::WovenMaterial::resolve`] with a [`weave::mapping::MeshPoint`] (UV, `dP/dU`,
//!    `dP/dV`, geometric normal) and `wo`: a gap (continue the ray unchanged, weight 1, not a
//!    bounce) or a [`woven::YarnPoint`];
//! 2. the yarn point is a [`Bsdf`]: `eval` (f·|cos|), `pdf`, `sample(wo, uc, u)`;
//! 3. for direct light, multiply by [`woven::WovenMaterial::shadow`] (inter-yarn shadowing).
//!
//! ```
//! use glam::{Vec2, Vec3};
//! use woven_core::Bsdf;
//! use woven_core::weave::mapping::MeshPoint;
//! use woven_core::weave::pattern::WeavePattern;
//! use woven_core::woven::{Resolved, WovenMaterial, WovenParams};
//!
//! // A plain weave, 16 × 16 pattern tiles over the UV square, default appearance.
//! let material = WovenMaterial::new(WovenParams::new(WeavePattern::plain(), 16.0, 16.0))?;
//!
//! // A hit on a flat 1 × 1 quad (dP/dU = x, dP/dV = y, n_g = z), seen from 30° off the normal.
//! let p = MeshPoint::flat(Vec2::new(0.31, 0.62), 1.0, 1.0);
//! let wo = Vec3::new(0.5, 0.0, 0.866);
//! match material.resolve(&p, wo) {
//!     Resolved::Gap => { /* continue the ray through the cloth */ }
//!     Resolved::Yarn(y) => {
//!         let wi = Vec3::new(-0.3, 0.2, 0.93).normalize();
//!         let direct = y.eval(wo, wi) * material.shadow(&y, &p, wo, wi);
//!         assert!(direct.is_finite() && direct.min_element() >= 0.0);
//!         if let Some(s) = y.sample(wo, 0.42, Vec2::new(0.3, 0.7)) {
//!             // s.weight = eval / pdf: the path throughput factor.
//!             assert!((s.weight - y.eval(wo, s.wi) / s.pdf).abs().max_element() < 1e-3);
//!         }
//!         println!("{:?} yarn {} at s = {:.2}, τ = {:.3}", y.family(), y.yarn_id(), y.s(), y.attenuation());
//!     }
//! }
//! # Ok::<(), woven_core::woven::ParamError>(())
//! ```
//!
//! Test your own BSDFs with the same statistics as this crate's: feature `testing`
//! (`testing` module: chi-square, white furnace, reciprocity).

#![no_std]
#![deny(missing_docs)]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub mod bsdf;
pub mod bysdf;
pub mod fibre;
pub mod frame;
pub mod lambert;
pub mod math;
pub mod reference;
pub mod sampling;
#[cfg(feature = "testing")]
pub mod testing;
pub mod weave;
pub mod woven;

pub use bsdf::{Bsdf, BsdfSample};
pub use frame::Frame;
pub use weave::hit::{PatternResult, YarnFamily, YarnHit};
