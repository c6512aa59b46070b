//! The lights of the diffuse cross-check scenes for eight shading points: the point light's
//! [`SceneLight::sample`] and the constant environment's `radiance`, `pdf` and `sample`
//! (`crate::light::EnvLight`), and the escaped-ray term `crate::integrator::add_escaped` of
//! such scenes ([`Escape8`]). Lane `i` of every result has the bits of the scalar call for
//! lane `i`'s inputs; a scalar `None` is a cleared lane of [`LightSample8::valid`].

use glam::Vec3;

use crate::integrator::PathOptions;
use crate::light::{EnvKind, SceneLight};
use crate::scene::Scene;

use super::lanes::{F8, LANES, M8, V3x8};
use super::sampler8::Sampler8;
use super::sampling8::{power_heuristic8, sample_uniform_sphere8, uniform_sphere_pdf8};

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

/// What rays escaping the scene bring back (`crate::integrator::add_escaped`), for scenes
/// whose distant light is at most a constant environment (no map, no cone-shaped distant
/// lights).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Escape8 {
    /// The constant environment's radiance, if there is an environment.
    env: Option<Vec3>,
    /// MIS off (`PathOptions::bsdf_only`): every escape has weight 1.
    bsdf_only: bool,
}

impl Escape8 {
    /// The escape term of `scene` under `opts`; `None` when the scene has an environment map
    /// or a cone-shaped distant light (those stay on the scalar path).
    #[inline]
    pub fn new(scene: &Scene, opts: &PathOptions) -> Option<Escape8> {
        if !scene.distant_cones.is_empty() {
            return None;
        }
        let env = match scene.env_light {
            None => None,
            Some(ei) => match scene.lights.get(ei as usize)? {
                SceneLight::Environment(e) => match e.kind {
                    EnvKind::Constant(c) => Some(c),
                    EnvKind::Map { .. } => return None,
                },
                _ => return None,
            },
        };
        Some(Escape8 {
            env,
            bsdf_only: opts.bsdf_only,
        })
    }

    /// `add_escaped` on every lane: `l + (β · L_e) · w` with `w = 1` where `prev_delta` is set
    /// (or MIS is off), else the power heuristic of `prev_pdf` against `sel_pdf ·` the
    /// environment's pdf; `l` unchanged without an environment. The ray directions do not
    /// matter for a constant environment. Apply it to the escaped lanes only (a select).
    #[inline(always)]
    pub fn add8(&self, l: V3x8, beta: V3x8, prev_pdf: F8, prev_delta: M8, sel_pdf: f32) -> V3x8 {
        let Some(c) = self.env else {
            return l;
        };
        let w = if self.bsdf_only {
            F8::ONE
        } else {
            let mis = power_heuristic8(prev_pdf, sel_pdf * constant_env_pdf8());
            prev_delta.select(F8::ONE, mis)
        };
        l + beta * constant_env_radiance8(c) * w
    }
}

/// Next-event estimation's light choice and sample for eight shading points, when every light
/// of the scene (at most [`Lights8::MAX`]) has an eight-lane form: lane `i` draws from its
/// stream exactly what the scalar vertex draws (the choice — skipped for one light —, then two
/// numbers for the light sample, read only by lights that use them) and gets the scalar
/// `SceneLight::sample` of its chosen light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lights8 {
    lights: [Light8; Lights8::MAX],
    n: usize,
}

impl Lights8 {
    /// Most lights handled.
    pub const MAX: usize = 4;

    /// The scene's lights, if there are 1 to [`Lights8::MAX`] and all have eight-lane forms.
    pub fn new(lights: &[SceneLight]) -> Option<Lights8> {
        if lights.is_empty() || lights.len() > Self::MAX {
            return None;
        }
        let mut l = [Light8::ConstantEnv(Vec3::ZERO); Self::MAX];
        for (dst, src) in l.iter_mut().zip(lights) {
            *dst = Light8::new(src)?;
        }
        Some(Lights8 {
            lights: l,
            n: lights.len(),
        })
    }

