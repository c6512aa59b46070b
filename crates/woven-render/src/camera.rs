//! Cameras: perspective (pinhole), thin lens (depth of field) and orthographic.

use glam::{Vec2, Vec3};
use woven_core::sampling::sample_disk_concentric;

/// Where a camera is and where it looks: `eye` looking at `target`, `up` roughly up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookAt {
    /// Camera position (world).
    pub eye: Vec3,
    /// A point the camera looks at (world).
    pub target: Vec3,
    /// Up direction (world, need not be unit or orthogonal to the view direction).
    pub up: Vec3,
}

/// A camera (closed enum). The image plane's `x` grows to the right, `y` downwards; the
/// horizontal extent follows from the aspect ratio `width / height` of the render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Camera {
    /// A pinhole camera.
    Perspective {
        /// Placement.
        look_at: LookAt,
        /// Full vertical field of view in degrees, in `(0, 180)`.
        fov_y_degrees: f32,
    },
    /// A thin-lens camera: points at `focus_distance` along the view axis are sharp.
    ThinLens {
        /// Placement.
        look_at: LookAt,
        /// Full vertical field of view in degrees, in `(0, 180)`.
        fov_y_degrees: f32,
        /// Lens radius in world units (≥ 0; 0 is a pinhole).
        aperture_radius: f32,
        /// Distance of the plane in focus from the eye, world units (> 0).
        focus_distance: f32,
    },
    /// A parallel projection.
    Orthographic {
        /// Placement.
        look_at: LookAt,
        /// Height of the view in world units (> 0).
        height: f32,
    },
}

/// The camera's orthonormal basis: `right`, `up`, `forward`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CameraBasis {
    pub eye: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub forward: Vec3,
}

impl LookAt {
    /// The basis, or `None` when `eye == target` or `up` is parallel to the view direction.
    pub(crate) fn basis(&self) -> Option<CameraBasis> {
        let forward = (self.target - self.eye).try_normalize()?;
        let right = forward.cross(self.up).try_normalize()?;
        let up = right.cross(forward);
        (self.eye.is_finite()).then_some(CameraBasis {
            eye: self.eye,
            right,
            up,
            forward,
        })
    }
}

impl Camera {
    /// Placement of any camera.
    pub fn look_at(&self) -> &LookAt {
        match self {
            Camera::Perspective { look_at, .. }
            | Camera::ThinLens { look_at, .. }
            | Camera::Orthographic { look_at, .. } => look_at,
        }
    }

