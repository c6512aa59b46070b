//! The wide engine (eight samples in lockstep) and the scalar one give the same image, bit for
//! bit, with the same ray counts: over scenes that reach every material, light, camera, filter
//! and path option, with few and many samples per pass (lane refill across pixels), tiles that
//! do not divide the image, and every BVH layout.

mod common;

use std::sync::Arc;

use glam::{Affine3A, Mat3, Quat, Vec3};
use woven_core::WeavePattern;
use woven_core::{WovenMaterial, WovenParams};
use woven_render::{
    Aov, BvhKind, Camera, Engine, EnvMap, Environment, Filter, Light, LookAt, Material, Mesh,
    RenderControl, RenderSettings, Scene, SceneBuilder, Strategy, Texture, Wrap, render,
};

const DIFFUSE: Material = Material::Diffuse {
    reflectance: Vec3::new(0.8, 0.5, 0.2),
    texture: None,
};

fn conductor(roughness: f32) -> Material {
    Material::Conductor {
        eta: Vec3::new(0.143, 0.374, 1.442),
        k: Vec3::new(3.983, 2.385, 1.603),
        roughness,
    }
}

fn woven() -> Material {
    let p = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
    Material::Woven(Arc::new(WovenMaterial::new(p).unwrap()))
}

fn perspective(eye: Vec3, target: Vec3) -> Camera {
    Camera::Perspective {
        look_at: LookAt {
            eye,
            target,
            up: Vec3::Z,
        },
        fov_y_degrees: 40.0,
    }
}

/// A floor, a sphere and a box with the given materials, the lights, and an environment.
fn scene(
    floor: Material,
    sphere: Material,
    cube: Material,
    lights: &[Light],
    env: Option<Environment>,
    camera: Camera,
    bvh: BvhKind,
) -> Scene {
    let mut b = SceneBuilder::new();
    let f = b.add_mesh(Mesh::rectangle(6.0, 6.0, 1, 1).unwrap());
    let s = b.add_mesh(Mesh::sphere(0.6, 24, 12).unwrap());
    let c = b.add_mesh(Mesh::cuboid(Vec3::new(0.7, 0.5, 0.9)).unwrap());
    let (mf, ms, mc) = (
        b.add_material(floor),
        b.add_material(sphere),
        b.add_material(cube),
    );
    b.add_instance(f, mf, Affine3A::IDENTITY);
    b.add_instance(s, ms, Affine3A::from_translation(Vec3::new(0.5, 0.3, 0.6)));
    b.add_instance(
        c,
        mc,
        Affine3A::from_rotation_translation(
            Quat::from_rotation_z(0.5),
            Vec3::new(-0.9, -0.2, 0.45),
        ),
    );
    for l in lights {
        b.add_light(*l);
    }
    if let Some(e) = env {
        b.set_environment(e);
    }
    b.set_camera(camera);
    b.set_bvh(bvh);
    b.build().unwrap()
}

/// Renders `scene` with both engines and asserts identical films and counters.
fn same_both_ways(name: &str, scene: &Scene, s: &RenderSettings) {
    let wide = render(
        scene,
        &RenderSettings {
            engine: Engine::Wide,
            ..s.clone()
        },
        &RenderControl::default(),
    )
    .unwrap();
    let scalar = render(
        scene,
        &RenderSettings {
            engine: Engine::Scalar,
            ..s.clone()
        },
        &RenderControl::default(),
    )
    .unwrap();
    let (a, b) = (&wide.film.beauty, &scalar.film.beauty);
    let differ = a
        .iter()
        .zip(b)
        .filter(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
        .count();
    assert_eq!(differ, 0, "{name}: {differ} of {} pixels differ", a.len());
    assert_eq!(wide.film.samples, scalar.film.samples, "{name}");
    assert_eq!(wide.film.aovs.len(), scalar.film.aovs.len());
    for (a, b) in wide.film.aovs.iter().zip(&scalar.film.aovs) {
        let same = a
            .data
            .iter()
            .zip(&b.data)
            .all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same && a.aov == b.aov, "{name}: AOV {:?} differs", a.aov);
    }
    assert_eq!(
        (
            wide.stats.rays,
            wide.stats.shadow_rays,
            wide.stats.non_finite_dropped
        ),
        (
            scalar.stats.rays,
            scalar.stats.shadow_rays,
            scalar.stats.non_finite_dropped
        ),
        "{name}"
    );
    // Not a blank image (the comparison would be vacuous).
    let lit = a.iter().filter(|p| p[0] + p[1] + p[2] > 0.0).count();
    assert!(lit * 4 > a.len(), "{name}: only {lit} lit pixels");
}

