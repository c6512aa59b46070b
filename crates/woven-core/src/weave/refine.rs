//! Refinement of a bracketed crossing (docs/model.md §7.3 step 4 and 4′; paper §6.2): Illinois regula falsi, and
//! a safeguarded Newton iteration on the Envelope1 gap function.

use super::context::{Ctx, Fam, ProfileHint};
use super::profile::ProfileValue;
use super::walk::Bracket;
use super::yarn_top::Tops;

/// Convergence tolerance of [`ParallaxMode::BracketedNewton`], in cells: a Newton step `δ` of
/// the ray depth is accepted as the solution when `|δ| (|g_along| + |g_lat| + 1/Δ) ≤ NEWTON_TOL`
/// (its UV and depth change, in cells) — the 1e-3-cell agreement criterion of docs/model.md A.3.5.
/// The returned point's own error is of order `δ²` (`weave/tests/newton_refinement.rs`: within 1e-3
/// cells of the fully converged root for 99.86–100 % of solves, against 99.3–99.8 % for
/// `Bracketed { 4, midpoint }`; 5.8–6.4 instead of 8.4–9.2 yarn-top evaluations per solved
/// family).
pub(crate) const NEWTON_TOL: f64 = 1e-3;

/// A family's solution: `(ray depth whose UV is used, depth of the top there, the centreline
/// value there when the solver computed it)`.
pub(crate) type Solved = (f64, f64, ProfileHint);

/// Both families' solutions (`None`: not hit, or not the first yarn along the ray).
pub(crate) type Pair = (Option<Solved>, Option<Solved>);

/// [`refine`] or, for [`ParallaxMode::BracketedNewton`] on Envelope1,
/// [`refine_newton`].
#[inline(always)]
pub(crate) fn refine_any(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    br: &Bracket,
    iters: u32,
    newton: bool,
) -> Solved {
    if newton {
        refine_newton(tops, ctx, fam, br, iters)
    } else {
        refine(tops, ctx, fam, br, iters)
    }
}

/// Safeguarded Newton refinement of a bracket (docs/model.md §7.3 step 4′,
/// [`ParallaxMode::BracketedNewton`]): at most `iters` evaluations of the Envelope1 top and
/// its slope, then (if not converged) one more at the last estimate.
pub(crate) fn refine_newton(tops: &Tops, ctx: &Ctx, fam: &Fam, br: &Bracket, iters: u32) -> Solved {
    let mut st = Newton::new(br, fam);
    newton_finish(tops, ctx, fam, br, &mut st, iters)
}

