//! The woven material inside the path tracer:
//! gaps as null events, shadow rays through gaps, energy, MIS with inter-yarn shadowing.

use glam::{Affine3A, Vec2, Vec3};
use std::sync::Arc;
use woven_core::MeshPoint;
use woven_core::Resolved;
use woven_core::WeavePattern;
use woven_core::{ParallaxMode, TwoStepReading, YarnTop};
use woven_core::{WovenMaterial, WovenParams};
use woven_render::*;

mod common;
use common::{make_white_lossless, mean_and_se, ortho_down, settings, uniform_stream};

const SIZE: f32 = 2.0;
const TILES: f32 = 8.0;

fn woven(radius: f32, edit: impl FnOnce(&mut WovenParams)) -> Arc<WovenMaterial> {
    let mut p = WovenParams::new(WeavePattern::plain(), TILES, TILES);
    p.weave.radius_warp = radius;
    p.weave.radius_weft = radius;
    edit(&mut p);
    Arc::new(WovenMaterial::new(p).expect("woven params"))
}

/// A woven quad (2 × 2 world units, UV [0,1]², normal +z) and optionally a backdrop below it.
fn cloth_scene(
    cloth: Arc<WovenMaterial>,
    backdrop: Option<Material>,
    env: Vec3,
    camera: Camera,
) -> Scene {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).unwrap());
    let m = b.add_material(Material::Woven(cloth));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    if let Some(bd) = backdrop {
        let big = b.add_mesh(Mesh::rectangle(20.0, 20.0, 1, 1).unwrap());
        let bm = b.add_material(bd);
        b.add_instance(
            big,
            bm,
            Affine3A::from_translation(Vec3::new(0.0, 0.0, -0.5)),
        );
    }
    b.set_environment(Environment::Constant(env));
    b.set_camera(camera);
    b.build().unwrap()
}

#[test]
fn gap_fraction_at_normal_incidence_matches_the_geometric_formula() {
    // Thin yarns (R = 0.35 spacing): gaps cover (1 − 2R)² = 0.09 of the cloth at normal
    // incidence (docs/model.md §3.7, paper §4.1). The film's alpha is the fraction of camera samples that hit a
    // non-null surface; nothing lies behind the cloth.
    let scene = cloth_scene(woven(0.35, |_| {}), None, Vec3::ZERO, ortho_down(1.5));
    let out = render(&scene, &settings(48, 48, 16), &RenderControl::default()).unwrap();
    let n = out.film.beauty.len() as f64;
    let gap = 1.0 - out.film.beauty.iter().map(|p| p[3] as f64).sum::<f64>() / n;
    assert!((gap - 0.09).abs() < 0.006, "gap fraction {gap}");
    // Touching yarns leave no gap.
    let scene = cloth_scene(woven(0.5, |_| {}), None, Vec3::ZERO, ortho_down(1.5));
    let out = render(&scene, &settings(32, 32, 4), &RenderControl::default()).unwrap();
    assert!(out.film.beauty.iter().all(|p| p[3] == 1.0));
}

/// The orthographic camera of height 1 at `eye` looking at the origin (up = +z) that
/// [`pixel_centre_point`] assumes.
fn ortho_at(eye: Vec3) -> Camera {
    Camera::Orthographic {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        height: 1.0,
    }
}

/// The mesh point hit by the pixel-centre ray of an orthographic camera of height 1 at `eye`
/// looking at the origin (up = +z), on the cloth quad at z = 0; and the ray's direction.
fn pixel_centre_point(eye: Vec3, w: u32, h: u32, x: u32, y: u32) -> (MeshPoint, Vec3) {
    let fwd = (Vec3::ZERO - eye).normalize();
    let right = fwd.cross(Vec3::Z).normalize();
    let up = right.cross(fwd);
    let fx = (x as f32 + 0.5) / w as f32 - 0.5;
    let fy = 0.5 - (y as f32 + 0.5) / h as f32;
    let o = eye + right * fx + up * fy;
    let hit = o + fwd * (-o.z / fwd.z);
    let uv = Vec2::new(hit.x / SIZE + 0.5, hit.y / SIZE + 0.5);
    let p = MeshPoint {
        uv,
        dpdu: Vec3::X * SIZE,
        dpdv: Vec3::Y * SIZE,
        ng: Vec3::Z,
    };
    (p, fwd)
}

