//! Yarn centrelines (docs/model.md §3.2; paper §4.1, Eq. 1).
//!
//! A yarn's over/under sequence `c_k` (`true`: this yarn on top at crossing `k`) is read straight
//! from the pattern bits: warp `i` reads row `i`, weft `j` the complement of column `j`
//! ([`WeavePattern::warp_over`], [`WeavePattern::weft_over`]). With `q_k = 2c_k − 1` and cell
//! centres at `x_k = k + ½` (x in cell units along the yarn):
//!
//! ```text
//! k = floor(x − ½),  τ = x − ½ − k,
//! Y(x)  = ½(q_k + q_{k+1}) + ½(q_k − q_{k+1}) cos(πτ)
//! Y'(x) = −½(q_k − q_{k+1}) π sin(πτ)
//! ```
//!
//! C1 with `Y' = 0` at every centre; floats of any length and the tile wrap-around need no special
//! case. The length along a centreline is the arc-length module's.

use super::hit::YarnFamily;
use super::pattern::WeavePattern;
use crate::math;

/// Centreline value and slope (both in units of the amplitude `A`, slope per cell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ProfileValue {
    /// `Y(x) ∈ [−1, 1]`.
    pub y: f64,
    /// `dY/dx` (per cell unit).
    pub dy: f64,
}

/// Over/under at crossing `k` of yarn `yarn` of `family` (indices reduced modulo the tile).
#[inline(always)]
pub(crate) fn over(pattern: &WeavePattern, family: YarnFamily, yarn: i64, k: i64) -> bool {
    match family {
        YarnFamily::Warp => pattern.warp_over(yarn, k),
        YarnFamily::Weft => pattern.weft_over(yarn, k),
    }
}

/// Over/under at the `N` consecutive crossings `k0, k0 + 1, …` of yarn `yarn` of `family`
/// (each as [`over`]).
#[inline(always)]
pub(crate) fn over_run<const N: usize>(
    pattern: &WeavePattern,
    family: YarnFamily,
    yarn: i64,
    k0: i64,
) -> [bool; N] {
    match family {
        YarnFamily::Warp => pattern.warp_over_run(yarn, k0),
        YarnFamily::Weft => pattern.weft_over_run(yarn, k0),
    }
}

/// `floor(x)` as an integer without a libm call (the baseline x86-64 target has no rounding
/// instruction, so `f64::floor` is a software routine). Exact for `|x| < 2^63`; saturates
/// beyond (callers reject non-finite input earlier).
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    i - ((i as f64) > x) as i64
}

/// `floor(x)` as a float without a libm call: round-to-nearest by adding and subtracting
/// `1.5·2^52`, then step down if that rounded up (exact for `|x| < 2^51`; larger or non-finite
/// values take `math::f64::floor`).
#[inline(always)]
pub(crate) fn floor_f64(x: f64) -> f64 {
    const M: f64 = 6_755_399_441_055_744.0;
    if x.abs() < 2.0e15 {
        let r = (x + M) - M;
        if r > x { r - 1.0 } else { r }
    } else {
        math::f64::floor(x)
    }
}

/// `(sin x, cos x)` for `|x| ≤ π/2`: `x + x³ P(x²)` and `1 + x² Q(x²)` with `P`, `Q` the
/// degree-6 and degree-7 Chebyshev fits (on `x² ∈ [0, π²/4]`) of `(sin x − x)/x³` and
/// `(cos x − 1)/x²`, computed for this crate with 50-digit arithmetic. Evaluated in `f64`
/// the error is at most 9e-16 (sine) and 3e-16 (cosine) on the interval, i.e. f64 rounding
/// level (the tests compare with `sin`/`cos` on a dense grid), with 7 + 8 instead of the 9 + 10
/// Horner steps that Taylor polynomials need for that accuracy. Plain arithmetic, no argument
/// reduction, no libm call.
#[inline(always)]
pub(crate) fn sin_cos_half_range(x: f64) -> (f64, f64) {
    const S: [f64; 7] = [
        -0.166_666_666_666_666_5,
        0.008_333_333_333_325_933,
        -0.000_198_412_698_364_690_24,
        2.755_731_805_568_578_3e-6,
        -2.505_197_292_154_555e-8,
        1.605_097_224_413_563_6e-10,
        -7.408_054_889_542_61e-13,
    ];
    const C: [f64; 8] = [
        -0.5,
        0.041_666_666_666_666_34,
        -0.001_388_888_888_886_070_9,
        2.480_158_729_244_621_3e-5,
        -2.755_731_776_732_053e-7,
        2.087_663_086_742_299_4e-9,
        -1.146_468_988_572_002_9e-11,
        4.627_675_985_018_171_6e-14,
    ];
    let z = x * x;
    let mut s = S[6];
    for k in (0..6).rev() {
        s = S[k] + z * s;
    }
    let mut c = C[7];
    for k in (0..7).rev() {
        c = C[k] + z * c;
    }
    (x + x * z * s, 1.0 + z * c)
}

