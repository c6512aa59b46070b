//! The TOML scene file as written: plain `*Desc` types (`deny_unknown_fields`) whose values keep
//! their `toml::Spanned` byte spans, so that every later error points into the file.
//!
//! Parsing is per section: the document is first read into toml's spanned tree, then each
//! section (`[render]`, `[camera]`, `[environment]`, every `[material.<name>]`, every `[[shape]]`
//! and `[[light]]`) is deserialised on its own, so `woven validate` reports a problem in every
//! section, not just the first. Kinds (`kind = "sphere"`) pick which keys apply; a key that does
//! not apply to the kind is an error too. The key reference is `docs/scene-format.md`.

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

use crate::diag::{Diagnostic, Diagnostics, SourceFile, nearest, quote_list, suggest};

/// A value the user may leave out, with its span when given.
pub type Opt<T> = Option<Spanned<T>>;

/// A number or a 3-vector (`scale = 2` or `scale = [1, 2, 1]`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ScalarOrVec3 {
    /// Uniform.
    Scalar(f32),
    /// Per axis.
    Vec3([f32; 3]),
}

impl ScalarOrVec3 {
    /// As a 3-vector.
    pub fn vec3(self) -> [f32; 3] {
        match self {
            Self::Scalar(s) => [s; 3],
            Self::Vec3(v) => v,
        }
    }
}

/// `[render]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderDesc {
    /// `[width, height]` pixels.
    pub resolution: Opt<[u32; 2]>,
    /// Samples per pixel.
    pub spp: Opt<u32>,
    /// Time budget in seconds.
    pub time: Opt<f64>,
    /// Maximum bounces.
    pub max_depth: Opt<u32>,
    /// Seed.
    pub seed: Opt<u64>,
    /// `box`, `tent`, `gaussian`.
    pub filter: Opt<String>,
    /// Filter radius (box, tent) or sigma (gaussian), pixels.
    pub filter_radius: Opt<f32>,
    /// Threads (0 = all cores).
    pub threads: Opt<u32>,
    /// AOV names.
    pub aov: Opt<Vec<String>>,
    /// PNG exposure in stops.
    pub exposure: Opt<f32>,
    /// PNG tone curve: `filmic`, `srgb`.
    pub tonemap: Opt<String>,
    /// Default EXR output path (relative to the scene file).
    pub output: Opt<String>,
    /// Removed key (woven has one path tracer): read only to refuse it with a clear error.
    pub engine: Opt<String>,
}

/// `[camera]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// `perspective`, `thin_lens`, `orthographic`.
    pub kind: Opt<String>,
    /// Eye position.
    pub position: Opt<[f32; 3]>,
    /// Point looked at.
    pub look_at: Opt<[f32; 3]>,
    /// Up direction.
    pub up: Opt<[f32; 3]>,
    /// Vertical field of view, degrees.
    pub fov: Opt<f32>,
    /// Lens radius (thin lens).
    pub aperture_radius: Opt<f32>,
    /// Focus distance (thin lens).
    pub focus_distance: Opt<f32>,
    /// View height (orthographic).
    pub height: Opt<f32>,
}

/// `[environment]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDesc {
    /// `constant`, `map`, `sky`.
    pub kind: Opt<String>,
    /// Constant radiance.
    pub radiance: Opt<[f32; 3]>,
    /// Map file (`.hdr`, `.exr`).
    pub path: Opt<String>,
    /// Map multiplier.
    pub scale: Opt<f32>,
    /// Rotation about the up axis, degrees.
    pub rotation: Opt<f32>,
    /// World up axis the map's zenith is put on.
    pub up: Opt<[f32; 3]>,
    /// Sky: zenith radiance.
    pub zenith: Opt<[f32; 3]>,
    /// Sky: horizon radiance.
    pub horizon: Opt<[f32; 3]>,
    /// Sky: ground radiance.
    pub ground: Opt<[f32; 3]>,
    /// Sky: direction towards the sun.
    pub sun_direction: Opt<[f32; 3]>,
    /// Sky: sun radiance.
    pub sun_radiance: Opt<[f32; 3]>,
    /// Sky: sun angular radius, degrees.
    pub sun_size: Opt<f32>,
    /// Sky: map width in texels (height = width / 2).
    pub resolution: Opt<u32>,
}

