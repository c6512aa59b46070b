//! Pattern mapping: from a mesh hit (UV, `dP/dU`, `dP/dV`, normal) to a point on an implicit warp
//! or weft yarn, or a gap (model.md §3.1–3.9; paper §4.1).
//!
//! [`WeaveGeometry`] holds the validated parameters ([`WeaveParams`]); per hit it builds a small
//! stack-only context from the [`MeshPoint`] (cell sizes, UV axes, radii, the UV Jacobian) and
//! evaluates the two families. [`WeaveGeometry::resolve`] (in [`super::parallax`]) adds the
//! parallax solve (§7) and is the normal entry point; [`WeaveGeometry::map`] maps at the given UV
//! without parallax.
//!
//! Units: UV axes and normals in the local shading frame (`z` = shading normal); radii are given
//! as fractions of the yarn spacing (`radius_warp` of the warp spacing `Δ_V`, `radius_weft` of the
//! weft spacing `Δ_U`); everything in a [`YarnHit`] is in world units.

use super::hit::{PatternResult, YarnFamily, YarnHit};
use super::parallax::{ParallaxMode, YarnTop};
use super::pattern::{WeavePattern, reduce};
use super::profile::{self, ArcLength, ArcTable, ProfileValue};
use crate::math;
use core::fmt;
use glam::{Vec2, Vec3};

/// The mesh hit handed to the pattern mapping. All vectors are in the local shading frame
/// (`z` = shading normal); `dpdu`/`dpdv` may be interpolated per-vertex derivatives, need not be
/// unit, orthogonal or tangent (their tangent-plane projections are used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshPoint {
    /// Texture coordinates of the hit.
    pub uv: Vec2,
    /// `dP/dU` (world length per unit U), local frame.
    pub dpdu: Vec3,
    /// `dP/dV`, local frame.
    pub dpdv: Vec3,
    /// Geometric normal, local frame (decides front/back side, model.md §7.5).
    pub ng: Vec3,
}

impl MeshPoint {
    /// A hit on a flat, axis-aligned UV layout: `dP/dU = size_u·x`, `dP/dV = size_v·y`,
    /// `n_g = z`.
    pub fn flat(uv: Vec2, size_u: f32, size_v: f32) -> Self {
        MeshPoint {
            uv,
            dpdu: Vec3::X * size_u,
            dpdv: Vec3::Y * size_v,
            ng: Vec3::Z,
        }
    }
}

/// Parameters of the implicit yarn geometry (model.md §2).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default = "crate::weave::pattern_serde::default_weave_params",
        deny_unknown_fields
    )
)]
pub struct WeaveParams {
    /// The weave matrix (rows = warps along U, columns = wefts along V, 1 = warp over weft).
    pub pattern: WeavePattern,
    /// Pattern tiles per unit U (`nU`).
    pub tiles_u: f32,
    /// Pattern tiles per unit V (`nV`).
    pub tiles_v: f32,
    /// Warp radius as a fraction of the warp spacing `Δ_V` (0.5 = touching), in `(0, 1]`.
    pub radius_warp: f32,
    /// Weft radius as a fraction of the weft spacing `Δ_U` (0.5 = touching), in `(0, 1]`.
    pub radius_weft: f32,
    /// Mesh height above the yarn mid-plane as a fraction of the layer half-thickness
    /// `A + max(R_w, R_f)`: 0 = mesh on the mid-surface (default), 1 = on the crests (§7.2).
    pub h0: f32,
    /// Parallax solver (§7.3); default `BracketedNewton { iters: 5, midpoint: true }`
    /// ([`ParallaxMode::DEFAULT`]).
    pub parallax: ParallaxMode,
    /// Yarn-top model for interlacing, parallax and shadows (§7.2); default `Envelope1`.
    pub yarn_top: YarnTop,
    /// Grazing guard: the normal component of the view direction is clamped to at least this
    /// (§7.1, default 0.05), in `(0, 1]`.
    pub grazing_min: f32,
    /// Shadow tolerance `ε_sh` as a fraction of `min(R_w, R_f)` (§8), in `[0, 1]`. Default
    /// 0.25: the smallest swept value whose shadowing error against swept tubes beats
    /// always-lit in every case at 30° and 15° light elevation (plain/twill/basket, touching and
    /// thin; `crates/woven-core/tests/shadow_vs_tubes.rs`, docs/validation.md).
    pub shadow_eps: f32,
}

