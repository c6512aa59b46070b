//! The white furnace: energy, the pdf's integral and the consistency of every sample.

use super::cells::integrate_pdf_cells;
use super::chi_square::sample_ok;
use super::rng::Pcg32;
use crate::bsdf::Bsdf;
use glam::Vec3;
use std::fmt;

/// Settings of [`furnace`].
#[derive(Clone, Copy, Debug)]
pub struct FurnaceConfig {
    /// Number of `sample` calls.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Quadrature cells in `cos θ` for `∫ pdf`.
    pub cos_bins: usize,
    /// Quadrature cells in `φ` for `∫ pdf`.
    pub phi_bins: usize,
}

impl Default for FurnaceConfig {
    fn default() -> Self {
        FurnaceConfig {
            samples: 100_000,
            seed: 7,
            cos_bins: 40,
            phi_bins: 80,
        }
    }
}

/// Outcome of [`furnace`].
#[derive(Clone, Debug)]
pub struct FurnaceReport {
    /// The outgoing direction tested.
    pub wo: Vec3,
    /// Number of `sample` calls.
    pub samples: usize,
    /// Mean sample weight per channel (failures count as 0): the directional albedo.
    pub mean_weight: [f64; 3],
    /// Standard error of `mean_weight`.
    pub sigma: [f64; 3],
    /// Fraction of non-delta, accepted samples.
    pub accepted_fraction: f64,
    /// Fraction of delta samples.
    pub delta_fraction: f64,
    /// `∫ pdf(wo, ·)` by quadrature.
    pub pdf_integral: f64,
    /// Largest relative difference between a sample's weight and `eval/pdf`.
    pub max_weight_error: f64,
    /// Largest relative difference between a sample's pdf and `pdf()`.
    pub max_pdf_error: f64,
    /// Samples or evaluations that were NaN/Inf.
    pub nonfinite: usize,
    /// Delta samples whose discrete probability (`BsdfSample::pdf`) is not in `(0, 1]`.
    pub delta_inconsistent: usize,
}

impl FurnaceReport {
    /// `E[weight] ≤ 1 + 4σ` in every channel (plus 1e-5 for `f32` rounding of weights that are
    /// exactly 1, where σ = 0).
    pub fn energy_ok(&self) -> bool {
        (0..3).all(|c| self.mean_weight[c] <= 1.0 + 4.0 * self.sigma[c] + 1e-5)
    }
    /// `∫ pdf` equals the accepted fraction within 3.5σ of the binomial fraction (+ 1e-3).
    pub fn pdf_integral_ok(&self) -> bool {
        let p = self.accepted_fraction;
        let s = (p * (1.0 - p) / self.samples.max(1) as f64).sqrt();
        (self.pdf_integral - p).abs() <= 3.5 * s + 1e-3
    }
    /// Weights equal `eval/pdf` and sample pdfs equal `pdf()` (1e-3 relative), delta samples
    /// report a discrete probability in `(0, 1]`, nothing is NaN/Inf.
    pub fn consistent(&self) -> bool {
        self.max_weight_error <= 1e-3
            && self.max_pdf_error <= 1e-3
            && self.nonfinite == 0
            && self.delta_inconsistent == 0
    }
    /// All three checks.
    pub fn passed(&self) -> bool {
        self.energy_ok() && self.pdf_integral_ok() && self.consistent()
    }
}

impl fmt::Display for FurnaceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = |ok: bool| if ok { "ok" } else { "FAILED" };
        write!(
            f,
            "furnace at wo={:?}: energy {} (mean weight [{:.5}, {:.5}, {:.5}] ± [{:.1e}, {:.1e}, \
             {:.1e}], must not exceed 1); pdf integral {} (∫pdf = {:.5} against {:.5} of samples \
             returning a non-delta direction; {:.5} delta, the rest returned no direction); \
             consistency {} (largest relative error of a weight against eval/pdf {:.2e}, of a \
             sample's pdf against pdf() {:.2e}, both must be ≤ 1e-3; {} non-finite values; {} \
             delta samples with a probability outside (0, 1])",
            self.wo,
            verdict(self.energy_ok()),
            self.mean_weight[0],
            self.mean_weight[1],
            self.mean_weight[2],
            self.sigma[0],
            self.sigma[1],
            self.sigma[2],
            verdict(self.pdf_integral_ok()),
            self.pdf_integral,
            self.accepted_fraction,
            self.delta_fraction,
            verdict(self.consistent()),
            self.max_weight_error,
            self.max_pdf_error,
            self.nonfinite,
            self.delta_inconsistent,
        )
    }
}

#[inline]
pub(super) fn rel_err(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    let m = a.abs().max(b.abs());
    if d <= 1e-6 { 0.0 } else { d / m.max(1e-6) }
}

/// White-furnace, pdf-integral and consistency checks at one `wo`.
pub fn furnace<B: Bsdf>(bsdf: &B, wo: Vec3, cfg: &FurnaceConfig) -> FurnaceReport {
    let n = cfg.samples.max(1);
    let mut rng = Pcg32::new(cfg.seed, 0xf0e);
    let mut sum = [0.0f64; 3];
    let mut sum2 = [0.0f64; 3];
    let (mut accepted, mut delta, mut nonfinite, mut delta_bad) = (0usize, 0usize, 0usize, 0usize);
    let (mut werr, mut perr) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let uc = rng.f32();
        let u = rng.vec2();
        let Some(s) = bsdf.sample(wo, uc, u) else {
            continue;
        };
        if !sample_ok(&s) {
            nonfinite += 1;
            continue;
        }
        let w = [s.weight.x as f64, s.weight.y as f64, s.weight.z as f64];
        for c in 0..3 {
            sum[c] += w[c];
            sum2[c] += w[c] * w[c];
        }
        if s.delta {
            delta += 1;
            if !(s.pdf > 0.0 && s.pdf <= 1.0) {
                delta_bad += 1;
            }
            continue;
        }
        accepted += 1;
        let f = bsdf.eval(wo, s.wi);
        let p = bsdf.pdf(wo, s.wi);
        if !f.is_finite() || !p.is_finite() {
            nonfinite += 1;
            continue;
        }
        perr = perr.max(rel_err(s.pdf as f64, p as f64));
        if p > 0.0 {
            let r = f / p;
            for c in 0..3 {
                werr = werr.max(rel_err(w[c], r[c] as f64));
            }
        } else {
            perr = perr.max(1.0);
        }
    }
    let nf = n as f64;
    let mut mean = [0.0; 3];
    let mut sigma = [0.0; 3];
    for c in 0..3 {
        mean[c] = sum[c] / nf;
        let var = (sum2[c] / nf - mean[c] * mean[c]).max(0.0);
        sigma[c] = (var / nf).sqrt();
    }
    let cells = integrate_pdf_cells(bsdf, wo, cfg.cos_bins, cfg.phi_bins, n);
    FurnaceReport {
        wo,
        samples: n,
        mean_weight: mean,
        sigma,
        accepted_fraction: accepted as f64 / nf,
        delta_fraction: delta as f64 / nf,
        pdf_integral: cells.iter().sum(),
        max_weight_error: werr,
        max_pdf_error: perr,
        nonfinite,
        delta_inconsistent: delta_bad,
    }
}
