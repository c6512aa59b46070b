//! `[material.<name>]` of kind `woven`: the preset, the pattern with its tiling and the WIF
//! thread colours give the `WovenParams` the material starts from; the model parameters given
//! (woven-core's `WovenOverrides`) override them (`woven_params.rs`); woven-core then builds and validates the material.

use glam::Vec3;
use toml::Spanned;
use woven_core::{
    FamilyOverrides, FamilyParams, Preset, WovenMaterial, WovenOverrides, WovenParams,
};
use woven_core::{WeavePattern, YarnFamily};
use woven_render::Material;

use super::density::YarnSpacing;
use super::pattern::pattern;
use super::units::unit_length;
use super::{Cx, WovenEntry, woven_params};
use crate::diag::suggest;
use crate::scene_file::{MaterialDesc, WovenDesc};
use crate::weaves;

/// The renderer material of a woven `[material.<name>]` and its entry for reports.
pub(super) fn woven(
    cx: &mut Cx<'_>,
    name: &Spanned<String>,
    m: &Spanned<MaterialDesc>,
    d: &WovenDesc,
    model: &WovenOverrides,
    key: &str,
    metres: f32,
) -> Option<(Material, WovenEntry)> {
    let spacing = yarn_spacing(cx, m, d, key, metres);
    let (params, report) = params(cx, m, d, model, key)?;
    match WovenMaterial::new(params.clone()) {
        Ok(built) => {
            let warnings = colour_warnings(&built, key);
            let built = std::sync::Arc::new(built);
            Some((
                woven_to_render_material(built.clone(), &params),
                WovenEntry {
                    name: name.get_ref().clone(),
                    params,
                    material: built,
                    report,
                    spacing,
                    fits: Vec::new(),
                    warnings,
                },
            ))
        }
        Err(e) => {
            cx.err(m, key, format!("invalid woven material: {e}"));
            None
        }
    }
}

/// A warning for each family whose colour lay outside the reflectance its parameters can
/// reach and was brought into that range (keeping its hue).
fn colour_warnings(m: &WovenMaterial, key: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (fam, name) in [(YarnFamily::Warp, "warp"), (YarnFamily::Weft, "weft")] {
        if let Some(f) = m.colour_fit(fam).filter(|f| f.clamped) {
            out.push(format!(
                "{key}.{name}.colour = {} is outside the reachable reflectance {} .. {} of this \
                 material (see `woven validate`); rendering {} instead (same hue). A brighter \
                 colour needs more body reflection: a lower `beta`, a higher `m_r` or higher \
                 AO floors",
                rgb(f.target),
                rgb(f.range[0]),
                rgb(f.range[1]),
                rgb(f.reached)
            ));
        }
    }
    out
}

/// `[r, g, b]` with four decimals.
pub(crate) fn rgb(c: Vec3) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", c.x, c.y, c.z)
}

/// The colour (a reflectance at normal view, woven-core's `FamilyParams::colour`) a family of
/// a woven material without a preset gets when it is given neither `colour` nor raw body
/// albedos: a brick-red warp and an oatmeal weft, inside the reachable range of the model's
/// default lobe parameters on any pattern (`woven validate` prints it).
pub const DEFAULT_WARP_COLOUR: [f32; 3] = [0.12, 0.035, 0.025];
/// The weft's default colour (see [`DEFAULT_WARP_COLOUR`]).
pub const DEFAULT_WEFT_COLOUR: [f32; 3] = [0.12, 0.105, 0.08];

/// **The integration point**: the one place where a woven material is handed to the renderer.
pub fn woven_to_render_material(
    material: std::sync::Arc<WovenMaterial>,
    _params: &WovenParams,
) -> Material {
    Material::Woven(material)
}

