use glam::{Affine3A, Vec3};
use woven_render::*;
#[test]
fn t() {
    let mut b = SceneBuilder::new();
    let sphere = b.add_mesh(Mesh::sphere(1.0, 317, 317).unwrap());
    let ground = b.add_mesh(Mesh::rectangle(20.0, 20.0, 1, 1).unwrap());
    let white = b.add_material(Material::Diffuse { reflectance: Vec3::splat(0.7), texture: None });
    b.add_instance(sphere, white, Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0)));
    b.add_instance(ground, white, Affine3A::IDENTITY);
    b.add_light(Light::Point { position: Vec3::new(2.0, -3.0, 4.0), intensity: Vec3::splat(30.0) });
    b.set_environment(Environment::Constant(Vec3::splat(0.2)));
    b.set_camera(Camera::Perspective { look_at: LookAt { eye: Vec3::new(0.0, -4.0, 2.0), target: Vec3::new(0.0, 0.0, 0.8), up: Vec3::Z }, fov_y_degrees: 60.0 });
    let s = b.build().unwrap();
    for round in 0..2 {
        for th in [1usize, 2] {
            let st = RenderSettings { width: 128, height: 128, spp: 8, max_depth: 4, threads: Some(th), ..RenderSettings::default() };
            let o = render(&s, &st, &RenderControl::default()).unwrap();
            let sps = (128 * 128 * 8) as f64 / o.stats.time.as_secs_f64();
            println!("round {round} threads {th}: {:?}, {:.0} samples/s, {:.2} Mrays/s (closest+shadow)", o.stats.time, sps, (o.stats.rays + o.stats.shadow_rays) as f64 / o.stats.time.as_secs_f64() / 1e6);
        }
    }
}