/// `[[shape]]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeDesc {
    /// `obj`, `rectangle`, `cuboid`, `sphere`, `cylinder`, `disk`.
    pub kind: Opt<String>,
    /// Material name.
    pub material: Opt<String>,
    /// OBJ path.
    pub path: Opt<String>,
    /// Rectangle `[w, h]` or cuboid `[x, y, z]`.
    pub size: Opt<Vec<f32>>,
    /// Sphere, cylinder, disk radius.
    pub radius: Opt<f32>,
    /// Cylinder height.
    pub height: Opt<f32>,
    /// Tessellation: one number or `[u, v]`.
    pub segments: Opt<Vec<u32>>,
    /// Translation.
    pub translate: Opt<[f32; 3]>,
    /// Rotation, degrees about x, then y, then z.
    pub rotate: Opt<[f32; 3]>,
    /// Scale.
    pub scale: Opt<ScalarOrVec3>,
    /// Replace the mesh's UVs by a planar projection (`xy`, `xz`, `yz`) scaled to `[0, 1]`.
    pub planar_uv: Opt<String>,
}

/// `[[light]]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// `point`, `spot`, `directional`.
    pub kind: Opt<String>,
    /// Position (point, spot).
    pub position: Opt<[f32; 3]>,
    /// Intensity W/sr (point, spot).
    pub intensity: Opt<[f32; 3]>,
    /// Spot axis or direction towards a directional light.
    pub direction: Opt<[f32; 3]>,
    /// Spot target point (instead of `direction`).
    pub target: Opt<[f32; 3]>,
    /// Spot cone half-angle, degrees.
    pub cone_angle: Opt<f32>,
    /// Spot falloff start, degrees.
    pub falloff_start: Opt<f32>,
    /// Directional irradiance.
    pub irradiance: Opt<[f32; 3]>,
    /// Directional angular radius, degrees.
    pub angular_radius: Opt<f32>,
}

/// The pattern of a woven material (`pattern = { ... }`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatternDesc {
    /// A named weave (`twill2/2`, `satin8`, ...).
    pub name: Opt<String>,
    /// Preset generator: `plain`, `basket`, `twill`, `satin`.
    pub preset: Opt<String>,
    /// Basket size / satin harnesses.
    pub n: Opt<u32>,
    /// Twill up count.
    pub up: Opt<u32>,
    /// Twill down count.
    pub down: Opt<u32>,
    /// Twill / satin move.
    #[serde(rename = "move")]
    pub shift: Opt<u32>,
    /// `warp` or `weft` face.
    pub face: Opt<String>,
    /// Inline rows.
    pub rows: Opt<Vec<String>>,
    /// Text pattern file.
    pub file: Opt<String>,
    /// WIF file.
    pub wif: Opt<String>,
    /// Picture file.
    pub image: Opt<String>,
    /// Picture: class weaves, darkest first.
    pub fill: Opt<Vec<String>>,
    /// Picture: float cap.
    pub max_float: Opt<u32>,
    /// Picture: pattern size `[rows, cols]`.
    pub size: Opt<[u32; 2]>,
    /// Picture: row 0 becomes the last warp.
    pub upright: Opt<bool>,
    /// Swap rows and columns.
    pub transpose: Opt<bool>,
    /// Invert every cell.
    pub invert: Opt<bool>,
    /// Use the WIF colour tables for the yarn colours.
    pub wif_colours: Opt<bool>,
}

