//! Every ```toml block of docs/scene-format.md parses and converts without a problem, and every
//! key the scene format accepts is documented there.

mod common;

use common::repo;
use woven_cli::convert::{Overrides, convert};
use woven_cli::diag::SourceFile;
use woven_cli::scene_file::{
    DensityDesc, PatternDesc, RenderDesc, keys, kind_keys, kinds, parse_scene_text,
};

fn doc() -> String {
    std::fs::read_to_string(repo("docs/scene-format.md")).unwrap()
}

fn toml_blocks(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut cur: Option<(usize, String)> = None;
    for (n, line) in text.lines().enumerate() {
        match (&mut cur, line.trim_start()) {
            (None, l) if l.starts_with("```toml") => cur = Some((n + 1, String::new())),
            (Some(_), l) if l.starts_with("```") => out.push(cur.take().unwrap()),
            (Some((_, s)), _) => {
                s.push_str(line);
                s.push('\n');
            }
            _ => {}
        }
    }
    out
}

#[test]
fn every_toml_example_parses_and_converts() {
    let blocks = toml_blocks(&doc());
    assert!(blocks.len() >= 8, "only {} toml blocks", blocks.len());
    // Paths in the examples are relative to assets/scenes.
    let path = repo("assets/scenes/doc-example.toml");
    for (line, text) in blocks {
        let src = SourceFile::new(&path, text);
        let desc = parse_scene_text(&src).unwrap_or_else(|e| panic!("docs line {line}: {e}"));
        if let Err(e) = convert(&src, &desc, &Overrides::default()) {
            panic!("docs line {line}: {e}");
        }
    }
}

/// Every key of every Desc type is in a table of the reference: the keys of `[render]`, of each
/// kind of the sections with kinds, and of the nested tables (`pattern`, `warp`, `weft`), all
/// read from the types themselves.
#[test]
fn every_key_is_documented() {
    let d = doc();
    let mut all: Vec<&str> = keys::<RenderDesc>().to_vec();
    for section in ["camera", "environment", "shape", "light", "material"] {
        assert!(!kinds(section).is_empty(), "{section} has no kinds");
        for k in kinds(section) {
            assert!(
                d.contains(&format!("`{k}`")),
                "kind `{k}` of {section} is not documented"
            );
            all.extend(kind_keys(section, k).unwrap());
        }
    }
    all.extend(keys::<PatternDesc>());
    all.extend(keys::<DensityDesc>());
    all.extend(keys::<woven_core::FamilyOverrides>());
    for k in all {
        assert!(
            d.contains(&format!("| `{k}`")) || d.contains(&format!(", `{k}`")),
            "key `{k}` is not in a table of docs/scene-format.md"
        );
    }
}
