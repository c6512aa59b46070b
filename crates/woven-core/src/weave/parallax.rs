//! Parallax without a heightfield texture (model.md §7; paper §5.3, §6.2, §7.3.1).
//!
//! The ray enters the mesh at the hit along `−w`; at depth `d` below the mesh (along `n`,
//! mirrored on the back side, §7.5) it has moved sideways by `Δ(d) = −d·(w_t, w_b)/w_n` (the
//! **corrected** sign of model.md §7.1, not Eq. 5's), converted to UV with the inverse
//! tangent-plane Jacobian. Each family is solved on its own yarn-top model ([`YarnTop`]) with the
//! chosen [`ParallaxMode`]; the family hit first along the ray wins (§7.4). Every solve is bounded
//! (at most [`MAX_PIECES`] pieces and a fixed iteration count) and allocates nothing.
//!
//! ## Why the default is the bracketed first crossing on [`YarnTop::Envelope1`]
//!
//! The default, `BracketedNewton { iters: 5, midpoint: true }`, walks exactly as
//! `Bracketed { iters: 4, midpoint: true }` (model.md §7.3 steps 1–3) and refines the bracket by
//! safeguarded Newton (step 4′, [`ParallaxMode::BracketedNewton`]) instead of four Illinois
//! steps; the table below is `tests/fig4.rs` with it (the Illinois default of session 2 gave
//! the same table except 11 of its ~230 numbers, each by at most 0.0007 in normal error,
//! 0.001 cells or 0.1 points — 3 of 3000 rays, e.g. twill 2/2 at 45°: 2.7 → 2.6 %).
//!
//! Measured against swept tubes along the same centrelines (`tests/fig4.rs`, 3000 orthographic
//! rays per case, mesh at the mid-plane; full tables in `docs/validation.md`). Mean UV error in
//! cells / wrong warp-weft-gap class in %, touching yarns (`R = 0.5 Δ`):
//!
//! | pattern, elevation | no parallax | paper two-step A | two-step B | **default** | same on `Exact` |
//! |---|---|---|---|---|---|
//! | plain, 60° | 0.477 / 42.0 | 0.565 / 37.4 | 0.488 / 38.6 | **0.038 / 2.8** | 0.001 / 1.1 |
//! | plain, 45° | 0.832 / 56.5 | 0.875 / 46.2 | 0.789 / 51.9 | **0.067 / 5.2** | 0.002 / 1.4 |
//! | plain, 30° | 1.459 / 46.1 | 1.636 / 39.9 | 1.401 / 44.0 | **0.117 / 10.4** | 0.011 / 2.6 |
//! | twill 2/2, 45° | 0.865 / 36.4 | 1.034 / 33.4 | 0.853 / 34.1 | **0.032 / 2.6** | 0.003 / 1.1 |
//! | basket 2×2, 45° | 0.862 / 36.7 | 1.034 / 33.9 | 0.861 / 33.1 | **0.029 / 2.3** | 0.002 / 0.7 |
//! | satin 5, 45° | 0.871 / 28.9 | 1.124 / 24.2 | 0.850 / 24.9 | **0.028 / 1.8** | 0.003 / 0.9 |
//!
//! Thin yarns (`R = 0.35 Δ`) at 30°: no parallax 0.88–0.92 cells / 46–59 %, default
//! 0.023–0.039 / 3.1–8.7 %. The paper's two-step procedure on the centreline is no better than no
//! parallax; the default beats no parallax in normal error, UV error and class at every oblique
//! elevation for plain, twill 2/1, twill 2/2, basket and satin 5, and equals it at 90°. Cost
//! (valgrind callgrind, the `benches/geometry.rs` stream of 1024 rays): with the Illinois
//! refinement 4303 instructions per `resolve` on a 2×2 pattern, 4867 on 16384² (4886 / 5523
//! before the session-2 work: run reads of the over/under window, shorter sine/cosine
//! polynomials, unrolled cut search, the solver's profile value reused for the hit, the deeper
//! family's refinement cut short); with the Newton refinement (2.2 instead of 5 yarn-top
//! evaluations per refined family on that stream, the walk's 3.0 unchanged) see
//! [`ParallaxMode::BracketedNewton`]. Session 3 (same results except the yarn length's last
//! bits, see [`super::profile::ArcTable`]): the family likely met first (the one on top in the
//! cell where the ray passes the crest level) is walked first, so the other walk stops at its
//! bracket; the arc length of the hit comes from a per-material table; with parallax `Off` the
//! centreline value is kept for the hit.

use super::hit::{PatternResult, YarnFamily};
use super::mapping::{Ctx, Fam, FamPoint, MeshPoint, ProfileHint, WeaveGeometry};
use super::pattern::WeavePattern;
use super::profile;
use super::profile::ProfileValue;
use crate::math;
use glam::{Vec2, Vec3};

/// Which reading of the paper's two-step procedure (model.md §7.3): the second offset starts
/// from `UV0` (A) or from `UV1` (B).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TwoStepReading {
    /// `UV2 = UV0 + Δ(r2)`.
    A,
    /// `UV2 = UV1 + Δ(r2)`.
    B,
}

/// Parallax solver (model.md §7.3): [`Off`](Self::Off), the paper's
/// [`PaperTwoStep`](Self::PaperTwoStep), [`FixedPoint`](Self::FixedPoint), the bracketed
/// first-crossing search with Illinois refinement [`Bracketed`](Self::Bracketed) and the same
/// search with safeguarded Newton refinement [`BracketedNewton`](Self::BracketedNewton) (the
/// default, [`Self::DEFAULT`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub enum ParallaxMode {
    /// No parallax: both families mapped at the mesh UV.
    Off,
    /// The paper's two steps (§6.2): centreline depth, then the flipped sinusoid.
    PaperTwoStep {
        /// Where the second offset starts.
        reading: TwoStepReading,
    },
    /// `d_{k+1} = r(UV0 + Δ(d_k))`, `n` times from `d_0 = 0`.
    FixedPoint {
        /// Iterations (1..=64).
        n: u32,
    },
    /// First downward crossing of the yarn top along the ray: piecewise bracketing plus Illinois
    /// regula falsi (model.md §7.3; `iters = 4`, `midpoint = true` was the default measured in
    /// model.md A.3, now refined by [`ParallaxMode::BracketedNewton`]).
    Bracketed {
        /// Illinois steps in the bracket (1..=64).
        iters: u32,
        /// Also test the middle of each piece (catches rays that dip into a rounded top).
        midpoint: bool,
    },
    /// The same first-crossing bracket as [`ParallaxMode::Bracketed`] (model.md §7.3 steps
    /// 1–3), refined by a safeguarded Newton iteration on the gap function `g` instead of
    /// Illinois steps (§7.3 step 4′; the default, `iters = 5`, `midpoint = true`): one
    /// false-position start in the bracket, then Newton steps with the analytic slope of the
    /// Envelope1 top (profile `Y'`, `Y''` and the lateral `dρ/dd`). The bracket is kept up to
    /// date with every evaluation; a Newton step that would leave it, or that follows a step
    /// which failed to halve `|g|` (a yarn edge's square-root slope, a kink of the shifted
    /// profile), is replaced by an Illinois false-position step. It stops as soon as a Newton
    /// step moves the solution by at most [`NEWTON_TOL`] cells (along, across and in depth)
    /// and takes that step without evaluating the top again (its linear model gives the
    /// top's depth, `= d*`, and the centreline there by its Taylor polynomial). Envelope1
    /// only: on the other yarn tops this mode refines exactly as `Bracketed` with `iters`
    /// Illinois steps.
    BracketedNewton {
        /// Upper bound on the yarn-top evaluations in the bracket (1..=64); a ray that has not
        /// converged by then gets one more evaluation at its last estimate (as `Bracketed`).
        iters: u32,
        /// As in [`ParallaxMode::Bracketed`].
        midpoint: bool,
    },
}

/// Convergence tolerance of [`ParallaxMode::BracketedNewton`], in cells: a Newton step `δ` of
/// the ray depth is accepted as the solution when `|δ| (|g_along| + |g_lat| + 1/Δ) ≤ NEWTON_TOL`
/// (its UV and depth change, in cells) — the 1e-3-cell agreement criterion of model.md A.3.5.
/// The returned point's own error is of order `δ²` (`tests/geometry_newton.rs`: within 1e-3
/// cells of the fully converged root for 99.86–100 % of solves, against 99.3–99.8 % for
/// `Bracketed { 4, midpoint }`; 5.8–6.4 instead of 8.4–9.2 yarn-top evaluations per solved
/// family).
pub const NEWTON_TOL: f64 = 1e-3;

