//! A statistical test harness for any [`Bsdf`] (feature `testing`, needs `std`).
//!
//! * [`chi_square`]: goodness of fit of `sample` against `pdf` over the whole sphere, in
//!   equal-area cells (uniform in `cos θ` × uniform in `φ`), the pdf integrated per cell by
//!   adaptive Gauss–Legendre quadrature (subdivided to the full depth, five levels, where the
//!   nodes or edge probes of a cell, or a cell and its neighbour, see a jump of the pdf); delta samples (`BsdfSample::delta`) are discrete
//!   outcomes with their own expected counts (`N ×` the reported discrete probability), and
//!   sampling failures (`None`) one more outcome (expected `N × (1 − ∫pdf − Σ P_delta)`). Cells
//!   with expected count < 5 are pooled (sorted by expectation; the last incomplete pool is merged
//!   into the smallest bin, not dropped); any sample where `pdf()` is 0, or in a cell whose
//!   integrated pdf is 0, fails.
//!   The p-value comes from the regularised upper incomplete gamma function ([`gamma_q`]), the
//!   threshold is `α` with Šidák correction over the number of tests run.
//! * [`furnace`]: mean sample weight ≤ 1 + 4σ (+ 1e-5) per channel; `∫pdf` (quadrature) equal to the
//!   accepted non-delta fraction within 3.5σ (+ 1e-3 for quadrature); every sample's weight equals
//!   `eval/pdf` and its pdf equals `pdf()` to 1e-3 relative; no NaN/Inf.
//! * [`reciprocity`]: `eval(wo, wi)/|wi_z| = eval(wi, wo)/|wo_z|` over random pairs.
//!
//! Every check returns a report struct whose `Display` prints the statistics, so a failing
//! `assert!(report.passed(), "{report}")` says why.

use crate::bsdf::{Bsdf, BsdfSample};
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::fmt;
use std::vec;
use std::vec::Vec;

/// PCG32 (O'Neill), a small deterministic generator for tests.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    /// A generator from a seed and a stream id.
    pub fn new(seed: u64, stream: u64) -> Pcg32 {
        let mut r = Pcg32 {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }
    /// Next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6364136223846793005).wrapping_add(self.inc);
        let xs = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xs.rotate_right(rot)
    }
    /// Uniform in `[0, 1)`.
    pub fn f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
    /// Uniform in `[0, 1)²`.
    pub fn vec2(&mut self) -> Vec2 {
        Vec2::new(self.f32(), self.f32())
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    /// Uniform unit vector.
    pub fn sphere(&mut self) -> Vec3 {
        crate::sampling::sample_uniform_sphere(self.vec2())
    }
}

// ---------------------------------------------------------------------------------------------
// Special functions

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, 9 terms; ~1e-15 relative).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma `Q(a, x) = Γ(a, x)/Γ(a)` (series for `x < a + 1`,
/// Lentz continued fraction otherwise). `1 − Q(k/2, χ²/2)` is the χ² CDF with `k` dof.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let lg = ln_gamma(a);
    if x < a + 1.0 {
        // P by series.
        let mut sum = 1.0 / a;
        let mut term = sum;
        let mut ap = a;
        for _ in 0..100_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        let p = sum * (-x + a * x.ln() - lg).exp();
        (1.0 - p).clamp(0.0, 1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (h * (-x + a * x.ln() - lg).exp()).clamp(0.0, 1.0)
    }
}

/// Šidák-corrected per-test significance for an overall level `alpha` over `tests` tests.
pub fn sidak(alpha: f64, tests: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / tests.max(1) as f64)
}

