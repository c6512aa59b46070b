//! Eight [`Sampler`] streams side by side: lane `i` draws exactly the numbers the scalar
//! stream `i` would draw, in the same order. The streams are counter-based and 32-bit
//! (`sampler.rs`), so each operation is the scalar one on every lane's key and counter as
//! native 256-bit integer instructions, and a masked draw or skip is a masked counter
//! increment.

use crate::sampler::{Sampler, draw, unit};

#[cfg(test)]
use super::lanes::U8;
use super::lanes::{F8, LANES, M8};

/// Eight sample streams in structure-of-arrays form; lane `i` is the scalar stream with key
/// `(k0[i], k1[i])` at counter `ctr[i]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(32))]
pub(crate) struct Sampler8 {
    /// First key halves.
    pub k0: [u32; LANES],
    /// Second key halves.
    pub k1: [u32; LANES],
    /// Counters.
    pub ctr: [u32; LANES],
}

impl Sampler8 {
    #[cfg(test)]
    /// Lane `i` is stream `s[i]`.
    #[inline(always)]
    pub fn from_lanes(s: [Sampler; LANES]) -> Sampler8 {
        Sampler8 {
            k0: core::array::from_fn(|i| s[i].k0),
            k1: core::array::from_fn(|i| s[i].k1),
            ctr: core::array::from_fn(|i| s[i].ctr),
        }
    }

    #[cfg(test)]
    /// Lane `i` is `Sampler::new(seed, x[i], y[i], index[i])`.
    #[inline(always)]
    pub fn new8(seed: u64, x: &[u32; LANES], y: &[u32; LANES], index: &[u32; LANES]) -> Sampler8 {
        Sampler8::from_lanes(core::array::from_fn(|i| {
            Sampler::new(seed, x[i], y[i], index[i])
        }))
    }

    #[cfg(test)]
    /// Takes `other`'s streams in the lanes of `m` (lanes starting new samples).
    #[inline(always)]
    pub fn set_where(&mut self, m: M8, other: &Sampler8) {
        for i in 0..LANES {
            if m.get(i) {
                self.set_lane(i, other.lane(i));
            }
        }
    }

