//! The TOML scene file as written: plain `*Desc` types (`deny_unknown_fields`) whose values keep
//! their `toml::Spanned` byte spans, so that every later error points into the file.
//!
//! Parsing is per section: the document is first read into toml's spanned tree, then each
//! section (`[render]`, `[camera]`, `[environment]`, every `[material.<name>]`, every `[[shape]]`
//! and `[[light]]`) is deserialised on its own, so `woven validate` reports a problem in every
//! section, not just the first. A section's `kind` (`kind = "sphere"`) picks the Desc types its
//! table is read into; the keys a kind accepts are those types' field names ([`kind_keys`], read
//! from serde by [`keys`]), and a key of another kind is refused as not applying. The key
//! reference is `docs/scene-format.md`.
//!
//! This file holds the whole file ([`SceneDesc`], [`parse_scene_text`], [`read_scene`]) and the
//! key tables; `section.rs` reads one section; every section's Desc types have a file named
//! after the section, as its converter has below `convert/`.

pub mod camera;
pub mod environment;
mod keys;
pub mod light;
pub mod material;
pub mod pattern;
pub mod render;
mod section;
pub mod shape;
pub mod woven;

use std::path::Path;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::diag::{Diagnostic, Diagnostics, SourceFile, suggest};

pub use camera::CameraDesc;
pub use environment::EnvironmentDesc;
pub use keys::keys;
pub use light::LightDesc;
pub use material::MaterialDesc;
pub use pattern::PatternDesc;
pub use render::RenderDesc;
pub use section::{KeySpans, Kinds, NoKeys, RemovedKey, Section};
pub use shape::ShapeDesc;
pub use woven::{DensityDesc, WovenDesc};

use section::{KindTable, declare_kinds, descs, read_plain, read_section};

/// A value the user may leave out, with its span when given.
pub type Opt<T> = Option<Spanned<T>>;

/// A whole scene file as written.
#[derive(Clone, Debug, Default)]
pub struct SceneDesc {
    /// `units`: the length unit of the scene's numbers (`m` when left out).
    pub units: Opt<String>,
    /// `[render]` (all keys optional).
    pub render: RenderDesc,
    /// `[camera]`: the camera a render uses unless `--camera` names another.
    pub camera: Option<Spanned<CameraDesc>>,
    /// `[camera.<name>]`: further cameras of the same scene (a close-up, say), by name.
    pub cameras: Vec<(Spanned<String>, Spanned<CameraDesc>)>,
    /// `[environment]`.
    pub environment: Option<Spanned<EnvironmentDesc>>,
    /// `[material.<name>]`, in file order.
    pub materials: Vec<(Spanned<String>, Spanned<MaterialDesc>)>,
    /// `[[shape]]` that parsed, in file order, each with its index in the file's array (the
    /// `i` of the key `shape[i]`).
    pub shapes: Vec<(usize, Spanned<ShapeDesc>)>,
    /// `[[light]]` that parsed, in file order, each with its index in the file's array.
    pub lights: Vec<(usize, Spanned<LightDesc>)>,
    /// Names of `[material.<name>]` sections that failed to parse (their errors are reported;
    /// shapes using them are not reported again).
    pub failed_materials: Vec<String>,
}

/// Top-level keys.
pub const SECTIONS: &[&str] = &[
    "units",
    "render",
    "camera",
    "environment",
    "material",
    "shape",
    "light",
];

/// Every section with kinds.
const KINDED: [KindTable; 5] = [
    CameraDesc::TABLE,
    EnvironmentDesc::TABLE,
    ShapeDesc::TABLE,
    LightDesc::TABLE,
    MaterialDesc::TABLE,
];

/// The kinds of a section (none for `render` or an unknown section), in the order the
/// reference lists them.
pub fn kinds(section: &str) -> &'static [&'static str] {
    KINDED
        .iter()
        .find(|t| t.section == section)
        .map_or(&[], |t| t.kinds)
}

