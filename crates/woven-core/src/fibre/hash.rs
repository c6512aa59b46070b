//! SplitMix64: the deterministic generator of the cross-section generators and the hash behind
//! the per-yarn and per-ply phase offsets (docs/model.md §4.5, §12 item 22).

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny deterministic generator and hash.
#[derive(Clone, Debug)]
pub(crate) struct SplitMix64(pub u64);

impl SplitMix64 {
    /// Next 64 random bits.
    #[inline]
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix64(self.0)
    }
    /// Uniform in `[0, 1)` (24 bits).
    #[inline]
    pub(crate) fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0)
    }
}

/// The SplitMix64 finaliser: a 64-bit integer hash.
#[inline]
pub(crate) const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
/// Hash of `(a, b)` to `[0, 1)` in `f64` (53 bits).
#[inline]
pub(crate) fn hash_unit(a: u64, b: u64) -> f64 {
    let h = mix64(mix64(a ^ 0x6A09_E667_F3BC_C909).wrapping_add(b));
    (h >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}
