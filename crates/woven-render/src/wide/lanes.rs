//! Eight-lane values for the wide path: `f32`, `u32`, masks and 3-vectors in structure-of-arrays
//! form. Every operation is the scalar operation applied lane by lane (a loop over eight
//! elements that LLVM turns into one AVX2 instruction where the caller is compiled for AVX2, two
//! SSE ones otherwise), so lane `i` of a result has exactly the bits the scalar code computes for
//! lane `i`'s inputs: Rust never fuses a multiply and an add, and `sqrt` and `/` are exactly
//! rounded in both forms. Where scalar code has two conventions (`f32::min` against glam's
//! `a < b ? a : b`), both are here, named after the scalar code they reproduce; glam's
//! `Vec3A::normalize` divides by the length where `Vec3::normalize` multiplies by its
//! reciprocal, and only the latter ([`V3x8::normalize_vec3`]) is used by the wide path.

use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub};

use glam::{Vec3, Vec3A};

/// Number of lanes.
pub(crate) const LANES: usize = 8;

/// Eight `f32`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C, align(32))]
pub(crate) struct F8(pub [f32; LANES]);

#[cfg(test)]
/// Eight `u32`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(C, align(32))]
pub(crate) struct U8(pub [u32; LANES]);

/// Eight lane conditions (each lane all ones or all zeros, as SIMD compares produce).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(C, align(32))]
pub(crate) struct M8(pub [u32; LANES]);

/// Eight 3-vectors, one row per component.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct V3x8 {
    /// x components.
    pub x: F8,
    /// y components.
    pub y: F8,
    /// z components.
    pub z: F8,
}

macro_rules! lanewise {
    ($f:expr) => {{
        let f = $f;
        let mut r = [Default::default(); LANES];
        let mut i = 0;
        while i < LANES {
            r[i] = f(i);
            i += 1;
        }
        r
    }};
}

impl F8 {
    /// All lanes zero.
    pub const ZERO: F8 = F8([0.0; LANES]);
    /// All lanes one.
    pub const ONE: F8 = F8([1.0; LANES]);

    /// All lanes `v`.
    #[inline(always)]
    pub fn splat(v: f32) -> F8 {
        F8([v; LANES])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f32) -> F8 {
        F8(lanewise!(f))
    }

    /// `f` applied to every lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> F8 {
        F8(lanewise!(|i| f(self.0[i])))
    }

    /// `f(self, other)` lane by lane.
    #[inline(always)]
    pub fn zip(self, o: F8, f: impl Fn(f32, f32) -> f32) -> F8 {
        F8(lanewise!(|i| f(self.0[i], o.0[i])))
    }

    /// Square root of every lane.
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        self.map(f32::sqrt)
    }

    /// Absolute value of every lane.
    #[inline(always)]
    pub fn abs(self) -> F8 {
        self.map(f32::abs)
    }

    /// `f32::min` lane by lane (the NaN-ignoring minimum).
    #[inline(always)]
    pub fn min(self, o: F8) -> F8 {
        self.zip(o, f32::min)
    }

    /// `f32::max` lane by lane.
    #[inline(always)]
    pub fn max(self, o: F8) -> F8 {
        self.zip(o, f32::max)
    }

    /// `a < b ? a : b` lane by lane: glam's `min` of `Vec3` and `Vec3A` (SSE `minps`).
    #[inline(always)]
    pub fn min_ps(self, o: F8) -> F8 {
        self.zip(o, |a, b| if a < b { a } else { b })
    }

    /// `a > b ? a : b` lane by lane: glam's `max` of `Vec3` and `Vec3A` (SSE `maxps`).
    #[inline(always)]
    pub fn max_ps(self, o: F8) -> F8 {
        self.zip(o, |a, b| if a > b { a } else { b })
    }

    /// `a < b` lane by lane.
    #[inline(always)]
    pub fn lt(self, o: F8) -> M8 {
        M8::from_fn(|i| self.0[i] < o.0[i])
    }

    /// `a <= b` lane by lane.
    #[inline(always)]
    pub fn le(self, o: F8) -> M8 {
        M8::from_fn(|i| self.0[i] <= o.0[i])
    }

    /// `a > b` lane by lane.
    #[inline(always)]
    pub fn gt(self, o: F8) -> M8 {
        M8::from_fn(|i| self.0[i] > o.0[i])
    }

    /// `a >= b` lane by lane.
    #[inline(always)]
    pub fn ge(self, o: F8) -> M8 {
        M8::from_fn(|i| self.0[i] >= o.0[i])
    }

    /// `a == b` lane by lane.
    #[inline(always)]
    pub fn eq(self, o: F8) -> M8 {
        M8::from_fn(|i| self.0[i] == o.0[i])
    }
}

