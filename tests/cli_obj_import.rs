//! OBJ import as garment exports need it: several objects and groups, `usemtl` names mapped to
//! scene materials by a shape's `materials` table (an unmapped name or an unused entry is a
//! located error), faces without `usemtl` taking `material`, and a woven material on a part
//! without UVs refused with the part's name. Each test writes its own small OBJ.

mod common;

use common::{temp_dir, woven};
use woven_cli::convert::{Overrides, load};

/// A hem object without `usemtl` (which holds until the next `usemtl`, so it comes first), a
/// shirt (front with UVs in `Cotton`, buttons without UVs in `Buttons`); a pentagon and a quad.
const GARMENT: &str = "\
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nv 2 0 0\nv 2 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 1.5\n\
o hem\nf 1/1 2/2 3/3\n\
o shirt\ng front\nusemtl Cotton\nf 1/1 2/2 3/3 5/5 4/4\n\
g buttons\nusemtl Buttons\nf 2 6 7 3\n";

fn scene(table: &str, material: &str) -> String {
    format!(
        "[camera]\nposition = [0, -3, 2]\n\n[[light]]\nkind = 'point'\nposition = [0, -2, 3]\n\n\
         [material.cotton]\nkind = 'woven'\npattern = {{ name = 'plain' }}\n\n\
         [material.plastic]\nkind = 'diffuse'\n\n[material.grey]\nkind = 'diffuse'\n\n\
         [[shape]]\nkind = 'obj'\npath = 'garment.obj'\n{material}{table}"
    )
}

fn write(test: &str, text: &str) -> std::path::PathBuf {
    let d = temp_dir("obj_import", test);
    std::fs::write(d.join("garment.obj"), GARMENT).unwrap();
    let p = d.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn usemtl_names_bind_scene_materials_part_by_part() {
    let p = write(
        "mapped",
        &scene(
            "materials = { Cotton = 'cotton', Buttons = 'plastic' }\n",
            "material = 'grey'\n",
        ),
    );
    let loaded = load(&p, &Overrides::default()).unwrap_or_else(|d| panic!("{d}"));
    // Three parts: the front (a pentagon: 3 triangles), the buttons (a quad: 2), the hem (1).
    assert_eq!(loaded.scene.triangle_count(), 6);
    assert_eq!(loaded.woven.len(), 1);
}

#[test]
fn an_unmapped_usemtl_is_a_located_error() {
    let p = write(
        "unmapped",
        &scene("materials = { Cotton = 'cotton' }\n", "material = 'grey'\n"),
    );
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("scene.toml:22:13: `shape[0].materials`")
            && err.contains("the OBJ material `Buttons`")
            && err.contains("object `shirt`, group `buttons`"),
        "{err}"
    );
    // An entry the file does not use is a typo.
    let p = write(
        "typo",
        &scene(
            "materials = { Cotton = 'cotton', Buttons = 'plastic', Buttns = 'grey' }\n",
            "material = 'grey'\n",
        ),
    );
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`shape[0].materials.Buttns`") && err.contains("Buttons, Cotton"),
        "{err}"
    );
}

#[test]
fn faces_without_usemtl_need_the_default_material() {
    let p = write(
        "nodefault",
        &scene(
            "materials = { Cotton = 'cotton', Buttons = 'plastic' }\n",
            "",
        ),
    );
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("object `hem` of garment.obj has no `usemtl`") && err.contains("material"),
        "{err}"
    );
}

#[test]
fn a_woven_material_on_a_part_without_uvs_names_the_part() {
    // Without a table every part takes `material`: the buttons have no UVs.
    let p = write("nouv", &scene("", "material = 'cotton'\n"));
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`shape[0].path`")
            && err.contains("object `shirt`, group `buttons`, usemtl `Buttons` of garment.obj has no texture coordinates"),
        "{err}"
    );
    // Mapping the buttons to a non-woven material makes the scene valid.
    let p = write(
        "nouv_ok",
        &scene(
            "materials = { Cotton = 'cotton', Buttons = 'plastic' }\n",
            "material = 'cotton'\n",
        ),
    );
    let (code, _, err) = woven(&["validate", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}
