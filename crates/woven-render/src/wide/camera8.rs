//! Camera rays and filter offsets for eight pixel samples: the pinhole camera's
//! `RayGenerator::generate_ray` ([`Pinhole8`]) and [`Filter::sample`] ([`filter_sample8`]);
//! lane `i` has the bits of the scalar call for lane `i`'s numbers.

use glam::{Vec2, Vec3};

use crate::camera::{Camera, CameraBasis};
use crate::film::Filter;

use super::lanes::{F8, V3x8};

/// A pinhole (`Camera::Perspective`) camera's per-render constants, as `Camera::prepare`
/// computes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pinhole8 {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    aspect: f32,
    /// `tan(fov_y / 2)`.
    th: f32,
}

impl Pinhole8 {
    /// The pinhole camera `camera` with basis `basis` (its `LookAt::basis`) for an image of
    /// aspect ratio `aspect`; `None` for the other cameras (thin lens, orthographic).
    #[inline]
    pub fn new(camera: &Camera, basis: &CameraBasis, aspect: f32) -> Option<Pinhole8> {
        match *camera {
            // `tan(fov_y / 2)` exactly as `Camera::prepare` computes it.
            Camera::Perspective { fov_y_degrees, .. } => Some(Pinhole8 {
                eye: basis.eye,
                right: basis.right,
                up: basis.up,
                forward: basis.forward,
                aspect,
                th: (0.5 * fov_y_degrees.to_radians()).tan(),
            }),
            _ => None,
        }
    }

    /// The eight primary rays `(origin, unit direction)` through the image-plane points
    /// `film` (in `[0, 1]²`, `(0, 0)` top-left): `normalize(forward + right (sx th aspect) +
    /// up (sy th))` with `sx = 2x − 1`, `sy = 1 − 2y` (glam `Vec3::normalize`); every origin
    /// is the eye. The pinhole reads no lens sample.
    #[inline(always)]
    pub fn generate_ray8(&self, film: (F8, F8)) -> (V3x8, V3x8) {
        let sx = 2.0 * film.0 - 1.0;
        let sy = 1.0 - 2.0 * film.1;
        let a = sx * self.th * self.aspect;
        let b = sy * self.th;
        let d = V3x8::splat(self.forward) + V3x8::splat(self.right) * a + V3x8::splat(self.up) * b;
        (V3x8::splat(self.eye), d.normalize_vec3())
    }
}

/// [`Filter::sample`] for eight `u`: the box filter `(2u − 1) · radius` lane-wise, the tent
/// and Gaussian filters by the scalar call per lane.
#[inline(always)]
pub(crate) fn filter_sample8(filter: &Filter, u: (F8, F8)) -> (F8, F8) {
    match *filter {
        Filter::Box { radius } => ((u.0 * 2.0 - 1.0) * radius, (u.1 * 2.0 - 1.0) * radius),
        _ => {
            let mut r = (F8::ZERO, F8::ZERO);
            for i in 0..super::lanes::LANES {
                let o = filter.sample(Vec2::new(u.0.0[i], u.1.0[i]));
                (r.0.0[i], r.1.0[i]) = (o.x, o.y);
            }
            r
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::lanes::LANES;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use crate::camera::LookAt;

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    fn check(cam: &Camera, basis: &CameraBasis, aspect: f32, film: [Vec2; LANES], f: &Filter) {
        let g = cam.prepare(basis, aspect);
        let p = Pinhole8::new(cam, basis, aspect).expect("a pinhole");
        let film8 = (F8::from_fn(|i| film[i].x), F8::from_fn(|i| film[i].y));
        let (o, d) = p.generate_ray8(film8);
        let (fx, fy) = filter_sample8(f, film8);
        for i in 0..LANES {
            // The lens sample is ignored by a pinhole: any value.
            let (so, sd) = g.generate_ray(film[i], Vec2::new(0.3, 0.7));
            assert!(
                same3(o.get(i), so) && same3(d.get(i), sd),
                "ray {}",
                film[i]
            );
            let off = f.sample(film[i]);
            assert!(
                same(fx.0[i], off.x) && same(fy.0[i], off.y),
                "{f:?} {}",
                film[i]
            );
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(cam: &Camera, basis: &CameraBasis, aspect: f32, film: [Vec2; LANES], f: &Filter) {
        check(cam, basis, aspect, film, f)
    }

    /// 16,384 film points per camera, plain and AVX2: random placements, fields of view from
    /// 1° to 179°, aspects 0.25 to 4, film points at the image corners and edges (0 and
    /// 1 − ε), slightly outside (filter offsets), and the filter `u` ends; the box filter of
    /// several radii plus the tent and Gaussian (per-lane scalar) forms.
    #[test]
    fn camera8_matches_scalar_bits() {
        let mut rng = Rng(0xca3e_7a00_0000_0003);
        let avx2 = is_x86_feature_detected!("avx2");
        let mut n = 0;
        while n < 2048 {
            let look_at = LookAt {
                eye: Vec3::new(
                    rng.range(-5.0, 5.0),
                    rng.range(-5.0, 5.0),
                    rng.range(-5.0, 5.0),
                ),
                target: Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0),
                up: [Vec3::Y, Vec3::Z, Vec3::new(0.1, 1.0, 0.3)][(rng.bits() % 3) as usize],
            };
            let fov = [1.0, 40.0, 90.0, 179.0, rng.range(1.0, 179.0)][(rng.bits() % 5) as usize];
            let cam = Camera::Perspective {
                look_at,
                fov_y_degrees: fov,
            };
            let Some(basis) = look_at.basis() else {
                continue;
            };
            let aspect =
                [1.0, 0.25, 4.0, 16.0 / 9.0, rng.range(0.25, 4.0)][(rng.bits() % 5) as usize];
            let film: [Vec2; LANES] = core::array::from_fn(|_| match rng.bits() % 6 {
                0 => Vec2::new(rng.range(-0.01, 1.01), rng.range(-0.01, 1.01)),
                _ => Vec2::new(rng.unit(), rng.unit()),
            });
            let f = [
                Filter::Box { radius: 0.5 },
                Filter::Box {
                    radius: rng.range(0.1, 3.0),
                },
                Filter::Tent { radius: 1.0 },
                Filter::Gaussian { sigma: 0.5 },
            ][(rng.bits() % 4) as usize];
            check(&cam, &basis, aspect, film, &f);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(&cam, &basis, aspect, film, &f) };
            }
            n += 1;
        }
        // Not a pinhole: no eight-lane form.
        let look_at = LookAt {
            eye: Vec3::Z,
            target: Vec3::ZERO,
            up: Vec3::Y,
        };
        let basis = look_at.basis().unwrap();
        let ortho = Camera::Orthographic {
            look_at,
            height: 1.0,
        };
        assert!(Pinhole8::new(&ortho, &basis, 1.0).is_none());
    }
}