    /// Lane `i`'s stream, where it is now.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Sampler {
        Sampler {
            k0: self.k0[i],
            k1: self.k1[i],
            ctr: self.ctr[i],
        }
    }

    #[cfg(test)]
    /// The eight streams, where they are now (the inverse of [`Sampler8::from_lanes`]).
    #[inline(always)]
    pub fn to_lanes(self) -> [Sampler; LANES] {
        core::array::from_fn(|i| self.lane(i))
    }

    /// Replaces lane `i`'s stream (a lane starting a new sample, or one that drew numbers on
    /// its own).
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, s: Sampler) {
        (self.k0[i], self.k1[i], self.ctr[i]) = (s.k0, s.k1, s.ctr);
    }

    /// The next numbers of every lane, the counters not moved.
    #[inline(always)]
    fn peek_u32(&self) -> [u32; LANES] {
        core::array::from_fn(|i| draw(self.k0[i], self.k1[i], self.ctr[i]))
    }

    #[cfg(test)]
    /// [`Sampler::next_u32`] on every lane.
    #[inline(always)]
    pub fn next_u32(&mut self) -> U8 {
        let r = self.peek_u32();
        self.skip::<1>();
        U8(r)
    }

    #[cfg(test)]
    /// [`Sampler::next_1d`] on every lane.
    #[inline(always)]
    pub fn next_1d(&mut self) -> F8 {
        let r = self.peek_u32();
        self.skip::<1>();
        F8(r.map(unit))
    }

    #[cfg(test)]
    /// [`Sampler::next_2d`] on every lane, as `(x, y)`.
    #[inline(always)]
    pub fn next_2d(&mut self) -> (F8, F8) {
        let a = self.next_1d();
        (a, self.next_1d())
    }

    #[cfg(test)]
    /// [`Sampler::skip`] on every lane.
    #[inline(always)]
    pub fn skip<const N: u32>(&mut self) {
        for c in &mut self.ctr {
            *c = c.wrapping_add(N);
        }
    }

    /// [`Sampler8::next_1d`] on the lanes of `m` only: the other lanes' streams stay where
    /// they are (their results are unspecified).
    #[inline(always)]
    pub fn next_1d_where(&mut self, m: M8) -> F8 {
        let r = self.peek_u32();
        self.skip_where::<1>(m);
        F8(r.map(unit))
    }

    /// [`Sampler8::next_2d`] on the lanes of `m` only (see [`Sampler8::next_1d_where`]).
    #[inline(always)]
    pub fn next_2d_where(&mut self, m: M8) -> (F8, F8) {
        let a = self.next_1d_where(m);
        (a, self.next_1d_where(m))
    }

    /// [`Sampler8::skip`] on the lanes of `m` only.
    #[inline(always)]
    pub fn skip_where<const N: u32>(&mut self, m: M8) {
        for (c, &m) in self.ctr.iter_mut().zip(&m.0) {
            *c = c.wrapping_add(N & m);
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::math8::tests::{Rng, same};
    use super::*;

    fn streams(rng: &mut Rng) -> [Sampler; LANES] {
        core::array::from_fn(|i| match rng.bits() % 4 {
            0 => {
                let b = rng.bits();
                Sampler {
                    k0: b as u32,
                    k1: (b >> 32) as u32,
                    ctr: rng.bits() as u32,
                }
            }
            // Extreme keys, and counters about to wrap.
            1 => Sampler {
                k0: [0, u32::MAX, 1 << 31, 1][i % 4],
                k1: [u32::MAX, 0, 1, 1 << 31][i % 4],
                ctr: [u32::MAX - 2, u32::MAX, 0, 1 << 31][i % 4],
            },
            _ => Sampler::new(
                rng.bits(),
                (rng.bits() % 4096) as u32,
                (rng.bits() % 4096) as u32,
                (rng.bits() % 256) as u32,
            ),
        })
    }

    /// Draws a fixed sequence of every operation from the scalar streams and the eight-lane
    /// one; every number and the final states agree bit for bit.
    fn check(s: [Sampler; LANES], m: M8) {
        let mut w = Sampler8::from_lanes(s);
        let mut sc = s;
        let same8 = |a: F8, b: &[f32; LANES]| (0..LANES).all(|i| same(a.0[i], b[i]));
        for round in 0..4 {
            let a = w.next_1d();
            let b: [f32; LANES] = core::array::from_fn(|i| sc[i].next_1d());
            assert!(same8(a, &b), "next_1d round {round}");
            let (x, y) = w.next_2d();
            let v: [glam::Vec2; LANES] = core::array::from_fn(|i| sc[i].next_2d());
            assert!(same8(x, &v.map(|v| v.x)) && same8(y, &v.map(|v| v.y)));
            let u = w.next_u32();
            assert_eq!(u.0, core::array::from_fn(|i| sc[i].next_u32()));
            w.skip::<1>();
            w.skip::<2>();
            w.skip::<3>();
            for s in &mut sc {
                s.skip::<1>();
                s.skip::<2>();
                s.skip::<3>();
            }
            // Masked: only the lanes of `m` move.
            let a = w.next_1d_where(m);
            let (x, y) = w.next_2d_where(m);
            w.skip_where::<2>(m);
            for i in 0..LANES {
                if m.get(i) {
                    assert!(same(a.0[i], sc[i].next_1d()));
                    let v = sc[i].next_2d();
                    assert!(same(x.0[i], v.x) && same(y.0[i], v.y));
                    sc[i].skip::<2>();
                }
            }
            for i in 0..LANES {
                assert_eq!(w.lane(i), sc[i], "lane {i} state");
            }
        }
        let mut w2 = w;
        w2.set_lane(3, s[0]);
        assert_eq!(w2.lane(3), s[0]);
        // Fresh streams in the lanes of `m`: the scalar hashes, the other lanes untouched.
        let (x, y, idx) = (
            core::array::from_fn(|i| (w.k0[i] >> 7) % 4096),
            core::array::from_fn(|i| w.k1[i] >> 3),
            core::array::from_fn(|i| (w.ctr[i] ^ w.k0[i]) % 512),
        );
        let seed = ((w.k0[5] as u64) << 32 | w.k1[2] as u64) ^ 0x5555;
        let fresh = Sampler8::new8(seed, &x, &y, &idx);
        let mut w3 = w2;
        w3.set_where(m, &fresh);
        for i in 0..LANES {
            assert_eq!(fresh.lane(i), Sampler::new(seed, x[i], y[i], idx[i]));
            let want = if m.get(i) { fresh.lane(i) } else { w2.lane(i) };
            assert_eq!(w3.lane(i), want, "set_where lane {i}");
        }
        let back = w2.to_lanes();
        assert_eq!(Sampler8::from_lanes(back), w2);
        assert!((0..LANES).all(|i| back[i] == w2.lane(i)));
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(s: [Sampler; LANES], m: M8) {
        check(s, m)
    }

    /// 2,048 sets of eight streams (random keys and counters, extreme keys with counters
    /// about to wrap, and hashed pixel streams), 32 numbers each plus skips and masked draws, plain and AVX2.
    #[test]
    fn sampler8_matches_scalar_streams() {
        let mut rng = Rng(0x5eed_0123_4567_89ab);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let s = streams(&mut rng);
            let m = M8::from_bits(rng.bits() as u8);
            check(s, m);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(s, m) };
            }
        }
    }
}