/// The yarn spacing in metres of `density` or `spacing` (`None` when neither is given, or on an
/// error, reported). With either, the material tiles once per UV unit and each shape's UVs are
/// scaled to the spacing (`density.rs`).
fn yarn_spacing(
    cx: &mut Cx<'_>,
    m: &Spanned<MaterialDesc>,
    d: &WovenDesc,
    key: &str,
    metres: f32,
) -> Option<YarnSpacing> {
    let k = |s: &str| format!("{key}.{s}");
    if d.density.is_some() && d.spacing.is_some() {
        cx.err(m, key, "give `density` or `spacing`, not both");
        return None;
    }
    if let (Some(r), true) = (&d.repeat, d.density.is_some() || d.spacing.is_some()) {
        cx.err_help(
            r,
            &k("repeat"),
            "`repeat` and a physical yarn density exclude each other",
            "the density fixes the tiles per UV unit of every shape; remove `repeat`",
        );
        return None;
    }
    let positive = |x: f32| x.is_finite() && x > 0.0;
    let spacing = if let Some(dd) = &d.density {
        let dens = dd.get_ref();
        let per = match &dens.per {
            None => 0.01,
            Some(p) => match unit_length(p.get_ref()) {
                Some(l) => l,
                None => {
                    cx.err_help(
                        p,
                        &k("density.per"),
                        format!("unknown length `{}`", p.get_ref()),
                        "one of `mm`, `cm`, `m`, `in`",
                    );
                    return None;
                }
            },
        };
        let count = |cx: &mut Cx<'_>, v: &crate::scene_file::Opt<f32>, name: &str| match v {
            Some(n) if positive(*n.get_ref()) && *n.get_ref() <= 1e6 => Some(*n.get_ref()),
            Some(n) => {
                cx.err(
                    n,
                    &k(&format!("density.{name}")),
                    format!("{} is outside (0, 1e6]", n.get_ref()),
                );
                None
            }
            None => {
                cx.err(dd, &k("density"), format!("`density` needs `{name}`"));
                None
            }
        };
        let (ends, picks) = (
            count(cx, &dens.ends, "ends"),
            count(cx, &dens.picks, "picks"),
        );
        YarnSpacing {
            warp: per / ends?,
            weft: per / picks?,
        }
    } else if let Some(sp) = &d.spacing {
        let [w, f] = *sp.get_ref();
        if !(positive(w) && positive(f)) {
            cx.err(
                sp,
                &k("spacing"),
                format!("{:?}: both must be positive", sp.get_ref()),
            );
            return None;
        }
        YarnSpacing {
            warp: w * metres,
            weft: f * metres,
        }
    } else {
        return None;
    };
    let ratio = spacing.warp.max(spacing.weft) / spacing.warp.min(spacing.weft);
    if ratio > MAX_REPEAT_ASPECT {
        cx.err(
            m,
            key,
            format!(
                "the warp and weft spacings differ {ratio:.0} times; at most {MAX_REPEAT_ASPECT}"
            ),
        );
        return None;
    }
    Some(spacing)
}

/// Largest ratio of the two `repeat` values. The parallax search cost grows with the cell's
/// stretch: on the default scene a ratio of 100 costs about twice a square cell, 500 seven
/// times, 50000 sixty times.
pub const MAX_REPEAT_ASPECT: f32 = 100.0;

/// The material's `WovenParams` and its pattern's weavability report.
fn params(
    cx: &mut Cx<'_>,
    m: &Spanned<MaterialDesc>,
    d: &WovenDesc,
    model: &WovenOverrides,
    key: &str,
) -> Option<(WovenParams, String)> {
    let k = |s: &str| format!("{key}.{s}");
    let (tu, tv) = match &d.repeat {
        None => (1.0, 1.0),
        Some(r) => {
            let [u, v] = *r.get_ref();
            let in_range =
                u.is_finite() && v.is_finite() && u > 0.0 && v > 0.0 && u <= 1e6 && v <= 1e6;
            if in_range && u.max(v) / u.min(v) > MAX_REPEAT_ASPECT {
                cx.err(
                    r,
                    &k("repeat"),
                    format!(
                        "{:?}: the larger repeat is {:.0} times the smaller; at most \
                         {MAX_REPEAT_ASPECT} (cells stretched further make parallax many times \
                         slower)",
                        r.get_ref(),
                        u.max(v) / u.min(v)
                    ),
                );
                (1.0, 1.0)
            } else if in_range {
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
        None => {
            let mut p = WovenParams::new(WeavePattern::plain(), tu, tv);
            p.warp.colour = Some(Vec3::from_array(DEFAULT_WARP_COLOUR));
            p.weft.colour = Some(Vec3::from_array(DEFAULT_WEFT_COLOUR));
            p
        }
        Some(p) if p.get_ref() == "paper" => WovenParams::preset(Preset::Paper, tu, tv),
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
    match &d.pattern {
        Some(ps) => {
            let lp = pattern(cx, ps, &k("pattern"))?;
            params.weave.pattern = lp.pattern;
            let p = &mut params;
            wif_colours(
                &mut p.warp,
                &mut p.warp_tints,
                &lp.warp_colours,
                &model.warp,
            );
            wif_colours(
                &mut p.weft,
                &mut p.weft_tints,
                &lp.weft_colours,
                &model.weft,
            );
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
    woven_params::apply(cx, m, model, &mut params, key);
    let report = weaves::report(&params.weave.pattern, &params.weave.pattern.weavability());
    Some((params, report))
}

/// WIF thread colours (if the pattern has them) become the family colour and per-yarn tints,
/// unless the family gives its own `colour`, which then wins.
fn wif_colours(
    family: &mut FamilyParams,
    tints: &mut Vec<Vec3>,
    colours: &[[f32; 3]],
    desc: &FamilyOverrides,
) {
    if desc.colour.is_some() {
        return;
    }
    if let Some((colour, t)) = wif_tints(colours) {
        family.appearance.body_reflection = colour;
        family.appearance.body_transmission = colour;
        family.colour = None;
        *tints = t;
    }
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

/// Woven presets accepted by `preset`.
pub const WOVEN_PRESETS: [&str; 5] = [
    "paper",
    "cotton_plain",
    "silk_satin",
    "polyester_twill",
    "denim_twill",
];
