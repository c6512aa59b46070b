//! The explicit-yarn reference mode inside the path tracer (docs/model.md §5.11, §10.2): tessellated tubes in the BVH, shaded with entry and
//! exit vertices; coverage, tangents, rays inside a tube, energy, MIS, and the side-by-side
//! comparison with the surface model.

use glam::{Affine3A, Vec2, Vec3};
use std::sync::Arc;
use woven_core::Bsdf;
use woven_core::WeavePattern;
use woven_core::{WovenMaterial, WovenParams};
use woven_render::*;

mod common;
use common::{make_white_lossless, mean_and_se, ortho_down, settings, uniform_stream};

const SIZE: f32 = 2.0;
const TILES: f32 = 8.0;

fn params(radius: f32, edit: impl FnOnce(&mut WovenParams)) -> WovenParams {
    let mut p = WovenParams::new(WeavePattern::plain(), TILES, TILES);
    p.weave.radius_warp = radius;
    p.weave.radius_weft = radius;
    edit(&mut p);
    p
}

fn oblique(eye: Vec3, height: f32) -> Camera {
    Camera::Orthographic {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        height,
    }
}

/// The tubes of `p` on the `SIZE × SIZE` footprint centred at the origin.
fn tube_scene(p: &WovenParams, env: Vec3, light: Option<Light>, camera: Camera) -> Scene {
    let cloth = ExplicitYarnCloth::new(p, &ClothLayout::new(SIZE, SIZE)).unwrap();
    let mut b = SceneBuilder::new();
    cloth.add_to(&mut b, Affine3A::IDENTITY);
    if let Some(l) = light {
        b.add_light(l);
    }
    b.set_environment(Environment::Constant(env));
    b.set_camera(camera);
    b.build().unwrap()
}

/// The surface model of `p` on the same footprint.
fn quad_scene(p: &WovenParams, env: Vec3, light: Option<Light>, camera: Camera) -> Scene {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).unwrap());
    let m = b.add_material(Material::Woven(Arc::new(
        WovenMaterial::new(p.clone()).unwrap(),
    )));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    if let Some(l) = light {
        b.add_light(l);
    }
    b.set_environment(Environment::Constant(env));
    b.set_camera(camera);
    b.build().unwrap()
}

fn lum(o: &RenderOutput) -> Vec<f32> {
    o.film
        .beauty
        .iter()
        .map(|p| (p[0] + p[1] + p[2]) / 3.0)
        .collect()
}

#[test]
fn coverage_at_normal_incidence_matches_the_gap_formula() {
    // As for the surface model: yarns of radius 0.35 spacing leave gaps (1 − 2R)² = 0.09 seen
    // straight down (docs/model.md §3.7, paper §4.1); 16 vertices per ring keep the projected width exactly 2R.
    let scene = tube_scene(&params(0.35, |_| {}), Vec3::ZERO, None, ortho_down(1.5));
    let out = render(&scene, &settings(48, 48, 16), &RenderControl::default()).unwrap();
    let n = out.film.beauty.len() as f64;
    let gap = 1.0 - out.film.beauty.iter().map(|p| p[3] as f64).sum::<f64>() / n;
    eprintln!("explicit tubes: gap fraction {gap:.4} (formula 0.09)");
    assert!((gap - 0.09).abs() < 0.006, "gap fraction {gap}");
    assert!(
        out.film
            .beauty
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite()))
    );
}

#[test]
fn tube_hits_carry_the_tube_direction_and_the_outward_normal() {
    let p = params(0.4, |_| {});
    let scene = tube_scene(&p, Vec3::ZERO, None, ortho_down(1.5));
    let (mut warps, mut wefts) = (0, 0);
    for k in 0..400 {
        let x = -0.9 + 1.8 * ((k % 20) as f32 + 0.37) / 20.0;
        let y = -0.9 + 1.8 * ((k / 20) as f32 + 0.61) / 20.0;
        let Some(h) = scene.closest_hit(Vec3::new(x, y, 1.0), -Vec3::Z) else {
            continue;
        };
        let t = h.dpdu.normalize();
        // Outward: seen from above, the first hit is on the upper half of a tube.
        assert!(h.geometric_normal.z > 0.0, "{h:?}");
        assert!(t.dot(h.geometric_normal).abs() < 1e-3, "{h:?}");
        // Instance 0 holds the warps (along x), instance 1 the wefts (along y): the tangent lies
        // in the yarn's vertical plane (up to the chord error of the rings), tilted by the
        // centreline slope (at most A·π/Δ ≈ 1.26 here: within 52° of its axis).
        match h.instance {
            0 => {
                warps += 1;
                assert!(t.x.abs() > 0.5 && t.y.abs() < 0.05, "warp tangent {t}");
            }
            1 => {
                wefts += 1;
                assert!(t.y.abs() > 0.5 && t.x.abs() < 0.05, "weft tangent {t}");
            }
            i => panic!("instance {i}"),
        }
    }
    assert!(warps > 100 && wefts > 100, "{warps} warps, {wefts} wefts");
}

