//! The environment: light from infinitely far away, constant or an importance-sampled
//! lat-long map.

use glam::{Mat3, Vec2, Vec3};
use woven_core::sampling::{UNIFORM_SPHERE_PDF, sample_uniform_sphere};

use crate::distribution::Distribution2D;
use crate::texture::EnvMap;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Sampler;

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
        let mut rng = Sampler::new(3, 4, 0, 0);
        let count = 400_000;
        let (mut is, mut is2, mut un, mut un2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..count {
            // Importance sampled: L cos / pdf, and pdf() agrees with the sample's pdf.
            let (wi, li, pdf) = env.sample(rng.next_2d()).unwrap();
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
            let w = sample_uniform_sphere(rng.next_2d());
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
}
