//! The ray–scene acceleration structure: one obvhs BVH (CWBVH or BVH2) over all instance
//! triangles flattened into world space, with a watertight ray–triangle test (Woop, Benthin
//! and Wald 2013) in the traversal closure.
//!
//! obvhs pitfalls handled here (dependencies.md §1): closure ids are slots in
//! `primitive_indices` (triangles are stored in slot order); `−0.0` direction components are
//! cleared (`d + 0`); `tmin > 0` plus skipping the triangle the ray leaves.

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;

/// Which obvhs BVH layout to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BvhKind {
    /// Compressed wide BVH (8-wide, SSE2 node tests): faster shadow rays (dependencies.md §1).
    #[default]
    CwBvh,
    /// Binary BVH.
    Bvh2,
}

/// Per-ray constants of the watertight test.
#[derive(Clone, Copy)]
pub(crate) struct WoopRay {
    org: Vec3A,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl WoopRay {
    #[inline]
    pub fn new(org: Vec3A, dir: Vec3A) -> WoopRay {
        let a = dir.abs();
        let kz = if a.x > a.y {
            if a.x > a.z { 0 } else { 2 }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / dir[kz];
        WoopRay {
            org,
            kx,
            ky,
            kz,
            sx: dir[kx] * sz,
            sy: dir[ky] * sz,
            sz,
        }
    }

    /// `(t, b1, b2)` of the hit with `p = (1−b1−b2) v0 + b1 v1 + b2 v2`, if `tmin < t < tmax`.
    #[inline]
    pub fn intersect(&self, v: &[Vec3A; 3], tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
        let a = v[0] - self.org;
        let b = v[1] - self.org;
        let c = v[2] - self.org;
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut w = bx * ay - by * ax;
        let mut vv = ax * cy - ay * cx;
        if u == 0.0 || vv == 0.0 || w == 0.0 {
            // Edge case: recompute in double precision.
            let (ax, ay, bx, by, cx, cy) =
                (ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64);
            u = (cx * by - cy * bx) as f32;
            vv = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + vv + w;
        if det == 0.0 {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + vv * bz + w * cz;
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t > tmin && t < tmax) {
            return None;
        }
        // u weights v0, vv weights v1, w weights v2.
        Some((t, vv * inv, w * inv))
    }
}

/// The BVH and the triangles in slot order.
pub(crate) struct Accel {
    bvh: Bvh,
    /// World-space triangles in BVH slot order.
    pub tris: Vec<[Vec3A; 3]>,
    /// Slot → global triangle id (index into the scene's flattened triangle list).
    pub slot_to_tri: Vec<u32>,
}

enum Bvh {
    Empty,
    Cw(CwBvh),
    B2(Bvh2),
}

impl Accel {
    pub fn build(tris: &[[Vec3A; 3]], kind: BvhKind) -> Accel {
        if tris.is_empty() {
            return Accel {
                bvh: Bvh::Empty,
                tris: Vec::new(),
                slot_to_tri: Vec::new(),
            };
        }
        let t: Vec<Triangle> = tris
            .iter()
            .map(|v| Triangle {
                v0: v[0],
                v1: v[1],
                v2: v[2],
            })
            .collect();
        let params = BvhBuildParams::medium_build();
        let (bvh, idx) = match kind {
            BvhKind::CwBvh => {
                let b = obvhs::cwbvh::builder::build_cwbvh_from_tris(
                    &t,
                    params,
                    &mut Duration::default(),
                );
                let idx = b.primitive_indices.clone();
                (Bvh::Cw(b), idx)
            }
            BvhKind::Bvh2 => {
                let b = obvhs::bvh2::builder::build_bvh2_from_tris(
                    &t,
                    params,
                    &mut Duration::default(),
                );
                let idx = b.primitive_indices.clone();
                (Bvh::B2(b), idx)
            }
        };
        let slot_tris = idx.iter().map(|&i| tris[i as usize]).collect();
        Accel {
            bvh,
            tris: slot_tris,
            slot_to_tri: idx,
        }
    }

    /// Closest hit in `(tmin, tmax)`, skipping slot `skip`: `(slot, t, b1, b2)`.
    #[inline]
    pub fn closest(
        &self,
        o: Vec3,
        d: Vec3,
        tmin: f32,
        tmax: f32,
        skip: u32,
    ) -> Option<(u32, f32, f32, f32)> {
        let org = Vec3A::from(o);
        let dir = Vec3A::from(d) + Vec3A::ZERO;
        let ray = Ray::new(org, dir, tmin, tmax);
        let woop = WoopRay::new(org, dir);
        let mut hit = RayHit::none();
        let mut best = (tmax, 0.0f32, 0.0f32, u32::MAX);
        let tris = &self.tris;
        let mut f = |r: &Ray, slot: usize| -> f32 {
            if slot as u32 == skip {
                return f32::INFINITY;
            }
            match woop.intersect(&tris[slot], r.tmin, r.tmax.min(best.0)) {
                Some((t, b1, b2)) => {
                    best = (t, b1, b2, slot as u32);
                    t
                }
                None => f32::INFINITY,
            }
        };
        let found = match &self.bvh {
            Bvh::Empty => false,
            Bvh::Cw(b) => b.ray_traverse(ray, &mut hit, &mut f),
            Bvh::B2(b) => b.ray_traverse(ray, &mut hit, &mut f),
        };
        if found && best.3 != u32::MAX {
            Some((best.3, best.0, best.1, best.2))
        } else {
            None
        }
    }

    /// True when anything (other than slot `skip`) lies in `(tmin, tmax)`.
    #[inline]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, skip: u32) -> bool {
        let org = Vec3A::from(o);
        let dir = Vec3A::from(d) + Vec3A::ZERO;
        let ray = Ray::new(org, dir, tmin, tmax);
        let woop = WoopRay::new(org, dir);
        let tris = &self.tris;
        let f = |r: &Ray, slot: usize| -> f32 {
            if slot as u32 == skip {
                return f32::INFINITY;
            }
            match woop.intersect(&tris[slot], r.tmin, r.tmax) {
                Some((t, _, _)) => t,
                None => f32::INFINITY,
            }
        };
        let visible = match &self.bvh {
            Bvh::Empty => true,
            Bvh::Cw(b) => b.ray_traverse_miss(ray, f),
            Bvh::B2(b) => b.ray_traverse_miss(ray, f),
        };
        !visible
    }
}
