//! The per-vertex `wo` terms of the BYSDF (`bysdf::ViewTerms`, computed once by
//! `WovenMaterial::resolve`, docs/model.md §5.9): a prepared yarn point must give exactly the values
//! of an unprepared one (which computes the terms per call) for its own `wo`, and for any other
//! `wo` too (the stored terms must not leak into another view direction); `eval_pdf` must be
//! `(eval, pdf)` and `sample` must return `pdf(wo, wi)` and `eval / pdf` for its `wi`.

use crate::bsdf::Bsdf;
use crate::bysdf::params::CombineMode;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::preset::Preset;
use crate::woven::yarn_point::Resolved;
use crate::woven::yarn_point::YarnPoint;
use glam::{Vec2, Vec3};

fn materials() -> Vec<WovenMaterial> {
    let mut out = Vec::new();
    for preset in [
        Preset::CottonPlain,
        Preset::SilkSatin,
        Preset::PolyesterTwill,
        Preset::DenimTwill,
    ] {
        let mut p = WovenParams::preset(preset, 4.0, 4.0);
        p.warp.fibre.resolution = 128;
        p.weft.fibre.resolution = 128;
        p.warp.fibre.ao_rays = 16;
        p.weft.fibre.ao_rays = 16;
        out.push(WovenMaterial::new(p).expect("preset builds"));
    }
    // The additive mode (no compensation lobe, `q = 1`) and a body-only material (`β = 0`: the
    // specular lobes have zero weight and are skipped).
    let mut p = WovenParams::new(WeavePattern::twill(2, 2, 1, Face::Weft).unwrap(), 4.0, 4.0);
    p.combine = CombineMode::Additive;
    p.fibre_detail = false;
    out.push(WovenMaterial::new(p).expect("additive builds"));
    let mut p = WovenParams::new(WeavePattern::plain(), 4.0, 4.0);
    p.warp.appearance.beta = 0.0;
    p.weft.appearance.beta = 0.0;
    p.fibre_detail = false;
    out.push(WovenMaterial::new(p).expect("body-only builds"));
    out
}

fn direction(rng: &mut Pcg32) -> Vec3 {
    let w = rng.sphere();
    if w.z.abs() < 0.02 {
        Vec3::new(w.x, w.y, 0.02f32.copysign(w.z)).normalize()
    } else {
        w
    }
}

fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// Prepared (`resolve`) and unprepared (`yarn_point`) points at the same hit: bitwise equal
/// `eval`, `pdf`, `eval_pdf` and `sample`, for the resolve `wo` and for other `wo`.
#[test]
fn prepared_terms_give_the_unprepared_values_bit_for_bit() {
    let mut rng = Pcg32::new(77, 5);
    let mut checked = (0usize, 0usize, 0usize);
    for m in &materials() {
        let mut points = 0;
        while points < 40 {
            let wo = direction(&mut rng);
            let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
            let Resolved::Yarn(y) = m.resolve(&p, wo) else {
                continue;
            };
            points += 1;
            let fresh: YarnPoint<'_> = m.yarn_point(&p, *y.hit());
            for k in 0..24 {
                // Half the queries from the resolve `wo`, half from another direction.
                let wo_q = if k % 2 == 0 { wo } else { direction(&mut rng) };
                let wi = direction(&mut rng);
                let (f, pdf) = (y.eval(wo_q, wi), y.pdf(wo_q, wi));
                assert_eq!(bits(f), bits(fresh.eval(wo_q, wi)), "eval {wo_q} {wi}");
                assert_eq!(pdf.to_bits(), fresh.pdf(wo_q, wi).to_bits(), "pdf");
                let (fe, pe) = y.eval_pdf(wo_q, wi);
                assert_eq!(
                    (bits(fe), pe.to_bits()),
                    (bits(f), pdf.to_bits()),
                    "eval_pdf"
                );
                let (uc, u) = (rng.f32(), rng.vec2());
                match (y.sample(wo_q, uc, u), fresh.sample(wo_q, uc, u)) {
                    (Some(a), Some(b)) => {
                        assert_eq!(
                            (bits(a.wi), bits(a.weight), a.pdf.to_bits()),
                            (bits(b.wi), bits(b.weight), b.pdf.to_bits())
                        );
                        // The sample's pdf and weight are those of `pdf` / `eval` at its `wi`.
                        assert_eq!(a.pdf.to_bits(), y.pdf(wo_q, a.wi).to_bits());
                        let e = y.eval(wo_q, a.wi) / a.pdf;
                        assert_eq!(bits(a.weight), bits(e));
                        checked.2 += 1;
                    }
                    (None, None) => {}
                    (a, b) => panic!("sample: prepared {a:?} vs unprepared {b:?}"),
                }
                if f.max_element() > 0.0 {
                    if k % 2 == 0 {
                        checked.0 += 1;
                    } else {
                        checked.1 += 1;
                    }
                }
            }
        }
    }
    // Enough non-zero values on both routes (cached `wo`, foreign `wo`) and enough samples.
    assert!(
        checked.0 > 500 && checked.1 > 500 && checked.2 > 1000,
        "{checked:?}"
    );
}

