//! The one place where transcendental functions come from.
//!
//! With the `std` feature the platform's maths library is used (several times faster than libm
//! for `sin`/`cos`, see `dependencies.md`); without it, `libm`. Nothing else in the crate calls
//! `f32::sin` and friends directly, so the crate builds for `no_std` targets.

#![allow(missing_docs)]

macro_rules! unary {
    ($($name:ident => $std:ident, $libm32:ident, $libm64:ident;)*) => {$(
        #[inline(always)]
        pub fn $name(x: f32) -> f32 {
            #[cfg(feature = "std")] { x.$std() }
            #[cfg(not(feature = "std"))] { libm::$libm32(x) }
        }
    )*
    /// Double-precision versions (used for yarn length and twist phases).
    pub mod f64 {
        $(
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")] { x.$std() }
            #[cfg(not(feature = "std"))] { libm::$libm64(x) }
        }
        )*
    }};
}

unary! {
    sqrt => sqrt, sqrtf, sqrt;
    sin => sin, sinf, sin;
    cos => cos, cosf, cos;
    tan => tan, tanf, tan;
    asin => asin, asinf, asin;
    acos => acos, acosf, acos;
    atan => atan, atanf, atan;
    exp => exp, expf, exp;
    ln => ln, logf, log;
    floor => floor, floorf, floor;
    ceil => ceil, ceilf, ceil;
    round => round, roundf, round;
    trunc => trunc, truncf, trunc;
}

#[inline(always)]
pub fn atan2(y: f32, x: f32) -> f32 {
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
pub fn powf(x: f32, y: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::powf(x, y)
    }
}

#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    (sin(x), cos(x))
}

/// `sqrt(max(x, 0))`: never NaN for tiny negative rounding errors.
#[inline(always)]
pub fn safe_sqrt(x: f32) -> f32 {
    sqrt(x.max(0.0))
}

/// Euclidean remainder for `f64` (result in `[0, m)` for `m > 0`).
#[inline(always)]
pub fn rem_euclid_f64(x: f64, m: f64) -> f64 {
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
pub fn rem_euclid(x: f32, m: f32) -> f32 {
    let r = x - m * floor(x / m);
    if r >= m {
        r - m
    } else if r < 0.0 {
        r + m
    } else {
        r
    }
}

pub const PI: f32 = core::f32::consts::PI;
pub const TAU: f32 = core::f32::consts::TAU;
pub const INV_PI: f32 = core::f32::consts::FRAC_1_PI;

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
