//! The reference's own centrelines: the C1 cosine rule of docs/model.md §3.2 evaluated straight from the
//! pattern bits, and the closest point of one centreline to a point (a few safeguarded Newton
//! steps per cell piece).
//!
//! This is written independently of `weave::profile` on purpose (a test checks that the two
//! agree): the tubes share the model's centrelines by design, so they validate the *surface
//! approximation* (mapping, yarn tops, parallax), not the centreline shape itself.

use crate::math::f64::{acos, cos, floor, sin, sqrt};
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
    /// [`Along::closest`] without sampling: on each piece overlapping the window
    /// `[pa − w, pa + w]`, `D''` (`D(ξ) = (ξ − pa)² + (h − pz)²`) is a concave quadratic in
    /// `c = cos(f (ξ − start))` and `c` is monotone, so `D''` changes sign at most twice, at
    /// roots found in closed form ([`convex_cuts`]). Between them `D'` is monotone: every
    /// local minimum of `D` is the one root of `D'` on a segment where `D'` increases and
    /// changes sign (safeguarded Newton), or an end of the window or of a piece. The lowest of
    /// those is the closest point, the same as [`Along::closest`]'s (tests) on the windows
    /// it is used with: half-widths within the tube radius (tube points). On the wider windows
    /// of the signed distance it can miss the closest point (the brute-force distance test
    /// fails with it), so the distance keeps [`Along::closest`].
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
        let mut best: Option<(f64, f64, Piece)> = None;
        let mut best_d2 = w * w;
        for k in k0..=k1 {
            let piece = self.piece(bits, family, id, k);
            let a = lo.max(piece.start);
            let b = hi.min(piece.start + d);
            if a > b {
                continue;
            }
            let mut consider = |xi: f64| {
                let d2 = dist2(&piece, pa, pz, xi);
                if d2 < best_d2 {
                    best_d2 = d2;
                    best = Some((d2, xi, piece));
                }
            };
            if piece.amp == 0.0 {
                consider(pa.clamp(a, b));
                continue;
            }
            consider(a);
            consider(b);
            let g = |xi: f64| {
                let (h, h1, h2) = piece.eval(xi);
                ((xi - pa) + (h - pz) * h1, 1.0 + h1 * h1 + (h - pz) * h2)
            };
            let cuts = convex_cuts(&piece, pz, a, b);
            let mut left = a;
            let (mut g_left, mut gp_left) = g(a);
            for &right in cuts.iter().filter(|&&x| x < b).chain(core::iter::once(&b)) {
                if right <= left {
                    continue;
                }
                let (g_right, gp_right) = g(right);
                // D' increasing here (D'' > 0 inside the segment) and crossing zero.
                if gp_left + gp_right > 0.0 && g_left < 0.0 && g_right > 0.0 {
                    consider(newton_min(
                        &piece,
                        pa,
                        pz,
                        0.5 * (left + right),
                        left,
                        right,
                    ));
                }
                (left, g_left, gp_left) = (right, g_right, gp_right);
            }
        }
        best
    }
}

/// The points of `(a, b)` (a part of `piece`, `amp ≠ 0`) where `D''` changes sign, in order
/// (unused slots `+∞`). With `c = cos(f (ξ − start))`, `h − pz = m + amp c` (`m = mid − pz`),
/// `h'² = amp² f² (1 − c²)`, `h'' = −amp f² c`: `D'' = 1 + K (1 − 2c²) − amp f² m c`
/// (`K = amp² f²`), zero at the roots of `2K c² + amp f² m c − (1 + K)`, two real roots of
/// opposite signs; `ξ = start + acos(c)/f` for those in `[−1, 1]`.
#[inline]
fn convex_cuts(piece: &Piece, pz: f64, a: f64, b: f64) -> [f64; 2] {
    let f2 = piece.freq * piece.freq;
    let k = piece.amp * piece.amp * f2;
    let (qa, qb, qc) = (2.0 * k, piece.amp * f2 * (piece.mid - pz), -(1.0 + k));
    let disc = sqrt(qb * qb - 4.0 * qa * qc);
    let mut out = [f64::INFINITY; 2];
    let mut n = 0;
    for c in [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)] {
        if (-1.0..=1.0).contains(&c) {
            let xi = piece.start + acos(c) / piece.freq;
            if xi > a && xi < b {
                out[n] = xi;
                n += 1;
            }
        }
    }
    if out[0] > out[1] {
        out.swap(0, 1);
    }
    out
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
