//! The reference's own centrelines: the C1 cosine rule of docs/model.md §3.2 evaluated straight from the
//! pattern bits, and the closest point of one centreline to a point (a few safeguarded Newton
//! steps per cell piece).
//!
//! This is written independently of `weave::profile` on purpose (a test checks that the two
//! agree): the tubes share the model's centrelines by design, so they validate the *surface
//! approximation* (mapping, yarn tops, parallax), not the centreline shape itself.

use crate::math::f64::{cos, floor, sin};
use crate::weave::hit::YarnFamily;
use alloc::vec::Vec;
use core::f64::consts::PI;

/// The pattern bits, bit-packed per row (rows = warps, columns = wefts, 1 = warp over weft,
/// docs/model.md §3.1). A private copy, so the reference does not depend on how `WeavePattern` stores
/// its bits beyond `get`.
#[derive(Clone, Debug)]
pub(crate) struct Bits {
    width: usize,
    height: usize,
    words_per_row: usize,
    words: Vec<u64>,
}

impl Bits {
    /// Packs `f(row, col)` for `row < height`, `col < width` (both non-zero, checked by the
    /// caller).
    pub(crate) fn from_fn(height: usize, width: usize, f: impl Fn(usize, usize) -> bool) -> Bits {
        let words_per_row = width.div_ceil(64);
        let mut words = alloc::vec![0u64; words_per_row * height];
        for r in 0..height {
            for c in 0..width {
                if f(r, c) {
                    words[r * words_per_row + c / 64] |= 1u64 << (c % 64);
                }
            }
        }
        Bits {
            width,
            height,
            words_per_row,
            words,
        }
    }

    /// Number of columns (wefts per tile).
    #[inline]
    pub(crate) fn width(&self) -> usize {
        self.width
    }

    /// Number of rows (warps per tile).
    #[inline]
    pub(crate) fn height(&self) -> usize {
        self.height
    }

    /// `P[row][col]` with both indices reduced by Euclidean modulo (any global index works).
    #[inline]
    pub(crate) fn get(&self, row: i64, col: i64) -> bool {
        let r = row.rem_euclid(self.height as i64) as usize;
        let c = col.rem_euclid(self.width as i64) as usize;
        (self.words[r * self.words_per_row + c / 64] >> (c % 64)) & 1 == 1
    }

    /// `q_k = ±1`: +1 when yarn `id` of `family` is on top at its crossing `k` (docs/model.md §3.2,
    /// §3.3: warp `i` reads row `i`, weft `j` reads column `j` complemented).
    #[inline]
    pub(crate) fn q(&self, family: YarnFamily, id: i64, k: i64) -> f64 {
        let over = match family {
            YarnFamily::Warp => self.get(id, k),
            YarnFamily::Weft => !self.get(k, id),
        };
        if over { 1.0 } else { -1.0 }
    }
}

/// One piece of a centreline between two neighbouring cell centres (docs/model.md §3.2):
/// `h(ξ) = mid + amp · cos(π τ)`, `τ = ξ/Δ − ½ − k ∈ [0, 1)`, in world units.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    /// Start of the piece (world, along the yarn): `(k + ½) Δ`.
    pub start: f64,
    /// `A (q_k + q_{k+1}) / 2`.
    pub mid: f64,
    /// `A (q_k − q_{k+1}) / 2` (0 on a plateau).
    pub amp: f64,
    /// `π / Δ`.
    pub freq: f64,
}

impl Piece {
    /// Height, slope and curvature term `(h, h', h'')` at `ξ` (world units).
    #[inline]
    pub(crate) fn eval(&self, xi: f64) -> (f64, f64, f64) {
        if self.amp == 0.0 {
            return (self.mid, 0.0, 0.0);
        }
        let ph = (xi - self.start) * self.freq;
        let (s, c) = (sin(ph), cos(ph));
        (
            self.mid + self.amp * c,
            -self.amp * self.freq * s,
            -self.amp * self.freq * self.freq * c,
        )
    }
}

/// Geometry of one family's centrelines: spacing along the yarn and the amplitude `A`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Along {
    /// Cell size along the yarn (world): `Δ_U` for warps, `Δ_V` for wefts.
    pub spacing: f64,
    /// Centreline amplitude `A` (world), docs/model.md §3.3.
    pub amplitude: f64,
}

