//! The ray–scene acceleration structure: one obvhs BVH (CWBVH or BVH2) over all instance
//! triangles flattened into world space, with a watertight ray–triangle test (Woop, Benthin
//! and Wald 2013) in the traversal closure.
//!
//! obvhs pitfalls handled here (dependencies.md §1): closure ids are slots in
//! `primitive_indices` (triangles are stored in slot order); `−0.0` direction components are
//! cleared (`d + 0`); `tmin > 0` plus skipping the triangle the ray leaves.

use std::time::Duration;

use glam::{Mat3A, Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};

/// Which obvhs BVH layout to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BvhKind {
    /// Compressed wide BVH (8-wide, SSE2 node tests): faster shadow rays (dependencies.md §1).
    #[default]
    CwBvh,
    /// Binary BVH.
    Bvh2,
}

/// Per-ray constants of the watertight test (Woop, Benthin and Wald 2013): the ray origin and
/// the shear that maps the ray to the `+z` axis of a permuted frame (largest direction
/// component as `z`), stored as one matrix so the per-triangle work is index-free SIMD.
#[derive(Clone, Copy)]
pub(crate) struct WoopRay {
    org: Vec3A,
    shear: Mat3A,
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
        // Swap to keep the winding (and so the sign convention of the edge functions).
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / dir[kz];
        let (sx, sy) = (dir[kx] * sz, dir[ky] * sz);
        let e = |k: usize| Vec3A::AXES[k];
        // Rows: x' = v[kx] − sx v[kz], y' = v[ky] − sy v[kz], z' = sz v[kz].
        let rows = [e(kx) - e(kz) * sx, e(ky) - e(kz) * sy, e(kz) * sz];
        WoopRay {
            org,
            shear: Mat3A::from_cols(rows[0], rows[1], rows[2]).transpose(),
        }
    }

    /// `(t, b1, b2)` of the hit with `p = (1−b1−b2) v0 + b1 v1 + b2 v2`, if `tmin < t < tmax`.
    #[inline]
    pub fn intersect(&self, v: &[Vec3A; 3], tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
        let a = self.shear * (v[0] - self.org);
        let b = self.shear * (v[1] - self.org);
        let c = self.shear * (v[2] - self.org);
        let mut u = c.x * b.y - c.y * b.x;
        let mut vv = a.x * c.y - a.y * c.x;
        let mut w = b.x * a.y - b.y * a.x;
        if u == 0.0 || vv == 0.0 || w == 0.0 {
            // On an edge in single precision: decide in double precision (watertight).
            let (ax, ay, bx, by, cx, cy) = (
                a.x as f64, a.y as f64, b.x as f64, b.y as f64, c.x as f64, c.y as f64,
            );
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
        let inv = 1.0 / det;
        let t = (u * a.z + vv * b.z + w * c.z) * inv;
        if !(t > tmin && t < tmax) {
            return None;
        }
        // u weights v0, vv weights v1, w weights v2.
        Some((t, vv * inv, w * inv))
    }
}

/// A triangle's bounding box, padded.
struct PaddedTri(Aabb);