/// One yarn family of a woven material (`warp = { ... }`, `weft = { ... }`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamilyDesc {
    /// Shorthand: body reflection and transmission albedo.
    pub colour: Opt<[f32; 3]>,
    /// `η`.
    pub eta: Opt<f32>,
    /// `k_Sx`.
    pub spec_colour: Opt<[f32; 3]>,
    /// `(α_xu, α_xv)`.
    pub spec_roughness: Opt<[f32; 2]>,
    /// `k_Sy`.
    pub trans_colour: Opt<[f32; 3]>,
    /// `α_y`.
    pub trans_roughness: Opt<f32>,
    /// `ρ_x`.
    pub body_reflection: Opt<[f32; 3]>,
    /// `ρ_y`.
    pub body_transmission: Opt<[f32; 3]>,
    /// `m_r`.
    pub m_r: Opt<f32>,
    /// `β`.
    pub beta: Opt<f32>,
    /// `σ_S R`.
    pub sigma_spec_r: Opt<f32>,
    /// `σ_B R`.
    pub sigma_body_r: Opt<f32>,
    /// `thr_p`.
    pub ao_floor_ply: Opt<f32>,
    /// `thr_f`.
    pub ao_floor_fibre: Opt<f32>,
    /// Plies per yarn.
    pub plies: Opt<u32>,
    /// Fibres per ply.
    pub fibres: Opt<u32>,
    /// `k_p R`.
    pub ply_twist_r: Opt<f32>,
    /// `k_f R`.
    pub fibre_twist_r: Opt<f32>,
    /// Cross-section AO: `code` (KZP*24, default) or `geometric`.
    pub ao_model: Opt<String>,
    /// Fibre texture storage: `quantised` (default) or `f32`.
    pub texture_precision: Opt<String>,
}

/// `[material.<name>]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// `diffuse`, `conductor`, `dielectric`, `thin_dielectric`, `emission`, `null`, `woven`.
    pub kind: Opt<String>,
    /// Diffuse reflectance.
    pub albedo: Opt<[f32; 3]>,
    /// Conductor: named metal.
    pub metal: Opt<String>,
    /// Conductor: IOR real part.
    pub eta: Opt<[f32; 3]>,
    /// Conductor: extinction.
    pub k: Opt<[f32; 3]>,
    /// GGX roughness (conductor, dielectric).
    pub roughness: Opt<f32>,
    /// Dielectric IOR.
    pub ior: Opt<f32>,
    /// Emitted radiance.
    pub radiance: Opt<[f32; 3]>,
    /// Emit from both faces.
    pub two_sided: Opt<bool>,
    /// Woven: start from a preset.
    pub preset: Opt<String>,
    /// Woven: the pattern.
    pub pattern: Option<Spanned<PatternDesc>>,
    /// Woven: pattern tiles per UV unit `[u, v]`.
    pub repeat: Opt<[f32; 2]>,
    /// Woven: warp radius (fraction of the spacing).
    pub radius_warp: Opt<f32>,
    /// Woven: weft radius.
    pub radius_weft: Opt<f32>,
    /// Woven: mesh height above the mid-plane (fraction).
    pub h0: Opt<f32>,
    /// Woven: `bracketed`, `fixed_point`, `paper_two_step`, `off`.
    pub parallax: Opt<String>,
    /// Woven: parallax iterations.
    pub parallax_iters: Opt<u32>,
    /// Woven: yarn-top model.
    pub yarn_top: Opt<String>,
    /// Woven: inter-yarn shadowing.
    pub shadowing: Opt<bool>,
    /// Woven: double-layer attenuation.
    pub double_layer: Opt<bool>,
    /// Woven: ply and fibre detail.
    pub fibre_detail: Opt<bool>,
    /// Woven: `normalized`, `additive`.
    pub combine: Opt<String>,
    /// Woven: shadow tolerance.
    pub shadow_eps: Opt<f32>,
    /// Woven: warp family.
    pub warp: Option<Spanned<FamilyDesc>>,
    /// Woven: weft family.
    pub weft: Option<Spanned<FamilyDesc>>,
}

