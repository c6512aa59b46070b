//! Probes of the parallax solver for tests and the explicit-geometry comparison.

use super::hit::{MeshPoint, YarnFamily};
use super::mapping::WeaveGeometry;
use glam::{Vec2, Vec3};

/// A family's parallax solution along one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FamilySolution {
    /// Ray depth `d*` below the mesh (mirrored on the back side) at which this family is met.
    pub ray_depth: f64,
    /// Depth of this family's top below the mesh at the corrected UV (`H0' − top`); equals
    /// `ray_depth` at a bracketed root up to the solver residual.
    pub top_depth: f64,
    /// The corrected UV.
    pub uv: Vec2,
    /// Yarn-top evaluations this solve used (model.md A.1's count: bracketed walk samples,
    /// refinement evaluations and the final one; the other modes their fixed counts).
    pub evals: u32,
}

impl WeaveGeometry {
    /// The configured yarn top of `family` at UV `uv` as seen from side `w` (mirrored height,
    /// world units), or `None` where the family is absent (`|s| > 1`). For tests and the
    /// explicit-geometry comparison.
    pub fn yarn_top_at(&self, p: &MeshPoint, w: Vec3, family: YarnFamily, uv: Vec2) -> Option<f64> {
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
    pub fn ray_gap(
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
    pub fn layer_range(&self, p: &MeshPoint, w: Vec3, family: YarnFamily) -> Option<(f64, f64)> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let ext = fam.amp + fam.r;
        Some((ctx.h0m - ext, ctx.h0m + ext))
    }

    /// Solves one family along the ray (model.md §7.3) with the configured mode and yarn top;
    /// `None` when that family is not hit.
    pub fn solve_family(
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
