//! Lights: point, spot, directional (a sun with an angular radius), area lights (emissive mesh
//! instances) and the environment (constant or an importance-sampled lat-long map).

use glam::{Mat3, Vec2, Vec3};
use woven_core::Frame;
use woven_core::sampling::UNIFORM_SPHERE_PDF;
use woven_core::sampling::sample_uniform_cone;
use woven_core::sampling::sample_uniform_sphere;
use woven_core::sampling::sample_uniform_triangle;
use woven_core::sampling::uniform_cone_pdf;

use crate::distribution::{Distribution1D, Distribution2D};
use crate::texture::EnvMap;

/// A light that is not geometry (area lights come from [`crate::Material::Emission`] on mesh
/// instances).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// An isotropic point light.
    Point {
        /// Position (world).
        position: Vec3,
        /// Radiant intensity (W/sr per RGB channel, ≥ 0).
        intensity: Vec3,
    },
    /// A spot light with a smooth falloff between `falloff_start_degrees` and
    /// `cone_angle_degrees` from its axis.
    Spot {
        /// Position (world).
        position: Vec3,
        /// Axis direction (world, any length > 0).
        direction: Vec3,
        /// Radiant intensity on the axis (W/sr per RGB channel, ≥ 0).
        intensity: Vec3,
        /// Half-angle of the cone outside which there is no light, degrees in `(0, 180]`.
        cone_angle_degrees: f32,
        /// Half-angle where the falloff starts, degrees in `[0, cone_angle_degrees]`.
        falloff_start_degrees: f32,
    },
    /// A distant light (the sun): uniform radiance in a cone of `angular_radius_degrees`
    /// around `to_light`; 0 gives a delta (parallel) light.
    Directional {
        /// Direction from the scene towards the light (world, any length > 0).
        to_light: Vec3,
        /// Irradiance on a surface facing the light (W/m² per RGB channel, ≥ 0).
        irradiance: Vec3,
        /// Angular radius in degrees in `[0, 90)` (the sun: about 0.27).
        angular_radius_degrees: f32,
    },
}

/// Light arriving from infinitely far away in every direction not blocked by geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance from every direction.
    Constant(Vec3),
    /// A lat-long radiance map (see [`EnvMap`] for the direction convention), times `scale`,
    /// rotated by `rotation` (map space → world; a rotation matrix).
    Map {
        /// The image.
        map: EnvMap,
        /// Multiplier (≥ 0).
        scale: f32,
        /// Map space → world rotation.
        rotation: Mat3,
    },
}

impl Light {
    /// Checks the parameters; the error text names the offending one.
    pub(crate) fn validate(&self) -> Result<(), &'static str> {
        let nonneg = |v: Vec3| v.is_finite() && v.min_element() >= 0.0;
        let dir = |v: Vec3| v.is_finite() && v.length_squared() > 0.0;
        match *self {
            Light::Point {
                position,
                intensity,
            } => {
                if !position.is_finite() {
                    return Err("position must be finite");
                }
                if !nonneg(intensity) {
                    return Err("intensity must be finite and >= 0");
                }
            }
            Light::Spot {
                position,
                direction,
                intensity,
                cone_angle_degrees,
                falloff_start_degrees,
            } => {
                if !position.is_finite() {
                    return Err("position must be finite");
                }
                if !dir(direction) {
                    return Err("direction must be finite and non-zero");
                }
                if !nonneg(intensity) {
                    return Err("intensity must be finite and >= 0");
                }
                if !(cone_angle_degrees > 0.0 && cone_angle_degrees <= 180.0) {
                    return Err("cone_angle_degrees must be in (0, 180]");
                }
                if !(falloff_start_degrees >= 0.0 && falloff_start_degrees <= cone_angle_degrees) {
                    return Err("falloff_start_degrees must be in [0, cone_angle_degrees]");
                }
            }
            Light::Directional {
                to_light,
                irradiance,
                angular_radius_degrees,
            } => {
                if !dir(to_light) {
                    return Err("to_light must be finite and non-zero");
                }
                if !nonneg(irradiance) {
                    return Err("irradiance must be finite and >= 0");
                }
                if !(0.0..90.0).contains(&angular_radius_degrees) {
                    return Err("angular_radius_degrees must be in [0, 90)");
                }
            }
        }
        Ok(())
    }
}

