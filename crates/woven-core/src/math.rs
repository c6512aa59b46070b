//! The one place where transcendental functions come from.
//!
//! Two kinds: the platform's maths library with the `std` feature (several times faster than
//! libm for `sin`/`cos`) and `libm` without it — nothing else in the crate calls `f32::sin` and
//! friends directly, so the crate builds for `no_std` targets; and short branch-free
//! polynomials for per-sample code (angles in turns, `ln` on `[1, 2]`, `exp`, two or four
//! arguments in SSE lanes), each with its accuracy stated and tested beside its user.

#![allow(missing_docs)]

/// `f32` functions from the platform (`std`) or libm: `name => std method, libm function`.
macro_rules! unary32 {
    ($($(#[$m:meta])* $name:ident => $std:ident, $libm:ident;)*) => {$(
        $(#[$m])*
        #[inline(always)]
        pub(crate) fn $name(x: f32) -> f32 {
            #[cfg(feature = "std")] { x.$std() }
            #[cfg(not(feature = "std"))] { libm::$libm(x) }
        }
    )*};
}

/// The same for `f64`.
macro_rules! unary64 {
    ($($(#[$m:meta])* $name:ident => $std:ident, $libm:ident;)*) => {$(
        $(#[$m])*
        #[inline(always)]
        pub(crate) fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")] { x.$std() }
            #[cfg(not(feature = "std"))] { libm::$libm(x) }
        }
    )*};
}

unary32! {
    sqrt => sqrt, sqrtf;
    sin => sin, sinf;
    cos => cos, cosf;
    asin => asin, asinf;
    exp => exp, expf;
    #[cfg(test)]
    ln => ln, logf;
    floor => floor, floorf;
    round => round, roundf;
}

/// Double-precision versions (used for yarn length and twist phases).
pub(crate) mod f64 {
    unary64! {
        sqrt => sqrt, sqrt;
        sin => sin, sin;
        cos => cos, cos;
        acos => acos, acos;
        floor => floor, floor;
    }

    /// IEEE remainder with the sign of `x` (`fmod`; exact).
    #[inline(always)]
    pub(crate) fn fmod(x: f64, m: f64) -> f64 {
        #[cfg(feature = "std")]
        {
            x % m
        }
        #[cfg(not(feature = "std"))]
        {
            libm::fmod(x, m)
        }
    }
}

#[inline(always)]
pub(crate) fn atan2(y: f32, x: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2f(y, x)
    }
}

#[inline(always)]
pub(crate) fn powf(x: f32, y: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::powf(x, y)
    }
}

/// `sqrt(max(x, 0))`: never NaN for tiny negative rounding errors.
#[inline(always)]
pub(crate) fn safe_sqrt(x: f32) -> f32 {
    sqrt(x.max(0.0))
}

#[cfg(test)]
/// Euclidean remainder for `f64` (result in `[0, m)` for `m > 0`).
#[inline(always)]
pub(crate) fn rem_euclid_f64(x: f64, m: f64) -> f64 {
    let r = x - m * f64::floor(x / m);
    if r >= m {
        r - m
    } else if r < 0.0 {
        r + m
    } else {
        r
    }
}

/// Euclidean remainder for `f32` (result in `[0, m)` for `m > 0`).
#[inline(always)]
pub(crate) fn rem_euclid(x: f32, m: f32) -> f32 {
    let r = x - m * floor(x / m);
    if r >= m {
        r - m
    } else if r < 0.0 {
        r + m
    } else {
        r
    }
}

pub(crate) const PI: f32 = core::f32::consts::PI;
pub(crate) const TAU: f32 = core::f32::consts::TAU;
pub(crate) const INV_PI: f32 = core::f32::consts::FRAC_1_PI;

// Branch-free polynomial trigonometry in *turns* (1 turn = 2π), for per-sample code whose angles
// are texture coordinates or twist phases (accuracy tested in `fibre/tests/lookup.rs`).

/// `x − round(x)` for `f64`, in `[−1/2, 1/2]`: a phase in turns reduced to one turn, by the
/// float-magic rounding (exact for `|x| < 2^51`; beyond, where `x` has no fractional bits left,
/// the result is still in `[−1/2, 1/2]`).
#[inline(always)]
pub(crate) fn rem_turn_f64(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    let r = x - ((x + MAGIC) - MAGIC);
    if r.abs() <= 0.5 { r } else { 0.0 }
}

/// `(sin 2πt, cos 2πt)` for `|t| < 2^20` turns, branch free: the quadrant comes from rounding `4t`
/// by the float-magic trick, the remainder (`|x| ≤ π/4`) goes through degree-9/8 Taylor
/// polynomials (truncation error < 3e-8). Absolute error ≲ 2e-7 for `|t| ≤ 1`.
#[inline(always)]
pub fn sin_cos_turns(t: f32) -> (f32, f32) {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2^23: adding it rounds to an integer
    let k = 4.0 * t + MAGIC;
    let q = k.to_bits();
    let r = 4.0 * t - (k - MAGIC); // in [−0.5, 0.5] quarter turns, exact
    let x = r * core::f32::consts::FRAC_PI_2;
    let x2 = x * x;
    let s = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0))));
    // sin(x + qπ/2): q = 0 (s, c), 1 (c, −s), 2 (−s, −c), 3 (−c, s).
    let (s1, c1) = if q & 1 == 0 { (s, c) } else { (c, s) };
    let sin_sign = (q & 2) << 30;
    let cos_sign = (q.wrapping_add(1) & 2) << 30;
    (
        f32::from_bits(s1.to_bits() ^ sin_sign),
        f32::from_bits(c1.to_bits() ^ cos_sign),
    )
}

