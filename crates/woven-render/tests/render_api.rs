//! What `render` and the scene promise besides physics: images independent of thread count and
//! tile size, finite images for every material, cancellation and time budgets, errors instead
//! of panics, empty scenes, and hit contexts that agree with the geometry.

use std::sync::atomic::AtomicBool;

use glam::{Affine3A, Vec3};
use woven_render::*;

mod common;
use common::{
    diffuse, disk_light_scene, furnace_scene, mean_and_se, run, seeded_settings, top_ortho,
};

#[test]
fn images_are_identical_at_any_thread_count_and_tile_size() {
    let scene = disk_light_scene(0.5, 1.0, 2.0, Some(Environment::Constant(Vec3::splat(0.1))));
    let mut s = seeded_settings(40, 24, 8);
    s.tile_size = 8;
    s.threads = Some(1);
    s.aovs = vec![Aov::Albedo, Aov::Normal, Aov::Depth];
    s.filter = Filter::Gaussian { sigma: 0.6 };
    let a = run(&scene, &s);
    s.threads = Some(2);
    let b = run(&scene, &s);
    s.tile_size = 13;
    let c = run(&scene, &s);
    assert_eq!(a.film, b.film);
    assert_eq!(a.film, c.film);
    assert_eq!(a.samples_per_pixel_reached, 8);
    // A different seed changes the image (the comparison can fail).
    s.seed += 1;
    let d = run(&scene, &s);
    assert_ne!(a.film.beauty, d.film.beauty);
}

#[test]
fn crops_and_sample_ranges_hold_the_exact_sums_of_the_full_render() {
    let scene = disk_light_scene(0.5, 1.0, 2.0, Some(Environment::Constant(Vec3::splat(0.1))));
    let mut s = seeded_settings(21, 13, 11);
    s.aovs = vec![Aov::Albedo, Aov::Depth];
    s.filter = Filter::Tent { radius: 1.5 };
    s.tile_size = 8;
    let full = run(&scene, &s);
    let ch = full.film.sum_channels();
    assert_eq!(ch, 3 + 3 + 1);
    // Crops off the tile grid, ranges off the pass boundaries (1, 3, 7): the sums add up to
    // the full render's sums exactly, and each part's means are those sums resolved.
    let crops = [(0, 0, 9, 13), (9, 0, 21, 5), (9, 5, 21, 13)];
    let ranges = [(0, 2), (2, 6), (6, 11)];
    let mut sums = vec![ExactSum::ZERO; full.film.sums.len()];
    let mut hits = vec![0u32; full.film.hits.len()];
    for &(x0, y0, x1, y1) in &crops {
        for &(a, b) in &ranges {
            let mut p = s.clone();
            p.crop = Some(Crop { x0, y0, x1, y1 });
            p.sample_range = Some((a, b));
            p.threads = Some(2);
            let part = run(&scene, &p);
            let f = &part.film;
            assert_eq!((f.x0, f.y0, f.width, f.height), (x0, y0, x1 - x0, y1 - y0));
            assert_eq!(part.samples_per_pixel_reached, b - a);
            for j in 0..f.height {
                for i in 0..f.width {
                    let lk = (j * f.width + i) as usize;
                    let k = ((y0 + j) * s.width + x0 + i) as usize;
                    for c in 0..ch {
                        sums[k * ch + c].add(&f.sums[lk * ch + c]);
                    }
                    hits[k] += f.hits[lk];
                    let r = woven_render::film::mean(&f.sums[lk * ch], b - a);
                    assert_eq!(r.to_bits(), f.beauty[lk][0].to_bits());
                }
            }
        }
    }
    assert_eq!(sums, full.film.sums);
    assert_eq!(hits, full.film.hits);
    for (k, px) in full.film.beauty.iter().enumerate() {
        assert_eq!(px[0], woven_render::film::mean(&sums[k * ch], 11));
        assert_eq!(px[3], woven_render::film::alpha(hits[k], 11));
    }
    // A crop or a range outside the image is a settings error.
    let mut bad = s.clone();
    bad.crop = Some(Crop {
        x0: 3,
        y0: 0,
        x1: 22,
        y1: 4,
    });
    assert!(render(&scene, &bad, &RenderControl::default()).is_err());
    let mut bad = s.clone();
    bad.sample_range = Some((4, 4));
    assert!(render(&scene, &bad, &RenderControl::default()).is_err());
}