fn settings(w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        tile_size: 7,
        ..common::settings(w, h, spp)
    }
}

const POINT: Light = Light::Point {
    position: Vec3::new(1.5, -1.5, 3.0),
    intensity: Vec3::splat(12.0),
};

#[test]
fn diffuse_and_conductors_under_point_and_environment_light() {
    let cam = perspective(Vec3::new(0.0, -4.5, 2.2), Vec3::new(0.0, 0.0, 0.4));
    for bvh in [BvhKind::Bvh8, BvhKind::Bvh4, BvhKind::CwBvh, BvhKind::Bvh2] {
        let sc = scene(
            DIFFUSE,
            conductor(0.3),
            conductor(0.0),
            &[POINT],
            Some(Environment::Constant(Vec3::splat(0.3))),
            cam,
            bvh,
        );
        same_both_ways(&format!("{bvh:?}"), &sc, &settings(37, 29, 5));
    }
    // Lights only, no environment: escaped paths bring nothing.
    let sc = scene(
        DIFFUSE,
        DIFFUSE,
        conductor(0.2),
        &[POINT],
        None,
        cam,
        BvhKind::Bvh8,
    );
    same_both_ways("point only", &sc, &settings(33, 21, 3));
    let with_aovs = RenderSettings {
        aovs: Aov::ALL.to_vec(),
        ..settings(33, 21, 5)
    };
    same_both_ways("point only, AOVs", &sc, &with_aovs);
    // The environment as the only light (sampled by next-event estimation, eight at a time).
    let env = Some(Environment::Constant(Vec3::new(0.9, 0.8, 0.7)));
    let sc = scene(
        DIFFUSE,
        conductor(0.3),
        DIFFUSE,
        &[],
        env,
        cam,
        BvhKind::Bvh8,
    );
    same_both_ways("environment only", &sc, &settings(33, 21, 3));
}

#[test]
fn every_light_kind_and_an_environment_map() {
    let cam = perspective(Vec3::new(0.5, -4.0, 2.5), Vec3::new(0.0, 0.0, 0.3));
    let lights = [
        POINT,
        Light::Spot {
            position: Vec3::new(-1.0, -1.0, 2.5),
            direction: Vec3::new(0.4, 0.4, -1.0),
            intensity: Vec3::splat(8.0),
            cone_angle_degrees: 35.0,
            falloff_start_degrees: 20.0,
        },
        Light::Directional {
            to_light: Vec3::new(-0.3, -0.5, 1.0),
            irradiance: Vec3::new(1.0, 0.9, 0.7),
            angular_radius_degrees: 0.0,
        },
        Light::Directional {
            to_light: Vec3::new(0.6, -0.2, 0.8),
            irradiance: Vec3::new(0.5, 0.6, 0.9),
            angular_radius_degrees: 5.0,
        },
    ];
    let map = EnvMap {
        width: 4,
        height: 2,
        texels: (0..8)
            .map(|i| Vec3::new(0.2 + 0.1 * i as f32, 0.3, 0.9 - 0.1 * i as f32))
            .collect(),
    };
    let env = Environment::Map {
        map,
        scale: 0.7,
        rotation: Mat3::from_rotation_z(0.3),
    };
    let sc = scene(
        DIFFUSE,
        conductor(0.4),
        DIFFUSE,
        &lights,
        Some(env),
        cam,
        BvhKind::Bvh8,
    );
    same_both_ways("all lights", &sc, &settings(31, 23, 4));
    // BSDF-only sampling, a Gaussian filter, a thin-lens camera, shallow paths.
    let thin = Camera::ThinLens {
        look_at: LookAt {
            eye: Vec3::new(0.5, -4.0, 2.5),
            target: Vec3::new(0.0, 0.0, 0.3),
            up: Vec3::Z,
        },
        fov_y_degrees: 45.0,
        aperture_radius: 0.08,
        focus_distance: 4.0,
    };
    let sc = scene(
        DIFFUSE,
        conductor(0.25),
        DIFFUSE,
        &lights[..2],
        Some(Environment::Constant(Vec3::splat(0.5))),
        thin,
        BvhKind::Bvh8,
    );
    for (strategy, depth) in [
        (Strategy::BsdfOnly, 8),
        (Strategy::Mis, 1),
        (Strategy::Mis, 0),
    ] {
        let s = RenderSettings {
            strategy,
            max_depth: depth,
            filter: Filter::Gaussian { sigma: 0.6 },
            russian_roulette_depth: 1,
            ..settings(25, 19, 3)
        };
        same_both_ways(&format!("{strategy:?} depth {depth}"), &sc, &s);
    }
}

