//! `WovenMaterial`: parameter validation, toggles (detail, double layer, shadowing), presets.

use crate::bsdf::Bsdf;
use crate::error::ParamError;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::YarnFamily;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::preset::Preset;
use crate::woven::yarn_point::Resolved;
use crate::woven::yarn_point::YarnPoint;
use glam::{Vec2, Vec3};

fn base() -> WovenParams {
    let mut p = WovenParams::new(WeavePattern::plain(), 4.0, 4.0);
    p.warp.fibre.ao_rays = 64;
    p.weft.fibre.ao_rays = 64;
    p
}

#[test]
fn out_of_range_parameters_name_field_family_and_bound() {
    let mut p = base();
    p.warp.appearance.beta = 1.5;
    match WovenMaterial::new(p) {
        Err(e @ ParamError::OutOfRange { .. }) => {
            let ParamError::OutOfRange {
                family, field, max, ..
            } = e.clone()
            else {
                unreachable!()
            };
            assert_eq!((family, field, max), (Some(YarnFamily::Warp), "beta", 1.0));
            assert!(e.to_string().contains("Warp.beta = 1.5"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let mut p = base();
    p.weft.appearance.spec_roughness = Vec2::new(0.3, 0.01);
    let e = WovenMaterial::new(p).unwrap_err();
    assert!(
        matches!(e, ParamError::OutOfRange { family: Some(YarnFamily::Weft), field: "spec_roughness.y", min, .. } if (min - 0.05).abs() < 1e-6),
        "{e:?}"
    );
    let mut p = base();
    p.weft.appearance.eta = f32::NAN;
    assert!(matches!(
        WovenMaterial::new(p),
        Err(ParamError::OutOfRange { field: "eta", .. })
    ));
    let mut p = base();
    p.weft.fibre.ply_twist_r = 100.0;
    assert!(matches!(
        WovenMaterial::new(p),
        Err(ParamError::OutOfRange {
            family: Some(YarnFamily::Weft),
            field: "ply_twist_r",
            ..
        })
    ));
    let mut p = base();
    p.warp.fibre.resolution = 4;
    assert!(matches!(
        WovenMaterial::new(p),
        Err(ParamError::OutOfRange {
            field: "resolution",
            ..
        })
    ));
    let mut p = base();
    p.weave.radius_warp = 3.0;
    let e = WovenMaterial::new(p).unwrap_err();
    assert!(
        matches!(
            e,
            ParamError::Weave {
                field: "radius_warp",
                value: 3.0,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(std::error::Error::source(&e).is_none() && !e.to_string().is_empty());
}

fn points(m: &WovenMaterial, n: usize, wo: Vec3, seed: u64) -> Vec<(YarnPoint<'_>, MeshPoint)> {
    let mut rng = Pcg32::new(seed, 1);
    let mut out = Vec::new();
    while out.len() < n {
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        if let Resolved::Yarn(y) = m.resolve(&p, wo) {
            out.push((y, p));
        }
    }
    out
}

#[test]
fn fibre_detail_toggle_perturbs_the_frame_and_applies_ao() {
    let wo = Vec3::new(0.2, 0.1, 0.97).normalize();
    let mut p = base();
    p.fibre_detail = false;
    let off = WovenMaterial::new(p.clone()).unwrap();
    for (y, _) in points(&off, 200, wo, 1) {
        assert!((y.frame().n - y.hit().normal).length() < 1e-5);
        assert_eq!(y.ao(), 1.0);
    }
    p.fibre_detail = true;
    let on = WovenMaterial::new(p).unwrap();
    let pts = points(&on, 200, wo, 1);
    let tilted = pts
        .iter()
        .filter(|(y, _)| y.frame().n.dot(y.hit().normal) < 0.995)
        .count();
    let shaded = pts.iter().filter(|(y, _)| y.ao() < 1.0).count();
    assert!(
        tilted > 100 && shaded > 50,
        "tilted {tilted}, ao < 1: {shaded}"
    );
    for (y, _) in &pts {
        let f = y.frame();
        assert!(
            (f.t.cross(f.b) - f.n).length() < 1e-4,
            "frame not right-handed"
        );
        assert!((0.0..=1.0).contains(&y.ao()));
    }
}

#[test]
fn double_layer_multiplies_in_the_other_family() {
    let wo = Vec3::new(0.1, -0.2, 0.97).normalize();
    let mut p = base();
    p.weave.radius_warp = 0.4;
    p.weave.radius_weft = 0.4;
    p.double_layer = false;
    let single = WovenMaterial::new(p.clone()).unwrap();
    p.double_layer = true;
    let double = WovenMaterial::new(p).unwrap();
    let sigma_r = 11.0f32;
    let (mut both, mut alone) = (0, 0);
    for ((y1, _), (y2, _)) in points(&single, 300, wo, 2)
        .iter()
        .zip(points(&double, 300, wo, 2).iter())
    {
        let h = y2.hit();
        let g = |s: f32| (2.0 - s.abs().min(1.0)).ln();
        let own = (-sigma_r * g(h.s)).exp();
        assert!((y1.attenuation() - own).abs() < 1e-4 * own.max(1e-3));
        if h.other_present {
            let other = (-sigma_r * h.radius_other / h.radius * g(h.s_other)).exp();
            assert!((y2.attenuation() - own * other).abs() < 1e-4 * own.max(1e-3));
            both += 1;
        } else {
            assert_eq!(y2.attenuation(), y1.attenuation());
            alone += 1;
        }
    }
    assert!(both > 0 && alone > 0, "{both} / {alone}");
}

#[test]
fn shadowing_toggle() {
    // Plain weave, camera near the normal, light at grazing incidence: some points are shadowed by
    // the neighbouring crossing; none when shadowing is off; lights behind the cloth never shadow.
    let wo = Vec3::new(0.0, 0.1, 0.995).normalize();
    let wi = Vec3::new(0.95, 0.0, 0.31).normalize();
    let mut p = base();
    p.shadowing = true;
    let on = WovenMaterial::new(p.clone()).unwrap();
    p.shadowing = false;
    let off = WovenMaterial::new(p).unwrap();
    let pts = points(&on, 2000, wo, 3);
    let shadowed = pts
        .iter()
        .filter(|(y, mp)| on.shadow(y, mp, wo, wi) == 0.0)
        .count();
    let behind = Vec3::new(0.3, 0.2, -0.93).normalize();
    assert!(
        pts.iter()
            .all(|(y, mp)| on.shadow(y, mp, wo, behind) == 1.0)
    );
    assert!(
        points(&off, 500, wo, 3)
            .iter()
            .all(|(y, mp)| off.shadow(y, mp, wo, wi) == 1.0)
    );
    let frac = shadowed as f64 / pts.len() as f64;
    eprintln!(
        "grazing light across plain weave: {:.1} % shadowed",
        100.0 * frac
    );
    assert!(frac > 0.02 && frac < 0.9, "{frac}");
}

#[test]
fn presets_build_small_and_render_finite_values() {
    let wo = Vec3::new(0.3, 0.2, 0.93).normalize();
    for preset in [
        Preset::CottonPlain,
        Preset::SilkSatin,
        Preset::PolyesterTwill,
        Preset::DenimTwill,
    ] {
        let m = WovenMaterial::new(WovenParams::preset(preset, 8.0, 8.0)).unwrap();
        assert!(
            m.texture_bytes() <= 20 * 1024,
            "{preset:?}: {} bytes",
            m.texture_bytes()
        );
        for (y, _) in points(&m, 50, wo, 4) {
            let f = y.eval(wo, Vec3::new(-0.2, 0.1, 0.97).normalize());
            assert!(f.is_finite() && f.min_element() >= 0.0);
        }
    }
    eprintln!(
        "YarnPoint: {} bytes",
        std::mem::size_of::<YarnPoint<'static>>()
    );
    // 192 bytes of hit and BYSDF plus the 132 bytes of `wo`-dependent terms computed once per
    // vertex (`bysdf::ViewTerms`, 48 of them the multiple-scattering lobe's); it must stay well
    // inside the renderer's per-hit event.
    assert!(std::mem::size_of::<YarnPoint<'static>>() <= 336);
}

/// `math::ln_1_2` (the path factor's `ln` without libm) against `f64` `ln` over `[1, 2]`
/// (measured 1.3e-7).
#[test]
fn ln_1_2_matches_f64_ln() {
    let mut worst = 0.0f64;
    for k in 0..=100_000 {
        let x = 1.0 + k as f32 / 100_000.0;
        let e = (crate::math::ln_1_2(x) as f64 - (x as f64).ln()).abs();
        worst = worst.max(e);
    }
    assert!(worst < 2e-7, "worst |ln_1_2 − ln| = {worst:e}");
}

/// Both attenuations against Eq. 4 evaluated in `f64`, layer by layer
/// (`τ = exp(−σ R ln(2 − |s|))` times the other family's with its own radius), with unequal radii:
/// the one-exponential form of `yarn_point` stays within 4e-6 (relative; measured 2.1e-6) of it.
#[test]
fn attenuation_matches_eq4() {
    let wo = Vec3::new(0.3, -0.2, 0.93).normalize();
    let mut p = base();
    p.weave.radius_warp = 0.45;
    p.weave.radius_weft = 0.3;
    p.warp.appearance.sigma_spec_r = 11.0;
    p.warp.appearance.sigma_body_r = 0.6;
    p.weft.appearance.sigma_spec_r = 7.0;
    p.weft.appearance.sigma_body_r = 2.5;
    let m = WovenMaterial::new(p.clone()).unwrap();
    let (mut worst, mut both) = (0.0f64, 0);
    for (y, _) in points(&m, 2000, wo, 5) {
        let h = y.hit();
        let app = match h.family {
            YarnFamily::Warp => &p.warp.appearance,
            YarnFamily::Weft => &p.weft.appearance,
        };
        let g = |s: f32| (2.0 - (s.abs() as f64).min(1.0)).ln();
        let tau = |sigma_r: f32| {
            let sigma = sigma_r as f64 / h.radius as f64;
            let mut t = (-sigma * h.radius as f64 * g(h.s)).exp();
            if h.other_present {
                t *= (-sigma * h.radius_other as f64 * g(h.s_other)).exp();
            }
            t
        };
        if h.other_present {
            both += 1;
        }
        for (got, sr) in [
            (y.attenuation(), app.sigma_spec_r),
            (y.body_attenuation(), app.sigma_body_r),
        ] {
            let want = tau(sr);
            worst = worst.max((got as f64 - want).abs() / want.max(1e-30));
        }
    }
    assert!(both > 100, "{both} double-layer points");
    assert!(worst < 4e-6, "worst relative |τ − τ_Eq4| = {worst:e}");
}
