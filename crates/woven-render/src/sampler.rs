//! A deterministic per-sample random number stream, counter-based: number `n` of the stream is
//! a hash of `(key, n)`, where the 64-bit key is a hash of `(seed, pixel, sample index)`, so every
//! sample is reproducible regardless of scheduling.
//!
//! The generator is 32-bit: number `n` is `H(H(n + k1) ^ k0)` with `H` Wellons' `lowbias32`
//! integer hash (a bijection of `u32`, two xor-shift-multiply rounds, found by his
//! hash-prospector search), so for one key the numbers are distinct for 2^32 draws, streams of
//! different keys differ in both hash inputs, and skipping numbers is a counter increment. The
//! key `(k0, k1)` is two SplitMix64 finalisers of the sample's coordinates. The tests below check
//! uniformity, independence of neighbouring dimensions and of neighbouring streams by
//! chi-square and correlation.

use glam::Vec2;

/// SplitMix64 finaliser: a strong 64-bit mix.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Wellons' `lowbias32`: a bijective 32-bit integer hash.
#[inline(always)]
fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// Number `ctr` of the stream with key `(k0, k1)`.
#[inline(always)]
fn draw(k0: u32, k1: u32, ctr: u32) -> u32 {
    hash32(hash32(ctr.wrapping_add(k1)) ^ k0)
}

/// A 32-bit number as a uniform in `[0, 1)` (its top 24 bits).
#[inline(always)]
fn unit(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The random stream of one pixel sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    /// The stream's key (two halves of the hashed sample coordinates).
    k0: u32,
    /// See `k0`.
    k1: u32,
    /// How many numbers the stream has drawn (or skipped).
    ctr: u32,
}

impl Sampler {
    /// The stream of sample `index` of pixel `(x, y)` for `seed`.
    #[inline]
    pub fn new(seed: u64, x: u32, y: u32, index: u32) -> Sampler {
        let pixel = ((y as u64) << 32) | x as u64;
        let pixel_hash = mix64(seed ^ pixel.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        // mix64 is a bijection: within a pixel, distinct indices give distinct keys.
        let k = mix64(pixel_hash ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        Sampler {
            k0: k as u32,
            k1: (k >> 32) as u32,
            ctr: 0,
        }
    }

    /// Skips `N` numbers of the stream (as `N` calls of [`Sampler::next_u32`] would, to the
    /// bit): for numbers a path draws and does not use (a pinhole camera's lens sample, the
    /// light choice of a one-light scene), so later numbers keep their place in the stream.
    #[inline]
    pub fn skip<const N: u32>(&mut self) {
        self.ctr = self.ctr.wrapping_add(N);
    }

    /// Next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let c = self.ctr;
        self.ctr = c.wrapping_add(1);
        draw(self.k0, self.k1, c)
    }

    /// Uniform in `[0, 1)`.
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        unit(self.next_u32())
    }

    /// Two uniforms in `[0, 1)`.
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let a = self.next_1d();
        Vec2::new(a, self.next_1d())
    }
}

