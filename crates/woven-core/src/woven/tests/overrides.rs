//! [`WovenOverrides`]: every key reaches its field, what is left out keeps the starting value,
//! and every value outside its range (NaN included) is refused by family and key, all of them
//! reported, the field keeping its starting value.

use glam::{Vec2, Vec3};

use crate::bysdf::params::CombineMode;
use crate::error::ParamError;
use crate::fibre::detail::TexturePrecision;
use crate::fibre::xsection::{AoModel, Generator};
use crate::weave::hit::YarnFamily;
use crate::weave::params::{ParallaxMode, TwoStepReading, YarnTop};
use crate::weave::pattern::WeavePattern;
use crate::woven::overrides::{FamilyOverrides, ParallaxSolver, TextureStorage, WovenOverrides};
use crate::woven::params::WovenParams;
use crate::woven::preset::Preset;

fn start() -> WovenParams {
    WovenParams::preset(Preset::CottonPlain, 8.0, 8.0)
}

/// The `(family, field)` of every error of `o` applied to [`start`], and whether the
/// parameters were left exactly as they started.
fn refused(o: &WovenOverrides) -> (Vec<(Option<YarnFamily>, &'static str)>, bool) {
    let mut p = start();
    let errors = o.apply(&mut p).unwrap_err();
    let fields = errors
        .iter()
        .map(|e| match e {
            ParamError::OutOfRange { family, field, .. } => (*family, *field),
            other => panic!("unexpected error {other:?}"),
        })
        .collect();
    (fields, p == start())
}

#[test]
fn nothing_given_changes_nothing() {
    let mut p = start();
    WovenOverrides::default().apply(&mut p).unwrap();
    assert_eq!(p, start());
}

#[test]
fn every_key_reaches_its_field() {
    let fam = FamilyOverrides {
        colour: None,
        eta: Some(1.4),
        spec_colour: Some(Vec3::splat(0.5)),
        spec_roughness: Some(Vec2::new(0.3, 0.4)),
        trans_colour: Some(Vec3::splat(0.2)),
        trans_roughness: Some(0.5),
        body_reflection: Some(Vec3::new(0.1, 0.2, 0.3)),
        body_transmission: Some(Vec3::new(0.3, 0.2, 0.1)),
        m_r: Some(0.3),
        beta: Some(0.7),
        sigma_spec_r: Some(5.0),
        sigma_body_r: Some(1.0),
        ao_floor_ply: Some(0.1),
        ao_floor_fibre: Some(0.2),
        plies: Some(4),
        fibres: Some(30),
        ply_twist_r: Some(1.0),
        fibre_twist_r: Some(-1.0),
        ao_model: Some(AoModel::Code),
        texture_precision: Some(TextureStorage::F32),
    };
    let o = WovenOverrides {
        radius_warp: Some(0.4),
        radius_weft: Some(0.3),
        h0: Some(0.5),
        parallax: Some(ParallaxSolver::FixedPoint),
        parallax_iters: Some(7),
        yarn_top: Some(YarnTop::Exact),
        shadowing: Some(false),
        double_layer: Some(false),
        fibre_detail: Some(false),
        multiple_scattering: Some(true),
        combine: Some(CombineMode::Additive),
        shadow_eps: Some(0.5),
        warp: fam.clone(),
        weft: FamilyOverrides {
            colour: Some(Vec3::new(0.4, 0.5, 0.6)),
            ..FamilyOverrides::default()
        },
    };
    let mut p = start();
    o.apply(&mut p).unwrap();
    let w = &p.weave;
    assert_eq!(
        (w.radius_warp, w.radius_weft, w.h0, w.shadow_eps),
        (0.4, 0.3, 0.5, 0.5)
    );
    assert_eq!(w.parallax, ParallaxMode::FixedPoint { n: 7 });
    assert_eq!(w.yarn_top, YarnTop::Exact);
    assert!(!p.shadowing && !p.double_layer && !p.fibre_detail && p.multiple_scattering);
    assert_eq!(p.combine, CombineMode::Additive);
    let a = &p.warp.appearance;
    assert_eq!(
        (a.eta, a.trans_roughness, a.m_r, a.beta),
        (1.4, 0.5, 0.3, 0.7)
    );
    assert_eq!(
        (a.spec_colour, a.spec_roughness, a.trans_colour),
        (Vec3::splat(0.5), Vec2::new(0.3, 0.4), Vec3::splat(0.2))
    );
    // The raw body albedos: set as given, no colour fit.
    assert_eq!(a.body_reflection, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(a.body_transmission, Vec3::new(0.3, 0.2, 0.1));
    assert_eq!(p.warp.colour, None);
    assert_eq!((a.sigma_spec_r, a.sigma_body_r), (5.0, 1.0));
    assert_eq!((a.ao_floor_ply, a.ao_floor_fibre), (0.1, 0.2));
    let f = &p.warp.fibre;
    assert!(matches!(f.plies, Generator::Ring { count: 4, .. }));
    assert!(matches!(f.fibres, Generator::Ring { count: 30, .. }));
    assert_eq!((f.ply_twist_r, f.fibre_twist_r), (1.0, -1.0));
    assert_eq!((f.ao, f.precision), (AoModel::Code, TexturePrecision::F32));
    // Fields the scene form does not have keep the preset's values.
    assert_eq!(
        (f.resolution, f.ao_rays, f.seed),
        (
            start().warp.fibre.resolution,
            start().warp.fibre.ao_rays,
            start().warp.fibre.seed
        )
    );
    // `colour` is the reflectance the albedos are solved for when the material is built.
    assert_eq!(p.weft.colour, Some(Vec3::new(0.4, 0.5, 0.6)));
    assert_eq!(p.weft.appearance, start().weft.appearance);
    assert_eq!(p.weft.fibre, start().weft.fibre);
}

#[test]
fn the_solver_and_its_iterations_combine() {
    let mode = |parallax, parallax_iters| {
        let mut p = start();
        WovenOverrides {
            parallax,
            parallax_iters,
            ..WovenOverrides::default()
        }
        .apply(&mut p)
        .unwrap();
        p.weave.parallax
    };
    assert_eq!(
        mode(None, Some(3)),
        ParallaxMode::BracketedNewton {
            iters: 3,
            midpoint: true
        }
    );
    assert_eq!(
        mode(Some(ParallaxSolver::Bracketed), None),
        ParallaxMode::Bracketed {
            iters: 4,
            midpoint: true
        }
    );
    assert_eq!(
        mode(Some(ParallaxSolver::PaperTwoStepA), Some(9)),
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A
        }
    );
    assert_eq!(mode(Some(ParallaxSolver::Off), None), ParallaxMode::Off);
}

#[test]
fn values_outside_their_range_are_each_refused_by_family_and_key() {
    let o = WovenOverrides {
        radius_warp: Some(0.0),
        h0: Some(f32::NAN),
        parallax_iters: Some(65),
        warp: FamilyOverrides {
            eta: Some(3.5),
            spec_roughness: Some(Vec2::new(0.3, 0.01)),
            colour: Some(Vec3::new(0.5, f32::INFINITY, 0.5)),
            ..FamilyOverrides::default()
        },
        weft: FamilyOverrides {
            fibres: Some(0),
            plies: Some(17),
            sigma_body_r: Some(-1.0),
            ..FamilyOverrides::default()
        },
        ..WovenOverrides::default()
    };
    let (fields, unchanged) = refused(&o);
    let w = Some(YarnFamily::Warp);
    let f = Some(YarnFamily::Weft);
    assert_eq!(
        fields,
        [
            (None, "radius_warp"),
            (None, "h0"),
            (None, "parallax_iters"),
            (w, "colour"),
            (w, "eta"),
            (w, "spec_roughness"),
            (f, "sigma_body_r"),
            (f, "plies"),
            (f, "fibres"),
        ]
    );
    assert!(unchanged, "a refused value must leave its field as it was");
}

#[test]
fn each_bound_is_inclusive() {
    let mut p = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
    let o = WovenOverrides {
        radius_warp: Some(1.0),
        radius_weft: Some(0.01),
        h0: Some(-1.0),
        parallax_iters: Some(64),
        warp: FamilyOverrides {
            spec_roughness: Some(Vec2::splat(crate::MIN_ROUGHNESS)),
            plies: Some(16),
            fibres: Some(255),
            eta: Some(3.0),
            ..FamilyOverrides::default()
        },
        ..WovenOverrides::default()
    };
    o.apply(&mut p).unwrap();
    assert_eq!((p.weave.radius_warp, p.warp.appearance.eta), (1.0, 3.0));
}
