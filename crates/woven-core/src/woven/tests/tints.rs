//! Per-yarn body tints (`WovenParams::warp_tints` / `weft_tints`): the body lobes' albedo scales
//! linearly by the tint of the yarn's table entry (`yarn_id.rem_euclid(len)`), an empty table
//! changes nothing, bad tables are refused with a typed error.

use crate::bsdf::Bsdf;
use crate::error::ParamError;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::YarnFamily;
use crate::weave::hit::YarnHit;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::MAX_TINTS;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::Resolved;
use crate::woven::yarn_point::YarnPoint;
use glam::{Vec2, Vec3};

/// Plain weave, no specular colour (so every bit of energy is in the body lobes).
fn base() -> WovenParams {
    let mut p = WovenParams::new(WeavePattern::plain(), 4.0, 4.0);
    for f in [&mut p.warp, &mut p.weft] {
        f.fibre.ao_rays = 32;
        f.appearance.spec_colour = Vec3::ZERO;
        f.appearance.trans_colour = Vec3::ZERO;
        f.appearance.body_reflection = Vec3::new(0.8, 0.7, 0.6);
        f.appearance.body_transmission = Vec3::new(0.5, 0.6, 0.7);
    }
    p
}

/// A resolved point of `family` (mesh point and hit).
fn find(m: &WovenMaterial, family: YarnFamily, wo: Vec3, seed: u64) -> (MeshPoint, YarnHit) {
    let mut rng = Pcg32::new(seed, 3);
    loop {
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        if let Resolved::Yarn(y) = m.resolve(&p, wo)
            && y.family() == family
        {
            return (p, *y.hit());
        }
    }
}

