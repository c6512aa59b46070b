//! The conductor BSDF ([`ConductorBsdf`]: GGX with visible-normal sampling, closed-form
//! conductor Fresnel) for eight lanes sharing one material: lane `i` of every function returns
//! exactly the bits the scalar function returns for lane `i`'s arguments (the same IEEE
//! operations in the same order; the scalar code's branches become masks and selects; the
//! visible-normal sampler's azimuth is woven-core's polynomial `sin_cos_turns`, lane by lane).

use glam::Vec3;

use super::lanes::{F8, M8, V3x8};
use super::math8::sin_cos_turns8;
use crate::bsdf::ConductorBsdf;
use crate::bsdf::microfacet::SMOOTH_ALPHA;

/// `f32::signum` lane by lane: `1` with `x`'s sign bit, `f32::NAN` for NaN (as a bit
/// operation and a select, which vectorise where the library's branch does not).
#[inline(always)]
fn signum8(x: F8) -> F8 {
    let one = F8::from_fn(|i| f32::from_bits(0x3f80_0000 | (x.0[i].to_bits() & 0x8000_0000)));
    is_nan8(x).select(F8::splat(f32::NAN), one)
}

/// `f32::clamp(x, lo, hi)` lane by lane (`x < lo → lo`, then `x > hi → hi`; NaN passes).
#[inline(always)]
fn clamp8(x: F8, lo: f32, hi: f32) -> F8 {
    let x = x.lt(F8::splat(lo)).select(F8::splat(lo), x);
    x.gt(F8::splat(hi)).select(F8::splat(hi), x)
}

/// `f32::is_finite` lane by lane, as `x · 0 = 0` (`±∞ · 0` and `NaN · 0` are NaN): LLVM turns
/// `f32::is_finite`, and compare pairs such as `x > 0 && x < ∞`, into a floating-point class
/// test which it does not vectorise for eight lanes (eight extract-and-compare sequences), but
/// leaves this form alone (one multiply, one compare).
#[inline(always)]
fn is_finite8(x: F8) -> M8 {
    (x * 0.0).eq(F8::ZERO)
}

/// `f32::is_nan` lane by lane, as `x ≠ x`.
#[inline(always)]
fn is_nan8(x: F8) -> M8 {
    !x.eq(x)
}

/// `(cos φ, sin φ)` of `φ = 2π u` as `Ggx::sample_visible` computes them
/// (`woven_core::sampling::sin_cos_turns`).
#[inline(always)]
fn cos_sin_phi8(u: F8) -> (F8, F8) {
    let (s, c) = sin_cos_turns8(u);
    (c, s)
}

/// One conductor material prepared for eight lanes: the scalar [`ConductorBsdf`] and the
/// lane-independent factors of its formulas, each computed by the scalar code's own operations
/// (so using them changes no bit).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Conductor8 {
    /// The scalar material (for its `alpha` and the smooth test).
    pub bsdf: ConductorBsdf,
    /// `α²`.
    a2: f32,
    /// Per channel `η² − k²`.
    e2mk2: [f32; 3],
    /// Per channel `4 η² k²` (as `(4 η²) k²`).
    four_e2k2: [f32; 3],
}

/// The result of [`Conductor8::sample8`]: the scalar `Option<BsdfSample>` per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ConductorSample8 {
    /// Sampled direction towards the light (local frame); zero in lanes without a sample.
    pub wi: V3x8,
    /// `eval / pdf` (the Fresnel reflectance for the smooth mirror); zero without a sample.
    pub weight: V3x8,
    /// Solid-angle density (1 for the smooth mirror); zero without a sample.
    pub pdf: F8,
    /// Lanes whose sample is a delta (mirror) sample.
    pub delta: M8,
    /// Lanes where the scalar `sample` returns `Some`.
    pub valid: M8,
}

