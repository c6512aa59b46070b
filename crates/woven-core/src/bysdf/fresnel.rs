//! Dielectric Fresnel reflectance and the diffusion-dipole albedo inversion used by the body
//! reflection lobe (docs/model.md §5.2, §5.4).

use crate::math::{exp, safe_sqrt, sqrt};

/// Unpolarised dielectric Fresnel reflectance (docs/model.md §5.2) for a direction at `|cos| = c`
/// to the (micro)normal on the outside of an interface with relative index `eta` (inside over
/// outside). Total internal reflection (only possible for `eta < 1`) gives 1.
#[inline]
pub(crate) fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let c = cos_i.abs().min(1.0);
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let ct = safe_sqrt(1.0 - sin2_t);
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

/// Diffuse Fresnel reflectance `F_dr(η)` (polynomial fit, docs/model.md §5.4), clamped to `[0, 1]`.
#[inline]
pub(crate) fn diffuse_fresnel(eta: f32) -> f32 {
    (-1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta).clamp(0.0, 1.0)
}

/// Total diffuse reflectance of the classical dipole, `R_d(α')` (docs/model.md §5.4, \[C\]).
#[inline]
pub(crate) fn dipole_albedo(alpha_prime: f32, eta: f32) -> f32 {
    let fdr = diffuse_fresnel(eta).min(0.999_999);
    let a = (1.0 + fdr) / (1.0 - fdr);
    let s = sqrt(3.0 * (1.0 - alpha_prime).max(0.0));
    0.5 * alpha_prime * (1.0 + exp(-(4.0 / 3.0) * a * s)) * exp(-s)
}

/// Inverse of [`dipole_albedo`]: the reduced single-scattering albedo `α' ∈ [0, 1]` whose dipole
/// albedo is `rho ∈ [0, 1]` (bisection; `R_d` is monotone). Done once per material.
pub(crate) fn invert_dipole_albedo(rho: f32, eta: f32) -> f32 {
    let rho = rho.clamp(0.0, 1.0);
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if dipole_albedo(mid, eta) < rho {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
/// The KZP*24 code's 17-entry table of `α'` at `ρ = j / 15.99` (docs/model.md §5.4), kept as a
/// regression reference for [`invert_dipole_albedo`].
pub(crate) const CODE_ALPHA_PRIME_TABLE: [f32; 17] = [
    0.000100004,
    0.469488,
    0.690852,
    0.815799,
    0.889138,
    0.93232,
    0.958012,
    0.973687,
    0.983534,
    0.989866,
    0.993985,
    0.996656,
    0.998344,
    0.999345,
    0.999853,
    0.9999,
    1.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_limits() {
        // Normal incidence: ((η − 1)/(η + 1))².
        let f0 = fresnel_dielectric(1.0, 1.5);
        assert!((f0 - 0.04).abs() < 1e-6, "{f0}");
        assert!((fresnel_dielectric(1e-6, 1.5) - 1.0).abs() < 1e-3);
        assert_eq!(fresnel_dielectric(0.1, 1.0 / 1.5), 1.0);
    }
}