    /// Draws the lanes `m`'s numbers from `sampler` and samples their chosen lights at `p`.
    #[inline(always)]
    pub fn sample8(&self, p: V3x8, sampler: &mut Sampler8, m: M8) -> LightSample8 {
        let n = self.n;
        if n == 1 {
            // One light: the choice is 0 whatever the number; skip it.
            sampler.skip_where::<1>(m);
            let light = &self.lights[0];
            let u = if light.uses_sample() {
                sampler.next_2d_where(m)
            } else {
                sampler.skip_where::<2>(m);
                (F8::ZERO, F8::ZERO)
            };
            return light.sample8(p, u);
        }
        let uc = sampler.next_1d_where(m);
        let k: [usize; LANES] =
            core::array::from_fn(|i| ((uc.0[i] * n as f32) as usize).min(n - 1));
        // A light that reads no sample skips the same two numbers.
        let u = sampler.next_2d_where(m);
        let mut ls = self.lights[0].sample8(p, u);
        for (j, light) in self.lights.iter().enumerate().take(n).skip(1) {
            let pick = M8::from_fn(|i| k[i] == j);
            if pick.any() {
                let s = light.sample8(p, u);
                ls = LightSample8 {
                    wi: pick.select3(s.wi, ls.wi),
                    dist: pick.select(s.dist, ls.dist),
                    li: pick.select3(s.li, ls.li),
                    pdf: pick.select(s.pdf, ls.pdf),
                    delta: (pick & s.delta) | (!pick & ls.delta),
                    valid: (pick & s.valid) | (!pick & ls.valid),
                };
            }
        }
        ls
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

    fn scene(lights: &[Light], env: Option<Environment>) -> Scene {
        use crate::{Camera, LookAt, Material, Mesh, SceneBuilder};
        let mut b = SceneBuilder::new();
        let quad = b.add_mesh(Mesh::rectangle(2.0, 2.0, 1, 1).unwrap());
        let white = b.add_material(Material::Diffuse {
            reflectance: Vec3::splat(0.5),
            texture: None,
        });
        b.add_instance(quad, white, glam::Affine3A::IDENTITY);
        for l in lights {
            b.add_light(*l);
        }
        if let Some(e) = env {
            b.set_environment(e);
        }
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: Vec3::new(0.0, -2.0, 2.0),
                target: Vec3::ZERO,
                up: Vec3::Z,
            },
            fov_y_degrees: 40.0,
        });
        b.build().unwrap()
    }

    fn check_escape(scene: &Scene, opts: &PathOptions, rng: &mut Rng, avx2: bool) {
        let e = Escape8::new(scene, opts).expect("an eight-lane escape");
        let (_, sel_pdf) = crate::integrator::path_constants(scene);
        for _ in 0..512 {
            let v = |rng: &mut Rng| Vec3::new(rng.unit(), rng.range(0.0, 4.0), rng.awkward(2.0));
            let l: [Vec3; LANES] = core::array::from_fn(|_| v(rng));
            let beta: [Vec3; LANES] = core::array::from_fn(|_| v(rng));
            let d: [Vec3; LANES] = core::array::from_fn(|_| direction(rng));
            let pdf: [f32; LANES] = core::array::from_fn(|_| match rng.bits() % 4 {
                0 => rng.awkward(1e3),
                1 => 2e19,
                _ => rng.range(0.0, 3.0),
            });
            let delta = M8::from_bits(rng.bits() as u8);
            let run = || {
                e.add8(
                    V3x8::from_fn(|i| l[i]),
                    V3x8::from_fn(|i| beta[i]),
                    F8(pdf),
                    delta,
                    sel_pdf,
                )
            };
            #[target_feature(enable = "avx2")]
            fn run_avx2(f: impl Fn() -> V3x8) -> V3x8 {
                f()
            }
            let mut outs = vec![run()];
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked by the caller).
                outs.push(unsafe { run_avx2(run) });
            }
            for out in outs {
                for i in 0..LANES {
                    let s = crate::integrator::add_escaped(
                        scene,
                        l[i].into(),
                        d[i],
                        beta[i].into(),
                        pdf[i],
                        delta.get(i),
                        sel_pdf,
                        opts,
                    );
                    assert!(
                        same3(out.get(i), s.into()),
                        "escape {} {} {}",
                        beta[i],
                        pdf[i],
                        delta.get(i)
                    );
                }
            }
        }
    }

    /// `Escape8::add8` against the scalar `add_escaped` (8,192 lanes per scene and option,
    /// plain and AVX2): constant environment with and without a point light (two selection
    /// probabilities), no environment, MIS on and off; pdfs 0, huge, infinite, NaN; delta and
    /// non-delta previous samples. Map environments and sun cones have no eight-lane form.
    #[test]
    fn escape8_matches_scalar_bits() {
        let mut rng = Rng(0xe5ca_9e00_0000_0009);
        let avx2 = is_x86_feature_detected!("avx2");
        let point = Light::Point {
            position: Vec3::new(0.2, 0.1, 1.5),
            intensity: Vec3::splat(3.0),
        };
        let env = || Some(Environment::Constant(Vec3::new(1.0, 0.9, 0.8)));
        for bsdf_only in [false, true] {
            let opts = PathOptions {
                max_depth: 5,
                max_null_events: 4,
                rr_depth: 3,
                bsdf_only,
            };
            for sc in [
                scene(&[point], env()),
                scene(&[], env()),
                scene(&[point], None),
            ] {
                check_escape(&sc, &opts, &mut rng, avx2);
            }
            let sun = Light::Directional {
                to_light: Vec3::Z,
                irradiance: Vec3::ONE,
                angular_radius_degrees: 2.0,
            };
            assert!(Escape8::new(&scene(&[sun], env()), &opts).is_none());
            let map = Environment::Map {
                map: crate::EnvMap {
                    width: 2,
                    height: 1,
                    texels: vec![Vec3::ONE, Vec3::splat(2.0)],
                },
                scale: 1.0,
                rotation: glam::Mat3::IDENTITY,
            };
            assert!(Escape8::new(&scene(&[point], Some(map)), &opts).is_none());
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