/// Unit direction, distance and squared distance from `p` to a point light at `position`
/// (`None` when they coincide).
#[inline]
fn towards(position: Vec3, p: Vec3) -> Option<(Vec3, f32, f32)> {
    let d = position - p;
    let d2 = d.length_squared();
    if !(d2 > 0.0) {
        return None;
    }
    let dist = d2.sqrt();
    Some((d / dist, dist, d2))
}

/// A light sample seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightSample {
    /// Unit direction towards the light.
    pub wi: Vec3,
    /// Distance to the sampled point (`INFINITY` for distant lights).
    pub dist: f32,
    /// Incident radiance (or, for delta lights, radiance × delta so that `li / pdf` is right).
    pub li: Vec3,
    /// Solid-angle density (1 for delta lights), light selection not included.
    pub pdf: f32,
    /// Delta light: no MIS.
    pub delta: bool,
}

/// An emissive mesh instance, in world space.
#[derive(Clone, Debug)]
pub(crate) struct AreaLight {
    pub radiance: Vec3,
    pub two_sided: bool,
    pub tris: Vec<[Vec3; 3]>,
    pub select: Distribution1D,
    pub area: f32,
}

/// A distant light in preprocessed form.
#[derive(Clone, Debug)]
pub(crate) struct EnvLight {
    pub rotation: Mat3,
    pub inv_rotation: Mat3,
    pub kind: EnvKind,
}

#[derive(Clone, Debug)]
pub(crate) enum EnvKind {
    Constant(Vec3),
    Map {
        width: u32,
        height: u32,
        texels: Vec<Vec3>,
        scale: f32,
        dist: Distribution2D,
    },
}

/// A light in preprocessed form (closed enum).
#[derive(Clone, Debug)]
pub(crate) enum SceneLight {
    Point {
        position: Vec3,
        intensity: Vec3,
    },
    Spot {
        position: Vec3,
        axis: Vec3,
        intensity: Vec3,
        cos_total: f32,
        cos_start: f32,
    },
    Directional {
        to_light: Vec3,
        frame: Frame,
        /// Radiance inside the cone (or the irradiance when delta).
        radiance: Vec3,
        cos_max: f32,
        delta: bool,
    },
    Area(AreaLight),
    Environment(EnvLight),
}

/// Direction (map space) ↔ map coordinates in `[0, 1)²`.
#[inline]
pub(crate) fn dir_to_uv(d: Vec3) -> Vec2 {
    // atan2 keeps θ accurate near the poles (acos is ill-conditioned there).
    let theta = (d.x * d.x + d.z * d.z).sqrt().atan2(d.y);
    let mut phi = d.z.atan2(d.x);
    if phi < 0.0 {
        phi += std::f32::consts::TAU;
    }
    Vec2::new(
        (phi / std::f32::consts::TAU).clamp(0.0, 1.0 - f32::EPSILON),
        (theta / std::f32::consts::PI).clamp(0.0, 1.0 - f32::EPSILON),
    )
}

#[inline]
pub(crate) fn uv_to_dir(uv: Vec2) -> (Vec3, f32) {
    let phi = uv.x * std::f32::consts::TAU;
    let theta = uv.y * std::f32::consts::PI;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    (Vec3::new(st * cp, ct, st * sp), st)
}

impl EnvLight {
    pub fn new(env: &Environment) -> EnvLight {
        match env {
            Environment::Constant(c) => EnvLight {
                rotation: Mat3::IDENTITY,
                inv_rotation: Mat3::IDENTITY,
                kind: EnvKind::Constant(*c),
            },
            Environment::Map {
                map,
                scale,
                rotation,
            } => {
                let (w, h) = (map.width as usize, map.height as usize);
                let mut weights = vec![0.0f32; w * h];
                for y in 0..h {
                    let st = (std::f32::consts::PI * (y as f32 + 0.5) / h as f32).sin();
                    for x in 0..w {
                        let c = map.texels[y * w + x];
                        let lum = (c.x + c.y + c.z) / 3.0;
                        // sin θ: the solid angle of a lat-long texel.
                        weights[y * w + x] = lum.max(0.0) * st;
                    }
                }
                EnvLight {
                    rotation: *rotation,
                    inv_rotation: rotation.transpose(),
                    kind: EnvKind::Map {
                        width: map.width,
                        height: map.height,
                        texels: map.texels.clone(),
                        scale: *scale,
                        dist: Distribution2D::new(&weights, w, h),
                    },
                }
            }
        }
    }

