//! [`WovenMaterial`]: the whole model behind one small API (model.md §9; paper §4–§6).
//!
//! Built once from [`WovenParams`] (weave geometry for [`WeaveGeometry`], both families'
//! appearance and fibre detail, toggles); per hit:
//!
//! 1. [`WovenMaterial::resolve`]`(&MeshPoint, wo)` → [`Resolved::Gap`] (the ray continues
//!    unchanged: delta transmission, weight 1) or [`Resolved::Yarn`]`(YarnPoint)` — parallax,
//!    pattern mapping, fibre lookup and double-layer attenuation are done here;
//! 2. [`YarnPoint`] implements [`Bsdf`] (`eval` = f·|cos|, `pdf`, `sample`; plus
//!    [`YarnPoint::eval_pdf`]), with the BYSDF's `wo`-only terms computed once in `resolve`;
//! 3. [`WovenMaterial::shadow`] gives the inter-yarn shadowing factor (0 or 1) for a light
//!    direction (1 when shadowing is off); [`WovenMaterial::shadow_query`] once per vertex and
//!    [`WovenMaterial::shadow_with`] per direction give the same factor with the
//!    light-independent part shared.
//!
//! Directions and `MeshPoint` vectors are in the mesh's local shading frame (`z` = shading
//! normal). Nothing here allocates per call or uses `dyn`.

use crate::bsdf::{Bsdf, BsdfSample};
use crate::bysdf::{CombineMode, FamilyLobes, ViewTerms, YarnAppearance, YarnBsdf};
use crate::fibre::detail::{FibreDetail, FibreParams, yarn_frame};
use crate::fibre::xsection::Generator;
use crate::frame::Frame;
use crate::weave::hit::{PatternResult, YarnFamily, YarnHit};
use crate::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
use crate::weave::pattern::{Face, WeavePattern};
use crate::weave::shadow::ShadowQuery;
use alloc::vec::Vec;
use glam::{Vec2, Vec3};

pub use crate::bysdf::ParamError;

/// Appearance and fibre detail of one yarn family.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FamilyParams {
    /// The four lobes' parameters.
    pub appearance: YarnAppearance,
    /// Ply/fibre cross-sections and twist.
    pub fibre: FibreParams,
}

/// Everything a [`WovenMaterial`] is built from.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default = "crate::weave::pattern_serde::default_woven_params",
        deny_unknown_fields
    )
)]
pub struct WovenParams {
    /// Pattern, tiling, radii, mesh height, parallax mode, yarn-top model, shadow tolerance
    /// (helper G1's [`WeaveParams`]; `parallax: ParallaxMode::Off` turns parallax off).
    pub weave: WeaveParams,
    /// Warp yarns.
    pub warp: FamilyParams,
    /// Weft yarns.
    pub weft: FamilyParams,
    /// Lobe combination (model.md §5.8); default [`CombineMode::Normalized`].
    pub combine: CombineMode,
    /// Inter-yarn shadowing (model.md §8); default on.
    pub shadowing: bool,
    /// Double layer (model.md §6): on = the hit yarn's `τ` times the other family's where it is
    /// present; off = the hit yarn's `τ` only. Default on.
    pub double_layer: bool,
    /// Ply and fibre detail (model.md §4); off = the smooth cylinder frame, AO 1. Default on.
    pub fibre_detail: bool,
    /// Per-yarn tints of the warp's body lobes (empty = none, the default): warp yarn `id`
    /// takes entry `id.rem_euclid(len)`, so a table as long as the pattern tile repeats with
    /// it. Each channel in `[0, 1]` scales the body albedo of `f_x^B` and `f_y^B` relative to
    /// the family colour (a linear scale, so energy safety is kept; the dipole's angular shape
    /// stays that of the family colour, an approximation). At most [`MAX_TINTS`] entries.
    pub warp_tints: Vec<Vec3>,
    /// Per-yarn tints of the weft's body lobes (as [`WovenParams::warp_tints`]).
    pub weft_tints: Vec<Vec3>,
}

/// Maximum length of a per-yarn tint table ([`WovenParams::warp_tints`]).
pub const MAX_TINTS: usize = 65536;