impl WeaveParams {
    /// The model's defaults (touching yarns, mesh at the mid-surface, default parallax) for a
    /// pattern and tiling.
    pub fn new(pattern: WeavePattern, tiles_u: f32, tiles_v: f32) -> Self {
        WeaveParams {
            pattern,
            tiles_u,
            tiles_v,
            radius_warp: 0.5,
            radius_weft: 0.5,
            h0: 0.0,
            parallax: ParallaxMode::DEFAULT,
            yarn_top: YarnTop::Envelope1,
            grazing_min: 0.05,
            shadow_eps: 0.25,
        }
    }
}

/// Why [`WeaveParams`] were refused.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ParamError {
    /// A parameter is outside its range (or not finite).
    OutOfRange {
        /// Field name in [`WeaveParams`].
        name: &'static str,
        /// The value given.
        value: f32,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// An iteration count of a parallax mode is outside `1..=64`.
    BadIterations {
        /// The count given.
        iters: u32,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::OutOfRange {
                name,
                value,
                expected,
            } => write!(f, "weave parameter `{name}` = {value}: expected {expected}"),
            ParamError::BadIterations { iters } => {
                write!(f, "parallax iteration count {iters}: expected 1..=64")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ParamError {}

/// Validated implicit-yarn geometry for one woven material.
#[derive(Clone, Debug, PartialEq)]
pub struct WeaveGeometry {
    pub(crate) params: WeaveParams,
    /// `nU · W` (cells per unit U), `nV · H`.
    pub(crate) cells_u: f64,
    pub(crate) cells_v: f64,
    /// Arc-length tables of the warp and the weft for the ratio `A/Δ` of a mesh point with
    /// `|dP/dU| = |dP/dV|` (or both scaled by a power of two); other points compute their
    /// [`ArcLength`] per hit (model.md §3.6).
    pub(crate) arc: [ArcTable; 2],
}

/// Per-hit, per-family context (stack only): the family's along/lateral cell coordinates as
/// linear functions of the depth `d` along the ray, its scales and its mirrored amplitude.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fam {
    pub family: YarnFamily,
    /// Cell coordinate along the yarn at `d = 0` and its rate per unit depth.
    pub along0: f64,
    pub g_along: f64,
    /// Lateral cell coordinate at `d = 0` and its rate.
    pub lat0: f64,
    pub g_lat: f64,
    /// World size of one cell along the yarn.
    pub delta_along: f64,
    /// `1 / delta_along` (a multiply instead of a division per yarn-top evaluation).
    pub inv_delta: f64,
    /// `s = (lat − band − ½) · lat_k`.
    pub lat_k: f64,
    /// Radius (world).
    pub r: f64,
    /// Amplitude `A` (world, physical sign).
    pub amp: f64,
    /// Side sign σ (+1 front, −1 back): mirrored height = σ · physical height.
    pub side: f64,
}

/// One family evaluated at a point: mirrored-height quantities for selection and solving.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FamPoint {
    pub band: i64,
    pub along: f64,
    pub s: f64,
    /// Physical centreline height and physical world slope along the yarn.
    pub h: f64,
    pub slope: f64,
    /// The centreline value `Y`, `Y'` they were computed from.
    pub pv: ProfileValue,
}

/// The direction-free part of a per-hit context (see [`WeaveGeometry::context_base`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CtxBase {
    /// Tangent-plane projections of `dP/dU`, `dP/dV` and their determinant.
    pub pu: Vec2,
    pub pv: Vec2,
    pub det: f32,
    /// Cell sizes `Δ_U`, `Δ_V` (world).
    pub du_cell: f64,
    pub dv_cell: f64,
    /// `1 / Δ_U`, `1 / Δ_V`.
    pub inv_du: f64,
    pub inv_dv: f64,
    /// Tangent-plane UV axes (unit, local frame, z = 0).
    pub e_u: Vec3,
    pub e_v: Vec3,
    /// Radii (world) and amplitude `A`.
    pub r_w: f64,
    pub r_f: f64,
    pub amp: f64,
    /// Lateral scales `s = (lat − band − ½) · k`.
    pub k_w: f64,
    pub k_f: f64,
    /// Physical mesh height `H0` above the mid-plane (world).
    pub h0: f64,
}

