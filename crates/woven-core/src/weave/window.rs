//! The over/under window of a solver piece: a yarn's signs around one piece read from the pattern
//! once, so the centreline evaluations inside the piece need no bit reads (docs/model.md §3.2, §7.3).

use super::context::Fam;
use super::context::cap;
use super::pattern::WeavePattern;
use super::profile::{self, ProfileValue};
use crate::math;

/// Over/under signs `q_{k−1} … q_{k+2}` of one yarn around the piece `k` a solver piece lies
/// in (docs/model.md §3.2), read from the pattern once per piece: the profile evaluations inside the
/// piece (including Envelope1's shifted second one, which may reach a neighbouring piece) then
/// need no bit reads. Positions outside the window fall back to [`profile::centreline`].
#[derive(Clone, Copy)]
pub(crate) struct Window {
    pub(crate) k: i64,
    /// `k` as a float (the offset test in [`Self::value`] stays in floating point).
    pub(crate) kf: f64,
    pub(crate) q: [f64; 4],
}

/// `q = ±1` of `yarn` of `fam` at crossing `k`.
#[inline(always)]
pub(crate) fn q_at(pat: &WeavePattern, fam: &Fam, band: i64, k: i64) -> f64 {
    if profile::over(pat, fam.family, band, k) {
        1.0
    } else {
        -1.0
    }
}

impl Window {
    /// The window of the piece containing `along` (cell units along the yarn).
    #[inline(always)]
    pub(crate) fn new(pat: &WeavePattern, fam: &Fam, band: i64, along: f64) -> Self {
        Self::at_k(pat, fam, band, profile::floor_i64(along - 0.5))
    }

    #[inline(always)]
    pub(crate) fn at_k(pat: &WeavePattern, fam: &Fam, band: i64, k: i64) -> Self {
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
    pub(crate) fn moved(&self, pat: &WeavePattern, fam: &Fam, band: i64, along: f64) -> Self {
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
    pub(crate) fn lookup(&self, x: f64) -> Option<(f64, f64, f64)> {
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
    pub(crate) fn value(&self, pat: &WeavePattern, fam: &Fam, band: i64, x: f64) -> ProfileValue {
        match self.lookup(x) {
            Some((q0, q1, tau)) => profile::piece(q0, q1, tau),
            None => profile::centreline(pat, fam.family, band, x),
        }
    }

    /// `Y` alone at `x`, as [`profile::centreline_y`].
    #[inline(always)]
    pub(crate) fn y(&self, pat: &WeavePattern, fam: &Fam, band: i64, x: f64) -> f64 {
        match self.lookup(x) {
            Some((q0, q1, tau)) => profile::piece_y(q0, q1, tau),
            None => profile::centreline_y(pat, fam.family, band, x),
        }
    }

    /// `Y`, `Y'` and `Y''` at `x` (cell units along the yarn): on a transition piece
    /// `Y = q_k cos πτ`, so `Y'' = −π² Y`; a float is constant.
    #[inline(always)]
    pub(crate) fn value_d2(
        &self,
        pat: &WeavePattern,
        fam: &Fam,
        band: i64,
        x: f64,
    ) -> (ProfileValue, f64) {
        let (pv, transition) = match self.lookup(x) {
            Some((q0, q1, tau)) => (profile::piece(q0, q1, tau), q0 != q1),
            None => profile::centreline_transition(pat, fam.family, band, x),
        };
        let pi2 = core::f64::consts::PI * core::f64::consts::PI;
        (pv, if transition { -pi2 * pv.y } else { 0.0 })
    }

    /// The Envelope1 top of [`Self::envelope1_top_pv`] (same value, same operations) with its
    /// derivative along the ray, `d top / d d` (docs/model.md §7.3 step 4′): with `m` the mirrored
    /// world slope, `cos α = 1/sqrt(1 + m²)`, `ρ = R sqrt(1 − s²)` and the shifted point
    /// `x = along + ρ sin α / Δ`,
    /// `top' = σA Y'(x) x' + ρ' cos α − ρ sin α cos²α m'`, `x' = g_along + (ρ' sin α +
    /// ρ cos³α m')/Δ`, `m' = σA Y''(along) g_along / Δ`, `ρ' = −R s s'/sqrt(1 − s²)`.
    /// Also returns the centreline `Y`, `Y'` at the ray's along coordinate and `Y''` there.
    /// `top'` is NaN on a yarn edge (`|s| ≥ 1`, where `ρ'` is unbounded).
    #[inline(always)]
    pub(crate) fn envelope1_top_slope(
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

    /// The Envelope1 top (docs/model.md §7.2) of `fam` in `band` at ray depth `d`: the same formula
    /// and operation order as [`WeaveGeometry::top`] on [`Fam::at_depth`]; also returns the
    /// centreline value `Y`, `Y'` at the ray's along coordinate.
    #[inline(always)]
    pub(crate) fn envelope1_top_pv(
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