#[test]
fn an_object_behind_the_cloth_shows_exactly_through_the_gaps() {
    // Black cloth (no light in front), an emitter behind it: a camera ray through the pixel
    // centre sees the emitter iff the woven mapping reports a gap for that ray.
    let cloth = woven(0.35, |p| {
        for f in [&mut p.warp, &mut p.weft] {
            f.appearance.spec_colour = Vec3::ZERO;
            f.appearance.trans_colour = Vec3::ZERO;
            f.appearance.body_reflection = Vec3::ZERO;
            f.appearance.body_transmission = Vec3::ZERO;
        }
    });
    let backdrop = Material::Emission {
        radiance: Vec3::ONE,
        two_sided: true,
    };
    // Oblique view: the gaps seen through depend on parallax.
    let eye = Vec3::new(0.0, -1.2, 2.0);
    let camera = ortho_at(eye);
    let scene = cloth_scene(cloth.clone(), Some(backdrop), Vec3::ZERO, camera);
    let (w, h) = (40, 40);
    let mut s = settings(w, h, 1);
    s.filter = Filter::Box { radius: 1e-4 };
    let out = render(&scene, &s, &RenderControl::default()).unwrap();
    // The same rays, mapped directly with woven-core.
    let (mut agree, mut gaps) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (p, fwd) = pixel_centre_point(eye, w, h, x, y);
            let is_gap = matches!(cloth.resolve(&p, -fwd), Resolved::Gap);
            let px = out.film.beauty[(y * w + x) as usize];
            let sees_backdrop = px[0] > 0.5;
            gaps += is_gap as u32;
            agree += (is_gap == sees_backdrop) as u32;
        }
    }
    let total = w * h;
    assert!(gaps > 0, "the oblique view should still see some gaps");
    // Pixel-centre rays and the direct mapping can differ only by rounding at gap edges.
    assert!(
        agree as f32 >= 0.995 * total as f32,
        "{agree}/{total} agree ({gaps} gaps)"
    );
}

#[test]
fn a_white_cloth_in_a_white_furnace_returns_at_most_one() {
    // White yarns, no absorption (σ = 0), AO floors 1, shadowing off, a flat cloth in a white
    // environment: every camera ray scatters once and escapes, so a pixel sees exactly the
    // BYSDF's directional albedo at its resolved yarn point (1 through a gap). The render must
    // be ≤ 1 and equal that albedo, estimated here independently with woven-core alone.
    let cloth = woven(0.45, |p| {
        p.shadowing = false;
        make_white_lossless(p);
        for f in [&mut p.warp, &mut p.weft] {
            f.appearance.ao_floor_ply = 1.0;
            f.appearance.ao_floor_fibre = 1.0;
        }
    });
    let eye = Vec3::new(0.0, -1.5, 2.0);
    let camera = ortho_at(eye);
    let scene = cloth_scene(cloth.clone(), None, Vec3::ONE, camera);
    let (w, h) = (24, 24);
    let mut s = settings(w, h, 256);
    s.filter = Filter::Box { radius: 1e-4 };
    s.max_depth = 32;
    s.russian_roulette_depth = 32;
    let out = render(&scene, &s, &RenderControl::default()).unwrap();
    assert_eq!(out.stats.non_finite_dropped, 0);
    let lum: Vec<f32> = out
        .film
        .beauty
        .iter()
        .map(|p| (p[0] + p[1] + p[2]) / 3.0)
        .collect();
    let (m, se) = mean_and_se(&lum);
    assert!(m <= 1.0 + 4.0 * se + 1e-3, "furnace mean {m} ± {se}");
    // The directional albedo at each pixel-centre ray, by 1024 BSDF samples per pixel.
    let mut expect = 0.0f64;
    let mut next = uniform_stream(0x9E37_79B9_7F4A_7C15);
    for y in 0..h {
        for x in 0..w {
            let (p, fwd) = pixel_centre_point(eye, w, h, x, y);
            match cloth.resolve(&p, -fwd) {
                woven_core::Resolved::Gap => expect += 1.0,
                woven_core::Resolved::Yarn(yp) => {
                    use woven_core::Bsdf;
                    let n = 1024;
                    let mut acc = 0.0f64;
                    for _ in 0..n {
                        if let Some(bs) = yp.sample(-fwd, next(), Vec2::new(next(), next())) {
                            acc += ((bs.weight.x + bs.weight.y + bs.weight.z) / 3.0) as f64;
                        }
                    }
                    expect += acc / n as f64;
                }
            }
        }
    }
    expect /= (w * h) as f64;
    eprintln!("white woven furnace: render {m:.4} ± {se:.4}, directional albedo {expect:.4}");
    assert!(
        (m - expect).abs() < 4.0 * se + 0.01,
        "render {m} ± {se} vs albedo {expect}"
    );
}

