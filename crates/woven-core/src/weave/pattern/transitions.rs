//! The transition index of a weave pattern (docs/model.md §3.6 storage note): per row and
//! column, prefix counts of the cells where the yarn changes from over to under or back before
//! the next cell (cyclically), so that the arc length along any yarn is O(1) without per-yarn
//! float tables. The counts cost 6.25 % (rows, plus one total per row) + 12.5 % (columns) of the
//! bits, at most 18.75 % together for large patterns (plus rounding for tiny ones).

use super::bits::{BitMatrix, low_mask};
use alloc::vec;
use alloc::vec::Vec;

/// Rows: one `u16` transition prefix per group of this many 64-bit words.
const ROW_GROUP_WORDS: usize = 4;
/// Columns: one `u16` transition prefix per block of this many rows.
const COL_BLOCK_ROWS: usize = 128;

/// Transition prefix counts of every row and column of a [`BitMatrix`].
#[derive(Clone, PartialEq, Eq)]
pub(crate) struct Transitions {
    /// `row_prefix[i * (row_groups + 1) + g]`: transitions of row `i` at pieces `k < 64·4·g`
    /// for `g < row_groups`; entry `g = row_groups` is the row's total (the arc length of a
    /// whole tile in O(1)).
    row_prefix: Vec<u16>,
    row_groups: usize,
    /// `col_prefix[b * width + j]`: transitions of column `j` at pieces `k < min(128·b, H)`,
    /// `b = 0..=col_blocks`.
    col_prefix: Vec<u16>,
    col_blocks: usize,
}

impl Transitions {
    /// The counts of `bits`.
    pub(crate) fn new(bits: &BitMatrix) -> Self {
        let row_groups = bits.words_per_row.div_ceil(ROW_GROUP_WORDS);
        let col_blocks = bits.height.div_ceil(COL_BLOCK_ROWS);
        let mut t = Transitions {
            row_prefix: vec![0; (row_groups + 1) * bits.height],
            row_groups,
            col_prefix: vec![0; (col_blocks + 1) * bits.width],
            col_blocks,
        };
        t.rebuild(bits);
        t
    }

    /// Heap bytes held.
    pub(crate) fn bytes(&self) -> usize {
        self.row_prefix.len() * 2 + self.col_prefix.len() * 2
    }

    /// Recounts row `i` of `bits`.
    pub(crate) fn rebuild_row(&mut self, bits: &BitMatrix, i: usize) {
        let mut acc = 0u32;
        let stride = self.row_groups + 1;
        for g in 0..self.row_groups {
            self.row_prefix[i * stride + g] = acc as u16;
            let w0 = g * ROW_GROUP_WORDS;
            let w1 = (w0 + ROW_GROUP_WORDS).min(bits.words_per_row);
            for w in w0..w1 {
                acc += bits.row_diff_word(i, w).count_ones();
            }
        }
        self.row_prefix[i * stride + self.row_groups] = acc as u16;
    }

    /// Recounts column `j` of `bits`.
    pub(crate) fn rebuild_col(&mut self, bits: &BitMatrix, j: usize) {
        let mut acc = 0u32;
        for b in 0..=self.col_blocks {
            let r0 = (b * COL_BLOCK_ROWS).min(bits.height);
            self.col_prefix[b * bits.width + j] = acc as u16;
            let r1 = ((b + 1) * COL_BLOCK_ROWS).min(bits.height);
            for r in r0..r1 {
                let nr = if r + 1 == bits.height { 0 } else { r + 1 };
                acc += (bits.bit(r, j) != bits.bit(nr, j)) as u32;
            }
        }
    }