/// The stored terms depend on `wo`: the same point queried from a different `wo` changes the
/// value (so the bitwise agreement above is not that of a `wo`-blind cache).
#[test]
fn the_terms_depend_on_wo() {
    let m = &materials()[0];
    let mut rng = Pcg32::new(3, 1);
    let mut differ = 0;
    let mut tried = 0;
    while tried < 200 {
        let wo = direction(&mut rng);
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let Resolved::Yarn(y) = m.resolve(&p, wo) else {
            continue;
        };
        tried += 1;
        let wi = direction(&mut rng);
        let wo2 = (wo + Vec3::new(0.3, -0.2, 0.1)).normalize();
        if y.eval(wo, wi) != y.eval(wo2, wi) || y.pdf(wo, wi) != y.pdf(wo2, wi) {
            differ += 1;
        }
    }
    assert!(differ > 150, "{differ} of {tried}");
}

/// A `wo` in the geometric plane has no terms: zero value, zero pdf, no sample.
#[test]
fn wo_in_the_geometric_plane_scatters_nothing() {
    let m = &materials()[1];
    let mut rng = Pcg32::new(9, 2);
    let mut n = 0;
    while n < 50 {
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let wo = Vec3::new(0.3, 0.2, 0.93).normalize();
        let Resolved::Yarn(y) = m.resolve(&p, wo) else {
            continue;
        };
        n += 1;
        let flat = Vec3::new(0.6, 0.8, 0.0);
        let wi = direction(&mut rng);
        assert_eq!(y.eval(flat, wi), Vec3::ZERO);
        assert_eq!(y.pdf(flat, wi), 0.0);
        assert!(y.sample(flat, 0.5, Vec2::splat(0.5)).is_none());
    }
}

/// The shadow test from a per-vertex query (`shadow_query` once, `shadow_with` per light) is
/// the direct test (`shadow`) for every light direction, lit and occluded ones both occurring;
/// with shadowing off every direction is lit.
#[test]
fn shadow_query_gives_the_direct_shadow_test() {
    let mut rng = Pcg32::new(21, 4);
    let mut params = WovenParams::new(WeavePattern::plain(), 4.0, 4.0);
    params.fibre_detail = false;
    let on = WovenMaterial::new(params.clone()).expect("builds");
    params.shadowing = false;
    let off = WovenMaterial::new(params).expect("builds");
    let (mut lit, mut dark) = (0, 0);
    let mut points = 0;
    while points < 300 {
        let wo = direction(&mut rng);
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let Resolved::Yarn(y) = on.resolve(&p, wo) else {
            continue;
        };
        points += 1;
        let q = on.shadow_query(&y, &p, wo);
        for _ in 0..6 {
            // Light mostly at grazing angles on the viewer's side, where yarns shadow each other.
            let mut wi = direction(&mut rng);
            wi.z = 0.25 * wi.z.abs().copysign(wo.z);
            let wi = wi.normalize();
            let s = on.shadow(&y, &p, wo, wi);
            assert_eq!(s.to_bits(), on.shadow_with(&q, wi).to_bits(), "{wo} {wi}");
            if s == 1.0 {
                lit += 1;
            } else {
                dark += 1;
            }
        }
        let Resolved::Yarn(y_off) = off.resolve(&p, wo) else {
            panic!("same geometry, same resolve");
        };
        let q_off = off.shadow_query(&y_off, &p, wo);
        assert!(q_off.is_none());
        assert_eq!(off.shadow_with(&q_off, direction(&mut rng)), 1.0);
    }
    assert!(lit > 100 && dark > 50, "lit {lit}, occluded {dark}");
}
