//! The BSDF of a tube hit of the explicit-yarn reference.

use glam::{Vec2, Vec3};
use woven_core::reference::shading::ExplicitYarnBsdf;
use woven_core::{Bsdf, BsdfSample};

/// The BSDF at one tube hit (local shading frame: `z` = the shading normal — the interpolated
/// tube normal, or the perturbed fibre normal of the faithful reference): the woven-core
/// [`ExplicitYarnBsdf`] with the side of every direction made that of the geometric normal.
///
/// A lobe of the shading frame can send a direction to the other side of the wall than its
/// own meaning (a reflection, `wi_z > 0`, that points into the tube, `wi · n_g < 0`; a
/// refraction that stays outside). Such a direction is mirrored across the wall's plane
/// (`M w = w − 2 (w·n_g) n_g`), which puts it on the lobe's side and keeps the solid angle:
/// `f'(wi) = f(wi) [wi consistent] + f(M wi) [M wi not consistent]`, the same for the pdf.
/// So no path crosses a wall the wrong way, nothing is lost (the vertex's albedo is the
/// shading-frame BSDF's), and `sample`, `pdf` and `eval` stay exactly consistent.
#[derive(Clone, Copy, Debug)]
pub struct ExplicitYarnHit<'a> {
    /// The entry/exit BSDF (attenuation and AO already fixed).
    pub bsdf: ExplicitYarnBsdf<'a>,
    /// The geometric normal in the local frame (unit).
    pub ng: Vec3,
}

impl ExplicitYarnHit<'_> {
    /// True when `w` lies on the same side of the shading and the geometric normal.
    #[inline]
    fn consistent(&self, w: Vec3) -> bool {
        (w.z > 0.0) == (w.dot(self.ng) > 0.0)
    }

    /// `w` mirrored across the geometric tangent plane.
    #[inline]
    fn mirror(&self, w: Vec3) -> Vec3 {
        w - self.ng * (2.0 * w.dot(self.ng))
    }

    /// `eval` and `pdf` of the folded BSDF (type docs).
    #[inline]
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (mut f, mut pdf) = (Vec3::ZERO, 0.0);
        if self.consistent(wi) {
            (f, pdf) = self.bsdf.eval_pdf(wo, wi);
        }
        let m = self.mirror(wi);
        if !self.consistent(m) {
            let (fm, pm) = self.bsdf.eval_pdf(wo, m);
            f += fm;
            pdf += pm;
        }
        (f, pdf)
    }
}

impl Bsdf for ExplicitYarnHit<'_> {
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf(wo, wi).0
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf(wo, wi).1
    }

    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let s = self.bsdf.sample(wo, uc, u)?;
        let wi = if self.consistent(s.wi) {
            s.wi
        } else {
            self.mirror(s.wi)
        };
        let (f, pdf) = self.eval_pdf(wo, wi);
        BsdfSample::from_eval(wi, f, pdf)
    }
}
