//! woven's 8-wide BVH for AVX2 CPUs: obvhs' binary BVH collapsed into nodes of up to eight
//! children whose boxes are tested at once in one 256-bit register per plane, by a traversal
//! compiled with `#[target_feature(enable = "avx2")]` and chosen once, when the scene is built
//! (x86-64 CPUs reporting AVX2; everything else keeps [`super::Bvh4`]). The box test performs
//! the 4-wide test's operations lane for lane and the leaves are the same binary-BVH leaves
//! tested by the same watertight test, so hits are the 4-wide BVH's (only triangles at exactly
//! equal `t` may resolve differently, as between any two layouts).

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

#[cfg(target_arch = "x86_64")]
use glam::Vec3A;
use obvhs::bvh2::Bvh2;

use super::{LEAF, LEAF_COUNT_BITS, LEAF_MAX_COUNT, LEAF_MAX_FIRST};
#[cfg(target_arch = "x86_64")]
use super::{SoaTri, WoopRay, traverse};

/// A node: the boxes of up to eight children in SoA form (`bounds[axis]` holds the children's
/// minima along `axis`, `bounds[3 + axis]` their maxima; unused lanes hold empty boxes), and per
/// child a reference as in [`super::Node4`].
///
/// 8-bit child boxes relative to the node (128-byte nodes, two cache lines instead of four)
/// were measured and dropped: on the 200k-triangle sphere they cost +278 instructions per
/// sample for the decoding (callgrind, 128² × 16 spp) and about 10 % more CPU time, with the
/// images unchanged; the nodes and triangles of that mesh (≈ 20 MB) stay in the last-level
/// cache here, so the smaller nodes saved no measurable time.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node8 {
    bounds: [[f32; 8]; 6],
    child: [u32; 8],
    /// Lanes `0..n` are children.
    mask: u32,
}

/// Traversal stack size (a node pushes at most seven entries; the build bounds the worst case
/// by this, or keeps the 4-wide BVH). Left uninitialised, so its size costs nothing per ray.
const STACK8: usize = 160;

/// The 8-wide BVH; node 0 is the root.
pub(super) struct Bvh8 {
    nodes: Vec<Node8>,
}

impl Bvh8 {
    /// Collapses obvhs' binary BVH as [`super::Bvh4::from_bvh2`], up to eight children per
    /// node. `None` when a leaf does not fit a reference or the traversal could need more than
    /// the stack holds.
    pub fn from_bvh2(b: &Bvh2) -> Option<Bvh8> {
        if b.nodes.is_empty() || b.primitive_indices.len() > LEAF_MAX_FIRST {
            return None;
        }
        let mut nodes = Vec::with_capacity(b.nodes.len() / 4 + 1);
        let (_, need) = Bvh8::collapse(b, 0, &mut nodes)?;
        (need <= STACK8).then_some(Bvh8 { nodes })
    }

    /// Builds the subtree of binary node `n2`: its index and its worst-case stack need.
    fn collapse(b: &Bvh2, n2: usize, out: &mut Vec<Node8>) -> Option<(u32, usize)> {
        let idx = out.len();
        let mut node = Node8 {
            bounds: [
                [f32::INFINITY; 8],
                [f32::INFINITY; 8],
                [f32::INFINITY; 8],
                [f32::NEG_INFINITY; 8],
                [f32::NEG_INFINITY; 8],
                [f32::NEG_INFINITY; 8],
            ],
            child: [0; 8],
            mask: 0,
        };
        out.push(node);
        let root = &b.nodes[n2];
        let mut ch = [0usize; 8];
        let mut n = 0;
        if root.is_leaf() {
            ch[0] = n2;
            n = 1;
        } else {
            ch[0] = root.first_index as usize;
            ch[1] = ch[0] + 1;
            n = n.max(2);
            while n < 8 {
                let best = (0..n)
                    .filter(|&i| !b.nodes[ch[i]].is_leaf())
                    .max_by(|&i, &j| {
                        let (ai, aj) = (b.nodes[ch[i]].aabb(), b.nodes[ch[j]].aabb());
                        ai.half_area().total_cmp(&aj.half_area())
                    });
                let Some(i) = best else { break };
                let first = b.nodes[ch[i]].first_index as usize;
                ch[i] = first;
                ch[n] = first + 1;
                n += 1;
            }
        }
        node.mask = (1u32 << n) - 1;
        let mut child_need = 0;
        for (lane, &c2) in ch.iter().enumerate().take(n) {
            let c = &b.nodes[c2];
            let (mn, mx) = (c.aabb().min, c.aabb().max);
            for a in 0..3 {
                node.bounds[a][lane] = mn[a];
                node.bounds[3 + a][lane] = mx[a];
            }
            node.child[lane] = if c.is_leaf() {
                let (first, count) = (c.first_index as usize, c.prim_count);
                if count == 0 || count > LEAF_MAX_COUNT || first > LEAF_MAX_FIRST {
                    return None;
                }
                LEAF | (first as u32) << LEAF_COUNT_BITS | (count - 1)
            } else {
                let (i, need) = Bvh8::collapse(b, c2, out)?;
                if need > STACK8 {
                    return None;
                }
                child_need = child_need.max(need);
                i
            };
        }
        out[idx] = node;
        Some((idx as u32, n - 1 + child_need))
    }
}

