//! Analytic end-to-end scenes with closed-form answers: white furnaces, point, spot, sun and
//! area lights, the environment, MIS against BSDF sampling alone, null surfaces and mirrored
//! emitters.

use std::f32::consts::PI;

use glam::{Affine3A, Mat3, Vec3};
use woven_render::*;

mod common;
use common::{
    diffuse, disk_light_scene, disk_light_scene_with, furnace_scene, mean_and_se, run,
    seeded_settings, top_ortho,
};

fn sphere_pixels(out: &RenderOutput, channel: usize) -> Vec<f32> {
    out.film
        .beauty
        .iter()
        .filter(|p| p[3] == 1.0)
        .map(|p| p[channel])
        .collect()
}

#[test]
fn white_furnace_diffuse_sphere_returns_the_albedo() {
    let scene = furnace_scene(diffuse(0.8));
    let mut s = seeded_settings(32, 32, 64);
    s.max_depth = 64;
    s.russian_roulette_depth = 64;
    let out = run(&scene, &s);
    let px = sphere_pixels(&out, 0);
    assert!(px.len() > 100);
    let (m, se) = mean_and_se(&px);
    // A convex object in a uniform environment: L = ρ L_env (all bounces escape at once).
    assert!((m - 0.8).abs() < 4.0 * se + 2e-3, "{m} ± {se}");
    // Background pixels see the environment exactly.
    for p in out.film.beauty.iter().filter(|p| p[3] == 0.0) {
        assert_eq!(p[0], 1.0);
    }
    assert_eq!(out.stats.non_finite_dropped, 0);
}

#[test]
fn white_furnace_rough_white_conductor_matches_its_directional_albedo() {
    let (eta, k, alpha) = (Vec3::splat(1e-4), Vec3::splat(1e3), 0.3);
    let scene = furnace_scene(Material::Conductor {
        eta,
        k,
        roughness: alpha,
    });
    let out = run(&scene, &seeded_settings(32, 32, 64));
    let px = sphere_pixels(&out, 1);
    let (m, se) = mean_and_se(&px);
    // A convex mirror-ish sphere: every bounce escapes, so the image mean is the directional
    // albedo averaged over the projected disk (cos θo uniform in its square), computed here with
    // the BSDF harness; single-scattering GGX loses energy (rays reflected below the horizon)
    // and never gains.
    let bsdf =
        woven_render::HitBsdf::Conductor(woven_render::bsdf::ConductorBsdf { eta, k, alpha });
    let strata = 20;
    let mut albedo = 0.0f64;
    for i in 0..strata {
        let c = ((i as f32 + 0.5) / strata as f32).sqrt();
        let wo = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
        let cfg = woven_core::testing::FurnaceConfig {
            samples: 20_000,
            ..Default::default()
        };
        albedo += woven_core::testing::furnace(&bsdf, wo, &cfg).mean_weight[1] / strata as f64;
    }
    assert!(albedo < 1.0);
    assert!(
        (m - albedo).abs() < 4.0 * se + 0.01 * albedo,
        "{m} ± {se} vs {albedo}"
    );
}

#[test]
fn diffuse_plane_under_a_point_light_matches_the_closed_form_per_pixel() {
    let (rho, h, i0) = (0.6f32, 1.5f32, Vec3::new(3.0, 2.0, 1.0));
    let mut b = SceneBuilder::new();
    let m = b.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
    let mat = b.add_material(diffuse(rho));
    b.add_instance(m, mat, Affine3A::IDENTITY);
    let lp = Vec3::new(0.3, -0.2, h);
    b.add_light(Light::Point {
        position: lp,
        intensity: i0,
    });
    b.set_camera(top_ortho(4.0));
    let scene = b.build().unwrap();
    let (w, hh) = (24u32, 24u32);
    let mut s = seeded_settings(w, hh, 1);
    s.filter = Filter::Box { radius: 1e-4 };
    let out = run(&scene, &s);
    for y in 0..hh {
        for x in 0..w {
            // Pixel centre on the plane (orthographic, up = +y, image y down).
            let px = ((x as f32 + 0.5) / w as f32 - 0.5) * 4.0;
            let py = (0.5 - (y as f32 + 0.5) / hh as f32) * 4.0;
            let d = lp - Vec3::new(px, py, 0.0);
            let r2 = d.length_squared();
            let expect = i0 * (rho / PI) * (h / r2.sqrt()) / r2;
            let got = out.film.beauty[(y * w + x) as usize];
            for c in 0..3 {
                assert!(
                    (got[c] - expect[c]).abs() <= 2e-3 * expect[c] + 1e-6,
                    "pixel ({x},{y}) channel {c}: {} vs {}",
                    got[c],
                    expect[c]
                );
            }
        }
    }
}

