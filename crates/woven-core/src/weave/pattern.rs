//! The binary weave matrix (docs/model.md §3.1, §11; paper §4.1).
//!
//! Row `i` is warp `i` (a V-band, running along U), column `j` is weft `j` (a U-band, running along
//! V); `1` means **warp over weft** at that crossing. The warp's over/under sequence is row `i`
//! read along U; the weft's is column `j` read along V, complemented.
//!
//! Storage: the bits, row-major, each row padded to whole 64-bit words, plus small prefix counts
//! of *transitions* (cells whose yarn changes from over to under or back before the next cell,
//! cyclically) so that the arc length of docs/model.md §3.6 is O(1) for any row or column without
//! per-yarn float tables. The counts cost 6.25 % (rows, plus one total per row) + 12.5 % (columns) of the bits, at most
//! 18.75 % together for large patterns (plus rounding for tiny ones).

use alloc::vec::Vec;
use core::fmt;

mod bits;
#[cfg(feature = "serde")]
pub(crate) mod serialize;
mod transitions;
pub(crate) mod weavability;

use bits::{BitMatrix, low_mask};
use transitions::Transitions;

/// Largest accepted width or height (wefts or warps per tile).
pub const MAX_SIDE: usize = 32768;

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
    /// (docs/model.md §11.2).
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

impl core::error::Error for PatternError {}

/// Which yarn family shows on the face of a twill or satin (docs/model.md §11.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Face {
    /// Warp-faced: the generator's matrix as written (long warp floats on the front).
    Warp,
    /// Weft-faced: the complement (long weft floats on the front).
    Weft,
}

/// A bit-packed binary weave matrix (`height` rows = warps, `width` columns = wefts, 1 = warp
/// over weft), docs/model.md §3.1.
#[derive(Clone, PartialEq, Eq)]
pub struct WeavePattern {
    bits: BitMatrix,
    transitions: Transitions,
}

