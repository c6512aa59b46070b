//! A statistical test harness for any [`Bsdf`](crate::Bsdf) (feature `testing`, needs `std`).
//!
//! * [`chi_square`]: goodness of fit of `sample` against `pdf` over the whole sphere, in
//!   equal-area cells (uniform in `cos θ` × uniform in `φ`), the pdf integrated per cell by
//!   adaptive Gauss–Legendre quadrature (subdivided to the full depth, five levels, where the
//!   nodes or edge probes of a cell, or a cell and its neighbour, see a jump of the pdf); delta samples (`BsdfSample::delta`) are discrete
//!   outcomes with their own expected counts (`N ×` the reported discrete probability), and
//!   sampling failures (`None`) one more outcome (expected `N × (1 − ∫pdf − Σ P_delta)`). Cells
//!   with expected count < 5 are pooled (sorted by expectation; the last incomplete pool is merged
//!   into the smallest bin, not dropped); any sample where `pdf()` is 0, or in a cell whose
//!   integrated pdf is 0, fails.
//!   The p-value comes from the regularised upper incomplete gamma function ([`gamma_q`]), the
//!   threshold is `α` with Šidák correction over the number of tests run.
//! * [`furnace`]: mean sample weight ≤ 1 + 4σ (+ 1e-5) per channel; `∫pdf` (quadrature) equal to the
//!   accepted non-delta fraction within 3.5σ (+ 1e-3 for quadrature); every sample's weight equals
//!   `eval/pdf` and its pdf equals `pdf()` to 1e-3 relative; no NaN/Inf.
//! * [`reciprocity`]: `eval(wo, wi)/|wi_z| = eval(wi, wo)/|wo_z|` over random pairs.
//!
//! Every check returns a report struct whose `Display` prints the statistics, so a failing
//! `assert!(report.passed(), "{report}")` says why.

mod cells;
mod chi_square;
mod furnace;
mod reciprocity;
mod rng;
mod special;
#[cfg(test)]
mod tests;

pub use cells::integrate_pdf_cells;
pub use chi_square::{ChiSquareConfig, ChiSquareReport, chi_square};
pub use furnace::{FurnaceConfig, FurnaceReport, furnace};
pub use reciprocity::{ReciprocityReport, reciprocity};
pub use rng::Pcg32;
pub use special::{gamma_q, ln_gamma, sidak};