impl ParallaxMode {
    /// `BracketedNewton { iters: 5, midpoint: true }`: the walk of `Bracketed { 4, midpoint }`
    /// with the safeguarded Newton refinement (model.md §7.3 step 4′); the same Fig. 4 table
    /// within sampling noise, at least its agreement with a dense march, fewer yarn-top
    /// evaluations: 4098 instead of 4303 callgrind instructions per `resolve` (2×2 pattern,
    /// the `benches/geometry.rs` stream), 4657 instead of 4867 on 16384².
    pub const DEFAULT: ParallaxMode = ParallaxMode::BracketedNewton {
        iters: 5,
        midpoint: true,
    };
}

impl ParallaxMode {
    /// `(iters, midpoint, newton)` of the two bracketed modes, `None` for the others.
    #[inline(always)]
    pub(crate) fn bracketed(self) -> Option<(u32, bool, bool)> {
        match self {
            ParallaxMode::Bracketed { iters, midpoint } => Some((iters, midpoint, false)),
            ParallaxMode::BracketedNewton { iters, midpoint } => Some((iters, midpoint, true)),
            _ => None,
        }
    }
}

impl Default for ParallaxMode {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Yarn-top model: the height of a family's surface above a point (model.md §7.2). With `h`,
/// `h'` the centreline height and world slope, `cos α = 1/sqrt(1 + h'²)`, `ρ = R sqrt(1 − s²)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum YarnTop {
    /// `h(x)` (the paper's §6.2 heightfield).
    Centreline,
    /// `h(x) + ρ cos α` (paper §7.3.1).
    Corrected,
    /// `h(x + ρ sin α) + ρ cos α` — the default (exact on straight pieces, a lower bound
    /// elsewhere).
    #[default]
    Envelope1,
    /// `max_ξ h(ξ) + sqrt(ρ² − (x − ξ)²)` over `|x − ξ| ≤ ρ`: the top of the swept tube. A
    /// bounded 1-D maximisation (33-point grid + 40 golden-section steps); slow, for tests.
    Exact,
}

/// Upper bound on the pieces walked by the bracketed solver per family (a ray within the
/// grazing guard crosses far fewer; the bound only guarantees termination).
pub const MAX_PIECES: usize = 4096;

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

/// `sqrt(1 − s²)` with `s` clamped to `[−1, 1]`.
#[inline(always)]
fn cap(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    math::f64::sqrt((1.0 - s * s).max(0.0))
}

impl WeaveGeometry {
    /// Mirrored yarn top (model.md §7.2) of `fam` at the evaluated point `fp` (`s` clamped).
    pub(crate) fn top(&self, fam: &Fam, fp: &FamPoint) -> f64 {
        let pat = &self.params.pattern;
        let hm = fam.side * fp.h;
        let slope_m = fam.side * fp.slope;
        let rho = fam.r * cap(fp.s);
        match self.params.yarn_top {
            YarnTop::Centreline => hm,
            YarnTop::Corrected => hm + rho / math::f64::sqrt(1.0 + slope_m * slope_m),
            YarnTop::Envelope1 if slope_m == 0.0 => hm + rho,
            YarnTop::Envelope1 => {
                let cos_a = 1.0 / math::f64::sqrt(1.0 + slope_m * slope_m);
                let sin_a = slope_m * cos_a;
                let x = fp.along + rho * sin_a * fam.inv_delta;
                fam.height_m(pat, fp.band, x) + rho * cos_a
            }
            YarnTop::Exact => {
                if rho <= 0.0 {
                    return hm;
                }
                let f = |xi: f64| {
                    let dx = (xi - fp.along) * fam.delta_along;
                    fam.height_m(pat, fp.band, xi) + math::f64::sqrt((rho * rho - dx * dx).max(0.0))
                };
                let half = rho / fam.delta_along;
                const N: usize = 33;
                let step = 2.0 * half / (N - 1) as f64;
                let (mut best_x, mut best) = (fp.along, f(fp.along));
                for k in 0..N {
                    let xi = fp.along - half + step * k as f64;
                    let v = f(xi);
                    if v > best {
                        best = v;
                        best_x = xi;
                    }
                }
                let (mut a, mut b) = (
                    (best_x - step).max(fp.along - half),
                    (best_x + step).min(fp.along + half),
                );
                let gr = 0.618_033_988_749_894_8;
                let mut c = b - gr * (b - a);
                let mut d = a + gr * (b - a);
                let (mut fc, mut fd) = (f(c), f(d));
                for _ in 0..40 {
                    if fc > fd {
                        b = d;
                        d = c;
                        fd = fc;
                        c = b - gr * (b - a);
                        fc = f(c);
                    } else {
                        a = c;
                        c = d;
                        fc = fd;
                        d = a + gr * (b - a);
                        fd = f(d);
                    }
                }
                best.max(fc).max(fd)
            }
        }
    }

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
        (fp.s.abs() <= 1.0).then(|| self.top(&fam, &fp))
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
        (fp.s.abs() <= 1.0).then(|| (ctx.h0m - d - self.top(&fam, &fp), fp.band))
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
        let (d_uv, top_depth, evals) = self.solve_until(&ctx, &fam, f64::INFINITY)?;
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

    /// Parallax + pattern mapping (model.md §7.6): `w` points from the surface towards the ray's
    /// origin (`wo` for camera rays, `wi` for the light ray of the shadow test), local frame.
    /// O(1) per call (bounded iterations), no allocation. Degenerate input gives a gap.
    pub fn resolve(&self, p: &MeshPoint, w: Vec3) -> PatternResult {
        let Some(ctx) = self.context(p, w) else {
            return PatternResult::Gap;
        };
        let (a, b) = self.solve_both(&ctx);
        self.finish(&ctx, p, a, b)
    }

    /// Only the depth below the mesh (`H0' − top`, world units, mirrored on the back side) of
    /// the first yarn along the ray: the [`YarnHit::depth`](super::hit::YarnHit::depth) that
    /// [`Self::resolve`] would return, without building the hit (no frames, no arc length).
    /// `None` for a gap. The shadow test's second lookup (model.md §8 step 4).
    pub fn first_depth(&self, p: &MeshPoint, w: Vec3) -> Option<f32> {
        let ctx = self.context(p, w)?;
        self.first_depth_ctx(&ctx)
    }

    /// [`Self::first_depth`] on a prepared context.
    fn first_depth_ctx(&self, ctx: &Ctx) -> Option<f32> {
        let (a, b) = self.solve_both(ctx);
        let (a, b) = (a.map(|x| x.1), b.map(|x| x.1));
        let d = match (a, b) {
            (None, None) => return None,
            (Some(a), None) => a,
            (None, Some(b)) => b,
            (Some(a), Some(b)) => a.min(b),
        };
        Some(d as f32)
    }

    /// Whether the first yarn along the ray lies above depth `thr` (its top depth `< thr`):
    /// the shadow test's second lookup (model.md §8 step 4) as a threshold query.
    pub(crate) fn first_yarn_above(&self, p: &MeshPoint, w: Vec3, thr: f32) -> bool {
        match self.context(p, w) {
            Some(ctx) => self.first_yarn_above_ctx(&ctx, thr),
            None => false,
        }
    }

    /// [`Self::first_yarn_above`] on a prepared context. Bracketed: each family is walked only
    /// down to `t = thr`; a bracket `[xa, xb]` of the first crossing decides without refining —
    /// `xb < t`: the crossing is above `t`; `xa ≥ t`: below; `xa < t ≤ xb`: one evaluation of
    /// `g(t)` (`g(xa) > 0`, so `g(t) ≤ 0` iff the ray is already inside the yarn top at `t`,
    /// i.e. it crossed above `t`). That is the exact answer for the model's first crossing, where
    /// refining and comparing the root was within the solver residual of it. Other modes compare
    /// [`Self::first_depth`].
    pub(crate) fn first_yarn_above_ctx(&self, ctx: &Ctx, thr: f32) -> bool {
        let Some((_, midpoint, _)) = self.params.parallax.bracketed() else {
            return self.first_depth_ctx(ctx).is_some_and(|d| d < thr);
        };
        let t = thr as f64;
        self.crossed_above(ctx, &ctx.warp, midpoint, t)
            || self.crossed_above(ctx, &ctx.weft, midpoint, t)
    }

