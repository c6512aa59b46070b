//! Bad input: every case exits with code 2, names file, line, column and key, and never panics.

mod common;

use std::path::PathBuf;

use common::{repo, temp_dir, woven};

fn dir(name: &str) -> PathBuf {
    temp_dir("errors", name)
}

const BASE: &str = "[camera]\nposition = [0, -3, 2]\n\n[material.m]\nkind = 'diffuse'\n\n[[shape]]\nkind = 'sphere'\nmaterial = 'm'\n";

/// Write a scene and validate it; the problem must be reported with exit code 2.
fn bad(name: &str, text: &str) -> String {
    let d = dir(name);
    let p = d.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{name}: {err}");
    err
}

fn has_location(err: &str, line: usize, col: usize, key: &str) {
    assert!(
        err.contains(&format!("scene.toml:{line}:{col}: `{key}`")),
        "expected {line}:{col} `{key}` in:\n{err}"
    );
}

#[test]
fn a_good_scene_validates() {
    let d = dir("good");
    let p = d.join("scene.toml");
    std::fs::write(&p, BASE).unwrap();
    let (code, out, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("valid"));
}

#[test]
fn unknown_keys_are_refused_with_the_nearest_key() {
    let err = bad(
        "unknown",
        &format!("[render]\nresolutoin = [64, 48]\n{BASE}"),
    );
    has_location(&err, 2, 1, "render.resolutoin");
    assert!(err.contains("did you mean `resolution`?"), "{err}");
    let err = bad("unknown-section", &format!("{BASE}\n[lights]\n"));
    assert!(err.contains("did you mean `light`?"), "{err}");
    let err = bad("unknown-kind", &BASE.replace("'sphere'", "'spere'"));
    has_location(&err, 8, 8, "shape[0].kind");
    assert!(err.contains("did you mean `sphere`?"), "{err}");
}

#[test]
fn wrong_types_and_syntax_errors_point_into_the_file() {
    let err = bad("type", &format!("[render]\nspp = 'many'\n{BASE}"));
    has_location(&err, 2, 7, "render.spp");
    let err = bad("syntax", &format!("[render\nspp = 4\n{BASE}"));
    assert!(
        err.contains("scene.toml:1:") && err.contains("syntax"),
        "{err}"
    );
    let err = bad("neg", &format!("[render]\nspp = -1\n{BASE}"));
    has_location(&err, 2, 7, "render.spp");
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = format!(
        "[render]\nspq = 4\nresolution = [20000, 10]\n{BASE}[[light]]\nkind = 'point'\nintensity = [1, -1, 1]\n"
    );
    let err = bad("many", &text);
    has_location(&err, 2, 1, "render.spq");
    // The spelling error does not hide the problems of the other sections.
    assert!(err.contains("problems"), "{err}");
}

