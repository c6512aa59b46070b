//! [`WovenMaterial`]: the model built once from [`WovenParams`], and per hit the pattern
//! resolved into a [`YarnPoint`] or a gap, and the inter-yarn shadowing factor.

use super::params::{FamilyParams, WovenParams};
use super::tints::build_tints;
use super::yarn_point::{Resolved, YarnPoint};
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::params::CombineMode;
use crate::bysdf::yarn::YarnBsdf;
use crate::error::ParamError;
use crate::fibre::detail::{FibreDetail, yarn_frame};
use crate::weave::attenuation;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::{PatternResult, YarnFamily, YarnHit};
use crate::weave::mapping::WeaveGeometry;
use crate::weave::shadow::{self, ShadowQuery, ShadowRay};
use alloc::vec::Vec;
use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
struct FamilyData {
    lobes: FamilyLobes,
    /// One copy of `lobes` per distinct tint, body lobes scaled (built once).
    tinted: Vec<FamilyLobes>,
    /// Per table entry: index into `tinted` (empty = no tints).
    tint_index: Vec<u32>,
    detail: FibreDetail,
    sigma_spec_r: f32,
    sigma_body_r: f32,
    thr_p: f32,
    thr_f: f32,
}

impl FamilyData {
    fn new(
        p: &FamilyParams,
        tints: &[Vec3],
        mode: CombineMode,
        fam: YarnFamily,
    ) -> Result<Self, ParamError> {
        let tag = |e: ParamError| match e {
            ParamError::OutOfRange {
                field,
                value,
                min,
                max,
                ..
            } => ParamError::OutOfRange {
                family: Some(fam),
                field,
                value,
                min,
                max,
            },
            other => other,
        };
        p.appearance.validate(Some(fam))?;
        let lobes = FamilyLobes::new(&p.appearance, mode).map_err(tag)?;
        let (tinted, tint_index) = build_tints(&lobes, tints, fam)?;
        Ok(FamilyData {
            lobes,
            tinted,
            tint_index,
            detail: FibreDetail::new(&p.fibre).map_err(tag)?,
            sigma_spec_r: p.appearance.sigma_spec_r,
            sigma_body_r: p.appearance.sigma_body_r,
            thr_p: p.appearance.ao_floor_ply,
            thr_f: p.appearance.ao_floor_fibre,
        })
    }
}

/// A woven material, built once (textures baked, tables built); shared read-only by all threads.
#[derive(Clone, Debug, PartialEq)]
pub struct WovenMaterial {
    geometry: WeaveGeometry,
    warp: FamilyData,
    weft: FamilyData,
    shadowing: bool,
    double_layer: bool,
    fibre_detail: bool,
}

impl WovenMaterial {
    /// Validate and build (bakes four 1D textures and two energy tables; milliseconds).
    pub fn new(p: WovenParams) -> Result<WovenMaterial, ParamError> {
        let warp = FamilyData::new(&p.warp, &p.warp_tints, p.combine, YarnFamily::Warp)?;
        let weft = FamilyData::new(&p.weft, &p.weft_tints, p.combine, YarnFamily::Weft)?;
        let geometry = WeaveGeometry::new(p.weave)?;
        Ok(WovenMaterial {
            geometry,
            warp,
            weft,
            shadowing: p.shadowing,
            double_layer: p.double_layer,
            fibre_detail: p.fibre_detail,
        })
    }

    #[cfg(test)]
    /// The implicit yarn geometry.
    pub(crate) fn geometry(&self) -> &WeaveGeometry {
        &self.geometry
    }

    /// Whether inter-yarn shadowing is on (renderers that trace the shadow test's second
    /// lookup on curved meshes skip the trace when it is off).
    pub fn shadowing(&self) -> bool {
        self.shadowing
    }

    /// Bytes of the render-time textures of both families (excluding the pattern's bits).
    pub fn texture_bytes(&self) -> usize {
        self.warp.detail.storage_bytes() + self.weft.detail.storage_bytes()
    }

