//! A deterministic per-sample random number stream: PCG32 (O'Neill 2014) seeded by a hash of
//! `(seed, pixel, sample index)`, so every sample is reproducible regardless of scheduling.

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
    inc: u64,
}

impl Sampler {
    /// The stream of sample `index` of pixel `(x, y)` for `seed`.
    #[inline]
    pub fn new(seed: u64, x: u32, y: u32, index: u32) -> Sampler {
        let pixel = ((y as u64) << 32) | x as u64;
        let h1 = mix64(seed ^ mix64(pixel.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let h2 = mix64(h1 ^ mix64(index as u64 ^ 0xd1b5_4a32_d192_ed03));
        let mut s = Sampler {
            state: 0,
            inc: (mix64(h2 ^ 0x632b_e59b_d9b4_e019) << 1) | 1,
        };
        s.next_u32();
        s.state = s.state.wrapping_add(h2);
        s.next_u32();
        s
    }

    /// Next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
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
}
