//! Pattern mapping: from a mesh hit (UV, `dP/dU`, `dP/dV`, normal) to a point on an implicit warp
//! or weft yarn, or a gap (docs/model.md §3.1–3.9; paper §4.1).
//!
//! [`WeaveGeometry`] holds the validated parameters ([`WeaveParams`]); per hit it builds a small
//! stack-only context from the [`MeshPoint`] (cell sizes, UV axes, radii, the UV Jacobian) and
//! evaluates the two families. [`WeaveGeometry::resolve`] adds the parallax solve (paper §5.3,
//! §6.2; docs/model.md §7) and is the normal entry point; the tests' `map` maps at the mesh UV
//! without parallax.
//!
//! Units: UV axes and normals in the local shading frame (`z` = shading normal); radii are given
//! as fractions of the yarn spacing (`radius_warp` of the warp spacing `Δ_V`, `radius_weft` of the
//! weft spacing `Δ_U`); everything in a [`YarnHit`] is in world units.

use super::arc_length::{ArcLength, ArcTable};
use super::context::{Ctx, CtxBase, ProfileHint};
use super::hit::{PatternResult, YarnAxes, YarnFamily, YarnHit};
use super::parallax::Parallax;
#[cfg(test)]
use super::pattern::WeavePattern;
use super::pattern::reduce;
use super::profile;
use super::yarn_top::Tops;
use glam::{Vec2, Vec3};

use super::hit::MeshPoint;
use super::params::WeaveParams;
use crate::error::ParamError;

/// Validated implicit-yarn geometry for one woven material.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct WeaveGeometry {
    pub(crate) params: WeaveParams,
    /// `nU · W` (cells per unit U), `nV · H`.
    pub(crate) cells_u: f64,
    pub(crate) cells_v: f64,
    /// Arc-length tables of the warp and the weft for the ratio `A/Δ` of a mesh point with
    /// `|dP/dU| = |dP/dV|` (or both scaled by a power of two); other points compute their
    /// [`ArcLength`] per hit (docs/model.md §3.6).
    pub(crate) arc: [ArcTable; 2],
}

impl WeaveGeometry {
    /// Validates the parameters (docs/model.md §2).
    pub(crate) fn new(params: WeaveParams) -> Result<Self, ParamError> {
        params.validate()?;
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

    /// The configured yarn-top model on the pattern.
    #[inline(always)]
    pub(crate) fn tops(&self) -> Tops<'_> {
        Tops {
            pattern: &self.params.pattern,
            model: self.params.yarn_top,
        }
    }

    /// The configured parallax solver.
    #[inline(always)]
    pub(crate) fn parallax(&self) -> Parallax<'_> {
        Parallax {
            tops: self.tops(),
            mode: self.params.parallax,
        }
    }

    /// The per-hit context for direction `w` (from the surface towards the ray origin); `None`
    /// for degenerate input (non-finite UV or `w`, a zero `w`, degenerate UV axes).
    #[inline(always)]
    pub(crate) fn context(&self, p: &MeshPoint, w: Vec3) -> Option<Ctx> {
        let base = self.context_base(p)?;
        if !(p.uv.is_finite() && w.is_finite() && w != Vec3::ZERO) {
            return None;
        }
        let side: f32 = if w.dot(p.ng) < 0.0 { -1.0 } else { 1.0 };
        Some(Ctx::with_base(&base, p.uv, w, side))
    }

    /// The direction-free half of [`Self::context`], shared by every direction at one point.
    #[inline(always)]
    pub(crate) fn context_base(&self, p: &MeshPoint) -> Option<CtxBase> {
        CtxBase::new(&self.params, self.cells_u, self.cells_v, p)
    }

    /// Parallax + pattern mapping (docs/model.md §7.6; paper §5.3, §6.2): `w` points from the
    /// surface towards the ray's origin (`wo` for camera rays, `wi` for the light ray of the
    /// shadow test), local frame. O(1) per call (bounded iterations), no allocation. Degenerate
    /// input gives a gap.
    pub(crate) fn resolve(&self, p: &MeshPoint, w: Vec3) -> PatternResult {
        let Some(ctx) = self.context(p, w) else {
            return PatternResult::Gap;
        };
        let (a, b) = self.parallax().solve_both(&ctx);
        self.finish(&ctx, p, a, b)
    }

    /// Only the depth below the mesh (`H0' − top`, world units, mirrored on the back side) of the
    /// first yarn along the ray: the [`YarnHit::depth`] that [`Self::resolve`] would return,
    /// without building the hit (no frames, no arc length). `None` for a gap.
    pub(crate) fn first_depth(&self, p: &MeshPoint, w: Vec3) -> Option<f32> {
        let ctx = self.context(p, w)?;
        self.parallax().first_depth(&ctx)
    }

    #[cfg(test)]
    /// The parameters.
    pub(crate) fn params(&self) -> &WeaveParams {
        &self.params
    }

    #[cfg(test)]
    /// The pattern.
    pub(crate) fn pattern(&self) -> &WeavePattern {
        &self.params.pattern
    }

    #[cfg(test)]
    /// Pattern mapping at the mesh point's own UV, no parallax (docs/model.md §3.9): selection by the
    /// configured yarn top (docs/model.md §3.7), side from `w · n_g` (§7.5).
    pub(crate) fn map(&self, p: &MeshPoint, w: Vec3) -> PatternResult {
        match self.context(p, w) {
            None => PatternResult::Gap,
            Some(ctx) => {
                let a = self.tops().depth_pv(&ctx, &ctx.warp, 0.0);
                let b = self.tops().depth_pv(&ctx, &ctx.weft, 0.0);
                self.finish(
                    &ctx,
                    p,
                    a.map(|(d, hint)| (0.0, d, hint)),
                    b.map(|(d, hint)| (0.0, d, hint)),
                )
            }
        }
    }

    /// Interlacing and output (docs/model.md §3.7, §7.4; paper §4.1): each family's `(ray depth at which its UV is taken,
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
        let axes = YarnAxes::new(e_along, fp.slope as f32);
        let (psi, normal) = axes.cross_section(s, ctx.side > 0.0);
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
        let uv = if d_uv == 0.0 {
            p.uv
        } else {
            // The multiples of the wrap period taken off the mesh point's cell coordinates
            // (0 unless it lies beyond half a period), put back: the UV near the mesh UV.
            let shift = (
                p.uv.x as f64 * self.cells_u - ctx.c0.0,
                p.uv.y as f64 * self.cells_v - ctx.c0.1,
            );
            Vec2::new(
                ((cu + shift.0) / self.cells_u) as f32,
                ((cv + shift.1) / self.cells_v) as f32,
            )
        };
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
            tangent: axes.tangent,
            ref_normal: axes.ref_normal,
            lateral: axes.lateral,
            normal,
            radius: me.r as f32,
            other_present: s_other.abs() <= 1.0,
            s_other: s_other.clamp(-1.0, 1.0) as f32,
            radius_other: other.r as f32,
        }
    }
}