// ---------------------------------------------------------------------------------------------
// Sphere cells and pdf quadrature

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
enum RowMap {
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

const MIXED: u8 = 3;

/// Levels of subdivision always applied where a jump of the pdf crosses the rectangle (nodes
/// that saw zero and non-zero values, an edge probe far outside the nodes' range, or a neighbour
/// cell whose nodes saw something else): a jump can make the coarse and fine estimates agree by
/// accident, or hide in a sliver next to a cell edge that no node reaches (a grazing
/// rough-dielectric cut-off gave a chi-square p = 1e-54 at 50 `cos` bins and p ≥ 0.39 at 49, 51
/// or 53). Measured in `tests/harness_controls.rs`.
const FORCED_LEVELS_AT_EDGES: u32 = 5;

/// Adaptive integral of `f` over a rectangle in `(a, φ)` (row map `m`; solid angle
/// `dz dφ`). Refines while the error estimate exceeds `tol`, at most `depth` levels; where the
/// nodes straddle a support boundary, at least `forced` levels regardless of the estimate.
#[allow(clippy::too_many_arguments)]
fn integrate<F: Fn(Vec3) -> f64>(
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
fn row(i: usize, cos_bins: usize) -> (RowMap, f64, f64) {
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
fn cell_of(w: Vec3, cos_bins: usize, phi_bins: usize) -> usize {
    let z = w.z.clamp(-1.0, 1.0) as f64;
    let i = (((z + 1.0) * 0.5 * cos_bins as f64) as usize).min(cos_bins - 1);
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += std::f64::consts::TAU;
    }
    let j = ((phi / std::f64::consts::TAU * phi_bins as f64) as usize).min(phi_bins - 1);
    i * phi_bins + j
}

// ---------------------------------------------------------------------------------------------
// Chi-square

/// Settings of [`chi_square`].
#[derive(Clone, Copy, Debug)]
pub struct ChiSquareConfig {
    /// Cells in `cos θ` over `[-1, 1]` (≥ 50 for the project's bar).
    pub cos_bins: usize,
    /// Cells in `φ` (≥ 101).
    pub phi_bins: usize,
    /// Number of `sample` calls (≥ 1e6).
    pub samples: usize,
    /// Overall significance level (0.01).
    pub alpha: f64,
    /// Number of chi-square tests in the whole run (Šidák correction).
    pub tests: usize,
    /// Seed of the random numbers fed to `sample`.
    pub seed: u64,
}

impl Default for ChiSquareConfig {
    fn default() -> Self {
        ChiSquareConfig {
            cos_bins: 50,
            phi_bins: 101,
            samples: 1_000_000,
            alpha: 0.01,
            tests: 1,
            seed: 1,
        }
    }
}

/// Outcome of [`chi_square`].
#[derive(Clone, Debug)]
pub struct ChiSquareReport {
    /// The outgoing direction tested.
    pub wo: Vec3,
    /// The settings used.
    pub config: ChiSquareConfig,
    /// Pearson statistic.
    pub statistic: f64,
    /// Degrees of freedom (bins after pooling − 1).
    pub dof: usize,
    /// `P(χ² ≥ statistic)`.
    pub p_value: f64,
    /// Šidák-corrected rejection level.
    pub threshold: f64,
    /// Bins after pooling.
    pub bins: usize,
    /// Cells merged into pools.
    pub pooled_cells: usize,
    /// Non-delta samples where `pdf(wo, wi) = 0`, plus samples in cells whose integrated pdf is
    /// 0 (after a fully subdivided second quadrature of such cells).
    pub zero_pdf_hits: usize,
    /// Samples with a non-finite direction, weight or pdf, or a non-unit direction.
    pub bad_samples: usize,
    /// `None` results from `sample`.
    pub failures: usize,
    /// Delta samples.
    pub delta_samples: usize,
    /// Distinct delta directions seen.
    pub delta_atoms: usize,
    /// `∫ pdf` over the sphere (sum of the cell integrals).
    pub pdf_integral: f64,
    /// The cell with the largest contribution to the statistic: (cell index, expected, observed).
    pub worst_cell: (usize, f64, f64),
}

impl ChiSquareReport {
    /// Accepted at the corrected level, no sample in a zero-pdf cell, no bad sample.
    pub fn passed(&self) -> bool {
        self.p_value >= self.threshold && self.zero_pdf_hits == 0 && self.bad_samples == 0
    }
}

impl fmt::Display for ChiSquareReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "chi2 wo={:?}: stat {:.1}, dof {}, p {:.3e} (threshold {:.3e}), {} bins ({} cells pooled), \
             zero-pdf hits {}, bad {}, failures {}, delta {} in {} atoms, int pdf {:.5}, \
             worst cell {} (expected {:.1}, observed {})",
            self.wo,
            self.statistic,
            self.dof,
            self.p_value,
            self.threshold,
            self.bins,
            self.pooled_cells,
            self.zero_pdf_hits,
            self.bad_samples,
            self.failures,
            self.delta_samples,
            self.delta_atoms,
            self.pdf_integral,
            self.worst_cell.0,
            self.worst_cell.1,
            self.worst_cell.2
        )
    }
}