/// Per-ray constants of the 8-wide box test, as [`super::BoxRay`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct BoxRay8 {
    o: [__m256; 3],
    inv: [__m256; 3],
}

#[cfg(target_arch = "x86_64")]
impl BoxRay8 {
    #[inline]
    #[target_feature(enable = "avx2")]
    fn new(o: Vec3A, d: Vec3A) -> BoxRay8 {
        // The same safe reciprocal as the 4-wide test.
        let inv = Vec3A::select(
            d.abs().cmpgt(Vec3A::splat(1e-30)),
            Vec3A::ONE / d,
            Vec3A::splat(1e30).copysign(d),
        );
        BoxRay8 {
            o: [
                _mm256_set1_ps(o.x),
                _mm256_set1_ps(o.y),
                _mm256_set1_ps(o.z),
            ],
            inv: [
                _mm256_set1_ps(inv.x),
                _mm256_set1_ps(inv.y),
                _mm256_set1_ps(inv.z),
            ],
        }
    }

    /// Entry distances of the eight child boxes and the mask of those overlapping
    /// `(tmin, tmax)`: the operations of [`super::BoxRay::test`] lane for lane (so the same
    /// bits). Choosing the entry and exit planes once per ray by the direction's octant, instead
    /// of the per-slab min/max here, cost more instructions than it saved (measured).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn test(&self, n: &Node8, tmin: f32, tmax: f32) -> ([f32; 8], u32) {
        let mut near = _mm256_set1_ps(tmin);
        let mut far = _mm256_set1_ps(tmax);
        for a in 0..3 {
            // SAFETY: each row holds eight floats (unaligned loads).
            let lo = unsafe { _mm256_loadu_ps(n.bounds[a].as_ptr()) };
            let hi = unsafe { _mm256_loadu_ps(n.bounds[3 + a].as_ptr()) };
            let t0 = _mm256_mul_ps(_mm256_sub_ps(lo, self.o[a]), self.inv[a]);
            let t1 = _mm256_mul_ps(_mm256_sub_ps(hi, self.o[a]), self.inv[a]);
            // glam's `min`/`max` are `minps`/`maxps` with the same operand order.
            near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
            far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
        }
        let far = _mm256_mul_ps(far, _mm256_set1_ps(1.0 + 4.0 * f32::EPSILON));
        let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
        let mut out = [0.0f32; 8];
        // SAFETY: `out` holds eight floats.
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), near) };
        (out, hit & n.mask)
    }
}

#[cfg(target_arch = "x86_64")]
impl Bvh8 {
    /// Closest hit, as [`super::Bvh4::closest`]: nearest child first, the others pushed with
    /// the nearest of them on top, entries farther than the closest hit so far skipped.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub unsafe fn closest(
        &self,
        tris: &[SoaTri],
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        best: &mut (f32, f32, f32, u32),
        skip: u32,
    ) {
        let woop = WoopRay::new(org, dir);
        let ray = BoxRay8::new(org, dir);
        traverse::closest::<_, STACK8, 8, false>(tris, &woop, tmin, best, skip, |r, t0, t1| {
            let n = &self.nodes[r as usize];
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        });
    }

    /// Any hit in `(tmin, tmax)` other than slot `skip`, as [`super::Bvh4::occluded`].
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub unsafe fn occluded(
        &self,
        tris: &[SoaTri],
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        tmax: f32,
        skip: u32,
    ) -> bool {
        let woop = WoopRay::new(org, dir);
        let ray = BoxRay8::new(org, dir);
        traverse::occluded::<_, STACK8, 8>(tris, &woop, tmin, tmax, skip, |r, t0, t1| {
            let n = &self.nodes[r as usize];
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        })
    }
}
