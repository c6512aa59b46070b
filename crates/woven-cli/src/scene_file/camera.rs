//! `[camera]` as written.

use serde::Deserialize;

use super::Opt;

/// `[camera]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// `perspective`, `thin_lens`, `orthographic`.
    pub kind: Opt<String>,
    /// Eye position.
    pub position: Opt<[f32; 3]>,
    /// Point looked at.
    pub look_at: Opt<[f32; 3]>,
    /// Up direction.
    pub up: Opt<[f32; 3]>,
    /// Vertical field of view, degrees.
    pub fov: Opt<f32>,
    /// Lens radius (thin lens).
    pub aperture_radius: Opt<f32>,
    /// Focus distance (thin lens).
    pub focus_distance: Opt<f32>,
    /// View height (orthographic).
    pub height: Opt<f32>,
}