fn sample_ok(s: &BsdfSample) -> bool {
    s.wi.is_finite()
        && (s.wi.length() - 1.0).abs() < 1e-3
        && s.weight.is_finite()
        && s.pdf.is_finite()
        && s.pdf >= 0.0
}

/// Chi-square goodness of fit of `bsdf.sample(wo, ..)` against `bsdf.pdf(wo, ..)`.
pub fn chi_square<B: Bsdf>(bsdf: &B, wo: Vec3, cfg: &ChiSquareConfig) -> ChiSquareReport {
    let (nc, np) = (cfg.cos_bins.max(1), cfg.phi_bins.max(1));
    let n = cfg.samples.max(1);
    let mut observed = vec![0u64; nc * np];
    let mut rng = Pcg32::new(cfg.seed, 0x5eed);
    let (mut failures, mut bad, mut delta_samples) = (0usize, 0usize, 0usize);
    let mut zero_pdf_samples = 0usize;
    // Delta atoms: quantised direction -> (count, summed discrete probability).
    let mut atoms: HashMap<(i32, i32, i32), (u64, f64)> = HashMap::new();
    for _ in 0..n {
        let uc = rng.f32();
        let u = rng.vec2();
        match bsdf.sample(wo, uc, u) {
            None => failures += 1,
            Some(s) if !sample_ok(&s) => bad += 1,
            Some(s) if s.delta => {
                delta_samples += 1;
                let key = (
                    (s.wi.x * 1e4).round() as i32,
                    (s.wi.y * 1e4).round() as i32,
                    (s.wi.z * 1e4).round() as i32,
                );
                let e = atoms.entry(key).or_insert((0, 0.0));
                e.0 += 1;
                e.1 += s.pdf as f64;
            }
            Some(s) => {
                let p = bsdf.pdf(wo, s.wi);
                if p.is_nan() || p <= 0.0 {
                    zero_pdf_samples += 1;
                }
                observed[cell_of(s.wi, nc, np)] += 1
            }
        }
    }
    let mut cells = integrate_pdf_cells(bsdf, wo, nc, np, n);
    // Cells that received samples but whose quadrature found no mass (a sliver of support
    // between the quadrature points): integrate them again, fully subdivided.
    let f = |w: Vec3| {
        let p = bsdf.pdf(wo, w) as f64;
        if p.is_finite() { p } else { 0.0 }
    };
    let dp = std::f64::consts::TAU / np as f64;
    for (k, c) in cells.iter_mut().enumerate() {
        if *c <= 0.0 && observed[k] > 0 {
            let (i, j) = (k / np, k % np);
            let (m, a0, a1) = row(i, nc);
            let p0 = dp * j as f64;
            *c = integrate(
                &f,
                m,
                a0,
                a1,
                p0,
                p0 + dp,
                (f64::INFINITY, MIXED),
                -1.0,
                5,
                0,
            );
        }
    }
    let pdf_integral: f64 = cells.iter().sum();
    let nf = n as f64;
    // (expected, observed, id) for every outcome.
    let mut outcomes: Vec<(f64, f64, usize)> = cells
        .iter()
        .zip(&observed)
        .enumerate()
        .map(|(i, (&p, &o))| (p * nf, o as f64, i))
        .collect();
    let mut delta_mass = 0.0;
    for (k, &(count, psum)) in atoms.values().enumerate() {
        let p = psum / count as f64;
        delta_mass += p;
        outcomes.push((p * nf, count as f64, nc * np + 1 + k));
    }
    let fail_p = (1.0 - pdf_integral - delta_mass).max(0.0);
    outcomes.push((fail_p * nf, failures as f64, nc * np));

    let mut zero_pdf_hits = zero_pdf_samples;
    outcomes.retain(|&(e, o, _)| {
        if e <= 0.0 {
            zero_pdf_hits += o as usize;
            false
        } else {
            true
        }
    });
    outcomes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut bins: Vec<(f64, f64, usize)> = Vec::new();
    let (mut pe, mut po, mut pooled) = (0.0, 0.0, 0usize);
    for &(e, o, id) in &outcomes {
        if e < 5.0 {
            pe += e;
            po += o;
            pooled += 1;
            if pe >= 5.0 {
                bins.push((pe, po, usize::MAX));
                pe = 0.0;
                po = 0.0;
            }
        } else {
            bins.push((e, o, id));
        }
    }
    if pe > 0.0 || po > 0.0 {
        if let Some(first) = bins.first_mut() {
            first.0 += pe;
            first.1 += po;
        } else {
            bins.push((pe, po, usize::MAX));
        }
    }
    let mut stat = 0.0;
    let mut worst = (usize::MAX, 0.0, 0.0, 0.0f64);
    for &(e, o, id) in &bins {
        let c = (o - e) * (o - e) / e;
        stat += c;
        if c > worst.3 {
            worst = (id, e, o, c);
        }
    }
    let dof = bins.len().saturating_sub(1).max(1);
    let p_value = gamma_q(dof as f64 * 0.5, stat * 0.5);
    ChiSquareReport {
        wo,
        config: *cfg,
        statistic: stat,
        dof,
        p_value,
        threshold: sidak(cfg.alpha, cfg.tests),
        bins: bins.len(),
        pooled_cells: pooled,
        zero_pdf_hits,
        bad_samples: bad,
        failures,
        delta_samples,
        delta_atoms: atoms.len(),
        pdf_integral,
        worst_cell: (worst.0, worst.1, worst.2),
    }
}