impl M8 {
    /// No lane set.
    pub const NONE: M8 = M8([0; LANES]);
    /// Every lane set.
    pub const ALL: M8 = M8([u32::MAX; LANES]);

    /// Lane `i` set when `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> M8 {
        M8(lanewise!(|i| if f(i) { u32::MAX } else { 0 }))
    }

    /// Lane `i` set when bit `i` of `bits` is.
    #[inline(always)]
    pub fn from_bits(bits: u8) -> M8 {
        M8::from_fn(|i| bits >> i & 1 != 0)
    }

    /// Bit `i` set when lane `i` is.
    #[inline(always)]
    pub fn bits(self) -> u8 {
        let mut b = 0u8;
        for i in 0..LANES {
            b |= ((self.0[i] >> 31) as u8) << i;
        }
        b
    }

    /// Whether lane `i` is set.
    #[inline(always)]
    pub fn get(self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// Whether any lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.bits() != 0
    }

    /// `a` where set, `b` elsewhere.
    #[inline(always)]
    pub fn select(self, a: F8, b: F8) -> F8 {
        F8(lanewise!(|i| if self.0[i] != 0 { a.0[i] } else { b.0[i] }))
    }

    /// [`M8::select`] for 3-vectors.
    #[inline(always)]
    pub fn select3(self, a: V3x8, b: V3x8) -> V3x8 {
        V3x8 {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }
}

impl BitAnd for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitand(self, o: M8) -> M8 {
        M8(lanewise!(|i| self.0[i] & o.0[i]))
    }
}

impl BitOr for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitor(self, o: M8) -> M8 {
        M8(lanewise!(|i| self.0[i] | o.0[i]))
    }
}

impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        M8(lanewise!(|i: usize| -> u32 { !self.0[i] }))
    }
}

macro_rules! f8_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8(lanewise!(|i| self.0[i] $op o.0[i]))
            }
        }
        impl $tr<f32> for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: f32) -> F8 {
                F8(lanewise!(|i| self.0[i] $op o))
            }
        }
        impl $tr<F8> for f32 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8(lanewise!(|i| self $op o.0[i]))
            }
        }
    };
}
f8_binop!(Add, add, +);
f8_binop!(Sub, sub, -);
f8_binop!(Mul, mul, *);
f8_binop!(Div, div, /);

impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        self.map(|v| -v)
    }
}

impl AddAssign for F8 {
    #[inline(always)]
    fn add_assign(&mut self, o: F8) {
        *self = *self + o;
    }
}

impl MulAssign for F8 {
    #[inline(always)]
    fn mul_assign(&mut self, o: F8) {
        *self = *self * o;
    }
}

impl V3x8 {
    /// All lanes zero.
    pub const ZERO: V3x8 = V3x8 {
        x: F8::ZERO,
        y: F8::ZERO,
        z: F8::ZERO,
    };
    /// All lanes one.
    pub const ONE: V3x8 = V3x8 {
        x: F8::ONE,
        y: F8::ONE,
        z: F8::ONE,
    };

    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: Vec3) -> V3x8 {
        V3x8 {
            x: F8::splat(v.x),
            y: F8::splat(v.y),
            z: F8::splat(v.z),
        }
    }

    #[cfg(test)]
    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> Vec3) -> V3x8 {
        let mut r = V3x8::ZERO;
        for i in 0..LANES {
            r.set(i, f(i));
        }
        r
    }

    /// Lane `i`.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Lane `i` as a `Vec3A`.
    #[inline(always)]
    pub fn get_a(&self, i: usize) -> Vec3A {
        Vec3A::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Sets lane `i`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: Vec3) {
        self.x.0[i] = v.x;
        self.y.0[i] = v.y;
        self.z.0[i] = v.z;
    }

    /// glam's `dot`: `(x·x' + y·y') + z·z'` (the order of both `Vec3` and `Vec3A`).
    #[inline(always)]
    pub fn dot(self, o: V3x8) -> F8 {
        (self.x * o.x + self.y * o.y) + self.z * o.z
    }

    /// glam's `Vec3::length`.
    #[inline(always)]
    pub fn length(self) -> F8 {
        self.dot(self).sqrt()
    }

    /// glam's `Vec3::normalize`: times `1 / length`.
    #[inline(always)]
    pub fn normalize_vec3(self) -> V3x8 {
        self * (1.0 / self.length())
    }

    /// glam's `cross`.
    #[inline(always)]
    pub fn cross(self, o: V3x8) -> V3x8 {
        V3x8 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    /// glam's `max_element` (of `Vec3` and `Vec3A`): `max_ps(max_ps(x, y), z)`.
    #[inline(always)]
    pub fn max_element(self) -> F8 {
        self.x.max_ps(self.y).max_ps(self.z)
    }
}

