//! The ray–scene acceleration structure: one BVH over all instance triangles flattened into
//! world space. obvhs builds a binary BVH (PLOC, reinsertion, SAH leaf collapse), collapsed here
//! into nodes of up to eight children whose boxes are tested at once; leaves hold at most two
//! triangles, stored in slot order in SIMD layout for the watertight ray–triangle test (Woop,
//! Benthin and Wald 2013). Closest-hit queries visit the nearest child first and skip what lies
//! beyond the closest hit so far; shadow queries stop at the first hit.
//!
//! The traversals are written once ([`bvh`]) and compiled twice: for CPUs with AVX2 (detected
//! when the scene is built), where a node's eight boxes are tested in 256-bit registers, and
//! for every other CPU, where the same test runs in two halves of four lanes. Both give the same
//! bits.
//!
//! Every query skips one slot (the triangle a ray leaves) and accepts only hits with `t > tmin`
//! (strictly), so that a ray cannot hit the surface it starts on; a `−0.0` direction component
//! is made `+0.0` first, so that both zeros take the same path through the box and triangle
//! tests.

mod build;
mod bvh;
mod child;
mod node;
mod stack;
mod triangle;

use glam::{Vec3, Vec3A};

use bvh::{Bvh, Query};
use child::LEAF_MAX_FIRST;

/// The BVH and the triangles in slot order.
pub(crate) struct Accel {
    bvh: Bvh,
    /// World-space triangles in BVH slot order.
    pub tris: Vec<[Vec3A; 3]>,
    /// Slot → global triangle id (index into the scene's flattened triangle list).
    pub slot_to_tri: Vec<u32>,
    /// The CPU runs AVX2 (always false off x86-64): the traversals are the ones compiled for it.
    avx2: bool,
}

/// Whether the CPU supports AVX2 (decided once per scene).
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

/// [`Bvh::closest`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn closest_avx2(bvh: &Bvh, q: &Query, best: &mut (f32, f32, f32, u32)) {
    bvh.closest::<node::NodeRay8>(q, best);
}

/// [`Bvh::occluded`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn occluded_avx2(bvh: &Bvh, q: &Query, tmax: f32) -> bool {
    bvh.occluded::<node::NodeRay8>(q, tmax)
}

impl Accel {
    /// The most triangles a scene may have.
    pub(crate) const MAX_TRIANGLES: usize = LEAF_MAX_FIRST + 1;

    /// The BVH over `tris` (at most [`Accel::MAX_TRIANGLES`]).
    pub fn build(tris: &[[Vec3A; 3]]) -> Accel {
        let (bvh, slot_to_tri) = build::build(tris);
        Accel {
            bvh,
            tris: slot_to_tri.iter().map(|&i| tris[i as usize]).collect(),
            slot_to_tri,
            avx2: has_avx2(),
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
        let q = query(o, d, tmin, skip);
        let mut best = (tmax, 0.0f32, 0.0f32, u32::MAX);
        if self.avx2 {
            // SAFETY: `avx2` is set only when the CPU supports AVX2.
            #[cfg(target_arch = "x86_64")]
            unsafe {
                closest_avx2(&self.bvh, &q, &mut best)
            };
        } else {
            self.closest_portable(&q, &mut best);
        }
        (best.3 != u32::MAX).then_some((best.3, best.0, best.1, best.2))
    }

    /// True when anything (other than slot `skip`) lies in `(tmin, tmax)`.
    #[inline(always)]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, skip: u32) -> bool {
        let q = query(o, d, tmin, skip);
        if self.avx2 {
            // SAFETY: `avx2` is set only when the CPU supports AVX2.
            #[cfg(target_arch = "x86_64")]
            return unsafe { occluded_avx2(&self.bvh, &q, tmax) };
        }
        self.occluded_portable(&q, tmax)
    }

    /// [`Accel::closest`] without AVX2, out of line (one copy, however many callers).
    #[inline(never)]
    fn closest_portable(&self, q: &Query, best: &mut (f32, f32, f32, u32)) {
        self.bvh.closest::<node::NodeRay>(q, best);
    }

    /// [`Accel::occluded`] without AVX2, out of line.
    #[inline(never)]
    fn occluded_portable(&self, q: &Query, tmax: f32) -> bool {
        self.bvh.occluded::<node::NodeRay>(q, tmax)
    }
}

