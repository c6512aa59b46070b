//! The four lobes of the BYSDF in the fibre frame (docs/model.md §5.3–§5.6; paper §5.1, Eq. 2).
//!
//! Each lobe is written for `wo_z > 0` (the `*_up` functions: `f` without the cosine, the lobe's
//! own pdf and sampler). The [`Bsdf`] implementations make every lobe usable on its own (and by
//! the test harness): for `wo_z < 0` both directions are mirrored in `z` first (docs/model.md §5.2),
//! so every lobe is two-sided.

use super::fresnel::fresnel_dielectric;
use super::ggx::{Ggx, reflect};
use crate::bsdf::{Bsdf, BsdfSample};
use crate::math::INV_PI;
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use glam::{Vec2, Vec3};

#[inline(always)]
fn flip_z(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// Shared two-sided wrapper: mirror both directions when `wo` is below the fibre plane.
macro_rules! two_sided_bsdf {
    ($ty:ty) => {
        impl Bsdf for $ty {
            /// `f(wo, wi) · |wi_z|`; both directions mirrored in `z` when `wo_z < 0`.
            #[inline]
            fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
                if wo.z > 0.0 {
                    self.f_up(wo, wi) * wi.z.abs()
                } else if wo.z < 0.0 {
                    self.f_up(flip_z(wo), flip_z(wi)) * wi.z.abs()
                } else {
                    Vec3::ZERO
                }
            }
            #[inline]
            fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
                if wo.z > 0.0 {
                    self.pdf_up(wo, wi)
                } else if wo.z < 0.0 {
                    self.pdf_up(flip_z(wo), flip_z(wi))
                } else {
                    0.0
                }
            }
            #[inline]
            fn sample(&self, wo: Vec3, _uc: f32, u: Vec2) -> Option<BsdfSample> {
                let up = wo.z > 0.0;
                if wo.z == 0.0 {
                    return None;
                }
                let wo_u = if up { wo } else { flip_z(wo) };
                let wi_u = self.sample_up(wo_u, u)?;
                let pdf = self.pdf_up(wo_u, wi_u);
                if pdf.is_nan() || pdf <= 0.0 {
                    return None;
                }
                let weight = self.f_up(wo_u, wi_u) * (wi_u.z.abs() / pdf);
                if !weight.is_finite() {
                    return None;
                }
                let wi = if up { wi_u } else { flip_z(wi_u) };
                Some(BsdfSample {
                    wi,
                    weight,
                    pdf,
                    delta: false,
                })
            }
        }
    };
}

/// `f_x^S`: rough dielectric specular reflection at the entry point (docs/model.md §5.3, \[C\]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpecularReflection {
    /// Colour `k_Sx` (RGB, each in `[0, 1]`).
    pub k: Vec3,
    /// GGX roughness (across, along the fibre).
    pub ggx: Ggx,
    /// Fibre refractive index `η`.
    pub eta: f32,
}

impl SpecularReflection {
    /// `k · F(wo·h) · D(h) · G1(wo) G1(wi) / (4 wo_z wi_z)`, `wo_z > 0`; 0 unless `wi_z > 0`.
    #[inline]
    pub(crate) fn f_up(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.k * self.f_scalar(wo, wi)
    }

    /// The colourless part of [`Self::f_up`].
    #[inline]
    pub(crate) fn f_scalar(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.scalar_pdf_up(wo, wi, self.ggx.g1(wo)).0
    }

    /// [`Self::f_scalar`] and [`Self::pdf_up`] together, with `G1(wo)` given (it depends on
    /// `wo` only, so a path vertex computes it once): one half vector, one `D(h)`. The same
    /// values as the separate functions, bit for bit.
    #[inline(always)]
    pub(crate) fn scalar_pdf_up(&self, wo: Vec3, wi: Vec3, g1_wo: f32) -> (f32, f32) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (0.0, 0.0);
        }
        let h = (wo + wi).normalize();
        let d = self.ggx.d(h);
        let f = fresnel_dielectric(wo.dot(h), self.eta);
        let value = f * d * g1_wo * self.ggx.g1(wi) / (4.0 * wo.z * wi.z);
        (value, visible_reflection_pdf(d, g1_wo, wo, wi, h))
    }

    /// Visible-normal pdf `D_wo(h) / (4 |wi·h|)`, `wo_z > 0`; 0 unless `wi_z > 0`.
    #[inline]
    pub(crate) fn pdf_up(&self, wo: Vec3, wi: Vec3) -> f32 {
        reflection_pdf(&self.ggx, wo, wi)
    }

    /// Sample `wi = reflect(wo, m)`, `m ~ D_wo`; `None` below the fibre plane.
    #[inline]
    pub(crate) fn sample_up(&self, wo: Vec3, u: Vec2) -> Option<Vec3> {
        reflection_sample(&self.ggx, wo, u)
    }
}
two_sided_bsdf!(SpecularReflection);

