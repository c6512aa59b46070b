//! The per-hit BSDFs of the renderer's materials, as one closed enum implementing
//! [`woven_core::Bsdf`] in the local shading frame (`z` = shading normal; `wo`, `wi` point away
//! from the surface; `eval` returns `f · |cos θi|`).

pub mod microfacet;

use glam::{Vec2, Vec3};
use woven_core::Lambert;
use woven_core::YarnPoint;
use woven_core::{Bsdf, BsdfSample};

use crate::explicit_yarn::ExplicitYarnHit;
use microfacet::{SMOOTH_ALPHA, fresnel_conductor, fresnel_dielectric};
use woven_core::Ggx;

/// Mirror `w` about the normal `n`: `−w + 2 (w·n) n`.
#[inline]
fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    -w + n * (2.0 * w.dot(n))
}

/// `w` mirrored to the `+z` side (the side woven-core's [`Ggx`] takes its view direction on).
#[inline]
fn upper(w: Vec3) -> Vec3 {
    if w.z < 0.0 { -w } else { w }
}

/// Refract `w` (pointing away) through a surface with normal `n` (on `w`'s side) and relative
/// IOR `eta` = transmitted-side / incident-side; `None` under total internal reflection.
#[inline]
fn refract(w: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = w.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-w / eta + n * (cos_i / eta - cos_t))
}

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
        if self.alpha < SMOOTH_ALPHA || wo.z * wi.z <= 0.0 {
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
        if self.alpha < SMOOTH_ALPHA {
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
        if self.alpha < SMOOTH_ALPHA || self.eta == 1.0 {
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
        if self.alpha < SMOOTH_ALPHA || self.eta == 1.0 {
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
        if self.alpha < SMOOTH_ALPHA || self.eta == 1.0 {
            let r = fresnel_dielectric(wo.z, self.eta);
            let t = 1.0 - r;
            if uc < r / (r + t) {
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
        let wi = if uc < r / (r + t) {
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
        if uc < r / (r + t) {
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
    /// A tube hit of the explicit-yarn reference (entry or exit vertex, model.md §5.11).
    ExplicitYarn(ExplicitYarnHit<'a>),
}

// The woven yarn point carries its whole yarn hit (frames, phases) for the shadow test and the
// debug AOVs; everything else fits in 32 bytes.
const _: () = assert!(std::mem::size_of::<HitBsdf>() <= 320);

impl HitBsdf<'_> {
    /// True when the BSDF has only delta lobes (next-event estimation is pointless).
    #[inline(always)]
    pub fn is_delta(&self) -> bool {
        match self {
            HitBsdf::Lambert(_) => false,
            HitBsdf::Conductor(c) => c.alpha < SMOOTH_ALPHA,
            HitBsdf::Dielectric(d) => d.alpha < SMOOTH_ALPHA || d.eta == 1.0,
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
