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
    /// solid-angle density `pdf`: weight `f / pdf`. `None` unless `pdf` is positive and finite,
    /// so no caller divides by zero or carries a NaN.
    #[inline(always)]
    pub fn from_eval(wi: Vec3, f: Vec3, pdf: f32) -> Option<BsdfSample> {
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: f / pdf,
            pdf,
            delta: false,
        })
    }
}

/// A bidirectional scattering distribution function in a local frame.
pub trait Bsdf {
    /// `f(wo, wi) · |cos θ_i|` (the cosine is folded in), RGB.
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3;
    /// Solid-angle density with which [`Bsdf::sample`] produces `wi` (0 for delta lobes).
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32;
    /// Sample `wi` from two random numbers: `uc` picks a lobe, `u` the direction in it.
    /// `None` when no direction could be produced (e.g. a microfacet sample below the horizon).
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample>;
}