    /// Checks the parameters; the error text names the offending one.
    pub(crate) fn validate(&self) -> Result<(), &'static str> {
        if self.look_at().basis().is_none() {
            return Err("eye equals target, up is parallel to the view direction, or not finite");
        }
        let fov_ok = |f: f32| f.is_finite() && f > 0.0 && f < 180.0;
        match *self {
            Camera::Perspective { fov_y_degrees, .. } => {
                if !fov_ok(fov_y_degrees) {
                    return Err("fov_y_degrees must be in (0, 180)");
                }
            }
            Camera::ThinLens {
                fov_y_degrees,
                aperture_radius,
                focus_distance,
                ..
            } => {
                if !fov_ok(fov_y_degrees) {
                    return Err("fov_y_degrees must be in (0, 180)");
                }
                if !(aperture_radius.is_finite() && aperture_radius >= 0.0) {
                    return Err("aperture_radius must be finite and >= 0");
                }
                if !(focus_distance.is_finite() && focus_distance > 0.0) {
                    return Err("focus_distance must be finite and > 0");
                }
            }
            Camera::Orthographic { height, .. } => {
                if !(height.is_finite() && height > 0.0) {
                    return Err("height must be finite and > 0");
                }
            }
        }
        Ok(())
    }

    /// [`RayGenerator::generate_ray`] of this camera (tests).
    #[cfg(test)]
    pub(crate) fn generate_ray(
        &self,
        basis: &CameraBasis,
        aspect: f32,
        film: Vec2,
        u_lens: Vec2,
    ) -> (Vec3, Vec3) {
        self.prepare(basis, aspect).generate_ray(film, u_lens)
    }

    /// The camera with its per-render constants (the field-of-view tangent is computed once
    /// here instead of once per sample).
    #[inline]
    pub(crate) fn prepare(&self, basis: &CameraBasis, aspect: f32) -> RayGenerator {
        let (kind, th) = match *self {
            Camera::Perspective { fov_y_degrees, .. } => {
                (GenKind::Pinhole, (0.5 * fov_y_degrees.to_radians()).tan())
            }
            Camera::ThinLens {
                fov_y_degrees,
                aperture_radius,
                focus_distance,
                ..
            } => (
                GenKind::Lens {
                    aperture_radius,
                    focus_distance,
                },
                (0.5 * fov_y_degrees.to_radians()).tan(),
            ),
            Camera::Orthographic { height, .. } => (GenKind::Ortho { height }, 0.0),
        };
        RayGenerator {
            basis: *basis,
            aspect,
            th,
            kind,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum GenKind {
    Pinhole,
    Lens {
        aperture_radius: f32,
        focus_distance: f32,
    },
    Ortho {
        height: f32,
    },
}

/// A camera with its per-render constants (basis, aspect, `tan(fov_y / 2)`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayGenerator {
    basis: CameraBasis,
    aspect: f32,
    th: f32,
    kind: GenKind,
}

impl RayGenerator {
    /// True when [`RayGenerator::generate_ray`] reads its lens sample (thin lens only).
    #[inline]
    pub(crate) fn uses_lens(&self) -> bool {
        matches!(self.kind, GenKind::Lens { .. })
    }

    /// A primary ray `(origin, unit direction)` through the image-plane point `film` in
    /// `[0, 1]²` (`(0, 0)` top-left), with lens sample `u_lens`. Call only on a validated camera.
    #[inline(always)]
    pub(crate) fn generate_ray(&self, film: Vec2, u_lens: Vec2) -> (Vec3, Vec3) {
        let (basis, aspect, th) = (&self.basis, self.aspect, self.th);
        let sx = 2.0 * film.x - 1.0;
        let sy = 1.0 - 2.0 * film.y;
        match self.kind {
            GenKind::Pinhole => {
                let d = basis.forward + basis.right * (sx * th * aspect) + basis.up * (sy * th);
                (basis.eye, d.normalize())
            }
            GenKind::Lens {
                aperture_radius,
                focus_distance,
            } => {
                let d = basis.forward + basis.right * (sx * th * aspect) + basis.up * (sy * th);
                // Point in focus: on the plane at focus_distance along the view axis.
                let focus = basis.eye + d * focus_distance;
                let lens = sample_disk_concentric(u_lens) * aperture_radius;
                let o = basis.eye + basis.right * lens.x + basis.up * lens.y;
                (o, (focus - o).normalize())
            }
            GenKind::Ortho { height } => {
                let o = basis.eye
                    + basis.right * (sx * 0.5 * height * aspect)
                    + basis.up * (sy * 0.5 * height);
                (o, basis.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LA: LookAt = LookAt {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
    };

    #[test]
    fn centre_ray_looks_at_target_and_corners_span_fov() {
        let cam = Camera::Perspective {
            look_at: LA,
            fov_y_degrees: 90.0,
        };
        let b = LA.basis().unwrap();
        let (o, d) = cam.generate_ray(&b, 2.0, Vec2::splat(0.5), Vec2::ZERO);
        assert_eq!(o, LA.eye);
        assert!((d - Vec3::NEG_Z).length() < 1e-6);
        // Top edge centre: 45° up.
        let (_, d) = cam.generate_ray(&b, 2.0, Vec2::new(0.5, 0.0), Vec2::ZERO);
        assert!((d.y - d.z.abs()).abs() < 1e-5 && d.y > 0.0);
        // Right edge: tan = aspect.
        let (_, d) = cam.generate_ray(&b, 2.0, Vec2::new(1.0, 0.5), Vec2::ZERO);
        assert!((d.x / -d.z - 2.0).abs() < 1e-5);
    }

    #[test]
    fn thin_lens_focuses_on_the_focus_plane() {
        let cam = Camera::ThinLens {
            look_at: LA,
            fov_y_degrees: 40.0,
            aperture_radius: 0.5,
            focus_distance: 3.0,
        };
        let b = LA.basis().unwrap();
        let film = Vec2::new(0.3, 0.6);
        let mut pts = Vec::new();
        for u in [
            Vec2::new(0.1, 0.2),
            Vec2::new(0.9, 0.4),
            Vec2::new(0.5, 0.95),
        ] {
            let (o, d) = cam.generate_ray(&b, 1.0, film, u);
            let t = (3.0 - (LA.eye.z - o.z)) / -d.z;
            pts.push(o + d * t);
        }
        assert!((pts[0] - pts[1]).length() < 1e-4 && (pts[0] - pts[2]).length() < 1e-4);
        assert!(cam.validate().is_ok());
        let bad = Camera::Perspective {
            look_at: LookAt {
                target: LA.eye,
                ..LA
            },
            fov_y_degrees: 40.0,
        };
        assert!(bad.validate().is_err());
    }
}
