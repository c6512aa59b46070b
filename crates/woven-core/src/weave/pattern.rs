//! The binary weave matrix (model.md §3.1, §11; paper §4.1).
//!
//! Row `i` is warp `i` (a V-band, running along U), column `j` is weft `j` (a U-band, running along
//! V); `1` means **warp over weft** at that crossing. The warp's over/under sequence is row `i`
//! read along U; the weft's is column `j` read along V, complemented.
//!
//! Storage: the bits, row-major, each row padded to whole 64-bit words, plus small prefix counts
//! of *transitions* (cells whose yarn changes from over to under or back before the next cell,
//! cyclically) so that the arc length of model.md §3.6 is O(1) for any row or column without
//! per-yarn float tables. The counts cost 6.25 % (rows, plus one total per row) + 12.5 % (columns) of the bits, at most
//! 18.75 % together for large patterns (plus rounding for tiny ones).

use alloc::vec;
use alloc::vec::Vec;
use core::fmt;

/// Largest accepted width or height (wefts or warps per tile).
pub const MAX_SIDE: usize = 32768;

/// Rows: one `u16` transition prefix per group of this many 64-bit words.
const ROW_GROUP_WORDS: usize = 4;
/// Columns: one `u16` transition prefix per block of this many rows.
const COL_BLOCK_ROWS: usize = 128;

/// Why a weave pattern could not be built or changed.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PatternError {
    /// The pattern has no rows or no columns.
    Empty,
    /// A row has a different length from the first row (`row`: 0-based row index for
    /// [`WeavePattern::from_rows`], 1-based text line for [`WeavePattern::parse`]).
    Ragged {
        /// The offending row (see the variant doc for the base).
        row: usize,
        /// Length of the first row.
        expected: usize,
        /// Length of this row.
        found: usize,
    },
    /// A character other than `0`, `1`, space or tab in a pattern text (1-based line and
    /// character column).
    BadCharacter {
        /// 1-based line number in the text.
        row: usize,
        /// 1-based character column in that line.
        col: usize,
        /// The character found.
        found: char,
    },
    /// A value other than 0 or 1 passed to [`WeavePattern::from_rows`] (0-based indices).
    BadValue {
        /// 0-based row index.
        row: usize,
        /// 0-based column index.
        col: usize,
        /// The value found.
        found: u8,
    },
    /// Width or height above [`MAX_SIDE`] (refused before allocating).
    TooLarge {
        /// Requested width (columns).
        width: usize,
        /// Requested height (rows).
        height: usize,
        /// The largest accepted side.
        max: usize,
    },
    /// A preset generator was called with parameters that do not make that weave
    /// (model.md §11.2).
    IllegalPreset {
        /// Which preset (`"basket"`, `"twill"`, `"satin"`).
        preset: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// [`WeavePattern::cap_floats`] needs a cap of at least 2.
    BadFloatCap {
        /// The cap passed.
        max: usize,
    },
    /// [`WeavePattern::cap_floats`] did not reach the cap within its pass budget (the pattern
    /// keeps the flips made so far).
    FloatCapNotReached {
        /// The cap asked for.
        max: usize,
        /// Longest cyclic float left in a row.
        longest_row: usize,
        /// Longest cyclic float left in a column.
        longest_col: usize,
    },
    /// A cell index outside the pattern (for [`WeavePattern::set`]).
    OutOfRange {
        /// Requested row.
        row: usize,
        /// Requested column.
        col: usize,
    },
}

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            PatternError::Empty => write!(f, "weave pattern is empty (no rows or no columns)"),
            PatternError::Ragged {
                row,
                expected,
                found,
            } => write!(
                f,
                "weave pattern row {row} has {found} cells, expected {expected} like the first row"
            ),
            PatternError::BadCharacter { row, col, found } => write!(
                f,
                "weave pattern line {row}, column {col}: unexpected character {found:?} (expected 0 or 1)"
            ),
            PatternError::BadValue { row, col, found } => write!(
                f,
                "weave pattern row {row}, column {col}: value {found} (expected 0 or 1)"
            ),
            PatternError::TooLarge { width, height, max } => write!(
                f,
                "weave pattern {width} x {height} is too large (at most {max} per side)"
            ),
            PatternError::IllegalPreset { preset, reason } => {
                write!(f, "illegal {preset} weave: {reason}")
            }
            PatternError::BadFloatCap { max } => {
                write!(f, "float cap {max} is too small (at least 2)")
            }
            PatternError::FloatCapNotReached {
                max,
                longest_row,
                longest_col,
            } => write!(
                f,
                "could not cap floats at {max}: longest float left {longest_row} in a row, {longest_col} in a column"
            ),
            PatternError::OutOfRange { row, col } => {
                write!(
                    f,
                    "cell (row {row}, column {col}) is outside the weave pattern"
                )
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for PatternError {}

/// Which yarn family shows on the face of a twill or satin (model.md §11.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Face {
    /// Warp-faced: the generator's matrix as written (long warp floats on the front).
    Warp,
    /// Weft-faced: the complement (long weft floats on the front).
    Weft,
}

