//! The dielectric BSDF: a rough (GGX) or smooth interface between two media.

use glam::{Vec2, Vec3};
use woven_core::{Bsdf, BsdfSample};

use woven_core::Ggx;

use super::microfacet::{SMOOTH_ALPHA, fresnel_dielectric};
use super::specular::{reflect, refract, upper};

/// A dielectric interface (rough GGX or smooth), reflection and refraction with Fresnel
/// weights; the `+z` side is outside. Radiance transport: refraction scales by `1/η²`
/// (pbrt-v4 `DielectricBxDF`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricBsdf {
    /// IOR inside / outside (> 0, ≠ 1 for a visible interface).
    pub eta: f32,
    /// GGX `α`; below [`SMOOTH_ALPHA`] both lobes are delta lobes.
    pub alpha: f32,
}

impl DielectricBsdf {
    /// True for a smooth interface (`α` below [`SMOOTH_ALPHA`]) or no interface at all
    /// (`η = 1`): delta lobes only.
    #[inline(always)]
    pub fn is_delta(&self) -> bool {
        self.alpha < SMOOTH_ALPHA || self.eta == 1.0
    }

    /// Generalised half vector on the `+z` side, and the relative IOR `η'` of the pair.
    #[inline]
    fn half(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f32, bool)> {
        let reflect = wo.z * wi.z > 0.0;
        let etap = if reflect {
            1.0
        } else if wo.z > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        };
        let wm = wi * etap + wo;
        if wo.z == 0.0 || wi.z == 0.0 || wm.length_squared() == 0.0 {
            return None;
        }
        let mut wm = wm.normalize();
        if wm.z < 0.0 {
            wm = -wm;
        }
        // Discard back-facing microfacets.
        if wm.dot(wi) * wi.z < 0.0 || wm.dot(wo) * wo.z < 0.0 {
            return None;
        }
        Some((wm, etap, reflect))
    }
}

impl Bsdf for DielectricBsdf {
    /// Microfacet reflection + refraction `f · |cos θi|`; 0 for a smooth interface.
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.is_delta() {
            return Vec3::ZERO;
        }
        let Some((wm, etap, refl)) = self.half(wo, wi) else {
            return Vec3::ZERO;
        };
        let g = Ggx::isotropic(self.alpha);
        let f = fresnel_dielectric(wo.dot(wm), self.eta);
        if refl {
            let v = g.d(wm) * g.g(wo, wi) * f / (4.0 * wo.z.abs());
            Vec3::splat(v)
        } else {
            let denom = wi.dot(wm) + wo.dot(wm) / etap;
            let denom = denom * denom;
            let v = g.d(wm) * g.g(wo, wi) * (1.0 - f) * (wi.dot(wm) * wo.dot(wm)).abs()
                / (wo.z.abs() * denom);
            // Radiance: divide by η'².
            Vec3::splat(v / (etap * etap))
        }
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() {
            return 0.0;
        }
        let Some((wm, etap, refl)) = self.half(wo, wi) else {
            return 0.0;
        };
        let g = Ggx::isotropic(self.alpha);
        let r = fresnel_dielectric(wo.dot(wm), self.eta);
        let t = 1.0 - r;
        if refl {
            g.d_visible(upper(wo), wm) / (4.0 * wo.dot(wm).abs()) * r / (r + t)
        } else {
            let denom = wi.dot(wm) + wo.dot(wm) / etap;
            let dwm_dwi = wi.dot(wm).abs() / (denom * denom);
            g.d_visible(upper(wo), wm) * dwm_dwi * t / (r + t)
        }
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let n = Vec3::new(0.0, 0.0, wo.z.signum());
        let etap_o = if wo.z > 0.0 { self.eta } else { 1.0 / self.eta };
        if self.is_delta() {
            let r = fresnel_dielectric(wo.z, self.eta);
            let t = 1.0 - r;
            // `t == 0` (total internal reflection) reflects for every `uc` in [0, 1].
            if t <= 0.0 || uc < r / (r + t) {
                let wi = Vec3::new(-wo.x, -wo.y, wo.z);
                return Some(BsdfSample {
                    wi,
                    weight: Vec3::ONE,
                    pdf: r / (r + t),
                    delta: true,
                });
            }
            let wi = refract(wo, n, etap_o)?;
            return Some(BsdfSample {
                wi,
                weight: Vec3::splat(1.0 / (etap_o * etap_o)),
                pdf: t / (r + t),
                delta: true,
            });
        }
        let g = Ggx::isotropic(self.alpha);
        // Visible normal on the +z side (the formulas below take cosines w.r.t. +z = outside).
        let wm = g.sample_visible(upper(wo), u);
        let c = wo.dot(wm);
        let r = fresnel_dielectric(c, self.eta);
        let t = 1.0 - r;
        let wi = if t <= 0.0 || uc < r / (r + t) {
            let wi = reflect(wo, wm);
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            wi
        } else {
            let (nn, e) = if c > 0.0 {
                (wm, self.eta)
            } else {
                (-wm, 1.0 / self.eta)
            };
            let wi = refract(wo, nn, e)?;
            if wi.z * wo.z >= 0.0 {
                return None;
            }
            wi
        };
        let pdf = self.pdf(wo, wi);
        if !(pdf > 0.0) {
            return None;
        }
        BsdfSample::from_eval(wi, self.eval(wo, wi), pdf)
    }
}
