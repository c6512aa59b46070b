//! Equal-area cells on the sphere (uniform in `cos θ` × uniform in `φ`) and the pdf integrated
//! per cell by adaptive Gauss–Legendre quadrature.

use crate::bsdf::Bsdf;
use glam::Vec3;
use std::vec::Vec;

/// Gauss–Legendre nodes and weights on `[-1, 1]`, 4 points.
const GL4_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GL4_W: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

#[inline]
fn dir_of(z: f64, phi: f64) -> Vec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

/// How a row of cells is parameterised along `cos θ`: uniformly in `z`, or (the rows touching
/// the poles) in `t = sqrt(1 ∓ z)`, which resolves features within a fraction of a degree of
/// the pole (e.g. a hemisphere boundary tilted by 0.4°).
#[derive(Clone, Copy)]
pub(super) enum RowMap {
    Z,
    North,
    South,
}

impl RowMap {
    /// `(z, dz/da)` at coordinate `a`.
    #[inline]
    fn z(self, a: f64) -> (f64, f64) {
        match self {
            RowMap::Z => (a, 1.0),
            RowMap::North => (1.0 - a * a, 2.0 * a),
            RowMap::South => (-1.0 + a * a, 2.0 * a),
        }
    }
}

/// 4 × 4 Gauss–Legendre estimate over a rectangle, and which values its nodes saw (bit 0: a
/// zero, bit 1: a non-zero; both = [`MIXED`]: a support boundary, e.g. a hemisphere edge or a
/// refraction cut-off, crosses the rectangle).
fn gl_rect<F: Fn(Vec3) -> f64>(f: &F, m: RowMap, a0: f64, a1: f64, p0: f64, p1: f64) -> (f64, u8) {
    let (ac, ah) = (0.5 * (a0 + a1), 0.5 * (a1 - a0));
    let (pc, ph) = (0.5 * (p0 + p1), 0.5 * (p1 - p0));
    let mut s = 0.0;
    let (mut zero, mut nonzero) = (false, false);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..4 {
        let (z, jac) = m.z(ac + ah * GL4_X[i]);
        for j in 0..4 {
            let p = pc + ph * GL4_X[j];
            let v = f(dir_of(z, p));
            if v > 0.0 {
                nonzero = true;
            } else {
                zero = true;
            }
            lo = lo.min(v);
            hi = hi.max(v);
            s += GL4_W[i] * GL4_W[j] * jac * v;
        }
    }
    // Probes just inside the middle of each edge: a jump in a sliver along an edge, which no
    // node reaches, shows as a probe far outside the nodes' range.
    let e = 1e-3;
    let probes = [
        (ac - ah * (1.0 - e), pc),
        (ac + ah * (1.0 - e), pc),
        (ac, pc - ph * (1.0 - e)),
        (ac, pc + ph * (1.0 - e)),
    ];
    let mut jump = false;
    for (a, p) in probes {
        let v = f(dir_of(m.z(a).0, p));
        if v > 0.0 {
            nonzero = true;
        } else {
            zero = true;
        }
        jump |= v > 2.0 * hi || v < 0.5 * lo;
    }
    let bits = if jump {
        MIXED
    } else {
        zero as u8 | (nonzero as u8) << 1
    };
    (s * ah * ph, bits)
}

pub(super) const MIXED: u8 = 3;

/// Levels of subdivision always applied where a jump of the pdf crosses the rectangle (nodes
/// that saw zero and non-zero values, an edge probe far outside the nodes' range, or a neighbour
/// cell whose nodes saw something else): a jump can make the coarse and fine estimates agree by
/// accident, or hide in a sliver next to a cell edge that no node reaches (a grazing
/// rough-dielectric cut-off gave a chi-square p = 1e-54 at 50 `cos` bins and p ≥ 0.39 at 49, 51
/// or 53). Measured in `testing/tests.rs`.
const FORCED_LEVELS_AT_EDGES: u32 = 5;

