//! The per-family fibre texture keys `ao_model` and `texture_precision` reach `FibreParams`,
//! and a bad value is refused with its key, line and column.

mod common;

use std::path::PathBuf;

use common::{first_woven_params as load, temp_dir};
use woven_core::AoModel;
use woven_core::TexturePrecision;

/// A scene with one woven material whose warp family has the keys `family`.
fn scene(name: &str, family: &str) -> PathBuf {
    let d = temp_dir("fibre", name);
    let text = format!(
        "[camera]\nposition = [0.0, -1.0, 1.0]\nlook_at = [0.0, 0.0, 0.0]\n\
         [material.cloth]\nkind = \"woven\"\npattern = {{ name = \"twill2/1\" }}\n\
         [material.cloth.warp]\n{family}\n\
         [[shape]]\nkind = \"rectangle\"\nsize = [1.0, 1.0]\nmaterial = \"cloth\"\n"
    );
    let p = d.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn defaults_are_the_geometric_ao_and_quantised_textures() {
    let p = load(&scene("defaults", "")).unwrap();
    for f in [&p.warp.fibre, &p.weft.fibre] {
        assert_eq!(f.ao, AoModel::Geometric);
        assert_eq!(f.precision, TexturePrecision::default());
    }
}

#[test]
fn the_keys_set_one_family_only() {
    let p = load(&scene(
        "set",
        "ao_model = \"code\"\ntexture_precision = \"f32\"",
    ))
    .unwrap();
    assert_eq!(p.warp.fibre.ao, AoModel::Code);
    assert_eq!(p.warp.fibre.precision, TexturePrecision::F32);
    assert_eq!(p.weft.fibre.ao, AoModel::Geometric);
    assert_eq!(p.weft.fibre.precision, TexturePrecision::default());
    // The material builds with them.
    woven_core::WovenMaterial::new(p).unwrap();
}

#[test]
fn bad_values_name_the_key_and_suggest() {
    let err = load(&scene("bad", "ao_model = \"kode\"")).unwrap_err();
    assert!(err.contains("material.cloth.warp.ao_model"), "{err}");
    assert!(err.contains("`code`"), "{err}");
    assert!(
        err.contains("scene.toml:8:12:"),
        "line 8, column 12 expected in: {err}"
    );
    let err = load(&scene("bad2", "texture_precision = \"half\"")).unwrap_err();
    assert!(
        err.contains("material.cloth.warp.texture_precision"),
        "{err}"
    );
}