    /// Both families for the interlacing (§7.4). Bracketed: the warp's bracket over the whole
    /// layer, the weft's only down to the end of the warp's bracket; a family whose bracket
    /// lies entirely below the other's cannot be the first yarn along the ray and is not
    /// refined (reported as `None`, which [`Self::finish`] treats the same). Other modes solve
    /// both.
    #[inline]
    fn solve_both(&self, ctx: &Ctx) -> (Option<Solved>, Option<Solved>) {
        let Some((iters, midpoint, newton)) = self.params.parallax.bracketed() else {
            if self.params.parallax == ParallaxMode::Off {
                // As `solve` (the top at the mesh UV) and keeping the centreline value for the
                // hit, which `finish` would otherwise evaluate again: the same numbers.
                let at_mesh =
                    |fam: &Fam| self.top_depth_pv(ctx, fam, 0.0).map(|(t, h)| (0.0, t, h));
                return (at_mesh(&ctx.warp), at_mesh(&ctx.weft));
            }
            let plain = |fam: &Fam| self.solve(ctx, fam).map(|(d, t)| (d, t, None));
            return (plain(&ctx.warp), plain(&ctx.weft));
        };
        let newton = newton && self.params.yarn_top == YarnTop::Envelope1;
        // The family likely to be met first is walked first, so that the other one's walk
        // stops at its bracket. Either order gives the same result: a bracket the shortened
        // walk misses starts below the first family's bracket, so it would be dropped below.
        self.solve_both_ordered(ctx, iters, midpoint, newton, self.warp_likely_first(ctx))
    }

    /// [`Self::solve_both`] for bracketed modes with the walk order given (`warp_first`).
    #[inline(always)]
    fn solve_both_ordered(
        &self,
        ctx: &Ctx,
        iters: u32,
        midpoint: bool,
        newton: bool,
        warp_first: bool,
    ) -> (Option<Solved>, Option<Solved>) {
        let (a, b) = if warp_first {
            let a = self.find_bracket(ctx, &ctx.warp, midpoint, f64::INFINITY);
            let stop = a.as_ref().map_or(f64::INFINITY, |br| br.xb);
            (a, self.find_bracket(ctx, &ctx.weft, midpoint, stop))
        } else {
            let b = self.find_bracket(ctx, &ctx.weft, midpoint, f64::INFINITY);
            let stop = b.as_ref().map_or(f64::INFINITY, |br| br.xb);
            (self.find_bracket(ctx, &ctx.warp, midpoint, stop), b)
        };
        match (a, b) {
            (Some(x), Some(y)) => {
                if y.xa > x.xb {
                    (
                        Some(self.refine_any(ctx, &ctx.warp, &x, iters, newton)),
                        None,
                    )
                } else if x.xa > y.xb {
                    (
                        None,
                        Some(self.refine_any(ctx, &ctx.weft, &y, iters, newton)),
                    )
                } else if newton {
                    self.refine_pair_newton(ctx, &x, &y, iters)
                } else {
                    self.refine_pair(ctx, &x, &y, iters)
                }
            }
            (a, b) => (
                a.map(|br| self.refine_any(ctx, &ctx.warp, &br, iters, newton)),
                b.map(|br| self.refine_any(ctx, &ctx.weft, &br, iters, newton)),
            ),
        }
    }

    /// A guess of the family met first along the ray (only the walk order of
    /// [`Self::solve_both`] depends on it): the one on top in the cell where the ray passes the
    /// crest level `H0' − A` (model.md §3.3: warp over where `P[i][j] = 1`).
    #[inline(always)]
    fn warp_likely_first(&self, ctx: &Ctx) -> bool {
        let d = ctx.h0m - ctx.warp.amp;
        let cu = ctx.c0.0 + d * ctx.g.0;
        let cv = ctx.c0.1 + d * ctx.g.1;
        let over = self
            .params
            .pattern
            .get(profile::floor_i64(cv), profile::floor_i64(cu));
        over == (ctx.side > 0.0)
    }

    /// [`Self::refine`] or, for [`ParallaxMode::BracketedNewton`] on Envelope1,
    /// [`Self::refine_newton`].
    #[inline(always)]
    fn refine_any(&self, ctx: &Ctx, fam: &Fam, br: &Bracket, iters: u32, newton: bool) -> Solved {
        if newton {
            self.refine_newton(ctx, fam, br, iters)
        } else {
            self.refine(ctx, fam, br, iters)
        }
    }

    /// Safeguarded Newton refinement of a bracket (model.md §7.3 step 4′,
    /// [`ParallaxMode::BracketedNewton`]): at most `iters` evaluations of the Envelope1 top and
    /// its slope, then (if not converged) one more at the last estimate.
    fn refine_newton(&self, ctx: &Ctx, fam: &Fam, br: &Bracket, iters: u32) -> Solved {
        let mut st = Newton::new(br, fam);
        self.newton_finish(ctx, fam, br, &mut st, iters)
    }

    /// One safeguarded Newton evaluation of `st` (`g`, `g'` of the Envelope1 gap function).
    #[inline(always)]
    fn newton_step(&self, ctx: &Ctx, fam: &Fam, br: &Bracket, st: &mut Newton) {
        let pat = &self.params.pattern;
        let x = st.x;
        let (top, dtop, pv, ddy) = br.win.envelope1_top_slope(pat, fam, br.band, x);
        st.n += 1;
        let g = ctx.h0m - x - top;
        // The bracket, with the Illinois halving of an end retained twice in a row.
        st.b.replace(x, g);
        if g == 0.0 {
            st.done = Some((x, ctx.h0m - top, pv));
            return;
        }
        // Newton's step is taken only while it at least halves |g| (else the slope model is
        // poor here: a yarn edge's square root, a kink of the shifted profile).
        let slow = g.abs() > 0.5 * st.g_prev;
        st.g_prev = g.abs();
        // g' = −1 − top'.
        let dx = g / (1.0 + dtop);
        let xn = x + dx;
        if !slow && xn.is_finite() && xn >= st.b.xa && xn <= st.b.xb {
            if dx.abs() * st.rate <= NEWTON_TOL {
                // The Newton point of the linear model: its top depth is `xn` itself
                // (`g_lin(xn) = 0`); the centreline by its Taylor polynomial in `along`.
                let da = dx * fam.g_along;
                let pv_n = ProfileValue {
                    y: pv.y + da * (pv.dy + 0.5 * da * ddy),
                    dy: pv.dy + da * ddy,
                };
                st.done = Some((xn, xn, pv_n));
                return;
            }
            st.x = xn;
        } else {
            // Safeguard: an Illinois step (robust at the yarn edge's square-root slope).
            st.x = st.b.false_position();
        }
    }

    /// Runs `st` until it converges or has used `iters` evaluations; then, if not converged,
    /// evaluates the top once more at its last estimate.
    #[inline(always)]
    fn newton_finish(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        br: &Bracket,
        st: &mut Newton,
        iters: u32,
    ) -> Solved {
        while st.done.is_none() && st.n < iters {
            self.newton_step(ctx, fam, br, st);
        }
        match st.done {
            Some((d, depth, pv)) => (d, depth, Some((br.band, pv))),
            None => {
                let (top, pv) = self.top_in_pv(fam, br.band, &br.win, st.x);
                (st.x, ctx.h0m - top, pv.map(|pv| (br.band, pv)))
            }
        }
    }

    /// [`Self::refine_pair`] for [`ParallaxMode::BracketedNewton`]: Newton evaluations on both
    /// families in lockstep; a family whose bracket (its solution, once converged) lies
    /// entirely below the other's is dropped (§7.4).
    fn refine_pair_newton(
        &self,
        ctx: &Ctx,
        x: &Bracket,
        y: &Bracket,
        iters: u32,
    ) -> (Option<Solved>, Option<Solved>) {
        let (fw, ff) = (&ctx.warp, &ctx.weft);
        let (mut sw, mut sf) = (Newton::new(x, fw), Newton::new(y, ff));
        for _ in 0..iters {
            if sw.done.is_none() {
                self.newton_step(ctx, fw, x, &mut sw);
            }
            if sf.done.is_none() {
                self.newton_step(ctx, ff, y, &mut sf);
            }
            let ((wa, wb), (fa, fb)) = (sw.range(), sf.range());
            if fa > wb {
                return (Some(self.newton_finish(ctx, fw, x, &mut sw, iters)), None);
            }
            if wa > fb {
                return (None, Some(self.newton_finish(ctx, ff, y, &mut sf, iters)));
            }
            if sw.done.is_some() && sf.done.is_some() {
                break;
            }
        }
        (
            Some(self.newton_finish(ctx, fw, x, &mut sw, iters)),
            Some(self.newton_finish(ctx, ff, y, &mut sf, iters)),
        )
    }