// ---------------------------------------------------------------------------------------------
// Furnace, pdf integral, sample consistency

/// Settings of [`furnace`].
#[derive(Clone, Copy, Debug)]
pub struct FurnaceConfig {
    /// Number of `sample` calls.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Quadrature cells in `cos θ` for `∫ pdf`.
    pub cos_bins: usize,
    /// Quadrature cells in `φ` for `∫ pdf`.
    pub phi_bins: usize,
}

impl Default for FurnaceConfig {
    fn default() -> Self {
        FurnaceConfig {
            samples: 100_000,
            seed: 7,
            cos_bins: 40,
            phi_bins: 80,
        }
    }
}

/// Outcome of [`furnace`].
#[derive(Clone, Debug)]
pub struct FurnaceReport {
    /// The outgoing direction tested.
    pub wo: Vec3,
    /// Number of `sample` calls.
    pub samples: usize,
    /// Mean sample weight per channel (failures count as 0): the directional albedo.
    pub mean_weight: [f64; 3],
    /// Standard error of `mean_weight`.
    pub sigma: [f64; 3],
    /// Fraction of non-delta, accepted samples.
    pub accepted_fraction: f64,
    /// Fraction of delta samples.
    pub delta_fraction: f64,
    /// `∫ pdf(wo, ·)` by quadrature.
    pub pdf_integral: f64,
    /// Largest relative difference between a sample's weight and `eval/pdf`.
    pub max_weight_error: f64,
    /// Largest relative difference between a sample's pdf and `pdf()`.
    pub max_pdf_error: f64,
    /// Samples or evaluations that were NaN/Inf.
    pub nonfinite: usize,
    /// Delta samples whose discrete probability (`BsdfSample::pdf`) is not in `(0, 1]`.
    pub delta_inconsistent: usize,
}

