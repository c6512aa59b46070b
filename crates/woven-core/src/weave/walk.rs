//! The bracketed first-crossing walk (docs/model.md §7.3 steps 1–3; paper §5.3, §6.2): along a
//! ray, one family's layer `[H0' − (A + R), H0' + A + R]` cut into pieces at the yarn's piece
//! boundaries (`along ≡ ½`) and lateral edges, each piece tested for a sign change of the gap
//! `g(d) = (H0' − d) − top(UV(d))` at its ends (and middle). Conservative bounds pass over the
//! pieces the ray cannot cross before any yarn top is evaluated. The parallax solver asks the
//! walk for the first bracket ([`find_bracket`]); the shadow test asks it whether the ray crosses
//! a yarn above a depth (`weave::shadow`). Bounded (at most [`MAX_PIECES`] pieces), no
//! allocation.

use super::context::{Ctx, Fam, cap};
use super::profile;
use super::window::Window;
use super::yarn_top::Tops;

/// Upper bound on the pieces walked per family (a ray within the grazing guard crosses far
/// fewer; the bound only guarantees termination).
pub(super) const MAX_PIECES: usize = 4096;

/// A sign change of `g` found by [`find_bracket`]: `g(xa) = fa > 0 ≥ fb = g(xb)` in `band`, with
/// the piece's over/under window.
pub(crate) struct Bracket {
    pub(crate) xa: f64,
    pub(crate) fa: f64,
    pub(crate) xb: f64,
    pub(crate) fb: f64,
    pub(crate) band: i64,
    pub(crate) win: Window,
    /// Yarn-top evaluations the walk used to find it.
    pub(crate) evals: u32,
}

/// One piece of a walk that the bounds could not pass over, as [`walk`] hands it to its visitor.
pub(crate) struct Piece {
    /// Start of the piece (ray depth).
    pub(crate) a: f64,
    /// Its middle.
    pub(crate) m: f64,
    /// Its end, or the walk's clip depth if that comes first.
    pub(crate) end: f64,
    /// Whether the clip depth ends this piece (the last piece of the walk).
    pub(crate) last: bool,
    /// The yarn (band) the piece lies on.
    pub(crate) band: i64,
    /// Whether the previous piece lay on the same yarn and its visit ended with `g > 0` at its
    /// end, which is this piece's start.
    pub(crate) a_known: bool,
    /// The window's bound on the centreline part of every top in the piece
    /// ([`Tops::centre_bound`]).
    pub(crate) h_max: f64,
}

/// What a visitor of [`walk`] decides about a piece.
pub(crate) enum Visit<T> {
    /// Go on to the next piece; `carry`: `g > 0` at this piece's end.
    Next { carry: bool },
    /// Stop the walk with this answer.
    Stop(T),
}

/// The bracketed first-crossing search: the first piece where `g` changes sign, walking only
/// pieces that start at ray depth `a ≤ d_stop` (`+∞`: the whole layer). The walk covers the whole
/// layer, widened a little so that a crest exactly at `A + R` starts the bracket with `g > 0`.
/// A family whose first crossing lies deeper than the other family's bracket cannot win the
/// interlacing (docs/model.md §7.4), so the solver stops the second family's walk there.
pub(crate) fn find_bracket(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    midpoint: bool,
    d_stop: f64,
) -> Option<Bracket> {
    // Yarn-top evaluations so far (reported in the bracket; dead in the hot path).
    let evals = core::cell::Cell::new(0u32);
    let gfun = |d: f64, band: i64, win: &Window| -> f64 {
        evals.set(evals.get() + 1);
        ctx.h0m - d - tops.in_window(fam, band, win, d)
    };
    // `g` at the end of the previous piece when it was evaluated there (the next piece starts
    // there, so `Piece::a_known` saves one evaluation per piece).
    let mut g_end = 0.0;
    walk(tops, ctx, fam, d_stop, f64::INFINITY, |pc, win| {
        let ga = if pc.a_known {
            g_end
        } else {
            gfun(pc.a, pc.band, win)
        };
        if ga <= 0.0 {
            return Visit::Next { carry: false };
        }
        let mut bracket = None;
        if midpoint {
            let gm = gfun(pc.m, pc.band, win);
            if gm <= 0.0 {
                bracket = Some((pc.a, ga, pc.m, gm));
            } else {
                let gb = gfun(pc.end, pc.band, win);
                if gb <= 0.0 {
                    bracket = Some((pc.m, gm, pc.end, gb));
                } else {
                    g_end = gb;
                }
            }
        } else {
            let gb = gfun(pc.end, pc.band, win);
            if gb <= 0.0 {
                bracket = Some((pc.a, ga, pc.end, gb));
            } else {
                g_end = gb;
            }
        }
        match bracket {
            Some((xa, fa, xb, fb)) => Visit::Stop(Bracket {
                xa,
                fa,
                xb,
                fb,
                band: pc.band,
                win: *win,
                evals: evals.get(),
            }),
            None => Visit::Next { carry: true },
        }
    })
}

