//! Scene units, physical yarn density and scale: a cloth written in centimetres renders as the
//! same cloth written in metres; the same scene a thousand times smaller renders the same image
//! (the ray offsets are relative to the geometry, not to the scene's extent); `density` gives
//! the specified yarns per centimetre on any UV layout and any transform; the pattern stays
//! continuous across triangles that share UVs and jumps at a UV seam; a stretched layout is
//! reported by `woven validate`.

mod common;

use std::path::Path;

use common::{temp_dir, woven};
use glam::Vec3;
use woven_cli::convert::{Loaded, Overrides, load};
use woven_render::{RenderControl, render};

/// A small cloth over a floor, lit by a sun and a sky (lighting without a length scale), with
/// every length multiplied by `k` and the scene's `units`; the yarn density given as
/// `density` per centimetre (a physical density, which the scene's units do not scale).
fn cloth_scene(k: f32, units: &str) -> String {
    cloth_scene_with(k, units, "density = { ends = 12, picks = 10, per = 'cm' }")
}

/// [`cloth_scene`] with the yarn density given by `density` (a line of the material).
fn cloth_scene_with(k: f32, units: &str, density: &str) -> String {
    let v = |x: f32| format!("{}", x * k);
    format!(
        "units = '{units}'\n\
         [render]\nresolution = [48, 36]\nspp = 16\nmax_depth = 6\nseed = 3\n\
         [camera]\nposition = [{}, {}, {}]\nlook_at = [{}, {}, {}]\nfov = 30\n\
         [environment]\nkind = 'sky'\nscale = 0.4\n\
         [[light]]\nkind = 'directional'\ndirection = [-0.55, 0.45, 0.35]\nirradiance = [4, 3.8, 3.4]\n\
         [material.cloth]\nkind = 'woven'\npattern = {{ name = 'twill2/2' }}\n\
         {density}\nradius_warp = 0.4\nradius_weft = 0.36\n\
         [material.floor]\nkind = 'diffuse'\nalbedo = [0.3, 0.3, 0.3]\n\
         [[shape]]\nkind = 'rectangle'\nsize = [{}, {}]\nmaterial = 'cloth'\ntranslate = [0, 0, {}]\n\
         [[shape]]\nkind = 'rectangle'\nsize = [{}, {}]\nmaterial = 'floor'\n",
        v(0.01),
        v(-0.13),
        v(0.095),
        v(0.008),
        v(-0.012),
        v(0.015),
        v(0.11),
        v(0.11),
        v(0.03),
        v(0.8),
        v(0.8),
    )
}