#[test]
fn mis_and_bsdf_only_agree_with_inter_yarn_shadowing_on() {
    // A sky-like environment (no delta lights): both estimators converge to the same mean
    // only if the shadow factor multiplies the light samples and the BSDF samples alike.
    let cloth = woven(0.5, |_| {});
    let eye = Vec3::new(0.0, -1.0, 1.2);
    let camera = Camera::Perspective {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 20.0,
    };
    let scene = cloth_scene(cloth, None, Vec3::new(0.8, 0.9, 1.0), camera);
    let mut s = settings(16, 16, 128);
    s.max_depth = 3;
    let mis = render(&scene, &s, &RenderControl::default()).unwrap();
    s.strategy = Strategy::BsdfOnly;
    let bsdf = render(&scene, &s, &RenderControl::default()).unwrap();
    let l = |o: &RenderOutput| -> Vec<f32> {
        o.film.beauty.iter().map(|p| p[0] + p[1] + p[2]).collect()
    };
    let (a, sa) = mean_and_se(&l(&mis));
    let (b, sb) = mean_and_se(&l(&bsdf));
    let tol = 4.0 * (sa * sa + sb * sb).sqrt() + 1e-3;
    assert!(
        (a - b).abs() < tol,
        "MIS {a} ± {sa} vs BSDF-only {b} ± {sb}"
    );
}

#[test]
fn every_parallax_mode_and_yarn_top_renders_finite_images() {
    let modes = [
        ParallaxMode::Off,
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        ParallaxMode::FixedPoint { n: 2 },
        ParallaxMode::Bracketed {
            iters: 4,
            midpoint: true,
        },
        ParallaxMode::Bracketed {
            iters: 2,
            midpoint: false,
        },
    ];
    let tops = [
        YarnTop::Centreline,
        YarnTop::Corrected,
        YarnTop::Envelope1,
        YarnTop::Exact,
    ];
    for (k, mode) in modes.iter().enumerate() {
        let top = tops[k % tops.len()];
        let cloth = woven(0.4, |p| {
            p.weave.parallax = *mode;
            p.weave.yarn_top = top;
        });
        let eye = Vec3::new(0.3, -1.0, 0.8);
        let camera = Camera::Perspective {
            look_at: LookAt {
                eye,
                target: Vec3::ZERO,
                up: Vec3::Z,
            },
            fov_y_degrees: 30.0,
        };
        let mut b = SceneBuilder::new();
        let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).unwrap());
        let m = b.add_material(Material::Woven(cloth));
        b.add_instance(quad, m, Affine3A::IDENTITY);
        b.add_light(Light::Point {
            position: Vec3::new(1.0, 1.0, 2.0),
            intensity: Vec3::splat(5.0),
        });
        b.add_light(Light::Point {
            position: Vec3::new(0.0, 0.0, -2.0),
            intensity: Vec3::splat(5.0),
        });
        b.set_environment(Environment::Constant(Vec3::splat(0.2)));
        b.set_camera(camera);
        let scene = b.build().unwrap();
        let out = render(&scene, &settings(16, 16, 4), &RenderControl::default()).unwrap();
        assert_eq!(out.stats.non_finite_dropped, 0, "{mode:?}/{top:?}");
        assert!(
            out.film
                .beauty
                .iter()
                .all(|p| p.iter().all(|c| c.is_finite()))
        );
        let mean: f32 = out.film.beauty.iter().map(|p| p[0]).sum::<f32>() / 256.0;
        assert!(mean > 0.0, "{mode:?}/{top:?} rendered black");
    }
}

#[test]
fn light_behind_the_cloth_reaches_the_camera_through_the_transmission_lobes() {
    // Touching yarns (no gaps): only the forward lobes can carry light from a light behind.
    let cloth = woven(0.5, |_| {});
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).unwrap());
    let m = b.add_material(Material::Woven(cloth));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    b.add_light(Light::Point {
        position: Vec3::new(0.0, 0.0, -1.0),
        intensity: Vec3::splat(10.0),
    });
    b.set_camera(ortho_down(1.0));
    let scene = b.build().unwrap();
    let out = render(&scene, &settings(16, 16, 8), &RenderControl::default()).unwrap();
    let mean: f32 = out
        .film
        .beauty
        .iter()
        .map(|p| p[0] + p[1] + p[2])
        .sum::<f32>()
        / 256.0;
    assert!(mean > 1e-3, "no light came through: {mean}");
    assert!(
        out.film.beauty.iter().all(|p| p[3] == 1.0),
        "touching yarns leave no gaps"
    );
}