impl WovenParams {
    /// Defaults for a pattern and tiling: both families [`FamilyParams::default`], everything on.
    pub fn new(pattern: WeavePattern, tiles_u: f32, tiles_v: f32) -> WovenParams {
        WovenParams {
            weave: WeaveParams::new(pattern, tiles_u, tiles_v),
            warp: FamilyParams::default(),
            weft: FamilyParams::default(),
            combine: CombineMode::Normalized,
            shadowing: true,
            double_layer: true,
            fibre_detail: true,
            warp_tints: Vec::new(),
            weft_tints: Vec::new(),
        }
    }

    /// A named preset (see [`Preset`] for where each number comes from).
    pub fn preset(p: Preset, tiles_u: f32, tiles_v: f32) -> WovenParams {
        let ring = |count, radius: Option<f32>| Generator::Ring {
            count,
            radius,
            jitter: 0.0,
            seed: 1,
        };
        match p {
            Preset::CottonPlain => {
                let rho = Vec3::new(0.8, 0.78, 0.72);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.5, 0.5),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    beta: 0.2,
                    m_r: 0.7,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibres: Generator::DartThrowing {
                        count: 120,
                        packing: 0.35,
                        seed: 11,
                    },
                    fibre_twist_r: 0.42,
                    ao_rays: 256,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                };
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(WeavePattern::plain(), tiles_u, tiles_v)
                }
            }
            Preset::SilkSatin => {
                let rho = Vec3::new(0.8, 0.05, 0.1);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.2, 0.3),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    sigma_body_r: 0.6,
                    beta: 0.5,
                    m_r: 0.6,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibre_twist_r: 0.0,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                };
                let pat =
                    WeavePattern::satin(5, 2, Face::Warp).unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
            Preset::PolyesterTwill => {
                let rho = Vec3::splat(0.7);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.4, 0.4),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    beta: 0.35,
                    m_r: 0.6,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibres: ring(40, None),
                    fibre_twist_r: 1.4,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                };
                let pat = WeavePattern::twill(2, 2, 1, Face::Warp)
                    .unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
            Preset::DenimTwill => {
                let indigo = Vec3::new(0.05, 0.09, 0.28);
                let ecru = Vec3::new(0.8, 0.78, 0.7);
                let base = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.5, 0.5),
                    beta: 0.2,
                    m_r: 0.7,
                    ..YarnAppearance::default()
                };
                let warp = FamilyParams {
                    appearance: YarnAppearance {
                        trans_colour: indigo,
                        body_reflection: indigo,
                        body_transmission: indigo,
                        ..base
                    },
                    fibre: FibreParams::default(),
                };
                let weft = FamilyParams {
                    appearance: YarnAppearance {
                        trans_colour: ecru,
                        body_reflection: ecru,
                        body_transmission: ecru,
                        ..base
                    },
                    fibre: FibreParams::default(),
                };
                let pat = WeavePattern::twill(3, 1, 1, Face::Warp)
                    .unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp,
                    weft,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
        }
    }
}

