//! A statistical test harness for any [`Bsdf`](crate::Bsdf) (feature `testing`, needs `std`).
//!
//! ## Testing your own BSDF
//!
//! Implement [`Bsdf`](crate::Bsdf) (the contract is in its docs) and run the checks at a few
//! `wo`; every report's `Display` says in words what failed:
//!
//! ```
//! use woven_core::glam::{Vec2, Vec3};
//! use woven_core::testing::{AlbedoConfig, ChiSquareConfig, FurnaceConfig};
//! use woven_core::testing::{albedo, chi_square, furnace, reciprocity};
//! use woven_core::{Bsdf, BsdfSample, sampling};
//!
//! /// Your BSDF: here a white diffuse reflector with cosine sampling.
//! struct MyDiffuse;
//! impl Bsdf for MyDiffuse {
//!     fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
//!         if wo.z * wi.z > 0.0 { Vec3::splat(wi.z.abs() / std::f32::consts::PI) } else { Vec3::ZERO }
//!     }
//!     fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
//!         if wo.z * wi.z > 0.0 { sampling::cosine_hemisphere_pdf(wi.z.abs()) } else { 0.0 }
//!     }
//!     fn sample(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<BsdfSample> {
//!         let wi = sampling::sample_cosine_hemisphere(u) * Vec3::new(1.0, 1.0, wo.z.signum());
//!         BsdfSample::from_eval(wi, self.eval(wo, wi), self.pdf(wo, wi))
//!     }
//! }
//!
//! let wo = Vec3::new(0.3, 0.2, 0.9).normalize();
//! // 10^6 samples; a correct BSDF fails with probability `alpha` (0.01) per test.
//! let chi = chi_square(&MyDiffuse, wo, &ChiSquareConfig::default());
//! assert!(chi.passed(), "{chi}");
//! let f = furnace(&MyDiffuse, wo, &FurnaceConfig::default());
//! assert!(f.passed(), "{f}");
//! let r = reciprocity(&MyDiffuse, 10_000, 1, 1e-4);
//! assert!(r.passed(), "{r}");
//! // White and lossless: its albedo is known to be 1.
//! let a = albedo(&MyDiffuse, wo, Vec3::ONE, &AlbedoConfig::default());
//! assert!(a.passed(), "{a}");
//! ```
//!
//! ## The checks
//!
//! * [`chi_square`]: goodness of fit of `sample` against `pdf` over the whole sphere, in
//!   equal-area cells (uniform in `cos θ` × uniform in `φ`), the pdf integrated per cell by
//!   adaptive Gauss–Legendre quadrature (subdivided to the full depth, five levels, where the
//!   nodes or edge probes of a cell, or a cell and its neighbour, see a jump of the pdf); delta samples (`BsdfSample::delta`) are discrete
//!   outcomes with their own expected counts (`N ×` the reported discrete probability), and
//!   samples that returned no direction (`None`) one more outcome (expected
//!   `N × (1 − ∫pdf − Σ P_delta)`; when that is 0, every such sample fails the test). Cells
//!   with expected count < 5 are pooled (sorted by expectation; the last incomplete pool is merged
//!   into the smallest bin, not dropped); any sample where `pdf()` is 0, or in a cell whose
//!   integrated pdf is 0, fails.
//!   The p-value comes from the regularised upper incomplete gamma function ([`gamma_q`]), the
//!   threshold is `α` with Šidák correction over the number of tests run.
//! * [`furnace`]: mean sample weight ≤ 1 + 4σ (+ 1e-5) per channel; `∫pdf` (quadrature) equal to the
//!   accepted non-delta fraction within 3.5σ (+ 1e-3 for quadrature); every sample's weight equals
//!   `eval/pdf` and its pdf equals `pdf()` to 1e-3 relative; no NaN/Inf.
//! * [`reciprocity`]: `eval(wo, wi)/|wi_z| = eval(wi, wo)/|wo_z|` over random pairs. (A woven
//!   [`YarnPoint`](crate::YarnPoint) takes its cosine against the fibre normal, not `z`: test it
//!   in its fibre frame, see the [`Bsdf`](crate::Bsdf) docs.)
//! * [`albedo`]: the mean sample weight against an albedo known from outside the BSDF (1 for a
//!   lossless configuration, or a value the caller supplies), within 4 standard errors from the
//!   weights' sample variance.
//!
//! **The blind spot of the sampling checks.** `chi_square`, `furnace` and `reciprocity` compare
//! the BSDF with itself. A self-consistent error — `eval` and the sample weight both scaled by a
//! few percent, a colour applied twice — passes all of them on a coloured material (its mean
//! weight stays below 1, so the furnace's upper bound does not trip). Only an external energy
//! reference catches it: run [`albedo`] on configurations whose true albedo you know. woven's own
//! tests do so on its lossless (white, non-absorbing body) configurations, with the negative
//! control that a 1.03 scaling of `eval` and weight fails it.
//!
//! Every check returns a report struct whose `Display` prints the statistics and the verdict, so
//! a failing `assert!(report.passed(), "{report}")` says why.

mod albedo;
mod cells;
mod chi_square;
mod furnace;
mod reciprocity;
mod rng;
mod special;
#[cfg(test)]
mod tests;

pub use albedo::{AlbedoConfig, AlbedoReport, albedo};
pub use cells::integrate_pdf_cells;
pub use chi_square::{ChiSquareConfig, ChiSquareReport, Outcome, chi_square};
pub use furnace::{FurnaceConfig, FurnaceReport, furnace};
pub use reciprocity::{ReciprocityReport, reciprocity};
pub use rng::Pcg32;
pub use special::{gamma_q, ln_gamma, sidak};