#[test]
fn a_refracted_ray_continues_inside_its_tube_and_meets_the_wall_from_inside() {
    // The integrator's rule: offset the new origin along the geometric normal to the side of
    // the new direction. A direction refracted into a tube (wi · n_g < 0) must then travel inside
    // and end on the same tube's wall as an exit vertex, having run inside the tube all the way.
    // Thin yarns (R = 0.2 spacing, A = R): warps and wefts touch at crossings but do not
    // interpenetrate (they do for A > Δ/(π√2) ≈ 0.225 Δ, where the centreline curvature brings
    // the tubes closer off the crossing than at it), and the rings do not fold; so the inside
    // of a tube holds no other wall.
    let p = params(0.2, |_| {});
    let cloth = ExplicitYarnCloth::new(&p, &ClothLayout::new(SIZE, SIZE)).unwrap();
    let scene = tube_scene(&p, Vec3::ZERO, None, ortho_down(1.5));
    let radius = cloth.tubes.radius(woven_core::YarnFamily::Warp);
    let eps = 1e-5 * (1.0 + 2.0 * SIZE);
    let (mut inside, mut total) = (0, 0);
    for k in 0..200 {
        let x = -0.7 + 1.4 * ((k % 14) as f32 + 0.3) / 14.0;
        let y = -0.7 + 1.4 * ((k / 14) as f32 + 0.7) / 14.0;
        let d = Vec3::new(0.2, -0.1, -1.0).normalize();
        let Some(h) = scene.closest_hit(Vec3::new(x, y, 1.0) - d, d) else {
            continue;
        };
        let material = if h.instance == 0 {
            &cloth.warp
        } else {
            &cloth.weft
        };
        let SurfaceEvent::Scatter(bh) = material.at_hit(&h) else {
            panic!("a tube scatters");
        };
        let wo = bh.frame.to_local(h.wo);
        assert!(wo.z > 0.0, "an entry vertex");
        for j in 0..16 {
            let u = Vec2::new((j as f32 + 0.5) / 16.0, 0.37);
            let uc = ((j * 7) % 16) as f32 / 16.0 + 0.03;
            let Some(s) = bh.bsdf.sample(wo, uc, u) else {
                continue;
            };
            // Into the tube: the geometric side decides (a lobe's direction on the wrong
            // side of the wall is mirrored across it, `ExplicitYarnHit`).
            let wi = bh.frame.to_world(s.wi).normalize();
            if wi.dot(h.geometric_normal) >= 0.0 {
                continue;
            }
            let o = h.position - h.geometric_normal * eps;
            total += 1;
            // Near a contact point (2A = R_w + R_f) a chord of the other tube may come first.
            let Some(h2) = scene.closest_hit(o, wi) else {
                continue;
            };
            if h2.instance != h.instance {
                continue;
            }
            // The whole segment runs inside the tubes (up to the rings' chord error, 2% of R).
            let to_tube = cloth.placement.inverse();
            for f in [0.25f32, 0.5, 0.75] {
                let q = to_tube.transform_point3(o + wi * (f * h2.t));
                let sd = cloth.tubes.signed_distance(q);
                assert!(
                    sd <= 0.03 * radius,
                    "segment point {f} at {sd} outside the tubes"
                );
            }
            assert!(h2.wo.dot(h2.geometric_normal) < 0.0, "met from inside");
            let SurfaceEvent::Scatter(b2) = material.at_hit(&h2) else {
                panic!("a tube scatters");
            };
            assert!(b2.frame.to_local(h2.wo).z < 0.0, "an exit vertex");
            inside += 1;
        }
    }
    eprintln!("refracted rays: {inside}/{total} end on their own tube's wall from inside");
    assert!(
        total > 200 && inside as f32 >= 0.98 * total as f32,
        "{inside}/{total}"
    );
}