/// A solver's centreline value `Y`, `Y'` at its solution, with the yarn (band) it belongs to.
pub(crate) type ProfileHint = Option<(i64, ProfileValue)>;

/// Per-hit context.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx {
    pub warp: Fam,
    pub weft: Fam,
    /// Mirrored mesh height `H0' = σ H0`.
    pub h0m: f64,
    /// Tangent-plane UV axes (unit, local frame, z = 0).
    pub e_u: Vec3,
    pub e_v: Vec3,
    /// Clamped normal component of `w`.
    #[allow(dead_code)]
    pub w_n: f32,
    /// Side sign.
    pub side: f32,
    /// `(cu, cv)` at `d = 0`.
    pub c0: (f64, f64),
    /// `d(cu, cv)/d(depth)`.
    pub g: (f64, f64),
}

impl Fam {
    /// The family's data at depth `d` along the ray, lateral band fixed to `band` (or taken from
    /// the position when `None`).
    #[inline]
    pub fn at_depth(&self, pattern: &WeavePattern, d: f64, band: Option<i64>) -> FamPoint {
        let along = self.along0 + d * self.g_along;
        let lat = self.lat0 + d * self.g_lat;
        self.at(pattern, along, lat, band)
    }

    /// The family's data at cell coordinates (`along`, `lat`).
    #[inline]
    pub fn at(&self, pattern: &WeavePattern, along: f64, lat: f64, band: Option<i64>) -> FamPoint {
        let band = band.unwrap_or_else(|| profile::floor_i64(lat));
        let pv = profile::centreline(pattern, self.family, band, along);
        self.with_profile(band, along, lat, pv)
    }

    /// [`Self::at`] with the centreline value `pv` at `along` of yarn `band` already known.
    #[inline(always)]
    pub fn with_profile(&self, band: i64, along: f64, lat: f64, pv: ProfileValue) -> FamPoint {
        let s = (lat - band as f64 - 0.5) * self.lat_k;
        FamPoint {
            band,
            along,
            s,
            h: self.amp * pv.y,
            slope: self.amp * pv.dy * self.inv_delta,
            pv,
        }
    }

    /// Band (global yarn index) and lateral phase `s` at lateral coordinate `lat` (no profile).
    #[inline(always)]
    pub fn band_s(&self, lat: f64) -> (i64, f64) {
        let band = profile::floor_i64(lat);
        (band, (lat - band as f64 - 0.5) * self.lat_k)
    }

    /// Mirrored centreline height at `along` of yarn `band` (used by `Envelope1`/`Exact`).
    #[inline]
    pub fn height_m(&self, pattern: &WeavePattern, band: i64, along: f64) -> f64 {
        self.side * self.amp * profile::centreline_y(pattern, self.family, band, along)
    }
}

