//! The woven model's parameters: each key of [`WovenParamsDesc`] and [`FamilyDesc`] sets its
//! field of woven-core's `WovenParams` here and nowhere else. A key left out keeps the value the
//! material starts from (its preset's, or the model's default). The ranges are the scene
//! format's (docs/scene-format.md); woven-core validates the whole material again when it is
//! built.

use glam::Vec2;
use toml::Spanned;
use woven_core::CombineMode;
use woven_core::MIN_ROUGHNESS;
use woven_core::TexturePrecision;
use woven_core::{AoModel, Generator};
use woven_core::{FamilyParams, WovenParams};
use woven_core::{ParallaxMode, TwoStepReading, YarnTop};

use super::Cx;
use crate::scene_file::{FamilyDesc, Opt, WovenParamsDesc};

/// `set_fields!(cx, key, desc => target; check field in [lo, hi]; ...)`: for each line, the scene
/// key `field` of `desc`, checked by `Cx::check` against `[lo, hi]`, replaces `target.field`.
/// Key and field are one identifier, so the mapping is written once.
macro_rules! set_fields {
    ($cx:ident, $key:expr, $desc:ident => $target:ident;
     $($check:ident $field:ident in [$lo:expr, $hi:expr];)+) => {
        $(
            $target.$field = $cx.$check(
                &$desc.$field,
                &format!("{}.{}", $key, stringify!($field)),
                $lo,
                $hi,
                $target.$field,
            );
        )+
    };
}

/// Apply the model parameters of a woven material (key `key`) to `p`.
pub(super) fn apply(cx: &mut Cx<'_>, d: &WovenParamsDesc, p: &mut WovenParams, key: &str) {
    let k = |s: &str| format!("{key}.{s}");
    let w = &mut p.weave;
    set_fields!(cx, key, d => w;
        range radius_warp in [0.01, 1.0];
        range radius_weft in [0.01, 1.0];
        range h0 in [-1.0, 1.0];
        range shadow_eps in [0.0, 1.0];
    );
    if let Some(mode) = parallax(cx, &d.parallax, &d.parallax_iters, key) {
        w.parallax = mode;
    }
    let tops = [
        ("envelope1", YarnTop::Envelope1),
        ("centreline", YarnTop::Centreline),
        ("corrected", YarnTop::Corrected),
        ("exact", YarnTop::Exact),
    ];
    w.yarn_top = cx.pick(&d.yarn_top, &k("yarn_top"), &tops, w.yarn_top);
    for (field, value) in [
        (&mut p.shadowing, &d.shadowing),
        (&mut p.double_layer, &d.double_layer),
        (&mut p.fibre_detail, &d.fibre_detail),
    ] {
        if let Some(v) = value {
            *field = *v.get_ref();
        }
    }
    let modes = [
        ("normalized", CombineMode::Normalized),
        ("additive", CombineMode::Additive),
    ];
    p.combine = cx.pick(&d.combine, &k("combine"), &modes, p.combine);
    family(cx, d.warp.as_ref(), &mut p.warp, &k("warp"));
    family(cx, d.weft.as_ref(), &mut p.weft, &k("weft"));
}

/// `parallax` and `parallax_iters` together: `None` when both are left out.
fn parallax(
    cx: &mut Cx<'_>,
    mode: &Opt<String>,
    iters: &Opt<u32>,
    key: &str,
) -> Option<ParallaxMode> {
    if mode.is_none() && iters.is_none() {
        return None;
    }
    // `None`: the mode's own default (5 for `bracketed_newton`, 4 otherwise).
    let iters = match iters {
        Some(n) if !(1..=64).contains(n.get_ref()) => {
            let msg = format!("{} is outside 1..=64", n.get_ref());
            cx.err(n, &format!("{key}.parallax_iters"), msg);
            None
        }
        n => n.as_ref().map(|n| *n.get_ref()),
    };
    type MakeMode = fn(Option<u32>) -> ParallaxMode;
    let modes: [(&str, MakeMode); 6] = [
        ("bracketed_newton", |n| ParallaxMode::BracketedNewton {
            iters: n.unwrap_or(5),
            midpoint: true,
        }),
        ("bracketed", |n| ParallaxMode::Bracketed {
            iters: n.unwrap_or(4),
            midpoint: true,
        }),
        ("fixed_point", |n| ParallaxMode::FixedPoint {
            n: n.unwrap_or(4),
        }),
        ("paper_two_step", |_| ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        }),
        ("paper_two_step_a", |_| ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        }),
        ("off", |_| ParallaxMode::Off),
    ];
    let make = cx.pick(mode, &format!("{key}.parallax"), &modes, modes[0].1);
    Some(make(iters))
}

