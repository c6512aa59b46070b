//! The lights of the diffuse cross-check scenes for eight shading points: the point light's
//! [`SceneLight::sample`] and the constant environment's `radiance`, `pdf` and `sample`
//! (`crate::light::EnvLight`). Lane `i` of every result has the bits of the scalar call for
//! lane `i`'s inputs; a scalar `None` is a cleared lane of [`LightSample8::valid`].

// Kernels the wide path may not use (yet): not dead code to the lint until `path.rs` wires
// them in (remove this once it uses them all).
#![allow(dead_code)]

use glam::Vec3;

use crate::light::{EnvKind, SceneLight};

use super::lanes::{F8, M8, V3x8};
use super::sampling8::{sample_uniform_sphere8, uniform_sphere_pdf8};

/// Eight light samples (`crate::light::LightSample` per lane): lane `i` is `Some` exactly
/// where `valid` is set; the other lanes' values are unspecified.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightSample8 {
    /// Unit directions towards the light (world).
    pub wi: V3x8,
    /// Distances to the sampled points (`INFINITY` for distant lights).
    pub dist: F8,
    /// Incident radiance (radiance × delta for delta lights).
    pub li: V3x8,
    /// Solid-angle densities (1 for delta lights), light selection not included.
    pub pdf: F8,
    /// Lanes of a delta light (no MIS).
    pub delta: M8,
    /// Lanes that have a sample.
    pub valid: M8,
}

/// A light with an eight-lane form (the others stay on the scalar path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Light8 {
    /// `SceneLight::Point`.
    Point {
        /// Position (world).
        position: Vec3,
        /// Radiant intensity.
        intensity: Vec3,
    },
    /// `SceneLight::Environment` with `EnvKind::Constant`.
    ConstantEnv(Vec3),
}

impl Light8 {
    /// The eight-lane form of `l`, if it has one.
    #[inline]
    pub fn new(l: &SceneLight) -> Option<Light8> {
        match l {
            SceneLight::Point {
                position,
                intensity,
            } => Some(Light8::Point {
                position: *position,
                intensity: *intensity,
            }),
            SceneLight::Environment(e) => match e.kind {
                EnvKind::Constant(c) => Some(Light8::ConstantEnv(c)),
                EnvKind::Map { .. } => None,
            },
            _ => None,
        }
    }

    /// `SceneLight::uses_sample`: whether [`Light8::sample8`] reads its `u`.
    #[inline(always)]
    pub fn uses_sample(&self) -> bool {
        matches!(self, Light8::ConstantEnv(_))
    }

    /// `SceneLight::sample` at the eight points `p` with the eight samples `u`.
    #[inline(always)]
    pub fn sample8(&self, p: V3x8, u: (F8, F8)) -> LightSample8 {
        match *self {
            Light8::Point {
                position,
                intensity,
            } => point_sample8(position, intensity, p),
            Light8::ConstantEnv(c) => constant_env_sample8(c, u),
        }
    }
}

/// The point light's `SceneLight::sample`: `wi = d / |d|`, `dist = |d|`, `li = I / |d|²` for
/// `d = position − p`; no sample where `|d|² > 0` fails (the light at the point, or NaN).
#[inline(always)]
pub(crate) fn point_sample8(position: Vec3, intensity: Vec3, p: V3x8) -> LightSample8 {
    let d = V3x8::splat(position) - p;
    let d2 = d.dot(d);
    let dist = d2.sqrt();
    LightSample8 {
        wi: d / dist,
        dist,
        li: V3x8::splat(intensity) / d2,
        pdf: F8::ONE,
        delta: M8::ALL,
        valid: d2.gt(F8::ZERO),
    }
}

/// The constant environment's `EnvLight::radiance` along any directions: `c` on every lane.
#[inline(always)]
pub(crate) fn constant_env_radiance8(c: Vec3) -> V3x8 {
    V3x8::splat(c)
}

/// The constant environment's `EnvLight::pdf` for any directions: the uniform sphere density.
#[inline(always)]
pub(crate) fn constant_env_pdf8() -> F8 {
    uniform_sphere_pdf8()
}

