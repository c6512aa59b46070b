//! The BSDF of a tube hit of the explicit-yarn reference.

use glam::{Vec2, Vec3};
use woven_core::reference::shading::ExplicitYarnBsdf;
use woven_core::{Bsdf, BsdfSample};

/// The BSDF at one tube hit (local tube frame): the woven-core [`ExplicitYarnBsdf`] restricted
/// to directions on which the shading and the geometric normal agree about the side.
#[derive(Clone, Copy, Debug)]
pub struct ExplicitYarnHit<'a> {
    /// The entry/exit BSDF (attenuation already fixed by the segment length).
    pub bsdf: ExplicitYarnBsdf<'a>,
    /// The geometric normal in the local frame.
    pub ng: Vec3,
}

impl ExplicitYarnHit<'_> {
    /// True when `w` lies on the same side of the shading and the geometric normal.
    #[inline]
    fn consistent(&self, w: Vec3) -> bool {
        (w.z > 0.0) == (w.dot(self.ng) > 0.0)
    }
}

impl Bsdf for ExplicitYarnHit<'_> {
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.consistent(wi) {
            self.bsdf.eval(wo, wi)
        } else {
            Vec3::ZERO
        }
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.consistent(wi) {
            self.bsdf.pdf(wo, wi)
        } else {
            0.0
        }
    }

    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.bsdf
            .sample(wo, uc, u)
            .filter(|s| self.consistent(s.wi))
    }
}