impl fmt::Debug for WeavePattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "WeavePattern({} x {}", self.height(), self.width())?;
        if self.width() * self.height() <= 256 {
            f.write_str(":")?;
            for i in 0..self.height() {
                f.write_str(" ")?;
                for j in 0..self.width() {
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
        for i in 0..self.height() {
            for j in 0..self.width() {
                f.write_str(if self.bit(i, j) { "1" } else { "0" })?;
            }
            f.write_str("\n")?;
        }
        Ok(())
    }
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

    /// The pattern of `bits`, with its transition counts.
    fn from_bits(bits: BitMatrix) -> Self {
        let transitions = Transitions::new(&bits);
        WeavePattern { bits, transitions }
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
        let mut bits = BitMatrix::zeros(width, height);
        for (i, r) in rows.iter().enumerate() {
            for (j, &v) in r.as_ref().iter().enumerate() {
                bits.set(i, j, v == 1);
            }
        }
        Ok(Self::from_bits(bits))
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
        Self::check_size(width, height)?;
        let mut bits = BitMatrix::zeros(width, height);
        for i in 0..height {
            for j in 0..width {
                if f(i, j) {
                    bits.set(i, j, true);
                }
            }
        }
        Ok(Self::from_bits(bits))
    }

    /// Plain weave 1/1 (2×2, `10 01`), docs/model.md §11.1.
    pub fn plain() -> Self {
        Self::basket(1).expect("matt 1 is legal")
    }

    /// Basket / matt `n` (size `2n × 2n`): `P[i][j] = 1 ⇔ ⌊i/n⌋ + ⌊j/n⌋` even (docs/model.md §11.2).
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
    /// `P[i][j] = 1 ⇔ ((j − shift·i) mod n) < up` (docs/model.md §11.2); [`Face::Weft`] returns the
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
    /// complement (docs/model.md §11.2).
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
        self.bits.width
    }

    /// Number of rows (= warps per tile).
    #[inline(always)]
    pub fn height(&self) -> usize {
        self.bits.height
    }

    /// `P[i][j]` for in-range indices (no reduction).
    #[inline(always)]
    fn bit(&self, i: usize, j: usize) -> bool {
        self.bits.bit(i, j)
    }

    /// `P[row][col]`, both indices reduced with the Euclidean modulo (any `i64` works, the
    /// pattern tiles the plane).
    #[inline(always)]
    pub fn get(&self, row: i64, col: i64) -> bool {
        let i = reduce(row, self.height());
        let j = reduce(col, self.width());
        self.bit(i, j)
    }

    /// Warp `i`'s over/under bits at the `N` consecutive crossings `k0, k0 + 1, …`
    /// ([`Self::warp_over`] of each): one reduction of each index, then steps with a wrap
    /// instead of a reduction per bit.
    #[inline(always)]
    pub fn warp_over_run<const N: usize>(&self, i: i64, k0: i64) -> [bool; N] {
        let (width, words) = (self.bits.width, &self.bits.words);
        let row = reduce(i, self.bits.height) * self.bits.words_per_row;
        let mut j = reduce(k0, width);
        if N <= 64 && j + N <= width && (j & 63) + N <= 64 {
            // All in one word: one load.
            let w = words[row + (j >> 6)] >> (j & 63);
            return core::array::from_fn(|t| (w >> t) & 1 == 1);
        }
        core::array::from_fn(|_| {
            let b = (words[row + (j >> 6)] >> (j & 63)) & 1 == 1;
            j += 1;
            if j == width {
                j = 0;
            }
            b
        })
    }

    /// Weft `j`'s over/under bits at the `N` consecutive crossings `k0, k0 + 1, …`
    /// ([`Self::weft_over`] of each), as [`Self::warp_over_run`].
    #[inline(always)]
    pub fn weft_over_run<const N: usize>(&self, j: i64, k0: i64) -> [bool; N] {
        let (height, wpr, words) = (self.bits.height, self.bits.words_per_row, &self.bits.words);
        let col = reduce(j, self.bits.width);
        let (w, sh) = (col >> 6, col & 63);
        let mut i = reduce(k0, height);
        core::array::from_fn(|_| {
            let b = (words[i * wpr + w] >> sh) & 1 == 0;
            i += 1;
            if i == height {
                i = 0;
            }
            b
        })
    }

    /// Over/under sequence of warp `i` at crossing `k` (`true` = the warp is on top):
    /// `P[i][k]`, indices reduced modulo the tile (docs/model.md §3.3).
    #[inline(always)]
    pub fn warp_over(&self, i: i64, k: i64) -> bool {
        self.get(i, k)
    }

    /// Over/under sequence of weft `j` at crossing `k` (`true` = the weft is on top):
    /// `1 − P[k][j]`, indices reduced modulo the tile (docs/model.md §3.3).
    #[inline(always)]
    pub fn weft_over(&self, j: i64, k: i64) -> bool {
        !self.get(k, j)
    }

    /// Sets `P[row][col]` (in-range indices) and updates the transition counts of that row and
    /// column (O(width/64 + height)).
    pub fn set(&mut self, row: usize, col: usize, value: bool) -> Result<(), PatternError> {
        if row >= self.height() || col >= self.width() {
            return Err(PatternError::OutOfRange { row, col });
        }
        if self.bit(row, col) != value {
            self.bits.set(row, col, value);
            self.transitions.rebuild_row(&self.bits, row);
            self.transitions.rebuild_col(&self.bits, col);
        }
        Ok(())
    }

    /// The transposed pattern (rows ↔ columns): converts textile drafts with warp ends in
    /// columns (docs/model.md §3.1).
    pub fn transpose(&self) -> Self {
        let mut bits = BitMatrix::zeros(self.height(), self.width());
        for i in 0..self.height() {
            for j in 0..self.width() {
                if self.bit(i, j) {
                    bits.set(j, i, true);
                }
            }
        }
        Self::from_bits(bits)
    }

    /// The complement (every cell flipped): the same cloth seen from the back, or the other
    /// face of a twill/satin.
    pub fn complement(&self) -> Self {
        let mut p = self.clone();
        let wpr = self.bits.words_per_row;
        let tail = low_mask(self.width() - 64 * (wpr - 1));
        for i in 0..self.height() {
            let row = &mut p.bits.words[i * wpr..(i + 1) * wpr];
            for w in row.iter_mut() {
                *w = !*w;
            }
            row[wpr - 1] &= tail;
        }
        // Transition counts are unchanged by complementing.
        p
    }

    /// Heap bytes held: bits plus transition counts.
    pub fn memory_bytes(&self) -> usize {
        self.bits.words.len() * 8 + self.transitions.bytes()
    }

    /// Heap bytes of the bits alone (the baseline for the ≤ 25 % count overhead).
    pub fn bit_bytes(&self) -> usize {
        self.bits.words.len() * 8
    }

    /// Number of transition pieces of warp `row` before piece `m` (`0 ≤ m ≤ width`): pieces
    /// `k < m` with `P[row][k] ≠ P[row][(k+1) mod W]`. O(1): one prefix count plus at most four
    /// popcounts. Out-of-range arguments are clamped.
    #[inline]
    pub fn row_transitions_before(&self, row: usize, m: usize) -> u32 {
        self.transitions.row_before(&self.bits, row, m)
    }

    /// Number of transition pieces of weft `col` before piece `m` (`0 ≤ m ≤ height`), the same
    /// for the column and its complement. At most 64 bit reads from the nearer block boundary.
    /// Out-of-range arguments are clamped.
    #[inline]
    pub fn col_transitions_before(&self, col: usize, m: usize) -> u32 {
        self.transitions.col_before(&self.bits, col, m)
    }

    /// Transition pieces per tile of warp `row` (stored: O(1)). Out-of-range rows are clamped.
    #[inline]
    pub fn row_transitions(&self, row: usize) -> u32 {
        self.transitions.row_total(&self.bits, row)
    }

    /// Transition pieces per tile of weft `col`.
    #[inline]
    pub fn col_transitions(&self, col: usize) -> u32 {
        self.col_transitions_before(col, self.height())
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
