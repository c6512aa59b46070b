//! The per-hit BSDFs of the renderer's materials, as one closed enum implementing
//! [`woven_core::Bsdf`] in the local shading frame (`z` = shading normal; `wo`, `wi` point away
//! from the surface; `eval` returns `f · |cos θi|`).

mod conductor;
mod dielectric;
mod explicit_yarn;
pub mod microfacet;
mod specular;
mod thin_dielectric;

use glam::{Vec2, Vec3};
use woven_core::Lambert;
use woven_core::YarnPoint;
use woven_core::{Bsdf, BsdfSample};

pub use conductor::ConductorBsdf;
pub use dielectric::DielectricBsdf;
pub use explicit_yarn::ExplicitYarnHit;
pub use thin_dielectric::ThinDielectricBsdf;

use microfacet::fresnel_conductor;

/// The BSDF of one surface hit: a closed enum, dispatched by `match`. It borrows the material
/// it came from (the woven BYSDF reads its lobe tables there).
// Built once per hit on the stack; boxing the woven variant would allocate per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum HitBsdf<'a> {
    /// Ideal diffuse reflection.
    Lambert(Lambert),
    /// Rough or smooth conductor.
    Conductor(ConductorBsdf),
    /// Rough or smooth dielectric interface.
    Dielectric(DielectricBsdf),
    /// Thin dielectric slab.
    ThinDielectric(ThinDielectricBsdf),
    /// A point on an implicit woven yarn: the four-lobe BYSDF (woven-core).
    Woven(YarnPoint<'a>),
    /// A tube hit of the explicit-yarn reference (entry or exit vertex, docs/model.md §5.11).
    ExplicitYarn(ExplicitYarnHit<'a>),
}

// The woven yarn point carries its whole yarn hit (frames, phases) for the shadow test and the
// debug AOVs; everything else fits in 32 bytes.
const _: () = assert!(std::mem::size_of::<HitBsdf>() <= 336);

impl HitBsdf<'_> {
    /// True when the BSDF has only delta lobes (next-event estimation is pointless).
    #[inline(always)]
    pub fn is_delta(&self) -> bool {
        match self {
            HitBsdf::Lambert(_) => false,
            HitBsdf::Conductor(c) => c.is_delta(),
            HitBsdf::Dielectric(d) => d.is_delta(),
            HitBsdf::ThinDielectric(_) => true,
            HitBsdf::Woven(_) | HitBsdf::ExplicitYarn(_) => false,
        }
    }

    /// A reflectance estimate for the albedo AOV; `None` for BSDFs without a closed form (the
    /// woven BYSDF), whose AOV takes the first BSDF sample's weight instead (an unbiased
    /// one-sample estimate of the directional albedo, averaged over the pixel's samples).
    #[inline(always)]
    pub fn albedo(&self) -> Option<Vec3> {
        match self {
            HitBsdf::Lambert(l) => Some(l.albedo),
            HitBsdf::Conductor(c) => Some(fresnel_conductor(1.0, c.eta, c.k)),
            HitBsdf::Dielectric(_) | HitBsdf::ThinDielectric(_) => Some(Vec3::ONE),
            HitBsdf::Woven(_) | HitBsdf::ExplicitYarn(_) => None,
        }
    }
}

impl Bsdf for HitBsdf<'_> {
    #[inline(always)]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            HitBsdf::Lambert(b) => b.eval(wo, wi),
            HitBsdf::Conductor(b) => b.eval(wo, wi),
            HitBsdf::Dielectric(b) => b.eval(wo, wi),
            HitBsdf::ThinDielectric(b) => b.eval(wo, wi),
            HitBsdf::Woven(b) => b.eval(wo, wi),
            HitBsdf::ExplicitYarn(b) => b.eval(wo, wi),
        }
    }

    #[inline(always)]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            HitBsdf::Lambert(b) => b.pdf(wo, wi),
            HitBsdf::Conductor(b) => b.pdf(wo, wi),
            HitBsdf::Dielectric(b) => b.pdf(wo, wi),
            HitBsdf::ThinDielectric(b) => b.pdf(wo, wi),
            HitBsdf::Woven(b) => b.pdf(wo, wi),
            HitBsdf::ExplicitYarn(b) => b.pdf(wo, wi),
        }
    }

    #[inline(always)]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        match self {
            HitBsdf::Lambert(b) => b.sample(wo, uc, u),
            HitBsdf::Conductor(b) => b.sample(wo, uc, u),
            HitBsdf::Dielectric(b) => b.sample(wo, uc, u),
            HitBsdf::ThinDielectric(b) => b.sample(wo, uc, u),
            HitBsdf::Woven(b) => b.sample(wo, uc, u),
            HitBsdf::ExplicitYarn(b) => b.sample(wo, uc, u),
        }
    }
}
