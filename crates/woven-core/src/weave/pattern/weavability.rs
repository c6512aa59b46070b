//! Weavability of a [`WeavePattern`] (docs/model.md §11.3): rows and columns that never interlace fall
//! apart, long floats snag; [`WeavePattern::cap_floats`] repairs the floats.

use super::{PatternError, WeavePattern};
use alloc::vec::Vec;

/// Weavability of a pattern (docs/model.md §11.3): rows/columns that never interlace fall apart, long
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

impl WeavePattern {
    /// Longest cyclic run of equal cells in row `i` (`width` if the row is constant).
    fn row_longest_run(&self, i: usize) -> usize {
        let mut first: Option<usize> = None;
        let mut prev = 0usize;
        let mut best = 0usize;
        for w in 0..self.bits.words_per_row {
            let mut d = self.bits.row_diff_word(i, w);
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
            None => self.width(),
            Some(f) => best.max(f + self.width() - prev),
        }
    }

    /// Longest cyclic run of equal cells in column `j` (`height` if constant).
    fn col_longest_run(&self, j: usize) -> usize {
        let mut first: Option<usize> = None;
        let mut prev = 0usize;
        let mut best = 0usize;
        for r in 0..self.height() {
            let nr = if r + 1 == self.height() { 0 } else { r + 1 };
            if self.bit(r, j) != self.bit(nr, j) {
                match first {
                    None => first = Some(r),
                    Some(_) => best = best.max(r - prev),
                }
                prev = r;
            }
        }
        match first {
            None => self.height(),
            Some(f) => best.max(f + self.height() - prev),
        }
    }

    /// Rows and columns that never interlace and the longest cyclic floats (docs/model.md §11.3).
    pub fn weavability(&self) -> WeavabilityReport {
        let rows_without_interlacing = (0..self.height())
            .filter(|&i| self.row_transitions(i) == 0)
            .collect();
        let cols_without_interlacing = (0..self.width())
            .filter(|&j| self.col_transitions(j) == 0)
            .collect();
        let longest_float_row = (0..self.height())
            .map(|i| self.row_longest_run(i))
            .max()
            .unwrap_or(0);
        let longest_float_col = (0..self.width())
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
    /// than `max` in rows, then columns, until no run is longer (docs/model.md §11.3); when the middle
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
            for i in 0..self.height() {
                changed |= self.cap_line(max, true, i, &mut flips);
            }
            for j in 0..self.width() {
                changed |= self.cap_line(max, false, j, &mut flips);
            }
            if !changed {
                break;
            }
        }
        self.transitions.rebuild(&self.bits);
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
        let n = if is_row { self.height() } else { self.width() };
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
        let n = if is_row { self.width() } else { self.height() };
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
                    self.bits.set(i, j, !v);
                    *flips += 1;
                    changed = true;
                }
            }
        }
        changed
    }
}
