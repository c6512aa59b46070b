//! The BSDF interface shared by the woven BYSDF, the Lambertian reference, the renderer's
//! materials and the test harness (`woven_core::testing`, feature `testing`).
//!
//! Directions are unit vectors in the implementor's local frame — for every BSDF in woven the
//! local shading frame of the surface hit (`z` = shading normal, see [`crate::frame`]) — and
//! point away from the surface: `wo` towards the camera, `wi` towards the light.
//! Implementations are plain structs used through generics or closed enums: no `dyn` per sample.

use glam::{Vec2, Vec3};

/// One sampled direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// The sampled direction towards the light (unit, local frame).
    pub wi: Vec3,
    /// `eval(wo, wi) / pdf` (for a delta lobe: the lobe's weight, its reflectance or transmittance).
    pub weight: Vec3,
    /// Solid-angle density of `wi` (for a delta lobe: the discrete probability of choosing it).
    pub pdf: f32,
    /// True when `wi` comes from a delta (specular) lobe: `eval` and `pdf` are zero for it.
    pub delta: bool,
}

impl BsdfSample {
    /// The sample of a non-delta lobe at `wi` from its `eval` value `f` (`f · |cos θ_i|`) and
    /// solid-angle density `pdf`: weight `f / pdf`. `None` unless `pdf` is positive and finite
    /// and the weight is finite: a sample whose pdf underflowed (a subnormal density under a
    /// finite `f`, whose quotient overflows) is discarded, so no caller divides by zero or
    /// carries an infinity or a NaN.
    #[inline(always)]
    pub fn from_eval(wi: Vec3, f: Vec3, pdf: f32) -> Option<BsdfSample> {
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let weight = f / pdf;
        if !weight.is_finite() {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight,
            pdf,
            delta: false,
        })
    }
}

/// A bidirectional scattering distribution function in a local frame.
///
/// # The per-hit contract
///
/// - **Frame.** `wo` and `wi` are in the implementor's local frame: for woven's BSDFs the local
///   shading frame of the hit (`z` = shading normal, [`Frame`](crate::Frame)), `wo` towards the
///   camera (previous path vertex), `wi` towards the light (next path vertex), both pointing
///   away from the surface.
/// - **Unit vectors.** Both directions are unit vectors. woven's implementations
///   ([`YarnPoint`](crate::YarnPoint), [`Lambert`](crate::Lambert)) normalise a direction whose
///   squared length is off 1 by more than `1e-4` (one dot product per call; a unit input passes
///   through unchanged, bit for bit), so a slightly or grossly non-unit direction gives the
///   values of its unit direction (to the rounding of the normalisation); a zero or non-finite
///   direction gives `eval = 0`, `pdf = 0`, `sample = None`. Normalising (rather than only a `debug_assert!`) keeps a release build
///   from returning negative values or infinite weights for input another renderer produced.
/// - **The cosine.** [`Bsdf::eval`] returns `f(wo, wi) · |cos θ_i|` with the cosine taken
///   against the BSDF's own lobe normal. For the Lambertian that is the shading normal (`z`);
///   for a woven [`YarnPoint`](crate::YarnPoint) it is the **fibre normal**
///   `YarnPoint::frame().n` (the lobes live in the fibre frame), not the shading normal. A
///   renderer that checks reciprocity must divide by that cosine: `eval(wo, wi) / |wi · n_f|`
///   equals `eval(wi, wo) / |wo · n_f|`, whereas dividing by `|wi_z|`, `|wo_z|` does not.
/// - **Samples.** [`Bsdf::sample`] takes `uc` in `[0, 1]` and `u` in the closed square
///   `[0, 1]²` (corners and edges included, as the first points of Sobol and Halton sequences
///   are). A returned sample has a unit `wi`, `pdf > 0` and finite, and a finite weight
///   `eval(wo, wi) / pdf`; a sample whose pdf underflows is discarded
///   ([`BsdfSample::from_eval`]), so a weight is never infinite.
pub trait Bsdf {
    /// `f(wo, wi) · |cos θ_i|` (the cosine, against the lobe normal, is folded in), RGB.
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3;
    /// Solid-angle density with which [`Bsdf::sample`] produces `wi` (0 for delta lobes).
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32;
    /// Sample `wi` from two random numbers: `uc ∈ [0, 1]` picks a lobe, `u ∈ [0, 1]²` the
    /// direction in it. `None` when no direction could be produced (e.g. a microfacet sample
    /// below the horizon).
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample>;
}

/// `v` when its squared length is within `1e-4` of 1 (bit for bit), else `v / |v|`; a zero,
/// non-finite or overflowing `v` gives the zero vector (for which every BSDF here returns zero
/// values and no sample). The unit-input guard of the [`Bsdf`] contract.
#[inline(always)]
pub(crate) fn unit_direction(v: Vec3) -> Vec3 {
    let l2 = v.length_squared();
    if (l2 - 1.0).abs() <= 1e-4 {
        v
    } else if l2 > 0.0 && l2.is_finite() {
        v * (1.0 / crate::math::sqrt(l2))
    } else {
        Vec3::ZERO
    }
}
