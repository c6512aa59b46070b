//! `[[light]]`: point, spot and directional lights.

use glam::Vec3;
use woven_render::Light;

use super::Cx;
use crate::scene_file::LightDesc;
use crate::scene_file::light::LightKind;

/// The light of one `[[light]]`.
pub(super) fn light(cx: &mut Cx<'_>, desc: &LightDesc, key: &str) -> Light {
    let k = |s: &str| format!("{key}.{s}");
    match &desc.kind {
        LightKind::Point(d) => Light::Point {
            position: cx.point(&d.position, &k("position"), Vec3::new(0.0, 0.0, 5.0)),
            intensity: cx.vec3(&d.intensity, &k("intensity"), 0.0, 1e9, Vec3::splat(10.0)),
        },
        LightKind::Spot(d) => {
            let position = cx.point(&d.position, &k("position"), Vec3::new(0.0, 0.0, 5.0));
            let direction = match (&d.direction, &d.target) {
                (Some(_), _) | (None, None) => {
                    cx.direction(&d.direction, &k("direction"), -Vec3::Z)
                }
                (None, Some(t)) => {
                    let tp = cx.point(&d.target, &k("target"), Vec3::ZERO);
                    if (tp - position).length_squared() == 0.0 {
                        cx.err(t, &k("target"), "the target equals the position");
                    }
                    tp - position
                }
            };
            let cone = cx.range(&d.cone_angle, &k("cone_angle"), 0.01, 180.0, 30.0);
            Light::Spot {
                position,
                direction,
                intensity: cx.vec3(&d.intensity, &k("intensity"), 0.0, 1e9, Vec3::splat(10.0)),
                cone_angle_degrees: cone,
                falloff_start_degrees: cx.range(
                    &d.falloff_start,
                    &k("falloff_start"),
                    0.0,
                    cone,
                    cone * 0.8,
                ),
            }
        }
        LightKind::Directional(d) => Light::Directional {
            to_light: cx.direction(&d.direction, &k("direction"), Vec3::Z),
            irradiance: cx.vec3(&d.irradiance, &k("irradiance"), 0.0, 1e9, Vec3::splat(3.0)),
            angular_radius_degrees: cx.range(
                &d.angular_radius,
                &k("angular_radius"),
                0.0,
                89.0,
                0.27,
            ),
        },
    }
}