/// Mean and variance of the sample weight per channel (`n` samples): directional albedo.
fn albedo(y: &YarnPoint<'_>, wo: Vec3, rng: &mut Pcg32, n: usize) -> ([f64; 3], [f64; 3]) {
    let (mut s, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
    for _ in 0..n {
        if let Some(b) = y.sample(wo, rng.f32(), rng.vec2()) {
            for c in 0..3 {
                let w = b.weight[c] as f64;
                s[c] += w;
                s2[c] += w * w;
            }
        }
    }
    let mut mean = [0.0; 3];
    let mut var = [0.0; 3];
    for c in 0..3 {
        mean[c] = s[c] / n as f64;
        var[c] = (s2[c] / n as f64 - mean[c] * mean[c]).max(0.0) / n as f64;
    }
    (mean, var)
}

#[test]
fn albedo_scales_by_the_tint_ratio() {
    let wo = Vec3::new(0.3, -0.2, 0.93).normalize();
    let tint_a = Vec3::new(1.0, 0.5, 0.25);
    let tint_b = Vec3::new(0.2, 0.9, 0.6);
    for family in [YarnFamily::Warp, YarnFamily::Weft] {
        let mut p = base();
        // The fibre lookup depends on the yarn id; without it the two points share a frame.
        p.fibre_detail = false;
        let table = vec![tint_a, tint_b, Vec3::ONE];
        match family {
            YarnFamily::Warp => p.warp_tints = table,
            YarnFamily::Weft => p.weft_tints = table,
        }
        let m = WovenMaterial::new(p).unwrap();
        let (mp, hit) = find(&m, family, wo, 7);
        // Same geometry, yarn ids landing on entries 0 and 1 (negative ids wrap Euclidean).
        let ha = YarnHit {
            yarn_id: 3 * 5,
            ..hit
        };
        let hb = YarnHit { yarn_id: -2, ..hit };
        let (ya, yb) = (m.yarn_point(&mp, ha), m.yarn_point(&mp, hb));
        assert_eq!(ya.ao(), yb.ao());
        assert_eq!(ya.frame().n, yb.frame().n);
        let n = 200_000;
        let (ma, va) = albedo(&ya, wo, &mut Pcg32::new(1, 1), n);
        let (mb, vb) = albedo(&yb, wo, &mut Pcg32::new(2, 1), n);
        for c in 0..3 {
            let r = (tint_b[c] / tint_a[c]) as f64;
            let diff = mb[c] - r * ma[c];
            let sigma = (vb[c] + r * r * va[c]).sqrt();
            assert!(
                ma[c] > 0.05 && diff.abs() <= 4.0 * sigma + 1e-9,
                "{family:?} channel {c}: albedo {} vs {} × {r} (σ {sigma})",
                mb[c],
                ma[c]
            );
        }
        // Pointwise: eval scales exactly by the tint ratio, pdf is the same.
        let mut rng = Pcg32::new(9, 2);
        for _ in 0..200 {
            let wi = rng.sphere();
            let (fa, pa) = ya.eval_pdf(wo, wi);
            let (fb, pb) = yb.eval_pdf(wo, wi);
            assert_eq!(pa, pb);
            let want = fa / tint_a * tint_b;
            assert!((fb - want).abs().max_element() <= 1e-5 * want.max_element().max(1e-3));
        }
    }
}

#[test]
fn empty_or_white_table_changes_nothing() {
    let wo = Vec3::new(-0.1, 0.25, 0.96).normalize();
    let plain = WovenMaterial::new(base()).unwrap();
    let mut p = base();
    p.warp_tints = vec![Vec3::ONE; 3];
    p.weft_tints = vec![Vec3::ONE];
    let white = WovenMaterial::new(p).unwrap();
    let mut rng = Pcg32::new(5, 5);
    let mut checked = 0;
    while checked < 500 {
        let mp = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let (Resolved::Yarn(a), Resolved::Yarn(b)) =
            (plain.resolve(&mp, wo), white.resolve(&mp, wo))
        else {
            continue;
        };
        let wi = rng.sphere();
        let (fa, pa) = a.eval_pdf(wo, wi);
        let (fb, pb) = b.eval_pdf(wo, wi);
        assert_eq!(
            fa.to_array().map(f32::to_bits),
            fb.to_array().map(f32::to_bits)
        );
        assert_eq!(pa.to_bits(), pb.to_bits());
        let (u1, u2) = (rng.f32(), Vec2::new(rng.f32(), rng.f32()));
        assert_eq!(
            a.sample(wo, u1, u2).map(|s| (s.wi, s.weight)),
            b.sample(wo, u1, u2).map(|s| (s.wi, s.weight))
        );
        checked += 1;
    }
}

#[test]
fn bad_tables_are_refused() {
    let cases: [(YarnFamily, Vec<Vec3>, f64); 4] = [
        (
            YarnFamily::Warp,
            vec![Vec3::ONE, Vec3::new(0.5, 1.5, 0.5)],
            1.5,
        ),
        (YarnFamily::Weft, vec![Vec3::new(-0.1, 0.5, 0.5)], -0.1),
        (
            YarnFamily::Weft,
            vec![Vec3::ONE, Vec3::ONE, Vec3::new(0.5, 0.5, f32::NAN)],
            f64::NAN,
        ),
        (
            YarnFamily::Warp,
            vec![Vec3::ONE; MAX_TINTS + 1],
            (MAX_TINTS + 1) as f64,
        ),
    ];
    for (i, (family, table, bad)) in cases.into_iter().enumerate() {
        let mut p = base();
        match family {
            YarnFamily::Warp => p.warp_tints = table,
            YarnFamily::Weft => p.weft_tints = table,
        }
        let e = WovenMaterial::new(p).unwrap_err();
        match &e {
            ParamError::OutOfRange {
                family: f,
                field,
                value,
                ..
            } => {
                assert_eq!(*f, Some(family), "case {i}: {e}");
                assert!(field.starts_with("tints"), "case {i}: {e}");
                assert!(
                    (value.is_nan() && bad.is_nan()) || (*value - bad).abs() < 1e-6,
                    "case {i}: {e}"
                );
            }
            other => panic!("case {i}: {other:?}"),
        }
    }
    // The index is named in the field.
    let mut p = base();
    p.weft_tints = vec![Vec3::ONE, Vec3::new(0.5, 2.0, 0.5)];
    let e = WovenMaterial::new(p).unwrap_err().to_string();
    assert!(e.contains("Weft.tints[1] = 2"), "{e}");
}
