//! Triangle mesh of the swept tubes (rings of vertices around the centreline, flat end caps),
//! for the renderer's explicit-yarn reference mode and the CLI's OBJ export.

use super::dvec::DVec3;
use super::tubes::{ReferenceError, TubeSet};
use crate::math::f64::{cos, sin};
use crate::weave::hit::YarnFamily;
use alloc::vec::Vec;
use core::f64::consts::TAU;
use glam::{Vec2, Vec3};

/// Vertex budget of one tessellation (refused beyond, before allocating).
pub(super) const MAX_MESH_VERTICES: u64 = 1 << 26;

/// A triangle mesh of tubes. Winding is counter-clockwise seen from outside (the geometric
/// normal `(p1 − p0) × (p2 − p0)` points out of the tube).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TubeMesh {
    /// Vertex positions (world, yarn mid-plane at `z = 0`).
    pub positions: Vec<Vec3>,
    /// Unit vertex normals: the ring direction on the tube wall, `±T` on the caps.
    pub normals: Vec<Vec3>,
    /// Unit vertex tangents, ⊥ the normal: the centreline tangent `T` (`+x` for warps, `+y`
    /// for wefts, tilted by the slope) on the wall; on the caps the ring's upward axis. With
    /// the normal, what [`super::shading::tube_frame`] needs.
    pub tangents: Vec<Vec3>,
    /// Vertex UVs: the vertex projected on the mesh plane, in the mapping's UV units
    /// ([`TubeSet::uv_of`]).
    pub uvs: Vec<Vec2>,
    /// Triangles (indices into the vertex arrays).
    pub indices: Vec<[u32; 3]>,
    /// Per triangle: the yarn it belongs to (family, global id).
    pub yarn: Vec<(YarnFamily, i64)>,
}

impl TubeMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }
}

impl TubeSet {
    /// Tessellates the tubes of `tiles_x × tiles_y` pattern tiles starting at the origin:
    /// warps `0 .. tiles_y·H` over `x ∈ [0, tiles_x·W·Δ_U]`, wefts `0 .. tiles_x·W` over
    /// `y ∈ [0, tiles_y·H·Δ_V]`. Each tube gets `segments_along_per_cell` ring intervals per
    /// cell (≥ 1) and `segments_around` vertices per ring (≥ 3), and a flat cap at both ends.
    ///
    /// Ring vertices lie at exactly the tube radius from their centreline point, in the plane
    /// ⊥ the tangent. Where a ring reaches past the centreline's radius of curvature (under a
    /// crest, over a trough of touching yarns) it folds *inside* the union of tubes, so the
    /// outermost surface — what a ray meets first — is the union's boundary up to the chord
    /// error.
    pub fn tessellate(
        &self,
        tiles_x: u32,
        tiles_y: u32,
        segments_along_per_cell: u32,
        segments_around: u32,
    ) -> Result<TubeMesh, ReferenceError> {
        let (h, w) = self.pattern_size();
        for (name, v, min) in [
            ("tiles_x", tiles_x, 1),
            ("tiles_y", tiles_y, 1),
            ("segments_along_per_cell", segments_along_per_cell, 1),
            ("segments_around", segments_around, 3),
        ] {
            if v < min {
                return Err(ReferenceError::NotPositive {
                    name,
                    value: v as f64,
                });
            }
        }
        let warps = tiles_y as u64 * h as u64;
        let wefts = tiles_x as u64 * w as u64;
        let warp_rings = wefts * segments_along_per_cell as u64 + 1;
        let weft_rings = warps * segments_along_per_cell as u64 + 1;
        let around = segments_around as u64;
        // Wall rings plus two caps (ring copy + centre) per tube.
        let per_tube = |rings: u64| rings * around + 2 * (around + 1);
        let requested = warps
            .saturating_mul(per_tube(warp_rings))
            .saturating_add(wefts.saturating_mul(per_tube(weft_rings)));
        let max = MAX_MESH_VERTICES.min(u32::MAX as u64);
        if requested > max {
            return Err(ReferenceError::TooManyVertices { requested, max });
        }
        let tris = warps * (2 * (warp_rings - 1) * around + 2 * around)
            + wefts * (2 * (weft_rings - 1) * around + 2 * around);
        let mut mesh = TubeMesh {
            positions: Vec::with_capacity(requested as usize),
            normals: Vec::with_capacity(requested as usize),
            tangents: Vec::with_capacity(requested as usize),
            uvs: Vec::with_capacity(requested as usize),
            indices: Vec::with_capacity(tris as usize),
            yarn: Vec::with_capacity(tris as usize),
        };
        for i in 0..warps as i64 {
            self.push_tube(
                &mut mesh,
                YarnFamily::Warp,
                i,
                warp_rings,
                segments_along_per_cell,
                segments_around,
            );
        }
        for j in 0..wefts as i64 {
            self.push_tube(
                &mut mesh,
                YarnFamily::Weft,
                j,
                weft_rings,
                segments_along_per_cell,
                segments_around,
            );
        }
        Ok(mesh)
    }