fn load_text(dir: &Path, name: &str, text: &str) -> Loaded {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    load(&p, &Overrides::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn beauty(l: &Loaded) -> Vec<Vec3> {
    let out = render(&l.scene, &l.settings, &RenderControl::default()).unwrap();
    out.film
        .beauty
        .iter()
        .map(|p| Vec3::from_slice(p))
        .collect()
}

/// Mean luminance-ish sum and the relative RMS difference of `b` against `a`.
fn compare(a: &[Vec3], b: &[Vec3]) -> (f64, f64, f64) {
    let mean = |v: &[Vec3]| v.iter().map(|p| p.element_sum() as f64).sum::<f64>() / v.len() as f64;
    let (ma, mb) = (mean(a), mean(b));
    let mse = a
        .iter()
        .zip(b)
        .map(|(x, y)| ((*x - *y).element_sum() as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    (ma, mb, mse.sqrt() / ma)
}

#[test]
fn a_scene_in_centimetres_is_the_same_scene_in_metres() {
    let d = temp_dir("units", "cm");
    let m = beauty(&load_text(&d, "m", &cloth_scene(1.0, "m")));
    let cm = beauty(&load_text(&d, "cm", &cloth_scene(100.0, "cm")));
    let (a, b, rel) = compare(&m, &cm);
    assert!(a > 0.01, "black image: {a}");
    // The same numbers up to the rounding of the unit conversion: the same random streams,
    // and the few paths that rounding sends elsewhere (parallax is sensitive to it) leave a
    // relative RMS difference of a few percent at 16 spp.
    assert!((a - b).abs() <= 1e-3 * a, "means {a} vs {b}");
    assert!(rel < 0.05, "relative RMS difference {rel}");
}

#[test]
fn the_same_scene_a_thousand_times_smaller_renders_the_same() {
    // `units = 'mm'` with the metre scene's numbers, the yarn spacing included (in scene
    // units): a 0.11 mm cloth 30 µm above the floor, its yarns 1 µm apart. An offset tied to
    // the scene's extent (10 µm here) would lift rays by a third of the cloth's height.
    let d = temp_dir("units", "small");
    let spacing = "spacing = [0.000833, 0.001]";
    let m = beauty(&load_text(&d, "m", &cloth_scene_with(1.0, "m", spacing)));
    let mm = beauty(&load_text(&d, "mm", &cloth_scene_with(1.0, "mm", spacing)));
    let (a, b, rel) = compare(&m, &mm);
    // An absolute offset of 10 µm darkens the small scene's mean by a quarter.
    assert!((a - b).abs() <= 1e-3 * a, "means {a} vs {b}");
    assert!(rel < 0.05, "relative RMS difference {rel}");
}

/// The tiles per UV unit of shape `i` of `l`'s first woven material.
fn repeat(l: &Loaded, i: usize) -> [f32; 2] {
    l.woven[0].fits[i].repeat
}

#[test]
fn density_gives_the_specified_yarns_per_centimetre_on_any_layout() {
    let d = temp_dir("units", "density");
    // A 20 cm x 10 cm rectangle (UVs 0..1 across it), twill 2/2 (4 x 4): 30 ends/cm along V
    // (10 cm: 300 warps = 75 tiles), 20 picks/cm along U (20 cm: 400 wefts = 100 tiles).
    let base = "units = 'cm'\n[camera]\nposition = [0, -30, 20]\n[material.c]\nkind = 'woven'\n\
                pattern = { name = 'twill2/2' }\ndensity = { ends = 30, picks = 20 }\n\
                [[shape]]\nkind = 'rectangle'\nsize = [20, 10]\nmaterial = 'c'\n";
    let l = load_text(&d, "rect", base);
    let r = repeat(&l, 0);
    assert!(
        (r[0] - 100.0).abs() < 1e-3 && (r[1] - 75.0).abs() < 1e-3,
        "{r:?}"
    );
    let sp = l.woven[0].spacing.unwrap();
    assert!((sp.warp - 1e-2 / 30.0).abs() < 1e-9 && (sp.weft - 1e-2 / 20.0).abs() < 1e-9);
    // The same cloth scaled by the shape transform and given as a spacing in inches: the same
    // yarns per centimetre, so the repeat follows the size.
    let scaled = base
        .replace("units = 'cm'", "units = 'in'")
        .replace("size = [20, 10]", "size = [20, 10]\nscale = 2")
        .replace(
            "density = { ends = 30, picks = 20 }",
            &format!(
                "spacing = [{}, {}]",
                1.0 / (30.0 * 2.54),
                1.0 / (20.0 * 2.54)
            ),
        );
    let l2 = load_text(&d, "scaled", &scaled);
    let r2 = repeat(&l2, 0);
    // 2 x 20 in = 101.6 cm of U at 20 picks/cm, 4 wefts per tile.
    let want = [
        2.0 * 20.0 * 2.54 * 20.0 / 4.0,
        2.0 * 10.0 * 2.54 * 30.0 / 4.0,
    ];
    for c in 0..2 {
        assert!(
            (r2[c] - want[c]).abs() < 1e-3 * want[c],
            "{r2:?} vs {want:?}"
        );
    }
    // One material on two shapes of different size: each gets its own repeat.
    let two = format!(
        "{base}[[shape]]\nkind = 'rectangle'\nsize = [5, 5]\nmaterial = 'c'\ntranslate = [0, 0, 5]\n"
    );
    let l3 = load_text(&d, "two", &two);
    assert_eq!(l3.woven[0].fits.len(), 2);
    assert!(
        (repeat(&l3, 1)[0] - 25.0).abs() < 1e-3,
        "{:?}",
        repeat(&l3, 1)
    );
    assert!(
        (repeat(&l3, 1)[1] - 37.5).abs() < 1e-3,
        "{:?}",
        repeat(&l3, 1)
    );
}

/// An OBJ of two quads side by side along U; `seam`: the right quad's UVs restart at 0 (a UV
/// seam) instead of continuing.
fn two_quads(seam: bool) -> String {
    let u2 = if seam { 0.0 } else { 1.0 };
    let u3 = if seam { 1.0 } else { 2.0 };
    format!(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt {u2} 0\nvt {u2} 1\nvt {u3} 0\nvt {u3} 1\n\
         f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 2/5 5/7 6/8\nf 2/5 6/8 3/6\n"
    )
}

#[test]
fn the_pattern_is_continuous_where_the_uvs_are_and_jumps_at_a_seam() {
    let d = temp_dir("units", "seam");
    for seam in [false, true] {
        std::fs::write(d.join("quads.obj"), two_quads(seam)).unwrap();
        let text = "[camera]\nposition = [1, -0.5, 3]\nlook_at = [1, 0.5, 0]\n\
                    [material.c]\nkind = 'woven'\npattern = { name = 'plain' }\n\
                    spacing = [0.1, 0.125]\n\
                    [[shape]]\nkind = 'obj'\npath = 'quads.obj'\nmaterial = 'c'\n";
        let l = load_text(&d, "seam", text);
        let mat = woven_core::WovenMaterial::new(l.woven[0].params.clone()).unwrap();
        // The scaled UVs just left and right of the shared edge x = 1 (a ray straight down).
        let uv_at = |x: f32, y: f32| {
            let h = l
                .scene
                .closest_hit(Vec3::new(x, y, 1.0), Vec3::NEG_Z)
                .expect("the ray hits the quads");
            h.uv
        };
        let (a, b) = (uv_at(0.999, 0.52), uv_at(1.001, 0.52));
        let yarn = |uv: glam::Vec2| {
            let p = woven_core::MeshPoint::flat(uv, 1.0, 1.0);
            match mat.resolve(&p, Vec3::Z) {
                woven_core::Resolved::Yarn(y) => Some((y.family(), y.yarn_id())),
                woven_core::Resolved::Gap => None,
            }
        };
        if seam {
            // The right quad restarts at U = 0: the pattern jumps by the layout's offset.
            assert!((a.x - b.x).abs() > 1.0, "{a} {b}");
        } else {
            assert!((a.x - b.x).abs() < 0.05, "{a} {b}");
            assert_eq!(
                yarn(a),
                yarn(b),
                "the same yarn on both sides of the shared edge"
            );
        }
    }
}

#[test]
fn validate_reports_the_fit_and_the_stretch_of_a_layout() {
    let d = temp_dir("units", "stretch");
    // A quad whose UVs squeeze U on one half: the yarn count varies over it.
    std::fs::write(
        d.join("stretched.obj"),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n\
         vt 0 0\nvt 0.25 0\nvt 1 0\nvt 0 1\nvt 0.25 1\nvt 1 1\n\
         f 1/1 2/2 5/5\nf 1/1 5/5 4/4\nf 2/2 3/3 6/6\nf 2/2 6/6 5/5\n",
    )
    .unwrap();
    let text = "[camera]\nposition = [1, -0.5, 3]\nlook_at = [1, 0.5, 0]\n\
                [material.c]\nkind = 'woven'\npattern = { name = 'plain' }\n\
                density = { ends = 20, picks = 20, per = 'm' }\n\
                [[shape]]\nkind = 'obj'\npath = 'stretched.obj'\nmaterial = 'c'\n";
    std::fs::write(d.join("s.toml"), text).unwrap();
    let (code, out, err) = woven(&["validate", d.join("s.toml").to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("yarn spacing: warp 50.0000 mm"), "{out}");
    assert!(out.contains("the UV layout is stretched"), "{out}");
    // |dP/dU| is 4 on the left half and 4/3 on the right; mean 8/3: 1.50x and 0.50x.
    assert!(
        out.contains("weft spacing 0.50x to 1.50x the specified"),
        "{out}"
    );
}

#[test]
fn bad_units_and_densities_name_their_key() {
    let d = temp_dir("units", "bad");
    let base = "[camera]\nposition = [0, -3, 2]\n[material.c]\nkind = 'woven'\n\
                pattern = { name = 'plain' }\nKEYS\n[[shape]]\nkind = 'rectangle'\nmaterial = 'c'\n";
    for (keys, want) in [
        (
            "density = { ends = 0, picks = 20 }",
            "`material.c.density.ends`",
        ),
        ("density = { ends = 10 }", "`density` needs `picks`"),
        (
            "density = { ends = 10, picks = 10, per = 'foot' }",
            "unknown length `foot`",
        ),
        ("spacing = [0.1, -1]", "`material.c.spacing`"),
        (
            "repeat = [4, 4]\nspacing = [0.1, 0.1]",
            "exclude each other",
        ),
        (
            "density = { ends = 10, picks = 10 }\nspacing = [0.1, 0.1]",
            "not both",
        ),
    ] {
        std::fs::write(d.join("s.toml"), base.replace("KEYS", keys)).unwrap();
        let (code, _, err) = woven(&["validate", d.join("s.toml").to_str().unwrap()]);
        assert_eq!(code, 2, "{keys}: {err}");
        assert!(err.contains(want), "{keys}: expected {want} in {err}");
    }
    std::fs::write(
        d.join("s.toml"),
        format!("units = 'furlong'\n{}", base.replace("KEYS", "")),
    )
    .unwrap();
    let (code, _, err) = woven(&["validate", d.join("s.toml").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown length unit `furlong`"), "{err}");
}
