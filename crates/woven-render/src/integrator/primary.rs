//! The record of what a camera ray saw at its first surface, for the AOVs.

use glam::Vec3;

/// What the camera ray saw at its first non-null surface (for the AOVs).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Primary {
    pub hit: bool,
    pub albedo: Vec3,
    pub normal: Vec3,
    pub depth: f32,
    pub uv: glam::Vec2,
    /// Woven debug values at the first scattering vertex (zero elsewhere).
    pub woven: WovenDebug,
    /// 1 when the camera ray crossed a woven yarn gap before its first scattering vertex.
    pub gap: f32,
}

/// The woven material's debug views at the first scattering vertex.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WovenDebug {
    pub yarn_normal: Vec3,
    pub family: f32,
    pub yarn_id: f32,
    pub s: f32,
    pub tau: f32,
    pub uv_offset: glam::Vec2,
}