#[test]
fn absurd_sizes_are_refused_before_allocation() {
    let err = bad(
        "res",
        &format!("[render]\nresolution = [20000, 10]\n{BASE}"),
    );
    has_location(&err, 2, 14, "render.resolution");
    assert!(err.contains("16384"), "{err}");
    let err = bad("spp", &format!("[render]\nspp = 2000000\n{BASE}"));
    has_location(&err, 2, 7, "render.spp");
    assert!(err.contains("1048576"), "{err}");
    // The size is refused before the picture is read or anything is allocated.
    let picture = repo("assets/patterns/picture.png");
    let m = format!(
        "kind = 'woven'\npattern = {{ image = '{}', size = [40000, 8] }}",
        picture.display()
    );
    let err = bad("pattern-size", &BASE.replace("kind = 'diffuse'", &m));
    assert!(
        err.contains("`material.m.pattern.size`") && err.contains("32768"),
        "{err}"
    );
    let d = dir("wif-size");
    std::fs::write(
        d.join("big.wif"),
        "[WARP]\nThreads=100000\n[THREADING]\n1=1\n[LIFTPLAN]\n1=1\n",
    )
    .unwrap();
    std::fs::write(
        d.join("scene.toml"),
        BASE.replace(
            "kind = 'diffuse'",
            "kind = 'woven'\npattern = { wif = 'big.wif' }",
        ),
    )
    .unwrap();
    let (code, _, err) = woven(&["validate", d.join("scene.toml").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("big.wif:2: [WARP]") && err.contains("maximum"),
        "{err}"
    );
    let (code, _, err) = woven(&[
        "render",
        d.join("scene.toml").to_str().unwrap(),
        "--resolution",
        "99999x10",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("16384"), "{err}");
    let (code, _, _) = woven(&[
        "render",
        d.join("scene.toml").to_str().unwrap(),
        "--spp",
        "2000000",
    ]);
    assert_eq!(code, 2);
}

#[test]
fn missing_files_are_named_with_the_path_tried() {
    let text = BASE.replace("kind = 'sphere'", "kind = 'obj'\npath = 'meshes/none.obj'");
    let err = bad("missing", &text);
    let tried = dir("missing").join("meshes/none.obj");
    assert!(
        err.contains(&format!("file not found: {}", tried.display())),
        "{err}"
    );
    has_location(&err, 9, 8, "shape[0].path");
    let (code, _, err) = woven(&["validate", "/nonexistent/scene.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/scene.toml"), "{err}");
}

#[test]
fn a_shape_after_one_that_fails_is_named_by_its_own_index() {
    let text = format!(
        "{BASE}[[shape]]\nkind = 'spere'\n[[shape]]\nkind = 'sphere'\nmaterial = 'm'\nradius = -1\n"
    );
    let err = bad("index", &text);
    has_location(&err, 11, 8, "shape[1].kind");
    has_location(&err, 15, 10, "shape[2].radius");
}

#[test]
fn unknown_material_names_suggest_the_nearest() {
    let err = bad("mat", &BASE.replace("material = 'm'", "material = 'n'"));
    has_location(&err, 9, 12, "shape[0].material");
    assert!(err.contains("no material named `n`"), "{err}");
}

#[test]
fn woven_material_on_a_mesh_without_uvs_is_refused_unless_planar_uvs_are_asked_for() {
    let d = dir("uv");
    std::fs::write(d.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene = "[camera]\nposition = [0, -3, 2]\n\n[material.cloth]\nkind = 'woven'\npattern = { name = 'plain' }\n\n\
                 [[shape]]\nkind = 'obj'\npath = 'tri.obj'\nmaterial = 'cloth'\n";
    std::fs::write(d.join("scene.toml"), scene).unwrap();
    let (code, _, err) = woven(&["validate", d.join("scene.toml").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("texture coordinates") && err.contains("planar_uv"),
        "{err}"
    );
    assert!(err.contains("scene.toml:10:8: `shape[0].path`"), "{err}");
    std::fs::write(d.join("scene.toml"), format!("{scene}planar_uv = 'xy'\n")).unwrap();
    let (code, _, err) = woven(&["validate", d.join("scene.toml").to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_woven_parameters_name_their_key() {
    // A value out of its range is reported at its own key, inside the nested family table.
    let m =
        "kind = 'woven'\npattern = { name = 'twill2/2' }\nwarp = { spec_roughness = [0.01, 0.3] }";
    let err = bad("woven", &BASE.replace("kind = 'diffuse'", m));
    has_location(&err, 7, 27, "material.m.warp.spec_roughness");
    assert!(err.contains("0.01 is outside [0.05, 1]"), "{err}");
    // A misspelt name is refused at its value, with the nearest name.
    let m = "kind = 'woven'\npattern = { name = 'twill2/2' }\nparallax = 'bracket'";
    let err = bad("woven", &BASE.replace("kind = 'diffuse'", m));
    has_location(&err, 7, 12, "material.m.parallax");
    assert!(err.contains("unknown value `bracket`"), "{err}");
    assert!(err.contains("did you mean `bracketed`?"), "{err}");
    let err = bad(
        "pattern",
        &BASE.replace(
            "kind = 'diffuse'",
            "kind = 'woven'\npattern = { name = 'satin6' }",
        ),
    );
    has_location(&err, 6, 20, "material.m.pattern.name");
    let err = bad(
        "rows",
        &BASE.replace(
            "kind = 'diffuse'",
            "kind = 'woven'\npattern = { rows = ['10', '012'] }",
        ),
    );
    assert!(err.contains("material.m.pattern.rows"), "{err}");
}

#[test]
fn bad_command_lines_exit_with_2() {
    assert_eq!(woven(&["render"]).0, 2);
    assert_eq!(woven(&["frobnicate"]).0, 2);
    let png = dir("cmd").join("x.png");
    assert_eq!(
        woven(&["pattern", "houndstooth", "-o", png.to_str().unwrap()]).0,
        2
    );
    let (code, out, _) = woven(&["render", "--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("Example"), "{out}");
}

#[test]
fn the_removed_engine_key_is_refused_by_name() {
    let err = bad("engine", &format!("[render]\nengine = 'scalar'\n{BASE}"));
    has_location(&err, 2, 10, "render.engine");
    assert!(err.contains("one path tracer"), "{err}");
    let (code, _, err) = woven(&["render", "scene.toml", "--engine", "scalar"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--engine"), "{err}");
}