/// Samples per cell used to bracket the local minima of the squared distance before Newton.
const SAMPLES_PER_CELL: f64 = 8.0;
/// Upper bound on safeguarded Newton iterations per bracket.
const NEWTON_ITERS: usize = 24;
/// Capacity of the per-piece sample buffer (`SAMPLES_PER_CELL + 2`).
const MAX_SAMPLES: usize = 10;

impl Along {
    /// The piece of yarn `(family, id)` that contains `ξ` (world, along the yarn).
    #[inline]
    pub(crate) fn piece_at(&self, bits: &Bits, family: YarnFamily, id: i64, xi: f64) -> Piece {
        let k = floor(xi / self.spacing - 0.5) as i64;
        self.piece(bits, family, id, k)
    }

    /// Piece `k` (between cell centres `k + ½` and `k + 3/2`) of yarn `(family, id)`.
    #[inline]
    pub(crate) fn piece(&self, bits: &Bits, family: YarnFamily, id: i64, k: i64) -> Piece {
        let q0 = bits.q(family, id, k);
        let q1 = bits.q(family, id, k + 1);
        Piece {
            start: (k as f64 + 0.5) * self.spacing,
            mid: 0.5 * (q0 + q1) * self.amplitude,
            amp: 0.5 * (q0 - q1) * self.amplitude,
            freq: PI / self.spacing,
        }
    }

    /// The closest point of the (planar) centreline of yarn `(family, id)` to the point
    /// `(pa, pz)` of its plane (`pa` along the yarn, `pz` height), searched only over
    /// `ξ ∈ [pa − w, pa + w]`. Returns `(squared distance, ξ, piece)` when that distance is
    /// below `w²` (any closer point must lie in the window), else `None`.
    ///
    /// Per piece overlapping the window: plateaus in closed form; cosine pieces sampled at
    /// 8 points per cell, then safeguarded Newton (bisection fallback) on
    /// `D'(ξ)/2 = (ξ − pa) + (h − pz) h'` from every discrete local minimum, resampled twice
    /// more where a sample bracket holds several critical points (points farther from the
    /// centreline than its radius of curvature, e.g. on the ring of a touching yarn under a
    /// crest, see two minima). Agrees with a 1e-3-grid brute force to ~1e-6 (tests).
    pub(crate) fn closest(
        &self,
        bits: &Bits,
        family: YarnFamily,
        id: i64,
        pa: f64,
        pz: f64,
        w: f64,
    ) -> Option<(f64, f64, Piece)> {
        let lo = pa - w;
        let hi = pa + w;
        let d = self.spacing;
        let k0 = floor(lo / d - 0.5) as i64;
        let k1 = floor(hi / d - 0.5) as i64;
        let mut best: Option<(f64, f64, Piece)> = None;
        let mut best_d2 = w * w;
        let mut consider = |d2: f64, xi: f64, piece: Piece, best_d2: &mut f64| {
            if d2 < *best_d2 {
                *best_d2 = d2;
                best = Some((d2, xi, piece));
            }
        };
        for k in k0..=k1 {
            let piece = self.piece(bits, family, id, k);
            let a = lo.max(piece.start);
            let b = hi.min(piece.start + d);
            if a > b {
                continue;
            }
            let dist2 = |xi: f64| dist2(&piece, pa, pz, xi);
            if piece.amp == 0.0 {
                let xi = pa.clamp(a, b);
                consider(dist2(xi), xi, piece, &mut best_d2);
                continue;
            }
            // Quick reject: the piece's heights lie in [mid − |amp|, mid + |amp|].
            let dz = (pz - piece.mid).abs() - piece.amp.abs();
            if dz > 0.0 && dz * dz >= best_d2 {
                continue;
            }
            // At most one cell per piece: n <= SAMPLES_PER_CELL + 2 samples.
            let n = (((b - a) / d * SAMPLES_PER_CELL) as usize + 2).min(MAX_SAMPLES);
            let step = (b - a) / (n - 1) as f64;
            let mut xs = [0.0f64; MAX_SAMPLES];
            let mut ds = [0.0f64; MAX_SAMPLES];
            for m in 0..n {
                let x = if m == n - 1 { b } else { a + step * m as f64 };
                xs[m] = x;
                ds[m] = dist2(x);
                consider(ds[m], x, piece, &mut best_d2);
            }
            for m in 0..n {
                let left = if m == 0 { f64::INFINITY } else { ds[m - 1] };
                let right = if m + 1 == n { f64::INFINITY } else { ds[m + 1] };
                if ds[m] <= left && ds[m] <= right {
                    let blo = if m == 0 { a } else { xs[m - 1] };
                    let bhi = if m + 1 == n { b } else { xs[m + 1] };
                    let xi = refine_min(&piece, pa, pz, xs[m], blo, bhi, 2);
                    consider(dist2(xi), xi, piece, &mut best_d2);
                }
            }
        }
        best
    }
}

