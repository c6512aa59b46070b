//! Eight-lane forms of the `woven_core::sampling` warps and weights the diffuse path uses:
//! lane `i` returns the bits of the scalar function for lane `i`'s input; the scalar forms'
//! branches are computed on both sides and selected.

use core::f32::consts::FRAC_1_PI as INV_PI;
use woven_core::sampling::UNIFORM_SPHERE_PDF;

#[cfg(test)]
use super::lanes::M8;
use super::lanes::{F8, V3x8};
use super::math8::{safe_sqrt8, sin_cos_turns8};

/// `woven_core::sampling::sample_disk_concentric` (Shirley–Chiu): `(x, y)` on the unit disk.
/// The centre `u = (1/2, 1/2)` gives `(+0, +0)` as there.
#[inline(always)]
pub(crate) fn sample_disk_concentric8(u: (F8, F8)) -> (F8, F8) {
    // `2.0 * u - Vec2::ONE`, per component.
    let (ox, oy) = (2.0 * u.0 - 1.0, 2.0 * u.1 - 1.0);
    let centre = ox.eq(F8::ZERO) & oy.eq(F8::ZERO);
    let x_major = ox.abs().gt(oy.abs());
    let r = x_major.select(ox, oy);
    let turns = x_major.select(0.125 * (oy / ox), 0.25 - 0.125 * (ox / oy));
    let (s, c) = sin_cos_turns8(turns);
    (
        centre.select(F8::ZERO, r * c),
        centre.select(F8::ZERO, r * s),
    )
}

/// `woven_core::sampling::sample_cosine_hemisphere` (Malley's method), `+z` hemisphere.
#[inline(always)]
pub(crate) fn sample_cosine_hemisphere8(u: (F8, F8)) -> V3x8 {
    let (x, y) = sample_disk_concentric8(u);
    let z = safe_sqrt8(1.0 - x * x - y * y);
    V3x8 { x, y, z }
}

/// `woven_core::sampling::cosine_hemisphere_pdf`: `cos θ / π` above, 0 otherwise (NaN → 0).
#[inline(always)]
pub(crate) fn cosine_hemisphere_pdf8(cos_theta: F8) -> F8 {
    cos_theta.gt(F8::ZERO).select(cos_theta * INV_PI, F8::ZERO)
}

/// `woven_core::sampling::sample_uniform_sphere`.
#[inline(always)]
pub(crate) fn sample_uniform_sphere8(u: (F8, F8)) -> V3x8 {
    let z = 1.0 - 2.0 * u.0;
    let r = safe_sqrt8(1.0 - z * z);
    let (s, c) = sin_cos_turns8(u.1);
    V3x8 {
        x: r * c,
        y: r * s,
        z,
    }
}

/// Density of [`sample_uniform_sphere8`] on every lane (`UNIFORM_SPHERE_PDF`).
#[inline(always)]
pub(crate) fn uniform_sphere_pdf8() -> F8 {
    F8::splat(UNIFORM_SPHERE_PDF)
}

/// `woven_core::sampling::power_heuristic` (β = 2): 1 where `f²` is infinite, else
/// `f² / (f² + g²)` where that sum is positive, else 0.
#[inline(always)]
pub(crate) fn power_heuristic8(f: F8, g: F8) -> F8 {
    let (f2, g2) = (f * f, g * g);
    let inf = f2.abs().eq(F8::splat(f32::INFINITY));
    let sum = f2 + g2;
    let w = sum.gt(F8::ZERO).select(f2 / sum, F8::ZERO);
    inf.select(F8::ONE, w)
}

#[cfg(test)]
/// Lanes where `x` is NaN (`x != x`).
#[inline(always)]
pub(crate) fn is_nan8(x: F8) -> M8 {
    !x.eq(x)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::lanes::LANES;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use glam::Vec2;
    use woven_core::sampling::cosine_hemisphere_pdf;
    use woven_core::sampling::power_heuristic;
    use woven_core::sampling::sample_cosine_hemisphere;
    use woven_core::sampling::sample_disk_concentric;
    use woven_core::sampling::sample_uniform_sphere;

    fn check(u: [Vec2; LANES], f: [f32; LANES], g: [f32; LANES]) {
        let u8 = (F8::from_fn(|i| u[i].x), F8::from_fn(|i| u[i].y));
        let (dx, dy) = sample_disk_concentric8(u8);
        let h = sample_cosine_hemisphere8(u8);
        let s = sample_uniform_sphere8(u8);
        let (f8, g8) = (F8(f), F8(g));
        let pdf = cosine_hemisphere_pdf8(f8);
        let w = power_heuristic8(f8, g8);
        let nan = is_nan8(f8);
        for i in 0..LANES {
            let d = sample_disk_concentric(u[i]);
            assert!(same(dx.0[i], d.x) && same(dy.0[i], d.y), "disk {}", u[i]);
            let c = sample_cosine_hemisphere(u[i]);
            let hc = h.get(i);
            assert!(same(hc.x, c.x) && same(hc.y, c.y) && same(hc.z, c.z));
            let c = sample_uniform_sphere(u[i]);
            let sc = s.get(i);
            assert!(same(sc.x, c.x) && same(sc.y, c.y) && same(sc.z, c.z));
            assert!(same(pdf.0[i], cosine_hemisphere_pdf(f[i])), "pdf {}", f[i]);
            assert!(
                same(w.0[i], power_heuristic(f[i], g[i])),
                "power_heuristic({}, {})",
                f[i],
                g[i]
            );
            assert_eq!(nan.get(i), f[i].is_nan());
        }
        assert!(
            uniform_sphere_pdf8()
                .0
                .iter()
                .all(|&p| p == UNIFORM_SPHERE_PDF)
        );
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(u: [Vec2; LANES], f: [f32; LANES], g: [f32; LANES]) {
        check(u, f, g)
    }

    /// 16,384 samples `u` (ends 0 and 1 − ε, the disk centre and its axes, the diagonals
    /// `|o.x| = |o.y|`) and pdf pairs (0, huge, infinite, NaN), plain and AVX2.
    #[test]
    fn sampling8_matches_scalar_bits() {
        let mut rng = Rng(0xfeed_f00d_0000_0001);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let u: [Vec2; LANES] = core::array::from_fn(|_| match rng.bits() % 8 {
                0 => Vec2::splat(0.5),
                1 => {
                    let a = rng.unit();
                    Vec2::new(a, a)
                }
                2 => {
                    let a = rng.unit();
                    Vec2::new(a, 1.0 - a)
                }
                3 => Vec2::new(0.5, rng.unit()),
                _ => Vec2::new(rng.unit(), rng.unit()),
            });
            let big = |rng: &mut Rng| match rng.bits() % 6 {
                0 => rng.awkward(10.0),
                1 => 2e19,
                2 => rng.range(0.0, 1e-20),
                _ => rng.range(0.0, 10.0),
            };
            let f: [f32; LANES] = core::array::from_fn(|_| big(&mut rng));
            let g: [f32; LANES] = core::array::from_fn(|_| big(&mut rng));
            check(u, f, g);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(u, f, g) };
            }
        }
    }
}
