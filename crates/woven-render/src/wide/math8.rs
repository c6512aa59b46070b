//! Eight-lane forms of the `woven_core::math` functions the diffuse path uses: lane `i` of each
//! returns the bits the scalar function returns for lane `i`'s argument (the same IEEE
//! operations in the same order, branches turned into selects).
//!
//! API (append only; helper W3's `conductor8.rs` may use it): [`safe_sqrt8`],
//! [`sin_cos_turns8`], [`is_finite8`].

use super::lanes::{F8, LANES, M8};

/// Lane `i` is `f(i)` for `u32` lanes (bit manipulation local to this file).
macro_rules! lanes_u32 {
    ($f:expr) => {{
        let f = $f;
        let mut r = [0u32; LANES];
        let mut i = 0;
        while i < LANES {
            r[i] = f(i);
            i += 1;
        }
        r
    }};
}

/// `woven_core::math::safe_sqrt`: `sqrt(max(x, 0))` with `f32::max` (a NaN argument gives
/// `sqrt(0) = 0`, as there).
#[inline(always)]
pub(crate) fn safe_sqrt8(x: F8) -> F8 {
    x.max(F8::ZERO).sqrt()
}

/// `woven_core::math::sin_cos_turns` lane by lane: `(sin 2πt, cos 2πt)` by the float-magic
/// quadrant reduction and the degree-9/8 Taylor polynomials of the scalar form, the quadrant
/// swap and signs applied with selects and sign-bit xors.
#[inline(always)]
pub(crate) fn sin_cos_turns8(t: F8) -> (F8, F8) {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2^23, as in the scalar form
    // The scalar form's literals, folded in f32 exactly as there.
    const S1: f32 = -1.0 / 6.0;
    const S2: f32 = 1.0 / 120.0;
    const S3: f32 = -1.0 / 5040.0;
    const S4: f32 = 1.0 / 362_880.0;
    const C1: f32 = -0.5;
    const C2: f32 = 1.0 / 24.0;
    const C3: f32 = -1.0 / 720.0;
    const C4: f32 = 1.0 / 40_320.0;
    let t4 = 4.0 * t;
    let k = t4 + MAGIC;
    let q = lanes_u32!(|i: usize| k.0[i].to_bits());
    let r = t4 - (k - MAGIC);
    let x = r * core::f32::consts::FRAC_PI_2;
    let x2 = x * x;
    let s = x * (1.0 + x2 * (S1 + x2 * (S2 + x2 * (S3 + x2 * S4))));
    let c = 1.0 + x2 * (C1 + x2 * (C2 + x2 * (C3 + x2 * C4)));
    let even = M8(lanes_u32!(|i: usize| if q[i] & 1 == 0 {
        u32::MAX
    } else {
        0
    }));
    let s1 = even.select(s, c);
    let c1 = even.select(c, s);
    let sin_sign = lanes_u32!(|i: usize| (q[i] & 2) << 30);
    let cos_sign = lanes_u32!(|i: usize| (q[i].wrapping_add(1) & 2) << 30);
    (
        F8::from_fn(|i| f32::from_bits(s1.0[i].to_bits() ^ sin_sign[i])),
        F8::from_fn(|i| f32::from_bits(c1.0[i].to_bits() ^ cos_sign[i])),
    )
}

/// `f32::is_finite` lane by lane, as `x − x == 0` (NaN for ±∞ and NaN, `+0` otherwise):
/// one subtraction and one compare per eight lanes, where LLVM turns `is_finite` itself into a
/// per-lane class test.
#[inline(always)]
#[allow(clippy::eq_op)] // `x − x` is the test
pub(crate) fn is_finite8(x: F8) -> M8 {
    (x - x).eq(F8::ZERO)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
pub(crate) mod tests {
    use super::*;
    use woven_core::sampling::sin_cos_turns;

    /// `sqrt(max(x, 0))`, the scalar form `safe_sqrt8` lane by lane must equal.
    fn safe_sqrt(x: f32) -> f32 {
        x.max(0.0).sqrt()
    }

    /// Bit equality, any NaN equal to any NaN.
    pub(crate) fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// A xorshift stream of test inputs (deterministic).
    pub(crate) struct Rng(pub u64);

    impl Rng {
        /// Next 64 bits.
        pub(crate) fn bits(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        /// Uniform in `[lo, hi)`.
        pub(crate) fn range(&mut self, lo: f32, hi: f32) -> f32 {
            let u = (self.bits() >> 40) as f32 * (1.0 / 16_777_216.0);
            lo + (hi - lo) * u
        }
        /// Uniform in `[0, 1)` with the ends (0 and 1 − ε) and a few exact values mixed in.
        pub(crate) fn unit(&mut self) -> f32 {
            match self.bits() % 16 {
                0 => 0.0,
                1 => 1.0 - f32::EPSILON / 2.0,
                2 => 0.5,
                3 => 0.25,
                _ => self.range(0.0, 1.0),
            }
        }
        /// A value from a spread of awkward ones, else uniform in `[-r, r)`.
        pub(crate) fn awkward(&mut self, r: f32) -> f32 {
            const A: [f32; 12] = [
                0.0,
                -0.0,
                1.0,
                -1.0,
                0.5,
                -0.5,
                f32::MIN_POSITIVE,
                1e-30,
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                1e-8,
            ];
            let k = self.bits() % 24;
            if (k as usize) < A.len() {
                A[k as usize]
            } else {
                self.range(-r, r)
            }
        }
    }

    fn check(a: [f32; LANES]) {
        let x = F8(a);
        let (s, c) = sin_cos_turns8(x);
        let r = safe_sqrt8(x);
        let fin = is_finite8(x);
        for i in 0..LANES {
            assert_eq!(fin.get(i), a[i].is_finite(), "is_finite({})", a[i]);
            let (ss, cs) = sin_cos_turns(a[i]);
            assert!(
                same(s.0[i], ss) && same(c.0[i], cs),
                "sin_cos_turns({})",
                a[i]
            );
            assert!(same(r.0[i], safe_sqrt(a[i])), "safe_sqrt({})", a[i]);
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(a: [f32; LANES]) {
        check(a)
    }

    /// 16,384 arguments per form (plain and AVX2), incl. quadrant borders, ±0, NaN, ∞ and
    /// arguments beyond one turn.
    #[test]
    fn math8_matches_scalar_bits() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let avx2 = is_x86_feature_detected!("avx2");
        for n in 0..2048 {
            let a: [f32; LANES] = core::array::from_fn(|i| match (n + i) % 4 {
                0 => rng.awkward(3.0),
                1 => (rng.bits() % 64) as f32 * 0.125 - 4.0,
                2 => rng.range(-1.0, 1.0),
                _ => rng.range(-1000.0, 1000.0),
            });
            check(a);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(a) };
            }
        }
    }
}
