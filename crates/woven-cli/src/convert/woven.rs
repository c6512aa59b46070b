//! `[material.<name>]` of kind `woven`: preset, pattern, tiling, the weave and family
//! parameters, WIF colours, into woven-core's `WovenParams`.

use glam::{Vec2, Vec3};
use toml::Spanned;
use woven_core::bysdf::CombineMode;
use woven_core::fibre::detail::TexturePrecision;
use woven_core::fibre::xsection::{AoModel, Generator};
use woven_core::weave::parallax::{ParallaxMode, TwoStepReading, YarnTop};
use woven_core::weave::pattern::WeavePattern;
use woven_core::woven::{FamilyParams, Preset, WovenMaterial, WovenParams};
use woven_render::Material;

use super::pattern::pattern;
use super::{Cx, WovenEntry};
use crate::diag::suggest;
use crate::scene_file::{FamilyDesc, MaterialDesc, WovenDesc};
use crate::weaves;

/// The renderer material of a woven `[material.<name>]` and its entry for reports.
pub(super) fn woven(
    cx: &mut Cx<'_>,
    name: &Spanned<String>,
    m: &Spanned<MaterialDesc>,
    d: &WovenDesc,
    key: &str,
) -> Option<(Material, WovenEntry)> {
    let (params, report) = woven_material(cx, m, d, key)?;
    match WovenMaterial::new(params.clone()) {
        Ok(built) => Some((
            woven_to_render_material(built, &params),
            WovenEntry {
                name: name.get_ref().clone(),
                params,
                report,
            },
        )),
        Err(e) => {
            cx.err(m, key, format!("invalid woven material: {e}"));
            None
        }
    }
}

/// **The integration point**: the one place where a woven material is handed to the renderer.
pub fn woven_to_render_material(material: WovenMaterial, _params: &WovenParams) -> Material {
    Material::Woven(std::sync::Arc::new(material))
}

/// Family colour and per-thread tints from WIF per-thread colours: the family colour is the
/// per-channel maximum over the threads (1 where that is 0), each thread's tint its colour
/// divided by it, so thread `i` renders in its own colour.
fn wif_tints(c: &[[f32; 3]]) -> Option<(Vec3, Vec<Vec3>)> {
    if c.is_empty() {
        return None;
    }
    let max = c
        .iter()
        .fold(Vec3::ZERO, |m, x| m.max(Vec3::from_array(*x)));
    let fam = Vec3::select(max.cmpgt(Vec3::ZERO), max, Vec3::ONE);
    let tints = c
        .iter()
        .map(|x| (Vec3::from_array(*x) / fam).clamp(Vec3::ZERO, Vec3::ONE))
        .collect();
    Some((fam, tints))
}