/// Adaptive integral of `f` over a rectangle in `(a, φ)` (row map `m`; solid angle
/// `dz dφ`). Refines while the error estimate exceeds `tol`, at most `depth` levels; where the
/// nodes straddle a support boundary, at least `forced` levels regardless of the estimate.
#[allow(clippy::too_many_arguments)]
pub(super) fn integrate<F: Fn(Vec3) -> f64>(
    f: &F,
    m: RowMap,
    a0: f64,
    a1: f64,
    p0: f64,
    p1: f64,
    coarse: (f64, u8),
    tol: f64,
    depth: u32,
    forced: u32,
) -> f64 {
    let (am, pm) = (0.5 * (a0 + a1), 0.5 * (p0 + p1));
    let q = [
        gl_rect(f, m, a0, am, p0, pm),
        gl_rect(f, m, am, a1, p0, pm),
        gl_rect(f, m, a0, am, pm, p1),
        gl_rect(f, m, am, a1, pm, p1),
    ];
    let fine: f64 = q.iter().map(|c| c.0).sum();
    let edge = coarse.1 == MIXED || q.iter().any(|c| c.1 == MIXED);
    let forced = if edge { forced } else { 0 };
    if depth == 0 || (forced == 0 && (fine - coarse.0).abs() <= tol) {
        return fine;
    }
    let t = tol * 0.5;
    let fc = forced.saturating_sub(1);
    integrate(f, m, a0, am, p0, pm, q[0], t, depth - 1, fc)
        + integrate(f, m, am, a1, p0, pm, q[1], t, depth - 1, fc)
        + integrate(f, m, a0, am, pm, p1, q[2], t, depth - 1, fc)
        + integrate(f, m, am, a1, pm, p1, q[3], t, depth - 1, fc)
}

/// Row `i` of `cos_bins`: its map and coordinate range.
pub(super) fn row(i: usize, cos_bins: usize) -> (RowMap, f64, f64) {
    let dz = 2.0 / cos_bins as f64;
    let z0 = -1.0 + dz * i as f64;
    let z1 = if i + 1 == cos_bins { 1.0 } else { z0 + dz };
    if i + 1 == cos_bins && cos_bins > 1 {
        (RowMap::North, 0.0, (1.0 - z0).max(0.0).sqrt())
    } else if i == 0 && cos_bins > 1 {
        (RowMap::South, 0.0, (1.0 + z1).max(0.0).sqrt())
    } else {
        (RowMap::Z, z0, z1)
    }
}

/// Integral of `bsdf.pdf(wo, ·)` over each of `cos_bins × phi_bins` equal-area cells
/// (row-major: `cos` index major). `samples` sets the tolerance: the quadrature error per cell
/// is kept well below the Poisson noise of `samples` draws.
pub fn integrate_pdf_cells<B: Bsdf>(
    bsdf: &B,
    wo: Vec3,
    cos_bins: usize,
    phi_bins: usize,
    samples: usize,
) -> Vec<f64> {
    let f = |w: Vec3| {
        let p = bsdf.pdf(wo, w) as f64;
        if p.is_finite() { p } else { 0.0 }
    };
    let n = samples.max(1) as f64;
    let dp = std::f64::consts::TAU / phi_bins as f64;
    let rect = |i: usize, j: usize| {
        let (m, a0, a1) = row(i, cos_bins);
        let p0 = dp * j as f64;
        (m, a0, a1, p0, p0 + dp)
    };
    let coarse: Vec<(f64, u8)> = (0..cos_bins * phi_bins)
        .map(|c| {
            let (m, a0, a1, p0, p1) = rect(c / phi_bins, c % phi_bins);
            gl_rect(&f, m, a0, a1, p0, p1)
        })
        .collect();
    let mut out = Vec::with_capacity(cos_bins * phi_bins);
    for i in 0..cos_bins {
        for j in 0..phi_bins {
            let (m, a0, a1, p0, p1) = rect(i, j);
            let c = coarse[i * phi_bins + j];
            // A support boundary can hide in a sliver next to a cell edge that no node of the
            // cell reaches; it shows as a neighbour whose nodes saw something else.
            let jn = [(j + 1) % phi_bins, (j + phi_bins - 1) % phi_bins];
            let mut neighbours = jn
                .iter()
                .map(|&jj| coarse[i * phi_bins + jj].1)
                .collect::<Vec<_>>();
            if i > 0 {
                neighbours.push(coarse[(i - 1) * phi_bins + j].1);
            }
            if i + 1 < cos_bins {
                neighbours.push(coarse[(i + 1) * phi_bins + j].1);
            }
            let hint = neighbours.iter().any(|&b| b != c.1);
            let start = if hint { (c.0, MIXED) } else { c };
            // Tolerance in probability: 0.05 σ of the cell's Poisson count.
            let tol = 0.05 * (c.0.max(1.0 / n) / n).sqrt();
            out.push(integrate(
                &f,
                m,
                a0,
                a1,
                p0,
                p1,
                start,
                tol,
                5,
                FORCED_LEVELS_AT_EDGES,
            ));
        }
    }
    out
}

#[inline]
pub(super) fn cell_of(w: Vec3, cos_bins: usize, phi_bins: usize) -> usize {
    let z = w.z.clamp(-1.0, 1.0) as f64;
    let i = (((z + 1.0) * 0.5 * cos_bins as f64) as usize).min(cos_bins - 1);
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += std::f64::consts::TAU;
    }
    let j = ((phi / std::f64::consts::TAU * phi_bins as f64) as usize).min(phi_bins - 1);
    i * phi_bins + j
}