#[test]
fn spot_and_sun_match_their_closed_forms() {
    let rho = 0.5f32;
    let plane = |light: Light| {
        let mut b = SceneBuilder::new();
        let m = b.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
        let mat = b.add_material(diffuse(rho));
        b.add_instance(m, mat, Affine3A::IDENTITY);
        b.add_light(light);
        b.set_camera(top_ortho(4.0));
        b.build().unwrap()
    };
    let (w, h) = (20u32, 20u32);
    let mut s = seeded_settings(w, h, 1);
    s.filter = Filter::Box { radius: 1e-4 };
    let centre = |x: u32, y: u32| {
        Vec3::new(
            ((x as f32 + 0.5) / w as f32 - 0.5) * 4.0,
            (0.5 - (y as f32 + 0.5) / h as f32) * 4.0,
            0.0,
        )
    };
    // Spot straight down from height 2: full intensity inside the falloff start, none outside
    // the cone.
    let (i0, lp) = (8.0f32, Vec3::new(0.0, 0.0, 2.0));
    let spot = run(
        &plane(Light::Spot {
            position: lp,
            direction: Vec3::NEG_Z,
            intensity: Vec3::splat(i0),
            cone_angle_degrees: 35.0,
            falloff_start_degrees: 25.0,
        }),
        &s,
    );
    let (mut inside, mut outside) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = centre(x, y);
            let d = lp - p;
            let angle = (d.z / d.length()).acos().to_degrees();
            let got = spot.film.beauty[(y * w + x) as usize][0];
            if angle < 25.0 {
                let r2 = d.length_squared();
                let expect = i0 * rho / PI * (d.z / r2.sqrt()) / r2;
                assert!(
                    (got - expect).abs() < 2e-3 * expect,
                    "({x},{y}) {got} vs {expect}"
                );
                inside += 1;
            } else if angle > 35.0 {
                assert_eq!(got, 0.0);
                outside += 1;
            }
        }
    }
    assert!(inside > 20 && outside > 20);
    // A delta sun: L = ρ/π E cos θ everywhere; a sun with an angular radius of 2° gives the
    // same mean (E is defined facing the sun) up to the cosine's variation over the cone.
    let to_light = Vec3::new(0.3, -0.4, 1.0);
    let e = Vec3::new(2.0, 1.0, 0.5);
    let cos = to_light.normalize().z;
    let sun = |r: f32| Light::Directional {
        to_light,
        irradiance: e,
        angular_radius_degrees: r,
    };
    let delta = run(&plane(sun(0.0)), &s);
    for p in &delta.film.beauty {
        for c in 0..3 {
            let expect = rho / PI * e[c] * cos;
            assert!(
                (p[c] - expect).abs() < 1e-5 * expect.max(1.0),
                "{} vs {expect}",
                p[c]
            );
        }
    }
    let mut s2 = seeded_settings(w, h, 16);
    s2.max_depth = 2;
    let cone = run(&plane(sun(2.0)), &s2);
    let v: Vec<f32> = cone.film.beauty.iter().map(|p| p[0]).collect();
    let (m, se) = mean_and_se(&v);
    let expect = (rho / PI * e[0] * cos) as f64;
    assert!(
        (m - expect).abs() < 4.0 * se + 2e-3 * expect,
        "{m} ± {se} vs {expect}"
    );
}