impl FurnaceReport {
    /// `E[weight] ≤ 1 + 4σ` in every channel (plus 1e-5 for `f32` rounding of weights that are
    /// exactly 1, where σ = 0).
    pub fn energy_ok(&self) -> bool {
        (0..3).all(|c| self.mean_weight[c] <= 1.0 + 4.0 * self.sigma[c] + 1e-5)
    }
    /// `∫ pdf` equals the accepted fraction within 3.5σ of the binomial fraction (+ 1e-3).
    pub fn pdf_integral_ok(&self) -> bool {
        let p = self.accepted_fraction;
        let s = (p * (1.0 - p) / self.samples.max(1) as f64).sqrt();
        (self.pdf_integral - p).abs() <= 3.5 * s + 1e-3
    }
    /// Weights equal `eval/pdf` and sample pdfs equal `pdf()` (1e-3 relative), delta samples
    /// report a discrete probability in `(0, 1]`, nothing is NaN/Inf.
    pub fn consistent(&self) -> bool {
        self.max_weight_error <= 1e-3
            && self.max_pdf_error <= 1e-3
            && self.nonfinite == 0
            && self.delta_inconsistent == 0
    }
    /// All three checks.
    pub fn passed(&self) -> bool {
        self.energy_ok() && self.pdf_integral_ok() && self.consistent()
    }
}

impl fmt::Display for FurnaceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "furnace wo={:?}: albedo [{:.5}, {:.5}, {:.5}] ± [{:.1e}, {:.1e}, {:.1e}], accepted {:.5}, \
             delta {:.5}, int pdf {:.5}, max weight err {:.2e}, max pdf err {:.2e}, non-finite {}, \
             delta inconsistent {} (energy {}, pdf {}, consistent {})",
            self.wo,
            self.mean_weight[0],
            self.mean_weight[1],
            self.mean_weight[2],
            self.sigma[0],
            self.sigma[1],
            self.sigma[2],
            self.accepted_fraction,
            self.delta_fraction,
            self.pdf_integral,
            self.max_weight_error,
            self.max_pdf_error,
            self.nonfinite,
            self.delta_inconsistent,
            self.energy_ok(),
            self.pdf_integral_ok(),
            self.consistent()
        )
    }
}

#[inline]
fn rel_err(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    let m = a.abs().max(b.abs());
    if d <= 1e-6 { 0.0 } else { d / m.max(1e-6) }
}

/// White-furnace, pdf-integral and consistency checks at one `wo`.
pub fn furnace<B: Bsdf>(bsdf: &B, wo: Vec3, cfg: &FurnaceConfig) -> FurnaceReport {
    let n = cfg.samples.max(1);
    let mut rng = Pcg32::new(cfg.seed, 0xf0e);
    let mut sum = [0.0f64; 3];
    let mut sum2 = [0.0f64; 3];
    let (mut accepted, mut delta, mut nonfinite, mut delta_bad) = (0usize, 0usize, 0usize, 0usize);
    let (mut werr, mut perr) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let uc = rng.f32();
        let u = rng.vec2();
        let Some(s) = bsdf.sample(wo, uc, u) else {
            continue;
        };
        if !sample_ok(&s) {
            nonfinite += 1;
            continue;
        }
        let w = [s.weight.x as f64, s.weight.y as f64, s.weight.z as f64];
        for c in 0..3 {
            sum[c] += w[c];
            sum2[c] += w[c] * w[c];
        }
        if s.delta {
            delta += 1;
            if !(s.pdf > 0.0 && s.pdf <= 1.0) {
                delta_bad += 1;
            }
            continue;
        }
        accepted += 1;
        let f = bsdf.eval(wo, s.wi);
        let p = bsdf.pdf(wo, s.wi);
        if !f.is_finite() || !p.is_finite() {
            nonfinite += 1;
            continue;
        }
        perr = perr.max(rel_err(s.pdf as f64, p as f64));
        if p > 0.0 {
            let r = f / p;
            for c in 0..3 {
                werr = werr.max(rel_err(w[c], r[c] as f64));
            }
        } else {
            perr = perr.max(1.0);
        }
    }
    let nf = n as f64;
    let mut mean = [0.0; 3];
    let mut sigma = [0.0; 3];
    for c in 0..3 {
        mean[c] = sum[c] / nf;
        let var = (sum2[c] / nf - mean[c] * mean[c]).max(0.0);
        sigma[c] = (var / nf).sqrt();
    }
    let cells = integrate_pdf_cells(bsdf, wo, cfg.cos_bins, cfg.phi_bins, n);
    FurnaceReport {
        wo,
        samples: n,
        mean_weight: mean,
        sigma,
        accepted_fraction: accepted as f64 / nf,
        delta_fraction: delta as f64 / nf,
        pdf_integral: cells.iter().sum(),
        max_weight_error: werr,
        max_pdf_error: perr,
        nonfinite,
        delta_inconsistent: delta_bad,
    }
}

