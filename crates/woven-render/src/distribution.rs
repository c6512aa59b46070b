//! Piecewise-constant 1D and 2D distributions (inverse-CDF sampling), for light selection,
//! triangle selection by area and environment importance sampling.

use glam::Vec2;

/// A piecewise-constant density on `[0, 1)` with `n` equal cells.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Distribution1D {
    func: Vec<f32>,
    cdf: Vec<f32>,
    integral: f32,
}

impl Distribution1D {
    /// From non-negative cell weights (all-zero weights give a uniform distribution).
    pub fn new(weights: &[f32]) -> Distribution1D {
        let n = weights.len().max(1);
        let mut func: Vec<f32> = weights
            .iter()
            .map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
            .collect();
        if func.is_empty() {
            func.push(1.0);
        }
        let mut cdf = vec![0.0f32; n + 1];
        let mut acc = 0.0f64;
        for i in 0..n {
            acc += func[i] as f64 / n as f64;
            cdf[i + 1] = acc as f32;
        }
        let mut integral = acc as f32;
        if !(integral > 0.0) {
            func.iter_mut().for_each(|f| *f = 1.0);
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n as f32;
            }
            integral = 1.0;
        } else {
            for c in cdf.iter_mut() {
                *c /= integral;
            }
        }
        cdf[n] = 1.0;
        Distribution1D {
            func,
            cdf,
            integral,
        }
    }

    /// The CDF table (`len() + 1` entries, from 0 to 1).
    #[inline]
    pub fn cdf_slice(&self) -> &[f32] {
        &self.cdf
    }

    /// The CDF value at the start of cell `i`.
    #[inline]
    pub(crate) fn cdf_at(&self, i: usize) -> f32 {
        self.cdf_slice()[i]
    }

    /// Number of cells.
    #[allow(dead_code)]
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// Sample a cell: `(index, discrete probability)`.
    #[inline]
    pub fn sample_discrete(&self, u: f32) -> (usize, f32) {
        let i = self.find(u);
        (i, self.discrete_pdf(i))
    }

    /// Discrete probability of cell `i`.
    #[inline]
    pub fn discrete_pdf(&self, i: usize) -> f32 {
        self.func[i] / (self.integral * self.func.len() as f32)
    }

    /// Sample a continuous position in `[0, 1)`: `(x, density, cell)`.
    #[inline]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        let i = self.find(u);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        let du = if c1 > c0 { (u - c0) / (c1 - c0) } else { 0.5 };
        let x = ((i as f32 + du.clamp(0.0, 1.0)) / self.func.len() as f32).min(1.0 - f32::EPSILON);
        (x, self.func[i] / self.integral, i)
    }

    /// Density at `x` in `[0, 1)`.
    #[inline]
    pub fn pdf(&self, x: f32) -> f32 {
        let i = ((x * self.func.len() as f32) as usize).min(self.func.len() - 1);
        self.func[i] / self.integral
    }

    /// Mean of the cell weights.
    pub fn integral(&self) -> f32 {
        self.integral
    }

    #[inline]
    fn find(&self, u: f32) -> usize {
        // Largest i with cdf[i] <= u, among cells with nonzero weight.
        let n = self.func.len();
        let mut i = self
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(n - 1);
        while self.func[i] == 0.0 && i > 0 {
            i -= 1;
        }
        while self.func[i] == 0.0 && i + 1 < n {
            i += 1;
        }
        i
    }
}

/// A piecewise-constant density on `[0, 1)²` (rows = `v`, columns = `u`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    /// From row-major weights `w[y * nu + x]`.
    pub fn new(weights: &[f32], nu: usize, nv: usize) -> Distribution2D {
        let rows: Vec<Distribution1D> = (0..nv)
            .map(|y| Distribution1D::new(&weights[y * nu..(y + 1) * nu]))
            .collect();
        let m: Vec<f32> = rows
            .iter()
            .map(|r| {
                if r.func.iter().any(|&f| f > 0.0) {
                    r.integral()
                } else {
                    0.0
                }
            })
            .collect();
        Distribution2D {
            rows,
            marginal: Distribution1D::new(&m),
        }
    }

    /// Sample `(uv, density)`.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (v, pv, iy) = self.marginal.sample_continuous(u.y);
        let (x, pu, _) = self.rows[iy].sample_continuous(u.x);
        (Vec2::new(x, v), pv * pu)
    }

    /// Density at `uv`.
    #[inline]
    pub fn pdf(&self, uv: Vec2) -> f32 {
        let iy = ((uv.y * self.rows.len() as f32) as usize).min(self.rows.len() - 1);
        self.marginal.pdf(uv.y) * self.rows[iy].pdf(uv.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_sampling_matches_weights() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0, 4.0]);
        let n = 80_000;
        let mut counts = [0usize; 4];
        for i in 0..n {
            let u = (i as f32 + 0.5) / n as f32;
            let (k, p) = d.sample_discrete(u);
            counts[k] += 1;
            assert!((p - d.discrete_pdf(k)).abs() < 1e-7);
        }
        assert_eq!(counts[1], 0);
        for (k, w) in [(0, 1.0), (2, 3.0), (3, 4.0)] {
            let f = counts[k] as f32 / n as f32;
            assert!((f - w / 8.0).abs() < 1e-3, "{k}: {f}");
        }
    }

    #[test]
    fn continuous_2d_density_matches_pdf() {
        let w = [1.0, 2.0, 0.0, 5.0, 1.0, 1.0];
        let d = Distribution2D::new(&w, 3, 2);
        for i in 0..50 {
            for j in 0..50 {
                let u = Vec2::new((i as f32 + 0.5) / 50.0, (j as f32 + 0.5) / 50.0);
                let (uv, p) = d.sample(u);
                assert!((p - d.pdf(uv)).abs() < 1e-4 * p.max(1.0), "{uv} {p}");
                assert!(p > 0.0);
            }
        }
        // pdf integrates to 1 over the unit square.
        let mut s = 0.0;
        for i in 0..300 {
            for j in 0..300 {
                s += d.pdf(Vec2::new(
                    (i as f32 + 0.5) / 300.0,
                    (j as f32 + 0.5) / 300.0,
                ));
            }
        }
        assert!((s / 90_000.0 - 1.0).abs() < 1e-3);
    }
}