impl Conductor8 {
    /// Prepares `bsdf` for eight lanes.
    #[inline(always)]
    pub(crate) fn new(bsdf: &ConductorBsdf) -> Conductor8 {
        let a2 = bsdf.alpha * bsdf.alpha;
        let (eta, k) = (bsdf.eta.to_array(), bsdf.k.to_array());
        let mut e2mk2 = [0.0; 3];
        let mut four_e2k2 = [0.0; 3];
        for c in 0..3 {
            let (eta2, k2) = (eta[c] * eta[c], k[c] * k[c]);
            e2mk2[c] = eta2 - k2;
            four_e2k2[c] = 4.0 * eta2 * k2;
        }
        Conductor8 {
            bsdf: *bsdf,
            a2,
            e2mk2,
            four_e2k2,
        }
    }

    /// Whether the material is a perfect mirror (`α <` [`SMOOTH_ALPHA`]): `eval` and `pdf` are
    /// zero and `sample` is the delta mirror.
    #[inline(always)]
    pub(crate) fn is_smooth(&self) -> bool {
        self.bsdf.alpha < SMOOTH_ALPHA
    }

    /// `microfacet::fresnel_conductor(cos_i, eta, k)` lane by lane (its `Vec3A` `max`/`min`
    /// are `maxps`/`minps`: [`F8::max_ps`], [`F8::min_ps`]).
    #[inline(always)]
    fn fresnel8(&self, cos_i: F8) -> V3x8 {
        let c = clamp8(cos_i, 0.0, 1.0);
        let (c2, s2) = (c * c, 1.0 - c * c);
        let t2c = 2.0 * c;
        let s2s2 = s2 * s2;
        // A function, not a closure: a closure would be compiled outside the caller's
        // `target_feature` (as SSE) and not inlined.
        V3x8 {
            x: self.fresnel_channel8(0, c2, s2, t2c, s2s2),
            y: self.fresnel_channel8(1, c2, s2, t2c, s2s2),
            z: self.fresnel_channel8(2, c2, s2, t2c, s2s2),
        }
    }

    /// One channel of [`Conductor8::fresnel8`].
    #[inline(always)]
    fn fresnel_channel8(&self, j: usize, c2: F8, s2: F8, t2c: F8, s2s2: F8) -> F8 {
        let t0 = self.e2mk2[j] - s2;
        let a2b2 = (t0 * t0 + self.four_e2k2[j]).sqrt();
        let a = (0.5 * (a2b2 + t0)).max_ps(F8::ZERO).sqrt();
        let t1 = a2b2 + c2;
        let t2 = t2c * a;
        let rs = (t1 - t2) / (t1 + t2);
        let t3 = c2 * a2b2 + s2s2;
        let t4 = t2 * s2;
        let rp = rs * (t3 - t4) / (t3 + t4);
        let r = 0.5 * (rp + rs);
        is_nan8(r)
            .select(F8::ONE, r)
            .max_ps(F8::ZERO)
            .min_ps(F8::ONE)
    }

    /// `Ggx::d` (woven-core's) of a unit half vector `m`: `1 / (π α α e²)` with
    /// `e = (m_x/α)² + (m_y/α)² + m_z²`, 0 for `m_z ≤ 0`.
    #[inline(always)]
    fn d8(&self, m: V3x8) -> F8 {
        let a = self.bsdf.alpha;
        let (mx, my) = (m.x / a, m.y / a);
        let e = mx * mx + my * my + m.z * m.z;
        let v = 1.0 / (core::f32::consts::PI * a * a * e * e);
        m.z.le(F8::ZERO).select(F8::ZERO, v)
    }

    /// `Ggx::lambda` (woven-core's) of a direction `w`: `(sqrt(1 + α²(w_x² + w_y²)/w_z²) − 1)/2`,
    /// infinite for `w_z = 0`.
    #[inline(always)]
    fn lambda8(&self, w: V3x8) -> F8 {
        let z2 = w.z * w.z;
        let t = (self.a2 * w.x * w.x + self.a2 * w.y * w.y) / z2;
        let v = 0.5 * ((1.0 + t).sqrt() - 1.0);
        z2.eq(F8::ZERO).select(F8::splat(f32::INFINITY), v)
    }

