//! Family colours (docs/model.md §13): the solve meets the colour on a quadrature it did not
//! calibrate on, a colour-fitted material is the raw material with the albedo found, a colour
//! outside the reachable range keeps its hue, and the scene form refuses a colour given with
//! the albedos it would set.

use crate::bsdf::Bsdf;
use crate::bysdf::family::FamilyLobes;
use crate::testing::Pcg32;
use crate::woven::colour::clamp_into;
use crate::woven::reflectance::Quadrature;
use crate::{
    CombineMode, Face, FamilyOverrides, MeshPoint, ParamError, Preset, Resolved, WeavePattern,
    WovenMaterial, WovenOverrides, WovenParams, YarnAppearance, YarnFamily,
};
use glam::{Vec2, Vec3};

fn patterns() -> [WeavePattern; 4] {
    [
        WeavePattern::plain(),
        WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        WeavePattern::basket(2).unwrap(),
        WeavePattern::satin(5, 2, Face::Warp).unwrap(),
    ]
}

#[test]
fn trial_lobes_are_the_lobes_built_with_that_albedo() {
    let mut rng = Pcg32::new(7, 0);
    for _ in 0..20 {
        let app = YarnAppearance {
            body_reflection: Vec3::new(rng.f32(), rng.f32(), rng.f32()),
            body_transmission: Vec3::new(rng.f32(), rng.f32(), rng.f32()),
            ..YarnAppearance::default()
        };
        let (rx, ry) = (
            Vec3::new(rng.f32(), rng.f32(), rng.f32()),
            Vec3::new(rng.f32(), rng.f32(), rng.f32()),
        );
        let trial = FamilyLobes::new(&app, CombineMode::Normalized)
            .unwrap()
            .with_body_albedo(rx, ry);
        let direct = FamilyLobes::new(
            &YarnAppearance {
                body_reflection: rx,
                body_transmission: ry,
                ..app
            },
            CombineMode::Normalized,
        )
        .unwrap();
        assert_eq!(trial, direct);
    }
}

#[test]
fn a_fitted_colour_is_met_on_a_quadrature_it_was_not_solved_on() {
    let mut rng = Pcg32::new(11, 0);
    let mut worst = 0.0f32;
    for pattern in patterns() {
        for _ in 0..2 {
            let mut p = WovenParams::new(pattern.clone(), 6.0, 6.0);
            p.weave.radius_warp = 0.35 + 0.15 * rng.f32();
            p.weave.radius_weft = 0.35 + 0.15 * rng.f32();
            for f in [&mut p.warp, &mut p.weft] {
                f.appearance.beta = 0.1 + 0.5 * rng.f32();
                f.appearance.m_r = 0.3 + 0.7 * rng.f32();
            }
            let range = WovenMaterial::new(p.clone()).unwrap().reflectance();
            let mut want = [Vec3::ZERO; 2];
            for (k, f) in [&mut p.warp, &mut p.weft].into_iter().enumerate() {
                let [lo, hi] = range[k].range;
                want[k] = lo + (hi - lo) * Vec3::new(rng.f32(), rng.f32(), rng.f32());
                f.colour = Some(want[k]);
            }
            let m = WovenMaterial::new(p).unwrap();
            // A quadrature sampled from the fitted material itself: other directions than
            // the solve's. And `reflectance`, on the solve's directions, reports the colour.
            let q = Quadrature::build(&m);
            let r = q.eval(m.lobes(YarnFamily::Warp), m.lobes(YarnFamily::Weft));
            let reported = m.reflectance();
            for (k, fam) in [YarnFamily::Warp, YarnFamily::Weft].into_iter().enumerate() {
                let fit = m.colour_fit(fam).unwrap();
                assert!(!fit.clamped, "{fit:?}");
                assert!((reported[k].reflectance - want[k]).abs().max_element() < 2e-4);
                assert_eq!(reported[k].range, fit.range);
                let miss = (r[k].reflectance - want[k]).abs().max_element();
                worst = worst.max(miss);
                assert!(
                    miss < 0.004,
                    "{pattern:?}: {:?} vs {:?}",
                    r[k].reflectance,
                    want[k]
                );
                // Transmission is reported, and energy is conserved.
                assert!((r[k].reflectance + r[k].transmittance).max_element() <= 1.0);
            }
        }
    }
    std::println!("largest miss on an independent quadrature: {worst:.5}");
}

/// Bit for bit, with and without the multiple-scattering lobe (whose forward tables the fit
/// keeps rather than rebuilds).
#[test]
fn a_colour_fitted_material_is_the_raw_material_with_the_albedo_found() {
    for ms in [false, true] {
        fitted_equals_raw(ms);
    }
}

