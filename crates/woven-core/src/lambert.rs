//! The Lambertian reference BSDF: the yardstick for the woven material's cost and a known-good
//! input for the test harness.

use crate::bsdf::{Bsdf, BsdfSample, unit_direction};
use crate::math::INV_PI;
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use glam::{Vec2, Vec3};

/// Ideal diffuse reflection, `f = albedo / π`, on the side of the local frame that `wo` is on
/// (two-sided). Directions in the local shading frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lambert {
    /// Reflectance per RGB channel, each in `[0, 1]`.
    pub albedo: Vec3,
}

impl Bsdf for Lambert {
    /// `albedo / π · |cos θ_i|` when `wo` and `wi` are on the same side, else 0.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let wi = unit_direction(wi);
        if wo.z * wi.z > 0.0 {
            self.albedo * (INV_PI * wi.z.abs())
        } else {
            Vec3::ZERO
        }
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let wi = unit_direction(wi);
        if wo.z * wi.z > 0.0 {
            cosine_hemisphere_pdf(wi.z.abs())
        } else {
            0.0
        }
    }

    #[inline]
    fn sample(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let mut wi = sample_cosine_hemisphere(u);
        if wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let pdf = cosine_hemisphere_pdf(wi.z.abs());
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.albedo,
            pdf,
            delta: false,
        })
    }
}