/// Apply one family's keys (key `key`) to `f`.
fn family(cx: &mut Cx<'_>, fd: Option<&Spanned<FamilyDesc>>, f: &mut FamilyParams, key: &str) {
    let Some(fd) = fd else {
        return;
    };
    let d = fd.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let a = &mut f.appearance;
    if d.colour.is_some() {
        let c = cx.vec3(&d.colour, &k("colour"), 0.0, 1.0, a.body_reflection);
        a.body_reflection = c;
        a.body_transmission = c;
    }
    if let Some(r) = &d.spec_roughness {
        let v = Vec2::from_array(*r.get_ref());
        if v.min_element() >= MIN_ROUGHNESS && v.max_element() <= 1.0 {
            a.spec_roughness = v;
        } else {
            let msg = format!("{:?}: each must be in [{MIN_ROUGHNESS}, 1]", r.get_ref());
            cx.err(r, &k("spec_roughness"), msg);
        }
    }
    set_fields!(cx, key, d => a;
        range eta in [1.0, 3.0];
        vec3 spec_colour in [0.0, 1.0];
        vec3 trans_colour in [0.0, 1.0];
        range trans_roughness in [MIN_ROUGHNESS, 1.0];
        vec3 body_reflection in [0.0, 1.0];
        vec3 body_transmission in [0.0, 1.0];
        range m_r in [0.0, 1.0];
        range beta in [0.0, 1.0];
        range sigma_spec_r in [0.0, 1e4];
        range sigma_body_r in [0.0, 1e4];
        range ao_floor_ply in [0.0, 1.0];
        range ao_floor_fibre in [0.0, 1.0];
    );
    let fp = &mut f.fibre;
    set_fields!(cx, key, d => fp;
        range ply_twist_r in [-20.0, 20.0];
        range fibre_twist_r in [-20.0, 20.0];
    );
    // Plies and fibres: a ring of that many touching circles, seeded as woven-core's defaults.
    if let Some(g) = ring(cx, &d.plies, &k("plies"), 16, 1) {
        fp.plies = g;
    }
    if let Some(g) = ring(cx, &d.fibres, &k("fibres"), 255, 2) {
        fp.fibres = g;
    }
    let ao = [("geometric", AoModel::Geometric), ("code", AoModel::Code)];
    fp.ao = cx.pick(&d.ao_model, &k("ao_model"), &ao, fp.ao);
    let precisions = [
        ("quantised", TexturePrecision::default()),
        ("f32", TexturePrecision::F32),
    ];
    fp.precision = cx.pick(
        &d.texture_precision,
        &k("texture_precision"),
        &precisions,
        fp.precision,
    );
}