fn family(
    cx: &mut Cx<'_>,
    fd: Option<&Spanned<FamilyDesc>>,
    base: FamilyParams,
    key: &str,
    wif_colour: Option<Vec3>,
) -> FamilyParams {
    let mut f = base;
    if let Some(c) = wif_colour {
        f.appearance.body_reflection = c;
        f.appearance.body_transmission = c;
    }
    let Some(fd) = fd else {
        return f;
    };
    let d = fd.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let a = &mut f.appearance;
    if d.colour.is_some() {
        let c = cx.vec3(&d.colour, &k("colour"), 0.0, 1.0, a.body_reflection);
        a.body_reflection = c;
        a.body_transmission = c;
    }
    a.eta = cx.range(&d.eta, &k("eta"), 1.0, 3.0, a.eta);
    a.spec_colour = cx.vec3(&d.spec_colour, &k("spec_colour"), 0.0, 1.0, a.spec_colour);
    if let Some(r) = &d.spec_roughness {
        let v = Vec2::from_array(*r.get_ref());
        if v.min_element() >= woven_core::bysdf::params::MIN_ROUGHNESS && v.max_element() <= 1.0 {
            a.spec_roughness = v;
        } else {
            cx.err(
                r,
                &k("spec_roughness"),
                format!(
                    "{:?}: each must be in [{}, 1]",
                    r.get_ref(),
                    woven_core::bysdf::params::MIN_ROUGHNESS
                ),
            );
        }
    }
    a.trans_colour = cx.vec3(
        &d.trans_colour,
        &k("trans_colour"),
        0.0,
        1.0,
        a.trans_colour,
    );
    a.trans_roughness = cx.range(
        &d.trans_roughness,
        &k("trans_roughness"),
        woven_core::bysdf::params::MIN_ROUGHNESS,
        1.0,
        a.trans_roughness,
    );
    a.body_reflection = cx.vec3(
        &d.body_reflection,
        &k("body_reflection"),
        0.0,
        1.0,
        a.body_reflection,
    );
    a.body_transmission = cx.vec3(
        &d.body_transmission,
        &k("body_transmission"),
        0.0,
        1.0,
        a.body_transmission,
    );
    a.m_r = cx.range(&d.m_r, &k("m_r"), 0.0, 1.0, a.m_r);
    a.beta = cx.range(&d.beta, &k("beta"), 0.0, 1.0, a.beta);
    a.sigma_spec_r = cx.range(
        &d.sigma_spec_r,
        &k("sigma_spec_r"),
        0.0,
        1e4,
        a.sigma_spec_r,
    );
    a.sigma_body_r = cx.range(
        &d.sigma_body_r,
        &k("sigma_body_r"),
        0.0,
        1e4,
        a.sigma_body_r,
    );
    a.ao_floor_ply = cx.range(
        &d.ao_floor_ply,
        &k("ao_floor_ply"),
        0.0,
        1.0,
        a.ao_floor_ply,
    );
    a.ao_floor_fibre = cx.range(
        &d.ao_floor_fibre,
        &k("ao_floor_fibre"),
        0.0,
        1.0,
        a.ao_floor_fibre,
    );
    let fp = &mut f.fibre;
    if let Some(n) = &d.plies {
        if !(1..=16).contains(n.get_ref()) {
            cx.err(n, &k("plies"), format!("{} is outside 1..=16", n.get_ref()));
        } else {
            fp.plies = Generator::Ring {
                count: *n.get_ref(),
                radius: None,
                jitter: 0.0,
                seed: 1,
            };
        }
    }
    if let Some(n) = &d.fibres {
        if !(1..=255).contains(n.get_ref()) {
            cx.err(
                n,
                &k("fibres"),
                format!("{} is outside 1..=255", n.get_ref()),
            );
        } else {
            fp.fibres = Generator::Ring {
                count: *n.get_ref(),
                radius: None,
                jitter: 0.0,
                seed: 2,
            };
        }
    }
    fp.ply_twist_r = cx.range(
        &d.ply_twist_r,
        &k("ply_twist_r"),
        -20.0,
        20.0,
        fp.ply_twist_r,
    );
    fp.fibre_twist_r = cx.range(
        &d.fibre_twist_r,
        &k("fibre_twist_r"),
        -20.0,
        20.0,
        fp.fibre_twist_r,
    );
    if d.ao_model.is_some() {
        fp.ao = match cx.choice(
            &d.ao_model,
            &k("ao_model"),
            &["geometric", "code"],
            "geometric",
        ) {
            "code" => AoModel::Code,
            _ => AoModel::Geometric,
        };
    }
    if d.texture_precision.is_some() {
        let options = ["quantised", "f32"];
        fp.precision = match cx.choice(
            &d.texture_precision,
            &k("texture_precision"),
            &options,
            "quantised",
        ) {
            "f32" => TexturePrecision::F32,
            _ => TexturePrecision::default(),
        };
    }
    f
}

