//! The per-hit contract of the `Bsdf` trait docs at resolved yarn points and the Lambertian:
//! a non-unit direction gives the values of its unit direction (to rounding), a zero or
//! non-finite one gives zeros and no sample, and a weight is never infinite (a sample whose pdf
//! underflows is discarded).

use crate::bsdf::{Bsdf, BsdfSample};
use crate::lambert::Lambert;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::preset::Preset;
use crate::woven::yarn_point::Resolved;
use glam::{Vec2, Vec3};

fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// Relative difference of two non-negative values (0 when both are 0).
fn rel(a: f32, b: f32) -> f32 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-30)
}

/// `resolve`, `eval`, `pdf`, `eval_pdf` and `sample` with `wo`, `wi` scaled by factors from
/// 1e-3 to 1e3: the values of the unit directions up to the rounding of the normalisation (an
/// ulp of each direction, which the narrow lobes amplify to ≲ 1e-4 relative; tested at 1e-3);
/// `eval` never negative, weights finite and sampled `wi` unit.
#[test]
fn non_unit_directions_give_the_unit_values() {
    let materials = [
        WovenMaterial::new(WovenParams::preset(Preset::DenimTwill, 4.0, 4.0)).unwrap(),
        WovenMaterial::new(WovenParams::new(WeavePattern::plain(), 8.0, 8.0)).unwrap(),
    ];
    let mut rng = Pcg32::new(3, 18);
    let (mut checked, mut differ) = (0usize, 0usize);
    for m in &materials {
        for _ in 0..400 {
            let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
            let (wo, wi) = (rng.sphere(), rng.sphere());
            let (uc, u) = (rng.f32(), rng.vec2());
            let Resolved::Yarn(y) = m.resolve(&p, wo) else {
                continue;
            };
            let (e, pdf) = y.eval_pdf(wo, wi);
            let s = y.sample(wo, uc, u);
            for k in [1e-3f32, 0.2, 0.999, 1.5, 3.0, 1e3] {
                let (wo_k, wi_k) = (wo * k, wi * (1.0 / k));
                let yk = match m.resolve(&p, wo_k) {
                    Resolved::Yarn(yk) if yk.yarn_id() == y.yarn_id() => yk,
                    // The normalised direction's rounding moved the point across a yarn edge.
                    _ => {
                        differ += 1;
                        continue;
                    }
                };
                for (yy, wo_q) in [(&y, wo_k), (&yk, wo_k), (&yk, wo)] {
                    let (ek, pk) = yy.eval_pdf(wo_q, wi_k);
                    assert_eq!(bits(ek), bits(yy.eval(wo_q, wi_k)));
                    assert!(ek.min_element() >= 0.0 && pk >= 0.0, "k {k}: {ek:?} {pk}");
                    let close = (0..3).all(|c| rel(ek[c], e[c]) < 1e-3) && rel(pk, pdf) < 1e-3;
                    let sk = yy.sample(wo_q, uc, u);
                    let same_sample = match (sk, s) {
                        (Some(a), Some(b)) => {
                            assert!((a.wi.length() - 1.0).abs() < 1e-5 && a.weight.is_finite());
                            (a.wi - b.wi).length() < 1e-3 && rel(a.pdf, b.pdf) < 1e-2
                        }
                        (None, None) => true,
                        _ => false,
                    };
                    if !(close && same_sample) {
                        differ += 1;
                    }
                    checked += 1;
                }
            }
        }
    }
    // Values at the rounding's discontinuities (a lobe or yarn edge) may differ: rarely.
    assert!(
        checked > 4000 && differ * 100 < checked,
        "{differ} of {checked} differ"
    );
    // The Lambertian: a scaled `wi` is evaluated as the unit one.
    let l = Lambert {
        albedo: Vec3::splat(0.5),
    };
    let (wo, wi) = (
        Vec3::new(0.1, 0.2, 0.9).normalize(),
        Vec3::new(-0.4, 0.1, 0.6).normalize(),
    );
    for k in [1e-3f32, 0.5, 2.0, 1e3] {
        let (a, b) = (l.eval(wo, wi * k), l.eval(wo, wi));
        assert!((0..3).all(|c| rel(a[c], b[c]) < 1e-5), "{a:?} {b:?}");
        assert!(rel(l.pdf(wo, wi * k), l.pdf(wo, wi)) < 1e-5);
    }
}

/// Zero and non-finite directions: zeros, no sample, no panic.
#[test]
fn zero_and_non_finite_directions_give_nothing() {
    let m = WovenMaterial::new(WovenParams::preset(Preset::CottonPlain, 4.0, 4.0)).unwrap();
    let p = MeshPoint::flat(Vec2::new(0.3, 0.6), 1.0, 1.0);
    let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
    let Resolved::Yarn(y) = m.resolve(&p, wo) else {
        panic!("the test point is a gap");
    };
    for bad in [
        Vec3::ZERO,
        Vec3::NAN,
        Vec3::INFINITY,
        Vec3::new(f32::NAN, 0.0, 1.0),
    ] {
        assert_eq!(y.eval(wo, bad), Vec3::ZERO);
        assert_eq!(y.pdf(wo, bad), 0.0);
        assert_eq!(y.eval(bad, wo), Vec3::ZERO);
        assert_eq!(y.pdf(bad, wo), 0.0);
        assert!(y.sample(bad, 0.5, Vec2::splat(0.5)).is_none());
        assert!(matches!(m.resolve(&p, bad), Resolved::Gap));
    }
}

/// A weight is never infinite: `from_eval` discards a sample whose pdf underflowed to a
/// subnormal under a finite value (the quotient overflows) and keeps tiny but representable
/// quotients.
#[test]
fn a_sample_whose_pdf_underflows_is_discarded() {
    let wi = Vec3::Z;
    let f = Vec3::splat(0.5);
    for pdf in [f32::from_bits(1), 1e-40, f32::MIN_POSITIVE * 1e-3] {
        assert!(pdf > 0.0 && (f / pdf).max_element().is_infinite());
        assert_eq!(BsdfSample::from_eval(wi, f, pdf), None, "pdf {pdf:e}");
    }
    for pdf in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert_eq!(BsdfSample::from_eval(wi, f, pdf), None, "pdf {pdf}");
    }
    let s = BsdfSample::from_eval(wi, Vec3::splat(1e-30), 1e-30).expect("finite quotient");
    assert_eq!(s.weight, Vec3::ONE);
    let s = BsdfSample::from_eval(wi, f, f32::MIN_POSITIVE).expect("finite quotient");
    assert!(s.weight.is_finite());
}
