//! `[camera]`: the camera, perspective by default.

use glam::Vec3;
use woven_render::{Camera, LookAt};

use super::Cx;
use crate::diag::Diagnostic;
use crate::scene_file::SceneDesc;
use crate::scene_file::camera::{CameraKind, PerspectiveDesc, ViewDesc};

/// The camera of `[camera]`, or of `[camera.<name>]` when `name` is given (`--camera`); a
/// perspective camera with the defaults when the file has none.
pub(super) fn camera(cx: &mut Cx<'_>, desc: &SceneDesc, name: Option<&str>) -> Camera {
    let default_kind = CameraKind::Perspective(PerspectiveDesc::default());
    let default_view = ViewDesc::default();
    let (chosen, prefix) = match name {
        None => (desc.camera.as_ref(), "camera".to_string()),
        Some(n) => match desc.cameras.iter().find(|(k, _)| k.get_ref() == n) {
            Some((_, c)) => (Some(c), format!("camera.{n}")),
            None => {
                let names: Vec<&str> = desc
                    .cameras
                    .iter()
                    .map(|(k, _)| k.get_ref().as_str())
                    .collect();
                let help = if names.is_empty() {
                    "the scene has no named cameras (`[camera.<name>]`)".to_string()
                } else {
                    format!("the scene's cameras: {}", names.join(", "))
                };
                cx.diags.push(
                    Diagnostic::file(
                        &cx.src.path,
                        "camera",
                        format!("--camera {n}: no camera `[camera.{n}]`"),
                    )
                    .with_help(help),
                );
                (desc.camera.as_ref(), "camera".to_string())
            }
        },
    };
    let (v, kind) = chosen.map_or((&default_view, &default_kind), |c| {
        (&c.get_ref().common, &c.get_ref().kind)
    });
    let k = |s: &str| format!("{prefix}.{s}");
    let eye = cx.point(&v.position, &k("position"), Vec3::new(0.0, -4.0, 3.0));
    let target = cx.point(&v.look_at, &k("look_at"), Vec3::ZERO);
    let up = cx.direction(&v.up, &k("up"), Vec3::Z);
    let look_at = LookAt { eye, target, up };
    if (target - eye).length_squared() == 0.0 || (target - eye).cross(up).length_squared() < 1e-12 {
        let span = v
            .position
            .as_ref()
            .map(|p| p.span())
            .or(chosen.map(|c| c.span()))
            .unwrap_or(0..0);
        cx.diags.push(cx.src.at(
            span,
            prefix.as_str(),
            "the camera looks along its `up` direction (or `position` equals `look_at`)",
        ));
    }
    let fov = |cx: &mut Cx<'_>, fov| cx.range(fov, &k("fov"), 0.01, 179.0, 40.0);
    match kind {
        CameraKind::ThinLens(d) => Camera::ThinLens {
            look_at,
            fov_y_degrees: fov(cx, &d.fov),
            aperture_radius: cx.range(&d.aperture_radius, &k("aperture_radius"), 0.0, 1e6, 0.0),
            focus_distance: cx.range(
                &d.focus_distance,
                &k("focus_distance"),
                1e-6,
                1e7,
                (target - eye).length().max(1e-3),
            ),
        },
        CameraKind::Orthographic(d) => Camera::Orthographic {
            look_at,
            height: cx.range(&d.height, &k("height"), 1e-6, 1e7, 2.0),
        },
        CameraKind::Perspective(d) => Camera::Perspective {
            look_at,
            fov_y_degrees: fov(cx, &d.fov),
        },
    }
}
