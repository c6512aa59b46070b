//! Eight [`Sampler`] streams side by side: lane `i` draws exactly the numbers the scalar
//! stream `i` would draw, in the same order. Each operation is the scalar operation on every
//! lane's state (the PCG32 step is a 64-bit multiply-add, which AVX2 has no single instruction
//! for; LLVM emulates it from 32-bit multiplies), so the lanes cannot drift from the scalar
//! streams.

use crate::sampler::Sampler;

#[cfg(test)]
use super::lanes::U8;
use super::lanes::{F8, LANES, M8};

/// Eight sample streams; lane `i` is `Sampler::from_state(state[i])`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(32))]
pub(crate) struct Sampler8 {
    /// The eight PCG32 states.
    pub state: [u64; LANES],
}

impl Sampler8 {
    /// Lane `i` is stream `s[i]`.
    #[inline(always)]
    pub fn from_lanes(s: [Sampler; LANES]) -> Sampler8 {
        Sampler8 {
            state: core::array::from_fn(|i| s[i].state()),
        }
    }

    #[cfg(test)]
    /// Lane `i` is `Sampler::new(seed, x[i], y[i], index[i])` (the hashes of the eight
    /// streams side by side).
    #[inline(always)]
    pub fn new8(seed: u64, x: &[u32; LANES], y: &[u32; LANES], index: &[u32; LANES]) -> Sampler8 {
        let mut state = [0u64; LANES];
        for (i, st) in state.iter_mut().enumerate() {
            *st = Sampler::new(seed, x[i], y[i], index[i]).state();
        }
        Sampler8 { state }
    }

    #[cfg(test)]
    /// Takes `other`'s streams in the lanes of `m` (lanes starting new samples).
    #[inline(always)]
    pub fn set_where(&mut self, m: M8, other: &Sampler8) {
        let mine = self.state;
        *self = *other;
        self.keep_where_not(m, &mine);
    }

    /// Lane `i`'s stream, where it is now.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Sampler {
        Sampler::from_state(self.state[i])
    }

    /// The eight streams, where they are now (the inverse of [`Sampler8::from_lanes`]).
    #[inline(always)]
    pub fn to_lanes(self) -> [Sampler; LANES] {
        core::array::from_fn(|i| Sampler::from_state(self.state[i]))
    }

    /// Replaces lane `i`'s stream (a lane starting a new sample).
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, s: Sampler) {
        self.state[i] = s.state();
    }

    #[cfg(test)]
    /// [`Sampler::next_u32`] on every lane.
    #[inline(always)]
    pub fn next_u32(&mut self) -> U8 {
        let mut r = [0u32; LANES];
        for (st, r) in self.state.iter_mut().zip(r.iter_mut()) {
            let mut s = Sampler::from_state(*st);
            *r = s.next_u32();
            *st = s.state();
        }
        U8(r)
    }

    /// [`Sampler::next_1d`] on every lane.
    #[inline(always)]
    pub fn next_1d(&mut self) -> F8 {
        let mut r = [0f32; LANES];
        for (st, r) in self.state.iter_mut().zip(r.iter_mut()) {
            let mut s = Sampler::from_state(*st);
            *r = s.next_1d();
            *st = s.state();
        }
        F8(r)
    }

    /// [`Sampler::next_2d`] on every lane, as `(x, y)`.
    #[inline(always)]
    pub fn next_2d(&mut self) -> (F8, F8) {
        let a = self.next_1d();
        (a, self.next_1d())
    }

    /// [`Sampler::skip`] on every lane.
    #[inline(always)]
    pub fn skip<const N: u32>(&mut self) {
        for st in self.state.iter_mut() {
            let mut s = Sampler::from_state(*st);
            s.skip::<N>();
            *st = s.state();
        }
    }

    /// [`Sampler8::next_1d`] on the lanes of `m` only: the other lanes' streams stay where
    /// they are (their results are unspecified).
    #[inline(always)]
    pub fn next_1d_where(&mut self, m: M8) -> F8 {
        let old = self.state;
        let r = self.next_1d();
        self.keep_where_not(m, &old);
        r
    }

    /// [`Sampler8::next_2d`] on the lanes of `m` only (see [`Sampler8::next_1d_where`]).
    #[inline(always)]
    pub fn next_2d_where(&mut self, m: M8) -> (F8, F8) {
        let old = self.state;
        let r = self.next_2d();
        self.keep_where_not(m, &old);
        r
    }

    /// [`Sampler8::skip`] on the lanes of `m` only.
    #[inline(always)]
    pub fn skip_where<const N: u32>(&mut self, m: M8) {
        let old = self.state;
        self.skip::<N>();
        self.keep_where_not(m, &old);
    }

    /// Restores `old` in the lanes outside `m`.
    #[inline(always)]
    fn keep_where_not(&mut self, m: M8, old: &[u64; LANES]) {
        for ((st, &old), &m) in self.state.iter_mut().zip(old).zip(&m.0) {
            let keep = (m as i32 >> 31) as i64 as u64; // all ones where m is set
            *st = (*st & keep) | (old & !keep);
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
            0 => Sampler::from_state(rng.bits()),
            1 => Sampler::from_state([0, u64::MAX, 1 << 63, 1][i % 4]),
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
                assert_eq!(w.lane(i).state(), sc[i].state(), "lane {i} state");
            }
        }
        let mut w2 = w;
        w2.set_lane(3, s[0]);
        assert_eq!(w2.lane(3).state(), s[0].state());
        // Fresh streams in the lanes of `m`: the scalar hashes, the other lanes untouched.
        let (x, y, idx) = (
            core::array::from_fn(|i| (w.state[i] >> 7) as u32 % 4096),
            core::array::from_fn(|i| (w.state[i] >> 21) as u32),
            core::array::from_fn(|i| (w.state[i] >> 40) as u32 % 512),
        );
        let seed = w.state[5] ^ 0x5555;
        let fresh = Sampler8::new8(seed, &x, &y, &idx);
        let mut w3 = w2;
        w3.set_where(m, &fresh);
        for i in 0..LANES {
            assert_eq!(
                fresh.state[i],
                Sampler::new(seed, x[i], y[i], idx[i]).state()
            );
            let want = if m.get(i) {
                fresh.state[i]
            } else {
                w2.state[i]
            };
            assert_eq!(w3.state[i], want, "set_where lane {i}");
        }
        let back = w2.to_lanes();
        assert_eq!(Sampler8::from_lanes(back), w2);
        assert!((0..LANES).all(|i| back[i].state() == w2.state[i]));
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(s: [Sampler; LANES], m: M8) {
        check(s, m)
    }

    /// 2,048 sets of eight streams (random states, the extreme states 0 and 2^64 − 1, and
    /// hashed pixel streams), 32 numbers each plus skips and masked draws, plain and AVX2.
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