    /// Radiance arriving along world direction `-dir` (i.e. seen looking along `dir`).
    #[inline]
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        match &self.kind {
            EnvKind::Constant(c) => *c,
            EnvKind::Map {
                width,
                height,
                texels,
                scale,
                ..
            } => {
                let uv = dir_to_uv(self.inv_rotation * dir);
                let x = ((uv.x * *width as f32) as usize).min(*width as usize - 1);
                let y = ((uv.y * *height as f32) as usize).min(*height as usize - 1);
                texels[y * *width as usize + x] * *scale
            }
        }
    }

    /// Sample a direction: `(wi, radiance, solid-angle pdf)`.
    #[inline(always)]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, Vec3, f32)> {
        match &self.kind {
            EnvKind::Constant(c) => Some((sample_uniform_sphere(u), *c, UNIFORM_SPHERE_PDF)),
            EnvKind::Map { dist, .. } => {
                let (uv, p) = dist.sample(u);
                let (d, st) = uv_to_dir(uv);
                if st <= 0.0 || p <= 0.0 {
                    return None;
                }
                let pdf = p / (2.0 * std::f32::consts::PI * std::f32::consts::PI * st);
                let wi = (self.rotation * d).normalize();
                Some((wi, self.radiance(wi), pdf))
            }
        }
    }

    /// Solid-angle pdf of [`EnvLight::sample`] for the world direction `wi`.
    #[inline]
    pub fn pdf(&self, wi: Vec3) -> f32 {
        match &self.kind {
            EnvKind::Constant(_) => UNIFORM_SPHERE_PDF,
            EnvKind::Map { dist, .. } => {
                let uv = dir_to_uv(self.inv_rotation * wi);
                let st = (uv.y * std::f32::consts::PI).sin();
                if st <= 0.0 {
                    return 0.0;
                }
                dist.pdf(uv) / (2.0 * std::f32::consts::PI * std::f32::consts::PI * st)
            }
        }
    }
}