#[test]
fn all_materials_render_finite_images() {
    let mut b = SceneBuilder::new();
    let sphere = b.add_mesh(Mesh::sphere(0.4, 32, 16).unwrap());
    let cube = b.add_mesh(Mesh::cuboid(Vec3::splat(0.6)).unwrap());
    let plane = b.add_mesh(Mesh::rectangle(6.0, 6.0, 2, 2).unwrap());
    let cyl = b.add_mesh(Mesh::cylinder(0.2, 0.8, 24).unwrap());
    let tex = std::sync::Arc::new(Texture {
        width: 2,
        height: 2,
        texels: vec![Vec3::ONE, Vec3::splat(0.1), Vec3::splat(0.1), Vec3::ONE],
        wrap: Wrap::Repeat,
    });
    let mats = [
        Material::Diffuse {
            reflectance: Vec3::splat(0.7),
            texture: Some(tex),
        },
        Material::metal(Metal::Gold, 0.2),
        Material::metal(Metal::Aluminium, 0.0),
        Material::Dielectric {
            ior: 1.5,
            roughness: 0.0,
        },
        Material::Dielectric {
            ior: 1.5,
            roughness: 0.3,
        },
        Material::ThinDielectric { ior: 1.5 },
    ];
    let ground = b.add_material(diffuse(0.5));
    b.add_instance(plane, ground, Affine3A::IDENTITY);
    for (i, m) in mats.into_iter().enumerate() {
        let id = b.add_material(m);
        let x = i as f32 - 2.5;
        let mesh = [sphere, cube, cyl][i % 3];
        b.add_instance(mesh, id, Affine3A::from_translation(Vec3::new(x, 0.0, 0.4)));
    }
    b.add_light(Light::Spot {
        position: Vec3::new(0.0, -2.0, 4.0),
        direction: Vec3::new(0.0, 0.5, -1.0),
        intensity: Vec3::splat(20.0),
        cone_angle_degrees: 40.0,
        falloff_start_degrees: 30.0,
    });
    b.add_light(Light::Directional {
        to_light: Vec3::new(1.0, -1.0, 2.0),
        irradiance: Vec3::splat(2.0),
        angular_radius_degrees: 0.5,
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.2)));
    b.set_camera(Camera::ThinLens {
        look_at: LookAt {
            eye: Vec3::new(0.0, -6.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: 45.0,
        aperture_radius: 0.05,
        focus_distance: 6.5,
    });
    let scene = b.build().unwrap();
    let mut s = seeded_settings(48, 32, 8);
    s.filter = Filter::Tent { radius: 1.0 };
    let out = run(&scene, &s);
    assert_eq!(out.stats.non_finite_dropped, 0);
    assert!(
        out.film
            .beauty
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite()))
    );
    let mean: f32 =
        out.film.beauty.iter().map(|p| p[0]).sum::<f32>() / out.film.beauty.len() as f32;
    assert!(mean > 0.05);
}

#[test]
fn cancel_and_time_budget_keep_the_image() {
    let scene = furnace_scene(diffuse(0.5));
    let cancel = AtomicBool::new(true);
    let out = render(
        &scene,
        &seeded_settings(16, 16, 64),
        &RenderControl {
            cancel: Some(&cancel),
            progress: None,
        },
    )
    .unwrap();
    assert!(out.stats.stopped_early);
    assert_eq!(out.samples_per_pixel_reached, 0);
    let mut s = seeded_settings(16, 16, 1 << 20);
    s.time_budget = Some(std::time::Duration::from_millis(200));
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let progress = |_p: Progress| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let out = render(
        &scene,
        &s,
        &RenderControl {
            cancel: None,
            progress: Some(&progress),
        },
    )
    .unwrap();
    assert!(out.stats.stopped_early && out.samples_per_pixel_reached >= 1);
    assert!(out.stats.time.as_secs_f32() < 5.0);
    assert!(calls.load(std::sync::atomic::Ordering::Relaxed) > 0);
    // Every pixel that has samples holds a valid mean (furnace: 0.5 on the sphere).
    let px: Vec<f32> = out
        .film
        .beauty
        .iter()
        .filter(|p| p[3] == 1.0)
        .map(|p| p[0])
        .collect();
    let (m, se) = mean_and_se(&px);
    assert!((m - 0.5).abs() < 4.0 * se + 0.01, "{m}");
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let mut b = SceneBuilder::new();
    let m = b.add_mesh(Mesh::rectangle(1.0, 1.0, 1, 1).unwrap());
    b.add_instance(m, MaterialId(3), Affine3A::IDENTITY);
    b.set_camera(top_ortho(1.0));
    assert!(matches!(b.build(), Err(SceneError::UnknownMaterial { .. })));
    assert!(matches!(
        SceneBuilder::new().build(),
        Err(SceneError::NoCamera)
    ));
    let mut b = SceneBuilder::new();
    b.add_material(Material::Dielectric {
        ior: -1.0,
        roughness: 0.0,
    });
    b.set_camera(top_ortho(1.0));
    assert!(matches!(b.build(), Err(SceneError::BadParameter { .. })));
    let scene = furnace_scene(diffuse(0.5));
    for s in [
        seeded_settings(0, 4, 1),
        seeded_settings(4, 4, 0),
        RenderSettings {
            threads: Some(0),
            ..seeded_settings(4, 4, 1)
        },
    ] {
        assert!(render(&scene, &s, &RenderControl::default()).is_err());
    }
}

