//! Every ```toml block of docs/scene-format.md parses and converts without a problem, every
//! key the scene format accepts is documented there, and every repository file the docs name
//! exists.

mod common;

use common::repo;
use std::path::PathBuf;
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

/// The markdown files at the repository root and in docs/.
fn markdown_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["", "docs"] {
        for entry in std::fs::read_dir(repo(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The inline code spans of `text` outside fenced blocks, each with the line it starts on.
fn code_spans(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            open = None;
            continue;
        }
        for c in line.chars() {
            match (&mut open, c) {
                (None, '`') => open = Some((n + 1, String::new())),
                (Some(_), '`') => out.push(open.take().unwrap()),
                (Some((_, s)), c) => s.push(c),
                (None, _) => {}
            }
        }
        if let Some((_, s)) = &mut open {
            s.push('\n');
        }
    }
    out
}

/// A code span that names a file of the repository: a path from the root (it has a `/`; a bare
/// `scene.toml` is a file the reader makes) with one of the extensions of the repository's
/// sources and data, no spaces (a command) and no wildcards, placeholders or `./`, `../`
/// components (an example of how paths are written, not a file).
fn names_a_repository_file(span: &str) -> bool {
    const EXTENSIONS: [&str; 6] = [".rs", ".py", ".toml", ".md", ".txt", ".obj"];
    EXTENSIONS.iter().any(|e| span.ends_with(e))
        && span.contains('/')
        && !span.contains(|c: char| c.is_whitespace() || "*?<>{}…".contains(c))
        && !span.split('/').any(|part| part == "." || part == "..")
}

/// Every backticked path of a source, test, script, scene or doc file in the markdown at the
/// root and in docs/ exists, read from the repository root.
#[test]
fn every_file_the_docs_name_exists() {
    let mut checked = 0;
    let mut missing = Vec::new();
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let name = file.strip_prefix(repo("")).unwrap().display().to_string();
        for (line, span) in code_spans(&text) {
            if !names_a_repository_file(&span) {
                continue;
            }
            checked += 1;
            if !repo(&span).is_file() {
                missing.push(format!("{name}:{line}: `{span}`"));
            }
        }
    }
    assert!(
        checked >= 100,
        "only {checked} file paths found in the docs"
    );
    assert!(
        missing.is_empty(),
        "files named by the docs do not exist (paths are from the repository root):\n{}",
        missing.join("\n")
    );
}
