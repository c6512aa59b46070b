//! The chi-square goodness-of-fit test of `sample` against `pdf`.

use super::cells::{MIXED, cell_of, integrate, integrate_pdf_cells, row};
use super::rng::Pcg32;
use super::special::{gamma_q, sidak};
use crate::bsdf::{Bsdf, BsdfSample};
use glam::Vec3;
use std::collections::HashMap;
use std::fmt;
use std::vec;
use std::vec::Vec;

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
    /// Directions sampled where the BSDF's own density is zero: non-delta samples where
    /// `pdf(wo, wi) = 0`, plus samples in cells whose integrated pdf is 0 (after a fully
    /// subdivided second quadrature of such cells).
    pub zero_pdf_hits: usize,
    /// Samples with a non-finite direction, weight or pdf, or a non-unit direction.
    pub bad_samples: usize,
    /// `None` results from `sample` ("sample returned no direction").
    pub failures: usize,
    /// Those of [`Self::failures`] that the pdf leaves no room for: all of them when `∫ pdf`
    /// plus the delta probabilities reach 1 (then no sample may fail), else 0 (the failures are
    /// one more outcome of the test, with expected count `N (1 − ∫ pdf − Σ P_delta)`).
    pub unexpected_failures: usize,
    /// Delta samples.
    pub delta_samples: usize,
    /// Distinct delta directions seen.
    pub delta_atoms: usize,
    /// `∫ pdf` over the sphere (sum of the cell integrals).
    pub pdf_integral: f64,
    /// The outcome with the largest contribution to the statistic: (outcome, expected count,
    /// observed count).
    pub worst_cell: (Outcome, f64, f64),
}

/// One outcome of the chi-square test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The direction cell `cos_bin` (of [`ChiSquareConfig::cos_bins`] equal steps of `cos θ`
    /// from −1 to 1) × `phi_bin` (of [`ChiSquareConfig::phi_bins`] steps of `φ` from 0 to 2π).
    Cell {
        /// Index of the `cos θ` step.
        cos_bin: usize,
        /// Index of the `φ` step.
        phi_bin: usize,
    },
    /// `sample` returned no direction.
    NoDirection,
    /// The `k`-th distinct delta direction.
    Delta(usize),
    /// Outcomes of expected count below 5, pooled into one bin; `no_direction`: the samples
    /// that returned no direction are among them.
    Pool {
        /// Whether the pool holds the [`Outcome::NoDirection`] outcome.
        no_direction: bool,
    },
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Cell { cos_bin, phi_bin } => {
                write!(f, "direction cell (cos θ bin {cos_bin}, φ bin {phi_bin})")
            }
            Outcome::NoDirection => write!(f, "sample returned no direction"),
            Outcome::Delta(k) => write!(f, "delta direction {k}"),
            Outcome::Pool { no_direction } => {
                write!(f, "pool of cells with fewer than 5 expected samples")?;
                if *no_direction {
                    write!(f, " (with the samples that returned no direction)")?;
                }
                Ok(())
            }
        }
    }
}

impl ChiSquareReport {
    /// Accepted at the corrected level, no sample where the pdf is zero, no failure the pdf
    /// leaves no room for, no bad sample.
    pub fn passed(&self) -> bool {
        self.p_value >= self.threshold
            && self.zero_pdf_hits == 0
            && self.unexpected_failures == 0
            && self.bad_samples == 0
    }
}

impl fmt::Display for ChiSquareReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.passed() { "passed" } else { "FAILED" };
        write!(
            f,
            "chi-square at wo={:?} {verdict}: statistic {:.1} on {} degrees of freedom, p-value {:.3e} \
             (rejected below {:.3e}); {} bins ({} cells pooled); {} of {} samples returned no \
             direction ({} where the pdf integrates to 1, so none may fail); {} samples where \
             pdf(wo, wi) is 0; {} invalid samples (non-finite or non-unit); {} delta samples in {} \
             directions; ∫pdf = {:.5}; largest deviation: {} (expected {:.1}, observed {})",
            self.wo,
            self.statistic,
            self.dof,
            self.p_value,
            self.threshold,
            self.bins,
            self.pooled_cells,
            self.failures,
            self.config.samples,
            self.unexpected_failures,
            self.zero_pdf_hits,
            self.bad_samples,
            self.delta_samples,
            self.delta_atoms,
            self.pdf_integral,
            self.worst_cell.0,
            self.worst_cell.1,
            self.worst_cell.2
        )
    }
}

pub(super) fn sample_ok(s: &BsdfSample) -> bool {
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
    let mut unexpected_failures = 0usize;
    outcomes.retain(|&(e, o, id)| {
        if e <= 0.0 {
            if id == nc * np {
                unexpected_failures += o as usize;
            } else {
                zero_pdf_hits += o as usize;
            }
            false
        } else {
            true
        }
    });
    outcomes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut bins: Vec<(f64, f64, usize)> = Vec::new();
    let (mut pe, mut po, mut pooled) = (0.0, 0.0, 0usize);
    // The id a pool gets: `POOL_NO_DIRECTION` once the failures are in it.
    let mut pool_id = POOL;
    for &(e, o, id) in &outcomes {
        if e < 5.0 {
            pe += e;
            po += o;
            pooled += 1;
            if id == nc * np {
                pool_id = POOL_NO_DIRECTION;
            }
            if pe >= 5.0 {
                bins.push((pe, po, pool_id));
                pe = 0.0;
                po = 0.0;
                pool_id = POOL;
            }
        } else {
            bins.push((e, o, id));
        }
    }
    if pe > 0.0 || po > 0.0 {
        if let Some(first) = bins.first_mut() {
            first.0 += pe;
            first.1 += po;
            if pool_id == POOL_NO_DIRECTION {
                first.2 = POOL_NO_DIRECTION;
            } else if first.2 < POOL_NO_DIRECTION && first.2 != nc * np {
                first.2 = POOL;
            }
        } else {
            bins.push((pe, po, pool_id));
        }
    }
    let mut stat = 0.0;
    let mut worst = (POOL, 0.0, 0.0, 0.0f64);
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
        unexpected_failures,
        delta_samples,
        delta_atoms: atoms.len(),
        pdf_integral,
        worst_cell: (outcome(worst.0, nc, np), worst.1, worst.2),
    }
}

/// The id of a pooled bin among the outcome ids (cells `0..nc·np`, the failures `nc·np`, the
/// delta directions after it), and of a pool that holds the failures.
const POOL: usize = usize::MAX;
const POOL_NO_DIRECTION: usize = usize::MAX - 1;

/// The [`Outcome`] of outcome id `id`.
fn outcome(id: usize, nc: usize, np: usize) -> Outcome {
    let cells = nc * np;
    if id == POOL || id == POOL_NO_DIRECTION {
        Outcome::Pool {
            no_direction: id == POOL_NO_DIRECTION,
        }
    } else if id < cells {
        Outcome::Cell {
            cos_bin: id / np,
            phi_bin: id % np,
        }
    } else if id == cells {
        Outcome::NoDirection
    } else {
        Outcome::Delta(id - cells - 1)
    }
}