#[test]
fn area_light_irradiance_on_a_plane_matches_the_disk_formula() {
    let (r, h, le) = (0.5f32, 1.0f32, 2.0f32);
    let scene = disk_light_scene(r, h, le, None);
    let (w, hh) = (32u32, 32u32);
    let mut s = seeded_settings(w, hh, 64);
    s.max_depth = 1;
    let out = run(&scene, &s);
    let (mut sum_got, mut sum_exp, mut n) = (0.0f64, 0.0f64, 0);
    // Rings of lateral distance: per-ring sums test the radial shape of the irradiance.
    let mut rings = [(0.0f64, 0.0f64); 8];
    for y in 0..hh {
        for x in 0..w {
            let px = ((x as f32 + 0.5) / w as f32 - 0.5) * 4.0;
            let py = (0.5 - (y as f32 + 0.5) / hh as f32) * 4.0;
            let d2 = px * px + py * py;
            // Pixels whose footprint can touch the disk seen from above are skipped.
            if d2.sqrt() < r + 0.2 {
                continue;
            }
            // Irradiance from a uniform disk on a parallel plane at lateral offset d.
            let a = h * h + d2 + r * r;
            let e =
                0.5 * PI * le * (1.0 - (h * h + d2 - r * r) / (a * a - 4.0 * r * r * d2).sqrt());
            let expect = 0.5 / PI * e;
            let got = out.film.beauty[(y * w + x) as usize][0];
            sum_got += got as f64;
            sum_exp += expect as f64;
            n += 1;
            let ring = (((d2.sqrt() - 0.7) / 0.25) as usize).min(7);
            rings[ring].0 += got as f64;
            rings[ring].1 += expect as f64;
        }
    }
    assert!(n > 500);
    let rel = (sum_got / sum_exp - 1.0).abs();
    assert!(rel < 0.01, "mean ratio off by {rel}");
    for (i, (g, e)) in rings.iter().enumerate() {
        let q = g / e;
        assert!(
            (q - 1.0).abs() < 0.03,
            "ring {i}: rendered / closed form = {q}"
        );
    }
}

fn env_map() -> EnvMap {
    // A dim sky with a bright patch: importance sampling matters.
    let (w, h) = (64u32, 32u32);
    let mut t = vec![Vec3::splat(0.2); (w * h) as usize];
    for y in 4..8 {
        for x in 10..16 {
            t[(y * w + x) as usize] = Vec3::new(40.0, 30.0, 20.0);
        }
    }
    EnvMap {
        width: w,
        height: h,
        texels: t,
    }
}

#[test]
fn mis_and_bsdf_only_sampling_agree_in_the_mean() {
    let env = Environment::Map {
        map: env_map(),
        scale: 1.0,
        // Map +y (zenith) → world +z.
        rotation: Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::NEG_Y),
    };
    let scene = disk_light_scene(0.5, 1.0, 2.0, Some(env));
    let mut s = seeded_settings(16, 16, 256);
    s.max_depth = 3;
    let mis = run(&scene, &s);
    s.strategy = Strategy::BsdfOnly;
    let bsdf = run(&scene, &s);
    let v = |o: &RenderOutput| -> Vec<f32> { o.film.beauty.iter().map(|p| p[0]).collect() };
    let (m1, e1) = mean_and_se(&v(&mis));
    let (m2, e2) = mean_and_se(&v(&bsdf));
    // Per-pixel means are themselves noisy: compare image means with the per-image noise of
    // the pixel estimates (a conservative bound: pixel variance includes image variation).
    let diff = (m1 - m2).abs();
    assert!(
        diff < 0.02 * m1.max(m2),
        "MIS {m1} ± {e1} vs BSDF {m2} ± {e2}"
    );
    // MIS must be much less noisy: compare per-pixel differences of two seeds.
    let mut s2 = s.clone();
    s2.seed = 99;
    let bsdf2 = run(&scene, &s2);
    s2.strategy = Strategy::Mis;
    let mis2 = run(&scene, &s2);
    let noise = |a: &RenderOutput, b: &RenderOutput| -> f64 {
        a.film
            .beauty
            .iter()
            .zip(&b.film.beauty)
            .map(|(p, q)| ((p[0] - q[0]) as f64).powi(2))
            .sum::<f64>()
    };
    assert!(noise(&mis, &mis2) < noise(&bsdf, &bsdf2));
}

