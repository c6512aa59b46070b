//! The ray–scene acceleration structure: one BVH over all instance triangles flattened into
//! world space, with a watertight ray–triangle test (Woop, Benthin and Wald 2013) on triangles
//! stored in SIMD layout. By default woven's own wide BVH: obvhs builds a binary BVH, collapsed
//! here into SoA nodes tested eight boxes at a time with AVX2 ([`BvhKind::Bvh8`], module
//! `bvh8`, chosen once when the scene is built on a CPU reporting AVX2) or four at a time with
//! SSE2 ([`BvhKind::Bvh4`], everywhere), by hand-written traversals; obvhs' CWBVH and BVH2
//! with their generic closure traversals remain selectable (reference and benchmarks). Scenes
//! of at most [`FLAT_MAX`] triangles use no hierarchy.
//!
//! Measured (callgrind, 1 thread, the Mitsuba cross-check scenes at 128² × 16 spp, same binary,
//! only the layout switched, BVH4 → BVH8): 200k-triangle sphere 2147 → 1931 instructions per
//! sample (≈ 4.0 → 2.9 node visits per closest-hit query), rough gold sphere 2071 → 1929;
//! images bit-identical. Node memory per triangle on the 200k sphere: 36 → 48 bytes (nodes
//! are half full on average).
//!
//! Measured (callgrind, 1 thread, the Mitsuba cross-check scenes at 128² × 16 spp, same binary,
//! only the layout switched): 200k-triangle sphere 3951 → 2357 instructions per sample, rough
//! gold sphere 3750 → 2478 (CWBVH → BVH4); images agree in distribution (ties between
//! triangles at exactly equal `t` may resolve differently).
//!
//! Single-ray cost (callgrind, 1 thread, 128² × 16 spp, instructions per sample, the scalar
//! path; images bit-identical): 200k-triangle sphere 1704.9 → 1566.8, rough gold sphere
//! 1705.3 → 1572.8, the quads (flat list) 1188.1 → 1149.6 (point light) and 1213.9 → 1176.2
//! (environment), the sphere on the `Bvh4` fallback 1933.9 → 1869.1. What did it, in order
//! (on the sphere): the SAH collapse of `bvh8` (−3; −7 on the gold sphere), the triangle test
//! set up at the first leaf (`traverse`: half the closest-hit and 72 % of the shadow queries
//! reach no leaf; −57), the stack length in a register (−4), unchecked node indices (−21),
//! one sign-mask test per triangle (−7; callgrind's branch model: 15 % fewer mispredictions),
//! the non-AVX2 layouts out of line (−38) and a one-byte enum tag (−8). Shadow queries cost
//! more than closest-hit ones because three quarters start on the floor (1.8 node visits) and
//! the rest on the sphere, inside every box on their leaf's path (9.2 node visits, 3.7
//! triangle tests), and 94 % are unoccluded, so no visiting order can help.
//!
//! obvhs pitfalls handled here (dependencies.md §1): closure ids are slots in
//! `primitive_indices` (triangles are stored in slot order); `−0.0` direction components are
//! cleared (`d + 0`); `tmin > 0` plus skipping the triangle the ray leaves.

mod bvh4;
mod bvh8;
mod child;
mod flat;
mod stack;
mod traverse;
mod triangle;

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};

use bvh4::{BVH4_LEAF_MAX, Bvh4};
use bvh8::Bvh8;
#[cfg(target_arch = "x86_64")]
use flat::{flat_closest_avx2, flat_occluded_avx2};
use triangle::{SoaTri, WoopRay};

/// Which BVH layout to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BvhKind {
    /// woven's own 4-wide BVH: obvhs' binary BVH (PLOC, reinsertion, SAH leaf collapse)
    /// collapsed into nodes holding four child boxes in SoA form, tested four at a time
    /// (`glam::Vec4`, SSE2 on x86-64) by a hand-written stack traversal with the watertight
    /// triangle test inlined; shadow rays stop at the first hit.
    Bvh4,
    /// woven's 8-wide BVH on CPUs with AVX2 (x86-64, detected once when the scene is built):
    /// the same binary BVH collapsed into nodes of up to eight children, tested eight boxes at a
    /// time in 256-bit registers; the same leaves, triangle test and hits as [`BvhKind::Bvh4`],
    /// about half the node visits. Without AVX2 it builds [`BvhKind::Bvh4`]. The fastest layout
    /// here.
    #[default]
    Bvh8,
    /// obvhs' compressed wide BVH (8-wide, SSE2 node tests, generic closure traversal).
    CwBvh,
    /// obvhs' binary BVH (generic closure traversal).
    Bvh2,
}