/// A whole scene file as written.
#[derive(Clone, Debug, Default)]
pub struct SceneDesc {
    /// `[render]` (all keys optional).
    pub render: RenderDesc,
    /// `[camera]`.
    pub camera: Option<Spanned<CameraDesc>>,
    /// `[environment]`.
    pub environment: Option<Spanned<EnvironmentDesc>>,
    /// `[material.<name>]`, in file order.
    pub materials: Vec<(Spanned<String>, Spanned<MaterialDesc>)>,
    /// `[[shape]]`, in file order.
    pub shapes: Vec<Spanned<ShapeDesc>>,
    /// `[[light]]`, in file order.
    pub lights: Vec<Spanned<LightDesc>>,
    /// Names of `[material.<name>]` sections that failed to parse (their errors are reported;
    /// shapes using them are not reported again).
    pub failed_materials: Vec<String>,
}

/// Top-level keys.
pub const SECTIONS: &[&str] = &[
    "render",
    "camera",
    "environment",
    "material",
    "shape",
    "light",
];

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
fn section<T: for<'de> Deserialize<'de>>(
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

/// Parse a scene file. All problems found are returned together.
pub fn parse_scene_text(src: &SourceFile) -> Result<SceneDesc, Diagnostics> {
    let (desc, diags) = parse_scene_partial(src);
    diags.into_result().map(|()| desc)
}

/// Parse a scene file, keeping every section that parsed (a syntax error gives an empty
/// description) together with the problems of the others.
pub fn parse_scene_partial(src: &SourceFile) -> (SceneDesc, Diagnostics) {
    let mut diags = Diagnostics::default();
    let doc = match DeTable::parse(&src.text) {
        Ok(d) => d,
        Err(e) => {
            let span = e.span().unwrap_or(0..0);
            diags.push(src.at(
                span,
                "",
                format!("TOML syntax error: {}", e.message().trim()),
            ));
            return (SceneDesc::default(), diags);
        }
    };
    let mut desc = SceneDesc::default();
    for (k, v) in doc.get_ref().iter() {
        let name = k.get_ref().as_ref();
        match name {
            "render" => {
                if let Some(r) = section::<RenderDesc>(src, v, "render", "render", &mut diags) {
                    desc.render = r.into_inner();
                }
            }
            "camera" => desc.camera = section(src, v, "camera", "camera", &mut diags),
            "environment" => {
                desc.environment = section(src, v, "environment", "environment", &mut diags)
            }
            "material" => match v.get_ref().as_table() {
                Some(t) => {
                    for (mk, mv) in t.iter() {
                        let prefix = format!("material.{}", mk.get_ref());
                        match section(src, mv, "material", &prefix, &mut diags) {
                            Some(m) => desc
                                .materials
                                .push((Spanned::new(mk.span(), mk.get_ref().to_string()), m)),
                            None => desc.failed_materials.push(mk.get_ref().to_string()),
                        }
                    }
                }
                None => diags.push(src.at(
                    v.span(),
                    "material",
                    "`material` must be a table of named materials",
                )),
            },
            "shape" | "light" => match v.get_ref().as_array() {
                Some(a) => {
                    for (i, item) in a.iter().enumerate() {
                        let prefix = format!("{name}[{i}]");
                        if name == "shape" {
                            if let Some(s) = section(src, item, "shape", &prefix, &mut diags) {
                                desc.shapes.push(s);
                            }
                        } else if let Some(l) = section(src, item, "light", &prefix, &mut diags) {
                            desc.lights.push(l);
                        }
                    }
                }
                None => diags.push(src.at(
                    v.span(),
                    name,
                    format!("`{name}` must be an array of tables: write `[[{name}]]`"),
                )),
            },
            other => diags.push(
                src.at(k.span(), other, format!("unknown section `{other}`"))
                    .with_help(suggest(other, SECTIONS)),
            ),
        }
    }
    desc.materials.sort_by_key(|(n, _)| n.span().start);
    (desc, diags)
}

/// Read a scene file from disk and parse it as far as possible ([`parse_scene_partial`]).
pub fn read_scene(path: &Path) -> Result<(SourceFile, SceneDesc, Diagnostics), Diagnostics> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Diagnostic::file(
            path,
            "",
            format!("cannot read the scene file {}: {e}", path.display()),
        )
    })?;
    let src = SourceFile::new(path, text);
    let (desc, diags) = parse_scene_partial(&src);
    Ok((src, desc, diags))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SceneDesc, Diagnostics> {
        parse_scene_text(&SourceFile::new("s.toml", text))
    }

    #[test]
    fn sections_parse_with_spans() {
        let text = "[render]\nspp = 8\nresolution = [64, 48]\n\n[camera]\nposition = [0, -3, 1]\nlook_at = [0, 0, 0]\n\n\
                    [material.cloth]\nkind = 'woven'\npattern = { name = 'twill2/2' }\nwarp = { colour = [0.5, 0.1, 0.1] }\n\n\
                    [[shape]]\nkind = 'rectangle'\nsize = [2, 2]\nmaterial = 'cloth'\n";
        let d = parse(text).unwrap();
        let spp = d.render.spp.unwrap();
        assert_eq!(*spp.get_ref(), 8);
        assert_eq!(&text[spp.span()], "8");
        assert_eq!(d.materials[0].0.get_ref(), "cloth");
        let m = d.materials[0].1.get_ref();
        assert_eq!(
            m.pattern
                .as_ref()
                .unwrap()
                .get_ref()
                .name
                .as_ref()
                .unwrap()
                .get_ref(),
            "twill2/2"
        );
        assert_eq!(d.shapes.len(), 1);
    }

    #[test]
    fn every_section_reports_its_own_problem() {
        let text = "[render]\nspq = 8\n\n[camera]\nfov = 'wide'\n\n[[shape]]\nkind = 'sphear'\n\n[[shape]]\nkind = 'sphere'\nsize = [1, 2]\n\n[[light]]\nposition = [0, 0, 1]\n\n[materials.x]\n";
        let d = parse(text).unwrap_err();
        let got: Vec<(usize, String)> = d.0.iter().map(|d| (d.line, d.key.clone())).collect();
        assert_eq!(
            got,
            [
                (2, "render.spq".to_string()),
                (5, "camera.fov".to_string()),
                (8, "shape[0].kind".to_string()),
                (12, "shape[1].size".to_string()),
                (14, "light[0]".to_string()),
                (17, "materials".to_string()),
            ],
            "{d}"
        );
        let s = d.to_string();
        assert!(s.contains("did you mean `spp`?"), "{s}");
        assert!(s.contains("did you mean `sphere`?"), "{s}");
        assert!(s.contains("did you mean `material`?"), "{s}");
        assert!(
            s.contains("`size` does not apply to a shape of kind `sphere`"),
            "{s}"
        );
    }

    #[test]
    fn nested_keys_are_named() {
        let d = parse("[material.c]\nkind = 'woven'\nwarp = { colr = [1, 0, 0] }\n").unwrap_err();
        assert_eq!(d.0[0].key, "material.c.warp.colr");
        assert_eq!((d.0[0].line, d.0[0].column), (3, 10));
        assert!(d.0[0].help.as_deref().unwrap().contains("`colour`"));
        let d = parse("[material.c]\nkind = 'woven'\npattern = { name = 3 }\n").unwrap_err();
        assert_eq!(d.0[0].key, "material.c.pattern.name");
        let d = parse("[render]\nspp = -3\n").unwrap_err();
        assert_eq!(
            (d.0[0].key.as_str(), d.0[0].line, d.0[0].column),
            ("render.spp", 2, 7)
        );
        let d = parse("[render\nspp = 1\n").unwrap_err();
        assert_eq!(d.0[0].line, 1);
        assert!(d.0[0].message.contains("syntax"));
    }
}