/// Weavability of a pattern (model.md §11.3): rows/columns that never interlace fall apart, long
/// floats snag. Callers decide whether this is an error or a warning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WeavabilityReport {
    /// Rows (warps) whose cells are all equal: the warp never interlaces.
    pub rows_without_interlacing: Vec<usize>,
    /// Columns (wefts) whose cells are all equal.
    pub cols_without_interlacing: Vec<usize>,
    /// Longest cyclic run of equal cells in any row (a float of the warp or the wefts).
    pub longest_float_row: usize,
    /// Longest cyclic run of equal cells in any column.
    pub longest_float_col: usize,
}

impl WeavabilityReport {
    /// Every row and every column contains both a 0 and a 1.
    pub fn is_weavable(&self) -> bool {
        self.rows_without_interlacing.is_empty() && self.cols_without_interlacing.is_empty()
    }
}

/// A bit-packed binary weave matrix (`height` rows = warps, `width` columns = wefts, 1 = warp
/// over weft), model.md §3.1.
#[derive(Clone, PartialEq, Eq)]
pub struct WeavePattern {
    width: usize,
    height: usize,
    words_per_row: usize,
    bits: Vec<u64>,
    /// `row_prefix[i * (row_groups + 1) + g]`: transitions of row `i` at pieces `k < 64·4·g`
    /// for `g < row_groups`; entry `g = row_groups` is the row's total (the arc length of a
    /// whole tile, model.md §3.6, in O(1)).
    row_prefix: Vec<u16>,
    row_groups: usize,
    /// `col_prefix[b * width + j]`: transitions of column `j` at pieces `k < min(128·b, H)`,
    /// `b = 0..=col_blocks`.
    col_prefix: Vec<u16>,
    col_blocks: usize,
}

impl fmt::Debug for WeavePattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "WeavePattern({} x {}", self.height, self.width)?;
        if self.width * self.height <= 256 {
            f.write_str(":")?;
            for i in 0..self.height {
                f.write_str(" ")?;
                for j in 0..self.width {
                    f.write_str(if self.bit(i, j) { "1" } else { "0" })?;
                }
            }
        }
        f.write_str(")")
    }
}

impl fmt::Display for WeavePattern {
    /// The text format read by [`WeavePattern::parse`]: one line of `0`/`1` per row.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 0..self.height {
            for j in 0..self.width {
                f.write_str(if self.bit(i, j) { "1" } else { "0" })?;
            }
            f.write_str("\n")?;
        }
        Ok(())
    }
}

#[inline(always)]
fn low_mask(n: usize) -> u64 {
    if n >= 64 { !0 } else { (1u64 << n) - 1 }
}