impl WeaveGeometry {
    /// Validates the parameters (model.md §2).
    pub fn new(params: WeaveParams) -> Result<Self, ParamError> {
        let check = |name: &'static str, v: f32, ok: bool, expected: &'static str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(ParamError::OutOfRange {
                    name,
                    value: v,
                    expected,
                })
            }
        };
        check("tiles_u", params.tiles_u, params.tiles_u > 0.0, "> 0")?;
        check("tiles_v", params.tiles_v, params.tiles_v > 0.0, "> 0")?;
        let r_ok = |r: f32| r > 0.0 && r <= 1.0;
        check(
            "radius_warp",
            params.radius_warp,
            r_ok(params.radius_warp),
            "in (0, 1]",
        )?;
        check(
            "radius_weft",
            params.radius_weft,
            r_ok(params.radius_weft),
            "in (0, 1]",
        )?;
        check("h0", params.h0, params.h0.abs() <= 4.0, "in [-4, 4]")?;
        check(
            "grazing_min",
            params.grazing_min,
            params.grazing_min > 0.0 && params.grazing_min <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "shadow_eps",
            params.shadow_eps,
            params.shadow_eps >= 0.0 && params.shadow_eps <= 1.0,
            "in [0, 1]",
        )?;
        let iters = match params.parallax {
            ParallaxMode::Off | ParallaxMode::PaperTwoStep { .. } => 1,
            ParallaxMode::FixedPoint { n } => n,
            ParallaxMode::Bracketed { iters, .. } | ParallaxMode::BracketedNewton { iters, .. } => {
                iters
            }
        };
        if !(1..=64).contains(&iters) {
            return Err(ParamError::BadIterations { iters });
        }
        let cells_u = params.tiles_u as f64 * params.pattern.width() as f64;
        let cells_v = params.tiles_v as f64 * params.pattern.height() as f64;
        // A/Δ of each family at a point with |dP/dU| = |dP/dV| = 1, by the operations of
        // `context_base` and `build_hit` (so such hits find their table by exact comparison).
        let (du_cell, dv_cell) = (1.0 / cells_u, 1.0 / cells_v);
        let amp = 0.5 * (params.radius_warp as f64 * dv_cell + params.radius_weft as f64 * du_cell);
        let arc = [ArcTable::new(amp / du_cell), ArcTable::new(amp / dv_cell)];
        Ok(WeaveGeometry {
            params,
            cells_u,
            cells_v,
            arc,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &WeaveParams {
        &self.params
    }

    /// The pattern.
    pub fn pattern(&self) -> &WeavePattern {
        &self.params.pattern
    }

    /// Builds the per-hit context for direction `w` (from the surface towards the ray origin).
    /// `None` for degenerate input (non-finite values, zero-length or parallel UV axes).
    #[inline(always)]
    pub(crate) fn context(&self, p: &MeshPoint, w: Vec3) -> Option<Ctx> {
        let base = self.context_base(p)?;
        if !(p.uv.is_finite() && w.is_finite()) {
            return None;
        }
        let side: f32 = if w.dot(p.ng) < 0.0 { -1.0 } else { 1.0 };
        Some(self.context_dir(&base, p.uv, w, side))
    }

    /// The direction-free half of [`Self::context`] (cell sizes, UV axes, radii, lateral
    /// scales): one per mesh point, shared by every direction evaluated there (the shadow
    /// test's light directions, [`super::shadow::ShadowQuery`]). `None` for degenerate UV axes.
    #[inline(always)]
    pub(crate) fn context_base(&self, p: &MeshPoint) -> Option<CtxBase> {
        let prm = &self.params;
        let len_u = p.dpdu.length() as f64;
        let len_v = p.dpdv.length() as f64;
        let du_cell = len_u / self.cells_u; // Δ_U
        let dv_cell = len_v / self.cells_v; // Δ_V
        let pu = Vec2::new(p.dpdu.x, p.dpdu.y);
        let pv = Vec2::new(p.dpdv.x, p.dpdv.y);
        let det = pu.perp_dot(pv);
        let cells_ok = du_cell > 0.0 && dv_cell > 0.0 && du_cell.is_finite() && dv_cell.is_finite();
        let axes_ok = det.abs() > 1e-12 * pu.length_squared().max(pv.length_squared());
        if !(cells_ok && axes_ok) {
            return None;
        }
        let e_u = Vec3::new(pu.x, pu.y, 0.0).normalize();
        let e_v = Vec3::new(pv.x, pv.y, 0.0).normalize();
        let r_w = prm.radius_warp as f64 * dv_cell;
        let r_f = prm.radius_weft as f64 * du_cell;
        let amp = 0.5 * (r_w + r_f);
        // L_w = n × e_U, L_f = n × e_V (exact for any slope, §3.4).
        let l_w = Vec3::Z.cross(e_u);
        let l_f = Vec3::Z.cross(e_v);
        let k_w = dv_cell * e_v.dot(l_w) as f64 / r_w;
        let k_f = du_cell * e_u.dot(l_f) as f64 / r_f;
        let h0 = prm.h0 as f64 * (amp + r_w.max(r_f));
        Some(CtxBase {
            pu,
            pv,
            det,
            du_cell,
            dv_cell,
            inv_du: 1.0 / du_cell,
            inv_dv: 1.0 / dv_cell,
            e_u,
            e_v,
            r_w,
            r_f,
            amp,
            k_w,
            k_f,
            h0,
        })
    }

    /// The per-direction half of [`Self::context`]: `w` (finite, from the surface towards the
    /// ray origin) seen from side `side` (±1, from `w · n_g`) at UV `uv` (finite).
    #[inline(always)]
    pub(crate) fn context_dir(&self, b: &CtxBase, uv: Vec2, w: Vec3, side: f32) -> Ctx {
        let w_n = (side * w.z).max(self.params.grazing_min);
        // World offset per unit depth (§7.1): −(w_t, w_b)/w_n; UV through the inverse Jacobian.
        let off = Vec2::new(-w.x / w_n, -w.y / w_n);
        let (pu, pv) = (b.pu, b.pv);
        let du = (off.x * pv.y - off.y * pv.x) / b.det;
        let dv = (pu.x * off.y - pu.y * off.x) / b.det;
        let g = (du as f64 * self.cells_u, dv as f64 * self.cells_v);
        let c0 = (uv.x as f64 * self.cells_u, uv.y as f64 * self.cells_v);
        let sd = side as f64;
        let warp = Fam {
            family: YarnFamily::Warp,
            along0: c0.0,
            g_along: g.0,
            lat0: c0.1,
            g_lat: g.1,
            delta_along: b.du_cell,
            inv_delta: b.inv_du,
            lat_k: b.k_w,
            r: b.r_w,
            amp: b.amp,
            side: sd,
        };
        let weft = Fam {
            family: YarnFamily::Weft,
            along0: c0.1,
            g_along: g.1,
            lat0: c0.0,
            g_lat: g.0,
            delta_along: b.dv_cell,
            inv_delta: b.inv_dv,
            lat_k: b.k_f,
            r: b.r_f,
            amp: b.amp,
            side: sd,
        };
        Ctx {
            warp,
            weft,
            h0m: sd * b.h0,
            e_u: b.e_u,
            e_v: b.e_v,
            w_n,
            side,
            c0,
            g,
        }
    }

    /// Pattern mapping at the mesh point's own UV, no parallax (model.md §3.9): selection by the
    /// configured yarn top (§3.7), side from `w · n_g` (§7.5).
    pub fn map(&self, p: &MeshPoint, w: Vec3) -> PatternResult {
        match self.context(p, w) {
            None => PatternResult::Gap,
            Some(ctx) => {
                let a = self.top_depth_pv(&ctx, &ctx.warp, 0.0);
                let b = self.top_depth_pv(&ctx, &ctx.weft, 0.0);
                self.finish(
                    &ctx,
                    p,
                    a.map(|(d, hint)| (0.0, d, hint)),
                    b.map(|(d, hint)| (0.0, d, hint)),
                )
            }
        }
    }

    /// Depth `H0' − top` of family `fam` at ray depth `d` (band from the position); `None` if
    /// the family is absent there (`|s| > 1`).
    #[inline]
    pub(crate) fn top_depth(&self, ctx: &Ctx, fam: &Fam, d: f64) -> Option<f64> {
        self.top_depth_pv(ctx, fam, d).map(|(t, _)| t)
    }

    /// [`Self::top_depth`] and the centreline value it used (for [`Self::build_hit`]).
    #[inline]
    pub(crate) fn top_depth_pv(&self, ctx: &Ctx, fam: &Fam, d: f64) -> Option<(f64, ProfileHint)> {
        let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
        if s.abs() > 1.0 {
            return None;
        }
        let fp = fam.at_depth(&self.params.pattern, d, Some(band));
        Some((ctx.h0m - self.top(fam, &fp), Some((band, fp.pv))))
    }

    /// Interlacing and output (§3.7, §7.4): each family's `(ray depth at which its UV is taken,
    /// depth of its top below the mesh)` if hit; the smaller top depth wins (ties: warp).
    pub(crate) fn finish(
        &self,
        ctx: &Ctx,
        p: &MeshPoint,
        warp: Option<(f64, f64, ProfileHint)>,
        weft: Option<(f64, f64, ProfileHint)>,
    ) -> PatternResult {
        let pick = match (warp, weft) {
            (None, None) => return PatternResult::Gap,
            (Some(a), None) => (YarnFamily::Warp, a),
            (None, Some(b)) => (YarnFamily::Weft, b),
            (Some(a), Some(b)) => {
                if a.1 <= b.1 {
                    (YarnFamily::Warp, a)
                } else {
                    (YarnFamily::Weft, b)
                }
            }
        };
        let (family, (d_uv, depth, hint)) = pick;
        PatternResult::Yarn(self.build_hit(ctx, p, family, d_uv, depth, hint))
    }

    /// Fills a [`YarnHit`] for `family` at the UV reached at ray depth `d_uv`; `hint`: the
    /// solver's centreline value there (used when its band is the band at that UV, which gives
    /// the same numbers as evaluating it again).
    pub(crate) fn build_hit(
        &self,
        ctx: &Ctx,
        p: &MeshPoint,
        family: YarnFamily,
        d_uv: f64,
        depth: f64,
        hint: ProfileHint,
    ) -> YarnHit {
        let pat = &self.params.pattern;
        let cu = ctx.c0.0 + d_uv * ctx.g.0;
        let cv = ctx.c0.1 + d_uv * ctx.g.1;
        let (me, other, e_along) = match family {
            YarnFamily::Warp => (&ctx.warp, &ctx.weft, ctx.e_u),
            YarnFamily::Weft => (&ctx.weft, &ctx.warp, ctx.e_v),
        };
        let (along, lat, olat) = match family {
            YarnFamily::Warp => (cu, cv, cu),
            YarnFamily::Weft => (cv, cu, cv),
        };
        let fp = match hint {
            Some((band, pv)) if band == profile::floor_i64(lat) => {
                me.with_profile(band, along, lat, pv)
            }
            _ => me.at(pat, along, lat, None),
        };
        let s = fp.s.clamp(-1.0, 1.0) as f32;
        let n = Vec3::Z;
        let tangent = (e_along + n * fp.slope as f32).normalize();
        let ref_normal = (n - tangent * n.dot(tangent)).normalize();
        let lateral = ref_normal.cross(tangent);
        let c = math::safe_sqrt(1.0 - s * s);
        let (psi, normal) = if ctx.side > 0.0 {
            (math::asin(s), lateral * s + ref_normal * c)
        } else {
            (math::PI - math::asin(s), lateral * s - ref_normal * c)
        };
        let (_, s_other) = other.band_s(olat);
        let a_over_delta = me.amp / me.delta_along;
        let table = match family {
            YarnFamily::Warp => &self.arc[0],
            YarnFamily::Weft => &self.arc[1],
        };
        let l = if a_over_delta == table.a_over_delta {
            table.length(pat, family, fp.band, along)
        } else {
            ArcLength::new(a_over_delta).length(pat, family, fp.band, along)
        } * me.delta_along;
        let i = profile::floor_i64(cv);
        let j = profile::floor_i64(cu);
        let cell = (
            reduce(i, pat.height()) as u32,
            reduce(j, pat.width()) as u32,
        );
        let uv = Vec2::new((cu / self.cells_u) as f32, (cv / self.cells_v) as f32);
        let uv = if d_uv == 0.0 { p.uv } else { uv };
        YarnHit {
            family,
            yarn_id: fp.band,
            cell,
            uv,
            s,
            psi,
            l,
            centre_height: fp.h as f32,
            depth: depth as f32,
            tangent,
            ref_normal,
            lateral,
            normal,
            radius: me.r as f32,
            other_present: s_other.abs() <= 1.0,
            s_other: s_other.clamp(-1.0, 1.0) as f32,
            radius_other: other.r as f32,
        }
    }
}
