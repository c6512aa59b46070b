//! An exact, associative sum of `f32` samples: a 320-bit two's-complement fixed-point number
//! in units of 2⁻¹⁴⁹ (the smallest `f32` subnormal).
//!
//! Every finite `f32` is an integer multiple of 2⁻¹⁴⁹ below 2²⁷⁷ in magnitude, so adding it is
//! exact; 2³² samples of the largest `f32` stay below 2³⁰⁹, inside the 319 value bits. The sum
//! of any set of samples is therefore the same number whatever the order and grouping: a pixel
//! rendered in one go, in passes, or in sample ranges on different machines and merged gives
//! the same bits. Resolving rounds the exact sum once to `f64` (round to nearest, ties to even).

/// Limbs of the fixed-point number (little-endian `u64`s).
pub const LIMBS: usize = 5;

/// The exact sum of `f32` values (see the module docs). 40 bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ExactSum {
    /// Little-endian limbs of the two's-complement integer `sum · 2¹⁴⁹`.
    pub limbs: [u64; LIMBS],
}

impl ExactSum {
    /// Zero.
    pub const ZERO: ExactSum = ExactSum { limbs: [0; LIMBS] };

    /// Adds `v` exactly; non-finite values must be filtered by the caller (they add an
    /// unspecified finite amount, never panic).
    #[inline]
    pub fn add_f32(&mut self, v: f32) {
        let bits = v.to_bits();
        let biased = (bits >> 23) & 0xff;
        let frac = bits & 0x7f_ffff;
        // Value = m · 2^(p − 149) with m < 2²⁴ and p in 0..=253 (254 for non-finite input).
        let (m, p) = if biased == 0 {
            (frac, 0)
        } else {
            (frac | 0x80_0000, biased - 1)
        };
        if m == 0 {
            return;
        }
        let limb = (p / 64) as usize;
        let wide = (m as u128) << (p % 64);
        let (lo, hi) = (wide as u64, (wide >> 64) as u64);
        if bits >> 31 == 0 {
            self.add_at(limb, lo, hi);
        } else {
            self.sub_at(limb, lo, hi);
        }
    }

    /// Adds the two-limb value `(lo, hi)` at limb `i` (`i ≤ 3`), carrying upwards.
    #[inline]
    fn add_at(&mut self, i: usize, lo: u64, hi: u64) {
        let l = &mut self.limbs;
        let (a, c0) = l[i].overflowing_add(lo);
        l[i] = a;
        let (b, c1) = l[i + 1].overflowing_add(hi);
        let (b, c2) = b.overflowing_add(c0 as u64);
        l[i + 1] = b;
        let mut carry = c1 | c2;
        for x in l.iter_mut().skip(i + 2) {
            if !carry {
                break;
            }
            let (y, c) = x.overflowing_add(1);
            *x = y;
            carry = c;
        }
    }

    /// Subtracts the two-limb value `(lo, hi)` at limb `i` (`i ≤ 3`), borrowing upwards.
    #[inline]
    fn sub_at(&mut self, i: usize, lo: u64, hi: u64) {
        let l = &mut self.limbs;
        let (a, b0) = l[i].overflowing_sub(lo);
        l[i] = a;
        let (b, b1) = l[i + 1].overflowing_sub(hi);
        let (b, b2) = b.overflowing_sub(b0 as u64);
        l[i + 1] = b;
        let mut borrow = b1 | b2;
        for x in l.iter_mut().skip(i + 2) {
            if !borrow {
                break;
            }
            let (y, c) = x.overflowing_sub(1);
            *x = y;
            borrow = c;
        }
    }

    /// Adds another exact sum (exact: the result does not depend on grouping).
    #[inline]
    pub fn add(&mut self, o: &ExactSum) {
        let mut carry = false;
        for (a, b) in self.limbs.iter_mut().zip(o.limbs) {
            let (s, c1) = a.overflowing_add(b);
            let (s, c2) = s.overflowing_add(carry as u64);
            *a = s;
            carry = c1 | c2;
        }
    }

