//! The record of what a camera ray saw at its first surface, for the AOVs.

use glam::Vec3;

use crate::film::Aov;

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

impl Primary {
    /// The value of AOV `a` for this record (the first `a.channels()` entries are used).
    #[inline]
    pub(crate) fn aov(&self, a: Aov) -> [f32; 3] {
        match a {
            Aov::Albedo => self.albedo.to_array(),
            Aov::Normal => self.normal.to_array(),
            Aov::Depth => [self.depth, 0.0, 0.0],
            Aov::Uv => [self.uv.x, self.uv.y, 0.0],
            Aov::YarnNormal => self.woven.yarn_normal.to_array(),
            Aov::YarnFamily => [self.woven.family, 0.0, 0.0],
            Aov::YarnId => [self.woven.yarn_id, 0.0, 0.0],
            Aov::LateralPhase => [self.woven.s, 0.0, 0.0],
            Aov::Attenuation => [self.woven.tau, 0.0, 0.0],
            Aov::GapMask => [self.gap, 0.0, 0.0],
            Aov::UvOffset => [self.woven.uv_offset.x, self.woven.uv_offset.y, 0.0],
        }
    }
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
