//! A minimal double-precision 3-vector for the reference's internals (the workspace builds glam
//! without its `f64` types; the public API stays `glam::Vec3`).

use crate::math::f64::sqrt;
use core::ops::{Add, Mul, Neg, Sub};
use glam::Vec3;

/// `(x, y, z)` in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DVec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl DVec3 {
    pub(super) const Y: DVec3 = DVec3::new(0.0, 1.0, 0.0);
    pub(super) const Z: DVec3 = DVec3::new(0.0, 0.0, 1.0);
    pub(super) const NEG_X: DVec3 = DVec3::new(-1.0, 0.0, 0.0);

    #[inline]
    pub(super) const fn new(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3 { x, y, z }
    }

    #[inline]
    pub(super) fn from_vec3(v: Vec3) -> DVec3 {
        DVec3::new(v.x as f64, v.y as f64, v.z as f64)
    }

    #[inline]
    pub(super) fn as_vec3(self) -> Vec3 {
        Vec3::new(self.x as f32, self.y as f32, self.z as f32)
    }

    #[inline]
    pub(super) fn dot(self, o: DVec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline]
    pub(super) fn length(self) -> f64 {
        sqrt(self.dot(self))
    }

    #[inline]
    pub(super) fn normalize(self) -> DVec3 {
        self * (1.0 / self.length())
    }
}

impl Add for DVec3 {
    type Output = DVec3;
    #[inline]
    fn add(self, o: DVec3) -> DVec3 {
        DVec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for DVec3 {
    type Output = DVec3;
    #[inline]
    fn sub(self, o: DVec3) -> DVec3 {
        DVec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f64> for DVec3 {
    type Output = DVec3;
    #[inline]
    fn mul(self, s: f64) -> DVec3 {
        DVec3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for DVec3 {
    type Output = DVec3;
    #[inline]
    fn neg(self) -> DVec3 {
        DVec3::new(-self.x, -self.y, -self.z)
    }
}
