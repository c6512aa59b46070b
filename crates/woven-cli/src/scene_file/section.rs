//! One section of the scene file: its kind, the keys that apply to it, deserialisation with
//! spans, and errors that name the key.

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

use crate::diag::{Diagnostic, Diagnostics, SourceFile, nearest, quote_list, suggest};

/// Keys each kind accepts (besides `kind`), for the "does not apply" check.
pub fn kind_keys(section: &str, kind: &str) -> Option<&'static [&'static str]> {
    const XF: [&str; 5] = ["material", "translate", "rotate", "scale", "planar_uv"];
    macro_rules! with_xf {
        ($($k:literal),*) => {{
            const K: &[&str] = &[$($k,)* XF[0], XF[1], XF[2], XF[3], XF[4]];
            K
        }};
    }
    Some(match (section, kind) {
        ("camera", "perspective") => &["position", "look_at", "up", "fov"],
        ("camera", "thin_lens") => &[
            "position",
            "look_at",
            "up",
            "fov",
            "aperture_radius",
            "focus_distance",
        ],
        ("camera", "orthographic") => &["position", "look_at", "up", "height"],
        ("environment", "constant") => &["radiance"],
        ("environment", "map") => &["path", "scale", "rotation", "up"],
        ("environment", "sky") => &[
            "zenith",
            "horizon",
            "ground",
            "sun_direction",
            "sun_radiance",
            "sun_size",
            "resolution",
            "scale",
            "rotation",
            "up",
        ],
        ("shape", "obj") => with_xf!("path"),
        ("shape", "rectangle") => with_xf!("size", "segments"),
        ("shape", "cuboid") => with_xf!("size"),
        ("shape", "sphere") => with_xf!("radius", "segments"),
        ("shape", "cylinder") => with_xf!("radius", "height", "segments"),
        ("shape", "disk") => with_xf!("radius", "segments"),
        ("light", "point") => &["position", "intensity"],
        ("light", "spot") => &[
            "position",
            "intensity",
            "direction",
            "target",
            "cone_angle",
            "falloff_start",
        ],
        ("light", "directional") => &["direction", "irradiance", "angular_radius"],
        ("material", "diffuse") => &["albedo"],
        ("material", "conductor") => &["metal", "eta", "k", "roughness"],
        ("material", "dielectric") => &["ior", "roughness"],
        ("material", "thin_dielectric") => &["ior"],
        ("material", "emission") => &["radiance", "two_sided"],
        ("material", "null") => &[],
        ("material", "woven") => &[
            "preset",
            "pattern",
            "repeat",
            "radius_warp",
            "radius_weft",
            "h0",
            "parallax",
            "parallax_iters",
            "yarn_top",
            "shadowing",
            "double_layer",
            "fibre_detail",
            "combine",
            "shadow_eps",
            "warp",
            "weft",
        ],
        _ => return None,
    })
}

/// The kinds of a section, for suggestions.
pub fn kinds(section: &str) -> &'static [&'static str] {
    match section {
        "camera" => &["perspective", "thin_lens", "orthographic"],
        "environment" => &["constant", "map", "sky"],
        "shape" => &["obj", "rectangle", "cuboid", "sphere", "cylinder", "disk"],
        "light" => &["point", "spot", "directional"],
        "material" => &[
            "diffuse",
            "conductor",
            "dielectric",
            "thin_dielectric",
            "emission",
            "null",
            "woven",
        ],
        _ => &[],
    }
}

/// The default kind of a section when `kind` is left out.
fn default_kind(section: &str) -> Option<&'static str> {
    match section {
        "camera" => Some("perspective"),
        "material" => Some("diffuse"),
        _ => None,
    }
}

/// Dotted path of the innermost key whose key or value contains byte `pos`.
fn key_at(table: &DeTable<'_>, pos: usize, prefix: &str) -> Option<String> {
    for (k, v) in table.iter() {
        let name = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        let ks = k.span();
        let vs = v.span();
        if ks.contains(&pos) {
            return Some(name);
        }
        if vs.contains(&pos) || vs.start == pos {
            if let Some(t) = v.get_ref().as_table()
                && let Some(inner) = key_at(t, pos, &name)
            {
                return Some(inner);
            }
            return Some(name);
        }
    }
    None
}

