//! The conductor BSDF: rough (GGX) or smooth metal.

use glam::{Vec2, Vec3};
use woven_core::{Bsdf, BsdfSample};

use woven_core::Ggx;

use super::microfacet::{SMOOTH_ALPHA, fresnel_conductor};
use super::specular::reflect;

/// A rough (GGX) or smooth conductor: reflection only, two-sided (mirrors to `wo`'s side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConductorBsdf {
    /// Real part of the complex IOR per RGB channel.
    pub eta: Vec3,
    /// Imaginary part (extinction) per RGB channel.
    pub k: Vec3,
    /// GGX `α`; below [`SMOOTH_ALPHA`] the lobe is a perfect mirror (delta).
    pub alpha: f32,
}

impl ConductorBsdf {
    /// True for a perfect mirror (`α` below [`SMOOTH_ALPHA`]): one delta lobe.
    #[inline(always)]
    pub fn is_delta(&self) -> bool {
        self.alpha < SMOOTH_ALPHA
    }

    /// `(f · |cos θi|, pdf)` of the rough lobe for `wo`, `wi` on the `+z` side (the caller
    /// mirrors them there): the half vector, `D` and `Λ(wo)` computed once for both. The same
    /// operations, in the same order, as [`Bsdf::eval`] and [`Bsdf::pdf`] apart (so the results
    /// are the same to the bit).
    #[inline]
    fn eval_pdf_upper(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let wm = (wo + wi).normalize_or_zero();
        if wm == Vec3::ZERO {
            return (Vec3::ZERO, 0.0);
        }
        let g = Ggx::isotropic(self.alpha);
        let d = g.d(wm);
        let lambda_o = g.lambda(wo);
        let cos_om = wo.dot(wm);
        // D G F / (4 cos θo), G the height-correlated Smith term.
        let f = fresnel_conductor(cos_om.abs(), self.eta, self.k)
            * (d * (1.0 / (1.0 + lambda_o + g.lambda(wi))) / (4.0 * wo.z));
        // The visible-normal density G1(wo) max(0, wo·wm) D / cos θo, times the reflection
        // Jacobian 1 / (4 |wo·wm|).
        let pdf = (1.0 / (1.0 + lambda_o)) * cos_om.max(0.0) * d / wo.z / (4.0 * cos_om.abs());
        (f, pdf)
    }

    /// [`Bsdf::eval`] and [`Bsdf::pdf`] in one call (next-event estimation with MIS needs
    /// both; the shared half vector, `D` and `Λ(wo)` are computed once).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        if self.is_delta() || wo.z * wi.z <= 0.0 {
            return (Vec3::ZERO, 0.0);
        }
        let s = wo.z.signum();
        self.eval_pdf_upper(wo * s, wi * s)
    }
}

impl Bsdf for ConductorBsdf {
    /// `D G F / (4 |cos θo|)` (that is `f · |cos θi|`), 0 for a smooth conductor.
    #[inline(always)]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf(wo, wi).0
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf(wo, wi).1
    }

    #[inline(always)]
    fn sample(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let s = wo.z.signum();
        let wo_u = wo * s;
        if self.is_delta() {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            return Some(BsdfSample {
                wi,
                weight: fresnel_conductor(wo_u.z, self.eta, self.k),
                pdf: 1.0,
                delta: true,
            });
        }
        let g = Ggx::isotropic(self.alpha);
        let wm = g.sample_visible(wo_u, u);
        let wi_u = reflect(wo_u, wm);
        if wi_u.z <= 0.0 {
            return None;
        }
        let wi = wi_u * s;
        if wo.z * wi.z <= 0.0 {
            return None;
        }
        // `wi * s` is `wi_u` exactly (sign flips), so this is eval(wo, wi) and pdf(wo, wi).
        let (f, pdf) = self.eval_pdf_upper(wo_u, wi_u);
        BsdfSample::from_eval(wi, f, pdf)
    }
}