/// `f_y^S`, surface version: mirrored rough reflection through a thin rough slab
/// (docs/model.md §5.5 \[PROP\]): `wi` is on the far side, `w̃i = (wi_x, wi_y, −wi_z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpecularTransmission {
    /// Colour `k_Sy` (RGB, each in `[0, 1]`).
    pub k: Vec3,
    /// GGX roughness (isotropic in the presets: `α_y` twice).
    pub ggx: Ggx,
    /// Fibre refractive index `η`.
    pub eta: f32,
}

impl SpecularTransmission {
    /// `k (1 − F(wo·h̃))² D(h̃) G1(wo) G1(w̃i) / (4 wo_z |wi_z|)`; 0 unless `wi_z < 0`.
    #[inline]
    pub(crate) fn f_up(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.k * self.f_scalar(wo, wi)
    }

    /// The colourless part of [`Self::f_up`].
    #[inline]
    pub(crate) fn f_scalar(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.scalar_pdf_up(wo, wi, self.ggx.g1(wo)).0
    }

    /// [`Self::f_scalar`] and [`Self::pdf_up`] together, with `G1(wo)` given (as
    /// [`SpecularReflection::scalar_pdf_up`]); the same values as the separate functions.
    #[inline(always)]
    pub(crate) fn scalar_pdf_up(&self, wo: Vec3, wi: Vec3, g1_wo: f32) -> (f32, f32) {
        if wi.z >= 0.0 || wo.z <= 0.0 {
            return (0.0, 0.0);
        }
        let wm = flip_z(wi);
        let h = (wo + wm).normalize();
        let d = self.ggx.d(h);
        let t = 1.0 - fresnel_dielectric(wo.dot(h), self.eta);
        let value = t * t * d * g1_wo * self.ggx.g1(wm) / (4.0 * wo.z * wm.z);
        (value, visible_reflection_pdf(d, g1_wo, wo, wm, h))
    }

    /// `D_wo(h̃) / (4 |w̃i·h̃|)`; 0 unless `wi_z < 0`.
    #[inline]
    pub(crate) fn pdf_up(&self, wo: Vec3, wi: Vec3) -> f32 {
        // The mirrored lobe's density is the reflection density of the mirrored direction.
        reflection_pdf(&self.ggx, wo, flip_z(wi))
    }

    /// Sample `w_r = reflect(wo, m)`, `m ~ D_wo`, and mirror it to the far side.
    #[inline]
    pub(crate) fn sample_up(&self, wo: Vec3, u: Vec2) -> Option<Vec3> {
        reflection_sample(&self.ggx, wo, u).map(flip_z)
    }
}
two_sided_bsdf!(SpecularTransmission);

/// `f_x^B`: body reflection, single scattering plus the dipole's multiple scattering
/// (docs/model.md §5.4, \[C\] with the \[PROP\] blend weight `w = (wo_z + wi_z)/2`), made
/// energy-complete [PROP, this crate]:
///
/// `f = s/π + m · [ (1 − w)/π + (1 − E(μo)) (1 − E(μi)) / (π (1 − E_avg)) ]`
///
/// with `s = α'/8` (the blended single-scattering term `w α'/(4π(μo + μi)) = α'/(8π)`),
/// `E(μ) = 2/3 − μ/2` the directional albedo of `(1 − w)/π`, `E_avg = 1/3` its cosine-weighted
/// mean, and `m = max(R_d − s, 0)`. The second bracket is the Kulla–Conty style reciprocal
/// complement of `(1 − w)/π`, so the bracket has albedo exactly 1 at every `μo` and the lobe's
/// directional albedo is `max(R_d, α'/8)` ≈ the user albedo `ρ_x` for every `wo` (the code's blend
/// alone, `(1 − w) R_d/π + α'/(8π)`, keeps only `R_d (2/3 − μo/2) + α'/8`: 0.39 for white at
/// `μo = 0.8`). Symmetric in `wo`, `wi` (reciprocal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BodyReflection {
    /// Reduced single-scattering albedo `α'` per channel (from the user albedo by
    /// [`super::fresnel::invert_dipole_albedo`]).
    pub alpha_prime: Vec3,
    /// Dipole albedo `R_d(α')` per channel (≈ the user albedo `ρ_x`).
    pub rd: Vec3,
}

impl BodyReflection {
    /// The body reflection for user albedo `rho` (each channel in `[0, 1]`) and index `eta`.
    pub(crate) fn from_albedo(rho: Vec3, eta: f32) -> BodyReflection {
        use super::fresnel::{dipole_albedo, invert_dipole_albedo};
        let ap = Vec3::new(
            invert_dipole_albedo(rho.x, eta),
            invert_dipole_albedo(rho.y, eta),
            invert_dipole_albedo(rho.z, eta),
        );
        let rd = Vec3::new(
            dipole_albedo(ap.x, eta),
            dipole_albedo(ap.y, eta),
            dipole_albedo(ap.z, eta),
        );
        BodyReflection {
            alpha_prime: ap,
            rd,
        }
    }

