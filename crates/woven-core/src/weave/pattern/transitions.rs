//! The transition index of a [`WeavePattern`] (model.md §3.6 storage note): per row and column,
//! prefix counts of the cells where the yarn changes from over to under or back before the next
//! cell, so that the arc length along any yarn is O(1) without per-yarn float tables.

use super::{COL_BLOCK_ROWS, ROW_GROUP_WORDS, WeavePattern, low_mask};
use alloc::vec;

impl WeavePattern {
    /// Transition word `w` of row `i`: bit `b` set iff `P[i][k] ≠ P[i][(k+1) mod W]` for
    /// `k = 64w + b < W`.
    #[inline(always)]
    pub(crate) fn row_diff_word(&self, i: usize, w: usize) -> u64 {
        let base = i * self.words_per_row;
        let word = self.bits[base + w];
        let last = self.words_per_row - 1;
        if w < last {
            let next = self.bits[base + w + 1] & 1;
            word ^ ((word >> 1) | (next << 63))
        } else {
            let n = self.width - 64 * last; // valid bits in this word, 1..=64
            let first = self.bits[base] & 1;
            let shifted = (word >> 1) | (first << (n - 1));
            (word ^ shifted) & low_mask(n)
        }
    }

    pub(crate) fn rebuild_row(&mut self, i: usize) {
        let mut acc = 0u32;
        let stride = self.row_groups + 1;
        for g in 0..self.row_groups {
            self.row_prefix[i * stride + g] = acc as u16;
            let w0 = g * ROW_GROUP_WORDS;
            let w1 = (w0 + ROW_GROUP_WORDS).min(self.words_per_row);
            for w in w0..w1 {
                acc += self.row_diff_word(i, w).count_ones();
            }
        }
        self.row_prefix[i * stride + self.row_groups] = acc as u16;
    }

    pub(crate) fn rebuild_col(&mut self, j: usize) {
        let mut acc = 0u32;
        for b in 0..=self.col_blocks {
            let r0 = (b * COL_BLOCK_ROWS).min(self.height);
            self.col_prefix[b * self.width + j] = acc as u16;
            let r1 = ((b + 1) * COL_BLOCK_ROWS).min(self.height);
            for r in r0..r1 {
                let nr = if r + 1 == self.height { 0 } else { r + 1 };
                acc += (self.bit(r, j) != self.bit(nr, j)) as u32;
            }
        }
    }

    pub(crate) fn rebuild_counts(&mut self) {
        for i in 0..self.height {
            self.rebuild_row(i);
        }
        // Columns, word-parallel: XOR of consecutive rows gives all columns' transitions.
        let wpr = self.words_per_row;
        let mut acc = vec![0u32; self.width];
        for b in 0..=self.col_blocks {
            for (j, a) in acc.iter().enumerate() {
                self.col_prefix[b * self.width + j] = *a as u16;
            }
            let r0 = (b * COL_BLOCK_ROWS).min(self.height);
            let r1 = ((b + 1) * COL_BLOCK_ROWS).min(self.height);
            for r in r0..r1 {
                let nr = if r + 1 == self.height { 0 } else { r + 1 };
                for w in 0..wpr {
                    let mut d = self.bits[r * wpr + w] ^ self.bits[nr * wpr + w];
                    while d != 0 {
                        let t = d.trailing_zeros() as usize;
                        acc[64 * w + t] += 1;
                        d &= d - 1;
                    }
                }
            }
        }
    }

    /// Number of transition pieces of warp `row` before piece `m` (`0 ≤ m ≤ width`): pieces
    /// `k < m` with `P[row][k] ≠ P[row][(k+1) mod W]`. O(1): one prefix count plus at most four
    /// popcounts. Out-of-range arguments are clamped.
    #[inline]
    pub fn row_transitions_before(&self, row: usize, m: usize) -> u32 {
        let row = row.min(self.height - 1);
        let m = m.min(self.width);
        let w_end = m >> 6;
        let g = (w_end / ROW_GROUP_WORDS).min(self.row_groups - 1);
        let mut acc = self.row_prefix[row * (self.row_groups + 1) + g] as u32;
        for w in g * ROW_GROUP_WORDS..w_end {
            acc += self.row_diff_word(row, w).count_ones();
        }
        let rem = m & 63;
        if rem != 0 {
            acc += (self.row_diff_word(row, w_end) & low_mask(rem)).count_ones();
        }
        acc
    }

    /// Number of transition pieces of weft `col` before piece `m` (`0 ≤ m ≤ height`), the same
    /// for the column and its complement. At most 64 bit reads from the nearer block boundary.
    /// Out-of-range arguments are clamped.
    #[inline]
    pub fn col_transitions_before(&self, col: usize, m: usize) -> u32 {
        let j = col.min(self.width - 1);
        let m = m.min(self.height);
        let b = m / COL_BLOCK_ROWS;
        let lo = b * COL_BLOCK_ROWS;
        if b < self.col_blocks {
            let hi = ((b + 1) * COL_BLOCK_ROWS).min(self.height);
            if hi - m < m - lo {
                return self.col_prefix[(b + 1) * self.width + j] as u32
                    - self.col_diff_sum(j, m, hi);
            }
        }
        self.col_prefix[b * self.width + j] as u32 + self.col_diff_sum(j, lo, m)
    }

    /// Transitions of column `j` at pieces `r0 ≤ r < r1` (`r1 ≤ height`, cyclic at the last
    /// row): each bit read once, striding down the column.
    #[inline]
    fn col_diff_sum(&self, j: usize, r0: usize, r1: usize) -> u32 {
        if r0 >= r1 {
            return 0;
        }
        let wpr = self.words_per_row;
        let (wi, sh) = (j >> 6, j & 63);
        let mut rows = self.bits[r0 * wpr + wi..]
            .iter()
            .step_by(wpr)
            .take(r1 - r0)
            .map(|&w| (w >> sh) as u32 & 1);
        let mut prev = rows.next().unwrap_or(0);
        let mut acc = 0;
        for bit in rows {
            acc += prev ^ bit;
            prev = bit;
        }
        let nr = if r1 == self.height { 0 } else { r1 };
        acc + (prev ^ ((self.bits[nr * wpr + wi] >> sh) as u32 & 1))
    }

    /// Transition pieces per tile of warp `row` (stored: O(1)). Out-of-range rows are clamped.
    #[inline]
    pub fn row_transitions(&self, row: usize) -> u32 {
        let row = row.min(self.height - 1);
        let stride = self.row_groups + 1;
        self.row_prefix[row * stride + self.row_groups] as u32
    }

    /// Transition pieces per tile of weft `col`.
    #[inline]
    pub fn col_transitions(&self, col: usize) -> u32 {
        self.col_transitions_before(col, self.height)
    }
}
