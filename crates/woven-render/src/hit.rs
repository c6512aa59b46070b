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

/// A closest hit: its BVH slot, the reconstructed context and the ray offset off it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceHit {
    pub slot: u32,
    pub ctx: HitContext,
    pub material: u32,
    /// How far a ray leaving the hit starts off the surface ([`offset_scale`]).
    pub eps: f32,
}

/// The ray offset at a hit on a triangle whose vertices have largest coordinate magnitude
/// `max_coord`: `2^-19` of it, 32 units in the last place of f32 at that magnitude, about
/// ten times the rounding error bound of the barycentric hit point (`γ_7 Σ |b_i p_i|`, as in
/// pbrt). Relative to the triangle, not to the scene's extent, so a cloth's yarn-scale
/// detail keeps its offsets tiny in a large room (10 µm at 5 m from the origin) and a scene
/// renders the same at any scale.
#[inline(always)]
pub(crate) fn offset_scale(max_coord: f32) -> f32 {
    max_coord * (1.0 / 524_288.0)
}