/// The query of a ray `o + t d`, `t > tmin`, that skips slot `skip` (`−0.0` direction
/// components made `+0.0`).
#[inline(always)]
fn query(o: Vec3, d: Vec3, tmin: f32, skip: u32) -> Query {
    Query {
        org: Vec3A::from(o),
        dir: Vec3A::from(d) + Vec3A::ZERO,
        tmin,
        skip,
    }
}

#[cfg(test)]
mod tests {
    use super::triangle::WoopRay;
    use super::triangle::tests::grid;
    use super::*;
    use crate::sampler::Sampler;

    /// Random small triangles in a box.
    fn cloud(rng: &mut Sampler, n: usize, half: f32, size: f32) -> Vec<[Vec3A; 3]> {
        let mut tris = Vec::with_capacity(n);
        for _ in 0..n {
            let mut v = || {
                Vec3A::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            let c = v() * half;
            tris.push([c + v() * size, c + v() * size, c + v() * size]);
        }
        tris
    }

    /// A hit as bits: `(slot, t, b1, b2)`.
    fn bits(h: Option<(u32, f32, f32, f32)>) -> Option<(u32, u32, u32, u32)> {
        h.map(|(s, t, b1, b2)| (s, t.to_bits(), b1.to_bits(), b2.to_bits()))
    }

    #[test]
    fn negative_zero_directions_hit() {
        let a = Accel::build(&grid(4));
        // -Vec3::Z is (-0.0, -0.0, -1.0).
        let d = -Vec3::Z;
        assert!(d.x.is_sign_negative());
        let h = a.closest(Vec3::new(0.1, 0.2, 1.0), d, 0.0, f32::INFINITY, u32::MAX);
        assert!(h.is_some(), "missed a -0.0 ray");
        assert!((h.unwrap().1 - 1.0).abs() < 1e-6);
        assert!(a.occluded(Vec3::new(0.1, 0.2, 1.0), d, 0.0, 2.0, u32::MAX));
    }

    #[test]
    fn watertight_on_shared_edges_and_vertices() {
        // Rays through grid vertices and edge midpoints must hit, straight down and oblique.
        for n in [1, 8] {
            let a = Accel::build(&grid(n));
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

    /// The BVH finds exactly what testing every triangle finds, on random rays through a dense
    /// scene (random triangles plus a finely tessellated sphere), rays with a skipped slot and a
    /// finite `tmax`, rays along the axes (zero direction components) and rays that miss: the
    /// closest `t` to the bit, the hit's own barycentrics to the bit (and reproducing the hit
    /// point), and every shadow answer. Scenes of 1, 2 and 5 triangles too.
    #[test]
    fn bvh_finds_what_testing_every_triangle_finds() {
        let mut rng = Sampler::new(9, 4, 0, 0);
        let mesh = crate::mesh::Mesh::sphere(1.0, 96, 48).unwrap();
        let mut dense: Vec<[Vec3A; 3]> = mesh
            .indices
            .iter()
            .map(|i| i.map(|k| Vec3A::from(mesh.positions[k as usize])))
            .collect();
        dense.extend(cloud(&mut rng, 3000, 3.0, 0.2));
        let scenes = [
            dense,
            cloud(&mut rng, 300, 2.0, 0.3),
            cloud(&mut rng, 5, 1.0, 0.8),
            cloud(&mut rng, 2, 1.0, 0.8),
            cloud(&mut rng, 1, 1.0, 0.8),
        ];
        for tris in &scenes {
            let a = Accel::build(tris);
            let n = tris.len() as u32;
            let (mut hits, mut misses) = (0, 0);
            for k in 0..20000 {
                let o = rng.sphere() * 5.0;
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
                    (k as u32 * 7919) % n
                } else {
                    u32::MAX
                };
                let tmax = if k % 3 == 0 {
                    rng.range(0.5, 6.0)
                } else {
                    f32::INFINITY
                };
                let w = WoopRay::new(Vec3A::from(o), Vec3A::from(d) + Vec3A::ZERO);
                let brute = a
                    .bvh
                    .tris
                    .iter()
                    .enumerate()
                    .filter(|&(s, _)| s as u32 != skip)
                    .filter_map(|(_, t)| w.intersect_soa(t, 0.0, tmax).map(|h| h.0))
                    .fold(f32::INFINITY, f32::min);
                let h = a.closest(o, d, 0.0, tmax, skip);
                match h {
                    None => {
                        assert!(brute.is_infinite(), "ray {k}: missed a hit at {brute}");
                        misses += 1;
                    }
                    Some((slot, t, b1, b2)) => {
                        assert_ne!(slot, skip);
                        assert_eq!(t.to_bits(), brute.to_bits(), "ray {k}");
                        let own = w
                            .intersect_soa(&a.bvh.tris[slot as usize], 0.0, tmax)
                            .unwrap();
                        assert_eq!(
                            [own.0, own.1, own.2].map(f32::to_bits),
                            [t, b1, b2].map(f32::to_bits)
                        );
                        let v = a.tris[slot as usize];
                        let p = v[0] * (1.0 - b1 - b2) + v[1] * b1 + v[2] * b2;
                        let q = Vec3A::from(o + d * t);
                        assert!((p - q).length() < 1e-4 * (1.0 + t), "{p} vs {q}");
                        hits += 1;
                    }
                }
                assert_eq!(
                    a.occluded(o, d, 0.0, tmax, skip),
                    h.is_some(),
                    "shadow ray {k}"
                );
            }
            // The dense scene: both outcomes well represented.
            if n > 1000 {
                assert!(hits > 8000 && misses > 1000, "{hits} hits, {misses} misses");
            }
            assert!(hits > 0, "{n} triangles: no hit");
        }
    }

    /// A tree whose worst case needs more than the stack on the call stack traverses with its
    /// stack on the heap and finds the same hits, bit for bit.
    #[test]
    fn a_heap_stack_finds_the_same_hits() {
        let mut rng = Sampler::new(3, 7, 0, 0);
        let tris = cloud(&mut rng, 2000, 2.0, 0.3);
        let a = Accel::build(&tris);
        let mut deep = Accel::build(&tris);
        deep.bvh.stack_need = stack::STACK + 1;
        for _ in 0..5000 {
            let o = rng.sphere() * 4.0;
            let d = (rng.sphere() - o * 0.2).normalize();
            assert_eq!(
                bits(a.closest(o, d, 0.0, f32::INFINITY, u32::MAX)),
                bits(deep.closest(o, d, 0.0, f32::INFINITY, u32::MAX))
            );
            assert_eq!(
                a.occluded(o, d, 0.0, 3.0, 0),
                deep.occluded(o, d, 0.0, 3.0, 0)
            );
        }
    }

    /// The traversals compiled for AVX2 (eight boxes in one register) and the portable ones
    /// (two halves of four) find the same hits and shadow answers, bit for bit, on random rays
    /// with skipped slots, finite `tmax` and axis-aligned directions.
    #[test]
    fn avx2_and_portable_traversals_agree_bit_for_bit() {
        let mut rng = Sampler::new(21, 8, 0, 0);
        let tris = cloud(&mut rng, 3000, 2.5, 0.25);
        let fast = Accel::build(&tris);
        let mut portable = Accel::build(&tris);
        portable.avx2 = false;
        assert_eq!(fast.avx2, has_avx2());
        let mut hits = 0;
        for k in 0..20000u32 {
            let o = rng.sphere() * 4.0;
            let mut d = (rng.sphere() - o * 0.2).normalize();
            if k % 10 == 0 {
                d = [Vec3::X, Vec3::NEG_Y, Vec3::Z][k as usize % 3];
            }
            let skip = if k % 3 == 0 { k % 3000 } else { u32::MAX };
            let tmax = if k % 5 == 0 {
                rng.range(1.0, 5.0)
            } else {
                f32::INFINITY
            };
            let h = bits(fast.closest(o, d, 0.0, tmax, skip));
            assert_eq!(h, bits(portable.closest(o, d, 0.0, tmax, skip)), "ray {k}");
            assert_eq!(
                fast.occluded(o, d, 0.0, tmax, skip),
                portable.occluded(o, d, 0.0, tmax, skip),
                "shadow ray {k}"
            );
            hits += h.is_some() as u32;
        }
        assert!(hits > 5000, "{hits} hits");
    }

    #[test]
    fn an_empty_scene_has_no_hits() {
        let a = Accel::build(&[]);
        assert_eq!(
            a.closest(Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY, u32::MAX),
            None
        );
        assert!(!a.occluded(Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY, u32::MAX));
    }
}
