//! # woven-core
//!
//! The texture-free surface model for woven fabrics of Khattar, Zhu, Yan and Montazeri: a binary
//! weave pattern becomes implicit warp and weft yarns (curved cylinders) on any UV-mapped mesh
//! (paper §4.1), with ply and fibre detail from two small 1D cross-section textures (§4.2), the
//! four-lobe BYSDF (§5.1, §6.1), double-layer attenuation (§5.2, Eq. 4), parallax with delta
//! transmission through yarn gaps (§5.3, §6.2) and inter-yarn shadowing (§6.3). The model as
//! implemented is described in `docs/model.md`, whose section numbers the code cites.
//!
//! `#![no_std]` unless the `std` feature is on (it is by default); `alloc` is required (patterns
//! are bit-packed in a `Vec<u64>`). glam is re-exported as [`glam`].
//!
//! Conventions, stated once: a local shading frame has `z` = the shading normal ([`Frame`]);
//! directions are unit vectors pointing away from the surface, `wo` towards the camera, `wi`
//! towards the light; [`Bsdf::eval`] returns `f · |cos θ_i|`.
//!
//! ## Using it from a renderer
//!
//! Build one [`WovenMaterial`] per fabric from [`WovenParams`] (this bakes the textures and
//! tables, once); then, per path vertex on the fabric mesh, with every vector in the hit's local
//! shading frame:
//!
//! 1. [`WovenMaterial::resolve`] with a [`MeshPoint`] (UV, `dP/dU`, `dP/dV`, geometric normal)
//!    and `wo`: a gap (continue the ray unchanged, weight 1, not a bounce) or a [`YarnPoint`];
//!    every finite UV is in its domain (see its docs);
//! 2. the yarn point is a [`Bsdf`]: `eval` (f·|cos|, the cosine against the fibre normal
//!    `YarnPoint::frame().n`, not the shading normal: a reciprocity check divides by it), `pdf`,
//!    `sample(wo, uc, u)` with `uc ∈ [0, 1]`, `u ∈ [0, 1]²` (the per-hit contract is in the
//!    [`Bsdf`] docs);
//! 3. for direct light, multiply by [`WovenMaterial::shadow`] (inter-yarn shadowing; on a curved
//!    mesh, [`WovenMaterial::shadow_ray`] and [`WovenMaterial::shadow_from`]);
//! 4. a shadow ray that crosses the cloth is blocked where [`WovenMaterial::occludes`].
//!
//! **Colours.** The lobe albedos are not what a viewer sees (the specular lobes are colourless
//! and much of the light goes into the yarns). Give a family a [`FamilyParams::colour`] to set
//! its reflectance at normal view instead: the body albedo is solved for when the material is
//! built, [`WovenMaterial::colour_fit`] reports the albedo found and the reachable range, and
//! [`WovenMaterial::reflectance`] measures any material's families (`docs/model.md` §13).
//!
//! ```
//! use woven_core::glam::{Vec2, Vec3};
//! use woven_core::prelude::*;
//!
//! // A plain weave, 16 × 16 pattern tiles over the UV square, default appearance.
//! let material = WovenMaterial::new(WovenParams::new(WeavePattern::plain(), 16.0, 16.0))?;
//!
//! // A hit on a flat 1 × 1 quad: `flat(uv, size_u, size_v)` sets dP/dU = size_u·x,
//! // dP/dV = size_v·y, n_g = z. Seen from 30° off the normal.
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
//! # Ok::<(), ParamError>(())
//! ```
//!
//! ## Material files
//!
//! With the feature `serde` (it works without `std`; `alloc` is enough), [`WovenParams`] and
//! everything in it implement `Serialize` and `Deserialize`, so a material description can be
//! stored in and loaded from TOML, JSON or any other serde format. The keys are the Rust field
//! names ([`WovenParams`] → `weave` ([`WeaveParams`]), `warp` / `weft` ([`FamilyParams`]:
//! `appearance`, `fibre`), `combine`, the toggles and the tint tables). Every key is optional:
//! what a file leaves out keeps its default (`WovenParams::new(WeavePattern::plain(), 1.0, 1.0)`,
//! i.e. one pattern tile per UV unit; [`YarnAppearance`] and [`FibreParams`] defaults for each
//! family), and an unknown key is an error that names it. Vectors are arrays (`[r, g, b]`);
//! enums are written by variant name in snake case (`yarn_top = "exact"`,
//! `parallax = { fixed_point = { n = 3 } }`); a pattern is its rows, one string of `0`/`1` per
//! warp (`1` = warp over weft), checked while it is read: a bad character or a ragged row is an
//! error naming the 0-based row and column, and the size limit [`MAX_SIDE`] holds. Numeric
//! ranges are *not* checked by deserialising: they are checked by [`WovenMaterial::new`], which
//! returns a typed [`ParamError`] naming the family, field and range.
//!
//! ```
//! # #[cfg(feature = "serde")]
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use woven_core::glam::Vec3;
//! use woven_core::{Face, WeavePattern, WovenMaterial, WovenParams, YarnAppearance};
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
//!     plies = { ring = { count = 2, radius = 0.45, jitter = 0.0, seed = 1 } }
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
//! ## Overrides in a scene's form
//!
//! A scene file gives a material's parameters flat and only where they differ from where the
//! material starts (a [`Preset`] or the defaults): [`WovenOverrides`] is that form (the keys of
//! woven's scene format: `radius_warp`, `parallax` with `parallax_iters`, a family's `colour`,
//! `plies` and `fibres` as ring counts, ...). [`WovenOverrides::apply`] writes what is given into
//! a [`WovenParams`] and returns every value outside its range as a [`ParamError`] naming the
//! family and key.
//!
//! ```
//! # #[cfg(feature = "serde")]
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use woven_core::{ParamError, Preset, WovenOverrides, WovenParams, YarnFamily};
//!
//! let mut params = WovenParams::preset(Preset::SilkSatin, 40.0, 40.0);
//! let o: WovenOverrides = toml::from_str("radius_weft = 0.35\nwarp = { eta = 1.45 }")?;
//! o.apply(&mut params).map_err(|e| e[0].clone())?;
//! assert_eq!((params.weave.radius_weft, params.warp.appearance.eta), (0.35, 1.45));
//!
//! let bad: WovenOverrides = toml::from_str("weft = { beta = 1.5 }")?;
//! let errors = bad.apply(&mut params).unwrap_err();
//! assert!(matches!(
//!     errors[0],
//!     ParamError::OutOfRange { family: Some(YarnFamily::Weft), field: "beta", .. }
//! ));
//! # Ok(())
//! # }
//! # #[cfg(not(feature = "serde"))]
//! # fn main() {}
//! ```
//!
//! ## Building blocks
//!
//! Also public, for this crate's renderer and any other: the direction warps of [`sampling`]
//! (each sampler above its pdf), the GGX microfacet distribution [`Ggx`], the Lambertian
//! [`Lambert`], and the explicit swept-tube [`reference`](mod@reference) (exact intersection, tessellation and
//! the explicit-yarn shading) that the surface model is measured against. With the feature
//! `testing`, the [`testing`] harness checks any [`Bsdf`] with the statistics this crate's own
//! tests use (chi-square, white furnace, reciprocity).

