//! A resolved yarn point ([`YarnPoint`]): the hit and its BYSDF, the outcome of
//! `WovenMaterial::resolve`.

use crate::bsdf::{Bsdf, BsdfSample, unit_direction};
use crate::bysdf::yarn::ViewTerms;
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use crate::weave::hit::{YarnFamily, YarnHit};
use glam::{Vec2, Vec3};

/// The outcome of `WovenMaterial::resolve`.
// Returned by value once per hit; boxing the yarn variant would allocate per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum Resolved<'a> {
    /// No yarn: the ray continues unchanged (delta transmission, weight 1).
    Gap,
    /// A yarn point with its BYSDF.
    Yarn(YarnPoint<'a>),
}

/// A resolved yarn point: the hit and its BYSDF ([`Bsdf`], local shading frame of the mesh).
///
/// A point from `WovenMaterial::resolve` also holds the BYSDF's `wo`-dependent terms
/// (lobe probabilities, Fresnel and masking at `wo`, frame orientation), so that
/// `eval`, `pdf`, `eval_pdf` and `sample` called with that same `wo` (bitwise) do only the
/// `wi`-dependent work; any other `wo` computes its terms per call (same values either way).
#[derive(Clone, Copy, Debug)]
pub struct YarnPoint<'a> {
    pub(crate) bsdf: YarnBsdf<'a>,
    /// The terms for the `wo` the point was resolved from (`None`: not prepared, or `wo` in
    /// the fibre or geometric plane).
    pub(crate) view: Option<ViewTerms>,
    pub(crate) hit: YarnHit,
    pub(crate) uv_offset: Vec2,
}

impl YarnPoint<'_> {
    /// Warp or weft.
    pub fn family(&self) -> YarnFamily {
        self.hit.family
    }
    /// Global yarn id.
    pub fn yarn_id(&self) -> i64 {
        self.hit.yarn_id
    }
    /// Lateral phase `s ∈ [−1, 1]`.
    pub fn s(&self) -> f32 {
        self.hit.s
    }
    /// The (parallax-corrected) UV this point was mapped at.
    pub fn uv(&self) -> Vec2 {
        self.hit.uv
    }
    /// Parallax UV offset (corrected UV − mesh UV).
    pub fn uv_offset(&self) -> Vec2 {
        self.uv_offset
    }
    /// Double-layer attenuation of the specular forward lobe, `τ_S` (for an AOV).
    pub fn attenuation(&self) -> f32 {
        self.bsdf.tau_s
    }
    /// Double-layer attenuation of the body forward lobe, `τ_B`.
    pub fn body_attenuation(&self) -> f32 {
        self.bsdf.tau_b
    }
    /// AO factor `S_p S_f` applied to the body lobes.
    pub fn ao(&self) -> f32 {
        self.bsdf.ao
    }
    /// The fibre frame (mesh local shading frame).
    pub fn frame(&self) -> Frame {
        self.bsdf.frame
    }
    /// The cylinder normal of the yarn at this point (mesh local shading frame), before ply and
    /// fibre detail tilt it into [`Self::frame`] (for debug views).
    pub fn normal(&self) -> Vec3 {
        self.hit.normal
    }
    #[cfg(test)]
    /// The underlying yarn hit.
    pub(crate) fn hit(&self) -> &YarnHit {
        &self.hit
    }
    /// `eval` and `pdf` together (one half vector and one `D(h)` for both).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let wi = unit_direction(wi);
        self.with_view(wo, (Vec3::ZERO, 0.0), |v| self.bsdf.eval_pdf_with(v, wi))
    }

    /// Compute the `wo`-dependent terms for `wo` now (done by `WovenMaterial::resolve`), so
    /// that later calls with this `wo` skip them.
    #[inline]
    pub fn prepare(&mut self, wo: Vec3) {
        self.view = self
            .bsdf
            .view_terms(unit_direction(wo))
            .map(|v| v.answering(wo));
    }

    /// Run `f` with the terms for `wo`: the stored ones when they are for this `wo`, else
    /// fresh ones; `none` when `wo` lies in the fibre or geometric plane. `wo` is normalised
    /// first when it is not unit (the [`Bsdf`] contract).
    #[inline(always)]
    fn with_view<R>(&self, wo: Vec3, none: R, f: impl FnOnce(&ViewTerms) -> R) -> R {
        match &self.view {
            Some(v) if v.is_for(wo) => f(v),
            _ => match self.bsdf.view_terms(unit_direction(wo)) {
                Some(v) => f(&v),
                None => none,
            },
        }
    }
}

/// The [`Bsdf`] contract holds (non-unit directions normalised, `u` on the closed square); the
/// cosine in `eval` is against the fibre normal [`YarnPoint::frame`]`().n`.
impl Bsdf for YarnPoint<'_> {
    /// `f(wo, wi) · |cos θ_i|` of the four-lobe BYSDF (docs/model.md §5), `θ_i` against the
    /// fibre normal.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let wi = unit_direction(wi);
        self.with_view(wo, Vec3::ZERO, |v| self.bsdf.eval_with(v, wi))
    }
    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let wi = unit_direction(wi);
        self.with_view(wo, 0.0, |v| self.bsdf.pdf_with(v, wi))
    }
    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.with_view(wo, None, |v| self.bsdf.sample_with(v, uc, u))
    }
}