/// The walk shared by the bracket search and the shadow test: the pieces of `fam`'s layer that
/// start at ray depth `a ≤ stop`, the last one ended at `clip` when that comes first (`clip =
/// +∞`: every piece whole). A piece is skipped, before its over/under window is read and again
/// with the window's bound, when the ray stays above every possible yarn top on it
/// ([`above_by`]); a skipped last piece ends the walk. Every other piece on a yarn goes to
/// `visit`, with its window; `None` when the walk ends without a [`Visit::Stop`].
#[inline(always)]
pub(crate) fn walk<T>(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    stop: f64,
    clip: f64,
    visit: impl FnMut(&Piece, &Window) -> Visit<T>,
) -> Option<T> {
    // Lateral cut offsets within a band: axis ½ and edges ½ ± hw when the yarn is narrower
    // than its band (the border then lies inside a gap and needs no cut), else border 0
    // and axis ½.
    let hw = if fam.lat_k.abs() > 0.0 {
        1.0 / fam.lat_k.abs()
    } else {
        f64::INFINITY
    };
    if hw < 0.5 {
        walk_in::<3, T>(tops, ctx, fam, stop, clip, [0.5 - hw, 0.5, 0.5 + hw], visit)
    } else {
        walk_in::<2, T>(tops, ctx, fam, stop, clip, [0.0, 0.5], visit)
    }
}