/// A plain random walk with only `closest_hit`, `Material::at_hit` and BSDF sampling (no
/// next-event estimation, no MIS, no Russian roulette), the integrator's offset rule, and a
/// constant white sky: the mean throughput of escaping paths.
fn furnace_walk(
    scene: &Scene,
    cloth: &ExplicitYarnCloth,
    rays: &[(Vec3, Vec3)],
    walks: u32,
) -> (f64, f64) {
    let eps = 1e-5 * (1.0 + 2.0 * SIZE);
    let mut next = uniform_stream(0x9E37_79B9_7F4A_7C15);
    let mut v = Vec::with_capacity(rays.len() * walks as usize);
    for &(o0, d0) in rays {
        for _ in 0..walks {
            let (mut o, mut d, mut beta) = (o0, d0, 1.0f32);
            let mut escaped = false;
            for _ in 0..=64 {
                let Some(h) = scene.closest_hit(o, d) else {
                    escaped = true;
                    break;
                };
                let m = if h.instance == 0 {
                    &cloth.warp
                } else {
                    &cloth.weft
                };
                let SurfaceEvent::Scatter(bh) = m.at_hit(&h) else {
                    panic!("a tube scatters");
                };
                let wo = bh.frame.to_local(h.wo);
                let Some(s) = bh.bsdf.sample(wo, next(), Vec2::new(next(), next())) else {
                    break;
                };
                beta *= s.weight.x;
                d = bh.frame.to_world(s.wi).normalize();
                let ng = h.geometric_normal;
                o = h.position + ng * (eps * ng.dot(d).signum());
            }
            v.push(if escaped { beta } else { 0.0 });
        }
    }
    mean_and_se(&v)
}

/// Yarns of radius `radius` with every colour 1 and no absorption (a white furnace).
fn white_lossless(radius: f32) -> WovenParams {
    params(radius, make_white_lossless)
}

#[test]
fn white_tubes_in_a_white_furnace_return_at_most_one_and_match_a_plain_walk() {
    // White yarns without absorption in a white environment: every path ends in the sky, so
    // the image is the cloth's albedo, ≤ 1. It is well below 1 here, and not by a renderer
    // fault: light is guided along the tubes by internal reflection (dozens of vertices), and
    // every rough-dielectric vertex loses its multiple scattering (α = 0.9 exit: ~35%), the
    // entry's reflection keeps only β of F (docs/model.md §5.11). So the render is also compared
    // with a plain random walk through the same tubes (no NEE, MIS or roulette): the two agree
    // only if the integrator continues rays inside tubes, blocks shadow rays there and
    // attenuates over the right segments.
    let p = white_lossless(0.45);
    let cloth = ExplicitYarnCloth::new(&p, &ClothLayout::new(SIZE, SIZE)).unwrap();
    let eye = Vec3::new(0.0, -1.5, 2.0);
    let scene = tube_scene(&p, Vec3::ONE, None, oblique(eye, 1.0));
    let (w, h) = (16, 16);
    let mut s = settings(w, h, 128);
    s.filter = Filter::Box { radius: 1e-4 };
    s.max_depth = 64;
    s.russian_roulette_depth = 64;
    let out = render(&scene, &s, &RenderControl::default()).unwrap();
    assert_eq!(out.stats.non_finite_dropped, 0);
    let (m, se) = mean_and_se(&lum(&out));
    assert!(m <= 1.0 + 4.0 * se + 1e-3, "furnace mean {m} ± {se}");
    let fwd = (Vec3::ZERO - eye).normalize();
    let right = fwd.cross(Vec3::Z).normalize();
    let up = right.cross(fwd);
    let mut rays = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let fx = (x as f32 + 0.5) / w as f32 - 0.5;
            let fy = 0.5 - (y as f32 + 0.5) / h as f32;
            rays.push((eye + right * fx + up * fy, fwd));
        }
    }
    let (mw, sw) = furnace_walk(&scene, &cloth, &rays, 128);
    eprintln!("white explicit furnace: render {m:.4} ± {se:.4}, plain walk {mw:.4} ± {sw:.4}");
    let tol = 4.0 * (se * se + sw * sw).sqrt() + 0.005;
    assert!(
        (m - mw).abs() < tol,
        "render {m} ± {se} vs walk {mw} ± {sw}"
    );
}