    /// Both families' brackets overlap (either could be the first yarn): Illinois steps on both
    /// in lockstep, and as soon as one bracket lies entirely below the other, that family cannot
    /// win (§7.4) and is dropped; the other finishes its `iters` steps. The winner's iterates are
    /// exactly those of [`Self::refine`], so only the loser's work is saved.
    fn refine_pair(
        &self,
        ctx: &Ctx,
        x: &Bracket,
        y: &Bracket,
        iters: u32,
    ) -> (Option<Solved>, Option<Solved>) {
        let (fw, ff) = (&ctx.warp, &ctx.weft);
        let gw = |d: f64| ctx.h0m - d - self.top_in(fw, x.band, &x.win, d);
        let gf = |d: f64| ctx.h0m - d - self.top_in(ff, y.band, &y.win, d);
        let (mut sw, mut sf) = (Illinois::new(x), Illinois::new(y));
        for k in 0..iters {
            sw.step(gw);
            sf.step(gf);
            if sf.xa > sw.xb {
                for _ in k + 1..iters {
                    sw.step(gw);
                }
                return (Some(self.finish_refine(ctx, fw, x, &sw)), None);
            }
            if sw.xa > sf.xb {
                for _ in k + 1..iters {
                    sf.step(gf);
                }
                return (None, Some(self.finish_refine(ctx, ff, y, &sf)));
            }
        }
        (
            Some(self.finish_refine(ctx, fw, x, &sw)),
            Some(self.finish_refine(ctx, ff, y, &sf)),
        )
    }

    /// One family: `(ray depth whose UV is used, depth of the top there)` or `None`.
    #[inline]
    pub(crate) fn solve(&self, ctx: &Ctx, fam: &Fam) -> Option<(f64, f64)> {
        self.solve_until(ctx, fam, f64::INFINITY)
            .map(|(d, t, _)| (d, t))
    }

    /// [`Self::solve`], where the bracketed solver may stop walking at pieces starting below
    /// ray depth `d_stop` (a crossing found there could not be above a top at `d_stop`; the
    /// other modes ignore it). Also returns the yarn-top evaluations used (model.md A.1's
    /// count: walk samples, refinement steps and the final evaluation).
    pub(crate) fn solve_until(&self, ctx: &Ctx, fam: &Fam, d_stop: f64) -> Option<(f64, f64, u32)> {
        let pat = &self.params.pattern;
        // Depth of the (clamped-s) top at ray depth d: defined everywhere in the band.
        let clamped = |d: f64| -> f64 {
            let fp = fam.at_depth(pat, d, None);
            ctx.h0m - self.top(fam, &fp)
        };
        let finish_at = |d: f64, n: u32| -> Option<(f64, f64, u32)> {
            self.top_depth(ctx, fam, d).map(|t| (d, t, n + 1))
        };
        match self.params.parallax {
            ParallaxMode::Off => finish_at(0.0, 0),
            ParallaxMode::FixedPoint { n } => {
                let mut d = 0.0;
                for _ in 0..n {
                    d = clamped(d);
                }
                finish_at(d, n)
            }
            ParallaxMode::PaperTwoStep { reading } => {
                let fp0 = fam.at_depth(pat, 0.0, None);
                let r1 = ctx.h0m - self.top(fam, &fp0);
                let fp1 = fam.at_depth(pat, r1, None);
                // Flip only the centreline term: top − 2h (mirrored).
                let flipped = self.top(fam, &fp1) - 2.0 * fam.side * fp1.h;
                let r2 = ctx.h0m - flipped;
                let d = match reading {
                    TwoStepReading::A => r2,
                    TwoStepReading::B => r1 + r2,
                };
                finish_at(d, 2)
            }
            ParallaxMode::Bracketed { iters, midpoint } => {
                self.find_bracket(ctx, fam, midpoint, d_stop).map(|br| {
                    let (d, depth, _) = self.refine(ctx, fam, &br, iters);
                    (d, depth, br.evals + iters + 1)
                })
            }
            ParallaxMode::BracketedNewton { iters, midpoint } => {
                self.find_bracket(ctx, fam, midpoint, d_stop).map(|br| {
                    if self.params.yarn_top == YarnTop::Envelope1 {
                        let mut st = Newton::new(&br, fam);
                        let (d, depth, _) = self.newton_finish(ctx, fam, &br, &mut st, iters);
                        let n = st.n + st.done.is_none() as u32;
                        (d, depth, br.evals + n)
                    } else {
                        let (d, depth, _) = self.refine(ctx, fam, &br, iters);
                        (d, depth, br.evals + iters + 1)
                    }
                })
            }
        }
    }

    /// Mirrored yarn top of `fam` in `band` at ray depth `d` (the piece's window `win`).
    #[inline(always)]
    fn top_in(&self, fam: &Fam, band: i64, win: &Window, d: f64) -> f64 {
        self.top_in_pv(fam, band, win, d).0
    }

    /// [`Self::top_in`] and, for `Envelope1`, the centreline value `Y`, `Y'` at the ray's
    /// along coordinate (what [`WeaveGeometry::build_hit`] would compute again).
    #[inline(always)]
    fn top_in_pv(&self, fam: &Fam, band: i64, win: &Window, d: f64) -> (f64, Option<ProfileValue>) {
        let pat = &self.params.pattern;
        if self.params.yarn_top == YarnTop::Envelope1 {
            let (top, pv) = win.envelope1_top_pv(pat, fam, band, d);
            (top, Some(pv))
        } else {
            let fp = fam.at_depth(pat, d, Some(band));
            (self.top(fam, &fp), None)
        }
    }

    /// Illinois regula falsi in a bracket (model.md §7.3 step 4): `iters` steps, then the final
    /// false-position estimate `d` and the depth of the top there.
    fn refine(&self, ctx: &Ctx, fam: &Fam, br: &Bracket, iters: u32) -> Solved {
        let gfun = |d: f64| ctx.h0m - d - self.top_in(fam, br.band, &br.win, d);
        let mut st = Illinois::new(br);
        for _ in 0..iters {
            st.step(gfun);
        }
        self.finish_refine(ctx, fam, br, &st)
    }

    /// The final false-position estimate `d` of a refined bracket and the top depth there.
    #[inline(always)]
    fn finish_refine(&self, ctx: &Ctx, fam: &Fam, br: &Bracket, st: &Illinois) -> Solved {
        let d = st.false_position();
        let (top, pv) = self.top_in_pv(fam, br.band, &br.win, d);
        (d, ctx.h0m - top, pv.map(|pv| (br.band, pv)))
    }

    /// The bracketed first-crossing search (model.md §7.3 steps 1–3): the first piece where
    /// `g` changes sign, walking only pieces that start at ray depth `a ≤ d_stop` (`+∞`: the
    /// whole layer). A family whose first crossing lies deeper than the other family's
    /// bracket cannot win the interlacing (§7.4), so [`Self::resolve`] stops the second
    /// family's walk there.
    /// The walk covers the whole layer `[H0' − (A + R), H0' + A + R]`, widened a little so
    /// that a crest exactly at `A + R` starts the bracket with `g > 0`.
    fn find_bracket(&self, ctx: &Ctx, fam: &Fam, midpoint: bool, d_stop: f64) -> Option<Bracket> {
        // Lateral cut offsets within a band: axis ½ and edges ½ ± hw when the yarn is narrower
        // than its band (the border then lies inside a gap and needs no cut), else border 0
        // and axis ½.
        let hw = if fam.lat_k.abs() > 0.0 {
            1.0 / fam.lat_k.abs()
        } else {
            f64::INFINITY
        };
        if hw < 0.5 {
            self.find_bracket_in::<3>(ctx, fam, midpoint, d_stop, [0.5 - hw, 0.5, 0.5 + hw])
        } else {
            self.find_bracket_in::<2>(ctx, fam, midpoint, d_stop, [0.0, 0.5])
        }
    }

    /// The shadow test's walk (model.md §8 step 4): whether `g ≤ 0` at one of the samples of
    /// [`Self::find_bracket`] above depth `t`, where the piece containing `t` is sampled at its
    /// start, its middle if that lies above `t`, and at `t` itself (instead of its middle and
    /// end, which may lie below `t`). Every crossing the bracket search would report above `t`
    /// is found, plus rays already inside a yarn at `t` whose crossing fell between samples.
    fn crossed_above(&self, ctx: &Ctx, fam: &Fam, midpoint: bool, t: f64) -> bool {
        self.crossed_above_with::<true>(ctx, fam, midpoint, t)
    }