    /// `ConductorBsdf::eval_pdf_upper`: `(f · |cos θi|, pdf)` of the rough lobe for `wo`, `wi`
    /// mirrored to the `+z` side.
    #[inline(always)]
    fn eval_pdf_upper8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8) {
        // `normalize_or_zero`: times `1 / length` where that is finite and positive.
        let v = wo + wi;
        let rcp = 1.0 / v.length();
        let ok = rcp.gt(F8::ZERO) & is_finite8(rcp);
        let wm = ok.select3(v * rcp, V3x8::ZERO);
        let zero = wm.x.eq(F8::ZERO) & wm.y.eq(F8::ZERO) & wm.z.eq(F8::ZERO);
        let d = self.d8(wm);
        let lambda_o = self.lambda8(wo);
        let cos_om = wo.dot(wm);
        let s = (d * (1.0 / (1.0 + lambda_o + self.lambda8(wi)))) / (4.0 * wo.z);
        let f = self.fresnel8(cos_om.abs()) * s;
        let pdf = (1.0 / (1.0 + lambda_o)) * cos_om.max(F8::ZERO) * d / wo.z / (4.0 * cos_om.abs());
        (zero.select3(V3x8::ZERO, f), zero.select(F8::ZERO, pdf))
    }

    /// `ConductorBsdf::eval_pdf` lane by lane: `(f · |cos θi|, pdf)`, zero where `wo` and `wi`
    /// lie on opposite sides and for a smooth conductor.
    #[inline(always)]
    pub(crate) fn eval_pdf8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8) {
        if self.is_smooth() {
            return (V3x8::ZERO, F8::ZERO);
        }
        let none = (wo.z * wi.z).le(F8::ZERO);
        let s = signum8(wo.z);
        let (f, pdf) = self.eval_pdf_upper8(wo * s, wi * s);
        (none.select3(V3x8::ZERO, f), none.select(F8::ZERO, pdf))
    }

    #[cfg(test)]
    /// `Bsdf::eval` of [`ConductorBsdf`] lane by lane.
    #[inline(always)]
    pub(crate) fn eval8(&self, wo: V3x8, wi: V3x8) -> V3x8 {
        self.eval_pdf8(wo, wi).0
    }

    #[cfg(test)]
    /// `Bsdf::pdf` of [`ConductorBsdf`] lane by lane.
    #[inline(always)]
    pub(crate) fn pdf8(&self, wo: V3x8, wi: V3x8) -> F8 {
        self.eval_pdf8(wo, wi).1
    }

    /// `Ggx::sample_visible(wo, u)` (woven-core's, `wo` on the `+z` side) lane by lane, given
    /// `cos φ`, `sin φ` of `φ = 2π u.1` ([`cos_sin_phi8`]).
    #[inline(always)]
    fn sample_visible8(&self, wo: V3x8, u0: F8, (cos_phi, sin_phi): (F8, F8)) -> V3x8 {
        let alpha = self.bsdf.alpha;
        let wh = V3x8 {
            x: alpha * wo.x,
            y: alpha * wo.y,
            z: wo.z,
        }
        .normalize_vec3();
        let len2 = wh.x * wh.x + wh.y * wh.y;
        let inv = 1.0 / len2.sqrt();
        let t1 = len2.gt(F8::splat(1e-14)).select3(
            V3x8 {
                x: -wh.y * inv,
                y: wh.x * inv,
                z: F8::ZERO * inv,
            },
            V3x8::splat(Vec3::X),
        );
        let t2 = wh.cross(t1);
        let r = u0.sqrt();
        let p1 = r * cos_phi;
        let p2 = r * sin_phi;
        let h = (1.0 - p1 * p1).max(F8::ZERO).sqrt();
        let s = 0.5 * (1.0 + wh.z);
        let p2 = (1.0 - s) * h + s * p2;
        let pz = (1.0 - p1 * p1 - p2 * p2).max(F8::ZERO).sqrt();
        let nh = t1 * p1 + t2 * p2 + wh * pz;
        V3x8 {
            x: alpha * nh.x,
            y: alpha * nh.y,
            z: nh.z.max(F8::splat(1e-7)),
        }
        .normalize_vec3()
    }

    /// `Bsdf::sample` of [`ConductorBsdf`] lane by lane (`uc` is unused, as there): lane `i`
    /// of the result is the scalar `Option<BsdfSample>` for lane `i` (`valid` = `Some`).
    #[inline(always)]
    pub(crate) fn sample8(&self, wo: V3x8, u: (F8, F8)) -> ConductorSample8 {
        let cs_phi = if self.is_smooth() {
            (F8::ZERO, F8::ZERO)
        } else {
            cos_sin_phi8(u.1)
        };
        self.sample8_trig(wo, u.0, cs_phi)
    }

    /// [`Conductor8::sample8`] with the visible-normal sampler's disk angle `φ = 2π u.1` given
    /// by `(cos φ, sin φ)`: bit-identical to the scalar `sample` when these are the scalar
    /// sampler's values ([`cos_sin_phi8`]); unused for a smooth conductor.
    #[inline(always)]
    pub(crate) fn sample8_trig(&self, wo: V3x8, u0: F8, cs_phi: (F8, F8)) -> ConductorSample8 {
        let valid = !wo.z.eq(F8::ZERO);
        let s = signum8(wo.z);
        let wo_u = wo * s;
        if self.is_smooth() {
            let wi = V3x8 {
                x: -wo.x,
                y: -wo.y,
                z: wo.z,
            };
            let weight = self.fresnel8(wo_u.z);
            return ConductorSample8 {
                wi: valid.select3(wi, V3x8::ZERO),
                weight: valid.select3(weight, V3x8::ZERO),
                pdf: valid.select(F8::ONE, F8::ZERO),
                delta: valid,
                valid,
            };
        }
        let wm = self.sample_visible8(wo_u, u0, cs_phi);
        // `reflect(wo_u, wm)`: −w + n (2 w·n).
        let wi_u = -wo_u + wm * (2.0 * wo_u.dot(wm));
        let wi = wi_u * s;
        let (f, pdf) = self.eval_pdf_upper8(wo_u, wi_u);
        // `BsdfSample::from_eval`: a positive, finite pdf.
        let valid = valid
            & !wi_u.z.le(F8::ZERO)
            & !(wo.z * wi.z).le(F8::ZERO)
            & pdf.gt(F8::ZERO)
            & is_finite8(pdf);
        ConductorSample8 {
            wi: valid.select3(wi, V3x8::ZERO),
            weight: valid.select3(f / pdf, V3x8::ZERO),
            pdf: valid.select(pdf, F8::ZERO),
            delta: M8::NONE,
            valid,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wide::lanes::LANES;
    use glam::Vec2;
    use woven_core::Bsdf;

    /// xorshift32 in `[0, 1)`.
    struct Rng(u32);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 17;
            self.0 ^= self.0 << 5;
            (self.0 >> 8) as f32 / (1u32 << 24) as f32
        }
        fn dir(&mut self) -> Vec3 {
            let z = 2.0 * self.next() - 1.0;
            let phi = core::f32::consts::TAU * self.next();
            let r = (1.0 - z * z).max(0.0).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        }
    }

    const ONE_MINUS: f32 = 1.0 - f32::EPSILON / 2.0;

    /// The materials tested: gold, copper, aluminium, an index-matched and a dielectric-like
    /// channel mix, at several roughnesses (including the smooth threshold on both sides).
    fn materials() -> Vec<ConductorBsdf> {
        let metals = [
            (
                Vec3::new(0.143, 0.374, 1.442),
                Vec3::new(3.983, 2.385, 1.603),
            ),
            (Vec3::new(0.2, 0.924, 1.102), Vec3::new(3.912, 2.452, 2.142)),
            (
                Vec3::new(1.657, 0.880, 0.521),
                Vec3::new(9.224, 6.270, 4.837),
            ),
            (Vec3::new(1.0, 1.5, 0.67), Vec3::new(0.0, 0.0, 0.0)),
        ];
        let mut v = Vec::new();
        for (eta, k) in metals {
            for alpha in [0.3, 0.05, 1e-3, 0.9, 1.0, 9e-4, 0.0] {
                v.push(ConductorBsdf { eta, k, alpha });
            }
        }
        v
    }

    /// Directions: random on the sphere (both hemispheres), and the awkward ones: the normal,
    /// its opposite, grazing (`z = 0`, `±tiny`), exact mirrors and reversals of `wo`.
    fn pairs(rng: &mut Rng, n: usize) -> Vec<(Vec3, Vec3, Vec2)> {
        let special_u = [0.0, ONE_MINUS, 0.5, 0.25];
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let k = out.len();
            let mut wo = rng.dir();
            let mut wi = rng.dir();
            match k % 16 {
                0 => wo = Vec3::Z,
                1 => wo = -Vec3::Z,
                2 => {
                    wo = Vec3::Z;
                    wi = Vec3::Z;
                }
                3 => wi = Vec3::new(-wo.x, -wo.y, wo.z),
                4 => wi = -wo,
                5 => wo = Vec3::new(wo.x, wo.y, 0.0).normalize_or_zero(),
                6 => wo.z = 1e-7 * wo.z.signum(),
                7 => wi = Vec3::new(wi.x, wi.y, -0.0).normalize_or_zero(),
                8 => wi = wo,
                9 => wo.z = wo.z.abs(),
                _ => {}
            }
            let u = match k % 7 {
                0 => Vec2::new(special_u[(k / 7) % 4], special_u[(k / 28) % 4]),
                1 => Vec2::new(rng.next(), ONE_MINUS),
                2 => Vec2::new(ONE_MINUS, rng.next()),
                _ => Vec2::new(rng.next(), rng.next()),
            };
            out.push((wo, wi, u));
        }
        out
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    /// `eval8`, `eval_pdf8`, `pdf8`, `sample8` results.
    type Out = (V3x8, V3x8, F8, F8, ConductorSample8);

    /// Runs every kernel on eight lanes (called plainly and from an AVX2 function).
    #[inline(always)]
    fn kernels(c: &Conductor8, wo: V3x8, wi: V3x8, u: (F8, F8)) -> Out {
        let (f, pdf) = c.eval_pdf8(wo, wi);
        (c.eval8(wo, wi), f, pdf, c.pdf8(wo, wi), c.sample8(wo, u))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn kernels_avx2(c: &Conductor8, wo: V3x8, wi: V3x8, u: (F8, F8)) -> Out {
        kernels(c, wo, wi, u)
    }

    /// Checks one batch of eight lanes against the scalar calls; returns (valid, delta) counts.
    fn check(b: &ConductorBsdf, batch: &[(Vec3, Vec3, Vec2)], out: Out) -> (usize, usize) {
        let (eval, f, pdf, pdf_only, smp) = out;
        let (mut n_valid, mut n_delta) = (0, 0);
        for (i, &(wo, wi, u)) in batch.iter().enumerate() {
            let ctx = || format!("{b:?} wo {wo:?} wi {wi:?} u {u:?}");
            assert!(same3(eval.get(i), b.eval(wo, wi)), "eval {}", ctx());
            let (sf, spdf) = b.eval_pdf(wo, wi);
            assert!(
                same3(f.get(i), sf) && same(pdf.0[i], spdf),
                "eval_pdf {}",
                ctx()
            );
            assert!(same(pdf_only.0[i], b.pdf(wo, wi)), "pdf {}", ctx());
            let s = b.sample(wo, 0.5, u);
            assert_eq!(smp.valid.get(i), s.is_some(), "sample validity {}", ctx());
            if let Some(s) = s {
                n_valid += 1;
                n_delta += s.delta as usize;
                assert!(same3(smp.wi.get(i), s.wi), "sample wi {}", ctx());
                assert!(
                    same3(smp.weight.get(i), s.weight),
                    "sample weight {}",
                    ctx()
                );
                assert!(same(smp.pdf.0[i], s.pdf), "sample pdf {}", ctx());
                assert_eq!(smp.delta.get(i), s.delta, "sample delta {}", ctx());
            } else {
                assert!(!smp.delta.get(i));
            }
        }
        (n_valid, n_delta)
    }

    /// Lane `i` equals the scalar conductor's `eval`, `eval_pdf`, `pdf` and `sample` for lane
    /// `i`'s arguments to the bit, over 28 materials × 1,024 argument sets (random and edge
    /// cases), with the kernels compiled plainly and for AVX2.
    #[test]
    fn lanes_match_scalar_bits() {
        let mut rng = Rng(0x2545_f491);
        let mats = materials();
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        let (mut total, mut valid, mut delta) = (0usize, 0usize, 0usize);
        for b in &mats {
            let c = Conductor8::new(b);
            let args = pairs(&mut rng, 1024);
            for batch in args.chunks(LANES) {
                let wo = V3x8::from_fn(|i| batch[i].0);
                let wi = V3x8::from_fn(|i| batch[i].1);
                let u = (F8::from_fn(|i| batch[i].2.x), F8::from_fn(|i| batch[i].2.y));
                let (v, d) = check(b, batch, kernels(&c, wo, wi, u));
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: AVX2 is available (checked above).
                    check(b, batch, unsafe { kernels_avx2(&c, wo, wi, u) });
                }
                total += LANES;
                valid += v;
                delta += d;
            }
        }
        assert!(total >= 10_000);
        // The edge cases must not crowd out real samples: a good share of lanes sample, and both
        // kinds (mirror and microfacet) occur.
        assert!(
            valid > total / 3 && delta > 0 && delta < valid,
            "{valid} {delta}"
        );
    }

    /// Non-finite and unnormalised inputs (which the path never passes) give the scalar bits
    /// too: NaN, infinities, zero vectors.
    #[test]
    fn odd_inputs_match_scalar_bits() {
        let odd = [
            Vec3::ZERO,
            Vec3::splat(f32::NAN),
            Vec3::new(0.0, 0.0, f32::INFINITY),
            Vec3::new(f32::NEG_INFINITY, 0.0, 1.0),
            Vec3::new(3.0, -2.0, 0.5),
            Vec3::new(1e-30, 0.0, -1e-30),
            Vec3::new(0.0, 0.0, -0.0),
            Vec3::new(0.6, 0.0, 0.8),
        ];
        let us = [Vec2::ZERO, Vec2::splat(ONE_MINUS), Vec2::new(f32::NAN, 0.5)];
        for b in materials() {
            let c = Conductor8::new(&b);
            for &wi0 in &odd {
                for &u in &us {
                    let batch: Vec<_> = odd.iter().map(|&wo| (wo, wi0, u)).collect();
                    let wo = V3x8::from_fn(|i| batch[i].0);
                    let wi = V3x8::splat(wi0);
                    let u8 = (F8::splat(u.x), F8::splat(u.y));
                    check(&b, &batch, kernels(&c, wo, wi, u8));
                    #[cfg(target_arch = "x86_64")]
                    if std::arch::is_x86_feature_detected!("avx2") {
                        // SAFETY: AVX2 is available (checked).
                        check(&b, &batch, unsafe { kernels_avx2(&c, wo, wi, u8) });
                    }
                }
            }
        }
    }
}