impl Along {
    /// [`Along::closest`] by one safeguarded Newton solve where that is exact: when
    /// `D(ξ) = (ξ − pa)² + (h − pz)²` is convex on the window `[pa − w, pa + w]` (`D'' > 0`,
    /// tested exactly per piece, [`convex`]), `D'` increases over the whole window (it is
    /// continuous across pieces, the centreline being C1), so its one root is the minimiser.
    /// Points on the outer side of a bend or within its radius of curvature pass; the others
    /// (under the crest of a touching yarn) fall back to [`Along::closest`]. Same result.
    pub(crate) fn closest_fast(
        &self,
        bits: &Bits,
        family: YarnFamily,
        id: i64,
        pa: f64,
        pz: f64,
        w: f64,
    ) -> Option<(f64, f64, Piece)> {
        let (lo, hi) = (pa - w, pa + w);
        let d = self.spacing;
        let k0 = floor(lo / d - 0.5) as i64;
        let k1 = floor(hi / d - 0.5) as i64;
        // At most two pieces for a window of one spacing or less.
        if k1 - k0 > 1 {
            return self.closest(bits, family, id, pa, pz, w);
        }
        let p0 = self.piece(bits, family, id, k0);
        let p1 = if k1 == k0 {
            p0
        } else {
            self.piece(bits, family, id, k1)
        };
        let part = |p: &Piece| (lo.max(p.start), hi.min(p.start + d));
        let ((a0, b0), (a1, b1)) = (part(&p0), part(&p1));
        if !(convex(&p0, pz, a0, b0) && (k1 == k0 || convex(&p1, pz, a1, b1))) {
            return self.closest(bits, family, id, pa, pz, w);
        }
        let eval = |xi: f64| {
            let piece = if xi < p1.start { p0 } else { p1 };
            let (h, h1, h2) = piece.eval(xi);
            (
                (xi - pa) + (h - pz) * h1,
                1.0 + h1 * h1 + (h - pz) * h2,
                piece,
            )
        };
        let (glo, _, _) = eval(lo);
        let (ghi, _, _) = eval(hi);
        let xi = if glo >= 0.0 {
            lo
        } else if ghi <= 0.0 {
            hi
        } else {
            let (mut a, mut b) = (lo, hi);
            let mut x = pa;
            let tol = 1e-13 * (1.0 + pa.abs());
            for _ in 0..NEWTON_ITERS {
                let (g, gp, _) = eval(x);
                if g == 0.0 {
                    break;
                }
                if g < 0.0 {
                    a = x;
                } else {
                    b = x;
                }
                let newton = x - g / gp;
                let next = if gp > 0.0 && newton > a && newton < b {
                    newton
                } else {
                    0.5 * (a + b)
                };
                let moved = (next - x).abs();
                x = next;
                if moved < tol || b - a < tol {
                    break;
                }
            }
            x
        };
        let piece = eval(xi).2;
        let d2 = dist2(&piece, pa, pz, xi);
        (d2 < w * w).then_some((d2, xi, piece))
    }
}