#[test]
fn woven_debug_aovs_hold_their_invariants() {
    // Top-down orthographic view of thin yarns, one pixel-centre sample per pixel.
    let scene = cloth_scene(woven(0.35, |_| {}), None, Vec3::splat(0.5), ortho_down(1.0));
    // 61 pixels over 7.6 yarn spacings: not commensurate with the pattern.
    let (w, h) = (61, 61);
    let mut s = settings(w, h, 1);
    s.filter = Filter::Box { radius: 1e-4 };
    s.aovs = Aov::ALL.to_vec();
    let out = render(&scene, &s, &RenderControl::default()).unwrap();
    let get = |a: Aov| out.film.aov(a).expect("aov requested").data.clone();
    let (gap, fam, sv, tau, off, yn) = (
        get(Aov::GapMask),
        get(Aov::YarnFamily),
        get(Aov::LateralPhase),
        get(Aov::Attenuation),
        get(Aov::UvOffset),
        get(Aov::YarnNormal),
    );
    let n = (w * h) as usize;
    let mut gaps = 0;
    for i in 0..n {
        let alpha = out.film.beauty[i][3];
        if gap[i] == 1.0 {
            gaps += 1;
            // A gap pixel: nothing behind, so no hit and no yarn data.
            assert_eq!(alpha, 0.0);
            assert_eq!(fam[i], 0.0);
        } else {
            assert_eq!(alpha, 1.0);
            assert!(fam[i] == 1.0 || fam[i] == 2.0, "family {}", fam[i]);
            assert!(sv[i].abs() <= 1.0);
            assert!(tau[i] > 0.0 && tau[i] <= 1.0, "tau {}", tau[i]);
            // Normal incidence: parallax moves nothing (docs/model.md §10.3).
            assert!(off[2 * i].abs() < 1e-5 && off[2 * i + 1].abs() < 1e-5);
            let nrm = Vec3::new(yn[3 * i], yn[3 * i + 1], yn[3 * i + 2]);
            assert!((nrm.length() - 1.0).abs() < 1e-3 && nrm.z > 0.0, "{nrm}");
        }
    }
    let frac = gaps as f32 / n as f32;
    assert!((frac - 0.09).abs() < 0.015, "gap fraction {frac}");
}

#[test]
fn cloth_on_a_curved_mesh_traces_its_shadow_test_and_darkens_under_grazing_light() {
    // A woven cylinder (paper Fig. 17): the shadow test's second lookup is traced to the
    // curved fabric mesh. Under a low sun, inter-yarn shadows must darken the cloth.
    let render_with = |shadowing: bool| {
        let cloth = woven(0.5, |p| {
            p.shadowing = shadowing;
            p.weave.tiles_u = 24.0;
            p.weave.tiles_v = 8.0;
        });
        let mut b = SceneBuilder::new();
        let cyl = b.add_mesh(Mesh::cylinder(0.5, 1.0, 96).unwrap());
        let m = b.add_material(Material::Woven(cloth));
        b.add_instance(cyl, m, Affine3A::IDENTITY);
        b.add_light(Light::Directional {
            to_light: Vec3::new(1.0, -0.2, 0.25),
            irradiance: Vec3::splat(3.0),
            angular_radius_degrees: 0.0,
        });
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: Vec3::new(2.0, -2.0, 0.6),
                target: Vec3::ZERO,
                up: Vec3::Z,
            },
            fov_y_degrees: 35.0,
        });
        let scene = b.build().unwrap();
        render(&scene, &settings(32, 32, 8), &RenderControl::default()).unwrap()
    };
    let (on, off) = (render_with(true), render_with(false));
    assert_eq!(
        on.stats.non_finite_dropped + off.stats.non_finite_dropped,
        0
    );
    let mean = |o: &RenderOutput| {
        o.film
            .beauty
            .iter()
            .map(|p| (p[0] + p[1] + p[2]) as f64)
            .sum::<f64>()
    };
    let (a, b) = (mean(&on), mean(&off));
    assert!(b > 0.0);
    assert!(a < 0.97 * b, "shadowed {a} vs unshadowed {b}");
}