#[test]
fn textures_emitters_glass_null_surfaces_and_cloth() {
    let tex = Texture {
        width: 2,
        height: 2,
        texels: vec![
            Vec3::new(0.9, 0.1, 0.1),
            Vec3::new(0.1, 0.9, 0.1),
            Vec3::new(0.1, 0.1, 0.9),
            Vec3::splat(0.7),
        ],
        wrap: Wrap::Repeat,
    };
    let textured = Material::Diffuse {
        reflectance: Vec3::ONE,
        texture: Some(Arc::new(tex)),
    };
    let cam = perspective(Vec3::new(-0.4, -4.0, 2.0), Vec3::new(0.0, 0.0, 0.4));
    let env = Some(Environment::Constant(Vec3::new(0.4, 0.45, 0.5)));
    let cases = [
        (
            "textured floor, glass sphere, emitting box",
            textured.clone(),
            Material::Dielectric {
                ior: 1.5,
                roughness: 0.0,
            },
            Material::Emission {
                radiance: Vec3::splat(2.0),
                two_sided: false,
            },
        ),
        (
            "rough glass, thin glass",
            DIFFUSE,
            Material::Dielectric {
                ior: 1.33,
                roughness: 0.2,
            },
            Material::ThinDielectric { ior: 1.5 },
        ),
        ("null box, woven sphere", textured, woven(), Material::Null),
        ("woven floor", woven(), DIFFUSE, conductor(0.3)),
    ];
    for (name, floor, sphere, cube) in cases {
        let sc = scene(
            floor,
            sphere,
            cube,
            &[POINT],
            env.clone(),
            cam,
            BvhKind::Bvh8,
        );
        same_both_ways(name, &sc, &settings(29, 23, 4));
        // Every AOV (the first scattering vertex's record, per lane).
        let with_aovs = RenderSettings {
            aovs: Aov::ALL.to_vec(),
            ..settings(29, 23, 3)
        };
        same_both_ways(&format!("{name}, AOVs"), &sc, &with_aovs);
    }
}

#[test]
fn tiny_scenes_flat_lists_and_many_samples_per_pass() {
    // Two triangles (the flat list's packet test), one pixel with many samples: the lanes hold
    // samples of one pixel, and the passes 1, 2, 4, 8, 16, 9 split them unevenly.
    let mut b = SceneBuilder::new();
    let q = b.add_mesh(Mesh::rectangle(4.0, 4.0, 1, 1).unwrap());
    let m = b.add_material(DIFFUSE);
    b.add_instance(q, m, Affine3A::IDENTITY);
    b.add_light(Light::Point {
        position: Vec3::new(0.5, 0.3, 1.5),
        intensity: Vec3::splat(4.0),
    });
    b.set_camera(perspective(Vec3::new(0.0, -2.5, 3.5), Vec3::ZERO));
    let sc = b.build().unwrap();
    same_both_ways("quad", &sc, &settings(3, 2, 40));
    same_both_ways("quad, one sample", &sc, &settings(40, 30, 1));
    // Passes larger than the wide engine's sample block (4096): 24² pixels × 16 samples in one
    // tile, and one pixel with a pass of 4096 samples.
    let big_tile = RenderSettings {
        tile_size: 24,
        ..settings(24, 24, 40)
    };
    same_both_ways("blocks of pixels", &sc, &big_tile);
    let one_pixel = RenderSettings {
        tile_size: 1,
        ..settings(1, 1, 5000)
    };
    same_both_ways("one pixel, 5000 samples", &sc, &one_pixel);
}