/// A triangle's bounding box, padded.
pub(super) struct PaddedTri(pub(super) Aabb);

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
    /// The same triangles laid out for the intersection test.
    soa: Vec<SoaTri>,
    /// Slot → global triangle id (index into the scene's flattened triangle list).
    pub slot_to_tri: Vec<u32>,
}

/// Scenes with at most this many triangles skip the BVH: testing every triangle costs less
/// than any traversal (one watertight test is ~50 instructions; a CWBVH root visit with its
/// node decoding is several hundred).
const FLAT_MAX: usize = 8;

/// With a plain one-byte tag (`repr(u8)`) the per-query check for [`Bvh::B8`] is one compare
/// of a byte; the niche-encoded default layout took six instructions (load, xor, test, cmov,
/// compare, branch; −8 instructions per sample on the cross-check mesh scenes).
#[repr(u8)]
enum Bvh {
    Empty,
    /// No hierarchy: every ray tests every triangle (tiny scenes); with `avx2` (the CPU
    /// supports it, decided at build) the queries run [`flat_closest_avx2`] and
    /// [`flat_occluded_avx2`].
    Flat {
        avx2: bool,
    },
    Cw(CwBvh),
    B2(Bvh2),
    B4(Bvh4),
    /// Only built when the CPU supports AVX2.
    B8(Bvh8),
}

