//! Reciprocity: `eval(wo, wi)/|wi_z| = eval(wi, wo)/|wo_z|`.

use super::furnace::rel_err;
use super::rng::Pcg32;
use crate::bsdf::Bsdf;
use glam::Vec3;
use std::fmt;

/// Outcome of [`reciprocity`].
#[derive(Clone, Debug)]
pub struct ReciprocityReport {
    /// Pairs evaluated (pairs with a direction within 1e-3 of the horizon are skipped).
    pub pairs: usize,
    /// Pairs with a non-zero value in either order.
    pub nonzero_pairs: usize,
    /// Largest relative difference of `f` between the two orders.
    pub max_rel_error: f64,
    /// The worst pair `(wo, wi)`.
    pub worst: (Vec3, Vec3),
    /// Non-finite evaluations.
    pub nonfinite: usize,
    /// Tolerance used.
    pub tolerance: f64,
}

impl ReciprocityReport {
    /// `max_rel_error ≤ tolerance`, some pairs non-zero, nothing non-finite.
    pub fn passed(&self) -> bool {
        self.max_rel_error <= self.tolerance && self.nonfinite == 0 && self.nonzero_pairs > 0
    }
}

impl fmt::Display for ReciprocityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "reciprocity: {} pairs ({} non-zero), max rel err {:.2e} (tol {:.0e}) at wo={:?} wi={:?}, non-finite {}",
            self.pairs,
            self.nonzero_pairs,
            self.max_rel_error,
            self.tolerance,
            self.worst.0,
            self.worst.1,
            self.nonfinite
        )
    }
}

/// `f(wo, wi) = f(wi, wo)` (as `eval/|cos θ_i|`) over `pairs` random direction pairs on the
/// whole sphere.
pub fn reciprocity<B: Bsdf>(
    bsdf: &B,
    pairs: usize,
    seed: u64,
    tolerance: f64,
) -> ReciprocityReport {
    let mut rng = Pcg32::new(seed, 0x2ec);
    let mut rep = ReciprocityReport {
        pairs: 0,
        nonzero_pairs: 0,
        max_rel_error: 0.0,
        worst: (Vec3::ZERO, Vec3::ZERO),
        nonfinite: 0,
        tolerance,
    };
    for _ in 0..pairs {
        let wo = rng.sphere();
        let wi = rng.sphere();
        if wo.z.abs() < 1e-3 || wi.z.abs() < 1e-3 {
            continue;
        }
        rep.pairs += 1;
        let a = bsdf.eval(wo, wi) / wi.z.abs();
        let b = bsdf.eval(wi, wo) / wo.z.abs();
        if !a.is_finite() || !b.is_finite() {
            rep.nonfinite += 1;
            continue;
        }
        if a.max_element() > 0.0 || b.max_element() > 0.0 {
            rep.nonzero_pairs += 1;
        }
        for c in 0..3 {
            let e = rel_err(a[c] as f64, b[c] as f64);
            if e > rep.max_rel_error {
                rep.max_rel_error = e;
                rep.worst = (wo, wi);
            }
        }
    }
    rep
}