    /// [`Self::crossed_above`]; `BOUND = false`: without the point bound (every sample
    /// evaluated, for the tests).
    #[inline(always)]
    fn crossed_above_with<const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        midpoint: bool,
        t: f64,
    ) -> bool {
        let hw = if fam.lat_k.abs() > 0.0 {
            1.0 / fam.lat_k.abs()
        } else {
            f64::INFINITY
        };
        if hw < 0.5 {
            self.crossed_in::<3, BOUND>(ctx, fam, midpoint, t, [0.5 - hw, 0.5, 0.5 + hw])
        } else {
            self.crossed_in::<2, BOUND>(ctx, fam, midpoint, t, [0.0, 0.5])
        }
    }

    /// [`Self::find_bracket`] with the lateral cut offsets of the family (a fixed-size array:
    /// the cut search unrolls).
    #[inline(always)]
    fn find_bracket_in<const L: usize>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        midpoint: bool,
        d_stop: f64,
        lat_offsets: [f64; L],
    ) -> Option<Bracket> {
        let pat = &self.params.pattern;
        let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
        let d0 = ctx.h0m - ext;
        let d1 = ctx.h0m + ext;
        let eps = 1e-9 * (d1 - d0);
        // Yarn-top evaluations so far (reported in the bracket; dead in the hot path).
        let evals = core::cell::Cell::new(0u32);
        let gfun = |d: f64, band: i64, win: &Window| -> f64 {
            evals.set(evals.get() + 1);
            ctx.h0m - d - self.top_in(fam, band, win, d)
        };
        let mut along_cuts = Cuts::new(fam.along0, fam.g_along, [0.5], d0);
        let mut lat_cuts = Cuts::new(fam.lat0, fam.g_lat, lat_offsets, d0);
        let mut a = d0;
        // `g(a)` of the band of the previous piece when that piece evaluated its end point (the
        // next piece starts there): saves one evaluation per piece.
        let mut carry: Option<(i64, f64)> = None;
        // The last window read and its band (consecutive pieces mostly share it).
        let mut cur: Option<(i64, Window)> = None;
        for _ in 0..MAX_PIECES {
            if a >= d1 - eps || a > d_stop {
                break;
            }
            let b = (along_cuts.next.min(lat_cuts.next).max(a + eps)).min(d1);
            along_cuts.pass(b);
            lat_cuts.pass(b);
            let m = 0.5 * (a + b);
            // Presence and band depend on the lateral coordinate only (no profile needed).
            let lat_m = fam.lat0 + m * fam.g_lat;
            let band = profile::floor_i64(lat_m);
            let mut next_carry = None;
            if ((lat_m - band as f64 - 0.5) * fam.lat_k).abs() <= 1.0 {
                // Cheap bounds first: every top in this piece is at most `A` (then the window's
                // highest centreline) plus the largest ρ on [a, b]; if the ray is still above
                // that at b, `g > 0` on the whole piece and nothing needs evaluating (same
                // result). The first needs no window read.
                let rho_max = Self::rho_max(fam, band, a, b);
                if Self::above_by(fam.amp, rho_max, b, ctx.h0m) {
                    carry = None;
                    a = b;
                    continue;
                }
                let along_m = fam.along0 + m * fam.g_along;
                let win = match &cur {
                    Some((cb, w)) if *cb == band => w.moved(pat, fam, band, along_m),
                    _ => Window::new(pat, fam, band, along_m),
                };
                cur = Some((band, win));
                if Self::above_by(self.h_max(fam, &win), rho_max, b, ctx.h0m) {
                    carry = None;
                    a = b;
                    continue;
                }
                let ga = match carry {
                    Some((cb, g)) if cb == band => g,
                    _ => gfun(a, band, &win),
                };
                if ga > 0.0 {
                    let mut bracket = None;
                    if midpoint {
                        let gm = gfun(m, band, &win);
                        if gm <= 0.0 {
                            bracket = Some((a, ga, m, gm));
                        } else {
                            let gb = gfun(b, band, &win);
                            if gb <= 0.0 {
                                bracket = Some((m, gm, b, gb));
                            } else {
                                next_carry = Some((band, gb));
                            }
                        }
                    } else {
                        let gb = gfun(b, band, &win);
                        if gb <= 0.0 {
                            bracket = Some((a, ga, b, gb));
                        } else {
                            next_carry = Some((band, gb));
                        }
                    }
                    if let Some((xa, fa, xb, fb)) = bracket {
                        return Some(Bracket {
                            xa,
                            fa,
                            xb,
                            fb,
                            band,
                            win,
                            evals: evals.get(),
                        });
                    }
                }
            }
            carry = next_carry;
            a = b;
        }
        None
    }

    /// The walk of [`Self::crossed_above`] with the lateral cut offsets of the family: the pieces
    /// of [`Self::find_bracket_in`] down to `t`, the piece containing `t` sampled at its start,
    /// its middle if above `t`, and at `t`. Only signs are needed, so a sample whose sign the
    /// point bound [`Self::point_above_h`] proves positive is not evaluated (the same answer as
    /// evaluating it: the bound is conservative, `tests/geometry_shadow.rs`).
    /// `BOUND = false` evaluates every sample (the reference the tests compare with).
    #[inline(always)]
    fn crossed_in<const L: usize, const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        midpoint: bool,
        t: f64,
        lat_offsets: [f64; L],
    ) -> bool {
        let pat = &self.params.pattern;
        let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
        let d0 = ctx.h0m - ext;
        let d1 = ctx.h0m + ext;
        let eps = 1e-9 * (d1 - d0);
        if d0 > t {
            return false;
        }
        // The whole walk in one band (or two, across one border) and the ray above
        // `A + ρ_max` at `t`: `g > 0` at every sample (the piece bound on `[d0, t]`), so the
        // walk would find nothing. Only with `BOUND` (the tests' reference walk evaluates
        // every sample; `bounded_shadow_walk_equals_full_walk` compares the two).
        if BOUND {
            let band0 = profile::floor_i64(fam.lat0 + d0 * fam.g_lat);
            let band_t = profile::floor_i64(fam.lat0 + t * fam.g_lat);
            let rho_max = if band0 == band_t {
                Self::rho_max(fam, band0, d0, t)
            } else if band_t.wrapping_sub(band0).unsigned_abs() == 1 {
                // One band border on the way: the larger of the two bands' bounds.
                let d_b = (band0.max(band_t) as f64 - fam.lat0) / fam.g_lat;
                Self::rho_max(fam, band0, d0, d_b).max(Self::rho_max(fam, band_t, d_b, t))
            } else {
                fam.r
            };
            if Self::above_by(fam.amp, rho_max, t, ctx.h0m) {
                return false;
            }
        }
        let mut along_cuts = Cuts::new(fam.along0, fam.g_along, [0.5], d0);
        let mut lat_cuts = Cuts::new(fam.lat0, fam.g_lat, lat_offsets, d0);
        let mut a = d0;
        // Band of the previous piece when that piece sampled its end `g > 0` (the next piece
        // starts there).
        let mut carry: Option<i64> = None;
        let mut cur: Option<(i64, Window)> = None;
        for _ in 0..MAX_PIECES {
            if a >= d1 - eps || a > t {
                break;
            }
            let b = (along_cuts.next.min(lat_cuts.next).max(a + eps)).min(d1);
            along_cuts.pass(b);
            lat_cuts.pass(b);
            let m = 0.5 * (a + b);
            let lat_m = fam.lat0 + m * fam.g_lat;
            let band = profile::floor_i64(lat_m);
            let present = ((lat_m - band as f64 - 0.5) * fam.lat_k).abs() <= 1.0;
            let a_known = carry == Some(band);
            carry = None;
            if present {
                let last = b >= t;
                let end = if last { t } else { b };
                // The piece bound in two steps: with `A`, before reading the window, then with
                // the window's bound (the same decisions as the window's bound alone).
                let rho_max = Self::rho_max(fam, band, a, end);
                if Self::above_by(fam.amp, rho_max, end, ctx.h0m) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                let along_m = fam.along0 + m * fam.g_along;
                let win = match &cur {
                    Some((cb, w)) if *cb == band => w.moved(pat, fam, band, along_m),
                    _ => Window::new(pat, fam, band, along_m),
                };
                cur = Some((band, win));
                let h_max = self.h_max(fam, &win);
                if Self::above_by(h_max, rho_max, end, ctx.h0m) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                let inside = |d: f64| self.inside::<BOUND>(ctx, fam, band, &win, h_max, d);
                // A piece entered inside the top (a new band) is passed over, as in the bracket
                // search; on the last piece that ends the walk.
                if !a_known && inside(a) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                if midpoint && (!last || m < t) && inside(m) {
                    return true;
                }
                if inside(end) {
                    return true;
                }
                if last {
                    return false;
                }
                carry = Some(band);
            }
            a = b;
        }
        false
    }
}

