//! The yarn-top models (docs/model.md §7.2): the height of a family's surface above a point, which
//! the interlacing (paper §4.1), the parallax solver (paper §5.3, §6.2) and the shadow test
//! (paper §6.3) compare with the ray. Heights are mirrored on the back side of the mesh
//! (docs/model.md §7.5), so every solver is written for the front.

use super::context::{Ctx, Fam, FamPoint, ProfileHint, cap};
use super::params::YarnTop;
use super::pattern::WeavePattern;
use super::profile::ProfileValue;
use super::window::Window;
use crate::math;

/// A yarn-top model on one pattern: what the mapping and the solvers evaluate.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tops<'a> {
    pub(crate) pattern: &'a WeavePattern,
    pub(crate) model: YarnTop,
}

impl Tops<'_> {
    /// Mirrored yarn top of `fam` at the evaluated point `fp` (`s` clamped).
    pub(crate) fn at(&self, fam: &Fam, fp: &FamPoint) -> f64 {
        let pat = self.pattern;
        let hm = fam.side * fp.h;
        let slope_m = fam.side * fp.slope;
        let rho = fam.r * cap(fp.s);
        match self.model {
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

    /// Mirrored yarn top of `fam` in `band` at ray depth `d` (the piece's window `win`).
    #[inline(always)]
    pub(crate) fn in_window(&self, fam: &Fam, band: i64, win: &Window, d: f64) -> f64 {
        self.in_window_pv(fam, band, win, d).0
    }

    /// [`Self::in_window`] and, for `Envelope1`, the centreline value `Y`, `Y'` at the ray's
    /// along coordinate (what the mapping would otherwise compute again for the hit).
    #[inline(always)]
    pub(crate) fn in_window_pv(
        &self,
        fam: &Fam,
        band: i64,
        win: &Window,
        d: f64,
    ) -> (f64, Option<ProfileValue>) {
        let pat = self.pattern;
        if self.model == YarnTop::Envelope1 {
            let (top, pv) = win.envelope1_top_pv(pat, fam, band, d);
            (top, Some(pv))
        } else {
            let fp = fam.at_depth(pat, d, Some(band));
            (self.at(fam, &fp), None)
        }
    }

    /// The bound `max(σ Y)·A` on the centreline part of every yarn top evaluated with window
    /// `win`: `+A` unless the window proves every sign under (which needs `R ≤ Δ` for
    /// Envelope1's and Exact's shifted evaluations).
    #[inline(always)]
    pub(crate) fn centre_bound(&self, fam: &Fam, win: &Window) -> f64 {
        let window_ok = match self.model {
            YarnTop::Centreline | YarnTop::Corrected => true,
            YarnTop::Envelope1 | YarnTop::Exact => fam.r <= fam.delta_along,
        };
        let up = !window_ok || win.q.iter().any(|&q| fam.side * q > 0.0);
        if up { fam.amp } else { -fam.amp }
    }

    /// Depth `H0' − top` of family `fam` at ray depth `d` (band from the position); `None` if
    /// the family is absent there (`|s| > 1`).
    #[inline]
    pub(crate) fn depth(&self, ctx: &Ctx, fam: &Fam, d: f64) -> Option<f64> {
        self.depth_pv(ctx, fam, d).map(|(t, _)| t)
    }

    /// [`Self::depth`] and the centreline value it used (for the hit).
    #[inline]
    pub(crate) fn depth_pv(&self, ctx: &Ctx, fam: &Fam, d: f64) -> Option<(f64, ProfileHint)> {
        let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
        if s.abs() > 1.0 {
            return None;
        }
        let fp = fam.at_depth(self.pattern, d, Some(band));
        Some((ctx.h0m - self.at(fam, &fp), Some((band, fp.pv))))
    }
}