fn fitted_equals_raw(multiple_scattering: bool) {
    let mut p = WovenParams::new(WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(), 4.0, 4.0);
    p.multiple_scattering = multiple_scattering;
    p.warp.colour = Some(Vec3::new(0.12, 0.05, 0.02));
    p.weft.colour = Some(Vec3::new(0.06, 0.09, 0.11));
    let fitted = WovenMaterial::new(p.clone()).unwrap();
    let mut raw = p;
    for (f, fam) in [
        (&mut raw.warp, YarnFamily::Warp),
        (&mut raw.weft, YarnFamily::Weft),
    ] {
        let a = fitted.colour_fit(fam).unwrap().albedo;
        f.colour = None;
        f.appearance.body_reflection = a;
        f.appearance.body_transmission = a;
    }
    let raw = WovenMaterial::new(raw).unwrap();
    let mut rng = Pcg32::new(3, 0);
    for _ in 0..500 {
        let p = MeshPoint::flat(Vec2::new(rng.f32(), rng.f32()), 1.0, 1.0);
        let wo = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, 0.2 + rng.f32()).normalize();
        let wi = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.3).normalize();
        match (fitted.resolve(&p, wo), raw.resolve(&p, wo)) {
            (Resolved::Yarn(a), Resolved::Yarn(b)) => {
                assert_eq!(a.eval(wo, wi).to_array(), b.eval(wo, wi).to_array())
            }
            (Resolved::Gap, Resolved::Gap) => {}
            _ => panic!("the two materials resolve differently"),
        }
    }
}

#[test]
fn a_colour_out_of_reach_keeps_its_hue_and_says_so() {
    // The model's default lobes reach about 0.17 on a plain weave.
    let mut p = WovenParams::new(WeavePattern::plain(), 6.0, 6.0);
    let cream = Vec3::new(0.78, 0.72, 0.6);
    p.weft.colour = Some(cream);
    let m = WovenMaterial::new(p).unwrap();
    let fit = m.colour_fit(YarnFamily::Weft).unwrap();
    assert!(fit.clamped);
    assert!(m.colour_fit(YarnFamily::Warp).is_none());
    let [lo, hi] = fit.range;
    assert!(hi.max_element() < 0.3 && lo.max_element() < 0.02, "{fit:?}");
    // Same hue above the specular floor, the brightest channel at the top of the range.
    let (a, b) = (fit.reached - lo, cream - lo);
    assert!(
        (a / a.x - b / b.x).abs().max_element() < 1e-5,
        "{a:?} vs {b:?}"
    );
    assert!((fit.reached.x - hi.x).abs() < 1e-6);
    let r = m.reflectance()[1].reflectance;
    assert!(
        (r - fit.reached).abs().max_element() < 2e-4,
        "{r:?} vs {fit:?}"
    );
    // And the clamp itself: inside stays, below the floor rises to it.
    let (lo, hi) = (Vec3::splat(0.01), Vec3::splat(0.5));
    let inside = Vec3::new(0.2, 0.3, 0.4);
    assert_eq!(clamp_into(inside, lo, hi), inside);
    assert_eq!(clamp_into(Vec3::new(0.0, 0.2, 0.3), lo, hi).x, 0.01);
}

#[test]
fn the_scene_form_refuses_a_colour_with_the_albedo_it_sets() {
    let mut p = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
    let o = WovenOverrides {
        warp: FamilyOverrides {
            colour: Some(Vec3::splat(0.1)),
            body_reflection: Some(Vec3::splat(0.2)),
            ..FamilyOverrides::default()
        },
        weft: FamilyOverrides {
            colour: Some(Vec3::splat(0.1)),
            ..FamilyOverrides::default()
        },
        ..WovenOverrides::default()
    };
    let e = o.apply(&mut p).unwrap_err();
    assert!(matches!(
        e[..],
        [ParamError::Conflict {
            family: Some(YarnFamily::Warp),
            field: "colour",
            with: "body_reflection"
        }]
    ));
    assert_eq!(p.weft.colour, Some(Vec3::splat(0.1)));
    // Raw albedos end a starting colour's fit.
    let mut q = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
    q.warp.colour = Some(Vec3::splat(0.1));
    let o = WovenOverrides {
        warp: FamilyOverrides {
            body_transmission: Some(Vec3::splat(0.2)),
            ..FamilyOverrides::default()
        },
        ..WovenOverrides::default()
    };
    o.apply(&mut q).unwrap();
    assert_eq!(q.warp.colour, None);
    // The paper's values are a preset, and the model's defaults.
    assert_eq!(
        WovenParams::preset(Preset::Paper, 2.0, 3.0),
        WovenParams::new(WeavePattern::plain(), 2.0, 3.0)
    );
}