    /// Appends one tube: `rings` rings of `around` vertices plus two caps.
    fn push_tube(
        &self,
        mesh: &mut TubeMesh,
        family: YarnFamily,
        id: i64,
        rings: u64,
        per_cell: u32,
        around: u32,
    ) {
        let (spacing, lateral_spacing, radius) = match family {
            YarnFamily::Warp => (self.du, self.dv, self.rw),
            YarnFamily::Weft => (self.dv, self.du, self.rf),
        };
        let lateral = (id as f64 + 0.5) * lateral_spacing;
        // Ring basis: e1 ⊥ T in the yarn's vertical plane (upwards), e2 horizontal, chosen so
        // that T × e2 = e1 (outward winding below).
        let frame = |xi: f64| -> (DVec3, DVec3, DVec3, DVec3) {
            let (h, h1) = self.centreline(family, id, xi);
            match family {
                YarnFamily::Warp => (
                    DVec3::new(xi, lateral, h),
                    DVec3::new(1.0, 0.0, h1).normalize(),
                    DVec3::new(-h1, 0.0, 1.0).normalize(),
                    DVec3::Y,
                ),
                YarnFamily::Weft => (
                    DVec3::new(lateral, xi, h),
                    DVec3::new(0.0, 1.0, h1).normalize(),
                    DVec3::new(0.0, -h1, 1.0).normalize(),
                    DVec3::NEG_X,
                ),
            }
        };
        let n_around = around as usize;
        let dphi = TAU / around as f64;
        let base = mesh.positions.len() as u32;
        let step = spacing / per_cell as f64;
        let push = |mesh: &mut TubeMesh, p: DVec3, n: DVec3, t: DVec3| {
            let p = p.as_vec3();
            mesh.positions.push(p);
            mesh.normals.push(n.as_vec3());
            mesh.tangents.push(t.as_vec3());
            mesh.uvs.push(self.uv_of(p));
        };
        for k in 0..rings {
            let (c, t, e1, e2) = frame(k as f64 * step);
            for m in 0..n_around {
                let phi = m as f64 * dphi;
                let dir = e1 * cos(phi) + e2 * sin(phi);
                push(mesh, c + dir * radius, dir, t);
            }
        }
        let a = around;
        for k in 0..(rings - 1) as u32 {
            for m in 0..a {
                let m1 = (m + 1) % a;
                let v00 = base + k * a + m;
                let v10 = base + (k + 1) * a + m;
                let v01 = base + k * a + m1;
                let v11 = base + (k + 1) * a + m1;
                mesh.indices.push([v00, v10, v01]);
                mesh.indices.push([v10, v11, v01]);
                mesh.yarn.push((family, id));
                mesh.yarn.push((family, id));
            }
        }
        // Caps: start (normal −T), end (normal +T).
        for (xi, sign) in [(0.0, -1.0), ((rings - 1) as f64 * step, 1.0)] {
            let (c, t, e1, e2) = frame(xi);
            let n = t * sign;
            let centre = mesh.positions.len() as u32;
            push(mesh, c, n, e1);
            for m in 0..n_around {
                let phi = m as f64 * dphi;
                push(mesh, c + (e1 * cos(phi) + e2 * sin(phi)) * radius, n, e1);
            }
            for m in 0..a {
                let v0 = centre + 1 + m;
                let v1 = centre + 1 + (m + 1) % a;
                // e_m × e_{m+1} points along −T.
                let tri = if sign < 0.0 {
                    [centre, v0, v1]
                } else {
                    [centre, v1, v0]
                };
                mesh.indices.push(tri);
                mesh.yarn.push((family, id));
            }
        }
    }
}