impl Add for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn add(self, o: V3x8) -> V3x8 {
        V3x8 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn sub(self, o: V3x8) -> V3x8 {
        V3x8 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Mul for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn mul(self, o: V3x8) -> V3x8 {
        V3x8 {
            x: self.x * o.x,
            y: self.y * o.y,
            z: self.z * o.z,
        }
    }
}

impl Mul<F8> for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn mul(self, s: F8) -> V3x8 {
        V3x8 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Mul<f32> for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn mul(self, s: f32) -> V3x8 {
        V3x8 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Div<F8> for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn div(self, s: F8) -> V3x8 {
        V3x8 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}

impl Neg for V3x8 {
    type Output = V3x8;
    #[inline(always)]
    fn neg(self) -> V3x8 {
        V3x8 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl AddAssign for V3x8 {
    #[inline(always)]
    fn add_assign(&mut self, o: V3x8) {
        *self = *self + o;
    }
}

impl MulAssign for V3x8 {
    #[inline(always)]
    fn mul_assign(&mut self, o: V3x8) {
        *self = *self * o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic spread of awkward values: signed zeros, tiny, huge, NaN, infinities.
    fn values() -> Vec<f32> {
        let mut v = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            f32::MIN_POSITIVE,
            1e-30,
            -3.5e12,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let mut s = 0x9e37_79b9u32;
        for _ in 0..200 {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            v.push(f32::from_bits(s) % 1e6);
            v.push((s as f32 / u32::MAX as f32) * 4.0 - 2.0);
        }
        v
    }

    /// Lane results equal the scalar operations' bits (NaN payloads aside: compared as NaN).
    #[test]
    fn lane_operations_match_scalar_bits() {
        let v = values();
        let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for w in v.windows(16).step_by(3) {
            let a = F8::from_fn(|i| w[i]);
            let b = F8::from_fn(|i| w[8 + i]);
            let va = V3x8 {
                x: a,
                y: b,
                z: a * b,
            };
            let vb = V3x8 {
                x: b,
                y: a - b,
                z: a,
            };
            let n3 = va.normalize_vec3();
            let cr = va.cross(vb);
            for i in 0..LANES {
                let (x, y) = (w[i], w[8 + i]);
                assert!(same((a + b).0[i], x + y));
                assert!(same((a - b).0[i], x - y));
                assert!(same((a * b).0[i], x * y));
                assert!(same((a / b).0[i], x / y));
                assert!(same(a.sqrt().0[i], x.sqrt()));
                assert!(same(a.min(b).0[i], x.min(y)));
                assert!(same(a.max(b).0[i], x.max(y)));
                assert_eq!(a.lt(b).get(i), x < y);
                assert_eq!(a.le(b).get(i), x <= y);
                assert_eq!(
                    a.lt(b).select(a, b).0[i].to_bits(),
                    if x < y { x } else { y }.to_bits()
                );
                let (sa, sb) = (va.get(i), vb.get(i));
                assert!(same(va.dot(vb).0[i], sa.dot(sb)));
                let n = sa.normalize();
                assert!(same(n3.x.0[i], n.x) && same(n3.y.0[i], n.y) && same(n3.z.0[i], n.z));
                let c = sa.cross(sb);
                assert!(same(cr.x.0[i], c.x) && same(cr.y.0[i], c.y) && same(cr.z.0[i], c.z));
                let (ma, mb) = (Vec3A::from(sa).min(Vec3A::from(sb)), va.x.min_ps(vb.x));
                assert!(same(mb.0[i], ma.x) && same(mb.0[i], sa.min(sb).x));
                let mx = va.x.max_ps(vb.x);
                assert!(same(mx.0[i], Vec3A::from(sa).max(Vec3A::from(sb)).x));
                assert!(same(mx.0[i], sa.max(sb).x));
                assert!(same(va.max_element().0[i], Vec3A::from(sa).max_element()));
                assert!(same(va.max_element().0[i], sa.max_element()));
            }
        }
    }

    #[test]
    fn masks_round_trip_bits() {
        for b in 0..=255u8 {
            let m = M8::from_bits(b);
            assert_eq!(m.bits(), b);
            assert_eq!(m.any(), b != 0);
            assert_eq!((!m).bits(), !b);
            assert_eq!((m & M8::from_bits(0x5a)).bits(), b & 0x5a);
            assert_eq!((m | M8::from_bits(0x5a)).bits(), b | 0x5a);
        }
    }
}