/// The keys a kind of a section accepts besides `kind`, from its Desc types; `None` for an
/// unknown section or kind.
pub fn kind_keys(section: &str, kind: &str) -> Option<Vec<&'static str>> {
    (KINDED.iter().find(|t| t.section == section)?.keys)(kind)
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
            "units" => match v.get_ref().as_str() {
                Some(u) => desc.units = Some(Spanned::new(v.span(), u.to_string())),
                None => diags.push(src.at(
                    v.span(),
                    "units",
                    "`units` must be a string (`m`, `cm`, `mm`, `in`)",
                )),
            },
            "render" => {
                if let Some(r) =
                    read_plain::<RenderDesc>(src, v, "render", render::REMOVED_KEYS, &mut diags)
                {
                    desc.render = r.into_inner();
                }
            }
            "camera" => {
                // Sub-tables are named cameras; the other keys are the default camera.
                let (own, named) = split_named(v);
                desc.camera = read_section(src, &own, "camera", &mut diags);
                for (n, cv) in named {
                    let prefix = format!("camera.{}", n.get_ref());
                    if let Some(c) = read_section(src, &cv, &prefix, &mut diags) {
                        desc.cameras.push((n, c));
                    }
                }
            }
            "environment" => desc.environment = read_section(src, v, "environment", &mut diags),
            "material" => match v.get_ref().as_table() {
                Some(t) => {
                    for (mk, mv) in t.iter() {
                        let prefix = format!("material.{}", mk.get_ref());
                        match read_section(src, mv, &prefix, &mut diags) {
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
                            if let Some(s) = read_section(src, item, &prefix, &mut diags) {
                                desc.shapes.push((i, s));
                            }
                        } else if let Some(l) = read_section(src, item, &prefix, &mut diags) {
                            desc.lights.push((i, l));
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

/// A value of the file with its key.
type NamedValue<'i> = (Spanned<String>, Spanned<DeValue<'i>>);

/// `[camera]`'s table without its sub-tables, and the sub-tables (the named cameras) by name.
/// A value that is not a table is returned as it is (reading it reports the problem).
fn split_named<'i>(v: &Spanned<DeValue<'i>>) -> (Spanned<DeValue<'i>>, Vec<NamedValue<'i>>) {
    let Some(t) = v.get_ref().as_table() else {
        return (v.clone(), Vec::new());
    };
    let mut own = DeTable::new();
    let mut named = Vec::new();
    for (k, x) in t.iter() {
        if x.get_ref().as_table().is_some() {
            named.push((Spanned::new(k.span(), k.get_ref().to_string()), x.clone()));
        } else {
            own.insert(k.clone(), x.clone());
        }
    }
    (Spanned::new(v.span(), DeValue::Table(own)), named)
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
        let material::MaterialKind::Woven(w, _) = &d.materials[0].1.get_ref().kind else {
            panic!("not woven: {:?}", d.materials[0].1);
        };
        let name = w.pattern.as_ref().unwrap().get_ref().name.as_ref().unwrap();
        assert_eq!(name.get_ref(), "twill2/2");
        assert_eq!(&text[name.span()], "'twill2/2'");
        let shape = d.shapes[0].1.get_ref();
        assert!(matches!(shape.kind, shape::ShapeKind::Rectangle(_)));
        assert_eq!(shape.common.material.as_ref().unwrap().get_ref(), "cloth");
    }

    /// Within a kind, every key belongs to one Desc type (the common part or one of the
    /// kind's), and none is called `kind`.
    #[test]
    fn the_parts_of_every_kind_hold_disjoint_keys() {
        for t in KINDED {
            let section = t.section;
            assert_eq!(kinds(section), t.kinds);
            for kind in t.kinds {
                let keys = (t.keys)(kind).unwrap();
                for (i, k) in keys.iter().enumerate() {
                    assert!(!keys[..i].contains(k), "{section} {kind}: `{k}` twice");
                    assert_ne!(*k, "kind", "{section} {kind}");
                }
            }
            assert_eq!((t.keys)("no such kind"), None);
        }
        assert!(kinds("render").is_empty());
        assert!(keys::<RenderDesc>().contains(&"spp"));
    }

    #[test]
    fn a_key_of_another_kind_does_not_apply_and_an_unknown_one_is_refused() {
        let d = parse(
            "[camera]
kind = 'orthographic'
fov = 30
",
        )
        .unwrap_err();
        assert_eq!((d.0[0].key.as_str(), d.0[0].line), ("camera.fov", 3));
        assert!(
            d.0[0]
                .message
                .contains("does not apply to a camera of kind `orthographic`")
        );
        let help = d.0[0].help.as_deref().unwrap();
        assert!(
            help.contains("`height`") && help.contains("`position`"),
            "{help}"
        );
        let d = parse(
            "[camera]
kind = 'orthographic'
hieght = 3
foo = 1
",
        )
        .unwrap_err();
        let got: Vec<(&str, Option<&str>)> =
            d.0.iter()
                .map(|d| (d.key.as_str(), d.help.as_deref()))
                .collect();
        assert_eq!(got[0], ("camera.hieght", Some("did you mean `height`?")));
        assert_eq!(
            got[1],
            (
                "camera.foo",
                Some("valid keys: `height`, `position`, `look_at`, `up`, `kind`")
            )
        );
    }

    #[test]
    fn a_removed_key_is_refused_by_name_and_the_rest_is_read() {
        let src = SourceFile::new(
            "s.toml",
            "[render]
engine = 'scalar'
spp = 3
",
        );
        let (desc, d) = parse_scene_partial(&src);
        assert_eq!(d.0.len(), 1, "{d}");
        assert_eq!((d.0[0].key.as_str(), d.0[0].column), ("render.engine", 10));
        assert!(d.0[0].message.contains("no longer a scene key"), "{d}");
        assert_eq!(*desc.render.spp.unwrap().get_ref(), 3);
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

    /// A shape or light that fails to parse does not renumber the ones after it.
    #[test]
    fn shapes_and_lights_keep_their_index_in_the_file() {
        let src = SourceFile::new(
            "s.toml",
            "[[shape]]\nkind = 'spere'\n[[shape]]\nkind = 'sphere'\n\
             [[light]]\n[[light]]\nkind = 'point'\n",
        );
        let (desc, d) = parse_scene_partial(&src);
        assert_eq!(d.len(), 2, "{d}");
        assert_eq!(desc.shapes.iter().map(|s| s.0).collect::<Vec<_>>(), [1]);
        assert_eq!(desc.lights.iter().map(|l| l.0).collect::<Vec<_>>(), [1]);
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
