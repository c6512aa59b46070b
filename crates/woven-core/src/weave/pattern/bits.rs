//! The bit storage of a weave pattern: row-major, each row padded to whole 64-bit words.

use alloc::vec;
use alloc::vec::Vec;

/// A `height × width` matrix of bits, row `i` in words `i · words_per_row ..`, column `j` of a
/// row at bit `j & 63` of word `j >> 6`; padding bits are 0.
#[derive(Clone, PartialEq, Eq)]
pub(crate) struct BitMatrix {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) words_per_row: usize,
    pub(crate) words: Vec<u64>,
}

/// The `n` low bits set (`n ≤ 64`).
#[inline(always)]
pub(crate) fn low_mask(n: usize) -> u64 {
    if n >= 64 { !0 } else { (1u64 << n) - 1 }
}

impl BitMatrix {
    /// All zeros (sizes already checked).
    pub(crate) fn zeros(width: usize, height: usize) -> Self {
        let words_per_row = width.div_ceil(64);
        BitMatrix {
            width,
            height,
            words_per_row,
            words: vec![0; words_per_row * height],
        }
    }

    /// Bit `(i, j)` for in-range indices.
    #[inline(always)]
    pub(crate) fn bit(&self, i: usize, j: usize) -> bool {
        (self.words[i * self.words_per_row + (j >> 6)] >> (j & 63)) & 1 == 1
    }

    /// Sets bit `(i, j)` (in-range indices) to `v`.
    #[inline(always)]
    pub(crate) fn set(&mut self, i: usize, j: usize, v: bool) {
        let w = &mut self.words[i * self.words_per_row + (j >> 6)];
        let m = 1u64 << (j & 63);
        if v {
            *w |= m;
        } else {
            *w &= !m;
        }
    }

    /// Transition word `w` of row `i`: bit `b` set iff `P[i][k] ≠ P[i][(k+1) mod W]` for
    /// `k = 64w + b < W`.
    #[inline(always)]
    pub(crate) fn row_diff_word(&self, i: usize, w: usize) -> u64 {
        let base = i * self.words_per_row;
        let word = self.words[base + w];
        let last = self.words_per_row - 1;
        if w < last {
            let next = self.words[base + w + 1] & 1;
            word ^ ((word >> 1) | (next << 63))
        } else {
            let n = self.width - 64 * last; // valid bits in this word, 1..=64
            let first = self.words[base] & 1;
            let shifted = (word >> 1) | (first << (n - 1));
            (word ^ shifted) & low_mask(n)
        }
    }
}
