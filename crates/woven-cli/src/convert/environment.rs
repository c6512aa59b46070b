//! `[environment]`: constant radiance, an environment map or the procedural sky.

use std::f32::consts::PI;

use glam::{Mat3, Quat, Vec3};
use woven_render::{EnvMap, Environment};

use super::Cx;
use crate::image_io::read_rgb;
use crate::scene_file::SceneDesc;
use crate::scene_file::environment::{EnvironmentKind, MapPlacementDesc};

/// The procedural sky: a lat-long map (zenith row first, `+y` up in map space) blending
/// `ground` below the horizon, `horizon` at it and `zenith` above, plus a sun disc.
pub fn sky_map(
    width: u32,
    zenith: Vec3,
    horizon: Vec3,
    ground: Vec3,
    sun_dir: Vec3,
    sun: Vec3,
    sun_size_deg: f32,
) -> EnvMap {
    let height = (width / 2).max(1);
    let sun_dir = sun_dir.normalize();
    let cos_sun = sun_size_deg.to_radians().cos();
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        let theta = PI * (y as f32 + 0.5) / height as f32;
        for x in 0..width {
            let phi = 2.0 * PI * (x as f32 + 0.5) / width as f32;
            let d = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let base = if d.y >= 0.0 {
                horizon.lerp(zenith, d.y.powf(0.5))
            } else {
                horizon.lerp(ground, (-d.y * 8.0).min(1.0))
            };
            let s = if d.dot(sun_dir) >= cos_sun {
                sun
            } else {
                Vec3::ZERO
            };
            texels.push(base + s);
        }
    }
    EnvMap {
        width,
        height,
        texels,
    }
}

/// The environment of `[environment]`, if there is one.
pub(super) fn environment(cx: &mut Cx<'_>, desc: &SceneDesc) -> Option<Environment> {
    let e = desc.environment.as_ref()?;
    match &e.get_ref().kind {
        EnvironmentKind::Constant(d) => Some(Environment::Constant(cx.vec3(
            &d.radiance,
            "environment.radiance",
            0.0,
            1e6,
            Vec3::ONE,
        ))),
        EnvironmentKind::Map(d, placement) => {
            let (rotation, scale) = map_placement(cx, placement);
            let Some(p) = &d.path else {
                cx.err(e, "environment", "a `map` environment needs a `path`");
                return None;
            };
            let file = cx.file(p, "environment.path")?;
            let img = cx.ok(
                read_rgb(&file).map_err(|e| format!("{e:#}")),
                p,
                "environment.path",
            )?;
            Some(Environment::Map {
                map: EnvMap {
                    width: img.width as u32,
                    height: img.height as u32,
                    texels: img
                        .pixels
                        .iter()
                        .map(|p| Vec3::from_array(*p).max(Vec3::ZERO))
                        .collect(),
                },
                scale,
                rotation,
            })
        }
        EnvironmentKind::Sky(d, placement) => {
            let (rotation, scale) = map_placement(cx, placement);
            let res = match &d.resolution {
                Some(r) if !(8..=4096).contains(r.get_ref()) => {
                    cx.err(
                        r,
                        "environment.resolution",
                        format!("{} is outside 8..=4096", r.get_ref()),
                    );
                    256
                }
                Some(r) => *r.get_ref(),
                None => 256,
            };
            let map = sky_map(
                res,
                cx.vec3(
                    &d.zenith,
                    "environment.zenith",
                    0.0,
                    1e6,
                    Vec3::new(0.35, 0.55, 1.0),
                ),
                cx.vec3(
                    &d.horizon,
                    "environment.horizon",
                    0.0,
                    1e6,
                    Vec3::new(1.0, 0.95, 0.9),
                ),
                cx.vec3(&d.ground, "environment.ground", 0.0, 1e6, Vec3::splat(0.2)),
                // map space: +y up; sun_direction is given in world space and mapped back.
                rotation.transpose()
                    * cx.direction(
                        &d.sun_direction,
                        "environment.sun_direction",
                        Vec3::new(0.5, -0.3, 0.8),
                    )
                    .normalize(),
                cx.vec3(
                    &d.sun_radiance,
                    "environment.sun_radiance",
                    0.0,
                    1e9,
                    Vec3::splat(2000.0),
                ),
                cx.range(&d.sun_size, "environment.sun_size", 0.1, 45.0, 1.5),
            );
            Some(Environment::Map {
                map,
                scale,
                rotation,
            })
        }
    }
}

/// The rotation (map space to world) and radiance scale of a lat-long map.
fn map_placement(cx: &mut Cx<'_>, d: &MapPlacementDesc) -> (Mat3, f32) {
    let up = cx.direction(&d.up, "environment.up", Vec3::Z).normalize();
    let rot_deg = cx.range(&d.rotation, "environment.rotation", -3600.0, 3600.0, 0.0);
    // Map space has +y up: put it on the world's up axis, then turn about that axis.
    let rotation = Mat3::from_quat(
        Quat::from_axis_angle(up, rot_deg.to_radians()) * Quat::from_rotation_arc(Vec3::Y, up),
    );
    let scale = cx.range(&d.scale, "environment.scale", 0.0, 1e6, 1.0);
    (rotation, scale)
}
