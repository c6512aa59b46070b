//! A deterministic per-sample random number stream: PCG32 (O'Neill 2014) whose state is a hash
//! of `(seed, pixel, sample index)`, so every sample is reproducible regardless of scheduling.
//! All streams share one PCG increment and start at hashed points of its 2^64-long cycle (two
//! SplitMix64 finalisers per sample instead of a per-stream increment and warm-up steps).

use glam::Vec2;

/// SplitMix64 finaliser: a strong 64-bit mix.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The random stream of one pixel sample.
#[derive(Clone, Copy, Debug)]
pub struct Sampler {
    state: u64,
}

/// The PCG32 increment shared by all streams (O'Neill's default stream).
const INC: u64 = 1_442_695_040_888_963_407;

/// The PCG32 (64-bit LCG) multiplier.
const MUL: u64 = 6_364_136_223_846_793_005;

impl Sampler {
    /// The stream of sample `index` of pixel `(x, y)` for `seed`.
    #[inline]
    pub fn new(seed: u64, x: u32, y: u32, index: u32) -> Sampler {
        // mix64 is a bijection: within a pixel, distinct indices give distinct states.
        let pixel = ((y as u64) << 32) | x as u64;
        let h = mix64(seed ^ pixel.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        Sampler {
            state: mix64(h ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03)),
        }
    }

    /// The generator state (for the eight-lane stream `wide::sampler8`, which keeps eight
    /// states side by side).
    #[inline(always)]
    pub(crate) fn state(&self) -> u64 {
        self.state
    }

    /// The stream whose state is `state` (the inverse of [`Sampler::state`]).
    #[inline(always)]
    pub(crate) fn from_state(state: u64) -> Sampler {
        Sampler { state }
    }

    /// Skips `N` numbers of the stream (as `N` calls of [`Sampler::next_u32`] would, to the
    /// bit) with one multiply-add: the PCG state is a linear congruential generator, and `N`
    /// of its steps compose into one step with multiplier `M^N` and increment
    /// `INC (M^(N-1) + … + M + 1)` (both folded at compile time). For numbers a path draws
    /// and does not use (a pinhole camera's lens sample, the light choice of a one-light
    /// scene), so later numbers keep their place in the stream.
    #[inline]
    pub fn skip<const N: u32>(&mut self) {
        const fn jump(n: u32) -> (u64, u64) {
            let (mut a, mut c) = (1u64, 0u64);
            let mut i = 0;
            while i < n {
                a = a.wrapping_mul(MUL);
                c = c.wrapping_mul(MUL).wrapping_add(INC);
                i += 1;
            }
            (a, c)
        }
        let (a, c) = const { jump(N) };
        self.state = self.state.wrapping_mul(a).wrapping_add(c);
    }

    /// Next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MUL).wrapping_add(INC);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in `[0, 1)`.
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniforms in `[0, 1)`.
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let a = self.next_1d();
        Vec2::new(a, self.next_1d())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_uniform_and_decorrelated() {
        // Mean and variance of a single stream, and correlation of neighbouring streams.
        let n = 100_000;
        let mut s = Sampler::new(7, 3, 4, 0);
        let (mut m, mut m2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let x = s.next_1d() as f64;
            assert!((0.0..1.0).contains(&x));
            m += x;
            m2 += x * x;
        }
        m /= n as f64;
        m2 /= n as f64;
        assert!((m - 0.5).abs() < 0.005 && (m2 - m * m - 1.0 / 12.0).abs() < 0.002);
        let mut cov = 0.0f64;
        for i in 0..n {
            let a = Sampler::new(7, 3, 4, i).next_1d() as f64 - 0.5;
            let b = Sampler::new(7, 3, 4, i + 1).next_1d() as f64 - 0.5;
            cov += a * b;
        }
        assert!((cov / n as f64).abs() < 0.003, "{cov}");
        // Different seeds differ; equal inputs agree.
        assert_ne!(
            Sampler::new(1, 0, 0, 0).next_u32(),
            Sampler::new(2, 0, 0, 0).next_u32()
        );
        assert_eq!(
            Sampler::new(1, 5, 6, 7).next_u32(),
            Sampler::new(1, 5, 6, 7).next_u32()
        );
    }

    #[test]
    fn skip_equals_drawing_and_discarding() {
        // Against the generator itself: N draws and skip::<N> leave the same state, so the
        // next numbers agree, for several streams and jump lengths.
        for (seed, x, y, i) in [
            (0u64, 0u32, 0u32, 0u32),
            (7, 3, 4, 5),
            (u64::MAX, 511, 77, 63),
        ] {
            let check = |mut a: Sampler, mut b: Sampler, n: u32| {
                for _ in 0..n {
                    a.next_u32();
                }
                let (x, y): (Vec<u32>, Vec<u32>) =
                    (0..4).map(|_| (a.next_u32(), b.next_u32())).unzip();
                assert_eq!(x, y, "jump of {n}");
            };
            let s = Sampler::new(seed, x, y, i);
            let mut t = s;
            t.skip::<1>();
            check(s, t, 1);
            let mut t = s;
            t.skip::<2>();
            check(s, t, 2);
            let mut t = s;
            t.skip::<3>();
            check(s, t, 3);
            let mut t = s;
            t.skip::<0>();
            check(s, t, 0);
        }
    }

    #[test]
    fn first_points_of_neighbouring_streams_are_uniform_in_2d() {
        // The camera uses each stream's first two numbers (filter offset): over the streams of
        // a 64 × 64 pixel block × 16 indices, (dim 0, dim 1) and (dim 1, dim 2) must fill
        // 16 × 16 cells uniformly (chi-square, 255 degrees of freedom: mean 255, sd 22.6;
        // the bound is about 4.3 sd, so only a seeding defect fails it).
        for seed in [0u64, 1, 0xdead_beef] {
            let (mut c01, mut c12) = (vec![0u32; 256], vec![0u32; 256]);
            let mut n = 0.0f64;
            for y in 0..64 {
                for x in 0..64 {
                    for i in 0..16 {
                        let mut s = Sampler::new(seed, x, y, i);
                        let (a, b, c) = (s.next_1d(), s.next_1d(), s.next_1d());
                        let cell = |u: f32, v: f32| (u * 16.0) as usize * 16 + (v * 16.0) as usize;
                        c01[cell(a, b)] += 1;
                        c12[cell(b, c)] += 1;
                        n += 1.0;
                    }
                }
            }
            for counts in [&c01, &c12] {
                let e = n / 256.0;
                let chi2: f64 = counts
                    .iter()
                    .map(|&k| (k as f64 - e) * (k as f64 - e) / e)
                    .sum();
                assert!(chi2 < 352.0, "seed {seed}: chi2 {chi2}");
            }
        }
    }
}