/// Named starting points. Provenance (\[C\] = KZP*24 code values, model.md §2/§4.1; \[N\] = SM24
/// presets, model.md §4.1; ours = chosen by us, tuned only by the albedo budget in
/// `tests/woven_energy.rs`, not against photographs):
///
/// Common to all four (ours, for the energy-normalised mode): `k_Sx = 1` (a dielectric's
/// Fresnel already sets the highlight strength; the code's 0.175 / 0.875 were weights of its
/// additive mode), `k_Sy = ρ` (light crossing the fibres takes the dye's colour; the code's 0.1
/// made the specular share of the energy mostly absorbed), and `β`, `m_r` per fabric so that a
/// light-coloured cloth keeps most of its body colour (measured white-light albedo at 53°
/// elevation, in `woven_energy.rs`). The AO floors (0.6 / 0.5 \[C\]) and `σ_B R = 0.6` \[C\] stay.
///
/// * `CottonPlain`: plain weave; `f_x^S` roughness 0.5/0.5 [C, basket scene]; matte: `β = 0.2`,
///   `m_r = 0.7` (ours); body albedo (0.8, 0.78, 0.72) ours; fibres by dart throwing at packing
///   0.35 [N, cotton], 120 fibres (ours; \[N\] has 600, above our 255 cap), fibre twist
///   `k_f R = 0.42` from \[N\]'s `α = 0.06` (`k_f R_p = πα`, `R_p = 0.45 R`); AO with 256 rays
///   (ours, bake cost).
/// * `SilkSatin`: 5-harness warp-faced satin; `f_x^S` roughness 0.2/0.3 [C, satin]; glossy:
///   `β = 0.5`, `m_r = 0.6` (ours); `σ_B R = 0.6` [C, satin 0.3 per code unit]; body albedo
///   (0.8, 0.05, 0.1) ours (the code's satin uses (1, 0, 0)); no fibre twist (\[N\] silk `α = 0`).
/// * `PolyesterTwill`: 2/2 twill; roughness 0.4/0.4 [C, knit]; body albedo 0.7 grey [N, polyester
///   R colour]; `β = 0.35`, `m_r = 0.6` (ours); fibre twist `k_f R = 1.4` from \[N\]'s `α = 0.2`.
/// * `DenimTwill`: 3/1 warp-faced twill; indigo warp (0.05, 0.09, 0.28) and ecru weft
///   (0.8, 0.78, 0.7), both ours; specular and splits as `CottonPlain`.
///
/// All other values are the [`YarnAppearance`] / [`FibreParams`] defaults (model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Preset {
    /// Cotton, plain weave.
    CottonPlain,
    /// Silk, 5-harness satin.
    SilkSatin,
    /// Polyester, 2/2 twill.
    PolyesterTwill,
    /// Denim-like 3/1 twill, indigo warp, ecru weft.
    DenimTwill,
}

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

/// Validate a tint table and build one tinted copy of `lobes` per distinct tint.
///
/// The body reflection `f_x^B` is linear in `(α', R_d)` jointly (per channel, for a scale in
/// `[0, 1]`), so scaling both scales the lobe by the tint exactly; `f_y^B` scales through `ρ_y`.
/// The lobe-selection weights keep the family colour's luminance (sampling only; `pdf` agrees).
fn build_tints(
    lobes: &FamilyLobes,
    tints: &[Vec3],
    fam: YarnFamily,
) -> Result<(Vec<FamilyLobes>, Vec<u32>), ParamError> {
    if tints.len() > MAX_TINTS {
        return Err(ParamError::OutOfRange {
            family: Some(fam),
            field: "tints.len",
            value: tints.len() as f64,
            min: 0.0,
            max: MAX_TINTS as f64,
        });
    }
    for (i, t) in tints.iter().enumerate() {
        for c in t.to_array() {
            if !(0.0..=1.0).contains(&c) {
                return Err(ParamError::OutOfRange {
                    family: Some(fam),
                    field: TINT_FIELDS[i.min(TINT_FIELDS.len() - 1)],
                    value: c as f64,
                    min: 0.0,
                    max: 1.0,
                });
            }
        }
    }
    let mut order: Vec<(u32, u32, u32, u32)> = tints
        .iter()
        .enumerate()
        .map(|(i, t)| (t.x.to_bits(), t.y.to_bits(), t.z.to_bits(), i as u32))
        .collect();
    order.sort_unstable();
    let mut tinted: Vec<FamilyLobes> = Vec::new();
    let mut index = alloc::vec![0u32; tints.len()];
    let mut last = None;
    for &(x, y, z, i) in &order {
        if last != Some((x, y, z)) {
            last = Some((x, y, z));
            tinted.push(lobes.tinted(tints[i as usize]));
        }
        index[i as usize] = (tinted.len() - 1) as u32;
    }
    Ok((tinted, index))
}

/// Field names for a bad tint: the index of the first few entries is named, later ones share
/// the last name (the value is reported either way).
const TINT_FIELDS: [&str; 9] = [
    "tints[0]",
    "tints[1]",
    "tints[2]",
    "tints[3]",
    "tints[4]",
    "tints[5]",
    "tints[6]",
    "tints[7]",
    "tints[8+]",
];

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

