//! `units`: the length unit a scene's numbers are in. The scene is built in metres whatever the
//! file's unit: every length the file gives (positions, sizes, radii, translations, mesh
//! vertices through the shape transform, the lens) is multiplied by the unit's length in
//! metres, so light falloff, the physical yarn density and the ray offsets mean the same in a
//! scene written in centimetres as in one written in metres. Intensities (W/sr), irradiance
//! (W/m²) and radiance are per steradian and per square metre and are not scaled.

use glam::{Affine3A, Vec3};
use woven_render::{Camera, Light};

use super::Cx;
use crate::diag::suggest;
use crate::scene_file::SceneDesc;

/// The accepted units and their length in metres.
pub const UNITS: [(&str, f32); 4] = [("m", 1.0), ("cm", 0.01), ("mm", 0.001), ("in", 0.0254)];

/// Metres per scene unit (`units`, default `m`).
pub(super) fn metres_per_unit(cx: &mut Cx<'_>, desc: &SceneDesc) -> f32 {
    let Some(u) = &desc.units else {
        return 1.0;
    };
    if let Some((_, m)) = UNITS.iter().find(|(n, _)| n == u.get_ref()) {
        return *m;
    }
    let names: Vec<&str> = UNITS.iter().map(|(n, _)| *n).collect();
    cx.err_help(
        u,
        "units",
        format!("unknown length unit `{}`", u.get_ref()),
        suggest(u.get_ref(), &names).replace("valid keys", "units"),
    );
    1.0
}

/// A length in metres per `per` for a density (`mm`, `cm`, `m`, `in`); `None` if unknown.
pub(super) fn unit_length(name: &str) -> Option<f32> {
    UNITS.iter().find(|(n, _)| *n == name).map(|(_, m)| *m)
}

/// An instance transform of the file, in metres.
pub(super) fn scale_transform(xf: Affine3A, m: f32) -> Affine3A {
    if m == 1.0 {
        return xf;
    }
    Affine3A::from_scale(Vec3::splat(m)) * xf
}

/// The camera of the file, in metres.
pub(super) fn scale_camera(c: Camera, m: f32) -> Camera {
    if m == 1.0 {
        return c;
    }
    match c {
        Camera::Perspective {
            look_at,
            fov_y_degrees,
        } => Camera::Perspective {
            look_at: look_at_scaled(look_at, m),
            fov_y_degrees,
        },
        Camera::ThinLens {
            look_at,
            fov_y_degrees,
            aperture_radius,
            focus_distance,
        } => Camera::ThinLens {
            look_at: look_at_scaled(look_at, m),
            fov_y_degrees,
            aperture_radius: aperture_radius * m,
            focus_distance: focus_distance * m,
        },
        Camera::Orthographic { look_at, height } => Camera::Orthographic {
            look_at: look_at_scaled(look_at, m),
            height: height * m,
        },
    }
}

fn look_at_scaled(l: woven_render::LookAt, m: f32) -> woven_render::LookAt {
    woven_render::LookAt {
        eye: l.eye * m,
        target: l.target * m,
        up: l.up,
    }
}

/// A light of the file, in metres.
pub(super) fn scale_light(l: Light, m: f32) -> Light {
    if m == 1.0 {
        return l;
    }
    match l {
        Light::Point {
            position,
            intensity,
        } => Light::Point {
            position: position * m,
            intensity,
        },
        Light::Spot {
            position,
            direction,
            intensity,
            cone_angle_degrees,
            falloff_start_degrees,
        } => Light::Spot {
            position: position * m,
            direction,
            intensity,
            cone_angle_degrees,
            falloff_start_degrees,
        },
        d @ Light::Directional { .. } => d,
    }
}
