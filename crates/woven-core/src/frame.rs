//! Orthonormal frames: the only place where directions change coordinates.
//!
//! **Convention (used everywhere in woven):** a local frame has `z` = the shading normal `n`,
//! `x` = the tangent `t`, `y` = the bitangent `b = n × t`, so `(t, b, n)` is right-handed.
//! Directions are unit vectors pointing *away* from the surface: `wo` towards the camera
//! (previous path vertex), `wi` towards the light (next path vertex) — pbrt's naming; the paper
//! and Mitsuba use the opposite names.

use glam::Vec3;

/// A right-handed orthonormal frame `(t, b, n)`; `n` is the local `z` axis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Frame {
    /// Tangent: local `x`.
    pub t: Vec3,
    /// Bitangent `n × t`: local `y`.
    pub b: Vec3,
    /// Normal: local `z`.
    pub n: Vec3,
}

impl Frame {
    /// The world frame: `t = x`, `b = y`, `n = z`.
    pub const IDENTITY: Frame = Frame {
        t: Vec3::X,
        b: Vec3::Y,
        n: Vec3::Z,
    };

    /// A frame from a unit normal only (Duff et al. 2017, branchless and continuous).
    #[inline]
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
        let a = -1.0 / (sign + n.z);
        let bb = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x);
        let b = Vec3::new(bb, sign + n.y * n.y * a, -n.y);
        Frame { t, b, n }
    }

    /// A frame from a unit normal and an approximate tangent: the tangent is projected onto
    /// the plane of `n` (Gram–Schmidt); falls back to [`Frame::from_normal`] when `t` is
    /// (nearly) parallel to `n` or not finite.
    #[inline]
    pub fn from_normal_tangent(n: Vec3, t: Vec3) -> Frame {
        let tp = t - n * n.dot(t);
        let len2 = tp.length_squared();
        if len2.is_nan() || len2 <= 1e-12 || !len2.is_finite() {
            return Frame::from_normal(n);
        }
        let t = tp * (1.0 / crate::math::sqrt(len2));
        Frame {
            t,
            b: n.cross(t),
            n,
        }
    }

    /// World → local: `(w·t, w·b, w·n)`.
    #[inline(always)]
    pub fn to_local(&self, w: Vec3) -> Vec3 {
        Vec3::new(w.dot(self.t), w.dot(self.b), w.dot(self.n))
    }

    /// Local → world: `x t + y b + z n`.
    #[inline(always)]
    pub fn to_world(&self, w: Vec3) -> Vec3 {
        self.t * w.x + self.b * w.y + self.n * w.z
    }

    /// The same frame seen from the other side: `n → −n`, `t` kept, `b → −b` (still
    /// right-handed).
    #[inline(always)]
    pub fn flipped(&self) -> Frame {
        Frame {
            t: self.t,
            b: -self.b,
            n: -self.n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_orthonormal(f: &Frame) {
        for v in [f.t, f.b, f.n] {
            assert!((v.length() - 1.0).abs() < 1e-5, "{f:?}");
        }
        assert!(
            f.t.dot(f.b).abs() < 1e-5 && f.t.dot(f.n).abs() < 1e-5 && f.b.dot(f.n).abs() < 1e-5
        );
        assert!(
            (f.t.cross(f.b) - f.n).length() < 1e-5,
            "not right-handed: {f:?}"
        );
    }

    #[test]
    fn from_normal_is_orthonormal_right_handed() {
        for &n in &[
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
            Vec3::new(1e-8, 0.0, -1.0).normalize(),
        ] {
            check_orthonormal(&Frame::from_normal(n));
        }
    }

    #[test]
    fn round_trip_and_flip() {
        let f = Frame::from_normal_tangent(Vec3::new(0.1, 0.2, 0.97).normalize(), Vec3::X);
        check_orthonormal(&f);
        check_orthonormal(&f.flipped());
        let w = Vec3::new(0.3, -0.5, 0.2);
        assert!((f.to_world(f.to_local(w)) - w).length() < 1e-6);
        let degenerate = Frame::from_normal_tangent(Vec3::Z, Vec3::Z * 2.0);
        check_orthonormal(&degenerate);
    }
}