    /// Parallax + pattern mapping + fibre lookup + attenuation at a mesh hit seen from `wo`
    /// (local shading frame), with the BYSDF's `wo`-dependent terms ready
    /// ([`YarnPoint::prepare`]). O(1), no allocation.
    ///
    /// **Domain.** Every finite input gives a finite, deterministic result: non-finite or
    /// degenerate input (a non-finite UV or `wo`, a zero `wo`, zero-length or parallel `dP/dU`,
    /// `dP/dV`) resolves to [`Resolved::Gap`]; a non-unit `wo` is normalised (the
    /// [`Bsdf`](crate::Bsdf) contract). The pattern is periodic, and so is everything resolved from it (yarn ids, arc
    /// lengths and the per-yarn fibre detail) with the *wrap period* of `2^24` pattern repeats
    /// along each UV axis, `2^24 / tiles_u` in U and `2^24 / tiles_v` in V: a UV whose cell
    /// coordinate (`u · tiles_u · pattern width`, likewise `v`) lies outside half that period
    /// of zero is first wrapped into it (an exact `f64` remainder, so no integer arithmetic
    /// downstream can overflow), and resolves as the wrapped UV does (`YarnPoint::uv` excepted,
    /// which stays near the input UV). Nearer UVs (`|u · tiles_u| < 2^23`, far beyond where
    /// an `f32` UV still resolves single yarns) are not touched.
    #[inline]
    pub fn resolve(&self, p: &MeshPoint, wo: Vec3) -> Resolved<'_> {
        let wo_unit = crate::bsdf::unit_direction(wo);
        match self.geometry.resolve(p, wo_unit) {
            PatternResult::Gap => Resolved::Gap,
            PatternResult::Yarn(hit) => {
                let mut y = self.yarn_point(p, hit);
                // `prepare(wo)`, with the unit direction already at hand.
                y.view = y.bsdf.view_terms(wo_unit).map(|v| v.answering(wo));
                Resolved::Yarn(y)
            }
        }
    }

    /// The BYSDF at a yarn hit already mapped (e.g. by [`WeaveGeometry::map`]).
    #[inline]
    pub(crate) fn yarn_point(&self, p: &MeshPoint, hit: YarnHit) -> YarnPoint<'_> {
        YarnPoint {
            bsdf: self.yarn_bsdf(p, &hit),
            view: None,
            uv_offset: hit.uv - p.uv,
            hit,
        }
    }

    /// The BYSDF part of [`Self::yarn_point`]: fibre frame and AO (docs/model.md §4.4), double-layer
    /// attenuations (paper Eq. 4, docs/model.md §6), geometric normal and the family's (tinted) lobes.
    #[inline(always)]
    fn yarn_bsdf(&self, p: &MeshPoint, hit: &YarnHit) -> YarnBsdf<'_> {
        let fd = match hit.family {
            YarnFamily::Warp => &self.warp,
            YarnFamily::Weft => &self.weft,
        };
        let (frame, ao) = if self.fibre_detail {
            let d = fd.detail.lookup(hit);
            (d.frame, d.ao_factor(fd.thr_p, fd.thr_f))
        } else {
            (yarn_frame(hit), 1.0)
        };
        // τ_S, τ_B (paper Eq. 4) with the family's σ_S R, σ_B R.
        let (tau_s, tau_b) =
            attenuation::forward(hit, self.double_layer, fd.sigma_spec_r, fd.sigma_body_r);
        let ng = p.ng.normalize_or(Vec3::Z);
        let lobes = if fd.tint_index.is_empty() {
            &fd.lobes
        } else {
            let k = hit.yarn_id.rem_euclid(fd.tint_index.len() as i64) as usize;
            &fd.tinted[fd.tint_index[k] as usize]
        };
        YarnBsdf {
            lobes,
            frame,
            ng,
            tau_s,
            tau_b,
            ao,
        }
    }

    /// Inter-yarn shadowing factor for light from `wi` at a yarn point resolved at `p` from `wo`
    /// (paper §6.3, docs/model.md §8: the four-step test on a locally flat mesh): 1 lit, 0 occluded; 1 when
    /// shadowing is off or the light is behind the cloth.
    #[inline]
    pub fn shadow(&self, y: &YarnPoint<'_>, p: &MeshPoint, wo: Vec3, wi: Vec3) -> f32 {
        if !self.shadowing || shadow::visible(&self.geometry, p, wo, &y.hit, wi) {
            1.0
        } else {
            0.0
        }
    }

    /// The light-independent part of [`Self::shadow`] at a yarn point resolved at `p` from `wo`
    /// (docs/model.md §8 steps 1–2 and the per-point part of 3–4: [`ShadowQuery`]), built once per
    /// vertex and shared by every light direction there ([`Self::shadow_with`]). `None` when
    /// shadowing is off or the input is degenerate: then every direction is lit.
    #[inline]
    pub fn shadow_query(&self, y: &YarnPoint<'_>, p: &MeshPoint, wo: Vec3) -> Option<ShadowQuery> {
        if !self.shadowing {
            return None;
        }
        ShadowQuery::new(&self.geometry, p, wo, &y.hit)
    }

    /// [`Self::shadow`] for the light direction `wi` from a prepared [`Self::shadow_query`]:
    /// the same value (1 lit, 0 occluded).
    #[inline]
    pub fn shadow_with(&self, q: &Option<ShadowQuery>, wi: Vec3) -> f32 {
        match q {
            Some(q) if !q.visible(&self.geometry, wi) => 0.0,
            _ => 1.0,
        }
    }

    /// The shadow test on a curved mesh, first half (docs/model.md §8 steps 2–3; paper §6.3):
    /// for a yarn point resolved at `p` from `wo` and a light direction `wi` (local frame, unit),
    /// the ray the renderer traces from the yarn point to the fabric mesh itself, or `None` when
    /// no trace is needed (shadowing off, or the light behind the cloth: lit). Where the ray
    /// meets the fabric mesh, [`Self::shadow_from`] answers; where it does not (within
    /// [`ShadowRay::reach`]), [`Self::shadow`] is the flat-mesh stand-in.
    #[inline]
    pub fn shadow_ray(
        &self,
        y: &YarnPoint<'_>,
        p: &MeshPoint,
        wo: Vec3,
        wi: Vec3,
    ) -> Option<ShadowRay> {
        if !self.shadowing {
            return None;
        }
        shadow::shadow_ray(&self.geometry, p, wo, &y.hit, wi)
    }

    /// The shadow test on a curved mesh, second half (docs/model.md §8 step 4): the shadowing
    /// factor (1 lit, 0 occluded) of the yarn point `y` for light from `wi`, where its
    /// [`Self::shadow_ray`] met the fabric mesh at `p2` (`wi` in `p2`'s local shading frame).
    /// 1 when shadowing is off.
    #[inline]
    pub fn shadow_from(&self, y: &YarnPoint<'_>, p2: &MeshPoint, wi: Vec3) -> f32 {
        if !self.shadowing || shadow::visible_from(&self.geometry, p2, wi, &y.hit) {
            1.0
        } else {
            0.0
        }
    }

    /// Whether a ray crossing the cloth at `p` meets a yarn (parallax for the direction `w`,
    /// local frame, from the surface towards the ray's origin): the cloth's transmittance for a
    /// shadow ray is 0 when it does and 1 through a gap. The depth search of [`Self::resolve`]
    /// without building the yarn point.
    #[inline]
    pub fn occludes(&self, p: &MeshPoint, w: Vec3) -> bool {
        self.geometry.first_depth(p, w).is_some()
    }
}