#[cfg(test)]
/// `atan2(y, x) / 2π` in `[−1/2, 1/2]` turns, branch free: octant reduction, then
/// `atan z = π/4 + atan((z − 1)/(z + 1))` above `tan(π/8)` so that the odd Taylor series runs on
/// `|z| ≤ 0.415` (truncation error < 2e-8 rad). `atan2_turns(0, 0) = 0`.
#[inline(always)]
pub(crate) fn atan2_turns(y: f32, x: f32) -> f32 {
    const TAN_PI_8: f32 = 0.414_213_57;
    let (ax, ay) = (x.abs(), y.abs());
    let (mn, mx) = (ax.min(ay), ax.max(ay));
    let big = mn > TAN_PI_8 * mx;
    let num = if big { mn - mx } else { mn };
    let den = if big { mn + mx } else { mx };
    let z = num / den.max(f32::MIN_POSITIVE);
    let z2 = z * z;
    let p = z
        * (1.0
            + z2 * (-1.0 / 3.0
                + z2 * (1.0 / 5.0
                    + z2 * (-1.0 / 7.0
                        + z2 * (1.0 / 9.0
                            + z2 * (-1.0 / 11.0 + z2 * (1.0 / 13.0 + z2 * (-1.0 / 15.0))))))));
    let mut a = p * (0.5 * core::f32::consts::FRAC_1_PI) + if big { 0.125 } else { 0.0 };
    if ay > ax {
        a = 0.25 - a;
    }
    if x < 0.0 {
        a = 0.5 - a;
    }
    if y < 0.0 { -a } else { a }
}

// Short polynomials for per-sample shading code.

#[cfg(test)]
/// `ln x` for `x ∈ [1, 2]` (the double-layer path factor `ln(2 − |s|)`, docs/model.md §6), without a
/// libm call: `ln x = 2 atanh z`, `z = (x − 1)/(x + 1) ∈ [0, 1/3]`, odd series to `z¹³`
/// (truncation error < 1e-8). Absolute error ≲ 2e-7 over `[1, 2]` (measured 1.3e-7, tested in
/// `woven/tests/material.rs`); arguments outside `[1, 2]` are clamped into it.
#[inline(always)]
pub(crate) fn ln_1_2(x: f32) -> f32 {
    let x = x.clamp(1.0, 2.0);
    let z = (x - 1.0) / (x + 1.0);
    let z2 = z * z;
    let p = 1.0
        + z2 * (1.0 / 3.0
            + z2 * (1.0 / 5.0
                + z2 * (1.0 / 7.0 + z2 * (1.0 / 9.0 + z2 * (1.0 / 11.0 + z2 * (1.0 / 13.0))))));
    2.0 * z * p
}

