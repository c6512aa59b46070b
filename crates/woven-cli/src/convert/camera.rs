//! `[camera]`: the camera, perspective by default.

use glam::Vec3;
use woven_render::{Camera, LookAt};

use super::Cx;
use crate::scene_file::SceneDesc;

pub(super) fn camera(cx: &mut Cx<'_>, desc: &SceneDesc) -> Camera {
    let d = desc
        .camera
        .as_ref()
        .map(|c| c.get_ref().clone())
        .unwrap_or_default();
    let eye = cx.point(&d.position, "camera.position", Vec3::new(0.0, -4.0, 3.0));
    let target = cx.point(&d.look_at, "camera.look_at", Vec3::ZERO);
    let up = cx.direction(&d.up, "camera.up", Vec3::Z);
    let look_at = LookAt { eye, target, up };
    if (target - eye).length_squared() == 0.0 || (target - eye).cross(up).length_squared() < 1e-12 {
        let span = d
            .position
            .as_ref()
            .map(|p| p.span())
            .or(desc.camera.as_ref().map(|c| c.span()))
            .unwrap_or(0..0);
        cx.diags.push(cx.src.at(
            span,
            "camera",
            "the camera looks along its `up` direction (or `position` equals `look_at`)",
        ));
    }
    let fov = cx.range(&d.fov, "camera.fov", 0.01, 179.0, 40.0);
    match d
        .kind
        .as_ref()
        .map_or("perspective", |k| k.get_ref().as_str())
    {
        "thin_lens" => Camera::ThinLens {
            look_at,
            fov_y_degrees: fov,
            aperture_radius: cx.range(&d.aperture_radius, "camera.aperture_radius", 0.0, 1e6, 0.0),
            focus_distance: cx.range(
                &d.focus_distance,
                "camera.focus_distance",
                1e-6,
                1e7,
                (target - eye).length().max(1e-3),
            ),
        },
        "orthographic" => Camera::Orthographic {
            look_at,
            height: cx.range(&d.height, "camera.height", 1e-6, 1e7, 2.0),
        },
        _ => Camera::Perspective {
            look_at,
            fov_y_degrees: fov,
        },
    }
}