/// The constant environment's `SceneLight::sample` (any point): a uniform sphere direction,
/// radiance `c`, the uniform density, infinitely far; every lane valid.
#[inline(always)]
pub(crate) fn constant_env_sample8(c: Vec3, u: (F8, F8)) -> LightSample8 {
    let pdf = constant_env_pdf8();
    LightSample8 {
        wi: sample_uniform_sphere8(u),
        dist: F8::splat(f32::INFINITY),
        li: V3x8::splat(c),
        pdf,
        delta: M8::NONE,
        valid: pdf.gt(F8::ZERO),
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::frame8::tests::direction;
    use super::super::lanes::LANES;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use crate::light::{EnvLight, Environment, Light};
    use glam::Vec2;

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    fn check(lights: &[SceneLight], p: [Vec3; LANES], u: [Vec2; LANES], d: [Vec3; LANES]) {
        let p8 = V3x8::from_fn(|i| p[i]);
        let u8 = (F8::from_fn(|i| u[i].x), F8::from_fn(|i| u[i].y));
        for l in lights {
            let l8 = Light8::new(l).expect("an eight-lane light");
            assert_eq!(l8.uses_sample(), l.uses_sample());
            let s = l8.sample8(p8, u8);
            for i in 0..LANES {
                match l.sample(p[i], u[i]) {
                    None => assert!(!s.valid.get(i), "{l:?} at {}: scalar None", p[i]),
                    Some(ls) => {
                        assert!(s.valid.get(i), "{l:?} at {}: scalar Some", p[i]);
                        assert!(same3(s.wi.get(i), ls.wi), "wi {l:?} at {}", p[i]);
                        assert!(same3(s.li.get(i), ls.li), "li {l:?} at {}", p[i]);
                        assert!(same(s.dist.0[i], ls.dist) && same(s.pdf.0[i], ls.pdf));
                        assert_eq!(s.delta.get(i), ls.delta);
                    }
                }
            }
            if let (SceneLight::Environment(e), Light8::ConstantEnv(c)) = (l, l8) {
                let (r, pdf) = (constant_env_radiance8(c), constant_env_pdf8());
                for i in 0..LANES {
                    assert!(same3(r.get(i), e.radiance(d[i])));
                    assert!(same(pdf.0[i], e.pdf(d[i])));
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(lights: &[SceneLight], p: [Vec3; LANES], u: [Vec2; LANES], d: [Vec3; LANES]) {
        check(lights, p, u, d)
    }

    /// 16,384 shading points per light, plain and AVX2: random points, the light position
    /// itself (no sample), points a few ulps from it, far away, NaN; several intensities and
    /// environment colours; `u` with the ends 0 and 1 − ε.
    #[test]
    fn light8_matches_scalar_bits() {
        let mut rng = Rng(0x11e7_0000_dead_0007);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let pos = Vec3::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(0.0, 5.0),
            );
            let lights = [
                SceneLight::from_light(&Light::Point {
                    position: pos,
                    intensity: Vec3::new(rng.range(0.0, 50.0), rng.range(0.0, 5.0), 1.0),
                }),
                SceneLight::Environment(EnvLight::new(&Environment::Constant(Vec3::new(
                    rng.unit(),
                    rng.range(0.0, 3.0),
                    0.25,
                )))),
            ];
            let p: [Vec3; LANES] = core::array::from_fn(|_| match rng.bits() % 8 {
                0 => pos,
                1 => Vec3::new(pos.x, f32::from_bits(pos.y.to_bits() + 1), pos.z),
                2 => pos + direction(&mut rng) * 1e-6,
                3 => Vec3::new(rng.awkward(1e3), rng.awkward(1e3), rng.awkward(1e3)),
                _ => Vec3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 0.0),
            });
            let u: [Vec2; LANES] = core::array::from_fn(|_| Vec2::new(rng.unit(), rng.unit()));
            let d: [Vec3; LANES] = core::array::from_fn(|_| direction(&mut rng));
            check(&lights, p, u, d);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(&lights, p, u, d) };
            }
        }
    }
}