/// Turn a toml/serde error inside one section into a diagnostic with key path and suggestion.
fn section_error(
    src: &SourceFile,
    e: &toml::de::Error,
    table: Option<&DeTable<'_>>,
    prefix: &str,
    fallback: Range<usize>,
) -> Diagnostic {
    let span = e.span().unwrap_or(fallback);
    let key = table
        .and_then(|t| key_at(t, span.start, prefix))
        .unwrap_or_else(|| prefix.to_string());
    let msg = e.message();
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let (field, rest) = rest.split_once('`').unwrap_or((rest, ""));
        let candidates: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
        let mut d = src.at(span, key, format!("unknown key `{field}`"));
        d.help = Some(suggest(field, &candidates));
        return d;
    }
    src.at(span, key, msg.replace("invalid type: ", "wrong type: "))
}

/// Deserialise one section value (with its spans) into `T`, checking the kind's keys.
pub(super) fn section<T: for<'de> Deserialize<'de>>(
    src: &SourceFile,
    value: &Spanned<DeValue<'_>>,
    section_name: &str,
    prefix: &str,
    diags: &mut Diagnostics,
) -> Option<Spanned<T>> {
    let Some(table) = value.get_ref().as_table() else {
        diags.push(src.at(
            value.span(),
            prefix,
            format!(
                "`{prefix}` must be a table, found {}",
                value.get_ref().type_str()
            ),
        ));
        return None;
    };
    let mut ok = true;
    // The kind and the keys that apply to it.
    if !kinds(section_name).is_empty() {
        let kind = match table.get("kind") {
            Some(k) => match k.get_ref().as_str() {
                Some(s) => Some((s.to_string(), k.span())),
                None => {
                    diags.push(src.at(
                        k.span(),
                        format!("{prefix}.kind"),
                        "`kind` must be a string",
                    ));
                    ok = false;
                    None
                }
            },
            None => match default_kind(section_name) {
                Some(d) => Some((d.to_string(), value.span())),
                None => {
                    diags.push(
                        src.at(value.span(), prefix, format!("`{prefix}` has no `kind`"))
                            .with_help(format!("one of {}", quote_list(kinds(section_name)))),
                    );
                    ok = false;
                    None
                }
            },
        };
        if let Some((kind, kspan)) = kind {
            match kind_keys(section_name, &kind) {
                None => {
                    let known = kinds(section_name);
                    let help = match nearest(&kind, known.iter().copied()) {
                        Some(c) => format!("did you mean `{c}`?"),
                        None => format!("one of {}", quote_list(known)),
                    };
                    diags.push(
                        src.at(
                            kspan,
                            format!("{prefix}.kind"),
                            format!("unknown {section_name} kind `{kind}`"),
                        )
                        .with_help(help),
                    );
                    ok = false;
                }
                Some(allowed) => {
                    for (k, _) in table.iter() {
                        let name = k.get_ref().as_ref();
                        if name != "kind"
                            && !allowed.contains(&name)
                            && is_known_field(section_name, name)
                        {
                            diags.push(
                                src.at(
                                    k.span(),
                                    format!("{prefix}.{name}"),
                                    format!("`{name}` does not apply to a {section_name} of kind `{kind}`"),
                                )
                                .with_help(format!("keys of `{kind}`: {}", quote_list(allowed))),
                            );
                            ok = false;
                        }
                    }
                }
            }
        }
    }
    match Spanned::<T>::deserialize(ValueDeserializer::from(value.clone())) {
        Ok(v) => ok.then_some(v),
        Err(e) => {
            diags.push(section_error(src, &e, Some(table), prefix, value.span()));
            None
        }
    }
}

/// Whether `name` is a field of the section's Desc type (unknown keys are reported by serde).
fn is_known_field(section_name: &str, name: &str) -> bool {
    kinds(section_name)
        .iter()
        .filter_map(|k| kind_keys(section_name, k))
        .any(|keys| keys.contains(&name))
}
