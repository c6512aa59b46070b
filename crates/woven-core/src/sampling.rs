//! Warps from the unit square to directions, each sampler directly above its pdf.

use crate::math::{PI, TAU, safe_sqrt, sqrt};

/// `(sin 2πt, cos 2πt)` for `t` in turns: the branch-free polynomial every warp here takes its
/// angles from (absolute error ≲ 2e-7 for `|t| ≤ 1`, no libm call). A renderer that evaluates
/// these warps in other forms (several lanes at once) uses it to get the same bits.
pub use crate::math::sin_cos_turns;
use glam::{Vec2, Vec3};

/// Concentric map of the unit square onto the unit disk (Shirley–Chiu).
#[inline]
pub fn sample_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    // θ in turns (θ/2π: 1/8 of the ratio, or 1/4 minus it), through the branch-free
    // polynomial `sin_cos_turns` (abs. error ≲ 2e-7, no libm call).
    let (r, turns) = if o.x.abs() > o.y.abs() {
        (o.x, 0.125 * (o.y / o.x))
    } else {
        (o.y, 0.25 - 0.125 * (o.x / o.y))
    };
    let (s, c) = crate::math::sin_cos_turns(turns);
    Vec2::new(r * c, r * s)
}

/// Cosine-weighted direction on the `+z` hemisphere (Malley's method).
#[inline]
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_disk_concentric(u);
    let z = safe_sqrt(1.0 - d.x * d.x - d.y * d.y);
    Vec3::new(d.x, d.y, z)
}
/// Density of [`sample_cosine_hemisphere`]: `|cos θ| / π` on the `+z` side, 0 below.
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    if cos_theta > 0.0 {
        cos_theta * crate::math::INV_PI
    } else {
        0.0
    }
}

/// Uniform direction on the unit sphere.
#[inline]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = safe_sqrt(1.0 - z * z);
    // φ = 2π u_y in turns (branch-free polynomial, abs. error ≲ 2e-7).
    let (s, c) = sin_cos_turns(u.y);
    Vec3::new(r * c, r * s, z)
}
/// Density of [`sample_uniform_sphere`]: `1 / 4π`.
pub const UNIFORM_SPHERE_PDF: f32 = 1.0 / (4.0 * PI);

/// Uniform direction in a cone of half-angle `acos(cos_max)` around `+z`.
#[inline]
pub fn sample_uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let z = (1.0 - u.x) + u.x * cos_max;
    let r = safe_sqrt(1.0 - z * z);
    // φ = 2π u_y in turns (branch-free polynomial, abs. error ≲ 2e-7).
    let (s, c) = sin_cos_turns(u.y);
    Vec3::new(r * c, r * s, z)
}
/// Density of [`sample_uniform_cone`]: `1 / (2π (1 − cos_max))`.
#[inline]
pub fn uniform_cone_pdf(cos_max: f32) -> f32 {
    1.0 / (TAU * (1.0 - cos_max))
}

/// Uniform point on a triangle as barycentrics `(b1, b2)` (Heitz 2019, area-preserving).
#[inline]
pub fn sample_uniform_triangle(u: Vec2) -> Vec2 {
    let (b0, b1);
    if u.x < u.y {
        b0 = u.x / 2.0;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2.0;
        b0 = u.x - b1;
    }
    Vec2::new(b0, b1)
}

/// Power heuristic (β = 2) weight of strategy `f` against `g`, given their sample counts × pdfs.
#[inline]
pub fn power_heuristic(f: f32, g: f32) -> f32 {
    let (f2, g2) = (f * f, g * g);
    if f2.is_infinite() {
        return 1.0;
    }
    if f2 + g2 > 0.0 { f2 / (f2 + g2) } else { 0.0 }
}

/// Squared length safe normalisation helper: `v / |v|`, or `None` for a (near) zero vector.
#[inline]
pub fn try_normalize(v: Vec3) -> Option<Vec3> {
    let l2 = v.length_squared();
    if l2 > 1e-20 && l2.is_finite() {
        Some(v * (1.0 / sqrt(l2)))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polynomial-trig warps (`sin_cos_turns`) against the libm formulas they replace:
    /// within 6e-7 per component over a 128² grid (measured 3.9e-7: the size of the change in
    /// sampled directions).
    #[test]
    fn polynomial_warps_match_libm_trig() {
        use crate::math::{cos, sin};
        let mut worst = 0.0f32;
        for i in 0..128 {
            for j in 0..128 {
                let u = Vec2::new((i as f32 + 0.5) / 128.0, (j as f32 + 0.5) / 128.0);
                let o = 2.0 * u - Vec2::ONE;
                let (r, theta) = if o.x.abs() > o.y.abs() {
                    (o.x, (PI / 4.0) * (o.y / o.x))
                } else {
                    (o.y, PI / 2.0 - (PI / 4.0) * (o.x / o.y))
                };
                let d = Vec2::new(r * cos(theta), r * sin(theta));
                worst = worst.max((sample_disk_concentric(u) - d).abs().max_element());
                let z = 1.0 - 2.0 * u.x;
                let rr = safe_sqrt(1.0 - z * z);
                let phi = TAU * u.y;
                let w = Vec3::new(rr * cos(phi), rr * sin(phi), z);
                worst = worst.max((sample_uniform_sphere(u) - w).abs().max_element());
            }
        }
        assert!(worst < 6e-7, "worst component difference {worst:e}");
    }

    #[test]
    fn samples_are_unit_and_in_domain() {
        for i in 0..64 {
            for j in 0..64 {
                let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
                let c = sample_cosine_hemisphere(u);
                assert!((c.length() - 1.0).abs() < 1e-5 && c.z >= 0.0);
                let s = sample_uniform_sphere(u);
                assert!((s.length() - 1.0).abs() < 1e-5);
                let k = sample_uniform_cone(u, 0.9);
                assert!(k.z >= 0.9 - 1e-6);
                let b = sample_uniform_triangle(u);
                assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6);
            }
        }
    }

    #[test]
    fn cosine_pdf_mean_matches_moment() {
        // E[z] under p = z/π on the hemisphere is 2/3.
        let n = 256;
        let mut mean = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                mean += sample_cosine_hemisphere(u).z as f64;
            }
        }
        mean /= (n * n) as f64;
        assert!((mean - 2.0 / 3.0).abs() < 1e-3, "{mean}");
    }

    #[test]
    fn power_heuristic_sums_to_one() {
        let (a, b) = (0.3, 1.7);
        assert!((power_heuristic(a, b) + power_heuristic(b, a) - 1.0).abs() < 1e-6);
        assert_eq!(power_heuristic(0.0, 0.0), 0.0);
    }
}