/// Woven material keys → `WovenParams` (A's type) plus the pattern's weavability report.
fn woven_material(
    cx: &mut Cx<'_>,
    m: &Spanned<MaterialDesc>,
    d: &WovenDesc,
    key: &str,
) -> Option<(WovenParams, String)> {
    let k = |s: &str| format!("{key}.{s}");
    let (tu, tv) = match &d.repeat {
        None => (1.0, 1.0),
        Some(r) => {
            let [u, v] = *r.get_ref();
            if u.is_finite() && v.is_finite() && u > 0.0 && v > 0.0 && u <= 1e6 && v <= 1e6 {
                (u, v)
            } else {
                cx.err(
                    r,
                    &k("repeat"),
                    format!("{:?}: both must be in (0, 1e6]", r.get_ref()),
                );
                (1.0, 1.0)
            }
        }
    };
    let mut params = match &d.preset {
        None => WovenParams::new(WeavePattern::plain(), tu, tv),
        Some(p) => {
            let preset = match p.get_ref().as_str() {
                "cotton_plain" => Some(Preset::CottonPlain),
                "silk_satin" => Some(Preset::SilkSatin),
                "polyester_twill" => Some(Preset::PolyesterTwill),
                "denim_twill" => Some(Preset::DenimTwill),
                other => {
                    cx.err_help(
                        p,
                        &k("preset"),
                        format!("unknown woven preset `{other}`"),
                        suggest(other, &WOVEN_PRESETS),
                    );
                    None
                }
            };
            WovenParams::preset(preset.unwrap_or(Preset::CottonPlain), tu, tv)
        }
    };
    let mut wif_warp = None;
    let mut wif_weft = None;
    match &d.pattern {
        Some(ps) => {
            let lp = pattern(cx, ps, &k("pattern"))?;
            wif_warp = wif_tints(&lp.warp_colours);
            wif_weft = wif_tints(&lp.weft_colours);
            params.weave.pattern = lp.pattern;
        }
        None if d.preset.is_none() => {
            cx.err_help(
                m,
                key,
                "a woven material needs a `pattern` or a `preset`",
                "e.g. pattern = { name = \"twill2/2\" }",
            );
            return None;
        }
        None => {}
    }
    let w = &mut params.weave;
    w.radius_warp = cx.range(&d.radius_warp, &k("radius_warp"), 0.01, 1.0, w.radius_warp);
    w.radius_weft = cx.range(&d.radius_weft, &k("radius_weft"), 0.01, 1.0, w.radius_weft);
    w.h0 = cx.range(&d.h0, &k("h0"), -1.0, 1.0, w.h0);
    w.shadow_eps = cx.range(&d.shadow_eps, &k("shadow_eps"), 0.0, 1.0, w.shadow_eps);
    // `None`: the mode's own default (5 for `bracketed_newton`, 4 otherwise).
    let iters = match &d.parallax_iters {
        Some(n) if !(1..=64).contains(n.get_ref()) => {
            cx.err(
                n,
                &k("parallax_iters"),
                format!("{} is outside 1..=64", n.get_ref()),
            );
            None
        }
        Some(n) => Some(*n.get_ref()),
        None => None,
    };
    w.parallax = match cx.choice(
        &d.parallax,
        &k("parallax"),
        &[
            "bracketed_newton",
            "bracketed",
            "fixed_point",
            "paper_two_step",
            "paper_two_step_a",
            "off",
        ],
        "bracketed_newton",
    ) {
        "off" => ParallaxMode::Off,
        "fixed_point" => ParallaxMode::FixedPoint {
            n: iters.unwrap_or(4),
        },
        "paper_two_step" => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        "paper_two_step_a" => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        "bracketed" => ParallaxMode::Bracketed {
            iters: iters.unwrap_or(4),
            midpoint: true,
        },
        _ => ParallaxMode::BracketedNewton {
            iters: iters.unwrap_or(5),
            midpoint: true,
        },
    };
    w.yarn_top = match cx.choice(
        &d.yarn_top,
        &k("yarn_top"),
        &["envelope1", "centreline", "corrected", "exact"],
        "envelope1",
    ) {
        "centreline" => YarnTop::Centreline,
        "corrected" => YarnTop::Corrected,
        "exact" => YarnTop::Exact,
        _ => YarnTop::Envelope1,
    };
    if let Some(b) = &d.shadowing {
        params.shadowing = *b.get_ref();
    }
    if let Some(b) = &d.double_layer {
        params.double_layer = *b.get_ref();
    }
    if let Some(b) = &d.fibre_detail {
        params.fibre_detail = *b.get_ref();
    }
    params.combine = match cx.choice(
        &d.combine,
        &k("combine"),
        &["normalized", "additive"],
        "normalized",
    ) {
        "additive" => CombineMode::Additive,
        _ => CombineMode::Normalized,
    };
    // WIF colours apply unless the family's `colour` is given (which then wins).
    let own =
        |f: &Option<Spanned<FamilyDesc>>| f.as_ref().is_some_and(|f| f.get_ref().colour.is_some());
    let (wif_warp, wif_weft) = (
        wif_warp.filter(|_| !own(&d.warp)),
        wif_weft.filter(|_| !own(&d.weft)),
    );
    let (warp_c, warp_t) = wif_warp.map_or((None, Vec::new()), |(c, t)| (Some(c), t));
    let (weft_c, weft_t) = wif_weft.map_or((None, Vec::new()), |(c, t)| (Some(c), t));
    params.warp = family(cx, d.warp.as_ref(), params.warp, &k("warp"), warp_c);
    params.weft = family(cx, d.weft.as_ref(), params.weft, &k("weft"), weft_c);
    params.warp_tints = warp_t;
    params.weft_tints = weft_t;
    let report = weaves::report(&params.weave.pattern, &params.weave.pattern.weavability());
    Some((params, report))
}

/// Woven presets accepted by `preset`.
pub const WOVEN_PRESETS: [&str; 4] = [
    "cotton_plain",
    "silk_satin",
    "polyester_twill",
    "denim_twill",
];
