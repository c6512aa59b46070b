//! `[camera]`: the camera, perspective by default.

use glam::Vec3;
use woven_render::{Camera, LookAt};

use super::Cx;
use crate::scene_file::SceneDesc;
use crate::scene_file::camera::{CameraKind, PerspectiveDesc, ViewDesc};

/// The camera of `[camera]`; a perspective camera with the defaults when there is none.
pub(super) fn camera(cx: &mut Cx<'_>, desc: &SceneDesc) -> Camera {
    let default_kind = CameraKind::Perspective(PerspectiveDesc::default());
    let default_view = ViewDesc::default();
    let (v, kind) = desc
        .camera
        .as_ref()
        .map_or((&default_view, &default_kind), |c| {
            (&c.get_ref().common, &c.get_ref().kind)
        });
    let eye = cx.point(&v.position, "camera.position", Vec3::new(0.0, -4.0, 3.0));
    let target = cx.point(&v.look_at, "camera.look_at", Vec3::ZERO);
    let up = cx.direction(&v.up, "camera.up", Vec3::Z);
    let look_at = LookAt { eye, target, up };
    if (target - eye).length_squared() == 0.0 || (target - eye).cross(up).length_squared() < 1e-12 {
        let span = v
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
    let fov = |cx: &mut Cx<'_>, fov| cx.range(fov, "camera.fov", 0.01, 179.0, 40.0);
    match kind {
        CameraKind::ThinLens(d) => Camera::ThinLens {
            look_at,
            fov_y_degrees: fov(cx, &d.fov),
            aperture_radius: cx.range(&d.aperture_radius, "camera.aperture_radius", 0.0, 1e6, 0.0),
            focus_distance: cx.range(
                &d.focus_distance,
                "camera.focus_distance",
                1e-6,
                1e7,
                (target - eye).length().max(1e-3),
            ),
        },
        CameraKind::Orthographic(d) => Camera::Orthographic {
            look_at,
            height: cx.range(&d.height, "camera.height", 1e-6, 1e7, 2.0),
        },
        CameraKind::Perspective(d) => Camera::Perspective {
            look_at,
            fov_y_degrees: fov(cx, &d.fov),
        },
    }
}