// ---------------------------------------------------------------------------------------------
// Reciprocity

/// Outcome of [`reciprocity`].
#[derive(Clone, Debug)]
pub struct ReciprocityReport {
    /// Pairs evaluated (pairs with a direction within 1e-3 of the horizon are skipped).
    pub pairs: usize,
    /// Pairs with a non-zero value in either order.
    pub nonzero_pairs: usize,
    /// Largest relative difference of `f` between the two orders.
    pub max_rel_error: f64,
    /// The worst pair `(wo, wi)`.
    pub worst: (Vec3, Vec3),
    /// Non-finite evaluations.
    pub nonfinite: usize,
    /// Tolerance used.
    pub tolerance: f64,
}

impl ReciprocityReport {
    /// `max_rel_error ≤ tolerance`, some pairs non-zero, nothing non-finite.
    pub fn passed(&self) -> bool {
        self.max_rel_error <= self.tolerance && self.nonfinite == 0 && self.nonzero_pairs > 0
    }
}

impl fmt::Display for ReciprocityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "reciprocity: {} pairs ({} non-zero), max rel err {:.2e} (tol {:.0e}) at wo={:?} wi={:?}, non-finite {}",
            self.pairs,
            self.nonzero_pairs,
            self.max_rel_error,
            self.tolerance,
            self.worst.0,
            self.worst.1,
            self.nonfinite
        )
    }
}

/// `f(wo, wi) = f(wi, wo)` (as `eval/|cos θ_i|`) over `pairs` random direction pairs on the
/// whole sphere.
pub fn reciprocity<B: Bsdf>(
    bsdf: &B,
    pairs: usize,
    seed: u64,
    tolerance: f64,
) -> ReciprocityReport {
    let mut rng = Pcg32::new(seed, 0x2ec);
    let mut rep = ReciprocityReport {
        pairs: 0,
        nonzero_pairs: 0,
        max_rel_error: 0.0,
        worst: (Vec3::ZERO, Vec3::ZERO),
        nonfinite: 0,
        tolerance,
    };
    for _ in 0..pairs {
        let wo = rng.sphere();
        let wi = rng.sphere();
        if wo.z.abs() < 1e-3 || wi.z.abs() < 1e-3 {
            continue;
        }
        rep.pairs += 1;
        let a = bsdf.eval(wo, wi) / wi.z.abs();
        let b = bsdf.eval(wi, wo) / wo.z.abs();
        if !a.is_finite() || !b.is_finite() {
            rep.nonfinite += 1;
            continue;
        }
        if a.max_element() > 0.0 || b.max_element() > 0.0 {
            rep.nonzero_pairs += 1;
        }
        for c in 0..3 {
            let e = rel_err(a[c] as f64, b[c] as f64);
            if e > rep.max_rel_error {
                rep.max_rel_error = e;
                rep.worst = (wo, wi);
            }
        }
    }
    rep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_q_matches_closed_forms() {
        // k = 2 dof: Q(1, x) = e^{-x}; k = 4: Q(2, x) = e^{-x}(1 + x).
        for &x in &[0.1f64, 0.7, 1.0, 3.0, 12.0, 40.0] {
            assert!((gamma_q(1.0, x) - (-x).exp()).abs() < 1e-12, "{x}");
            assert!(
                (gamma_q(2.0, x) - (-x).exp() * (1.0 + x)).abs() < 1e-12,
                "{x}"
            );
        }
        // Large dof: the median of χ²_k is ≈ k(1 − 2/(9k))³.
        let k = 5000.0f64;
        let med = k * (1.0 - 2.0 / (9.0 * k)).powi(3);
        assert!((gamma_q(k / 2.0, med / 2.0) - 0.5).abs() < 2e-3);
        assert!((ln_gamma(5.0) - 24.0f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn sidak_is_below_alpha() {
        let a = sidak(0.01, 100);
        assert!(a < 0.01 / 99.0 && a > 0.01 / 101.0, "{a}");
    }
}