impl Boundable for PaddedTri {
    fn aabb(&self) -> Aabb {
        self.0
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

/// Scenes with at most this many triangles skip the BVH: testing every triangle costs less
/// than any traversal (one watertight test is ~50 instructions; a CWBVH root visit with its
/// node decoding is several hundred).
const FLAT_MAX: usize = 8;

enum Bvh {
    Empty,
    /// No hierarchy: every ray tests every triangle (tiny scenes).
    Flat,
    Cw(CwBvh),
    B2(Bvh2),
}

impl Accel {
    pub fn build(tris: &[[Vec3A; 3]], kind: BvhKind) -> Accel {
        Accel::build_with(tris, kind, FLAT_MAX)
    }

    /// [`Accel::build`] with the flat-list threshold as a parameter (tests force either path).
    pub(crate) fn build_with(tris: &[[Vec3A; 3]], kind: BvhKind, flat_max: usize) -> Accel {
        if tris.is_empty() {
            return Accel {
                bvh: Bvh::Empty,
                tris: Vec::new(),
                slot_to_tri: Vec::new(),
            };
        }
        if tris.len() <= flat_max {
            return Accel {
                bvh: Bvh::Flat,
                tris: tris.to_vec(),
                slot_to_tri: (0..tris.len() as u32).collect(),
            };
        }
        // obvhs' slab test is not conservative: a ray crossing a flat (zero-thickness) box
        // exactly on the boundary between two leaves can miss both. Pad every triangle box by a
        // few ulps of the scene's extent (Ize 2013 makes the same point for the traversal).
        let extent = tris
            .iter()
            .flat_map(|t| t.iter())
            .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
        let pad = Vec3A::splat(4e-6 * (1.0 + extent));
        let t: Vec<PaddedTri> = tris
            .iter()
            .map(|v| {
                let mn = v[0].min(v[1]).min(v[2]) - pad;
                let mx = v[0].max(v[1]).max(v[2]) + pad;
                PaddedTri(Aabb::new(mn, mx))
            })
            .collect();
        let params = BvhBuildParams::medium_build();
        let (bvh, idx) = match kind {
            BvhKind::CwBvh => {
                let b = obvhs::cwbvh::builder::build_cwbvh(&t, params, &mut Duration::default());
                let idx = b.primitive_indices.clone();
                (Bvh::Cw(b), idx)
            }
            BvhKind::Bvh2 => {
                let b = obvhs::bvh2::builder::build_bvh2(&t, params, &mut Duration::default());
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
        let woop = WoopRay::new(org, dir);
        let tris = &self.tris;
        let mut best = (tmax, 0.0f32, 0.0f32, u32::MAX);
        match &self.bvh {
            Bvh::Empty => {}
            Bvh::Flat => {
                for (slot, tri) in tris.iter().enumerate() {
                    if slot as u32 == skip {
                        continue;
                    }
                    if let Some((t, b1, b2)) = woop.intersect(tri, tmin, best.0) {
                        best = (t, b1, b2, slot as u32);
                    }
                }
            }
            Bvh::Cw(_) | Bvh::B2(_) => {
                let ray = Ray::new(org, dir, tmin, tmax);
                let mut hit = RayHit::none();
                // obvhs lowers `tmax` to every returned `t`, so the test sees the closest so far.
                // Passed by value (not `&mut f`) so the test inlines into the traversal loop.
                let best = &mut best;
                let f = |r: &Ray, slot: usize| -> f32 {
                    if slot as u32 == skip {
                        return f32::INFINITY;
                    }
                    match woop.intersect(&tris[slot], r.tmin, r.tmax) {
                        Some((t, b1, b2)) => {
                            *best = (t, b1, b2, slot as u32);
                            t
                        }
                        None => f32::INFINITY,
                    }
                };
                match &self.bvh {
                    Bvh::Cw(b) => {
                        b.ray_traverse(ray, &mut hit, f);
                    }
                    Bvh::B2(b) => {
                        b.ray_traverse(ray, &mut hit, f);
                    }
                    Bvh::Empty | Bvh::Flat => {}
                }
            }
        }
        (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2))
    }

    /// True when anything (other than slot `skip`) lies in `(tmin, tmax)`.
    #[inline]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, skip: u32) -> bool {
        let org = Vec3A::from(o);
        let dir = Vec3A::from(d) + Vec3A::ZERO;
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
        // Any hit ends the traversal (`ray_traverse_miss` stops at the first `t < tmax`).
        match &self.bvh {
            Bvh::Empty => false,
            Bvh::Flat => tris.iter().enumerate().any(|(slot, tri)| {
                slot as u32 != skip && woop.intersect(tri, tmin, tmax).is_some()
            }),
            Bvh::Cw(b) => !b.ray_traverse_miss(Ray::new(org, dir, tmin, tmax), f),
            Bvh::B2(b) => !b.ray_traverse_miss(Ray::new(org, dir, tmin, tmax), f),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use woven_core::testing::Pcg32;

    fn grid(n: usize) -> Vec<[Vec3A; 3]> {
        // A z = 0 grid of 2n² triangles over [−1, 1]² sharing edges and vertices.
        let mut t = Vec::new();
        let p = |i: usize, j: usize| {
            Vec3A::new(
                -1.0 + 2.0 * i as f32 / n as f32,
                -1.0 + 2.0 * j as f32 / n as f32,
                0.0,
            )
        };
        for j in 0..n {
            for i in 0..n {
                t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
            }
        }
        t
    }

    #[test]
    fn negative_zero_directions_hit_in_both_layouts() {
        let tris = grid(4);
        for (kind, flat_max) in [
            (BvhKind::CwBvh, 0),
            (BvhKind::Bvh2, 0),
            (BvhKind::CwBvh, 64),
        ] {
            let a = Accel::build_with(&tris, kind, flat_max);
            // -Vec3::Z is (-0.0, -0.0, -1.0).
            let d = -Vec3::Z;
            assert!(d.x.is_sign_negative());
            let h = a.closest(Vec3::new(0.1, 0.2, 1.0), d, 0.0, f32::INFINITY, u32::MAX);
            assert!(h.is_some(), "{kind:?} missed a -0.0 ray");
            assert!((h.unwrap().1 - 1.0).abs() < 1e-6);
            assert!(a.occluded(Vec3::new(0.1, 0.2, 1.0), d, 0.0, 2.0, u32::MAX));
        }
    }

    #[test]
    fn watertight_on_shared_edges_and_vertices() {
        // Rays through grid vertices and edge midpoints must hit exactly once-closest.
        for (n, flat_max) in [(8, 0), (1, 8)] {
            let a = Accel::build_with(&grid(n), BvhKind::CwBvh, flat_max);
            assert_eq!(matches!(a.bvh, Bvh::Flat), flat_max > 0);
            for j in 0..=2 * n {
                for i in 0..=2 * n {
                    let x = -1.0 + i as f32 / n as f32;
                    let y = -1.0 + j as f32 / n as f32;
                    if x.abs() >= 1.0 || y.abs() >= 1.0 {
                        continue;
                    }
                    let o = Vec3::new(x, y, 1.0);
                    assert!(
                        a.closest(o, Vec3::NEG_Z, 0.0, f32::INFINITY, u32::MAX)
                            .is_some(),
                        "leak at ({x}, {y})"
                    );
                    // And an oblique ray through the same point.
                    let d = Vec3::new(0.3, -0.2, -1.0).normalize();
                    let o2 = Vec3::new(x, y, 0.0) - d * 2.0;
                    let w = WoopRay::new(Vec3A::from(o2), Vec3A::from(d));
                    let brute = grid(n)
                        .iter()
                        .filter(|t| w.intersect(t, 0.0, f32::INFINITY).is_some())
                        .count();
                    assert!(brute >= 1, "woop leak at ({x}, {y})");
                    assert!(
                        a.closest(o2, d, 0.0, f32::INFINITY, u32::MAX).is_some(),
                        "bvh leak at ({x}, {y})"
                    );
                }
            }
        }
    }

    #[test]
    fn bvh_agrees_with_brute_force_and_barycentrics_reproduce_the_point() {
        let mut rng = Pcg32::new(5, 1);
        let mut tris = Vec::new();
        for _ in 0..300 {
            let c = Vec3A::new(
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
            );
            let r = |rng: &mut Pcg32| {
                Vec3A::new(
                    rng.range(-0.3, 0.3),
                    rng.range(-0.3, 0.3),
                    rng.range(-0.3, 0.3),
                )
            };
            tris.push([c + r(&mut rng), c + r(&mut rng), c + r(&mut rng)]);
        }
        // The two layouts, and the flat list (forced on the same triangles).
        for (kind, flat_max) in [
            (BvhKind::CwBvh, 0),
            (BvhKind::Bvh2, 0),
            (BvhKind::CwBvh, 300),
        ] {
            let a = Accel::build_with(&tris, kind, flat_max);
            assert_eq!(matches!(a.bvh, Bvh::Flat), flat_max > 0);
            for _ in 0..2000 {
                let o = rng.sphere() * 4.0;
                let d = (rng.sphere() - o * 0.2).normalize();
                let w = WoopRay::new(Vec3A::from(o), Vec3A::from(d));
                let brute = tris
                    .iter()
                    .filter_map(|t| w.intersect(t, 0.0, f32::INFINITY).map(|h| h.0))
                    .fold(f32::INFINITY, f32::min);
                let h = a.closest(o, d, 0.0, f32::INFINITY, u32::MAX);
                match h {
                    None => assert!(brute.is_infinite()),
                    Some((slot, t, b1, b2)) => {
                        assert_eq!(t, brute);
                        let v = a.tris[slot as usize];
                        let p = v[0] * (1.0 - b1 - b2) + v[1] * b1 + v[2] * b2;
                        let q = Vec3A::from(o + d * t);
                        assert!((p - q).length() < 1e-4, "{p} vs {q}");
                    }
                }
                assert_eq!(
                    a.occluded(o, d, 0.0, f32::INFINITY, u32::MAX),
                    brute.is_finite()
                );
            }
        }
    }
}