/// `k mod n` (Euclidean) for `n ≥ 1` without a division in the common cases: `k` already in
/// the tile (one compare) or a power-of-two `n` (a mask, also right for negative `k`).
#[inline(always)]
pub(crate) fn reduce(k: i64, n: usize) -> usize {
    if (k as u64) < n as u64 {
        k as usize
    } else if n & (n - 1) == 0 {
        (k & (n as i64 - 1)) as usize
    } else {
        k.rem_euclid(n as i64) as usize
    }
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

impl WeavePattern {
    fn check_size(width: usize, height: usize) -> Result<(), PatternError> {
        if width == 0 || height == 0 {
            return Err(PatternError::Empty);
        }
        if width > MAX_SIDE || height > MAX_SIDE {
            return Err(PatternError::TooLarge {
                width,
                height,
                max: MAX_SIDE,
            });
        }
        Ok(())
    }

    /// An all-zero pattern of the given size (counts built).
    fn zeros(width: usize, height: usize) -> Result<Self, PatternError> {
        Self::check_size(width, height)?;
        let words_per_row = width.div_ceil(64);
        let row_groups = words_per_row.div_ceil(ROW_GROUP_WORDS);
        let col_blocks = height.div_ceil(COL_BLOCK_ROWS);
        Ok(WeavePattern {
            width,
            height,
            words_per_row,
            bits: vec![0; words_per_row * height],
            row_prefix: vec![0; (row_groups + 1) * height],
            row_groups,
            col_prefix: vec![0; (col_blocks + 1) * width],
            col_blocks,
        })
    }

    /// A pattern from rows of 0/1 values (row `i` = warp `i`).
    pub fn from_rows<R: AsRef<[u8]>>(rows: &[R]) -> Result<Self, PatternError> {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.as_ref().len());
        Self::check_size(width, height)?;
        for (i, r) in rows.iter().enumerate() {
            let r = r.as_ref();
            if r.len() != width {
                return Err(PatternError::Ragged {
                    row: i,
                    expected: width,
                    found: r.len(),
                });
            }
            if let Some((j, &v)) = r.iter().enumerate().find(|&(_, &v)| v > 1) {
                return Err(PatternError::BadValue {
                    row: i,
                    col: j,
                    found: v,
                });
            }
        }
        let mut p = Self::zeros(width, height)?;
        for (i, r) in rows.iter().enumerate() {
            for (j, &v) in r.as_ref().iter().enumerate() {
                p.set_raw(i, j, v == 1);
            }
        }
        p.rebuild_counts();
        Ok(p)
    }

    /// Parses a text grid: one line of `0`/`1` per row, spaces or tabs allowed between digits,
    /// blank lines and lines starting with `#` ignored (also `#` comments after the digits).
    /// Errors name the 1-based line and character column.
    pub fn parse(text: &str) -> Result<Self, PatternError> {
        let mut rows: Vec<Vec<u8>> = Vec::new();
        let mut width = 0usize;
        for (ln, line) in text.lines().enumerate() {
            let mut row = Vec::new();
            for (cn, ch) in line.chars().enumerate() {
                match ch {
                    '0' => row.push(0u8),
                    '1' => row.push(1u8),
                    ' ' | '\t' | '\r' => {}
                    '#' => break,
                    _ => {
                        return Err(PatternError::BadCharacter {
                            row: ln + 1,
                            col: cn + 1,
                            found: ch,
                        });
                    }
                }
            }
            if row.is_empty() {
                continue;
            }
            if rows.is_empty() {
                width = row.len();
                if width > MAX_SIDE {
                    return Err(PatternError::TooLarge {
                        width,
                        height: 1,
                        max: MAX_SIDE,
                    });
                }
            } else if row.len() != width {
                return Err(PatternError::Ragged {
                    row: ln + 1,
                    expected: width,
                    found: row.len(),
                });
            }
            if rows.len() >= MAX_SIDE {
                return Err(PatternError::TooLarge {
                    width,
                    height: rows.len() + 1,
                    max: MAX_SIDE,
                });
            }
            rows.push(row);
        }
        Self::from_rows(&rows)
    }

    /// A pattern of `width` columns and `height` rows with `P[row][col] = f(row, col)`.
    pub fn from_fn(
        width: usize,
        height: usize,
        f: impl Fn(usize, usize) -> bool,
    ) -> Result<Self, PatternError> {
        let mut p = Self::zeros(width, height)?;
        for i in 0..height {
            for j in 0..width {
                if f(i, j) {
                    p.set_raw(i, j, true);
                }
            }
        }
        p.rebuild_counts();
        Ok(p)
    }

    /// Plain weave 1/1 (2×2, `10 01`), model.md §11.1.
    pub fn plain() -> Self {
        Self::basket(1).expect("matt 1 is legal")
    }

    /// Basket / matt `n` (size `2n × 2n`): `P[i][j] = 1 ⇔ ⌊i/n⌋ + ⌊j/n⌋` even (model.md §11.2).
    pub fn basket(n: usize) -> Result<Self, PatternError> {
        if n == 0 {
            return Err(PatternError::IllegalPreset {
                preset: "basket",
                reason: "n must be at least 1",
            });
        }
        let s = n.saturating_mul(2);
        Self::from_fn(s, s, |i, j| (i / n + j / n).is_multiple_of(2))
    }

    /// Twill `up/down` with move `shift` (size `n = up + down`):
    /// `P[i][j] = 1 ⇔ ((j − shift·i) mod n) < up` (model.md §11.2); [`Face::Weft`] returns the
    /// complement (the wefts float over `up` warps).
    pub fn twill(up: u32, down: u32, shift: u32, face: Face) -> Result<Self, PatternError> {
        if up == 0 || down == 0 {
            return Err(PatternError::IllegalPreset {
                preset: "twill",
                reason: "up and down must both be at least 1",
            });
        }
        let n = up as u64 + down as u64;
        if n > MAX_SIDE as u64 {
            return Err(PatternError::TooLarge {
                width: n as usize,
                height: n as usize,
                max: MAX_SIDE,
            });
        }
        if (shift as u64).is_multiple_of(n) {
            return Err(PatternError::IllegalPreset {
                preset: "twill",
                reason: "the move must not be a multiple of up + down (that is a rib, not a twill)",
            });
        }
        let n = n as usize;
        let m = (shift as usize) % n;
        let warp = face == Face::Warp;
        Self::from_fn(n, n, |i, j| {
            let k = (j + n * n - (m * i) % n) % n;
            (k < up as usize) == warp
        })
    }

    /// Satin / sateen with `n` harnesses and move `shift`: legal iff `1 < shift < n − 1` and
    /// `gcd(shift, n) = 1`; warp-faced `P[i][j] = 0 ⇔ j ≡ shift·i (mod n)`, weft-faced the
    /// complement (model.md §11.2).
    pub fn satin(n: u32, shift: u32, face: Face) -> Result<Self, PatternError> {
        if n < 5 {
            return Err(PatternError::IllegalPreset {
                preset: "satin",
                reason: "a satin needs at least 5 harnesses",
            });
        }
        if n as usize > MAX_SIDE {
            return Err(PatternError::TooLarge {
                width: n as usize,
                height: n as usize,
                max: MAX_SIDE,
            });
        }
        if !(shift > 1 && shift < n - 1) {
            return Err(PatternError::IllegalPreset {
                preset: "satin",
                reason: "the move must satisfy 1 < move < n - 1",
            });
        }
        if gcd(shift, n) != 1 {
            return Err(PatternError::IllegalPreset {
                preset: "satin",
                reason: "the move and the number of harnesses must be coprime",
            });
        }
        let n = n as usize;
        let m = shift as usize;
        let warp = face == Face::Warp;
        Self::from_fn(n, n, |i, j| (j != (m * i) % n) == warp)
    }

    /// Number of columns (= wefts per tile).
    #[inline(always)]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows (= warps per tile).
    #[inline(always)]
    pub fn height(&self) -> usize {
        self.height
    }

    /// `P[i][j]` for in-range indices (no reduction).
    #[inline(always)]
    fn bit(&self, i: usize, j: usize) -> bool {
        (self.bits[i * self.words_per_row + (j >> 6)] >> (j & 63)) & 1 == 1
    }

    /// `P[row][col]`, both indices reduced with the Euclidean modulo (any `i64` works, the
    /// pattern tiles the plane).
    #[inline(always)]
    pub fn get(&self, row: i64, col: i64) -> bool {
        let i = reduce(row, self.height);
        let j = reduce(col, self.width);
        self.bit(i, j)
    }

    /// Warp `i`'s over/under bits at the `N` consecutive crossings `k0, k0 + 1, …`
    /// ([`Self::warp_over`] of each): one reduction of each index, then steps with a wrap
    /// instead of a reduction per bit.
    #[inline(always)]
    pub fn warp_over_run<const N: usize>(&self, i: i64, k0: i64) -> [bool; N] {
        let row = reduce(i, self.height) * self.words_per_row;
        let mut j = reduce(k0, self.width);
        if N <= 64 && j + N <= self.width && (j & 63) + N <= 64 {
            // All in one word: one load.
            let w = self.bits[row + (j >> 6)] >> (j & 63);
            return core::array::from_fn(|t| (w >> t) & 1 == 1);
        }
        core::array::from_fn(|_| {
            let b = (self.bits[row + (j >> 6)] >> (j & 63)) & 1 == 1;
            j += 1;
            if j == self.width {
                j = 0;
            }
            b
        })
    }

    /// Weft `j`'s over/under bits at the `N` consecutive crossings `k0, k0 + 1, …`
    /// ([`Self::weft_over`] of each), as [`Self::warp_over_run`].
    #[inline(always)]
    pub fn weft_over_run<const N: usize>(&self, j: i64, k0: i64) -> [bool; N] {
        let col = reduce(j, self.width);
        let (w, sh) = (col >> 6, col & 63);
        let mut i = reduce(k0, self.height);
        core::array::from_fn(|_| {
            let b = (self.bits[i * self.words_per_row + w] >> sh) & 1 == 0;
            i += 1;
            if i == self.height {
                i = 0;
            }
            b
        })
    }

    /// Over/under sequence of warp `i` at crossing `k` (`true` = the warp is on top):
    /// `P[i][k]`, indices reduced modulo the tile (model.md §3.3).
    #[inline(always)]
    pub fn warp_over(&self, i: i64, k: i64) -> bool {
        self.get(i, k)
    }

    /// Over/under sequence of weft `j` at crossing `k` (`true` = the weft is on top):
    /// `1 − P[k][j]`, indices reduced modulo the tile (model.md §3.3).
    #[inline(always)]
    pub fn weft_over(&self, j: i64, k: i64) -> bool {
        !self.get(k, j)
    }

    /// Sets `P[row][col]` (in-range indices) and updates the transition counts of that row and
    /// column (O(width/64 + height)).
    pub fn set(&mut self, row: usize, col: usize, value: bool) -> Result<(), PatternError> {
        if row >= self.height || col >= self.width {
            return Err(PatternError::OutOfRange { row, col });
        }
        if self.bit(row, col) != value {
            self.set_raw(row, col, value);
            self.rebuild_row(row);
            self.rebuild_col(col);
        }
        Ok(())
    }

    #[inline(always)]
    fn set_raw(&mut self, i: usize, j: usize, v: bool) {
        let w = &mut self.bits[i * self.words_per_row + (j >> 6)];
        let m = 1u64 << (j & 63);
        if v {
            *w |= m;
        } else {
            *w &= !m;
        }
    }

    /// The transposed pattern (rows ↔ columns): converts textile drafts with warp ends in
    /// columns (model.md §3.1).
    pub fn transpose(&self) -> Self {
        let mut p = Self::zeros(self.height, self.width).expect("same sizes");
        for i in 0..self.height {
            for j in 0..self.width {
                if self.bit(i, j) {
                    p.set_raw(j, i, true);
                }
            }
        }
        p.rebuild_counts();
        p
    }

    /// The complement (every cell flipped): the same cloth seen from the back, or the other
    /// face of a twill/satin.
    pub fn complement(&self) -> Self {
        let mut p = self.clone();
        let tail = low_mask(self.width - 64 * (self.words_per_row - 1));
        for i in 0..self.height {
            let row = &mut p.bits[i * self.words_per_row..(i + 1) * self.words_per_row];
            for w in row.iter_mut() {
                *w = !*w;
            }
            row[self.words_per_row - 1] &= tail;
        }
        // Transition counts are unchanged by complementing.
        p
    }

    /// Heap bytes held: bits plus transition counts.
    pub fn memory_bytes(&self) -> usize {
        self.bits.len() * 8 + self.row_prefix.len() * 2 + self.col_prefix.len() * 2
    }

    /// Heap bytes of the bits alone (the baseline for the ≤ 25 % count overhead).
    pub fn bit_bytes(&self) -> usize {
        self.bits.len() * 8
    }

    // ----- transition counts (model.md §3.6 storage note) -----

    /// Transition word `w` of row `i`: bit `b` set iff `P[i][k] ≠ P[i][(k+1) mod W]` for
    /// `k = 64w + b < W`.
    #[inline(always)]
    fn row_diff_word(&self, i: usize, w: usize) -> u64 {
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

    fn rebuild_row(&mut self, i: usize) {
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

    fn rebuild_col(&mut self, j: usize) {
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

    fn rebuild_counts(&mut self) {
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

    // ----- weavability (model.md §11.3) -----

    /// Longest cyclic run of equal cells in row `i` (`width` if the row is constant).
    fn row_longest_run(&self, i: usize) -> usize {
        let mut first: Option<usize> = None;
        let mut prev = 0usize;
        let mut best = 0usize;
        for w in 0..self.words_per_row {
            let mut d = self.row_diff_word(i, w);
            while d != 0 {
                let k = 64 * w + d.trailing_zeros() as usize;
                match first {
                    None => first = Some(k),
                    Some(_) => best = best.max(k - prev),
                }
                prev = k;
                d &= d - 1;
            }
        }
        match first {
            None => self.width,
            Some(f) => best.max(f + self.width - prev),
        }
    }

    /// Longest cyclic run of equal cells in column `j` (`height` if constant).
    fn col_longest_run(&self, j: usize) -> usize {
        let mut first: Option<usize> = None;
        let mut prev = 0usize;
        let mut best = 0usize;
        for r in 0..self.height {
            let nr = if r + 1 == self.height { 0 } else { r + 1 };
            if self.bit(r, j) != self.bit(nr, j) {
                match first {
                    None => first = Some(r),
                    Some(_) => best = best.max(r - prev),
                }
                prev = r;
            }
        }
        match first {
            None => self.height,
            Some(f) => best.max(f + self.height - prev),
        }
    }

    /// Rows and columns that never interlace and the longest cyclic floats (model.md §11.3).
    pub fn weavability(&self) -> WeavabilityReport {
        let rows_without_interlacing = (0..self.height)
            .filter(|&i| self.row_transitions(i) == 0)
            .collect();
        let cols_without_interlacing = (0..self.width)
            .filter(|&j| self.col_transitions(j) == 0)
            .collect();
        let longest_float_row = (0..self.height)
            .map(|i| self.row_longest_run(i))
            .max()
            .unwrap_or(0);
        let longest_float_col = (0..self.width)
            .map(|j| self.col_longest_run(j))
            .max()
            .unwrap_or(0);
        WeavabilityReport {
            rows_without_interlacing,
            cols_without_interlacing,
            longest_float_row,
            longest_float_col,
        }
    }

    /// Caps floats at `max` cells: repeatedly flips the middle cell of every cyclic run longer
    /// than `max` in rows, then columns, until no run is longer (model.md §11.3); when the middle
    /// cell's flip would create a float longer than `max` across the line, the nearest cell that
    /// does not is flipped instead. Returns the number of flipped cells. Bounded: at most 64
    /// passes; a greedy repair, so very tight caps (2) may fail with
    /// [`PatternError::FloatCapNotReached`]. A constant row or column is split too, so the
    /// result interlaces everywhere on success.
    pub fn cap_floats(&mut self, max: usize) -> Result<usize, PatternError> {
        if max < 2 {
            return Err(PatternError::BadFloatCap { max });
        }
        let mut flips = 0usize;
        for _ in 0..64 {
            let mut changed = false;
            for i in 0..self.height {
                changed |= self.cap_line(max, true, i, &mut flips);
            }
            for j in 0..self.width {
                changed |= self.cap_line(max, false, j, &mut flips);
            }
            if !changed {
                break;
            }
        }
        self.rebuild_counts();
        let report = self.weavability();
        if report.longest_float_row > max || report.longest_float_col > max {
            return Err(PatternError::FloatCapNotReached {
                max,
                longest_row: report.longest_float_row,
                longest_col: report.longest_float_col,
            });
        }
        Ok(flips)
    }

    /// Length of the run through cell `(i, j)` across a row (`is_row`: along its column) if the
    /// cell were flipped.
    fn cross_run_if_flipped(&self, is_row: bool, (i, j): (usize, usize)) -> usize {
        let v = !self.bit(i, j);
        let n = if is_row { self.height } else { self.width };
        let cell = |k: usize| {
            if is_row {
                self.bit(k % n, j)
            } else {
                self.bit(i, k % n)
            }
        };
        let pos = if is_row { i } else { j };
        let mut len = 1;
        while len < n && cell(pos + len) == v {
            len += 1;
        }
        let mut back = 1;
        while len < n && cell(pos + n - back) == v {
            len += 1;
            back += 1;
        }
        len
    }

    /// Splits the runs longer than `max` of one cyclic line (row `idx` if `is_row`, else column
    /// `idx`); returns whether anything changed.
    fn cap_line(&mut self, max: usize, is_row: bool, idx: usize, flips: &mut usize) -> bool {
        let n = if is_row { self.width } else { self.height };
        let at = |k: usize| if is_row { (idx, k % n) } else { (k % n, idx) };
        let mut changed = false;
        // Each flip splits a run (the picked cell has equal neighbours), so at most n flips.
        for _ in 0..=n {
            let cell = |p: &Self, k: usize| {
                let (i, j) = at(k);
                p.bit(i, j)
            };
            // Start of some run: a cell whose predecessor differs; none: a constant line.
            let found = match (0..n).find(|&k| cell(self, k) != cell(self, k + n - 1)) {
                None => (n > max).then_some((0, n)),
                Some(start) => {
                    let mut found = None;
                    let end = start + n;
                    let mut k = start;
                    while k < end {
                        let v = cell(self, k);
                        let mut e = k + 1;
                        while e < end && cell(self, e) == v {
                            e += 1;
                        }
                        if e - k > max {
                            found = Some((k, e - k));
                            break;
                        }
                        k = e;
                    }
                    found
                }
            };
            match found {
                None => return changed,
                Some((k, len)) => {
                    // The middle cell, unless flipping it would make a float longer than `max`
                    // across this line; then the nearest cell that does not (if any).
                    let mid = len / 2;
                    let mut pick = mid;
                    for off in 0..len {
                        let cand = [mid + off, mid.wrapping_sub(off)];
                        if let Some(&c) = cand.iter().find(|&&c| {
                            c >= 1
                                && c < len - 1
                                && self.cross_run_if_flipped(is_row, at(k + c)) <= max
                        }) {
                            pick = c;
                            break;
                        }
                        if off > mid {
                            break;
                        }
                    }
                    let (i, j) = at(k + pick);
                    let v = self.bit(i, j);
                    self.set_raw(i, j, !v);
                    *flips += 1;
                    changed = true;
                }
            }
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_match_model_11_1() {
        let rows = |p: &WeavePattern| {
            (0..p.height())
                .map(|i| {
                    (0..p.width())
                        .map(|j| if p.get(i as i64, j as i64) { '1' } else { '0' })
                        .collect::<alloc::string::String>()
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        assert_eq!(rows(&WeavePattern::plain()), "10 01");
        assert_eq!(
            rows(&WeavePattern::basket(2).unwrap()),
            "1100 1100 0011 0011"
        );
        let t21 = WeavePattern::twill(2, 1, 1, Face::Warp).unwrap();
        assert_eq!(rows(&t21), "110 011 101");
        assert_eq!(
            WeavePattern::twill(2, 1, 1, Face::Weft).unwrap(),
            t21.complement()
        );
        assert_eq!(
            rows(&WeavePattern::twill(3, 1, 1, Face::Warp).unwrap()),
            "1110 0111 1011 1101"
        );
        assert_eq!(
            rows(&WeavePattern::twill(2, 2, 1, Face::Warp).unwrap()),
            "1100 0110 0011 1001"
        );
        let s5 = WeavePattern::satin(5, 2, Face::Warp).unwrap();
        assert_eq!(rows(&s5), "01111 11011 11110 10111 11101");
        assert_eq!(
            WeavePattern::satin(5, 2, Face::Weft).unwrap(),
            s5.complement()
        );
        assert_eq!(
            rows(&WeavePattern::satin(8, 3, Face::Warp).unwrap()),
            "01111111 11101111 11111101 10111111 11110111 11111110 11011111 11111011"
        );
    }
}

// serde (feature `serde`): the `Serialize` / `Deserialize` impls are in `pattern_serde.rs`.
