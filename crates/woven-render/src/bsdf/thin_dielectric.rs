//! The thin dielectric BSDF: a slab of glass with both faces parallel.

use glam::{Vec2, Vec3};
use woven_core::{Bsdf, BsdfSample};

use super::microfacet::fresnel_dielectric;

/// A thin dielectric slab (window glass): specular reflection and straight-through
/// transmission, with the inter-reflections inside the slab summed (pbrt-v4
/// `ThinDielectricBxDF`). Both lobes are delta lobes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectricBsdf {
    /// IOR of the slab (> 0).
    pub eta: f32,
}

impl Bsdf for ThinDielectricBsdf {
    /// Always 0 (delta lobes only).
    fn eval(&self, _wo: Vec3, _wi: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f32 {
        0.0
    }

    fn sample(&self, wo: Vec3, uc: f32, _u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let mut r = fresnel_dielectric(wo.z.abs(), self.eta);
        let mut t = 1.0 - r;
        if r < 1.0 {
            r += t * t * r / (1.0 - r * r);
            t = 1.0 - r;
        }
        // `t == 0` reflects for every `uc` in [0, 1].
        if t <= 0.0 || uc < r / (r + t) {
            Some(BsdfSample {
                wi: Vec3::new(-wo.x, -wo.y, wo.z),
                weight: Vec3::ONE,
                pdf: r / (r + t),
                delta: true,
            })
        } else {
            Some(BsdfSample {
                wi: -wo,
                weight: Vec3::ONE,
                pdf: t / (r + t),
                delta: true,
            })
        }
    }
}
