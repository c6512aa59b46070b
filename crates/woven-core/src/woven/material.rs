//! [`WovenMaterial`]: the model built once from [`WovenParams`], and per hit the pattern
//! resolved into a [`YarnPoint`] or a gap, and the inter-yarn shadowing factor.

use super::colour::{self, ColourFit};
use super::params::{FamilyParams, WovenParams};
use super::reflectance::{FamilyReflectance, Quadrature};
use super::tints::build_tints;
use super::yarn_point::{Resolved, YarnPoint};
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::multiple_scattering::{ForwardTable, LayerAlbedo};
use crate::bysdf::params::{CombineMode, YarnAppearance};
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

    /// Rebuild the lobes and their tinted copies for new body albedos (the fibre detail, the
    /// other per-family values and the multiple-scattering lobe's forward table stay).
    fn set_lobes(
        &mut self,
        app: &YarnAppearance,
        tints: &[Vec3],
        mode: CombineMode,
        fam: YarnFamily,
    ) -> Result<(), ParamError> {
        self.lobes = FamilyLobes::new(app, mode)?.keeping_multiple_scattering(&self.lobes);
        let (tinted, tint_index) = build_tints(&self.lobes, tints, fam)?;
        self.tinted = tinted;
        self.tint_index = tint_index;
        Ok(())
    }

    /// Turn the multiple-scattering lobe on in the lobes and their tinted copies: this
    /// family's forward table, `other` the crossing family's layer albedos.
    fn set_multiple_scattering(&mut self, forward: &ForwardTable, other: LayerAlbedo) {
        self.lobes = self.lobes.with_multiple_scattering(forward.clone(), other);
        for t in &mut self.tinted {
            *t = t.with_multiple_scattering(forward.clone(), other);
        }
    }
}

/// Turn the multiple-scattering lobe on in both families (docs/model.md §5.12), each with the
/// other's (untinted) layer albedos. The forward tables depend on the specular lobes only, so a
/// family that had the lobe keeps its table (a colour solve changes only body albedos).
fn attach_multiple_scattering(warp: &mut FamilyData, weft: &mut FamilyData) {
    let forward = |f: &FamilyData| match &f.lobes.ms {
        Some(ms) => ms.forward.clone(),
        None => f.lobes.forward_table(),
    };
    let (fw, fe) = (forward(warp), forward(weft));
    let (lw, le) = (warp.lobes.layer(&fw), weft.lobes.layer(&fe));
    warp.set_multiple_scattering(&fw, le);
    weft.set_multiple_scattering(&fe, lw);
}

/// A family colour's channel `i` must lie in `[0, 1]`.
fn check_colour(fam: YarnFamily, i: usize, x: f32) -> Result<(), ParamError> {
    const FIELDS: [&str; 3] = ["colour.r", "colour.g", "colour.b"];
    crate::error::check(Some(fam), FIELDS[i], x, 0.0, 1.0)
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
    /// The colour fits of the families given a colour (warp, weft).
    fits: [Option<ColourFit>; 2],
}

/// The body albedo of the material the reflectance quadrature samples from (any albedo with
/// every body lobe present would do: the quadrature also covers the sphere uniformly in
/// cosine).
const PROPOSAL_ALBEDO: f32 = 0.5;

impl WovenMaterial {
    /// Validate and build (bakes four 1D textures and two energy tables, and with
    /// [`WovenParams::multiple_scattering`] two forward tables; milliseconds). A
    /// family given a [`FamilyParams::colour`] gets the body albedo that reflects it (a
    /// deterministic quadrature and a per-channel solve, tens of milliseconds).
    pub fn new(mut p: WovenParams) -> Result<WovenMaterial, ParamError> {
        let targets = [p.warp.colour, p.weft.colour];
        for (t, fam) in targets.iter().zip([YarnFamily::Warp, YarnFamily::Weft]) {
            for (i, x) in t.iter().flat_map(|c| c.to_array()).enumerate() {
                check_colour(fam, i, x)?;
            }
        }
        let mut warp = FamilyData::new(&p.warp, &p.warp_tints, p.combine, YarnFamily::Warp)?;
        let mut weft = FamilyData::new(&p.weft, &p.weft_tints, p.combine, YarnFamily::Weft)?;
        if p.multiple_scattering {
            attach_multiple_scattering(&mut warp, &mut weft);
        }
        let geometry = WeaveGeometry::new(p.weave.clone())?;
        let mut m = WovenMaterial {
            geometry,
            warp,
            weft,
            shadowing: p.shadowing,
            double_layer: p.double_layer,
            fibre_detail: p.fibre_detail,
            fits: [None; 2],
        };
        if targets.iter().any(Option::is_some) {
            let q = Quadrature::build(&m.proposal());
            // With the multiple-scattering lobe a family's reflectance also depends on the
            // crossing family's albedo: a second solve against the first one's albedos.
            let passes = if p.multiple_scattering { 2 } else { 1 };
            for _ in 0..passes {
                m.fit_colours(&q, &mut p, targets)?;
            }
        }
        Ok(m)
    }