#[test]
fn mis_and_bsdf_only_agree_on_the_tubes() {
    // A sky-like environment: next-event estimation must not light the inside of a tube (the
    // shadow ray starts inside and meets the wall), or MIS would exceed BSDF-only sampling.
    let p = params(0.45, |_| {});
    let camera = Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -1.0, 1.2),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 20.0,
    };
    let scene = tube_scene(&p, Vec3::new(0.8, 0.9, 1.0), None, camera);
    let mut s = settings(16, 16, 128);
    s.max_depth = 6;
    let mis = render(&scene, &s, &RenderControl::default()).unwrap();
    s.strategy = Strategy::BsdfOnly;
    let bsdf = render(&scene, &s, &RenderControl::default()).unwrap();
    let (a, sa) = mean_and_se(&lum(&mis));
    let (b, sb) = mean_and_se(&lum(&bsdf));
    eprintln!("explicit tubes: MIS {a:.4} ± {sa:.4}, BSDF-only {b:.4} ± {sb:.4}");
    let tol = 4.0 * (sa * sa + sb * sb).sqrt() + 1e-3;
    assert!((a - b).abs() < tol, "MIS {a} vs BSDF-only {b} (tol {tol})");
}

#[test]
fn surface_model_and_explicit_tubes_agree_roughly_on_a_plain_close_up() {
    // The same plain cloth (default appearance, touching yarns) both ways under a point light
    // and a dim sky. The explicit reference is not the surface model's ground truth in every
    // respect (docs/model.md §10.2: ply/fibre AO, implicit vs explicit interior), so only a loose
    // sanity bound is asserted; the bias is printed for the report.
    let p = params(0.5, |_| {});
    let camera = Camera::Perspective {
        look_at: LookAt {
            eye: Vec3::new(0.0, -0.7, 0.7),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 30.0,
    };
    let light = || {
        Some(Light::Point {
            position: Vec3::new(1.2, -0.8, 1.6),
            intensity: Vec3::splat(4.0),
        })
    };
    let env = Vec3::splat(0.1);
    let quad = quad_scene(&p, env, light(), camera);
    let tubes = tube_scene(&p, env, light(), camera);
    let s = settings(48, 48, 32);
    let a = render(&quad, &s, &RenderControl::default()).unwrap();
    let b = render(&tubes, &s, &RenderControl::default()).unwrap();
    let (ma, sa) = mean_and_se(&lum(&a));
    let (mb, sb) = mean_and_se(&lum(&b));
    let sps = |o: &RenderOutput| (48 * 48 * 32) as f64 / o.stats.time.as_secs_f64();
    let mrays = |o: &RenderOutput| {
        (o.stats.rays + o.stats.shadow_rays) as f64 / o.stats.time.as_secs_f64() / 1e6
    };
    eprintln!(
        "plain close-up: surface {ma:.4} ± {sa:.4}, explicit {mb:.4} ± {sb:.4}, bias {:+.1}%; \
         surface {:.0} samples/s {:.2} Mrays/s, explicit {:.0} samples/s {:.2} Mrays/s \
         ({} tube triangles)",
        100.0 * (ma - mb) / mb,
        sps(&a),
        mrays(&a),
        sps(&b),
        mrays(&b),
        tubes.triangle_count(),
    );
    assert_eq!(a.stats.non_finite_dropped + b.stats.non_finite_dropped, 0);
    assert!(ma > 0.0 && mb > 0.0);
    let ratio = ma / mb;
    assert!((0.5..2.0).contains(&ratio), "surface / explicit = {ratio}");
}

#[test]
fn fractional_tiles_and_bad_appearances_are_errors() {
    let p = WovenParams::new(WeavePattern::plain(), 2.5, 2.0);
    assert!(matches!(
        ExplicitYarnCloth::new(&p, &ClothLayout::new(1.0, 1.0)),
        Err(ExplicitYarnError::FractionalTiles {
            name: "tiles_u",
            ..
        })
    ));
    let mut p = WovenParams::new(WeavePattern::plain(), 2.0, 2.0);
    p.weft.appearance.eta = 1.0;
    let e = ExplicitYarnCloth::new(&p, &ClothLayout::new(1.0, 1.0)).unwrap_err();
    assert!(matches!(e, ExplicitYarnError::Appearance(_)), "{e}");
    let p = WovenParams::new(WeavePattern::plain(), 2.0, 2.0);
    let mut l = ClothLayout::new(1.0, 1.0);
    l.segments_around = 2;
    assert!(matches!(
        ExplicitYarnCloth::new(&p, &l),
        Err(ExplicitYarnError::Reference(_))
    ));
}

/// Entry and exit vertices of the faithful tubes as the renderer builds them: `(label, hit)`
/// for rays from an oblique eye (entries) and, from each entry, the first refracted direction
/// traced to the tube wall it meets from inside (exits).
fn faithful_vertices(
    scene: &Scene,
    cloth: &ExplicitYarnCloth,
    count: usize,
) -> Vec<(&'static str, HitContext)> {
    let eps = 1e-5 * (1.0 + 2.0 * SIZE);
    let mut next = uniform_stream(0x51DE);
    let eye = Vec3::new(0.2, -1.3, 1.6);
    let mut out = Vec::new();
    let (mut entries, mut exits) = (0, 0);
    for _ in 0..50 * count {
        if entries >= count && exits >= count {
            break;
        }
        let target = Vec3::new(next() - 0.5, next() - 0.5, 0.0) * 1.6;
        let d = (target - eye).normalize();
        let Some(h) = scene.closest_hit(eye, d) else {
            continue;
        };
        if entries < count {
            entries += 1;
            out.push(("entry", h));
        }
        if exits >= count {
            continue;
        }
        let m = if h.instance == 0 {
            &cloth.warp
        } else {
            &cloth.weft
        };
        let SurfaceEvent::Scatter(bh) = m.at_hit(&h) else {
            panic!("a tube scatters");
        };
        let wo = bh.frame.to_local(h.wo);
        let ng = h.geometric_normal;
        let Some(s) = (0..16).find_map(|_| {
            bh.bsdf
                .sample(wo, next(), Vec2::new(next(), next()))
                .filter(|s| bh.frame.to_world(s.wi).dot(ng) < 0.0)
        }) else {
            continue;
        };
        let di = bh.frame.to_world(s.wi).normalize();
        if let Some(h2) = scene.closest_hit(h.position - ng * eps, di)
            && h2.geometric_normal.dot(di) > 0.0
        {
            exits += 1;
            out.push(("exit", h2));
        }
    }
    out
}

#[test]
fn faithful_tube_vertices_pass_the_bsdf_harness() {
    // The tubes with the surface model's ply and fibre detail: the lobes in the perturbed fibre
    // frame, the side of the interface from the geometric normal, a direction a lobe sends to
    // the wrong side of the wall mirrored across it. Sampling must still match the pdf exactly
    // (chi-square), and every vertex pass the white furnace (energy ≤ 1, ∫pdf = accepted
    // fraction, weight = eval/pdf).
    use woven_core::testing::{ChiSquareConfig, FurnaceConfig, chi_square, furnace};
    let p = white_lossless(0.45);
    assert!(p.fibre_detail);
    let cloth = ExplicitYarnCloth::new(&p, &ClothLayout::new(SIZE, SIZE)).unwrap();
    let scene = tube_scene(&p, Vec3::ZERO, None, ortho_down(1.5));
    let verts = faithful_vertices(&scene, &cloth, 6);
    let chi_tests = verts.len();
    let (mut worst_p, mut max_white) = (1.0f64, [0.0f64; 2]);
    let mut perturbed = 0;
    for (k, (label, h)) in verts.iter().enumerate() {
        let m = if h.instance == 0 {
            &cloth.warp
        } else {
            &cloth.weft
        };
        let SurfaceEvent::Scatter(bh) = m.at_hit(h) else {
            panic!("a tube scatters");
        };
        if bh.frame.n.dot(h.frame.n) < 0.9999 {
            perturbed += 1;
        }
        let wo = bh.frame.to_local(h.wo);
        let cfg = ChiSquareConfig {
            tests: chi_tests,
            seed: 300 + k as u64,
            cos_bins: 50,
            ..ChiSquareConfig::default()
        };
        let r = chi_square(&bh.bsdf, wo, &cfg);
        assert!(r.passed(), "{label} {h:?}\n{r}");
        worst_p = worst_p.min(r.p_value);
        let f = furnace(
            &bh.bsdf,
            wo,
            &FurnaceConfig {
                samples: 40_000,
                seed: 500 + k as u64,
                cos_bins: 20,
                phi_bins: 40,
            },
        );
        assert!(f.passed(), "{label} {h:?}\n{f}");
        let side = usize::from(*label == "exit");
        max_white[side] = max_white[side].max(f.mean_weight.iter().cloned().fold(0.0, f64::max));
    }
    eprintln!(
        "faithful tubes: {chi_tests} vertices ({perturbed} with a perturbed frame), smallest \
         chi-square p {worst_p:.3e}, max white albedo entry {:.4}, exit {:.4}",
        max_white[0], max_white[1]
    );
    assert!(chi_tests >= 10 && perturbed * 2 >= chi_tests);
}

/// Mean of an image (all channels) and the standard error of that mean from the noise alone:
/// two renders with different seeds, `Var(mean of their average) = mean((a − b)²) / (4 N)`.
fn mean_and_noise(a: &RenderOutput, b: &RenderOutput) -> (f64, f64) {
    let (mut sum, mut d2, mut n) = (0.0f64, 0.0f64, 0usize);
    for (p, q) in a.film.beauty.iter().zip(&b.film.beauty) {
        for c in 0..3 {
            sum += 0.5 * (p[c] + q[c]) as f64;
            d2 += ((p[c] - q[c]) as f64).powi(2);
            n += 1;
        }
    }
    (sum / n as f64, (d2 / n as f64 / (4.0 * n as f64)).sqrt())
}

/// The surface-vs-faithful mean ratio this test pins, measured with this test's own scene and
/// settings (`cargo test --release -p woven-render --test explicit_yarn pins -- --nocapture`
/// prints it); the tolerance is 4 standard errors of the noise of both renders.
const PINNED_RATIO: f64 = 0.898;

#[test]
fn surface_to_faithful_mean_ratio_is_pinned_on_a_plain_close_up() {
    // The plain close-up of `surface_vs_explicit` (cotton yarns, touching, 8 × 8 tiles on the
    // footprint, camera at 40°, point light near the camera, sharp sun, dim sky) at a small
    // size: a regression in either model's mean moves the ratio by more than the noise.
    let mut p = WovenParams::preset(woven_core::Preset::CottonPlain, 8.0, 8.0);
    p.weave = woven_core::WeaveParams::new(WeavePattern::plain(), 8.0, 8.0);
    let eye = Vec3::new(0.0, -1.0, 1.2);
    let camera = Camera::Perspective {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 28.0,
    };
    let light = Light::Point {
        position: eye + Vec3::new(0.25, 0.0, 0.15),
        intensity: Vec3::splat(2.0),
    };
    let sun = Light::Directional {
        to_light: Vec3::new(0.7, 0.4, 0.46),
        irradiance: Vec3::splat(1.5),
        angular_radius_degrees: 0.0,
    };
    let env = Vec3::splat(0.05);
    let build = |explicit: bool| {
        let mut b = SceneBuilder::new();
        if explicit {
            let cloth = ExplicitYarnCloth::new(&p, &ClothLayout::new(SIZE, SIZE)).unwrap();
            cloth.add_to(&mut b, Affine3A::IDENTITY);
        } else {
            let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).unwrap());
            let m = b.add_material(Material::Woven(Arc::new(
                WovenMaterial::new(p.clone()).unwrap(),
            )));
            b.add_instance(quad, m, Affine3A::IDENTITY);
        }
        b.add_light(light);
        b.add_light(sun);
        b.set_environment(Environment::Constant(env));
        b.set_camera(camera);
        b.build().unwrap()
    };
    let (quad, tubes) = (build(false), build(true));
    let mut s = settings(32, 24, 96);
    let run = |scene: &Scene, seed: u64, s: &mut RenderSettings| {
        s.seed = seed;
        render(scene, s, &RenderControl::default()).unwrap()
    };
    let (qa, qb) = (run(&quad, 1, &mut s), run(&quad, 2, &mut s));
    let (ta, tb) = (run(&tubes, 1, &mut s), run(&tubes, 2, &mut s));
    let (ms, ss) = mean_and_noise(&qa, &qb);
    let (me, se) = mean_and_noise(&ta, &tb);
    let ratio = ms / me;
    let sigma = ratio * ((ss / ms).powi(2) + (se / me).powi(2)).sqrt();
    eprintln!(
        "plain close-up: surface {ms:.5} ± {ss:.5}, faithful explicit {me:.5} ± {se:.5}, \
         ratio {ratio:.4} ± {sigma:.4} (pinned {PINNED_RATIO})"
    );
    assert!(
        4.0 * sigma < 0.03 * ratio,
        "noise too large to pin: {sigma}"
    );
    assert!(
        (ratio - PINNED_RATIO).abs() < 4.0 * sigma + 5e-5,
        "surface / faithful explicit = {ratio} ± {sigma}, pinned {PINNED_RATIO}"
    );
}
