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
//! ## Material files
//!
//! With the feature `serde` (it works without `std`; `alloc` is enough),
//! [`woven::WovenParams`] and everything in it implement `Serialize` and `Deserialize`, so a
//! material description can be stored in and loaded from TOML, JSON or any other serde format.
//! The keys are the Rust field names ([`woven::WovenParams`] → `weave`
//! ([`weave::mapping::WeaveParams`]), `warp` / `weft` ([`woven::FamilyParams`]: `appearance`,
//! `fibre`), `combine`, the toggles and the tint tables). Every key is optional: what a file
//! leaves out keeps its default (`WovenParams::new(WeavePattern::plain(), 1.0, 1.0)`, i.e. one
//! pattern tile per UV unit; [`bysdf::YarnAppearance`] and [`fibre::detail::FibreParams`]
//! defaults for each family), and an unknown key is an error that names it. Vectors are
//! arrays (`[r, g, b]`); enums are written by variant name (`yarn_top = "Exact"`,
//! `parallax = { FixedPoint = { n = 3 } }`); a pattern is its rows, one string of `0`/`1` per
//! warp (`1` = warp over weft), checked while it is read: a bad character or a ragged row is an
//! error naming the 0-based row and column, and the size limit
//! [`weave::pattern::MAX_SIDE`] holds. Numeric ranges are *not* checked by deserialising: they
//! are checked by [`woven::WovenMaterial::new`], which returns a typed
//! [`woven::ParamError`] naming the family, field and range.
//!
//! ```
//! # #[cfg(feature = "serde")]
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use glam::Vec3;
//! use woven_core::bysdf::YarnAppearance;
//! use woven_core::weave::pattern::{Face, WeavePattern};
//! use woven_core::woven::{WovenMaterial, WovenParams};
//!
//! // A 3/1 twill with an indigo warp; everything not given keeps its default.
//! let text = r#"
//!     [weave]
//!     pattern = { rows = ["1110", "0111", "1011", "1101"] }
//!     tiles_u = 40.0
//!     tiles_v = 40.0
//!
//!     [warp.appearance]
//!     body_reflection = [0.05, 0.09, 0.28]
//!     body_transmission = [0.05, 0.09, 0.28]
//!
//!     [weft.fibre]
//!     plies = { Ring = { count = 2, radius = 0.45, jitter = 0.0, seed = 1 } }
//! "#;
//! let params: WovenParams = toml::from_str(text)?;
//! assert_eq!(params.weave.pattern, WeavePattern::twill(3, 1, 1, Face::Warp)?);
//! assert_eq!(params.warp.appearance.body_reflection, Vec3::new(0.05, 0.09, 0.28));
//! assert_eq!(params.weft.appearance, YarnAppearance::default());
//!
//! // Written back, it reads as the same description.
//! let again: WovenParams = toml::from_str(&toml::to_string(&params)?)?;
//! assert_eq!(again, params);
//!
//! // Typos are errors that name the key; ranges are checked when the material is built.
//! let typo = toml::from_str::<WovenParams>("[weave]\ntiles_uu = 4.0").unwrap_err();
//! assert!(typo.to_string().contains("tiles_uu"));
//! let material = WovenMaterial::new(params)?;
//! # let _ = material;
//! # Ok(())
//! # }
//! # #[cfg(not(feature = "serde"))]
//! # fn main() {}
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
pub mod error;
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
