//! The external energy reference: the mean sample weight against a known albedo.

use super::rng::Pcg32;
use crate::bsdf::Bsdf;
use glam::Vec3;
use std::fmt;

/// Settings of [`albedo`].
#[derive(Clone, Copy, Debug)]
pub struct AlbedoConfig {
    /// Number of `sample` calls.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Accepted deviation in standard errors of the mean (4: a false alarm about once in
    /// 16 000 checks per channel).
    pub sigmas: f64,
}

impl Default for AlbedoConfig {
    fn default() -> Self {
        AlbedoConfig {
            samples: 200_000,
            seed: 11,
            sigmas: 4.0,
        }
    }
}

/// Outcome of [`albedo`].
#[derive(Clone, Debug)]
pub struct AlbedoReport {
    /// The outgoing direction tested.
    pub wo: Vec3,
    /// Number of `sample` calls.
    pub samples: usize,
    /// The albedo the caller knows to be true.
    pub expected: [f64; 3],
    /// Mean sample weight per channel (a sample that returned no direction counts as 0).
    pub mean_weight: [f64; 3],
    /// Standard error of `mean_weight`, from the sample variance.
    pub sigma: [f64; 3],
    /// [`AlbedoConfig::sigmas`].
    pub sigmas: f64,
    /// The accepted deviation per channel: `sigmas × sigma` plus the `f32` rounding of the
    /// weights (`1e-6 × expected + 1e-7`).
    pub tolerance: [f64; 3],
    /// Samples whose weight was NaN or infinite (counted as failures of the check).
    pub nonfinite: usize,
}

impl AlbedoReport {
    /// `|mean − expected| ≤ tolerance` in every channel and no non-finite weight.
    pub fn passed(&self) -> bool {
        self.nonfinite == 0
            && (0..3).all(|c| (self.mean_weight[c] - self.expected[c]).abs() <= self.tolerance[c])
    }
}

impl fmt::Display for AlbedoReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.passed() { "passed" } else { "FAILED" };
        let d: [f64; 3] = core::array::from_fn(|c| self.mean_weight[c] - self.expected[c]);
        write!(
            f,
            "albedo at wo={:?} {verdict}: mean weight [{:.5}, {:.5}, {:.5}] against the known \
             albedo [{:.5}, {:.5}, {:.5}]: off by [{:+.2e}, {:+.2e}, {:+.2e}], accepted \
             ±[{:.1e}, {:.1e}, {:.1e}] ({} standard errors of [{:.1e}, {:.1e}, {:.1e}]) over {} \
             samples, {} non-finite weights",
            self.wo,
            self.mean_weight[0],
            self.mean_weight[1],
            self.mean_weight[2],
            self.expected[0],
            self.expected[1],
            self.expected[2],
            d[0],
            d[1],
            d[2],
            self.tolerance[0],
            self.tolerance[1],
            self.tolerance[2],
            self.sigmas,
            self.sigma[0],
            self.sigma[1],
            self.sigma[2],
            self.samples,
            self.nonfinite
        )
    }
}

/// The mean sample weight at `wo` against an albedo known from outside the BSDF: 1 for a
/// lossless configuration (white, non-absorbing), or a value the caller derives independently.
///
/// The sampling checks ([`chi_square`](super::chi_square), [`furnace`](super::furnace)) compare a
/// BSDF with itself: `sample` against `pdf`, the weight against `eval / pdf`, the weight's mean
/// against the upper bound 1. A BSDF whose `eval` and sample weight are both off by the same
/// factor (a missing normalisation, a colour applied twice) passes all of them unless the
/// factor pushes the mean above 1; this check catches it, with a tolerance of
/// [`AlbedoConfig::sigmas`] standard errors from the weights' sample variance.
pub fn albedo<B: Bsdf>(bsdf: &B, wo: Vec3, expected: Vec3, cfg: &AlbedoConfig) -> AlbedoReport {
    let n = cfg.samples.max(2);
    let mut rng = Pcg32::new(cfg.seed, 0xa1b);
    let (mut sum, mut sum2) = ([0.0f64; 3], [0.0f64; 3]);
    let mut nonfinite = 0usize;
    for _ in 0..n {
        let uc = rng.f32();
        let u = rng.vec2();
        let Some(s) = bsdf.sample(wo, uc, u) else {
            continue;
        };
        if !s.weight.is_finite() {
            nonfinite += 1;
            continue;
        }
        for c in 0..3 {
            let w = s.weight[c] as f64;
            sum[c] += w;
            sum2[c] += w * w;
        }
    }
    let nf = n as f64;
    let exp = [expected.x as f64, expected.y as f64, expected.z as f64];
    let mean: [f64; 3] = core::array::from_fn(|c| sum[c] / nf);
    // Unbiased sample variance of the weights; the standard error of their mean.
    let sigma: [f64; 3] = core::array::from_fn(|c| {
        let var = ((sum2[c] - nf * mean[c] * mean[c]) / (nf - 1.0)).max(0.0);
        (var / nf).sqrt()
    });
    let tolerance: [f64; 3] =
        core::array::from_fn(|c| cfg.sigmas * sigma[c] + 1e-6 * exp[c].abs() + 1e-7);
    AlbedoReport {
        wo,
        samples: n,
        expected: exp,
        mean_weight: mean,
        sigma,
        sigmas: cfg.sigmas,
        tolerance,
        nonfinite,
    }
}