/// The outcome of [`WovenMaterial::resolve`].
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
/// A point from [`WovenMaterial::resolve`] also holds the BYSDF's `wo`-dependent terms
/// ([`ViewTerms`]: lobe probabilities, Fresnel and masking at `wo`, frame orientation), so that
/// `eval`, `pdf`, `eval_pdf` and `sample` called with that same `wo` (bitwise) do only the
/// `wi`-dependent work; any other `wo` computes its terms per call (same values either way).
#[derive(Clone, Copy, Debug)]
pub struct YarnPoint<'a> {
    bsdf: YarnBsdf<'a>,
    /// The terms for the `wo` the point was resolved from (`None`: not prepared, or `wo` in
    /// the fibre or geometric plane).
    view: Option<ViewTerms>,
    hit: YarnHit,
    uv_offset: Vec2,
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
    /// The underlying yarn hit (for debug AOVs).
    pub fn hit(&self) -> &YarnHit {
        &self.hit
    }
    /// `eval` and `pdf` together (one half vector and one `D(h)` for both).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        self.with_view(wo, (Vec3::ZERO, 0.0), |v| self.bsdf.eval_pdf_with(v, wi))
    }

    /// Compute the `wo`-dependent terms for `wo` now (done by [`WovenMaterial::resolve`]), so
    /// that later calls with this `wo` skip them.
    #[inline]
    pub fn prepare(&mut self, wo: Vec3) {
        self.view = self.bsdf.view_terms(wo);
    }

    /// Run `f` with the terms for `wo`: the stored ones when they are for this `wo`, else
    /// fresh ones; `none` when `wo` lies in the fibre or geometric plane.
    #[inline(always)]
    fn with_view<R>(&self, wo: Vec3, none: R, f: impl FnOnce(&ViewTerms) -> R) -> R {
        match &self.view {
            Some(v) if v.is_for(wo) => f(v),
            _ => match self.bsdf.view_terms(wo) {
                Some(v) => f(&v),
                None => none,
            },
        }
    }
}

impl Bsdf for YarnPoint<'_> {
    /// `f(wo, wi) · |cos θ_i|` of the four-lobe BYSDF (model.md §5).
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.with_view(wo, Vec3::ZERO, |v| self.bsdf.eval_with(v, wi))
    }
    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.with_view(wo, 0.0, |v| self.bsdf.pdf_with(v, wi))
    }
    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.with_view(wo, None, |v| self.bsdf.sample_with(v, uc, u))
    }
}

impl WovenMaterial {
    /// Validate and build (bakes four 1D textures and two energy tables; milliseconds).
    pub fn new(p: WovenParams) -> Result<WovenMaterial, ParamError> {
        let warp = FamilyData::new(&p.warp, &p.warp_tints, p.combine, YarnFamily::Warp)?;
        let weft = FamilyData::new(&p.weft, &p.weft_tints, p.combine, YarnFamily::Weft)?;
        let geometry = WeaveGeometry::new(p.weave).map_err(ParamError::Geometry)?;
        Ok(WovenMaterial {
            geometry,
            warp,
            weft,
            shadowing: p.shadowing,
            double_layer: p.double_layer,
            fibre_detail: p.fibre_detail,
        })
    }

    /// The implicit yarn geometry.
    pub fn geometry(&self) -> &WeaveGeometry {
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
    #[inline]
    pub fn resolve(&self, p: &MeshPoint, wo: Vec3) -> Resolved<'_> {
        match self.geometry.resolve(p, wo) {
            PatternResult::Gap => Resolved::Gap,
            PatternResult::Yarn(hit) => {
                let mut y = self.yarn_point(p, hit);
                y.prepare(wo);
                Resolved::Yarn(y)
            }
        }
    }