#[test]
fn environment_importance_sampling_matches_the_irradiance_integral() {
    // A diffuse plane lit by the env map only: the image value is ρ/π E, E computed by
    // direct quadrature of the map over the upper hemisphere.
    let map = env_map();
    let rotation = Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::NEG_Y);
    let mut b = SceneBuilder::new();
    let m = b.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
    let mat = b.add_material(diffuse(0.5));
    b.add_instance(m, mat, Affine3A::IDENTITY);
    b.set_environment(Environment::Map {
        map: map.clone(),
        scale: 1.0,
        rotation,
    });
    b.set_camera(top_ortho(1.0));
    let scene = b.build().unwrap();
    let mut s = seeded_settings(8, 8, 512);
    s.max_depth = 1;
    let out = run(&scene, &s);
    let px: Vec<f32> = out.film.beauty.iter().map(|p| p[1]).collect();
    let (m_img, se) = mean_and_se(&px);
    // Quadrature: E = Σ L cos θ_world dω over texels.
    let (w, h) = (map.width as usize, map.height as usize);
    let mut e = 0.0f64;
    let n_sub = 8;
    for y in 0..h {
        for x in 0..w {
            let l = map.texels[y * w + x].y as f64;
            for sy in 0..n_sub {
                for sx in 0..n_sub {
                    let theta =
                        PI as f64 * (y as f64 + (sy as f64 + 0.5) / n_sub as f64) / h as f64;
                    let phi =
                        2.0 * PI as f64 * (x as f64 + (sx as f64 + 0.5) / n_sub as f64) / w as f64;
                    let d = Vec3::new(
                        (theta.sin() * phi.cos()) as f32,
                        theta.cos() as f32,
                        (theta.sin() * phi.sin()) as f32,
                    );
                    let wd = rotation * d;
                    let dw = theta.sin() * (PI as f64 / h as f64) * (2.0 * PI as f64 / w as f64)
                        / (n_sub * n_sub) as f64;
                    if wd.z > 0.0 {
                        e += l * wd.z as f64 * dw;
                    }
                }
            }
        }
    }
    let expect = 0.5 / PI as f64 * e;
    assert!(
        (m_img - expect).abs() < 4.0 * se + 0.01 * expect,
        "{m_img} ± {se} vs {expect}"
    );
}

#[test]
fn a_null_plane_between_camera_light_and_surface_changes_nothing() {
    let build = |with_null: bool| {
        let mut b = SceneBuilder::new();
        let plane = b.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
        let white = b.add_material(diffuse(0.7));
        b.add_instance(plane, white, Affine3A::IDENTITY);
        if with_null {
            let null = b.add_material(Material::Null);
            b.add_instance(
                plane,
                null,
                Affine3A::from_translation(Vec3::new(0.0, 0.0, 0.5)),
            );
        }
        b.add_light(Light::Point {
            position: Vec3::new(0.2, 0.1, 2.0),
            intensity: Vec3::splat(5.0),
        });
        b.set_environment(Environment::Constant(Vec3::splat(0.3)));
        b.set_camera(top_ortho(3.0));
        b.build().unwrap()
    };
    let s = seeded_settings(16, 16, 16);
    let a = run(&build(false), &s);
    let b = run(&build(true), &s);
    let mut worst = 0.0f32;
    for (p, q) in a.film.beauty.iter().zip(&b.film.beauty) {
        for c in 0..4 {
            worst = worst.max((p[c] - q[c]).abs() / p[c].abs().max(1e-3));
        }
    }
    assert!(worst < 1e-3, "worst relative difference {worst}");
    // Control: an opaque plane in the same place does change the image.
    let mut bb = SceneBuilder::new();
    let plane = bb.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
    let black = bb.add_material(diffuse(0.0));
    bb.add_instance(
        plane,
        black,
        Affine3A::from_translation(Vec3::new(0.0, 0.0, 0.5)),
    );
    bb.set_camera(top_ortho(3.0));
    let c = run(&bb.build().unwrap(), &s);
    assert_ne!(a.film.beauty, c.film.beauty);
}

#[test]
fn a_mirrored_one_sided_emitter_lights_like_a_rotated_one() {
    // Mirroring z turns the disk's front face down, as the rotation by π does; both NEE (light
    // triangles) and emitter hits (front face) must agree on the emitting side.
    let rotated = disk_light_scene(0.5, 1.0, 2.0, None);
    let mirrored = disk_light_scene_with(
        0.5,
        1.0,
        2.0,
        None,
        Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)),
    );
    let mean = |sc: &Scene, st: Strategy, spp: u32| {
        let mut s = seeded_settings(16, 16, spp);
        s.max_depth = 1;
        s.strategy = st;
        let o = run(sc, &s);
        o.film.beauty.iter().map(|p| p[0] as f64).sum::<f64>() / o.film.beauty.len() as f64
    };
    let a = mean(&rotated, Strategy::Mis, 64);
    let b = mean(&mirrored, Strategy::Mis, 64);
    // BSDF sampling finds the small disk with a few percent of its rays. Over seeds 0..8 the
    // BSDF-only mean spread by 4.6 % (sd) at 64 spp, 0.9 % at 1,024 spp, so the 5 % bound
    // is about 5 sd here (at 64 spp it was about 1 sd).
    let c = mean(&mirrored, Strategy::BsdfOnly, 1024);
    assert!(a > 0.01);
    assert!((a - b).abs() < 0.01 * a, "{a} vs {b}");
    assert!((b - c).abs() < 0.05 * b, "MIS {b} vs BSDF-only {c}");
}