/// [`sin_cos_turns`] of two arguments at once: the quadrant reduction per argument as there,
/// the four polynomials (`sin`, `cos` of each) evaluated in the four lanes of one `Vec4`
/// (Horner, the same IEEE operations in the same order per lane as the scalar form), so each
/// pair is bit-identical to [`sin_cos_turns`] (tested in `fibre/tests/lookup.rs`). Used by the
/// fibre lookup for its two length phases (docs/model.md §4.4).
#[inline(always)]
pub(crate) fn sin_cos_turns2(t0: f32, t1: f32) -> ((f32, f32), (f32, f32)) {
    use glam::Vec4;
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2^23: adding it rounds to an integer
    let (k0, k1) = (4.0 * t0 + MAGIC, 4.0 * t1 + MAGIC);
    let (q0, q1) = (k0.to_bits(), k1.to_bits());
    let r0 = (4.0 * t0 - (k0 - MAGIC)) * core::f32::consts::FRAC_PI_2;
    let r1 = (4.0 * t1 - (k1 - MAGIC)) * core::f32::consts::FRAC_PI_2;
    // Lanes: (sin x0, cos x0, sin x1, cos x1).
    let x = Vec4::new(r0, r0, r1, r1);
    let x2 = x * x;
    let c4 = Vec4::new(
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
    );
    let c3 = Vec4::new(-1.0 / 5040.0, -1.0 / 720.0, -1.0 / 5040.0, -1.0 / 720.0);
    let c2 = Vec4::new(1.0 / 120.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 24.0);
    let c1 = Vec4::new(-1.0 / 6.0, -0.5, -1.0 / 6.0, -0.5);
    let h = c1 + x2 * (c2 + x2 * (c3 + x2 * c4));
    let h = (Vec4::ONE + x2 * h) * Vec4::new(r0, 1.0, r1, 1.0);
    let fix = |q: u32, s: f32, c: f32| {
        let (s1, c1) = if q & 1 == 0 { (s, c) } else { (c, s) };
        let sin_sign = (q & 2) << 30;
        let cos_sign = (q.wrapping_add(1) & 2) << 30;
        (
            f32::from_bits(s1.to_bits() ^ sin_sign),
            f32::from_bits(c1.to_bits() ^ cos_sign),
        )
    };
    (fix(q0, h.x, h.y), fix(q1, h.z, h.w))
}

/// [`atan2_turns`] with plain comparisons in place of the NaN-aware `f32::min`/`max` (one
/// `minss`/`maxss` each instead of a NaN fix-up sequence): the same value bit for bit whenever
/// neither argument is NaN (tested in `fibre/tests/lookup.rs`); a NaN argument gives an
/// unspecified value (no panic). Used by the fibre lookup (docs/model.md §4.4).
#[inline(always)]
pub(crate) fn atan2_turns_finite(y: f32, x: f32) -> f32 {
    const TAN_PI_8: f32 = 0.414_213_57;
    let (ax, ay) = (x.abs(), y.abs());
    let (mn, mx) = if ax < ay { (ax, ay) } else { (ay, ax) };
    let big = mn > TAN_PI_8 * mx;
    let num = if big { mn - mx } else { mn };
    let den = if big { mn + mx } else { mx };
    let den = if den > f32::MIN_POSITIVE {
        den
    } else {
        f32::MIN_POSITIVE
    };
    let z = num / den;
    let z2 = z * z;
    let p = z
        * (1.0
            + z2 * (-1.0 / 3.0
                + z2 * (1.0 / 5.0
                    + z2 * (-1.0 / 7.0
                        + z2 * (1.0 / 9.0
                            + z2 * (-1.0 / 11.0 + z2 * (1.0 / 13.0 + z2 * (-1.0 / 15.0))))))));
    let mut a = p * (0.5 * core::f32::consts::FRAC_1_PI) + if big { 0.125 } else { 0.0 };
    if ay > ax {
        a = 0.25 - a;
    }
    if x < 0.0 {
        a = 0.5 - a;
    }
    if y < 0.0 { -a } else { a }
}