#[inline]
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl SceneLight {
    pub fn from_light(l: &Light) -> SceneLight {
        match *l {
            Light::Point {
                position,
                intensity,
            } => SceneLight::Point {
                position,
                intensity,
            },
            Light::Spot {
                position,
                direction,
                intensity,
                cone_angle_degrees,
                falloff_start_degrees,
            } => SceneLight::Spot {
                position,
                axis: direction.normalize(),
                intensity,
                cos_total: cone_angle_degrees.to_radians().cos(),
                cos_start: falloff_start_degrees.to_radians().cos(),
            },
            Light::Directional {
                to_light,
                irradiance,
                angular_radius_degrees,
            } => {
                let d = to_light.normalize();
                let a = angular_radius_degrees.to_radians();
                let delta = a <= 0.0;
                // E = L π sin²α for a uniform cone of half-angle α.
                let radiance = if delta {
                    irradiance
                } else {
                    irradiance / (std::f32::consts::PI * a.sin() * a.sin())
                };
                SceneLight::Directional {
                    to_light: d,
                    frame: Frame::from_normal(d),
                    radiance,
                    cos_max: a.cos(),
                    delta,
                }
            }
        }
    }

    /// True when [`SceneLight::sample`] reads its `u` (all but point, spot and parallel
    /// lights, which have one direction per shading point).
    #[inline(always)]
    pub fn uses_sample(&self) -> bool {
        match self {
            SceneLight::Point { .. } | SceneLight::Spot { .. } => false,
            SceneLight::Directional { delta, .. } => !*delta,
            SceneLight::Area(_) | SceneLight::Environment(_) => true,
        }
    }

    /// Sample incident light at `p`.
    #[inline(always)]
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            SceneLight::Point {
                position,
                intensity,
            } => {
                let (wi, dist, d2) = towards(*position, p)?;
                Some(LightSample {
                    wi,
                    dist,
                    li: *intensity / d2,
                    pdf: 1.0,
                    delta: true,
                })
            }
            SceneLight::Spot {
                position,
                axis,
                intensity,
                cos_total,
                cos_start,
            } => {
                let (wi, dist, d2) = towards(*position, p)?;
                let c = (-wi).dot(*axis);
                let f = smoothstep(*cos_total, *cos_start, c);
                if f <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    wi,
                    dist,
                    li: *intensity * (f / d2),
                    pdf: 1.0,
                    delta: true,
                })
            }
            SceneLight::Directional {
                to_light,
                frame,
                radiance,
                cos_max,
                delta,
            } => {
                if *delta {
                    return Some(LightSample {
                        wi: *to_light,
                        dist: f32::INFINITY,
                        li: *radiance,
                        pdf: 1.0,
                        delta: true,
                    });
                }
                let wi = frame.to_world(sample_uniform_cone(u, *cos_max)).normalize();
                Some(LightSample {
                    wi,
                    dist: f32::INFINITY,
                    li: *radiance,
                    pdf: uniform_cone_pdf(*cos_max),
                    delta: false,
                })
            }
            SceneLight::Area(a) => {
                let (ti, ptri) = a.select.sample_discrete(u.x);
                // Reuse u.x within the selected cell.
                let tri = a.tris[ti];
                let (c0, c1) = (cum(&a.select, ti), cum(&a.select, ti) + ptri);
                let ux = if c1 > c0 {
                    ((u.x - c0) / (c1 - c0)).clamp(0.0, 1.0 - f32::EPSILON)
                } else {
                    0.5
                };
                let b = sample_uniform_triangle(Vec2::new(ux, u.y));
                let q = tri[0] * (1.0 - b.x - b.y) + tri[1] * b.x + tri[2] * b.y;
                let ng = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
                let d = q - p;
                let d2 = d.length_squared();
                if !(d2 > 0.0) || ng == Vec3::ZERO {
                    return None;
                }
                let dist = d2.sqrt();
                let wi = d / dist;
                let cos_l = -wi.dot(ng);
                if cos_l.abs() <= 1e-7 || (!a.two_sided && cos_l <= 0.0) {
                    return None;
                }
                // Uniform by area over the whole instance: pdf_A = 1 / area.
                let pdf = d2 / (cos_l.abs() * a.area);
                Some(LightSample {
                    wi,
                    dist,
                    li: a.radiance,
                    pdf,
                    delta: false,
                })
            }
            SceneLight::Environment(e) => {
                let (wi, li, pdf) = e.sample(u)?;
                if !(pdf > 0.0) {
                    return None;
                }
                Some(LightSample {
                    wi,
                    dist: f32::INFINITY,
                    li,
                    pdf,
                    delta: false,
                })
            }
        }
    }
}

/// Cumulative probability before cell `i` (the selection CDF).
#[inline]
fn cum(d: &Distribution1D, i: usize) -> f32 {
    d.cdf_at(i)
}

