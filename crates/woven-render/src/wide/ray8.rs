//! Ray helpers for eight lanes: [`offset8`], the integrator's `offset` (a point moved off the
//! surface along the geometric normal, to the side of the ray direction); lane `i` has the
//! bits of the scalar call for lane `i`'s inputs.

use super::lanes::{F8, V3x8};
use super::math8::is_finite8;

/// `crate::integrator::offset`: `p + ng · e` with `e = eps` where `ng · dir >= 0`, else
/// `−eps` (glam's `dot` order; a NaN dot product gives `−eps`, as there).
#[inline(always)]
pub(crate) fn offset8(p: V3x8, ng: V3x8, dir: V3x8, eps: f32) -> V3x8 {
    let e = ng
        .dot(dir)
        .ge(F8::ZERO)
        .select(F8::splat(eps), F8::splat(-eps));
    p + ng * e
}

/// The far end of the shadow rays towards lights at distances `dist`
/// (`crate::integrator::transmittance`): `dist · (1 − 10⁻⁴)` where finite, `∞` for distant
/// lights (and NaN distances).
#[inline(always)]
pub(crate) fn shadow_tmax8(dist: F8) -> F8 {
    is_finite8(dist).select(dist * (1.0 - 1e-4), F8::splat(f32::INFINITY))
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::frame8::tests::direction;
    use super::super::lanes::LANES;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use crate::integrator::offset;
    use glam::Vec3;

    fn check(p: [Vec3; LANES], ng: [Vec3; LANES], d: [Vec3; LANES], eps: f32) {
        let v = |a: &[Vec3; LANES]| V3x8::from_fn(|i| a[i]);
        let o = offset8(v(&p), v(&ng), v(&d), eps);
        // Light distances: the points' x (finite, ±∞, NaN among them).
        let tmax = shadow_tmax8(F8::from_fn(|i| p[i].x));
        for i in 0..LANES {
            // `transmittance`'s expression.
            let dist = p[i].x;
            let want = if dist.is_finite() {
                dist * (1.0 - 1e-4)
            } else {
                f32::INFINITY
            };
            assert!(same(tmax.0[i], want), "shadow_tmax({dist})");
            let s = offset(p[i], ng[i], d[i], eps);
            let w = o.get(i);
            assert!(
                same(w.x, s.x) && same(w.y, s.y) && same(w.z, s.z),
                "offset {} {} {}",
                p[i],
                ng[i],
                d[i]
            );
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(p: [Vec3; LANES], ng: [Vec3; LANES], d: [Vec3; LANES], eps: f32) {
        check(p, ng, d, eps)
    }

    /// 16,384 lanes, plain and AVX2: directions on both sides of the normal, exactly in the
    /// tangent plane (`ng · dir = 0`, ±0), awkward (NaN, ∞) values; several `eps`.
    #[test]
    fn offset8_matches_scalar_bits() {
        let mut rng = Rng(0x0ff5_e700_0000_0008);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let eps = [1e-4, 1e-6, rng.range(0.0, 1e-2)][(rng.bits() % 3) as usize];
            let p: [Vec3; LANES] = core::array::from_fn(|_| {
                Vec3::new(
                    rng.awkward(100.0),
                    rng.range(-100.0, 100.0),
                    rng.range(-1.0, 1.0),
                )
            });
            let ng: [Vec3; LANES] = core::array::from_fn(|_| direction(&mut rng));
            let d: [Vec3; LANES] = core::array::from_fn(|i| match rng.bits() % 6 {
                0 => ng[i].cross(Vec3::X),
                1 => -ng[i],
                _ => direction(&mut rng),
            });
            check(p, ng, d, eps);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(p, ng, d, eps) };
            }
        }
    }
}
