//! The Fresnel equations (dielectric and conductor, per RGB channel) and the roughness below
//! which a microfacet lobe is a delta lobe; the GGX distribution itself is woven-core's
//! [`woven_core::Ggx`].

use glam::{Vec3, Vec3A};

/// Below this `α` a microfacet lobe is treated as perfectly smooth (a delta lobe).
pub const SMOOTH_ALPHA: f32 = 1e-3;

/// Unpolarised Fresnel reflectance of a dielectric interface; `cos_i` signed (negative: from
/// inside), `eta` = inside IOR / outside IOR.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let (cos_i, eta) = if cos_i < 0.0 {
        (-cos_i, 1.0 / eta)
    } else {
        (cos_i, eta)
    };
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (rp * rp + rs * rs)
}

/// Fresnel reflectance of a conductor with complex IOR `eta + i k` (per channel, relative to
/// the outside medium of index 1), `cos_i ≥ 0`: the unpolarised average of the s and p
/// reflectances. Real closed form of the complex Fresnel equations (Born & Wolf §14.2:
/// `a² + b² = |η̂² − sin²θ|`, `a = Re √(η̂² − sin²θ)`), all three channels at once; it equals
/// the complex-arithmetic evaluation to rounding (`tests::conductor_closed_form_matches_complex`).
#[inline]
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    let c = cos_i.clamp(0.0, 1.0);
    let (c2, s2) = (c * c, 1.0 - c * c);
    let (eta, k) = (Vec3A::from(eta), Vec3A::from(k));
    let (eta2, k2) = (eta * eta, k * k);
    let t0 = eta2 - k2 - Vec3A::splat(s2);
    let a2b2 = (t0 * t0 + 4.0 * eta2 * k2).sqrt();
    let a = (0.5 * (a2b2 + t0)).max(Vec3A::ZERO).sqrt();
    let t1 = a2b2 + Vec3A::splat(c2);
    let t2 = (2.0 * c) * a;
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + Vec3A::splat(s2 * s2);
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    let r = 0.5 * (rp + rs);
    // 0/0 only at grazing incidence on an index-matched, non-absorbing channel (η = 1, k = 0),
    // where the reflectance tends to 1; rounding can leave a near-zero one just below 0.
    Vec3::from(Vec3A::select(r.is_nan_mask(), Vec3A::ONE, r).clamp(Vec3A::ZERO, Vec3A::ONE))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy)]
    struct C(f32, f32);
    impl C {
        fn add(self, o: C) -> C {
            C(self.0 + o.0, self.1 + o.1)
        }
        fn sub(self, o: C) -> C {
            C(self.0 - o.0, self.1 - o.1)
        }
        fn mul(self, o: C) -> C {
            C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
        fn div(self, o: C) -> C {
            let d = o.0 * o.0 + o.1 * o.1;
            C(
                (self.0 * o.0 + self.1 * o.1) / d,
                (self.1 * o.0 - self.0 * o.1) / d,
            )
        }
        fn norm(self) -> f32 {
            self.0 * self.0 + self.1 * self.1
        }
        fn sqrt(self) -> C {
            let n = self.norm().sqrt();
            if n == 0.0 {
                return C(0.0, 0.0);
            }
            let t1 = (0.5 * (n + self.0.abs())).sqrt();
            let t2 = 0.5 * self.1 / t1;
            if self.0 >= 0.0 {
                C(t1, t2)
            } else {
                C(t2.abs(), t1.copysign(self.1))
            }
        }
    }

    /// The complex-arithmetic Fresnel equations (the previous implementation), as reference.
    fn fresnel_complex(cos_i: f32, eta: f32, k: f32) -> f32 {
        let cos_i = cos_i.clamp(0.0, 1.0);
        let e = C(eta, k);
        let sin2_i = 1.0 - cos_i * cos_i;
        let sin2_t = C(sin2_i, 0.0).div(e.mul(e));
        let cos_t = C(1.0, 0.0).sub(sin2_t).sqrt();
        let ci = C(cos_i, 0.0);
        let r_parl = e.mul(ci).sub(cos_t).div(e.mul(ci).add(cos_t));
        let r_perp = ci.sub(e.mul(cos_t)).div(ci.add(e.mul(cos_t)));
        0.5 * (r_parl.norm() + r_perp.norm())
    }

    /// The closed form equals the complex evaluation over angles from normal to grazing, and
    /// indices from absorbing metals to dielectrics (k = 0, η below and above 1: total
    /// reflection included) to within 2e-5 absolute.
    #[test]
    fn conductor_closed_form_matches_complex() {
        let mut worst = 0.0f32;
        for (eta, k) in [
            (0.143, 3.983),
            (0.155, 4.828),
            (1.657, 9.224),
            (0.2, 2.45),
            (1.5, 0.0),
            (0.67, 0.0),
            (1.0, 0.0),
            (2.5, 0.5),
            (1.0, 1.0),
        ] {
            for i in 0..=200 {
                let cos_i = i as f32 / 200.0;
                let r = fresnel_conductor(cos_i, Vec3::splat(eta), Vec3::splat(k));
                let reference = fresnel_complex(cos_i, eta, k);
                assert!(r.x == r.y && r.y == r.z && r.is_finite());
                assert!((0.0..=1.0).contains(&r.x), "{eta} {k} {cos_i}: {r}");
                if reference.is_finite() {
                    worst = worst.max((r.x - reference).abs());
                } else {
                    // The reference's 0/0 (grazing, η = 1, k = 0): the limit is 1.
                    assert_eq!(r.x, 1.0);
                }
            }
        }
        assert!(worst < 2e-5, "largest difference {worst}");
        // Channels are independent: mixed parameters give the single-channel values.
        let r = fresnel_conductor(
            0.3,
            Vec3::new(0.143, 1.5, 1.657),
            Vec3::new(3.983, 0.0, 9.224),
        );
        let s = [(0.143, 3.983), (1.5, 0.0), (1.657, 9.224)]
            .map(|(e, k)| fresnel_conductor(0.3, Vec3::splat(e), Vec3::splat(k)).x);
        assert_eq!(r.to_array(), s);
    }

    #[test]
    fn ggx_projected_area_and_visible_normal_pdf_integrate_to_one() {
        for alpha in [0.1f32, 0.4, 0.9] {
            let g = woven_core::Ggx::isotropic(alpha);
            let wo = Vec3::new(0.5, 0.1, 0.86).normalize();
            let (n_t, n_p) = (800, 200);
            let (mut i_d, mut i_v) = (0.0f64, 0.0f64);
            for i in 0..n_t {
                // Uniform in cos θ over the upper hemisphere.
                let c = (i as f32 + 0.5) / n_t as f32;
                let s = (1.0 - c * c).sqrt();
                for j in 0..n_p {
                    let phi = std::f32::consts::TAU * (j as f32 + 0.5) / n_p as f32;
                    let wm = Vec3::new(s * phi.cos(), s * phi.sin(), c);
                    let dw = std::f64::consts::TAU / (n_t * n_p) as f64;
                    i_d += (g.d(wm) * c) as f64 * dw;
                    i_v += g.d_visible(wo, wm) as f64 * dw;
                }
            }
            assert!((i_d - 1.0).abs() < 0.02, "alpha {alpha}: ∫D cos = {i_d}");
            assert!((i_v - 1.0).abs() < 0.02, "alpha {alpha}: ∫D_wo = {i_v}");
        }
    }

    #[test]
    fn fresnel_limits() {
        // Normal incidence: ((η−1)/(η+1))².
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        // Total internal reflection from inside beyond the critical angle.
        assert_eq!(fresnel_dielectric(-0.1, 1.5), 1.0);
        // A conductor with k = 0 is a dielectric.
        let c = fresnel_conductor(0.7, Vec3::splat(1.5), Vec3::ZERO);
        assert!((c.x - fresnel_dielectric(0.7, 1.5)).abs() < 1e-5);
        // Normal incidence conductor: ((n−1)² + k²)/((n+1)² + k²).
        let c = fresnel_conductor(1.0, Vec3::splat(0.2), Vec3::splat(3.9));
        let e = (0.64 + 3.9f32 * 3.9) / (1.44 + 3.9 * 3.9);
        assert!((c.x - e).abs() < 1e-5);
    }
}