#![cfg_attr(not(test), no_std)]
#![deny(missing_docs)]
#![warn(unreachable_pub)]

extern crate alloc;
#[cfg(all(feature = "std", not(test)))]
extern crate std;

mod bsdf;
mod bysdf;
mod error;
mod fibre;
mod frame;
mod lambert;
mod math;
pub mod prelude;
pub mod reference;
pub mod sampling;
#[cfg(feature = "testing")]
pub mod testing;
mod weave;
mod woven;

pub use glam;

/// The README's example, compiled and run as a doctest of this crate.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctest;

pub use bsdf::{Bsdf, BsdfSample};
pub use bysdf::ggx::Ggx;
pub use bysdf::params::{CombineMode, MIN_ROUGHNESS, YarnAppearance};
pub use error::ParamError;
pub use fibre::detail::{FibreParams, TexturePrecision};
pub use fibre::xsection::{AoModel, Generator};
pub use frame::Frame;
pub use lambert::Lambert;
pub use weave::hit::{MeshPoint, YarnFamily};
pub use weave::params::{ParallaxMode, TwoStepReading, WeaveParams, YarnTop};
pub use weave::pattern::weavability::WeavabilityReport;
pub use weave::pattern::{Face, MAX_SIDE, PatternError, WeavePattern};
pub use weave::shadow::{ShadowQuery, ShadowRay};
pub use woven::colour::ColourFit;
pub use woven::material::WovenMaterial;
pub use woven::overrides::{FamilyOverrides, ParallaxSolver, TextureStorage, WovenOverrides};
pub use woven::params::{FamilyParams, MAX_TINTS, WovenParams};
pub use woven::preset::Preset;
pub use woven::reflectance::FamilyReflectance;
pub use woven::yarn_point::{Resolved, YarnPoint};