    /// Recounts everything.
    pub(crate) fn rebuild(&mut self, bits: &BitMatrix) {
        for i in 0..bits.height {
            self.rebuild_row(bits, i);
        }
        // Columns, word-parallel: XOR of consecutive rows gives all columns' transitions.
        let wpr = bits.words_per_row;
        let mut acc = vec![0u32; bits.width];
        for b in 0..=self.col_blocks {
            for (j, a) in acc.iter().enumerate() {
                self.col_prefix[b * bits.width + j] = *a as u16;
            }
            let r0 = (b * COL_BLOCK_ROWS).min(bits.height);
            let r1 = ((b + 1) * COL_BLOCK_ROWS).min(bits.height);
            for r in r0..r1 {
                let nr = if r + 1 == bits.height { 0 } else { r + 1 };
                for w in 0..wpr {
                    let mut d = bits.words[r * wpr + w] ^ bits.words[nr * wpr + w];
                    while d != 0 {
                        let t = d.trailing_zeros() as usize;
                        acc[64 * w + t] += 1;
                        d &= d - 1;
                    }
                }
            }
        }
    }

    /// Number of transition pieces of row `row` before piece `m` (`0 ≤ m ≤ width`): pieces
    /// `k < m` with `P[row][k] ≠ P[row][(k+1) mod W]`. O(1): one prefix count plus at most four
    /// popcounts. Out-of-range arguments are clamped.
    #[inline]
    pub(crate) fn row_before(&self, bits: &BitMatrix, row: usize, m: usize) -> u32 {
        let row = row.min(bits.height - 1);
        let m = m.min(bits.width);
        let w_end = m >> 6;
        let g = (w_end / ROW_GROUP_WORDS).min(self.row_groups - 1);
        let mut acc = self.row_prefix[row * (self.row_groups + 1) + g] as u32;
        for w in g * ROW_GROUP_WORDS..w_end {
            acc += bits.row_diff_word(row, w).count_ones();
        }
        let rem = m & 63;
        if rem != 0 {
            acc += (bits.row_diff_word(row, w_end) & low_mask(rem)).count_ones();
        }
        acc
    }

    /// Number of transition pieces of column `col` before piece `m` (`0 ≤ m ≤ height`), the
    /// same for the column and its complement. At most 64 bit reads from the nearer block
    /// boundary. Out-of-range arguments are clamped.
    #[inline]
    pub(crate) fn col_before(&self, bits: &BitMatrix, col: usize, m: usize) -> u32 {
        let j = col.min(bits.width - 1);
        let m = m.min(bits.height);
        let b = m / COL_BLOCK_ROWS;
        let lo = b * COL_BLOCK_ROWS;
        if b < self.col_blocks {
            let hi = ((b + 1) * COL_BLOCK_ROWS).min(bits.height);
            if hi - m < m - lo {
                return self.col_prefix[(b + 1) * bits.width + j] as u32
                    - col_diff_sum(bits, j, m, hi);
            }
        }
        self.col_prefix[b * bits.width + j] as u32 + col_diff_sum(bits, j, lo, m)
    }

    /// Transition pieces per tile of row `row` (stored: O(1)). Out-of-range rows are clamped.
    #[inline]
    pub(crate) fn row_total(&self, bits: &BitMatrix, row: usize) -> u32 {
        let row = row.min(bits.height - 1);
        let stride = self.row_groups + 1;
        self.row_prefix[row * stride + self.row_groups] as u32
    }
}

/// Transitions of column `j` at pieces `r0 ≤ r < r1` (`r1 ≤ height`, cyclic at the last row):
/// each bit read once, striding down the column.
#[inline]
fn col_diff_sum(bits: &BitMatrix, j: usize, r0: usize, r1: usize) -> u32 {
    if r0 >= r1 {
        return 0;
    }
    let wpr = bits.words_per_row;
    let (wi, sh) = (j >> 6, j & 63);
    let mut rows = bits.words[r0 * wpr + wi..]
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
    let nr = if r1 == bits.height { 0 } else { r1 };
    acc + (prev ^ ((bits.words[nr * wpr + wi] >> sh) as u32 & 1))
}