    /// `f` without the cosine; 0 unless both directions are above the fibre plane.
    #[inline]
    pub(crate) fn f_up(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        let (m, s) = self.parts();
        Self::f_up_parts(m, s, wo.z, wi.z)
    }

    /// The direction-independent parts `(m, s)` of [`Self::f_up`]: `s = α'/8`,
    /// `m = max(R_d − s, 0)` (a caller that evaluates many directions computes them once).
    #[inline]
    pub(crate) fn parts(&self) -> (Vec3, Vec3) {
        let s = self.alpha_prime * 0.125;
        (((self.rd - s).max(Vec3::ZERO)), s)
    }

    /// [`Self::f_up`] from its [`Self::parts`] for `wo_z, wi_z > 0` (the same operations, so
    /// the same value bit for bit).
    #[inline(always)]
    pub(crate) fn f_up_parts(m: Vec3, s: Vec3, wo_z: f32, wi_z: f32) -> Vec3 {
        let w = 0.5 * (wo_z + wi_z);
        // (1 − E(μo))(1 − E(μi)) / (1 − E_avg), E(μ) = 2/3 − μ/2, E_avg = 1/3.
        let comp = (1.0 / 3.0 + 0.5 * wo_z) * (1.0 / 3.0 + 0.5 * wi_z) * 1.5;
        (m * ((1.0 - w) + comp) + s) * INV_PI
    }

    /// The directional albedo `max(R_d, α'/8)` per channel (the same for every `wo`).
    #[inline]
    pub(crate) fn albedo(&self) -> Vec3 {
        self.rd.max(self.alpha_prime * 0.125)
    }

    /// Cosine-weighted pdf on the viewer's hemisphere.
    #[inline]
    pub(crate) fn pdf_up(&self, _wo: Vec3, wi: Vec3) -> f32 {
        cosine_hemisphere_pdf(wi.z)
    }

    /// Cosine-weighted sample on the viewer's hemisphere.
    #[inline]
    pub(crate) fn sample_up(&self, _wo: Vec3, u: Vec2) -> Option<Vec3> {
        let wi = sample_cosine_hemisphere(u);
        if wi.z > 0.0 { Some(wi) } else { None }
    }
}
two_sided_bsdf!(BodyReflection);

/// `f_y^B`: body transmission `ρ_y / π` to the far side (docs/model.md §5.6, \[C\]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BodyTransmission {
    /// Albedo `ρ_y` per channel, in `[0, 1]`.
    pub rho: Vec3,
}

impl BodyTransmission {
    /// `ρ/π` when `wi_z < 0`, else 0.
    #[inline]
    pub(crate) fn f_up(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wi.z >= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        self.rho * INV_PI
    }

    /// Cosine-weighted pdf on the far hemisphere.
    #[inline]
    pub(crate) fn pdf_up(&self, _wo: Vec3, wi: Vec3) -> f32 {
        cosine_hemisphere_pdf(-wi.z)
    }

    /// Cosine-weighted sample on the far hemisphere.
    #[inline]
    pub(crate) fn sample_up(&self, _wo: Vec3, u: Vec2) -> Option<Vec3> {
        let wi = sample_cosine_hemisphere(u);
        if wi.z > 0.0 { Some(flip_z(wi)) } else { None }
    }
}
two_sided_bsdf!(BodyTransmission);

/// Sample `wi = reflect(wo, m)`, `m ~ D_wo` (visible normals); `None` below the plane.
#[inline]
fn reflection_sample(ggx: &Ggx, wo: Vec3, u: Vec2) -> Option<Vec3> {
    let m = ggx.sample_visible(wo, u);
    let wi = reflect(wo, m);
    if wi.z > 0.0 { Some(wi) } else { None }
}
/// Density of [`reflection_sample`]: `D_wo(h) / (4 |wi·h|)` for `wo`, `wi` above the plane.
#[inline]
fn reflection_pdf(ggx: &Ggx, wo: Vec3, wi: Vec3) -> f32 {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return 0.0;
    }
    let h = (wo + wi).normalize();
    visible_reflection_pdf(ggx.d(h), ggx.g1(wo), wo, wi, h)
}

/// `D_wo(h) / (4 |wi·h|)` with `D_wo(h) = G1(wo) max(0, wo·h) D(h) / wo_z` (the same expression
/// as [`Ggx::d_visible`]) from `d = D(h)` and `g1_wo = G1(wo)`, for `wo_z > 0` and the half
/// vector `h` of `wo` and `wi`.
#[inline(always)]
fn visible_reflection_pdf(d: f32, g1_wo: f32, wo: Vec3, wi: Vec3, h: Vec3) -> f32 {
    let dwh = wi.dot(h).abs();
    if dwh == 0.0 {
        return 0.0;
    }
    g1_wo * wo.dot(h).max(0.0) * d / wo.z / (4.0 * dwh)
}