    /// One colour solve against the current lobes (both families' albedos as they are), its
    /// albedos written into `p` and the lobes rebuilt with them.
    fn fit_colours(
        &mut self,
        q: &Quadrature,
        p: &mut WovenParams,
        targets: [Option<Vec3>; 2],
    ) -> Result<(), ParamError> {
        let m = self;
        m.fits = colour::solve(q, [&m.warp.lobes, &m.weft.lobes], targets);
        for (fit, fp, tints, data, fam) in [
            (
                m.fits[0],
                &mut p.warp,
                &p.warp_tints,
                &mut m.warp,
                YarnFamily::Warp,
            ),
            (
                m.fits[1],
                &mut p.weft,
                &p.weft_tints,
                &mut m.weft,
                YarnFamily::Weft,
            ),
        ] {
            if let Some(fit) = fit {
                fp.appearance.body_reflection = fit.albedo;
                fp.appearance.body_transmission = fit.albedo;
                data.set_lobes(&fp.appearance, tints, p.combine, fam)?;
            }
        }
        if p.multiple_scattering {
            attach_multiple_scattering(&mut m.warp, &mut m.weft);
        }
        Ok(())
    }

    /// The material the reflectance quadrature samples its directions from: this one with
    /// every family's body albedos at [`PROPOSAL_ALBEDO`] (so the colour solve and
    /// [`Self::reflectance`] sample the same directions, whatever the albedos found).
    fn proposal(&self) -> WovenMaterial {
        let mut p = self.clone();
        let a = Vec3::splat(PROPOSAL_ALBEDO);
        for f in [&mut p.warp, &mut p.weft] {
            f.lobes = f.lobes.with_body_albedo(a, a);
            for t in &mut f.tinted {
                *t = t.with_body_albedo(a, a);
            }
        }
        p
    }

    /// The colour fit of `family` when its [`FamilyParams::colour`] was given: the albedo
    /// found, the reachable range, and whether the colour had to be clamped into it.
    pub fn colour_fit(&self, family: YarnFamily) -> Option<ColourFit> {
        match family {
            YarnFamily::Warp => self.fits[0],
            YarnFamily::Weft => self.fits[1],
        }
    }

    /// Both families' reflectance and transmittance at normal view and the reachable range of
    /// the reflectance (docs/model.md §13), by the quadrature the colour solve uses (warp,
    /// weft). Allocates and takes tens of milliseconds: for reports, not per sample.
    pub fn reflectance(&self) -> [FamilyReflectance; 2] {
        let q = Quadrature::build(&self.proposal());
        let now = q.eval(&self.warp.lobes, &self.weft.lobes);
        let at = |rho: f32| {
            let r = Vec3::splat(rho);
            q.eval(
                &self.warp.lobes.with_body_albedo(r, r),
                &self.weft.lobes.with_body_albedo(r, r),
            )
        };
        let (lo, hi) = (at(0.0), at(1.0));
        core::array::from_fn(|f| FamilyReflectance {
            reflectance: now[f].reflectance,
            transmittance: now[f].transmittance,
            coverage: now[f].coverage,
            range: [lo[f].reflectance, hi[f].reflectance],
        })
    }

    #[cfg(test)]
    /// A family's (untinted) lobes.
    pub(crate) fn lobes(&self, family: YarnFamily) -> &FamilyLobes {
        match family {
            YarnFamily::Warp => &self.warp.lobes,
            YarnFamily::Weft => &self.weft.lobes,
        }
    }

    /// Pattern repeats per UV unit `(tiles_u, tiles_v)`.
    pub(crate) fn tiles(&self) -> (f32, f32) {
        (self.geometry.params.tiles_u, self.geometry.params.tiles_v)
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
