//! A family colour means what it says: rendered under a white sky with a black backing and
//! seen straight down, each family of a cloth given `colour` reflects that colour (woven-core
//! solves the body albedo for it by a quadrature; here the path tracer measures it).

use glam::{Affine3A, Vec3};
use std::sync::Arc;
use woven_core::{Face, WeavePattern, WovenMaterial, WovenParams};
use woven_render::*;

mod common;
use common::{diffuse, mean_and_se, ortho_down, settings, uniform_stream};

/// Per family (warp, weft) and channel: the mean beauty over the pixels whose one shading
/// point lies on that family (gaps excluded), and its standard error.
fn family_means(m: Arc<WovenMaterial>) -> [[(f64, f64); 3]; 2] {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(2.0, 2.0, 1, 1).unwrap());
    let cm = b.add_material(Material::Woven(m));
    b.add_instance(quad, cm, Affine3A::IDENTITY);
    let back = b.add_mesh(Mesh::rectangle(400.0, 400.0, 1, 1).unwrap());
    let bm = b.add_material(diffuse(0.0));
    b.add_instance(
        back,
        bm,
        Affine3A::from_translation(Vec3::new(0.0, 0.0, -0.01)),
    );
    b.set_environment(Environment::Constant(Vec3::ONE));
    b.set_camera(ortho_down(1.6));
    // The black backing: a large absorbing plane close below, so the cloth is lit from the
    // front hemisphere only and light through gaps or yarns never returns.
    let scene = b.build().unwrap();
    // One shading point per pixel (a tiny box filter puts every sample at the pixel centre),
    // 8 paths each; 229 pixels across 7.3 pattern tiles is not commensurate with the weave.
    let (w, h) = (229, 229);
    let mut s = settings(w, h, 8);
    s.filter = Filter::Box { radius: 1e-4 };
    s.max_depth = 16;
    s.aovs = vec![Aov::YarnFamily, Aov::GapMask];
    let out = render(&scene, &s, &RenderControl::default()).unwrap();
    let fam = &out.film.aov(Aov::YarnFamily).unwrap().data;
    let gap = &out.film.aov(Aov::GapMask).unwrap().data;
    core::array::from_fn(|f| {
        let code = (f + 1) as f32;
        core::array::from_fn(|c| {
            let v: Vec<f32> = out
                .film
                .beauty
                .iter()
                .enumerate()
                .filter(|(i, _)| fam[*i] == code && gap[*i] == 0.0)
                .map(|(_, px)| px[c])
                .collect();
            mean_and_se(&v)
        })
    })
}

#[test]
fn each_family_reflects_the_colour_it_was_given() {
    let mut rnd = uniform_stream(0xC010);
    let patterns = [
        ("plain", WeavePattern::plain()),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        ),
        ("basket 2x2", WeavePattern::basket(2).unwrap()),
        ("satin 5", WeavePattern::satin(5, 2, Face::Warp).unwrap()),
        (
            "twill 3/1",
            WeavePattern::twill(3, 1, 1, Face::Weft).unwrap(),
        ),
    ];
    let mut worst = 0.0f64;
    for (i, (name, pattern)) in patterns.into_iter().enumerate() {
        let tiles = 16.0 / pattern.width().max(pattern.height()) as f32;
        let mut p = WovenParams::new(pattern, tiles, tiles);
        // Every other cloth with the multiple-scattering lobe: the solve includes it.
        p.multiple_scattering = i % 2 == 1;
        let r = 0.38 + 0.12 * rnd();
        p.weave.radius_warp = r;
        p.weave.radius_weft = 0.38 + 0.12 * rnd();
        for f in [&mut p.warp, &mut p.weft] {
            f.appearance.beta = 0.1 + 0.4 * rnd();
            f.appearance.m_r = 0.5 + 0.5 * rnd();
        }
        // The reachable range with these parameters, then a colour inside it.
        let range = WovenMaterial::new(p.clone()).unwrap().reflectance();
        let mut want = [Vec3::ZERO; 2];
        for (k, f) in [&mut p.warp, &mut p.weft].into_iter().enumerate() {
            let [lo, hi] = range[k].range;
            let u = Vec3::new(rnd(), rnd(), rnd());
            want[k] = lo + (hi - lo) * (0.05 + 0.9 * u);
            f.colour = Some(want[k]);
        }
        let m = WovenMaterial::new(p).unwrap();
        let got = family_means(Arc::new(m));
        for k in 0..2 {
            for c in 0..3 {
                let (mean, se) = got[k][c];
                worst = worst.max((mean - want[k][c] as f64).abs());
                // The test can see a 0.01 miss: the noise is a few thousandths.
                assert!(
                    se < 0.0035,
                    "{name} family {k} channel {c}: standard error {se}"
                );
                assert!(
                    (mean - want[k][c] as f64).abs() < 0.01,
                    "{name} family {k} channel {c}: rendered {mean:.4} ± {se:.4}, colour {:.4}",
                    want[k][c]
                );
            }
        }
    }
    println!("largest |rendered - colour| over 5 cloths x 2 families x 3 channels: {worst:.4}");
}
