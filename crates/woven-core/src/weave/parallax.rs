//! Parallax without a heightfield texture (paper §5.3, Eq. 5, §6.2, §7.3.1; docs/model.md §7).
//!
//! The ray enters the mesh at the hit along `−w`; at depth `d` below the mesh (along `n`,
//! mirrored on the back side, docs/model.md §7.5) it has moved sideways by
//! `Δ(d) = −d·(w_t, w_b)/w_n` (Eq. 5 with the sign corrected, docs/model.md §7.1), converted to
//! UV with the inverse tangent-plane Jacobian. Each family is solved on its own yarn-top model
//! (`YarnTop`) with the chosen `ParallaxMode`; the family hit first along the ray wins
//! (docs/model.md §7.4). Every solve is bounded (a bounded walk and a fixed iteration count) and
//! allocates nothing.
//!
//! The modes: `Off` maps at the mesh UV; `PaperTwoStep` is the paper's two offsets (paper §6.2: the
//! centreline depth, then the flipped sinusoid); `FixedPoint` iterates `d ← r(UV0 + Δ(d))`;
//! `Bracketed` and `BracketedNewton` walk the ray to the first piece where it crosses the yarn
//! top (`weave::walk`) and refine that bracket (`weave::refine`) by Illinois steps or by a
//! safeguarded Newton iteration. Both families are walked, the one likely met first (on top in
//! the cell where the ray passes the crest level) first, so that the other walk can stop at its
//! bracket; a family whose bracket lies entirely below the other's cannot be seen and is not
//! refined.
//!
//! ## Why the default is the bracketed first crossing on `YarnTop::Envelope1`
//!
//! The default, `BracketedNewton { iters: 5, midpoint: true }`, walks exactly as
//! `Bracketed { iters: 4, midpoint: true }` (docs/model.md §7.3 steps 1–3) and refines the
//! bracket by safeguarded Newton (step 4′) instead of four Illinois steps; the two give the same
//! table below to within 0.0007 in normal error, 0.001 cells or 0.1 points.
//!
//! Measured against swept tubes along the same centrelines (the parallax-vs-tubes test of
//! `weave::tests`, 3000 orthographic rays per case, mesh at the mid-plane; full tables in
//! `docs/validation.md`). Mean UV error in cells / wrong warp-weft-gap class in %, touching yarns
//! (`R = 0.5 Δ`):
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
//! elevation for plain, twill 2/1, twill 2/2, basket and satin 5, and equals it at 90°.

use super::context::{Ctx, Fam};
use super::params::{ParallaxMode, TwoStepReading, YarnTop};
use super::profile;
use super::refine::{Newton, Pair, newton_finish, newton_pair, refine, refine_any, refine_pair};
use super::walk::find_bracket;
use super::yarn_top::Tops;

/// The parallax solver of one material: the configured mode on the configured yarn tops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Parallax<'a> {
    pub(crate) tops: Tops<'a>,
    pub(crate) mode: ParallaxMode,
}

