//! Surface hits: the context a material sees at a ray–surface intersection.

use glam::{Vec2, Vec3};
use woven_core::Frame;
use woven_core::MeshPoint;

/// Everything a material may use at a surface hit (world space unless stated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitContext {
    /// Hit position.
    pub position: Vec3,
    /// Unit geometric normal (the triangle winding's front side).
    pub geometric_normal: Vec3,
    /// Shading frame (`n` = interpolated shading normal, `t` along `dP/dU`).
    pub frame: Frame,
    /// Texture coordinates.
    pub uv: Vec2,
    /// `dP/dU` (interpolated per-vertex tangent).
    pub dpdu: Vec3,
    /// `dP/dV` (interpolated per-vertex tangent).
    pub dpdv: Vec3,
    /// Unit direction towards the previous path vertex (camera side).
    pub wo: Vec3,
    /// Ray distance of the hit.
    pub t: f32,
    /// Instance id (the index of the instance in the order the scene's instances were added).
    pub instance: u32,
    /// Triangle index within the instance's mesh.
    pub primitive: u32,
}

impl HitContext {
    /// The woven material's view of the hit: UV, `dP/dU`, `dP/dV` and the geometric normal in
    /// the local shading frame.
    #[inline]
    pub(crate) fn mesh_point(&self) -> MeshPoint {
        let f = &self.frame;
        MeshPoint {
            uv: self.uv,
            dpdu: f.to_local(self.dpdu),
            dpdv: f.to_local(self.dpdv),
            ng: f.to_local(self.geometric_normal),
        }
    }
}

/// A closest hit: its BVH slot and the reconstructed context.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceHit {
    pub slot: u32,
    pub ctx: HitContext,
    pub material: u32,
}