    /// The sum rounded once to the nearest `f64` (ties to even).
    pub fn to_f64(&self) -> f64 {
        let negative = self.limbs[LIMBS - 1] >> 63 == 1;
        let mut mag = self.limbs;
        if negative {
            // Two's-complement negation.
            let mut carry = true;
            for x in mag.iter_mut() {
                let (y, c) = (!*x).overflowing_add(carry as u64);
                *x = y;
                carry = c;
            }
        }
        let Some(top) = (0..LIMBS).rev().find(|&i| mag[i] != 0) else {
            return 0.0;
        };
        // The 128 bits below and including the highest set bit, the rest folded into a sticky
        // bit: rounding that 128-bit integer to 53 bits rounds the whole number correctly.
        let lz = mag[top].leading_zeros();
        let bit_len = top as u32 * 64 + 64 - lz;
        let (window, shift) = if bit_len <= 128 {
            let w = (mag[1] as u128) << 64 | mag[0] as u128;
            (w, 0i32)
        } else {
            let shift = bit_len - 128;
            let (limb, off) = ((shift / 64) as usize, shift % 64);
            let get = |i: usize| if i < LIMBS { mag[i] as u128 } else { 0 };
            let w = if off == 0 {
                get(limb + 1) << 64 | get(limb)
            } else {
                (get(limb + 2) << (128 - off)) | (get(limb + 1) << (64 - off)) | (get(limb) >> off)
            };
            let below_limbs = mag[..limb].iter().any(|&x| x != 0);
            let below_bits = off != 0 && mag[limb] & ((1u64 << off) - 1) != 0;
            (w | (below_limbs || below_bits) as u128, shift as i32)
        };
        // `window as f64` rounds correctly (128 > 53 + 2 bits with the sticky bit at the
        // bottom); the power-of-two scaling is exact (the result stays in f64's normal range).
        let v = window as f64 * pow2(shift - 149);
        if negative { -v } else { v }
    }
}

/// 2^e for e in -1022..=1023 (exact).
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(vals: &[f32]) -> ExactSum {
        let mut s = ExactSum::ZERO;
        for &v in vals {
            s.add_f32(v);
        }
        s
    }

    #[test]
    fn single_values_round_trip() {
        for v in [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.1,
            -3.75e-3,
            f32::MAX,
            -f32::MAX,
            f32::MIN_POSITIVE,
            1e-45,
            -1e-45,
            123_456.79,
        ] {
            assert_eq!(sum(&[v]).to_f64(), v as f64, "{v}");
        }
    }

    #[test]
    fn sums_are_exact_and_independent_of_order_and_grouping() {
        // 1 + 2⁻⁶⁰ − 1 is lost in f64 but not here.
        let s = sum(&[1.0, 2f32.powi(-60), -1.0]);
        assert_eq!(s.to_f64(), 2f64.powi(-60));
        // Pseudo-random values over a wide exponent range, summed in two orders and in
        // three groups merged, agree bit for bit, and agree with an f64 sum where that is
        // exact (all values multiples of 2⁻³⁰ below 2²⁰).
        let mut x = 0x9e37_79b9u32;
        let mut vals = Vec::new();
        for _ in 0..3000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let v = f32::from_bits(x);
            if v.is_finite() {
                vals.push(v);
            }
        }
        let a = sum(&vals);
        let mut rev = vals.clone();
        rev.reverse();
        assert_eq!(a, sum(&rev));
        let (p, q) = vals.split_at(700);
        let (q, r) = q.split_at(1100);
        let mut m = sum(r);
        m.add(&sum(p));
        m.add(&sum(q));
        assert_eq!(a, m);
        let small: Vec<f32> = (0..5000)
            .map(|i| ((i * 7919 % 10007) as f32 - 5000.0) * 2f32.powi(-14))
            .collect();
        let f: f64 = small.iter().map(|&v| v as f64).sum();
        assert_eq!(sum(&small).to_f64(), f);
    }

    #[test]
    fn rounding_to_f64_is_to_nearest_even() {
        // 2⁵³ + 1 is a tie between 2⁵³ and 2⁵³ + 2: rounds to even (2⁵³); + 2⁻²⁰ breaks it.
        let big = 2f32.powi(53);
        let s = sum(&[big, 1.0]);
        assert_eq!(s.to_f64(), 2f64.powi(53));
        let s = sum(&[big, 1.0, 2f32.powi(-20)]);
        assert_eq!(s.to_f64(), 2f64.powi(53) + 2.0);
        let s = sum(&[big, 3.0]);
        assert_eq!(s.to_f64(), 2f64.powi(53) + 4.0);
        // Many maximal values do not overflow.
        let mut s = ExactSum::ZERO;
        for _ in 0..1000 {
            s.add_f32(f32::MAX);
        }
        assert_eq!(s.to_f64(), f32::MAX as f64 * 1000.0);
        let mut n = ExactSum::ZERO;
        for _ in 0..1000 {
            n.add_f32(-f32::MAX);
        }
        assert_eq!(n.to_f64(), -(f32::MAX as f64) * 1000.0);
        n.add(&s);
        assert_eq!(n, ExactSum::ZERO);
    }
}