impl Distribution1D {
    /// The CDF value at the start of cell `i`.
    #[inline]
    pub(crate) fn cdf_at(&self, i: usize) -> f32 {
        self.cdf_slice()[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use woven_core::testing::Pcg32;

    /// Lights with `uses_sample() == false` return the same sample for any `u` (the path
    /// skips those numbers), and the others do read it.
    #[test]
    fn lights_that_ignore_the_sample_say_so() {
        let lights = [
            Light::Point {
                position: Vec3::new(0.5, 0.3, 1.5),
                intensity: Vec3::splat(4.0),
            },
            Light::Spot {
                position: Vec3::new(0.0, 0.0, 2.0),
                direction: Vec3::NEG_Z,
                intensity: Vec3::ONE,
                cone_angle_degrees: 60.0,
                falloff_start_degrees: 20.0,
            },
            Light::Directional {
                to_light: Vec3::new(0.2, 0.1, 1.0),
                irradiance: Vec3::ONE,
                angular_radius_degrees: 0.0,
            },
            Light::Directional {
                to_light: Vec3::new(0.2, 0.1, 1.0),
                irradiance: Vec3::ONE,
                angular_radius_degrees: 5.0,
            },
        ];
        let p = Vec3::new(0.1, -0.2, 0.0);
        let key = |s: Option<LightSample>| s.map(|s| (s.wi, s.dist, s.li, s.pdf, s.delta));
        for l in &lights {
            let sl = SceneLight::from_light(l);
            let a = key(sl.sample(p, Vec2::new(0.1, 0.2)));
            let b = key(sl.sample(p, Vec2::new(0.8, 0.9)));
            assert!(a.is_some());
            assert_eq!(a == b, !sl.uses_sample(), "{l:?}");
        }
        let env = SceneLight::Environment(EnvLight::new(&Environment::Constant(Vec3::ONE)));
        assert!(env.uses_sample());
    }

    fn map() -> Environment {
        let (w, h) = (32u32, 16u32);
        let texels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                Vec3::splat(
                    0.1 + if (5..8).contains(&x) && (3..5).contains(&y) {
                        50.0
                    } else {
                        0.0
                    },
                )
            })
            .collect();
        Environment::Map {
            map: EnvMap {
                width: w,
                height: h,
                texels,
            },
            scale: 2.0,
            rotation: Mat3::from_rotation_x(0.4),
        }
    }

    #[test]
    fn env_importance_and_uniform_sampling_agree_in_the_mean() {
        let env = EnvLight::new(&map());
        let n = Vec3::new(0.2, 0.9, 0.3).normalize();
        let mut rng = Pcg32::new(3, 4);
        let count = 400_000;
        let (mut is, mut is2, mut un, mut un2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..count {
            // Importance sampled: L cos / pdf, and pdf() agrees with the sample's pdf.
            let (wi, li, pdf) = env.sample(rng.vec2()).unwrap();
            assert!(
                (env.pdf(wi) - pdf).abs() <= 1e-3 * pdf,
                "{} vs {pdf}",
                env.pdf(wi)
            );
            assert!((env.radiance(wi) - li).length() <= 1e-6 * li.length());
            let v = (li.x * wi.dot(n).max(0.0) / pdf) as f64;
            is += v;
            is2 += v * v;
            // Uniform sphere.
            let w = sample_uniform_sphere(rng.vec2());
            let v = (env.radiance(w).x * w.dot(n).max(0.0) / UNIFORM_SPHERE_PDF) as f64;
            un += v;
            un2 += v * v;
        }
        let c = count as f64;
        let (mi, mu) = (is / c, un / c);
        let (si, su) = (
            ((is2 / c - mi * mi) / c).sqrt(),
            ((un2 / c - mu * mu) / c).sqrt(),
        );
        assert!(
            (mi - mu).abs() < 4.0 * (si * si + su * su).sqrt(),
            "{mi} ± {si} vs {mu} ± {su}"
        );
        // Importance sampling is the better estimator here.
        assert!(si < su);
    }

    #[test]
    fn sun_cone_radiance_reproduces_the_irradiance() {
        let l = SceneLight::from_light(&Light::Directional {
            to_light: Vec3::new(0.3, 0.2, 1.0),
            irradiance: Vec3::splat(3.0),
            angular_radius_degrees: 5.0,
        });
        // ∫ L cos dω over the cone (on a surface facing the sun), estimated from light samples,
        // equals the irradiance.
        let mut rng = Pcg32::new(9, 9);
        let mut e = 0.0f64;
        let n = 10_000;
        for _ in 0..n {
            let s = l.sample(Vec3::ZERO, rng.vec2()).unwrap();
            assert!(!s.delta);
            let axis = Vec3::new(0.3, 0.2, 1.0).normalize();
            e += (s.li.x * s.wi.dot(axis) / s.pdf) as f64 / n as f64;
        }
        assert!((e - 3.0).abs() < 1e-3, "{e}");
    }
}