/// `sin x` for `|x| ≤ π/2` ([`sin_cos_half_range`]'s sine alone).
#[inline(always)]
fn sin_profile(x: f64) -> f64 {
    sin_cos_half_range(x).0
}

/// `cos x` for `|x| ≤ π/2` ([`sin_cos_half_range`]'s cosine alone).
#[inline(always)]
fn cos_profile(x: f64) -> f64 {
    sin_cos_half_range(x).1
}

/// `cos πτ` for `τ ∈ [0, 1]` (`= −sin x`, `x = π(τ − ½) ∈ [−π/2, π/2]`).
#[inline(always)]
fn cos_pi(tau: f64) -> f64 {
    -sin_profile(core::f64::consts::PI * (tau - 0.5))
}

/// `sin πτ` for `τ ∈ [0, 1]` (`= cos x`).
#[inline(always)]
fn sin_pi(tau: f64) -> f64 {
    cos_profile(core::f64::consts::PI * (tau - 0.5))
}

/// The C1 cosine rule for a piece: neighbours `q0 = q_k`, `q1 = q_{k+1}` (±1), phase `τ ∈ [0,1)`.
/// A piece between equal neighbours (a float) is constant: no trigonometry.
#[inline(always)]
pub(crate) fn piece(q0: f64, q1: f64, tau: f64) -> ProfileValue {
    if q0 == q1 {
        return ProfileValue { y: q0, dy: 0.0 };
    }
    ProfileValue {
        y: 0.5 * (q0 + q1) + 0.5 * (q0 - q1) * cos_pi(tau),
        dy: -0.5 * (q0 - q1) * core::f64::consts::PI * sin_pi(tau),
    }
}

/// `Y` alone of [`piece`] (same value, no slope: one polynomial instead of two).
#[inline(always)]
pub(crate) fn piece_y(q0: f64, q1: f64, tau: f64) -> f64 {
    if q0 == q1 {
        return q0;
    }
    // q1 = −q0: Y = q0 cos πτ.
    q0 * cos_pi(tau)
}

/// Only `Y(x)` of [`centreline`] (no slope): the Envelope1 top's second evaluation.
#[inline]
pub(crate) fn centreline_y(pattern: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    piece_y(q(b0), q(b1), tau)
}

/// `Y(x)`, `Y'(x)` of a yarn (docs/model.md §3.2); `x` in cell units along the yarn (`cu` for a
/// warp, `cv` for a weft), `yarn` the global yarn index (reduced modulo the tile here).
#[inline]
pub(crate) fn centreline(
    pattern: &WeavePattern,
    family: YarnFamily,
    yarn: i64,
    x: f64,
) -> ProfileValue {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    piece(q(b0), q(b1), tau)
}

/// [`centreline`] and whether `x` lies on a transition piece (`q_k ≠ q_{k+1}`, where
/// `Y'' = −π² Y`; a float has `Y'' = 0`): the Newton refinement's curvature (docs/model.md §7.3).
#[inline]
pub(crate) fn centreline_transition(
    pattern: &WeavePattern,
    family: YarnFamily,
    yarn: i64,
    x: f64,
) -> (ProfileValue, bool) {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    (piece(q(b0), q(b1), tau), b0 != b1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_range_polynomials_match_sin_and_cos() {
        let n = 100_000;
        let (mut es, mut ec) = (0f64, 0f64);
        for i in 0..=n {
            let x = core::f64::consts::FRAC_PI_2 * (2.0 * i as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos_half_range(x);
            es = es.max((s - math::f64::sin(x)).abs());
            ec = ec.max((c - math::f64::cos(x)).abs());
        }
        assert!(es < 1.2e-15 && ec < 5e-16, "sin {es:e}, cos {ec:e}");
    }
}
