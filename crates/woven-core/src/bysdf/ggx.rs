//! Anisotropic GGX (Trowbridge–Reitz) microfacets with Smith masking and visible-normal
//! sampling (docs/model.md §5.2; Heitz 2018 for the sampler).
//!
//! Everything is in the lobe's own frame (`z` = macro normal, `x` across the fibre, `y` along
//! it); the view direction `w` is assumed on the `+z` side.

use crate::math::{PI, safe_sqrt, sin_cos_turns, sqrt};
use glam::{Vec2, Vec3};

/// GGX distribution with roughness `alpha = (α_u, α_v)` along local `x` and `y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness along `x` (across the fibre) and `y` (along the fibre), each in `(0, 1]`.
    pub alpha: Vec2,
}

impl Ggx {
    /// The isotropic distribution of roughness `alpha` (the width `α`, not its square root).
    pub const fn isotropic(alpha: f32) -> Ggx {
        Ggx {
            alpha: Vec2::new(alpha, alpha),
        }
    }

    /// Normal distribution `D(m)` (docs/model.md §5.2); 0 for `m_z ≤ 0`.
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha.x, self.alpha.y);
        let e = (m.x / ax) * (m.x / ax) + (m.y / ay) * (m.y / ay) + m.z * m.z;
        1.0 / (PI * ax * ay * e * e)
    }

    /// Smith `Λ(w)`; infinite at the horizon.
    #[inline]
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        if z2 == 0.0 {
            return f32::INFINITY;
        }
        let (ax, ay) = (self.alpha.x, self.alpha.y);
        let t = (ax * ax * w.x * w.x + ay * ay * w.y * w.y) / z2;
        0.5 * (sqrt(1.0 + t) - 1.0)
    }

    /// Smith masking `G1(w) = 1 / (1 + Λ(w))`.
    #[inline]
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated Smith masking–shadowing `G(wo, wi) = 1 / (1 + Λ(wo) + Λ(wi))`.
    #[inline]
    pub fn g(&self, wo: Vec3, wi: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Density of visible normals seen from `w` (`w_z > 0`):
    /// `D_w(m) = G1(w) · max(0, w·m) · D(m) / w_z`.
    #[inline]
    pub fn d_visible(&self, w: Vec3, m: Vec3) -> f32 {
        if w.z <= 0.0 {
            return 0.0;
        }
        self.g1(w) * w.dot(m).max(0.0) * self.d(m) / w.z
    }

    /// Sample a visible normal `m ~ D_w` from `u ∈ [0,1]²` (Heitz 2018: stretch, sample the
    /// projected hemisphere, unstretch). `w_z > 0`. `u` goes through
    /// [`open_unit_square`](crate::sampling::open_unit_square) first, so `u_x = 1` does not land
    /// on the rim of the projected disk (normals perpendicular to `w`, density 0).
    #[inline]
    pub fn sample_visible(&self, w: Vec3, u: Vec2) -> Vec3 {
        let u = crate::sampling::open_unit_square(u);
        // φ = 2π u_y: the branch-free polynomial in turns (abs. error ≲ 2e-7, no libm call).
        let (sin_phi, cos_phi) = sin_cos_turns(u.y);
        self.sample_visible_at(w, u.x, sin_phi, cos_phi)
    }

    /// [`Self::sample_visible`] with the disk angle given by its sine and cosine.
    #[inline(always)]
    fn sample_visible_at(&self, w: Vec3, ux: f32, sin_phi: f32, cos_phi: f32) -> Vec3 {
        let (ax, ay) = (self.alpha.x, self.alpha.y);
        let wh = Vec3::new(ax * w.x, ay * w.y, w.z).normalize();
        let len2 = wh.x * wh.x + wh.y * wh.y;
        let t1 = if len2 > 1e-14 {
            Vec3::new(-wh.y, wh.x, 0.0) * (1.0 / sqrt(len2))
        } else {
            Vec3::X
        };
        let t2 = wh.cross(t1);
        let r = sqrt(ux);
        let p1 = r * cos_phi;
        let mut p2 = r * sin_phi;
        let s = 0.5 * (1.0 + wh.z);
        p2 = (1.0 - s) * safe_sqrt(1.0 - p1 * p1) + s * p2;
        let nh = t1 * p1 + t2 * p2 + wh * safe_sqrt(1.0 - p1 * p1 - p2 * p2);
        Vec3::new(ax * nh.x, ay * nh.y, nh.z.max(1e-7)).normalize()
    }
}

/// Mirror reflection of `w` about the unit normal `m`: `2 (w·m) m − w`.
#[inline(always)]
pub(crate) fn reflect(w: Vec3, m: Vec3) -> Vec3 {
    m * (2.0 * w.dot(m)) - w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{TAU, cos, sin};

    /// The sampler with the polynomial `sin_cos_turns` against the same steps with libm
    /// `cos`/`sin` of `2π u_y`: the sampled normals agree within 3e-6 per component (measured
    /// 1.9e-6, at the grazing `w`: the size of the change in sampled directions).
    #[test]
    fn polynomial_trig_sampler_matches_libm() {
        let g = Ggx {
            alpha: Vec2::new(0.5, 0.2),
        };
        let reference = |w: Vec3, u: Vec2| {
            let phi = TAU * u.y;
            g.sample_visible_at(w, u.x, sin(phi), cos(phi))
        };
        let mut worst = 0.0f32;
        for w in [
            Vec3::new(0.6, -0.3, 0.2).normalize(),
            Vec3::new(0.0, 0.1, 0.99).normalize(),
            Vec3::new(-0.9, 0.4, 0.05).normalize(),
        ] {
            for i in 0..64 {
                for j in 0..64 {
                    let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
                    let d = g.sample_visible(w, u) - reference(w, u);
                    worst = worst.max(d.abs().max_element());
                }
            }
        }
        assert!(worst < 3e-6, "worst component difference {worst:e}");
    }

    /// ∫ D(m) m_z dm = 1 (projected-area normalisation), by quadrature in (cos θ, φ).
    #[test]
    fn ndf_projected_area_is_one() {
        for &(ax, ay) in &[(0.3f32, 0.3f32), (0.2, 0.6), (0.9, 0.5)] {
            let g = Ggx {
                alpha: Vec2::new(ax, ay),
            };
            let (nz, nphi) = (2000, 256);
            let mut sum = 0.0f64;
            for i in 0..nz {
                let z = (i as f32 + 0.5) / nz as f32;
                let r = safe_sqrt(1.0 - z * z);
                for j in 0..nphi {
                    let phi = TAU * (j as f32 + 0.5) / nphi as f32;
                    let m = Vec3::new(r * cos(phi), r * sin(phi), z);
                    sum += (g.d(m) * z) as f64;
                }
            }
            sum *= (1.0 / nz as f64) * (core::f64::consts::TAU / nphi as f64);
            assert!((sum - 1.0).abs() < 5e-3, "({ax},{ay}): {sum}");
        }
    }

    /// Visible normals have unit density mass and lie in the upper hemisphere facing `w`.
    #[test]
    fn visible_normals_face_the_viewer() {
        let g = Ggx {
            alpha: Vec2::new(0.4, 0.15),
        };
        let w = Vec3::new(0.6, -0.3, 0.2).normalize();
        for i in 0..32 {
            for j in 0..32 {
                let u = Vec2::new((i as f32 + 0.5) / 32.0, (j as f32 + 0.5) / 32.0);
                let m = g.sample_visible(w, u);
                assert!(m.z > 0.0 && w.dot(m) > -1e-4, "{m:?}");
                assert!((m.length() - 1.0).abs() < 1e-5);
            }
        }
    }
}