#[cfg(test)]
impl Sampler {
    /// Uniform in `[lo, hi)` (the crate's tests draw their random numbers from samplers).
    pub(crate) fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next_1d()
    }

    /// A uniform direction.
    pub(crate) fn sphere(&mut self) -> glam::Vec3 {
        woven_core::sampling::sample_uniform_sphere(self.next_2d())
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
            for y in 0..64 {
                for x in 0..64 {
                    for i in 0..16 {
                        let mut s = Sampler::new(seed, x, y, i);
                        let (a, b, c) = (s.next_1d(), s.next_1d(), s.next_1d());
                        let cell = |u: f32, v: f32| (u * 16.0) as usize * 16 + (v * 16.0) as usize;
                        c01[cell(a, b)] += 1;
                        c12[cell(b, c)] += 1;
                    }
                }
            }
            for counts in [&c01, &c12] {
                let chi2 = chi2(counts);
                assert!(chi2 < 352.0, "seed {seed}: chi2 {chi2}");
            }
        }
    }

    /// Chi-square statistic of `counts` against a uniform expectation.
    fn chi2(counts: &[u32]) -> f64 {
        let n: f64 = counts.iter().map(|&k| k as f64).sum();
        let e = n / counts.len() as f64;
        counts
            .iter()
            .map(|&k| (k as f64 - e) * (k as f64 - e) / e)
            .sum()
    }

    #[test]
    fn consecutive_dimensions_are_uniform_in_2d_and_3d() {
        // A path reads its numbers in order: (n, n + 1) is a 2D sample (filter, lens, light,
        // BSDF) and three in a row pick a light and a point on it. Over the streams of a 64 × 64
        // pixel block × 4 indices, every pair of the first 33 numbers fills 16 × 16 cells and
        // every triple 8 × 8 × 8 cells uniformly (chi-square with 255 and 511 degrees of
        // freedom: bounds 352 and 650, about 4.3 and 4.3 sd above the means).
        const DIMS: usize = 33;
        let mut c2 = vec![[0u32; 256]; DIMS - 1];
        let mut c3 = vec![[0u32; 512]; DIMS - 2];
        for y in 0..64 {
            for x in 0..64 {
                for i in 0..4 {
                    let mut s = Sampler::new(0x5eed, x, y, i);
                    let u: [f32; DIMS] = core::array::from_fn(|_| s.next_1d());
                    let cell = |u: f32, k: f32| (u * k) as usize;
                    for d in 0..DIMS - 1 {
                        c2[d][cell(u[d], 16.0) * 16 + cell(u[d + 1], 16.0)] += 1;
                    }
                    for d in 0..DIMS - 2 {
                        let k =
                            (cell(u[d], 8.0) * 8 + cell(u[d + 1], 8.0)) * 8 + cell(u[d + 2], 8.0);
                        c3[d][k] += 1;
                    }
                }
            }
        }
        for (d, c) in c2.iter().enumerate() {
            assert!(chi2(c) < 352.0, "dims {d}, {}: chi2 {}", d + 1, chi2(c));
        }
        for (d, c) in c3.iter().enumerate() {
            assert!(chi2(c) < 650.0, "dims {d}..{}: chi2 {}", d + 2, chi2(c));
        }
    }

    #[test]
    fn neighbouring_streams_are_uncorrelated_at_every_offset() {
        // A counter-based stream whose keys were related could repeat another stream shifted
        // by a few numbers. For the streams a and b of neighbouring pixels and of consecutive
        // indices, number d of one and number d + k of the other (k = 0..3 either way round,
        // d < 16) have correlation within 4.5 standard errors of zero (n = 16,384 pairs
        // each: |r| < 0.035).
        let n = 16_384usize;
        // (x, y, index) of the two streams, before the offsets below.
        type Coords = (u32, u32, u32);
        let pairs: [(Coords, Coords); 3] = [
            ((5, 9, 0), (6, 9, 0)),
            ((5, 9, 0), (5, 10, 0)),
            ((5, 9, 0), (5, 9, 1)),
        ];
        for ((ax, ay, ai), (bx, by, bi)) in pairs {
            // Sums of x, y, x², y², xy for each (which stream leads, k, d).
            let mut m = [[[[0.0f64; 5]; 16]; 4]; 2];
            for j in 0..n as u32 {
                // Step the pixels with `j`, so that every pair is a different pair of streams in
                // the same relation.
                let (ox, oy) = (j % 128 * 4, j / 128 * 4);
                let mut a = Sampler::new(3, ax + ox, ay + oy, ai);
                let mut b = Sampler::new(3, bx + ox, by + oy, bi);
                let ua: [f64; 19] = core::array::from_fn(|_| a.next_1d() as f64);
                let ub: [f64; 19] = core::array::from_fn(|_| b.next_1d() as f64);
                for (lead, ml) in m.iter_mut().enumerate() {
                    let (u, v) = if lead == 0 { (&ua, &ub) } else { (&ub, &ua) };
                    for (k, mk) in ml.iter_mut().enumerate() {
                        for (d, acc) in mk.iter_mut().enumerate() {
                            let (x, y) = (u[d], v[d + k]);
                            for (s, v) in acc.iter_mut().zip([x, y, x * x, y * y, x * y]) {
                                *s += v;
                            }
                        }
                    }
                }
            }
            let nf = n as f64;
            for (lead, ml) in m.iter().enumerate() {
                for (k, mk) in ml.iter().enumerate() {
                    for (d, &[sa, sb, saa, sbb, sab]) in mk.iter().enumerate() {
                        let (ma, mb) = (sa / nf, sb / nf);
                        let r = (sab / nf - ma * mb)
                            / ((saa / nf - ma * ma) * (sbb / nf - mb * mb)).sqrt();
                        let (p, q) = if lead == 0 { ("a", "b") } else { ("b", "a") };
                        assert!(
                            r.abs() < 0.035,
                            "{ax},{ay},{ai} vs {bx},{by},{bi}: {p}[{d}] vs {q}[{}]: r {r}",
                            d + k
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn every_byte_of_the_32_bits_is_uniform() {
        // `next_u32` is public: each of its four bytes, over 4,096 streams × 16 numbers, fills
        // 256 cells uniformly (chi-square, bound 352 as above), the low byte included (the
        // unit floats use only the top 24 bits).
        let mut c = [[0u32; 256]; 4];
        for i in 0..4096 {
            let mut s = Sampler::new(11, i % 64, i / 64, 7);
            for _ in 0..16 {
                let v = s.next_u32();
                for (b, c) in c.iter_mut().enumerate() {
                    c[(v >> (8 * b)) as usize & 255] += 1;
                }
            }
        }
        for (b, c) in c.iter().enumerate() {
            assert!(chi2(c) < 352.0, "byte {b}: chi2 {}", chi2(c));
        }
    }

    #[test]
    fn one_key_does_not_repeat_within_2_20_draws() {
        // lowbias32 is invertible (xor-shifts and odd multipliers), so `draw` is too for one
        // key: no two of its first 2^20 numbers are equal.
        let mut seen: Vec<u32> = (0..1u32 << 20)
            .map(|c| draw(0x1234_5678, 0x9abc_def0, c))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 1 << 20);
    }
}