/// Whether the CPU runs [`Bvh8`]'s AVX2 traversal.
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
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
                soa: Vec::new(),
                slot_to_tri: Vec::new(),
            };
        }
        if tris.len() <= flat_max {
            return Accel {
                bvh: Bvh::Flat { avx2: has_avx2() },
                tris: tris.to_vec(),
                soa: tris.iter().map(SoaTri::new).collect(),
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
            BvhKind::Bvh4 | BvhKind::Bvh8 => {
                let params = BvhBuildParams {
                    max_prims_per_leaf: BVH4_LEAF_MAX,
                    ..params
                };
                let b = obvhs::bvh2::builder::build_bvh2(&t, params, &mut Duration::default());
                let idx = b.primitive_indices.clone();
                let b8 = (kind == BvhKind::Bvh8 && has_avx2())
                    .then(|| Bvh8::from_bvh2(&b))
                    .flatten();
                match b8.map(Bvh::B8).or_else(|| Bvh4::from_bvh2(&b).map(Bvh::B4)) {
                    Some(wide) => (wide, idx),
                    // A leaf too large for a reference, or a tree too deep for the stack.
                    None => (Bvh::B2(b), idx),
                }
            }
        };
        let slot_tris: Vec<[Vec3A; 3]> = idx.iter().map(|&i| tris[i as usize]).collect();
        Accel {
            bvh,
            soa: slot_tris.iter().map(SoaTri::new).collect(),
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
        #[cfg_attr(not(target_arch = "x86_64"), allow(unused_mut))]
        let mut best = (tmax, 0.0f32, 0.0f32, u32::MAX);
        #[cfg(target_arch = "x86_64")]
        if let Bvh::B8(b) = &self.bvh {
            // The whole query (ray set-up included) in the AVX2 code.
            // SAFETY: `B8` is only built when the CPU supports AVX2.
            unsafe { b.closest(&self.soa, org, dir, tmin, &mut best, skip) };
            return (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2));
        }
        #[cfg(target_arch = "x86_64")]
        if let Bvh::Flat { avx2: true } = self.bvh {
            // SAFETY: `avx2` is only set when the CPU supports AVX2.
            unsafe { flat_closest_avx2(&self.soa, org, dir, tmin, &mut best, skip) };
            return (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2));
        }
        self.closest_other(org, dir, tmin, best, skip)
    }

    /// [`Accel::closest`] for the layouts other than the AVX2 ones, out of line (the obvhs
    /// traversals would otherwise be inlined into every caller of the fast paths).
    #[inline(never)]
    fn closest_other(
        &self,
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        mut best: (f32, f32, f32, u32),
        skip: u32,
    ) -> Option<(u32, f32, f32, f32)> {
        let tris = &self.soa;
        let tmax = best.0;
        if let Bvh::B4(b) = &self.bvh {
            // The traversal sets up its triangle test at the first leaf.
            b.closest(tris, org, dir, tmin, &mut best, skip);
            return (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2));
        }
        let woop = WoopRay::new(org, dir);
        match &self.bvh {
            Bvh::Empty => {}
            Bvh::Flat { .. } => {
                for (slot, tri) in tris.iter().enumerate() {
                    if slot as u32 == skip {
                        continue;
                    }
                    if let Some((t, b1, b2)) = woop.intersect_soa(tri, tmin, best.0) {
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
                    match woop.intersect_soa(&tris[slot], r.tmin, r.tmax) {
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
                    Bvh::Empty | Bvh::Flat { .. } | Bvh::B4(_) | Bvh::B8(_) => {}
                }
            }
            // Answered above (`B8` is never built without AVX2).
            Bvh::B4(_) | Bvh::B8(_) => {}
        }
        (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2))
    }

    /// True when anything (other than slot `skip`) lies in `(tmin, tmax)`.
    #[inline(always)]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, skip: u32) -> bool {
        let org = Vec3A::from(o);
        let dir = Vec3A::from(d) + Vec3A::ZERO;
        #[cfg(target_arch = "x86_64")]
        if let Bvh::B8(b) = &self.bvh {
            // SAFETY: `B8` is only built when the CPU supports AVX2.
            return unsafe { b.occluded(&self.soa, org, dir, tmin, tmax, skip) };
        }
        #[cfg(target_arch = "x86_64")]
        if let Bvh::Flat { avx2: true } = self.bvh {
            // SAFETY: `avx2` is only set when the CPU supports AVX2.
            return unsafe { flat_occluded_avx2(&self.soa, org, dir, tmin, tmax, skip) };
        }
        self.occluded_other(org, dir, tmin, tmax, skip)
    }

    /// [`Accel::occluded`] for the layouts other than the AVX2 ones, out of line.
    #[inline(never)]
    fn occluded_other(&self, org: Vec3A, dir: Vec3A, tmin: f32, tmax: f32, skip: u32) -> bool {
        let tris = &self.soa;
        if let Bvh::B4(b) = &self.bvh {
            return b.occluded(tris, org, dir, tmin, tmax, skip);
        }
        let woop = WoopRay::new(org, dir);
        let f = |r: &Ray, slot: usize| -> f32 {
            if slot as u32 == skip {
                return f32::INFINITY;
            }
            match woop.intersect_soa(&tris[slot], r.tmin, r.tmax) {
                Some((t, _, _)) => t,
                None => f32::INFINITY,
            }
        };
        // Any hit ends the traversal (`ray_traverse_miss` stops at the first `t < tmax`).
        match &self.bvh {
            Bvh::Empty => false,
            Bvh::Flat { .. } => tris.iter().enumerate().any(|(slot, tri)| {
                slot as u32 != skip && woop.intersect_soa(tri, tmin, tmax).is_some()
            }),
            Bvh::Cw(b) => !b.ray_traverse_miss(Ray::new(org, dir, tmin, tmax), f),
            Bvh::B2(b) => !b.ray_traverse_miss(Ray::new(org, dir, tmin, tmax), f),
            // Answered above (`B8` is never built without AVX2).
            Bvh::B4(_) | Bvh::B8(_) => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::triangle::tests::grid;
    use super::*;
    use woven_core::testing::Pcg32;

    /// Every BVH layout, and the flat list forced for up to `flat_max` triangles.
    fn every_layout(flat_max: usize) -> [(BvhKind, usize); 5] {
        [
            (BvhKind::CwBvh, 0),
            (BvhKind::Bvh2, 0),
            (BvhKind::Bvh4, 0),
            (BvhKind::Bvh8, 0),
            (BvhKind::CwBvh, flat_max),
        ]
    }

    #[test]
    fn negative_zero_directions_hit_in_both_layouts() {
        let tris = grid(4);
        for (kind, flat_max) in every_layout(64) {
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
        for (n, kind, flat_max) in [
            (8, BvhKind::CwBvh, 0),
            (8, BvhKind::Bvh4, 0),
            (8, BvhKind::Bvh8, 0),
            (1, BvhKind::CwBvh, 8),
        ] {
            let a = Accel::build_with(&grid(n), kind, flat_max);
            assert_eq!(matches!(a.bvh, Bvh::Flat { .. }), flat_max > 0);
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
        for (kind, flat_max) in every_layout(300) {
            let a = Accel::build_with(&tris, kind, flat_max);
            assert_eq!(matches!(a.bvh, Bvh::Flat { .. }), flat_max > 0);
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

    /// The 8-wide BVH is built on AVX2 CPUs and finds exactly the 4-wide BVH's hits (slot, `t`,
    /// barycentrics, bit for bit) and shadow answers on random rays through a dense scene:
    /// random triangles plus a finely tessellated sphere, rays with a skipped slot and a finite
    /// `tmax`, rays along the axes (zero direction components) and rays that miss.
    #[test]
    fn bvh8_finds_the_bvh4_hits_bit_for_bit() {
        let mut rng = Pcg32::new(9, 4);
        let mesh = crate::mesh::Mesh::sphere(1.0, 96, 48).unwrap();
        let mut tris: Vec<[Vec3A; 3]> = mesh
            .indices
            .iter()
            .map(|i| i.map(|k| Vec3A::from(mesh.positions[k as usize])))
            .collect();
        for _ in 0..3000 {
            let c = Vec3A::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            );
            let r = |rng: &mut Pcg32| {
                Vec3A::new(
                    rng.range(-0.2, 0.2),
                    rng.range(-0.2, 0.2),
                    rng.range(-0.2, 0.2),
                )
            };
            tris.push([c + r(&mut rng), c + r(&mut rng), c + r(&mut rng)]);
        }
        let a4 = Accel::build(&tris, BvhKind::Bvh4);
        let a8 = Accel::build(&tris, BvhKind::Bvh8);
        assert!(matches!(a4.bvh, Bvh::B4(_)));
        assert_eq!(matches!(a8.bvh, Bvh::B8(_)), has_avx2());
        // Same binary BVH underneath: the same slots.
        assert_eq!(a4.slot_to_tri, a8.slot_to_tri);
        let (mut hits, mut misses) = (0, 0);
        for k in 0..20000 {
            let o = rng.sphere() * 5.0;
            // Aimed at the scene (the sphere and the cloud around it), some rays missing.
            let target = Vec3::new(
                rng.range(-2.5, 2.5),
                rng.range(-2.5, 2.5),
                rng.range(-2.5, 2.5),
            );
            let mut d = (target - o).normalize();
            if k % 10 == 0 {
                d = [Vec3::X, Vec3::NEG_Y, Vec3::Z][k % 3];
            }
            let skip = if k % 4 == 0 {
                (k as u32 * 7919) % tris.len() as u32
            } else {
                u32::MAX
            };
            let tmax = if k % 3 == 0 {
                rng.range(0.5, 6.0)
            } else {
                f32::INFINITY
            };
            let h4 = a4.closest(o, d, 0.0, tmax, skip);
            let h8 = a8.closest(o, d, 0.0, tmax, skip);
            let bits = |h: Option<(u32, f32, f32, f32)>| {
                h.map(|(s, t, b1, b2)| (s, t.to_bits(), b1.to_bits(), b2.to_bits()))
            };
            assert_eq!(bits(h4), bits(h8), "ray {k}");
            assert_eq!(
                a4.occluded(o, d, 0.0, tmax, skip),
                a8.occluded(o, d, 0.0, tmax, skip),
                "shadow ray {k}"
            );
            assert_eq!(a8.occluded(o, d, 0.0, tmax, skip), h8.is_some());
            if h8.is_some() {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        assert!(hits > 8000 && misses > 1000, "{hits} hits, {misses} misses");
    }
    /// The flat list's AVX2 queries (used on AVX2 CPUs) and its baseline ones agree bit for bit
    /// (slot, `t`, barycentrics, shadow answers) on random rays, skipped slots and finite
    /// `tmax` included, with rays through shared edges and vertices of a grid.
    #[test]
    fn flat_list_avx2_and_baseline_queries_agree_bit_for_bit() {
        let tris = grid(2);
        let fast = Accel::build(&tris, BvhKind::default());
        let mut base = Accel::build(&tris, BvhKind::default());
        assert!(matches!(fast.bvh, Bvh::Flat { avx2 } if avx2 == has_avx2()));
        base.bvh = Bvh::Flat { avx2: false };
        let mut rng = Pcg32::new(21, 8);
        let mut hits = 0;
        for k in 0..20000 {
            // Half the rays through grid vertices and edge midpoints (multiples of 1/2).
            let target = if k % 2 == 0 {
                Vec3::new(
                    (rng.range(-2.0, 2.0)).round() * 0.5,
                    (rng.range(-2.0, 2.0)).round() * 0.5,
                    0.0,
                )
            } else {
                Vec3::new(rng.range(-1.2, 1.2), rng.range(-1.2, 1.2), 0.0)
            };
            let o = rng.sphere() * 3.0;
            let d = (target - o).normalize();
            let skip = if k % 3 == 0 { k as u32 % 8 } else { u32::MAX };
            let tmax = if k % 5 == 0 {
                rng.range(1.0, 5.0)
            } else {
                f32::INFINITY
            };
            let bits = |h: Option<(u32, f32, f32, f32)>| {
                h.map(|(s, t, b1, b2)| (s, t.to_bits(), b1.to_bits(), b2.to_bits()))
            };
            let h = bits(fast.closest(o, d, 0.0, tmax, skip));
            assert_eq!(h, bits(base.closest(o, d, 0.0, tmax, skip)), "ray {k}");
            assert_eq!(
                fast.occluded(o, d, 0.0, tmax, skip),
                base.occluded(o, d, 0.0, tmax, skip)
            );
            hits += h.is_some() as u32;
        }
        assert!(hits > 5000, "{hits} hits");
    }
}