/// A ring of `count` circles (`1..=max`) for `plies` or `fibres`; `None` when left out or out
/// of range (reported).
fn ring(cx: &mut Cx<'_>, count: &Opt<u32>, key: &str, max: u32, seed: u64) -> Option<Generator> {
    let n = count.as_ref()?;
    if !(1..=max).contains(n.get_ref()) {
        cx.err(n, key, format!("{} is outside 1..={max}", n.get_ref()));
        return None;
    }
    Some(Generator::Ring {
        count: *n.get_ref(),
        radius: None,
        jitter: 0.0,
        seed,
    })
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};
    use woven_core::CombineMode;
    use woven_core::TexturePrecision;
    use woven_core::WovenParams;
    use woven_core::{AoModel, Generator};
    use woven_core::{ParallaxMode, YarnTop};

    use crate::convert::{Overrides, convert};
    use crate::diag::SourceFile;
    use crate::scene_file::parse_scene_text;

    /// The parameters of a plain-weave material with the extra keys `keys`.
    fn params(keys: &str) -> WovenParams {
        let text = format!(
            "[material.c]\nkind = 'woven'\npattern = {{ name = 'plain' }}\n{keys}\n\
             [[shape]]\nkind = 'rectangle'\nmaterial = 'c'\n"
        );
        let src = SourceFile::new("s.toml", text);
        let desc = parse_scene_text(&src).unwrap();
        let loaded = convert(&src, &desc, &Overrides::default()).unwrap();
        loaded.woven[0].params.clone()
    }

    #[test]
    fn every_model_key_reaches_its_field() {
        let p = params(
            "radius_warp = 0.4\nradius_weft = 0.3\nh0 = 0.5\nshadow_eps = 0.5\n\
             parallax = 'fixed_point'\nparallax_iters = 7\nyarn_top = 'exact'\n\
             shadowing = false\ndouble_layer = false\nfibre_detail = false\ncombine = 'additive'\n\
             warp = { eta = 1.4, spec_colour = [0.5, 0.5, 0.5], spec_roughness = [0.3, 0.4], \
             trans_colour = [0.2, 0.2, 0.2], trans_roughness = 0.5, body_reflection = [0.1, 0.2, 0.3], \
             body_transmission = [0.3, 0.2, 0.1], m_r = 0.3, beta = 0.7, sigma_spec_r = 5, \
             sigma_body_r = 1, ao_floor_ply = 0.1, ao_floor_fibre = 0.2, plies = 4, fibres = 30, \
             ply_twist_r = 1, fibre_twist_r = -1, ao_model = 'code', texture_precision = 'f32' }\n\
             weft = { colour = [0.4, 0.5, 0.6] }",
        );
        let w = &p.weave;
        assert_eq!(
            (w.radius_warp, w.radius_weft, w.h0, w.shadow_eps),
            (0.4, 0.3, 0.5, 0.5)
        );
        assert_eq!(w.parallax, ParallaxMode::FixedPoint { n: 7 });
        assert_eq!(w.yarn_top, YarnTop::Exact);
        assert!(!p.shadowing && !p.double_layer && !p.fibre_detail);
        assert_eq!(p.combine, CombineMode::Additive);
        let a = &p.warp.appearance;
        assert_eq!(
            (a.eta, a.trans_roughness, a.m_r, a.beta),
            (1.4, 0.5, 0.3, 0.7)
        );
        assert_eq!(a.spec_colour, Vec3::splat(0.5));
        assert_eq!(a.spec_roughness, Vec2::new(0.3, 0.4));
        assert_eq!(a.trans_colour, Vec3::splat(0.2));
        assert_eq!(a.body_reflection, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(a.body_transmission, Vec3::new(0.3, 0.2, 0.1));
        assert_eq!((a.sigma_spec_r, a.sigma_body_r), (5.0, 1.0));
        assert_eq!((a.ao_floor_ply, a.ao_floor_fibre), (0.1, 0.2));
        let f = &p.warp.fibre;
        assert!(matches!(f.plies, Generator::Ring { count: 4, .. }));
        assert!(matches!(f.fibres, Generator::Ring { count: 30, .. }));
        assert_eq!((f.ply_twist_r, f.fibre_twist_r), (1.0, -1.0));
        assert_eq!(f.ao, AoModel::Code);
        assert_eq!(f.precision, TexturePrecision::F32);
        let b = &p.weft.appearance;
        assert_eq!(b.body_reflection, Vec3::new(0.4, 0.5, 0.6));
        assert_eq!(b.body_transmission, b.body_reflection);
    }

    #[test]
    fn keys_left_out_keep_the_starting_values() {
        let start = WovenParams::new(woven_core::WeavePattern::plain(), 1.0, 1.0);
        assert_eq!(params(""), start);
        // The iterations alone pick the default solver with that many iterations.
        let p = params("parallax_iters = 3");
        assert_eq!(
            p.weave.parallax,
            ParallaxMode::BracketedNewton {
                iters: 3,
                midpoint: true
            }
        );
    }
}
