//! Inter-yarn shadowing: the four-step test of model.md §8 (paper §5.3, §6.3), reusing the
//! parallax machinery.
//!
//! 1. the camera-side [`YarnHit`] (from [`WeaveGeometry::resolve`] with `w = wo`) gives the depth
//!    `r` of the visible yarn point below the mesh;
//! 2. `P_Y = P_mesh − wo·r/wo_n` ([`WeaveGeometry::shadow_origin`]);
//! 3. from `P_Y` towards the light back to the mesh: on a locally flat mesh
//!    `P' = P_Y + wi·r/wi_n` ([`WeaveGeometry::visible`]); on curved meshes the renderer traces
//!    that ray to the fabric mesh itself and calls [`WeaveGeometry::visible_from`];
//! 4. parallax + mapping at `P'` with `w = wi` gives the depth `r'` of the first yarn on the light
//!    path: occluded iff `r' < r − ε_sh`; a gap means lit. Lights behind the cloth (on the other
//!    side from `wo`) are skipped (reported visible): transmission is governed by `τ`.

use super::hit::YarnHit;
use super::mapping::{MeshPoint, WeaveGeometry};
use glam::{Vec2, Vec3};

impl WeaveGeometry {
    /// Side sign of `wo` (+1 front, −1 back) at `p`.
    #[inline]
    fn side_of(p: &MeshPoint, w: Vec3) -> f32 {
        if w.dot(p.ng) < 0.0 { -1.0 } else { 1.0 }
    }

    /// Step 2: the offset `P_Y − P_mesh = −wo·(r/wo_n)` in the local frame, `r = hit.depth`
    /// (mirrored on the back side, so the offset always goes into the cloth).
    pub fn shadow_origin(&self, p: &MeshPoint, wo: Vec3, hit: &YarnHit) -> Vec3 {
        let side = Self::side_of(p, wo);
        let wo_n = (side * wo.z).max(self.params.grazing_min);
        -wo * (hit.depth / wo_n)
    }

    /// `ε_sh` in world units for a hit (`shadow_eps · min(R, R_other)`).
    #[inline]
    pub fn shadow_tolerance(&self, hit: &YarnHit) -> f32 {
        self.params.shadow_eps * hit.radius.min(hit.radius_other)
    }

    /// Steps 3–4 on a locally flat mesh: whether the light in direction `wi` (local frame, unit)
    /// reaches the camera-side yarn point `hit` found at `p` along `wo`. O(1), no allocation.
    pub fn visible(&self, p: &MeshPoint, wo: Vec3, hit: &YarnHit, wi: Vec3) -> bool {
        let side = Self::side_of(p, wo);
        if side * wi.dot(p.ng) <= 0.0 || !wi.is_finite() {
            return true;
        }
        let g = self.params.grazing_min;
        let wo_n = (side * wo.z).max(g);
        let wi_n = (side * wi.z).max(g);
        let r = hit.depth;
        // Lateral world offset from the mesh hit to P' on the mesh plane.
        let dx = -wo.x * r / wo_n + wi.x * r / wi_n;
        let dy = -wo.y * r / wo_n + wi.y * r / wi_n;
        let pu = Vec2::new(p.dpdu.x, p.dpdu.y);
        let pv = Vec2::new(p.dpdv.x, p.dpdv.y);
        let det = pu.perp_dot(pv);
        if det == 0.0 || det.is_nan() {
            return true;
        }
        let du = (dx * pv.y - dy * pv.x) / det;
        let dv = (pu.x * dy - pu.y * dx) / det;
        let p2 = MeshPoint {
            uv: p.uv + Vec2::new(du, dv),
            ..*p
        };
        self.visible_from(&p2, wi, hit)
    }

    /// Step 4 at a second mesh point `p2` supplied by the renderer (where the ray from
    /// `P_Y` towards the light meets the fabric mesh; `wi` in `p2`'s local frame): lit unless the
    /// first yarn on the light path lies above the camera-side point by more than `ε_sh`.
    pub fn visible_from(&self, p2: &MeshPoint, wi: Vec3, hit: &YarnHit) -> bool {
        !self.first_yarn_above(p2, wi, hit.depth - self.shadow_tolerance(hit))
    }
}
