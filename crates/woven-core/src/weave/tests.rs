//! Tests of the geometry stage: the pattern and its centrelines, mapping, parallax, shadowing
//! and attenuation, against closed forms, dense marches and the explicit swept tubes; and the
//! probes and helpers they share.

mod attenuation_vs_tubes;
mod centreline;
mod mapping;
mod mapping_properties;
mod newton_refinement;
mod parallax;
mod parallax_vs_tubes;
mod pattern;
mod shadow;
mod shadow_vs_tubes;
mod solver;

use super::hit::{MeshPoint, YarnFamily};
use super::mapping::WeaveGeometry;
use glam::{Vec2, Vec3};

/// The unit direction at elevation `elev_deg` above the mesh plane and azimuth `az_deg`.
pub(super) fn dir(elev_deg: f32, az_deg: f32) -> Vec3 {
    let (e, a) = (elev_deg.to_radians(), az_deg.to_radians());
    Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
}

/// First downward crossing of the same yarn-top model by dense marching (docs/model.md A.3.5).
pub(super) fn dense_root(
    g: &WeaveGeometry,
    p: &MeshPoint,
    w: Vec3,
    fam: YarnFamily,
) -> Option<f64> {
    let (d0, d1) = g.layer_range(p, w, fam).unwrap();
    let steps = 4000;
    let h = (d1 - d0) / steps as f64;
    let mut prev = g.ray_gap(p, w, fam, d0);
    for k in 1..=steps {
        let d = d0 + k as f64 * h;
        let cur = g.ray_gap(p, w, fam, d);
        if let (Some((ga, ba)), Some((gb, bb))) = (prev, cur)
            && ba == bb
            && ga > 0.0
            && gb <= 0.0
        {
            let (mut lo, mut hi) = (d - h, d);
            for _ in 0..50 {
                let m = 0.5 * (lo + hi);
                match g.ray_gap(p, w, fam, m) {
                    Some((gm, bm)) if bm == ba && gm > 0.0 => lo = m,
                    _ => hi = m,
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev = cur;
    }
    None
}

/// A family's parallax solution along one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FamilySolution {
    /// Ray depth `d*` below the mesh (mirrored on the back side) at which this family is met.
    pub ray_depth: f64,
    /// Depth of this family's top below the mesh at the corrected UV (`H0' − top`); equals
    /// `ray_depth` at a bracketed root up to the solver residual.
    pub top_depth: f64,
    /// The corrected UV.
    pub uv: Vec2,
    /// Yarn-top evaluations this solve used (docs/model.md A.1's count: bracketed walk samples,
    /// refinement evaluations and the final one; the other modes their fixed counts).
    pub evals: u32,
}

impl WeaveGeometry {
    /// The configured yarn top of `family` at UV `uv` as seen from side `w` (mirrored height,
    /// world units), or `None` where the family is absent (`|s| > 1`). For tests and the
    /// explicit-geometry comparison.
    pub(crate) fn yarn_top_at(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
        uv: Vec2,
    ) -> Option<f64> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let cu = uv.x as f64 * self.cells_u;
        let cv = uv.y as f64 * self.cells_v;
        let (along, lat) = match family {
            YarnFamily::Warp => (cu, cv),
            YarnFamily::Weft => (cv, cu),
        };
        let fp = fam.at(&self.params.pattern, along, lat, None);
        (fp.s.abs() <= 1.0).then(|| self.tops().at(&fam, &fp))
    }

    /// `g(d) = (H0' − d) − top(UV(d))` of `family` along the ray of `w` through `p`
    /// (band from the position), `None` where absent; and the mirrored mesh height `H0'`.
    /// For dense-march tests of the solver.
    pub(crate) fn ray_gap(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
        d: f64,
    ) -> Option<(f64, i64)> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let fp = fam.at_depth(&self.params.pattern, d, None);
        (fp.s.abs() <= 1.0).then(|| (ctx.h0m - d - self.tops().at(&fam, &fp), fp.band))
    }

    /// The depth range `[H0' − (A + R), H0' + (A + R)]` of `family`'s layer along `w`.
    pub(crate) fn layer_range(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
    ) -> Option<(f64, f64)> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let ext = fam.amp + fam.r;
        Some((ctx.h0m - ext, ctx.h0m + ext))
    }

    /// Solves one family along the ray (docs/model.md §7.3) with the configured mode and yarn top;
    /// `None` when that family is not hit.
    pub(crate) fn solve_family(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
    ) -> Option<FamilySolution> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let (d_uv, top_depth, evals) = self.parallax().solve_until(&ctx, &fam, f64::INFINITY)?;
        let uv = Vec2::new(
            ((ctx.c0.0 + d_uv * ctx.g.0) / self.cells_u) as f32,
            ((ctx.c0.1 + d_uv * ctx.g.1) / self.cells_v) as f32,
        );
        Some(FamilySolution {
            ray_depth: d_uv,
            top_depth,
            uv,
            evals,
        })
    }
}