    /// The BYSDF at a yarn hit already mapped (e.g. by [`WeaveGeometry::map`]).
    #[inline]
    pub fn yarn_point(&self, p: &MeshPoint, hit: YarnHit) -> YarnPoint<'_> {
        YarnPoint {
            bsdf: self.yarn_bsdf(p, &hit),
            view: None,
            uv_offset: hit.uv - p.uv,
            hit,
        }
    }

    /// The BYSDF part of [`Self::yarn_point`]: fibre frame and AO (model.md §4.4), double-layer
    /// attenuations (§6), geometric normal and the family's (tinted) lobes.
    #[inline(always)]
    fn yarn_bsdf(&self, p: &MeshPoint, hit: &YarnHit) -> YarnBsdf<'_> {
        let fd = match hit.family {
            YarnFamily::Warp => &self.warp,
            YarnFamily::Weft => &self.weft,
        };
        let (frame, ao) = if self.fibre_detail {
            let d = fd.detail.lookup(hit);
            let sp = d.ao_ply * (1.0 - fd.thr_p) + fd.thr_p;
            let sf = d.ao_fibre * (1.0 - fd.thr_f) + fd.thr_f;
            (d.frame, sp * sf)
        } else {
            (yarn_frame(hit), 1.0)
        };
        // `if` rather than `f32::max`/`min` here and below: the same value for every input, NaN
        // included, without the NaN fix-up sequence.
        let r = if hit.radius > 1e-30 {
            hit.radius
        } else {
            1e-30
        };
        // τ = exp(−σ R G(s)) per layer (model.md §6, `weave::layer::transmittance`), σ = σR / R
        // the family's; the two layers' factors multiply, so each τ is one exponential of the
        // summed optical depth, `exp(−σR · (R G(s) + R_o G(s_o)) / R)`, with the depth shared
        // by τ_S and τ_B. `G(s) = ln(2 − |s|)` through `math::ln_1_2` (no libm call; the test
        // `attenuation_matches_eq4` in `tests/woven_material.rs` bounds the difference to the
        // layer module's `exp`/`ln` form).
        let both = self.double_layer && hit.other_present;
        // Both layers' `G` in one `math::ln_1_2_pair` (two SSE lanes, bit-identical to two
        // `ln_1_2`).
        let x = |s: f32| 2.0 - if s.abs() < 1.0 { s.abs() } else { 1.0 };
        let (g, g_other) = crate::math::ln_1_2_pair(x(hit.s), x(hit.s_other));
        let depth_r = if both {
            (hit.radius * g + hit.radius_other * g_other) / r
        } else {
            hit.radius * g / r
        };
        // Both exponentials in one call of `math::exp_pair` (two SSE lanes, no libm call;
        // relative error ≲ 3e-7, bounded in `tests/woven_fibre.rs`).
        let (tau_s, tau_b) =
            crate::math::exp_pair(-fd.sigma_spec_r * depth_r, -fd.sigma_body_r * depth_r);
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
    /// (model.md §8, G1's four-step test on a locally flat mesh): 1 lit, 0 occluded; 1 when
    /// shadowing is off or the light is behind the cloth.
    #[inline]
    pub fn shadow(&self, y: &YarnPoint<'_>, p: &MeshPoint, wo: Vec3, wi: Vec3) -> f32 {
        if !self.shadowing || self.geometry.visible(p, wo, &y.hit, wi) {
            1.0
        } else {
            0.0
        }
    }

    /// The light-independent part of [`Self::shadow`] at a yarn point resolved at `p` from `wo`
    /// (model.md §8 steps 1–2 and the per-point part of 3–4: [`ShadowQuery`]), built once per
    /// vertex and shared by every light direction there ([`Self::shadow_with`]). `None` when
    /// shadowing is off or the input is degenerate: then every direction is lit.
    #[inline]
    pub fn shadow_query(&self, y: &YarnPoint<'_>, p: &MeshPoint, wo: Vec3) -> Option<ShadowQuery> {
        if !self.shadowing {
            return None;
        }
        self.geometry.shadow_query(p, wo, &y.hit)
    }

    /// [`Self::shadow`] for the light direction `wi` from a prepared [`Self::shadow_query`]:
    /// the same value (1 lit, 0 occluded).
    #[inline]
    pub fn shadow_with(&self, q: &Option<ShadowQuery>, wi: Vec3) -> f32 {
        match q {
            Some(q) if !self.geometry.visible_at(q, wi) => 0.0,
            _ => 1.0,
        }
    }
}
