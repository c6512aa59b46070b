//! Double-layer attenuation of the forward lobes (model.md §6; paper §5.2, Eq. 4).
//!
//! The surface model has no exit point, so Beer–Lambert's distance is replaced by `R·G(s)`:
//! `τ(s) = exp(−σ R G(s))`, `G(s) = ln(2 − |s|)` — strongest on the axis (`G(0) = ln 2`), none at
//! the silhouette (`G(±1) = 0`). The "double layer" multiplies in the other family's factor where
//! it is present at the same UV (thin-cloth reading, model.md §6). `σ` is the caller's choice
//! (separate `σ_S` and `σ_B` for the specular and body forward lobes).

#[cfg(test)]
use super::hit::YarnHit;
#[cfg(test)]
use crate::math;

/// `G(s) = ln(2 − |s|)` (Eq. 4), `s` clamped to `[−1, 1]`.
#[cfg(test)]
#[inline]
pub(crate) fn path_factor(s: f32) -> f32 {
    math::ln(2.0 - s.abs().min(1.0))
}

/// `τ = exp(−σ R G(s))` for extinction `sigma` (per world unit) and yarn radius `radius`.
#[cfg(test)]
#[inline]
pub(crate) fn transmittance(sigma: f32, radius: f32, s: f32) -> f32 {
    math::exp(-sigma * radius * path_factor(s))
}

/// The double-layer transmittance at a yarn hit: the hit yarn's `τ` times the other family's
/// where it is present at the same UV (model.md §6).
#[cfg(test)]
#[inline]
pub(crate) fn double_layer(hit: &YarnHit, sigma: f32) -> f32 {
    let top = transmittance(sigma, hit.radius, hit.s);
    if hit.other_present {
        top * transmittance(sigma, hit.radius_other, hit.s_other)
    } else {
        top
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq4_limits_and_monotonicity() {
        let (sigma, r) = (22.0, 0.5);
        assert!((transmittance(sigma, r, 1.0) - 1.0).abs() < 1e-6);
        assert!((transmittance(sigma, r, -1.0) - 1.0).abs() < 1e-6);
        let axis = transmittance(sigma, r, 0.0);
        // exp(−σR ln 2) = 2^(−σR).
        assert!((axis - 2f32.powf(-sigma * r)).abs() < 1e-6 * axis.max(1e-30));
        let mut prev = axis;
        for k in 1..=100 {
            let t = transmittance(sigma, r, k as f32 / 100.0);
            assert!(t >= prev, "τ must increase with |s|");
            assert!((t - transmittance(sigma, r, -(k as f32) / 100.0)).abs() < 1e-7);
            prev = t;
        }
    }
}
