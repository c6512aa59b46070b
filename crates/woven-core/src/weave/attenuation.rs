//! Double-layer attenuation of the forward lobes (paper §5.2, Eq. 4; docs/model.md §6).
//!
//! The surface model has no exit point, so Beer–Lambert's distance is replaced by `R·G(s)`:
//! `τ(s) = exp(−σ R G(s))`, `G(s) = ln(2 − |s|)` — strongest on the axis (`G(0) = ln 2`), none at
//! the silhouette (`G(±1) = 0`). The "double layer" multiplies in the other family's factor where
//! it is present at the same UV (the thin-cloth reading, docs/model.md §6). The specular and the
//! body forward lobes have their own extinctions `σ_S`, `σ_B`.
//!
//! ## How it is evaluated
//!
//! [`double_layer`] (with [`transmittance`] and [`path_factor`]) transcribes Eq. 4 literally,
//! one `exp` and one `ln` per layer; it is the reference. [`forward`] computes the same two
//! attenuations per yarn point with the algebra done once: the two layers' factors multiply, so
//! each `τ` is one exponential of the summed optical depth
//! `σR · (R G(s) + R_o G(s_o)) / R`, the depth shared by `τ_S` and `τ_B`; both layers' `G` come
//! from one lane-parallel polynomial `ln` on `[1, 2]` and both exponentials from one
//! lane-parallel polynomial `exp` (no libm call; within 4e-6 relative of the reference, the
//! woven material tests).

use super::hit::YarnHit;
use crate::math;

/// The attenuations `(τ_S, τ_B)` of the specular and body forward lobes at a yarn hit, for
/// extinctions given times the hit yarn's radius (`σ_S R`, `σ_B R`, dimensionless): the hit
/// yarn's layer, times the other family's where it is present and `double_layer` is on.
#[inline(always)]
pub(crate) fn forward(
    hit: &YarnHit,
    double_layer: bool,
    sigma_spec_r: f32,
    sigma_body_r: f32,
) -> (f32, f32) {
    // `if` rather than `f32::max`/`min` here and below: the same value for every input, NaN
    // included, without the NaN fix-up sequence.
    let r = if hit.radius > 1e-30 {
        hit.radius
    } else {
        1e-30
    };
    let both = double_layer && hit.other_present;
    // Both layers' `G` in one `math::ln_1_2_pair` (two SSE lanes, bit-identical to two
    // `ln_1_2`).
    let x = |s: f32| 2.0 - if s.abs() < 1.0 { s.abs() } else { 1.0 };
    let (g, g_other) = math::ln_1_2_pair(x(hit.s), x(hit.s_other));
    let depth_r = if both {
        (hit.radius * g + hit.radius_other * g_other) / r
    } else {
        hit.radius * g / r
    };
    // Both exponentials in one `math::exp_pair` (two SSE lanes; relative error ≲ 3e-7).
    math::exp_pair(-sigma_spec_r * depth_r, -sigma_body_r * depth_r)
}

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

/// The double-layer transmittance at a yarn hit, literally: the hit yarn's `τ` times the other
/// family's where it is present at the same UV.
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

    /// The fast path against the literal transcription at mapped hits (warps and wefts, on the
    /// axis, at the edges, one and two layers): within 2e-5 relative (measured 1.1e-5, at the
    /// optical depth `σR = 40`, where the transcription's own `f32` rounding of `exp` is of that
    /// size; the woven material tests bound the fast path against Eq. 4 in `f64` to 4e-6).
    #[test]
    fn forward_matches_the_transcription() {
        use crate::testing::Pcg32;
        use crate::weave::hit::{MeshPoint, PatternResult};
        use crate::weave::mapping::WeaveGeometry;
        use crate::weave::params::WeaveParams;
        use crate::weave::pattern::WeavePattern;
        let mut prm = WeaveParams::new(WeavePattern::plain(), 4.0, 4.0);
        prm.radius_warp = 0.45;
        prm.radius_weft = 0.3;
        let g = WeaveGeometry::new(prm).unwrap();
        let mut rng = Pcg32::new(6, 1);
        let (mut n, mut both, mut worst) = (0, 0, 0.0f32);
        for _ in 0..4000 {
            let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
            let PatternResult::Yarn(hit) = g.map(&p, glam::Vec3::Z) else {
                continue;
            };
            for (sigma_s_r, sigma_b_r) in [(11.0, 0.6), (2.5, 7.0), (0.0, 40.0)] {
                for layers in [false, true] {
                    let (ts, tb) = forward(&hit, layers, sigma_s_r, sigma_b_r);
                    let mut one = hit;
                    one.other_present &= layers;
                    for (got, sr) in [(ts, sigma_s_r), (tb, sigma_b_r)] {
                        let want = double_layer(&one, sr / hit.radius);
                        worst = worst.max((got - want).abs() / want.max(1e-30));
                    }
                }
            }
            n += 1;
            both += hit.other_present as u32;
        }
        assert!(n > 1000 && both > 100, "{n} hits, {both} with two layers");
        assert!(worst < 2e-5, "worst relative difference {worst:e}");
    }
}
