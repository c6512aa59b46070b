//! Eight shading frames ([`woven_core::Frame`], `(t, b, n)` right-handed, `n` = local `z`) in
//! structure-of-arrays form: lane `i` of every operation returns the bits the scalar
//! [`woven_core::Frame`] method returns for lane `i`'s frame and vector.
//!
//! API (append only; helper W3's `conductor8.rs` may use it): [`Frame8`] with `to_local`,
//! `to_world`, `from_normal` (and, for tests, `from_lanes`, `lane`, `flipped`).

#[cfg(test)]
use super::lanes::LANES;
use super::lanes::{F8, V3x8};
#[cfg(test)]
use woven_core::Frame;

/// Eight frames: lane `i` of `t`, `b`, `n` is frame `i`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Frame8 {
    /// Tangents: local `x`.
    pub t: V3x8,
    /// Bitangents `n × t`: local `y`.
    pub b: V3x8,
    /// Normals: local `z`.
    pub n: V3x8,
}

impl Frame8 {
    #[cfg(test)]
    /// Lane `i` is `frames[i]`.
    #[inline(always)]
    pub fn from_lanes(frames: &[Frame; LANES]) -> Frame8 {
        Frame8 {
            t: V3x8::from_fn(|i| frames[i].t),
            b: V3x8::from_fn(|i| frames[i].b),
            n: V3x8::from_fn(|i| frames[i].n),
        }
    }

    #[cfg(test)]
    /// Lane `i`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Frame {
        Frame {
            t: self.t.get(i),
            b: self.b.get(i),
            n: self.n.get(i),
        }
    }

    /// [`woven_core::Frame::to_local`]: `(w·t, w·b, w·n)` with glam's `dot` order.
    #[allow(clippy::wrong_self_convention)] // by reference, as `Frame::to_local`
    #[inline(always)]
    pub fn to_local(&self, w: V3x8) -> V3x8 {
        V3x8 {
            x: w.dot(self.t),
            y: w.dot(self.b),
            z: w.dot(self.n),
        }
    }

    /// [`woven_core::Frame::to_world`]: `(t x + b y) + n z`, component by component.
    #[allow(clippy::wrong_self_convention)] // by reference, as `Frame::to_world`
    #[inline(always)]
    pub fn to_world(&self, w: V3x8) -> V3x8 {
        self.t * w.x + self.b * w.y + self.n * w.z
    }

    #[cfg(test)]
    /// [`Frame::flipped`]: `n → −n`, `t` kept, `b → −b`.
    #[inline(always)]
    pub fn flipped(&self) -> Frame8 {
        Frame8 {
            t: self.t,
            b: -self.b,
            n: -self.n,
        }
    }

    /// [`woven_core::Frame::from_normal`] (Duff et al. 2017), the sign choice `n.z >= 0` as a select.
    #[inline(always)]
    pub fn from_normal(n: V3x8) -> Frame8 {
        let sign = n.z.ge(F8::ZERO).select(F8::ONE, F8::splat(-1.0));
        let a = -1.0 / (sign + n.z);
        let bb = n.x * n.y * a;
        let t = V3x8 {
            x: 1.0 + sign * n.x * n.x * a,
            y: sign * bb,
            z: -sign * n.x,
        };
        let b = V3x8 {
            x: bb,
            y: sign + n.y * n.y * a,
            z: -n.y,
        };
        Frame8 { t, b, n }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
pub(crate) mod tests {
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use glam::Vec3;

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    /// A unit vector (random direction, or an axis / near-axis edge case), or an awkward one.
    pub(crate) fn direction(rng: &mut Rng) -> Vec3 {
        match rng.bits() % 10 {
            0 => [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::Y][(rng.bits() % 4) as usize],
            1 => Vec3::new(1e-8, -1e-9, -1.0).normalize(),
            2 => Vec3::new(rng.awkward(2.0), rng.awkward(2.0), rng.awkward(2.0)),
            3 => Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0).normalize(),
            _ => loop {
                let v = Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                if v.length_squared() > 1e-6 {
                    break v.normalize();
                }
            },
        }
    }

    fn check(frames: &[Frame; LANES], w: V3x8, normals: V3x8) {
        let f8 = Frame8::from_lanes(frames);
        let (l, g, fl, fnm) = (
            f8.to_local(w),
            f8.to_world(w),
            f8.flipped(),
            Frame8::from_normal(normals),
        );
        for i in 0..LANES {
            let (f, wi) = (frames[i], w.get(i));
            assert!(same3(l.get(i), f.to_local(wi)), "to_local {f:?} {wi}");
            assert!(same3(g.get(i), f.to_world(wi)), "to_world {f:?} {wi}");
            let (a, b) = (fl.lane(i), f.flipped());
            assert!(same3(a.t, b.t) && same3(a.b, b.b) && same3(a.n, b.n));
            let (a, b) = (fnm.lane(i), Frame::from_normal(normals.get(i)));
            assert!(
                same3(a.t, b.t) && same3(a.b, b.b) && same3(a.n, b.n),
                "from_normal {}",
                normals.get(i)
            );
            let l = f8.lane(i);
            assert!(same3(l.t, f.t) && same3(l.b, f.b) && same3(l.n, f.n));
        }
    }

    #[target_feature(enable = "avx2")]
    fn check_avx2(frames: &[Frame; LANES], w: V3x8, normals: V3x8) {
        check(frames, w, normals)
    }

    /// 16,384 (frame, vector) pairs, plain and through AVX2: random frames (from normals and
    /// tangents, incl. the degenerate fallback), axis-aligned and awkward vectors.
    #[test]
    fn frame8_matches_scalar_bits() {
        let mut rng = Rng(0x0bad_cafe_1234_5677);
        let avx2 = is_x86_feature_detected!("avx2");
        for _ in 0..2048 {
            let frames: [Frame; LANES] = core::array::from_fn(|_| {
                let n = direction(&mut rng);
                Frame::from_normal_tangent(n, direction(&mut rng))
            });
            let (w, nn): ([Vec3; LANES], [Vec3; LANES]) = (
                core::array::from_fn(|_| direction(&mut rng)),
                core::array::from_fn(|_| direction(&mut rng)),
            );
            let (w, normals) = (V3x8::from_fn(|i| w[i]), V3x8::from_fn(|i| nn[i]));
            check(&frames, w, normals);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { check_avx2(&frames, w, normals) };
            }
        }
    }
}
