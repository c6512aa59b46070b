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
