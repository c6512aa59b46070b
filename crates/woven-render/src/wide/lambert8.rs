//! [`woven_core::Lambert`] for eight lanes (eight shading points, each with its own
//! albedo), in the local shading frame: lane `i` of [`eval8`], [`pdf8`] and [`sample8`] has the
//! bits of the scalar `eval`, `pdf` and `sample` for lane `i`'s inputs. Lambert is never delta.

use core::f32::consts::FRAC_1_PI as INV_PI;

use super::lanes::{F8, M8, V3x8};
use super::sampling8::{cosine_hemisphere_pdf8, sample_cosine_hemisphere8};

/// `Lambert::eval`: `albedo · (1/π · |cos θi|)` where `wo.z · wi.z > 0`, else 0.
#[inline(always)]
pub(crate) fn eval8(albedo: V3x8, wo: V3x8, wi: V3x8) -> V3x8 {
    let same_side = (wo.z * wi.z).gt(F8::ZERO);
    same_side.select3(albedo * (INV_PI * wi.z.abs()), V3x8::ZERO)
}

/// `Lambert::pdf`: the cosine-hemisphere density of `|cos θi|` where `wo.z · wi.z > 0`, else 0.
#[inline(always)]
pub(crate) fn pdf8(wo: V3x8, wi: V3x8) -> F8 {
    let same_side = (wo.z * wi.z).gt(F8::ZERO);
    same_side.select(cosine_hemisphere_pdf8(wi.z.abs()), F8::ZERO)
}

/// An eight-lane `Option<BsdfSample>`: lane `i` is `Some` exactly where `valid` is set; the
/// other lanes' `wi`, `weight` and `pdf` are unspecified. `delta` is false on every lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BsdfSample8 {
    /// Sampled direction (local frame).
    pub wi: V3x8,
    /// `f · |cos θi| / pdf`.
    pub weight: V3x8,
    /// Solid-angle density of `wi`.
    pub pdf: F8,
    /// Lanes that have a sample.
    pub valid: M8,
}

/// `Lambert::sample` (the lobe number `uc` is not read): the cosine-hemisphere direction
/// mirrored to `wo`'s side; no sample where `wo.z == 0` or the density is not positive.
#[inline(always)]
pub(crate) fn sample8(albedo: V3x8, wo: V3x8, u: (F8, F8)) -> BsdfSample8 {
    let mut wi = sample_cosine_hemisphere8(u);
    wi.z = wo.z.lt(F8::ZERO).select(-wi.z, wi.z);
    let pdf = cosine_hemisphere_pdf8(wi.z.abs());
    let valid = !wo.z.eq(F8::ZERO) & !pdf.le(F8::ZERO);
    BsdfSample8 {
        wi,
        weight: albedo,
        pdf,
        valid,
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::frame8::tests::direction;
    use super::super::lanes::LANES;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use glam::{Vec2, Vec3};
    use woven_core::Bsdf;
    use woven_core::Lambert;

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    fn check(albedo: [Vec3; LANES], wo: [Vec3; LANES], wi: [Vec3; LANES], u: [Vec2; LANES]) {
        let v = |a: &[Vec3; LANES]| V3x8::from_fn(|i| a[i]);
        let (a8, wo8, wi8) = (v(&albedo), v(&wo), v(&wi));
        let u8 = (F8::from_fn(|i| u[i].x), F8::from_fn(|i| u[i].y));
        let (e, p, s) = (eval8(a8, wo8, wi8), pdf8(wo8, wi8), sample8(a8, wo8, u8));
        for i in 0..LANES {
            let b = Lambert { albedo: albedo[i] };
            assert!(
                same3(e.get(i), b.eval(wo[i], wi[i])),
                "eval {} {}",
                wo[i],
                wi[i]
            );
            assert!(same(p.0[i], b.pdf(wo[i], wi[i])), "pdf {} {}", wo[i], wi[i]);
            match b.sample(wo[i], 0.5, u[i]) {
                None => assert!(!s.valid.get(i), "sample {} {}: scalar None", wo[i], u[i]),
                Some(bs) => {
                    assert!(s.valid.get(i), "sample {} {}: scalar Some", wo[i], u[i]);
                    assert!(same3(s.wi.get(i), bs.wi) && same3(s.weight.get(i), bs.weight));
                    assert!(same(s.pdf.0[i], bs.pdf) && !bs.delta);
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(albedo: [Vec3; LANES], wo: [Vec3; LANES], wi: [Vec3; LANES], u: [Vec2; LANES]) {
        check(albedo, wo, wi, u)
    }

    /// 16,384 lanes, plain and AVX2: `wo`/`wi` random (both sides), grazing (`z = 0`, ±0),
    /// along the normal, NaN / infinite; `u` with the ends 0 and 1 − ε and the disk centre.
    #[test]
    fn lambert8_matches_scalar_bits() {
        let mut rng = Rng(0x1a3b_e127_0000_0042);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let dir = |rng: &mut Rng| match rng.bits() % 8 {
                0 => {
                    let mut d = direction(rng);
                    d.z = [0.0, -0.0][(rng.bits() % 2) as usize];
                    d
                }
                _ => direction(rng),
            };
            let albedo: [Vec3; LANES] =
                core::array::from_fn(|_| Vec3::new(rng.unit(), rng.unit(), rng.unit()));
            let wo: [Vec3; LANES] = core::array::from_fn(|_| dir(&mut rng));
            let wi: [Vec3; LANES] = core::array::from_fn(|_| dir(&mut rng));
            let u: [Vec2; LANES] = core::array::from_fn(|_| match rng.bits() % 8 {
                0 => Vec2::splat(0.5),
                1 => Vec2::new(1.0 - f32::EPSILON / 2.0, rng.unit()),
                _ => Vec2::new(rng.unit(), rng.unit()),
            });
            check(albedo, wo, wi, u);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(albedo, wo, wi, u) };
            }
        }
    }
}