/// One safeguarded Newton evaluation of `st` (`g`, `g'` of the Envelope1 gap function).
#[inline(always)]
pub(crate) fn newton_step(tops: &Tops, ctx: &Ctx, fam: &Fam, br: &Bracket, st: &mut Newton) {
    let pat = tops.pattern;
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
pub(crate) fn newton_finish(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    br: &Bracket,
    st: &mut Newton,
    iters: u32,
) -> Solved {
    while st.done.is_none() && st.n < iters {
        newton_step(tops, ctx, fam, br, st);
    }
    match st.done {
        Some((d, depth, pv)) => (d, depth, Some((br.band, pv))),
        None => {
            let (top, pv) = tops.in_window_pv(fam, br.band, &br.win, st.x);
            (st.x, ctx.h0m - top, pv.map(|pv| (br.band, pv)))
        }
    }
}

/// [`refine_pair`] for [`ParallaxMode::BracketedNewton`]: Newton evaluations on both
/// families in lockstep; a family whose bracket (its solution, once converged) lies
/// entirely below the other's is dropped (docs/model.md §7.4).
pub(crate) fn newton_pair(tops: &Tops, ctx: &Ctx, x: &Bracket, y: &Bracket, iters: u32) -> Pair {
    let (fw, ff) = (&ctx.warp, &ctx.weft);
    let (mut sw, mut sf) = (Newton::new(x, fw), Newton::new(y, ff));
    for _ in 0..iters {
        if sw.done.is_none() {
            newton_step(tops, ctx, fw, x, &mut sw);
        }
        if sf.done.is_none() {
            newton_step(tops, ctx, ff, y, &mut sf);
        }
        let ((wa, wb), (fa, fb)) = (sw.range(), sf.range());
        if fa > wb {
            return (Some(newton_finish(tops, ctx, fw, x, &mut sw, iters)), None);
        }
        if wa > fb {
            return (None, Some(newton_finish(tops, ctx, ff, y, &mut sf, iters)));
        }
        if sw.done.is_some() && sf.done.is_some() {
            break;
        }
    }
    (
        Some(newton_finish(tops, ctx, fw, x, &mut sw, iters)),
        Some(newton_finish(tops, ctx, ff, y, &mut sf, iters)),
    )
}

/// Both families' brackets overlap (either could be the first yarn): Illinois steps on both
/// in lockstep, and as soon as one bracket lies entirely below the other, that family cannot
/// win (docs/model.md §7.4) and is dropped; the other finishes its `iters` steps. The winner's iterates are
/// exactly those of [`refine`], so only the loser's work is saved.
pub(crate) fn refine_pair(tops: &Tops, ctx: &Ctx, x: &Bracket, y: &Bracket, iters: u32) -> Pair {
    let (fw, ff) = (&ctx.warp, &ctx.weft);
    let gw = |d: f64| ctx.h0m - d - tops.in_window(fw, x.band, &x.win, d);
    let gf = |d: f64| ctx.h0m - d - tops.in_window(ff, y.band, &y.win, d);
    let (mut sw, mut sf) = (Illinois::new(x), Illinois::new(y));
    for k in 0..iters {
        sw.step(gw);
        sf.step(gf);
        if sf.xa > sw.xb {
            for _ in k + 1..iters {
                sw.step(gw);
            }
            return (Some(finish_refine(tops, ctx, fw, x, &sw)), None);
        }
        if sw.xa > sf.xb {
            for _ in k + 1..iters {
                sf.step(gf);
            }
            return (None, Some(finish_refine(tops, ctx, ff, y, &sf)));
        }
    }
    (
        Some(finish_refine(tops, ctx, fw, x, &sw)),
        Some(finish_refine(tops, ctx, ff, y, &sf)),
    )
}

/// Illinois regula falsi in a bracket (docs/model.md §7.3 step 4): `iters` steps, then the final
/// false-position estimate `d` and the depth of the top there.
pub(crate) fn refine(tops: &Tops, ctx: &Ctx, fam: &Fam, br: &Bracket, iters: u32) -> Solved {
    let gfun = |d: f64| ctx.h0m - d - tops.in_window(fam, br.band, &br.win, d);
    let mut st = Illinois::new(br);
    for _ in 0..iters {
        st.step(gfun);
    }
    finish_refine(tops, ctx, fam, br, &st)
}

/// The final false-position estimate `d` of a refined bracket and the top depth there.
#[inline(always)]
pub(crate) fn finish_refine(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    br: &Bracket,
    st: &Illinois,
) -> Solved {
    let d = st.false_position();
    let (top, pv) = tops.in_window_pv(fam, br.band, &br.win, d);
    (d, ctx.h0m - top, pv.map(|pv| (br.band, pv)))
}

/// Illinois regula-falsi state in a bracket: `g(xa) = fa > 0 ≥ fb = g(xb)` (up to the
/// Illinois halving of the retained end's value).
#[derive(Clone, Copy)]
pub(crate) struct Illinois {
    xa: f64,
    fa: f64,
    xb: f64,
    fb: f64,
    /// Side replaced by the previous step (+1: `a`, −1: `b`, 0: none yet).
    last: i32,
}

impl Illinois {
    #[inline(always)]
    pub(crate) fn new(br: &Bracket) -> Self {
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
    pub(crate) fn step(&mut self, g: impl Fn(f64) -> f64) {
        let c = self.false_position();
        self.replace(c, g(c));
    }

    /// The false-position estimate of the bracket.
    #[inline(always)]
    pub(crate) fn false_position(&self) -> f64 {
        false_position(self.xa, self.fa, self.xb, self.fb)
    }

    /// Replace the end on `g`'s side of zero by `(x, g)`; the end retained twice in a row has
    /// its value halved (Illinois).
    #[inline(always)]
    pub(crate) fn replace(&mut self, x: f64, g: f64) {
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
pub(crate) fn false_position(a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let den = fa - fb;
    if den > 0.0 {
        (a * fb - b * fa) / (fb - fa)
    } else {
        b
    }
}

/// Safeguarded Newton state in a bracket (docs/model.md §7.3 step 4′): `g(xa) > 0 ≥ g(xb)`, the
/// next point `x` to evaluate, the evaluations used and, once converged, the solution
/// `(ray depth, top depth, centreline there)`.
#[derive(Clone, Copy)]
pub(crate) struct Newton {
    /// The bracket, updated by every evaluation.
    pub(crate) b: Illinois,
    pub(crate) x: f64,
    /// `|g|` at the previous evaluation (`+∞` before the first).
    pub(crate) g_prev: f64,
    /// `|g_along| + |g_lat| + 1/Δ`: cells moved per unit ray depth (the tolerance's scale).
    pub(crate) rate: f64,
    pub(crate) n: u32,
    pub(crate) done: Option<(f64, f64, ProfileValue)>,
}

impl Newton {
    /// Starts at the bracket's false-position point.
    #[inline(always)]
    pub(crate) fn new(br: &Bracket, fam: &Fam) -> Self {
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
    pub(crate) fn range(&self) -> (f64, f64) {
        match self.done {
            Some((d, ..)) => (d, d),
            None => (self.b.xa, self.b.xb),
        }
    }
}
