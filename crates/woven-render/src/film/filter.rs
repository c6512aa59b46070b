//! Pixel filters, sampled by filter importance sampling: every sample belongs to one pixel and
//! has weight 1.

use glam::Vec2;

/// A pixel reconstruction filter, sampled by importance (each pixel owns its samples, so the
/// image does not depend on tiling or thread count).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Uniform over `[−radius, radius]²` pixels (0.5: the pixel itself).
    Box {
        /// Half-width in pixels (> 0).
        radius: f32,
    },
    /// Separable triangle of half-width `radius` pixels.
    Tent {
        /// Half-width in pixels (> 0).
        radius: f32,
    },
    /// Separable Gaussian of standard deviation `sigma` pixels, truncated at 3σ.
    Gaussian {
        /// Standard deviation in pixels (> 0).
        sigma: f32,
    },
}

impl Default for Filter {
    fn default() -> Self {
        Filter::Box { radius: 0.5 }
    }
}

impl Filter {
    pub(crate) fn validate(&self) -> bool {
        let r = match *self {
            Filter::Box { radius } | Filter::Tent { radius } => radius,
            Filter::Gaussian { sigma } => sigma,
        };
        r.is_finite() && r > 0.0 && r <= 64.0
    }

    /// Offset from the pixel centre, in pixels, distributed as the filter.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Vec2 {
        match *self {
            Filter::Box { radius } => (u * 2.0 - Vec2::ONE) * radius,
            Filter::Tent { radius } => Vec2::new(tent(u.x), tent(u.y)) * radius,
            Filter::Gaussian { sigma } => Vec2::new(gauss(u.x, sigma), gauss(u.y, sigma)),
        }
    }
}

/// Inverse CDF of the unit triangle filter on `[−1, 1]`.
#[inline]
fn tent(u: f32) -> f32 {
    if u < 0.5 {
        (2.0 * u).sqrt() - 1.0
    } else {
        1.0 - (2.0 - 2.0 * u).max(0.0).sqrt()
    }
}

/// Inverse CDF of a Gaussian truncated to `[−3σ, 3σ]`, by bisection on the normal CDF
/// ([`phi`]); called once per camera sample, not per bounce.
#[inline]
fn gauss(u: f32, sigma: f32) -> f32 {
    let lo = phi(-3.0);
    let target = lo + u as f64 * (1.0 - 2.0 * lo);
    // Bisection on [−3, 3]: 24 steps reach f32 precision.
    let (mut a, mut b) = (-3.0f64, 3.0f64);
    for _ in 0..24 {
        let m = 0.5 * (a + b);
        if phi(m) < target {
            a = m;
        } else {
            b = m;
        }
    }
    (0.5 * (a + b)) as f32 * sigma
}

/// Standard normal CDF (Abramowitz–Stegun 7.1.26, |error| < 1.5e-7).
#[inline]
fn phi(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-z * z).exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_samples_follow_their_shapes() {
        let n = 20_000;
        let (mut m_tent, mut m_gauss) = (0.0f64, 0.0f64);
        for i in 0..n {
            let u = Vec2::splat((i as f32 + 0.5) / n as f32);
            let b = Filter::Box { radius: 0.5 }.sample(u);
            assert!(b.x.abs() <= 0.5);
            let t = Filter::Tent { radius: 2.0 }.sample(u).x as f64;
            assert!(t.abs() <= 2.0);
            m_tent += t * t;
            let g = Filter::Gaussian { sigma: 0.7 }.sample(u).x as f64;
            m_gauss += g * g;
        }
        // Variance of the triangle on [−r, r]: r²/6; of the 3σ-truncated normal: 0.9733 σ².
        assert!(
            (m_tent / n as f64 - 4.0 / 6.0).abs() < 0.01,
            "{}",
            m_tent / n as f64
        );
        let vg = m_gauss / n as f64;
        assert!((vg - 0.9733 * 0.49).abs() < 0.01, "{vg}");
    }
}
