//! Sampling on the closed unit square (the `Bsdf` contract): every lobe of the BYSDF, the
//! Lambertian and the lobe selection are well defined at `u ∈ {0, 1}²`, on the edges of the
//! square and at `uc ∈ {0, 1}`: a body (cosine) lobe always returns a direction there, a
//! specular lobe returns one wherever its microfacet reflection stays above the fibre plane, and
//! every returned sample is a valid one (unit `wi`, `pdf = pdf(wo, wi)` > 0, finite weight
//! `eval / pdf`). The warps themselves are tested in `sampling`.

use crate::bsdf::{Bsdf, BsdfSample};
use crate::bysdf::ggx::Ggx;
use crate::bysdf::lobe::{
    BodyReflection, BodyTransmission, SpecularReflection, SpecularTransmission,
};
use crate::bysdf::yarn::pick_lobe;
use crate::lambert::Lambert;
use crate::sampling::tests::boundary_points;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::{Face, WeavePattern};
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::preset::Preset;
use crate::woven::yarn_point::Resolved;
use glam::{Vec2, Vec3};

/// A sample is valid for `b` at `wo`: unit `wi`, positive finite pdf equal to `pdf(wo, wi)`,
/// finite non-negative weight equal to `eval / pdf`.
fn assert_valid(b: &impl Bsdf, wo: Vec3, s: &BsdfSample, what: &str) {
    assert!(
        (s.wi.length() - 1.0).abs() < 1e-4,
        "{what}: wi {:?} not unit",
        s.wi
    );
    assert!(s.pdf > 0.0 && s.pdf.is_finite(), "{what}: pdf {}", s.pdf);
    assert!(
        s.weight.is_finite() && s.weight.min_element() >= 0.0,
        "{what}: weight {:?}",
        s.weight
    );
    let pdf = b.pdf(wo, s.wi);
    assert!(
        (pdf - s.pdf).abs() <= 1e-4 * pdf.max(s.pdf),
        "{what}: pdf {} vs pdf() {pdf}",
        s.pdf
    );
    let w = b.eval(wo, s.wi) / pdf;
    assert!(
        (w - s.weight).abs().max_element() <= 1e-3 * w.max_element().max(1e-6),
        "{what}: weight {:?} vs eval/pdf {w:?}",
        s.weight
    );
}

fn views() -> [Vec3; 5] {
    [
        Vec3::Z,
        Vec3::new(0.5, 0.0, 0.866),
        Vec3::new(-0.3, 0.7, 0.3).normalize(),
        Vec3::new(0.2, -0.1, -0.9).normalize(),
        Vec3::new(0.95, 0.1, 0.05).normalize(),
    ]
}

/// Each lobe alone and the Lambertian, at every corner and edge point, from normal to grazing
/// `wo` on both sides: the cosine lobes always sample, the specular lobes sample on the `u_x = 0`
/// edge (the visible normal there is the stretched view direction, whose reflection is the
/// mirror direction) and for normal incidence on the `u_x = 1/2` line too; near `u_x = 1` (the
/// rim of visible normals) the reflection falls below the plane, at the edge as just inside it.
#[test]
fn every_lobe_samples_on_the_corners_and_edges() {
    let k = Vec3::new(0.9, 0.6, 0.3);
    let ggx = Ggx {
        alpha: Vec2::new(0.3, 0.15),
    };
    let sx = SpecularReflection { k, ggx, eta: 1.5 };
    let sy = SpecularTransmission { k, ggx, eta: 1.5 };
    let bx = BodyReflection::from_albedo(k, 1.5);
    let by = BodyTransmission { rho: k };
    let lam = Lambert { albedo: k };
    for wo in views() {
        for u in boundary_points() {
            for uc in [0.0, 1.0] {
                let cosine: [(&str, Option<BsdfSample>); 3] = [
                    ("body reflection", bx.sample(wo, uc, u)),
                    ("body transmission", by.sample(wo, uc, u)),
                    ("Lambert", lam.sample(wo, uc, u)),
                ];
                for (name, s) in cosine {
                    let what = format!("{name} at wo {wo:?}, u {u:?}");
                    let s = s.unwrap_or_else(|| panic!("{what}: sample returned no direction"));
                    match name {
                        "body reflection" => assert_valid(&bx, wo, &s, &what),
                        "body transmission" => assert_valid(&by, wo, &s, &what),
                        _ => assert_valid(&lam, wo, &s, &what),
                    }
                }
                let must = u.x == 0.0 || (wo == Vec3::Z && u.x <= 0.5);
                let what = format!("specular reflection at wo {wo:?}, u {u:?}");
                match sx.sample(wo, uc, u) {
                    Some(s) => assert_valid(&sx, wo, &s, &what),
                    None => assert!(!must, "{what}: sample returned no direction"),
                }
                let what = format!("specular transmission at wo {wo:?}, u {u:?}");
                match sy.sample(wo, uc, u) {
                    Some(s) => assert_valid(&sy, wo, &s, &what),
                    None => assert!(!must, "{what}: sample returned no direction"),
                }
            }
        }
    }
}

