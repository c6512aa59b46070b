//! Warps from the unit square to directions, each sampler directly above its pdf.
//!
//! Every warp accepts the closed unit square `[0, 1]²` (Sobol and Halton sequences start at 0,
//! some generators reach 1): a warp whose boundary would map to a zero-density direction (the
//! cosine hemisphere's horizon, the GGX sampler's rim of visible normals) first moves `u` into
//! the open square with [`open_unit_square`], which changes no point inside it, so the
//! distribution is unchanged and every corner and edge gives a direction of positive density.

use crate::math::{PI, TAU, safe_sqrt, sqrt};

/// `(sin 2πt, cos 2πt)` for `t` in turns: the branch-free polynomial every warp here takes its
/// angles from (absolute error ≲ 2e-7 for `|t| ≤ 1`, no libm call). A renderer that evaluates
/// these warps in other forms (several lanes at once) uses it to get the same bits.
pub use crate::math::sin_cos_turns;
use glam::{Vec2, Vec3};

/// The bounds of [`open_unit_square`]: `2^-22` and `1 − 2^-22`. Far enough inside that the
/// cosine hemisphere's `z = sqrt(1 − r²)` stays `≥ 2^-11` despite the `≲ 2e-7` error of the
/// polynomial trigonometry (`1 − r² ≥ 2^-20` against `|cos² + sin² − 1| ≲ 6e-7`); a 24-bit
/// uniform generator's values `k · 2^-24` move only for `k < 4` or `k > 2^24 − 4` (a
/// probability of `2.4e-7` per coordinate, each moved by at most `2^-22`).
pub const OPEN_SQUARE_MIN: f32 = 1.0 / 4_194_304.0;
/// See [`OPEN_SQUARE_MIN`].
pub const OPEN_SQUARE_MAX: f32 = 1.0 - 1.0 / 4_194_304.0;

/// `u` clamped to `[2^-22, 1 − 2^-22]²` ([`OPEN_SQUARE_MIN`], [`OPEN_SQUARE_MAX`]): the closed
/// unit square (and anything outside it, NaN included, which goes to the lower bound) into the
/// open one, the identity inside the bounds. With it, `2u − 1` has magnitude
/// `≤ 1 − 2^-21` in each component, so the concentric disk radius stays below 1.
#[inline(always)]
// Not `clamp`: it returns NaN for a NaN input, which must map to a valid point instead.
#[allow(clippy::manual_clamp)]
pub fn open_unit_square(u: Vec2) -> Vec2 {
    // `max` first: `f32::max(NaN, a) = a`.
    Vec2::new(
        u.x.max(OPEN_SQUARE_MIN).min(OPEN_SQUARE_MAX),
        u.y.max(OPEN_SQUARE_MIN).min(OPEN_SQUARE_MAX),
    )
}

/// Concentric map of the unit square onto the unit disk (Shirley–Chiu); the square's boundary
/// goes to the disk's rim (a lens sample there is valid).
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

/// Cosine-weighted direction on the `+z` hemisphere (Malley's method), `z > 0` for every `u`
/// in `[0, 1]²` (through [`open_unit_square`]: `z ≥ 2^-11`).
#[inline]
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_disk_concentric(open_unit_square(u));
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
pub(crate) mod tests {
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

    /// The points of the closed square's boundary the tests visit: every pair from
    /// `{0, 2^-24, 2^-22, 0.5, 1 − 2^-22, 1 − 2^-24, 1}` with at least one coordinate 0 or 1
    /// (the four corners and five points on each edge).
    pub(crate) fn boundary_points() -> Vec<Vec2> {
        let tiny = 1.0 / 16_777_216.0;
        let xs = [
            0.0,
            tiny,
            OPEN_SQUARE_MIN,
            0.5,
            OPEN_SQUARE_MAX,
            1.0 - tiny,
            1.0,
        ];
        let mut out = Vec::new();
        for &x in &xs {
            for &y in &xs {
                if x == 0.0 || x == 1.0 || y == 0.0 || y == 1.0 {
                    out.push(Vec2::new(x, y));
                }
            }
        }
        out
    }

    /// Every warp on the corners and edges of `[0, 1]²`: finite, in its domain, and (for the
    /// direction warps with a density) of positive density: the cosine hemisphere's `z > 0`,
    /// the GGX sampler's visible-normal density > 0. The open square is left alone.
    #[test]
    fn warps_are_defined_on_the_closed_square() {
        use crate::bysdf::ggx::Ggx;
        for u in boundary_points() {
            let d = sample_disk_concentric(open_unit_square(u));
            assert!(
                d.is_finite() && d.length() <= 1.0 + 1e-6,
                "disk {u:?}: {d:?}"
            );
            let c = sample_cosine_hemisphere(u);
            assert!(
                (c.length() - 1.0).abs() < 1e-5 && c.z >= 1.0 / 2048.0,
                "cos {u:?}: {c:?}"
            );
            assert!(cosine_hemisphere_pdf(c.z) > 0.0);
            let s = sample_uniform_sphere(u);
            assert!(
                s.is_finite() && (s.length() - 1.0).abs() < 1e-5,
                "sphere {u:?}: {s:?}"
            );
            for cos_max in [0.0, 0.9, 0.999_99] {
                let k = sample_uniform_cone(u, cos_max);
                assert!(k.is_finite() && k.z >= cos_max - 1e-6 && (k.length() - 1.0).abs() < 1e-5);
                assert!(uniform_cone_pdf(cos_max).is_finite());
            }
            let b = sample_uniform_triangle(u);
            assert!(
                b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6,
                "triangle {u:?}: {b:?}"
            );
            for alpha in [Vec2::new(0.05, 0.05), Vec2::new(0.5, 0.2), Vec2::ONE] {
                let g = Ggx { alpha };
                for w in [
                    Vec3::Z,
                    Vec3::new(0.6, -0.3, 0.2).normalize(),
                    Vec3::new(-0.9, 0.4, 0.05).normalize(),
                ] {
                    let m = g.sample_visible(w, u);
                    assert!(
                        (m.length() - 1.0).abs() < 1e-5 && m.z > 0.0,
                        "ggx {u:?}: {m:?}"
                    );
                    assert!(
                        g.d_visible(w, m) > 0.0,
                        "ggx {alpha:?} {w:?} {u:?}: D_w(m) = 0"
                    );
                }
            }
        }
        // Along the whole boundary (every 2^-16 of each edge) the hemisphere stays above 2^-11.
        for i in 0..=65_536u32 {
            let t = i as f32 / 65_536.0;
            for u in [
                Vec2::new(0.0, t),
                Vec2::new(1.0, t),
                Vec2::new(t, 0.0),
                Vec2::new(t, 1.0),
            ] {
                let c = sample_cosine_hemisphere(u);
                assert!(c.z >= 1.0 / 2048.0, "cos {u:?}: {c:?}");
            }
        }
        // The boundary maps as its inward neighbour does; the open square is unchanged.
        assert_eq!(open_unit_square(Vec2::ZERO), Vec2::splat(OPEN_SQUARE_MIN));
        assert_eq!(open_unit_square(Vec2::ONE), Vec2::splat(OPEN_SQUARE_MAX));
        assert_eq!(open_unit_square(Vec2::NAN), Vec2::splat(OPEN_SQUARE_MIN));
        for k in [4u32, 5, 1 << 12, (1 << 23) + 1, (1 << 24) - 4] {
            let x = k as f32 / 16_777_216.0;
            assert_eq!(
                open_unit_square(Vec2::new(x, 1.0 - x)),
                Vec2::new(x, 1.0 - x)
            );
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