impl WeaveGeometry {
    /// `g ≤ 0` at depth `d` (the ray inside the top of `fam` in `band`), unless the point bound
    /// proves `g > 0` (`BOUND`).
    #[inline(always)]
    fn inside<const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        band: i64,
        win: &Window,
        h_max: f64,
        d: f64,
    ) -> bool {
        !(BOUND && Self::point_above_h(fam, band, d, ctx.h0m, h_max))
            && ctx.h0m - d - self.top_in(fam, band, win, d) <= 0.0
    }

    /// [`Self::above_by`] at the single depth `d`: whether `g(d) > 0` is proven by the bound
    /// `top ≤ max(σ Y)·A + ρ(s(d))` (one square root instead of a yarn-top evaluation).
    #[inline(always)]
    #[cfg(test)]
    fn point_above(&self, fam: &Fam, win: &Window, band: i64, d: f64, h0m: f64) -> bool {
        Self::point_above_h(fam, band, d, h0m, self.h_max(fam, win))
    }

    /// The point bound: whether `g(d) > 0` is proven by `top ≤ h_max + ρ(s(d))`, with the
    /// window's bound `h_max` ([`Self::h_max`]) given (one square root instead of a yarn-top
    /// evaluation).
    #[inline(always)]
    fn point_above_h(fam: &Fam, band: i64, d: f64, h0m: f64, h_max: f64) -> bool {
        let gap = h0m - d - h_max;
        if gap <= 0.0 {
            return false;
        }
        let s = (fam.lat0 + d * fam.g_lat - band as f64 - 0.5) * fam.lat_k;
        gap - fam.r * cap(s) > 0.0
    }

    /// The bound `max(σ Y)·A` on the centreline part of every yarn top evaluated with window
    /// `win` (model.md §7.2): `+A` unless the window proves every sign under (which needs
    /// `R ≤ Δ` for Envelope1's and Exact's shifted evaluations).
    #[inline(always)]
    fn h_max(&self, fam: &Fam, win: &Window) -> f64 {
        let window_ok = match self.params.yarn_top {
            YarnTop::Centreline | YarnTop::Corrected => true,
            YarnTop::Envelope1 | YarnTop::Exact => fam.r <= fam.delta_along,
        };
        let up = !window_ok || win.q.iter().any(|&q| fam.side * q > 0.0);
        if up { fam.amp } else { -fam.amp }
    }

    /// The largest `ρ = R sqrt(1 − s²)` of `fam` in `band` on the ray depths `[a, b]` (`R` if
    /// `s` changes sign there).
    #[inline(always)]
    fn rho_max(fam: &Fam, band: i64, a: f64, b: f64) -> f64 {
        let lat_s = |d: f64| (fam.lat0 + d * fam.g_lat - band as f64 - 0.5) * fam.lat_k;
        let (sa, sb) = (lat_s(a), lat_s(b));
        if sa * sb <= 0.0 {
            fam.r
        } else {
            fam.r * cap(sa.abs().min(sb.abs()))
        }
    }

    /// Whether the ray stays above every possible yarn top of a piece `[a, b]` whose
    /// centreline part is at most `h_max` ([`Self::h_max`], or `A` for any window) and whose
    /// `ρ` is at most `rho_max` ([`Self::rho_max`]): model.md §7.2 tops are at most
    /// `max(σY)·A + ρ`, and with `R ≤ Δ` Envelope1's shifted evaluation stays inside the
    /// window. Then `g > 0` on the whole piece.
    #[inline(always)]
    fn above_by(h_max: f64, rho_max: f64, b: f64, h0m: f64) -> bool {
        h0m - b - (h_max + rho_max) > 0.0
    }
}

/// A family's solution: `(ray depth whose UV is used, depth of the top there, the centreline
/// value there when the solver computed it)`.
type Solved = (f64, f64, ProfileHint);

/// A sign change of `g` found by [`WeaveGeometry::find_bracket`]: `g(xa) = fa > 0 ≥ fb =
/// g(xb)` in `band`, with the piece's over/under window.
struct Bracket {
    xa: f64,
    fa: f64,
    xb: f64,
    fb: f64,
    band: i64,
    win: Window,
    /// Yarn-top evaluations the walk used to find it.
    evals: u32,
}

/// Over/under signs `q_{k−1} … q_{k+2}` of one yarn around the piece `k` a solver piece lies
/// in (model.md §3.2), read from the pattern once per piece: the profile evaluations inside the
/// piece (including Envelope1's shifted second one, which may reach a neighbouring piece) then
/// need no bit reads. Positions outside the window fall back to [`profile::centreline`].
#[derive(Clone, Copy)]
struct Window {
    k: i64,
    /// `k` as a float (the offset test in [`Self::value`] stays in floating point).
    kf: f64,
    q: [f64; 4],
}

/// `q = ±1` of `yarn` of `fam` at crossing `k`.
#[inline(always)]
fn q_at(pat: &WeavePattern, fam: &Fam, band: i64, k: i64) -> f64 {
    if profile::over(pat, fam.family, band, k) {
        1.0
    } else {
        -1.0
    }
}

impl Window {
    /// The window of the piece containing `along` (cell units along the yarn).
    #[inline(always)]
    fn new(pat: &WeavePattern, fam: &Fam, band: i64, along: f64) -> Self {
        Self::at_k(pat, fam, band, profile::floor_i64(along - 0.5))
    }

    #[inline(always)]
    fn at_k(pat: &WeavePattern, fam: &Fam, band: i64, k: i64) -> Self {
        let bits: [bool; 4] = profile::over_run(pat, fam.family, band, k.wrapping_sub(1));
        Window {
            k,
            kf: k as f64,
            q: bits.map(|b| if b { 1.0 } else { -1.0 }),
        }
    }

    /// The window for the piece containing `along` of the same yarn, reusing this one's bits:
    /// nothing to read when the piece index is unchanged (a lateral cut), one bit for a step
    /// to a neighbouring piece.
    #[inline(always)]
    fn moved(&self, pat: &WeavePattern, fam: &Fam, band: i64, along: f64) -> Self {
        let k = profile::floor_i64(along - 0.5);
        let q = self.q;
        if k == self.k {
            *self
        } else if k == self.k.wrapping_add(1) {
            Window {
                k,
                kf: k as f64,
                q: [q[1], q[2], q[3], q_at(pat, fam, band, k.wrapping_add(2))],
            }
        } else if k == self.k.wrapping_sub(1) {
            Window {
                k,
                kf: k as f64,
                q: [q_at(pat, fam, band, k.wrapping_sub(1)), q[0], q[1], q[2]],
            }
        } else {
            Self::at_k(pat, fam, band, k)
        }
    }

    /// The piece `(q_kx, q_kx+1, τ)` at `x` if `kx` is inside the window.
    #[inline(always)]
    fn lookup(&self, x: f64) -> Option<(f64, f64, f64)> {
        let xk = x - 0.5;
        let kx = profile::floor_f64(xk);
        let tau = xk - kx;
        let o = kx - self.kf;
        if o == 0.0 {
            Some((self.q[1], self.q[2], tau))
        } else if o == 1.0 {
            Some((self.q[2], self.q[3], tau))
        } else if o == -1.0 {
            Some((self.q[0], self.q[1], tau))
        } else {
            None
        }
    }

    /// `Y`, `Y'` at `x` (cell units along the yarn), as [`profile::centreline`].
    #[inline(always)]
    fn value(&self, pat: &WeavePattern, fam: &Fam, band: i64, x: f64) -> ProfileValue {
        match self.lookup(x) {
            Some((q0, q1, tau)) => profile::piece(q0, q1, tau),
            None => profile::centreline(pat, fam.family, band, x),
        }
    }

    /// `Y` alone at `x`, as [`profile::centreline_y`].
    #[inline(always)]
    fn y(&self, pat: &WeavePattern, fam: &Fam, band: i64, x: f64) -> f64 {
        match self.lookup(x) {
            Some((q0, q1, tau)) => profile::piece_y(q0, q1, tau),
            None => profile::centreline_y(pat, fam.family, band, x),
        }
    }

    /// `Y`, `Y'` and `Y''` at `x` (cell units along the yarn): on a transition piece
    /// `Y = q_k cos πτ`, so `Y'' = −π² Y`; a float is constant.
    #[inline(always)]
    fn value_d2(&self, pat: &WeavePattern, fam: &Fam, band: i64, x: f64) -> (ProfileValue, f64) {
        let (pv, transition) = match self.lookup(x) {
            Some((q0, q1, tau)) => (profile::piece(q0, q1, tau), q0 != q1),
            None => profile::centreline_transition(pat, fam.family, band, x),
        };
        let pi2 = core::f64::consts::PI * core::f64::consts::PI;
        (pv, if transition { -pi2 * pv.y } else { 0.0 })
    }