#[test]
fn empty_and_single_triangle_scenes_render() {
    // No geometry: every pixel sees the environment, alpha 0.
    let mut b = SceneBuilder::new();
    b.set_environment(Environment::Constant(Vec3::new(0.25, 0.5, 1.0)));
    b.set_camera(top_ortho(1.0));
    let out = run(&b.build().unwrap(), &seeded_settings(5, 3, 2));
    for p in &out.film.beauty {
        assert_eq!(*p, [0.25, 0.5, 1.0, 0.0]);
    }
    // One triangle without normals or UVs, wound clockwise as seen from the camera and light.
    let mut b = SceneBuilder::new();
    let m = b.add_mesh(
        Mesh::new(
            vec![
                Vec3::new(-5.0, -5.0, 0.0),
                Vec3::new(5.0, -5.0, 0.0),
                Vec3::new(0.0, 5.0, 0.0),
            ],
            None,
            None,
            vec![[0, 2, 1]],
        )
        .unwrap(),
    );
    let mat = b.add_material(diffuse(0.5));
    b.add_instance(m, mat, Affine3A::IDENTITY);
    b.add_light(Light::Point {
        position: Vec3::new(0.0, 0.0, 1.0),
        intensity: Vec3::ONE,
    });
    b.set_camera(top_ortho(0.5));
    let out = run(&b.build().unwrap(), &seeded_settings(4, 4, 2));
    for p in &out.film.beauty {
        // Two-sided Lambert: lit from the camera's side regardless of winding.
        assert!(p[3] == 1.0 && p[0] > 0.0, "{p:?}");
    }
}

#[test]
fn hit_contexts_agree_with_explicit_geometry_and_mirroring_keeps_the_front_face() {
    for (name, t) in [
        (
            "plain",
            Affine3A::from_translation(Vec3::new(0.5, 0.0, 0.0)),
        ),
        (
            "mirrored",
            Affine3A::from_translation(Vec3::new(0.5, 0.0, 0.0))
                * Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
        ),
    ] {
        let mut b = SceneBuilder::new();
        let m = b.add_mesh(Mesh::sphere(1.0, 64, 32).unwrap());
        let mat = b.add_material(diffuse(0.5));
        b.add_instance(m, mat, t);
        b.set_camera(top_ortho(1.0));
        let scene = b.build().unwrap();
        let centre = Vec3::new(0.5, 0.0, 0.0);
        for k in 0..50 {
            let a = k as f32 * 0.37;
            let dir = Vec3::new(a.cos() * 0.1, a.sin() * 0.1, -1.0).normalize();
            let o = centre + Vec3::new(0.2 * a.sin(), 0.1, 3.0);
            let h = scene.closest_hit(o, dir).unwrap();
            let radial = (h.position - centre).normalize();
            // On the sphere (tessellation error), outward geometric and shading normals.
            assert!(
                ((h.position - centre).length() - 1.0).abs() < 2e-3,
                "{name}"
            );
            assert!(
                h.geometric_normal.dot(radial) > 0.99,
                "{name}: {}",
                h.geometric_normal
            );
            assert!(h.frame.n.dot(radial) > 0.999, "{name}");
            // dP/dU points along ±φ around the z axis, perpendicular to the normal.
            assert!(h.dpdu.normalize().dot(h.frame.n).abs() < 0.05, "{name}");
            assert!((h.wo + dir).length() < 1e-6);
            assert!(h.uv.x >= 0.0 && h.uv.x <= 1.0 && h.uv.y >= 0.5);
        }
    }
}