/// [`walk`] with the lateral cut offsets of the family (a fixed-size array: the cut search
/// unrolls).
#[inline(always)]
fn walk_in<const L: usize, T>(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    stop: f64,
    clip: f64,
    lat_offsets: [f64; L],
    mut visit: impl FnMut(&Piece, &Window) -> Visit<T>,
) -> Option<T> {
    let pat = tops.pattern;
    let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
    let d0 = ctx.h0m - ext;
    let d1 = ctx.h0m + ext;
    let eps = 1e-9 * (d1 - d0);
    let mut along_cuts = Cuts::new(fam.along0, fam.g_along, [0.5], d0);
    let mut lat_cuts = Cuts::new(fam.lat0, fam.g_lat, lat_offsets, d0);
    let mut a = d0;
    // Band of the previous piece when its visit ended with `g > 0` at its end.
    let mut carry: Option<i64> = None;
    // The last window read and its band (consecutive pieces mostly share it).
    let mut cur: Option<(i64, Window)> = None;
    for _ in 0..MAX_PIECES {
        if a >= d1 - eps || a > stop {
            break;
        }
        let b = (along_cuts.next.min(lat_cuts.next).max(a + eps)).min(d1);
        along_cuts.pass(b);
        lat_cuts.pass(b);
        let m = 0.5 * (a + b);
        // Presence and band depend on the lateral coordinate only (no profile needed).
        let lat_m = fam.lat0 + m * fam.g_lat;
        let band = profile::floor_i64(lat_m);
        let a_known = carry == Some(band);
        carry = None;
        if ((lat_m - band as f64 - 0.5) * fam.lat_k).abs() <= 1.0 {
            let last = b >= clip;
            let end = if last { clip } else { b };
            // The piece bound in two steps: with `A`, before reading the window, then with
            // the window's bound (the same decisions as the window's bound alone).
            let rho_max = rho_max(fam, band, a, end);
            if above_by(fam.amp, rho_max, end, ctx.h0m) {
                if last {
                    return None;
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
            let h_max = tops.centre_bound(fam, &win);
            if above_by(h_max, rho_max, end, ctx.h0m) {
                if last {
                    return None;
                }
                a = b;
                continue;
            }
            let piece = Piece {
                a,
                m,
                end,
                last,
                band,
                a_known,
                h_max,
            };
            match visit(&piece, &win) {
                Visit::Stop(t) => return Some(t),
                Visit::Next { carry: true } => carry = Some(band),
                Visit::Next { carry: false } => {}
            }
        }
        a = b;
    }
    None
}

/// The point bound: whether `g(d) > 0` is proven by `top ≤ h_max + ρ(s(d))`, with the window's
/// bound `h_max` ([`Tops::centre_bound`]) given (one square root instead of a yarn-top
/// evaluation).
#[inline(always)]
pub(crate) fn point_above(fam: &Fam, band: i64, d: f64, h0m: f64, h_max: f64) -> bool {
    let gap = h0m - d - h_max;
    if gap <= 0.0 {
        return false;
    }
    let s = (fam.lat0 + d * fam.g_lat - band as f64 - 0.5) * fam.lat_k;
    gap - fam.r * cap(s) > 0.0
}

/// The largest `ρ = R sqrt(1 − s²)` of `fam` in `band` on the ray depths `[a, b]` (`R` if `s`
/// changes sign there).
#[inline(always)]
pub(crate) fn rho_max(fam: &Fam, band: i64, a: f64, b: f64) -> f64 {
    let lat_s = |d: f64| (fam.lat0 + d * fam.g_lat - band as f64 - 0.5) * fam.lat_k;
    let (sa, sb) = (lat_s(a), lat_s(b));
    if sa * sb <= 0.0 {
        fam.r
    } else {
        fam.r * cap(sa.abs().min(sb.abs()))
    }
}

/// Whether the ray stays above every possible yarn top of a piece `[a, b]` whose centreline part
/// is at most `h_max` ([`Tops::centre_bound`], or `A` for any window) and whose `ρ` is at most
/// `rho_max` ([`rho_max`]): docs/model.md §7.2 tops are at most `max(σY)·A + ρ`, and with `R ≤ Δ`
/// Envelope1's shifted evaluation stays inside the window. Then `g > 0` on the whole piece.
#[inline(always)]
pub(crate) fn above_by(h_max: f64, rho_max: f64, b: f64, h0m: f64) -> bool {
    h0m - b - (h_max + rho_max) > 0.0
}

/// The depths at which a coordinate `x(d) = x0 + d·g` crosses values with fractional parts in
/// `offsets` (ascending, in `[0, 1)`), walked in order of increasing depth: one multiply per
/// cut instead of a search per piece.
pub(crate) struct Cuts<const N: usize> {
    pub(crate) x0: f64,
    pub(crate) inv_g: f64,
    pub(crate) offsets: [f64; N],
    /// Integer part and offset index of the next cut value.
    pub(crate) n: i64,
    pub(crate) idx: usize,
    pub(crate) up: bool,
    /// Depth of the next cut (`+∞` if `x` does not move).
    pub(crate) next: f64,
}

impl<const N: usize> Cuts<N> {
    /// The first cut strictly beyond depth `d` (by a relative 1e-12 in `x`).
    #[inline]
    pub(crate) fn new(x0: f64, g: f64, offsets: [f64; N], d: f64) -> Self {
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
    pub(crate) fn depth(&self) -> f64 {
        (self.n as f64 + self.offsets[self.idx] - self.x0) * self.inv_g
    }

    /// Moves past every cut at depth `≤ b`: one step in the common case, a fresh start beyond
    /// `b` when several cuts fall at or before `b` (coinciding offsets, forced tiny pieces).
    #[inline(always)]
    pub(crate) fn pass(&mut self, b: f64) {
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