    /// The Envelope1 top of [`Self::envelope1_top_pv`] (same value, same operations) with its
    /// derivative along the ray, `d top / d d` (model.md §7.3 step 4′): with `m` the mirrored
    /// world slope, `cos α = 1/sqrt(1 + m²)`, `ρ = R sqrt(1 − s²)` and the shifted point
    /// `x = along + ρ sin α / Δ`,
    /// `top' = σA Y'(x) x' + ρ' cos α − ρ sin α cos²α m'`, `x' = g_along + (ρ' sin α +
    /// ρ cos³α m')/Δ`, `m' = σA Y''(along) g_along / Δ`, `ρ' = −R s s'/sqrt(1 − s²)`.
    /// Also returns the centreline `Y`, `Y'` at the ray's along coordinate and `Y''` there.
    /// `top'` is NaN on a yarn edge (`|s| ≥ 1`, where `ρ'` is unbounded).
    #[inline(always)]
    fn envelope1_top_slope(
        &self,
        pat: &WeavePattern,
        fam: &Fam,
        band: i64,
        d: f64,
    ) -> (f64, f64, ProfileValue, f64) {
        let along = fam.along0 + d * fam.g_along;
        let lat = fam.lat0 + d * fam.g_lat;
        let s = (lat - band as f64 - 0.5) * fam.lat_k;
        let (pv, ddy) = self.value_d2(pat, fam, band, along);
        let hm = fam.side * (fam.amp * pv.y);
        let slope_m = fam.side * (fam.amp * pv.dy * fam.inv_delta);
        let sc = s.clamp(-1.0, 1.0);
        let c = math::f64::sqrt((1.0 - sc * sc).max(0.0));
        let rho = fam.r * c;
        let drho = if c > 0.0 {
            -fam.r * sc * (fam.g_lat * fam.lat_k) / c
        } else {
            f64::NAN
        };
        if slope_m == 0.0 {
            // x = along, Y'(x) = 0: only ρ moves the top to first order.
            return (hm + rho, drho, pv, ddy);
        }
        let dm = fam.side * (fam.amp * ddy * fam.g_along * fam.inv_delta);
        let cos_a = 1.0 / math::f64::sqrt(1.0 + slope_m * slope_m);
        let sin_a = slope_m * cos_a;
        let x = along + rho * sin_a * fam.inv_delta;
        let pv2 = self.value(pat, fam, band, x);
        let c2 = cos_a * cos_a;
        let dx = fam.g_along + fam.inv_delta * (drho * sin_a + rho * c2 * cos_a * dm);
        let sa = fam.side * fam.amp;
        let top = sa * pv2.y + rho * cos_a;
        let dtop = sa * pv2.dy * dx + drho * cos_a - rho * sin_a * c2 * dm;
        (top, dtop, pv, ddy)
    }

    /// The Envelope1 top (model.md §7.2) of `fam` in `band` at ray depth `d`: the same formula
    /// and operation order as [`WeaveGeometry::top`] on [`Fam::at_depth`]; also returns the
    /// centreline value `Y`, `Y'` at the ray's along coordinate.
    #[inline(always)]
    fn envelope1_top_pv(
        &self,
        pat: &WeavePattern,
        fam: &Fam,
        band: i64,
        d: f64,
    ) -> (f64, ProfileValue) {
        let along = fam.along0 + d * fam.g_along;
        let lat = fam.lat0 + d * fam.g_lat;
        let s = (lat - band as f64 - 0.5) * fam.lat_k;
        let pv = self.value(pat, fam, band, along);
        let hm = fam.side * (fam.amp * pv.y);
        let slope_m = fam.side * (fam.amp * pv.dy * fam.inv_delta);
        let rho = fam.r * cap(s);
        if slope_m == 0.0 {
            return (hm + rho, pv);
        }
        let cos_a = 1.0 / math::f64::sqrt(1.0 + slope_m * slope_m);
        let sin_a = slope_m * cos_a;
        let x = along + rho * sin_a * fam.inv_delta;
        (
            fam.side * fam.amp * self.y(pat, fam, band, x) + rho * cos_a,
            pv,
        )
    }
}

/// The depths at which a coordinate `x(d) = x0 + d·g` crosses values with fractional parts in
/// `offsets` (ascending, in `[0, 1)`), walked in order of increasing depth: one multiply per
/// cut instead of a search per piece.
struct Cuts<const N: usize> {
    x0: f64,
    inv_g: f64,
    offsets: [f64; N],
    /// Integer part and offset index of the next cut value.
    n: i64,
    idx: usize,
    up: bool,
    /// Depth of the next cut (`+∞` if `x` does not move).
    next: f64,
}

impl<const N: usize> Cuts<N> {
    /// The first cut strictly beyond depth `d` (by a relative 1e-12 in `x`).
    #[inline]
    fn new(x0: f64, g: f64, offsets: [f64; N], d: f64) -> Self {
        let mut c = Cuts {
            x0,
            inv_g: 1.0 / g,
            offsets,
            n: 0,
            idx: 0,
            up: g > 0.0,
            next: f64::INFINITY,
        };
        if g == 0.0 || !g.is_finite() {
            return c;
        }
        let x = x0 + d * g;
        let tiny = 1e-12 * (1.0 + x.abs());
        let base = profile::floor_i64(x);
        let last = N - 1;
        if c.up {
            // Smallest base + j + o > x + tiny, j ∈ {0, 1}.
            c.n = base;
            match offsets.iter().position(|&o| base as f64 + o > x + tiny) {
                Some(i) => c.idx = i,
                None => {
                    c.n = base + 1;
                    c.idx = 0;
                }
            }
        } else {
            // Largest base + j + o < x − tiny, j ∈ {0, −1}.
            c.n = base;
            match offsets.iter().rposition(|&o| (base as f64 + o) < x - tiny) {
                Some(i) => c.idx = i,
                None => {
                    c.n = base - 1;
                    c.idx = last;
                }
            }
        }
        c.next = c.depth();
        c
    }

    #[inline(always)]
    fn depth(&self) -> f64 {
        (self.n as f64 + self.offsets[self.idx] - self.x0) * self.inv_g
    }

    /// Moves past every cut at depth `≤ b`: one step in the common case, a fresh start beyond
    /// `b` when several cuts fall at or before `b` (coinciding offsets, forced tiny pieces).
    #[inline(always)]
    fn pass(&mut self, b: f64) {
        // Nothing to pass unless `next ≤ b` (a NaN depth is never passed).
        if !matches!(
            self.next.partial_cmp(&b),
            Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
        ) {
            return;
        }
        let last = N - 1;
        if self.up {
            if self.idx == last {
                self.idx = 0;
                self.n += 1;
            } else {
                self.idx += 1;
            }
        } else if self.idx == 0 {
            self.idx = last;
            self.n -= 1;
        } else {
            self.idx -= 1;
        }
        self.next = self.depth();
        if self.next <= b {
            *self = Cuts::new(self.x0, 1.0 / self.inv_g, self.offsets, b);
        }
    }
}

/// Illinois regula-falsi state in a bracket: `g(xa) = fa > 0 ≥ fb = g(xb)` (up to the
/// Illinois halving of the retained end's value).
#[derive(Clone, Copy)]
struct Illinois {
    xa: f64,
    fa: f64,
    xb: f64,
    fb: f64,
    /// Side replaced by the previous step (+1: `a`, −1: `b`, 0: none yet).
    last: i32,
}

impl Illinois {
    #[inline(always)]
    fn new(br: &Bracket) -> Self {
        Illinois {
            xa: br.xa,
            fa: br.fa,
            xb: br.xb,
            fb: br.fb,
            last: 0,
        }
    }

    /// One step: evaluate `g` at the false-position estimate and replace the matching end;
    /// an end retained twice in a row has its value halved.
    #[inline(always)]
    fn step(&mut self, g: impl Fn(f64) -> f64) {
        let c = self.false_position();
        self.replace(c, g(c));
    }

    /// The false-position estimate of the bracket.
    #[inline(always)]
    fn false_position(&self) -> f64 {
        false_position(self.xa, self.fa, self.xb, self.fb)
    }

    /// Replace the end on `g`'s side of zero by `(x, g)`; the end retained twice in a row has
    /// its value halved (Illinois).
    #[inline(always)]
    fn replace(&mut self, x: f64, g: f64) {
        if g > 0.0 {
            self.xa = x;
            self.fa = g;
            if self.last == 1 {
                self.fb *= 0.5;
            }
            self.last = 1;
        } else {
            self.xb = x;
            self.fb = g;
            if self.last == -1 {
                self.fa *= 0.5;
            }
            self.last = -1;
        }
    }
}

/// False-position estimate for `fa > 0 ≥ fb`.
#[inline(always)]
fn false_position(a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let den = fa - fb;
    if den > 0.0 {
        (a * fb - b * fa) / (fb - fa)
    } else {
        b
    }
}