impl Parallax<'_> {
    /// Both families for the interlacing (docs/model.md §7.4). Bracketed: the warp's bracket over the whole
    /// layer, the weft's only down to the end of the warp's bracket; a family whose bracket
    /// lies entirely below the other's cannot be the first yarn along the ray and is not
    /// refined (reported as `None`, which the interlacing treats the same). Other modes solve
    /// both.
    #[inline]
    pub(crate) fn solve_both(&self, ctx: &Ctx) -> Pair {
        let Some((iters, midpoint, newton)) = self.mode.bracketed() else {
            if self.mode == ParallaxMode::Off {
                // As `solve` (the top at the mesh UV) and keeping the centreline value for the
                // hit, which `finish` would otherwise evaluate again: the same numbers.
                let at_mesh =
                    |fam: &Fam| self.tops.depth_pv(ctx, fam, 0.0).map(|(t, h)| (0.0, t, h));
                return (at_mesh(&ctx.warp), at_mesh(&ctx.weft));
            }
            let plain = |fam: &Fam| self.solve(ctx, fam).map(|(d, t)| (d, t, None));
            return (plain(&ctx.warp), plain(&ctx.weft));
        };
        let newton = newton && self.tops.model == YarnTop::Envelope1;
        // The family likely to be met first is walked first, so that the other one's walk
        // stops at its bracket. Either order gives the same result: a bracket the shortened
        // walk misses starts below the first family's bracket, so it would be dropped below.
        self.solve_both_ordered(ctx, iters, midpoint, newton, self.warp_likely_first(ctx))
    }

    /// [`Self::solve_both`] for bracketed modes with the walk order given (`warp_first`).
    #[inline(always)]
    pub(crate) fn solve_both_ordered(
        &self,
        ctx: &Ctx,
        iters: u32,
        midpoint: bool,
        newton: bool,
        warp_first: bool,
    ) -> Pair {
        let (a, b) = if warp_first {
            let a = find_bracket(&self.tops, ctx, &ctx.warp, midpoint, f64::INFINITY);
            let stop = a.as_ref().map_or(f64::INFINITY, |br| br.xb);
            (a, find_bracket(&self.tops, ctx, &ctx.weft, midpoint, stop))
        } else {
            let b = find_bracket(&self.tops, ctx, &ctx.weft, midpoint, f64::INFINITY);
            let stop = b.as_ref().map_or(f64::INFINITY, |br| br.xb);
            (find_bracket(&self.tops, ctx, &ctx.warp, midpoint, stop), b)
        };
        match (a, b) {
            (Some(x), Some(y)) => {
                if y.xa > x.xb {
                    (
                        Some(refine_any(&self.tops, ctx, &ctx.warp, &x, iters, newton)),
                        None,
                    )
                } else if x.xa > y.xb {
                    (
                        None,
                        Some(refine_any(&self.tops, ctx, &ctx.weft, &y, iters, newton)),
                    )
                } else if newton {
                    newton_pair(&self.tops, ctx, &x, &y, iters)
                } else {
                    refine_pair(&self.tops, ctx, &x, &y, iters)
                }
            }
            (a, b) => (
                a.map(|br| refine_any(&self.tops, ctx, &ctx.warp, &br, iters, newton)),
                b.map(|br| refine_any(&self.tops, ctx, &ctx.weft, &br, iters, newton)),
            ),
        }
    }

    /// A guess of the family met first along the ray (only the walk order of
    /// [`Self::solve_both`] depends on it): the one on top in the cell where the ray passes the
    /// crest level `H0' − A` (docs/model.md §3.3: warp over where `P[i][j] = 1`).
    #[inline(always)]
    pub(crate) fn warp_likely_first(&self, ctx: &Ctx) -> bool {
        let d = ctx.h0m - ctx.warp.amp;
        let cu = ctx.c0.0 + d * ctx.g.0;
        let cv = ctx.c0.1 + d * ctx.g.1;
        let over = self
            .tops
            .pattern
            .get(profile::floor_i64(cv), profile::floor_i64(cu));
        over == (ctx.side > 0.0)
    }

    /// [`Self::first_depth`] on a prepared context.
    pub(crate) fn first_depth(&self, ctx: &Ctx) -> Option<f32> {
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

    /// One family: `(ray depth whose UV is used, depth of the top there)` or `None`.
    #[inline]
    pub(crate) fn solve(&self, ctx: &Ctx, fam: &Fam) -> Option<(f64, f64)> {
        self.solve_until(ctx, fam, f64::INFINITY)
            .map(|(d, t, _)| (d, t))
    }

    /// [`Self::solve`], where the bracketed solver may stop walking at pieces starting below
    /// ray depth `d_stop` (a crossing found there could not be above a top at `d_stop`; the
    /// other modes ignore it). Also returns the yarn-top evaluations used (docs/model.md A.1's
    /// count: walk samples, refinement steps and the final evaluation).
    pub(crate) fn solve_until(&self, ctx: &Ctx, fam: &Fam, d_stop: f64) -> Option<(f64, f64, u32)> {
        let pat = self.tops.pattern;
        // Depth of the (clamped-s) top at ray depth d: defined everywhere in the band.
        let clamped = |d: f64| -> f64 {
            let fp = fam.at_depth(pat, d, None);
            ctx.h0m - self.tops.at(fam, &fp)
        };
        let finish_at = |d: f64, n: u32| -> Option<(f64, f64, u32)> {
            self.tops.depth(ctx, fam, d).map(|t| (d, t, n + 1))
        };
        match self.mode {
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
                let r1 = ctx.h0m - self.tops.at(fam, &fp0);
                let fp1 = fam.at_depth(pat, r1, None);
                // Flip only the centreline term: top − 2h (mirrored).
                let flipped = self.tops.at(fam, &fp1) - 2.0 * fam.side * fp1.h;
                let r2 = ctx.h0m - flipped;
                let d = match reading {
                    TwoStepReading::A => r2,
                    TwoStepReading::B => r1 + r2,
                };
                finish_at(d, 2)
            }
            ParallaxMode::Bracketed { iters, midpoint } => {
                find_bracket(&self.tops, ctx, fam, midpoint, d_stop).map(|br| {
                    let (d, depth, _) = refine(&self.tops, ctx, fam, &br, iters);
                    (d, depth, br.evals + iters + 1)
                })
            }
            ParallaxMode::BracketedNewton { iters, midpoint } => {
                find_bracket(&self.tops, ctx, fam, midpoint, d_stop).map(|br| {
                    if self.tops.model == YarnTop::Envelope1 {
                        let mut st = Newton::new(&br, fam);
                        let (d, depth, _) =
                            newton_finish(&self.tops, ctx, fam, &br, &mut st, iters);
                        let n = st.n + st.done.is_none() as u32;
                        (d, depth, br.evals + n)
                    } else {
                        let (d, depth, _) = refine(&self.tops, ctx, fam, &br, iters);
                        (d, depth, br.evals + iters + 1)
                    }
                })
            }
        }
    }
}