/// `uc` picks a lobe of positive probability for every `uc ∈ [0, 1]`, the end points included,
/// also when the probabilities' sum rounds below 1 or some lobes are off.
#[test]
fn lobe_selection_is_defined_on_the_closed_interval() {
    let cases: [[f32; 5]; 7] = [
        [0.2, 0.3, 0.5, 0.0, 0.0],
        [0.5, 0.5, 0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.5, 0.25, 0.25],
        [0.0, 0.3, 0.7, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
        // Sums 1 − 2^-23 (the rounding of normalised weights).
        [0.1, 0.2, 0.7 - 1.2e-7, 0.0, 0.0],
    ];
    for p in cases {
        let group = |i: usize| if i == 3 { p[3] + p[4] } else { p[i] };
        for uc in [0.0, 1e-9, 0.1, 0.2, 0.3, 0.5, 0.7, 0.99, 1.0 - 6e-8, 1.0] {
            let i = pick_lobe(&p, uc);
            assert!(
                group(i) > 0.0,
                "p {p:?}, uc {uc}: lobe {i} has probability 0"
            );
        }
        let last = (0..4).rev().find(|&i| group(i) > 0.0).unwrap();
        assert_eq!(pick_lobe(&p, 1.0), last, "{p:?}");
        let first = (0..4).find(|&i| group(i) > 0.0).unwrap();
        assert_eq!(pick_lobe(&p, f32::NAN), first, "{p:?}");
        assert_eq!(pick_lobe(&p, 0.0), first, "{p:?}");
        assert_eq!(pick_lobe(&p, -1.0), first, "{p:?}");
    }
    // The cumulative bounds are those of the interior: 0.25 is the second lobe's first value.
    assert_eq!(pick_lobe(&[0.25, 0.25, 0.5, 0.0, 0.0], 0.25), 1);
}

fn materials() -> Vec<WovenMaterial> {
    let mut out: Vec<WovenMaterial> = [
        Preset::CottonPlain,
        Preset::SilkSatin,
        Preset::PolyesterTwill,
        Preset::DenimTwill,
    ]
    .into_iter()
    .map(|preset| {
        let mut p = WovenParams::preset(preset, 4.0, 4.0);
        p.warp.fibre.resolution = 128;
        p.weft.fibre.resolution = 128;
        p.warp.fibre.ao_rays = 16;
        p.weft.fibre.ao_rays = 16;
        WovenMaterial::new(p).expect("preset builds")
    })
    .collect();
    let mut p = WovenParams::new(WeavePattern::twill(2, 2, 1, Face::Weft).unwrap(), 4.0, 4.0);
    p.combine = crate::bysdf::params::CombineMode::Additive;
    p.fibre_detail = false;
    out.push(WovenMaterial::new(p).expect("additive builds"));
    out
}

/// The whole BYSDF at resolved yarn points: every lobe of positive probability, chosen by a `uc`
/// at the start, the middle and (for the last one) the end `1` of its interval, at every corner
/// and edge point of `u`. A body lobe always returns a direction on the side of `n_g` it stands
/// for; a specular one does on the `u_x = 0` edge for all but a few grazing views; every sample
/// is valid.
#[test]
fn resolved_yarn_points_sample_on_the_corners_and_edges() {
    let mut rng = Pcg32::new(18, 2);
    let (mut spec_edge, mut spec_edge_some, mut samples) = (0usize, 0usize, 0usize);
    for m in &materials() {
        let mut points = 0;
        while points < 60 {
            let wo = rng.sphere();
            let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
            let Resolved::Yarn(y) = m.resolve(&p, wo) else {
                continue;
            };
            let Some(v) = y.view else { continue };
            points += 1;
            let pr = v.probs();
            let group = [pr[0], pr[1], pr[2], pr[3] + pr[4]];
            let mut start = 0.0f32;
            let last = (0..4).rev().find(|&i| group[i] > 0.0).unwrap();
            for (lobe, &g) in group.iter().enumerate() {
                if g <= 0.0 {
                    continue;
                }
                let mut ucs = vec![start, start + 0.5 * g];
                if lobe == last {
                    ucs.push(1.0);
                }
                start += g;
                for uc in ucs {
                    if pick_lobe(&pr, uc) != lobe {
                        continue; // a bound that rounded into the neighbouring interval
                    }
                    for u in boundary_points() {
                        let what = format!("lobe {lobe} (uc {uc}) at u {u:?}, wo {wo:?}, p {pr:?}");
                        let s = y.sample(wo, uc, u);
                        if lobe >= 2 {
                            let s =
                                s.unwrap_or_else(|| panic!("{what}: sample returned no direction"));
                            let reflect = (s.wi.dot(y.bsdf.ng) > 0.0) == (wo.dot(y.bsdf.ng) > 0.0);
                            assert_eq!(reflect, lobe == 2, "{what}: wrong side of n_g");
                        } else if u.x == 0.0 {
                            spec_edge += 1;
                            spec_edge_some += s.is_some() as usize;
                        }
                        if let Some(s) = s {
                            assert_valid(&y, wo, &s, &what);
                            samples += 1;
                        }
                    }
                }
            }
        }
    }
    // Measured: all 8365 specular samples on the `u_x = 0` edge return a direction.
    assert!(
        spec_edge_some as f64 >= 0.99 * spec_edge as f64,
        "{spec_edge_some} of {spec_edge} specular edge samples"
    );
    assert!(samples > 20_000, "{samples}");
}