/// `(e^{x0}, e^{x1})` for `x ∈ [−87, 88]` (arguments outside are clamped into it), without a
/// libm call: Cody–Waite reduction `x = k ln 2 + r`, `|r| ≤ ln 2 / 2`, degree-7 Taylor series of
/// `e^r` (truncation error < 1e-8) in two SSE lanes, `2^k` built from the exponent bits.
/// Relative error ≲ 3e-7 (measured and tested in `woven/tests/fibre_detail.rs`). Used for the two
/// attenuations `τ_S`, `τ_B` of a yarn point (docs/model.md §6).
#[inline(always)]
pub(crate) fn exp_pair(x0: f32, x1: f32) -> (f32, f32) {
    use glam::Vec4;
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2^23: adding it rounds to an integer
    const LN2_HI: f32 = 0.693_145_75; // 0x3F31_7200: k · LN2_HI is exact for |k| < 2^8
    const LN2_LO: f32 = 1.428_606_8e-6;
    let cl = |x: f32| {
        let x = if x > -87.0 { x } else { -87.0 };
        if x < 88.0 { x } else { 88.0 }
    };
    let x = Vec4::new(cl(x0), cl(x1), 0.0, 0.0);
    let t = x * core::f32::consts::LOG2_E + Vec4::splat(MAGIC);
    let k = t - Vec4::splat(MAGIC);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let p = Vec4::splat(1.0 / 5040.0);
    let p = p * r + Vec4::splat(1.0 / 720.0);
    let p = p * r + Vec4::splat(1.0 / 120.0);
    let p = p * r + Vec4::splat(1.0 / 24.0);
    let p = p * r + Vec4::splat(1.0 / 6.0);
    let p = p * r + Vec4::splat(0.5);
    let p = p * r + Vec4::ONE;
    let p = p * r + Vec4::ONE;
    // `t`'s low mantissa bits hold k in two's complement; (k + 127) << 23 is the float 2^k.
    let scale = |t: f32| f32::from_bits(t.to_bits().wrapping_add(127) << 23);
    (p.x * scale(t.x), p.y * scale(t.y))
}

/// [`ln_1_2`] of two arguments in two SSE lanes: the same IEEE operations in the same order per
/// lane, so each value is bit-identical to [`ln_1_2`] for every non-NaN argument (tested in
/// `woven/tests/fibre_detail.rs`). The two layers' path factors of a yarn point (docs/model.md §6).
#[inline(always)]
pub(crate) fn ln_1_2_pair(x0: f32, x1: f32) -> (f32, f32) {
    use glam::Vec4;
    let x = Vec4::new(x0, x1, 1.0, 1.0)
        .max(Vec4::ONE)
        .min(Vec4::splat(2.0));
    let z = (x - Vec4::ONE) / (x + Vec4::ONE);
    let z2 = z * z;
    let p = Vec4::splat(1.0 / 11.0) + z2 * (1.0 / 13.0);
    let p = Vec4::splat(1.0 / 9.0) + z2 * p;
    let p = Vec4::splat(1.0 / 7.0) + z2 * p;
    let p = Vec4::splat(1.0 / 5.0) + z2 * p;
    let p = Vec4::splat(1.0 / 3.0) + z2 * p;
    let p = Vec4::ONE + z2 * p;
    let v = 2.0 * z * p;
    (v.x, v.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rem_euclid_is_in_range() {
        for &(x, m) in &[(-0.0f32, 1.0f32), (-1e-9, 1.0), (7.5, 2.0), (-7.5, 2.0)] {
            let r = rem_euclid(x, m);
            assert!((0.0..m).contains(&r), "{x} mod {m} = {r}");
        }
        let r = rem_euclid_f64(-1e-18, core::f64::consts::TAU);
        assert!((0.0..core::f64::consts::TAU).contains(&r));
    }
    #[test]
    fn functions_match_known_values() {
        assert!((sin(PI / 2.0) - 1.0).abs() < 1e-6);
        assert!((atan2(1.0, 1.0) - PI / 4.0).abs() < 1e-6);
        assert!((f64::exp(1.0) - core::f64::consts::E).abs() < 1e-12);
        assert_eq!(safe_sqrt(-1e-9), 0.0);
    }
}
