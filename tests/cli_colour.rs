//! A woven family's `colour` at the command line: `validate` reports each family's reflectance,
//! reachable range and transmittance; a colour out of reach is rendered in the same hue inside
//! the range with a warning naming its key (render and validate); a colour given with the raw
//! albedo it would set is an error at its key.

mod common;

use common::{temp_dir, woven};

fn scene(name: &str, family_keys: &str) -> String {
    let d = temp_dir("colour", name);
    let p = d.join("scene.toml");
    let text = format!(
        "[render]\nresolution = [16, 12]\nspp = 1\n\n[camera]\nposition = [0, -2, 2]\n\n\
         [environment]\nkind = 'constant'\nradiance = [1, 1, 1]\n\n\
         [material.cloth]\nkind = 'woven'\npattern = {{ name = 'plain' }}\nrepeat = [8, 8]\n\
         {family_keys}\n\n[[shape]]\nkind = 'rectangle'\nmaterial = 'cloth'\n"
    );
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().to_string()
}

/// The three numbers of the `[a, b, c]` that follows `after` in `text`.
fn triple(text: &str, after: &str) -> [f32; 3] {
    let i = text
        .find(after)
        .unwrap_or_else(|| panic!("no `{after}` in:\n{text}"))
        + after.len();
    let rest = &text[i..];
    let (s, e) = (rest.find('[').unwrap() + 1, rest.find(']').unwrap());
    let v: Vec<f32> = rest[s..e]
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn validate_reports_each_familys_reflectance_and_range() {
    let p = scene("report", "warp = { colour = [0.1, 0.05, 0.02] }");
    let (code, out, err) = woven(&["validate", &p]);
    assert_eq!(code, 0, "{err}");
    let warp = &out[out.find("  warp: reflectance").expect(&out)..];
    // The warp meets its colour; its range brackets it.
    let r = triple(warp, "reflectance ");
    for (got, want) in r.iter().zip([0.1, 0.05, 0.02]) {
        assert!((got - want).abs() < 5e-4, "{out}");
    }
    assert!(warp.starts_with("  warp: reflectance") && warp.contains("(= colour)"));
    let (lo, hi) = (triple(warp, "reachable "), triple(warp, " .. "));
    assert!(lo[0] < 0.02 && hi[0] > 0.1 && hi[0] < 0.3, "{out}");
    // Transmission is reported separately.
    let t = triple(warp, "transmittance ");
    assert!(t[0] > 0.0 && t[0] < 1.0);
    // The weft was given nothing: the default colour.
    let weft = &out[out.find("  weft: reflectance").expect(&out)..];
    let r = triple(weft, "reflectance ");
    assert!(
        (r[0] - 0.12).abs() < 5e-4 && (r[2] - 0.08).abs() < 5e-4,
        "{out}"
    );
    assert!(!out.contains("warning"), "{out}");
}

#[test]
fn a_colour_out_of_reach_warns_at_its_key_and_keeps_its_hue() {
    let p = scene("reach", "weft = { colour = [0.78, 0.72, 0.6] }");
    let (code, out, err) = woven(&["validate", &p]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("warning: material.cloth.weft.colour = [0.7800, 0.7200, 0.6000] is outside the reachable reflectance"),
        "{out}"
    );
    let weft = &out[out.find("  weft: reflectance").expect(&out)..];
    let r = triple(weft, "reflectance ");
    // Same hue: the ratios above the specular floor are kept.
    let lo = triple(weft, "reachable ");
    let k = (r[1] - lo[1]) / (r[0] - lo[0]);
    assert!((k - (0.72 - lo[1]) / (0.78 - lo[0])).abs() < 0.01, "{out}");
    // `render` says the same on stderr.
    let out_exr = std::path::Path::new(&p).with_file_name("out.exr");
    let (code, _, err) = woven(&["render", &p, "-o", out_exr.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("material.cloth.weft.colour"), "{err}");
}

#[test]
fn a_colour_with_the_albedo_it_sets_is_an_error_at_its_key() {
    let p = scene(
        "conflict",
        "warp = { colour = [0.1, 0.1, 0.1], body_reflection = [0.5, 0.5, 0.5] }",
    );
    let (code, _, err) = woven(&["validate", &p]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scene.toml:16:19:"), "{err}");
    assert!(err.contains("`material.cloth.warp.colour`"), "{err}");
    assert!(err.contains("body_reflection"), "{err}");
}

/// `multiple_scattering` is a switch of the woven material: on, the colour solve still meets
/// the colour (the lobe is in the reflectance it inverts) and the cloth transmits more (the
/// lobe returns the double layer's loss, much of it to the far side); a value that is not a
/// bool is an error at its line and key.
#[test]
fn multiple_scattering_is_a_material_switch() {
    let keys = "warp = { colour = [0.1, 0.05, 0.02] }";
    let transmittance = |switch: &str| {
        let p = scene(
            &format!("ms-{switch}"),
            &format!("multiple_scattering = {switch}\n{keys}"),
        );
        let (code, out, err) = woven(&["validate", &p]);
        assert_eq!(code, 0, "{err}");
        let warp = &out[out.find("  warp: reflectance").expect(&out)..];
        for (got, want) in triple(warp, "reflectance ").iter().zip([0.1, 0.05, 0.02]) {
            assert!((got - want).abs() < 5e-4, "{out}");
        }
        triple(warp, "transmittance ")
    };
    let (off, on) = (transmittance("false"), transmittance("true"));
    assert!(
        on[0] > off[0] * 1.02,
        "transmittance {on:?} with, {off:?} without"
    );
    let p = scene("ms-bad", &format!("multiple_scattering = 'yes'\n{keys}"));
    let (code, _, err) = woven(&["validate", &p]);
    assert_ne!(code, 0);
    assert!(
        err.contains("scene.toml:16:") && err.contains("material.cloth.multiple_scattering"),
        "{err}"
    );
}