/// Safeguarded Newton state in a bracket (model.md §7.3 step 4′): `g(xa) > 0 ≥ g(xb)`, the
/// next point `x` to evaluate, the evaluations used and, once converged, the solution
/// `(ray depth, top depth, centreline there)`.
#[derive(Clone, Copy)]
struct Newton {
    /// The bracket, updated by every evaluation.
    b: Illinois,
    x: f64,
    /// `|g|` at the previous evaluation (`+∞` before the first).
    g_prev: f64,
    /// `|g_along| + |g_lat| + 1/Δ`: cells moved per unit ray depth (the tolerance's scale).
    rate: f64,
    n: u32,
    done: Option<(f64, f64, ProfileValue)>,
}

impl Newton {
    /// Starts at the bracket's false-position point.
    #[inline(always)]
    fn new(br: &Bracket, fam: &Fam) -> Self {
        Newton {
            b: Illinois::new(br),
            x: false_position(br.xa, br.fa, br.xb, br.fb),
            g_prev: f64::INFINITY,
            rate: fam.g_along.abs() + fam.g_lat.abs() + fam.inv_delta,
            n: 0,
            done: None,
        }
    }

    /// The depth range that may still hold the root (the solution itself once converged).
    #[inline(always)]
    fn range(&self) -> (f64, f64) {
        match self.done {
            Some((d, ..)) => (d, d),
            None => (self.b.xa, self.b.xb),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weave::mapping::WeaveParams;

    /// Random rays through random points of a few patterns and radii (`R` up to the cell
    /// size, where the window test of the bounds still holds, and beyond it).
    fn random_cases(mut f: impl FnMut(&WeaveGeometry, &Ctx, &mut dyn FnMut() -> f64)) {
        let pats = [
            WeavePattern::plain(),
            WeavePattern::from_fn(4, 4, |i, j| (i + j) % 4 < 2).unwrap(),
            WeavePattern::from_fn(5, 5, |i, j| (2 * i + j) % 5 == 0).unwrap(),
        ];
        let mut seed = 11u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for pat in pats {
            for (r, h0) in [(0.5, 0.0), (0.35, 0.0), (0.45, 0.5), (1.0, -0.3)] {
                let mut prm = WeaveParams::new(pat.clone(), 2.0, 2.0);
                prm.radius_warp = r;
                prm.radius_weft = r;
                prm.h0 = h0;
                let g = WeaveGeometry::new(prm).unwrap();
                for _ in 0..400 {
                    let (e, a) = (0.1 + 1.45 * rnd(), core::f64::consts::TAU * rnd());
                    let w = Vec3::new(
                        (e.cos() * a.cos()) as f32,
                        (e.cos() * a.sin()) as f32,
                        e.sin() as f32,
                    );
                    let p = MeshPoint::flat(Vec2::new(rnd() as f32, rnd() as f32), 1.0, 1.3);
                    let ctx = g.context(&p, w).unwrap();
                    f(&g, &ctx, &mut rnd);
                }
            }
        }
    }

    /// The point bound of the shadow walk is conservative: wherever it claims `g > 0`, the
    /// evaluated gap is positive (zero exceptions), and it decides a fair share of samples.
    #[test]
    fn point_bound_never_claims_a_crossing_away() {
        let (mut claimed, mut n) = (0u32, 0u32);
        random_cases(|g, ctx, rnd| {
            let pat = &g.params.pattern;
            for fam in [&ctx.warp, &ctx.weft] {
                let ext = fam.amp + fam.r;
                for _ in 0..8 {
                    let d = ctx.h0m + (2.0 * rnd() - 1.0) * 1.1 * ext;
                    let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
                    if s.abs() > 1.0 {
                        continue;
                    }
                    let win = Window::new(pat, fam, band, fam.along0 + d * fam.g_along);
                    n += 1;
                    if g.point_above(fam, &win, band, d, ctx.h0m) {
                        claimed += 1;
                        let gap = ctx.h0m - d - g.top_in(fam, band, &win, d);
                        assert!(gap > 0.0, "bound claims g > 0, gap {gap} at d {d}");
                    }
                }
            }
        });
        assert!(claimed > n / 20 && claimed < n, "{claimed} of {n}");
    }

    /// The shadow walk with the point bound gives exactly the answers of the walk that evaluates
    /// every sample (thresholds over the whole layer), and the threshold shortcut of
    /// `visible_at` only fires where that walk is empty.
    #[test]
    fn bounded_shadow_walk_equals_full_walk() {
        let (mut n, mut crossed, mut short) = (0u32, 0u32, 0u32);
        random_cases(|g, ctx, rnd| {
            for fam in [&ctx.warp, &ctx.weft] {
                let ext = fam.amp + fam.r;
                let t = ctx.h0m + (2.0 * rnd() - 1.0) * 1.05 * ext;
                let full = g.crossed_above_with::<false>(ctx, fam, true, t);
                let fast = g.crossed_above_with::<true>(ctx, fam, true, t);
                assert_eq!(full, fast, "t {t}");
                let nomid = g.crossed_above_with::<false>(ctx, fam, false, t);
                assert_eq!(nomid, g.crossed_above_with::<true>(ctx, fam, false, t));
                n += 1;
                crossed += full as u32;
                if t < ctx.h0m - ext * (1.0 + 1e-5) {
                    short += 1;
                    assert!(!full);
                }
            }
        });
        assert!(crossed > n / 5 && crossed < n - n / 5, "{crossed} of {n}");
        assert!(short > n / 50, "{short} of {n}");
    }

    /// The walk order of `solve_both` does not change its result (bit for bit), and the guess
    /// of the family met first is right for most rays.
    #[test]
    fn walk_order_does_not_change_the_solution() {
        let (mut n, mut right) = (0u32, 0u32);
        random_cases(|g, ctx, _| {
            for newton in [false, true] {
                let x = g.solve_both_ordered(ctx, 5, true, newton, true);
                let y = g.solve_both_ordered(ctx, 5, true, newton, false);
                assert_eq!(x, y);
                if let (Some(a), Some(b)) = (x.0, x.1) {
                    n += 1;
                    right += ((a.1 <= b.1) == g.warp_likely_first(ctx)) as u32;
                } else if x.0.is_some() != x.1.is_some() {
                    n += 1;
                    right += (x.0.is_some() == g.warp_likely_first(ctx)) as u32;
                }
            }
        });
        assert!(n > 1000 && right > n / 2 + n / 10, "{right} of {n}");
    }

    /// The analytic slope of [`Window::envelope1_top_slope`] against central differences of
    /// its own top, away from piece cuts (where `Y''` jumps).
    #[test]
    fn envelope1_slope_matches_central_differences() {
        let mut prm = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0);
        prm.radius_warp = 0.45;
        prm.radius_weft = 0.45;
        let g = WeaveGeometry::new(prm).unwrap();
        let pat = &g.params.pattern;
        let mut seed = 3u64;
        let mut f = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut n, mut worst) = (0, 0f64);
        for _ in 0..2000 {
            let (e, a) = (0.3 + 1.2 * f(), core::f64::consts::TAU * f());
            let w = Vec3::new(
                (e.cos() * a.cos()) as f32,
                (e.cos() * a.sin()) as f32,
                e.sin() as f32,
            );
            let p = MeshPoint::flat(Vec2::new(f() as f32, f() as f32), 1.0, 1.0);
            let ctx = g.context(&p, w).unwrap();
            for fam in [&ctx.warp, &ctx.weft] {
                let d = (2.0 * f() - 1.0) * (fam.amp + fam.r);
                let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
                if s.abs() > 0.95 {
                    continue;
                }
                let along = fam.along0 + d * fam.g_along;
                let win = Window::new(pat, fam, band, along);
                let (top, dtop, _, _) = win.envelope1_top_slope(pat, fam, band, d);
                let (t2, _) = win.envelope1_top_pv(pat, fam, band, d);
                assert_eq!(top, t2);
                let h = 1e-6;
                let tau = |d: f64| (fam.along0 + d * fam.g_along - 0.5).rem_euclid(1.0);
                if tau(d - h) > tau(d + h) || tau(d).min(1.0 - tau(d)) < 1e-3 {
                    continue;
                }
                let (tp, _) = win.envelope1_top_pv(pat, fam, band, d + h);
                let (tm, _) = win.envelope1_top_pv(pat, fam, band, d - h);
                let num = (tp - tm) / (2.0 * h);
                let err = (num - dtop).abs() / (1.0 + dtop.abs());
                worst = worst.max(err);
                n += 1;
                assert!(err < 1e-4, "d {d} s {s}: analytic {dtop}, numeric {num}");
            }
        }
        assert!(n > 1000, "{n}");
        assert!(worst < 1e-4, "{worst}");
    }
}