/// Whether `D'' = 1 + h'² + (h − pz) h'' > 0` on the part `[a, b]` of `piece` (`a ≤ b`, or
/// the piece does not meet the window: true). With `c = cos(f (ξ − start))`, `h − pz = m + amp c`
/// (`m = mid − pz`), `h' ² = amp² f² (1 − c²)`, `h'' = −amp f² c`:
/// `D'' = 1 + amp² f² (1 − 2c²) − amp f² m c`, a concave quadratic in `c`, and `c` is monotone
/// on a piece, so `D''` is smallest at `a` or `b`: the test is exact.
#[inline]
fn convex(piece: &Piece, pz: f64, a: f64, b: f64) -> bool {
    if piece.amp == 0.0 || a > b {
        return true;
    }
    let f2 = piece.freq * piece.freq;
    let k = piece.amp * piece.amp * f2;
    let km = piece.amp * f2 * (piece.mid - pz);
    let dd = |xi: f64| {
        let c = cos((xi - piece.start) * piece.freq);
        1.0 + k * (1.0 - 2.0 * c * c) - km * c
    };
    dd(a).min(dd(b)) > 1e-9
}

/// Squared planar distance `D(ξ) = (ξ − pa)² + (h(ξ) − pz)²` on one piece.
#[inline]
fn dist2(piece: &Piece, pa: f64, pz: f64, xi: f64) -> f64 {
    let (h, _, _) = piece.eval(xi);
    (xi - pa) * (xi - pa) + (h - pz) * (h - pz)
}

/// The minimiser of `D` on `[lo, hi]` around the discrete minimum `x0` (`D(x0) ≤ D(lo), D(hi)`
/// from the sampling). With a clean bracket (`D'(lo) < 0 < D'(hi)`): safeguarded Newton.
/// Otherwise the interval holds more than one critical point (a point beyond the centreline's
/// radius of curvature sees two nearby minima): it is resampled at 9 points and every discrete
/// minimum refined again (`depth` levels), keeping the lowest `D`.
fn refine_min(piece: &Piece, pa: f64, pz: f64, x0: f64, lo: f64, hi: f64, depth: u32) -> f64 {
    let f = |xi: f64| {
        let (h, h1, _) = piece.eval(xi);
        (xi - pa) + (h - pz) * h1
    };
    if f(lo) < 0.0 && f(hi) > 0.0 {
        return newton_min(piece, pa, pz, x0, lo, hi);
    }
    let mut best = x0;
    let mut best_d = dist2(piece, pa, pz, x0);
    if depth == 0 {
        return best;
    }
    const N: usize = 9;
    let mut xs = [0.0f64; N];
    let mut ds = [0.0f64; N];
    for k in 0..N {
        xs[k] = if k == N - 1 {
            hi
        } else {
            lo + (hi - lo) * k as f64 / (N - 1) as f64
        };
        ds[k] = dist2(piece, pa, pz, xs[k]);
    }
    for k in 0..N {
        let left = if k == 0 { f64::INFINITY } else { ds[k - 1] };
        let right = if k + 1 == N { f64::INFINITY } else { ds[k + 1] };
        if ds[k] <= left && ds[k] <= right {
            let a = if k == 0 { lo } else { xs[k - 1] };
            let b = if k + 1 == N { hi } else { xs[k + 1] };
            let x = refine_min(piece, pa, pz, xs[k], a, b, depth - 1);
            let d = dist2(piece, pa, pz, x);
            if d < best_d {
                best_d = d;
                best = x;
            }
        }
    }
    best
}

/// Safeguarded Newton for the minimum of `D` in a clean bracket `D'(lo) < 0 < D'(hi)`,
/// starting at `x0`: Newton steps on `D'/2 = (ξ − pa) + (h − pz) h'`, bisection whenever Newton
/// leaves the bracket or `D'' ≤ 0`.
fn newton_min(piece: &Piece, pa: f64, pz: f64, x0: f64, lo: f64, hi: f64) -> f64 {
    let g = |xi: f64| {
        let (h, h1, h2) = piece.eval(xi);
        ((xi - pa) + (h - pz) * h1, 1.0 + h1 * h1 + (h - pz) * h2)
    };
    let (mut lo, mut hi) = (lo, hi);
    let mut x = x0.clamp(lo, hi);
    let tol = 1e-13 * (1.0 + pa.abs());
    for _ in 0..NEWTON_ITERS {
        let (f, fp) = g(x);
        if f == 0.0 {
            return x;
        }
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - f / fp;
        let next = if fp > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let moved = (next - x).abs();
        x = next;
        if moved < tol || hi - lo < tol {
            break;
        }
    }
    x
}
