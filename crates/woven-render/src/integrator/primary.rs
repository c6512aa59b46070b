//! The record of what a camera ray saw at its first surface, for the AOVs.

use glam::Vec3;

use crate::bsdf::HitBsdf;
use crate::film::Aov;
use crate::hit::HitContext;
use crate::material::BsdfAtHit;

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
    /// Records the first scattering vertex, with BSDF `bh` at `ctx`, `depth` along the path.
    #[inline(always)]
    pub(crate) fn record_scatter(&mut self, bh: &BsdfAtHit<'_>, ctx: &HitContext, depth: f32) {
        let (n, woven) = match &bh.bsdf {
            HitBsdf::Woven(y) => {
                let debug = WovenDebug {
                    yarn_normal: bh.frame.to_world(y.normal()),
                    family: match y.family() {
                        woven_core::YarnFamily::Warp => 1.0,
                        woven_core::YarnFamily::Weft => 2.0,
                    },
                    yarn_id: y.yarn_id() as f32,
                    s: y.s(),
                    tau: y.attenuation(),
                    uv_offset: y.uv_offset(),
                };
                (bh.frame.to_world(y.frame().n), debug)
            }
            _ => (bh.frame.n, WovenDebug::default()),
        };
        *self = Primary {
            hit: true,
            albedo: bh.bsdf.albedo().unwrap_or(Vec3::ZERO),
            normal: if n.dot(ctx.wo) < 0.0 { -n } else { n },
            depth,
            uv: ctx.uv,
            woven,
            gap: self.gap,
        };
    }

    /// Records an emitter met first, at `ctx`, `depth` along the path.
    #[inline(always)]
    pub(crate) fn record_emitter(&mut self, ctx: &HitContext, depth: f32) {
        *self = Primary {
            hit: true,
            albedo: Vec3::ZERO,
            normal: ctx.geometric_normal * ctx.geometric_normal.dot(ctx.wo).signum(),
            depth,
            uv: ctx.uv,
            ..*self
        };
    }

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
