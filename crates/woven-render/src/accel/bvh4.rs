//! woven's 4-wide BVH: obvhs' binary BVH collapsed into nodes of up to four children whose
//! boxes are tested at once (`glam::Vec4`, SSE2 on x86-64).

use glam::{Vec3A, Vec4};
use obvhs::bvh2::Bvh2;

use super::child::{LEAF, LEAF_COUNT_BITS, LEAF_MAX_COUNT, LEAF_MAX_FIRST};
use super::traverse;
use super::triangle::SoaTri;

/// A node of [`Bvh4`]: the boxes of up to four children in SoA form (`lo[axis]` holds the
/// four children's minima along `axis`), and per child a reference: a node index, or
/// [`LEAF`] `| first_slot << LEAF_COUNT_BITS | (count − 1)` for a leaf.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node4 {
    lo: [Vec4; 3],
    hi: [Vec4; 3],
    child: [u32; 4],
    /// Lanes `0..n` are children (`(1 << n) − 1` masks the rest off).
    mask: u32,
}

/// Traversal stack size. A node with `n` children pushes at most `n − 1` entries, so a
/// subtree needs at most `n − 1` plus its deepest child's need; trees needing more are not
/// collapsed (the binary BVH is kept instead). Small, since the array is initialised per ray.
const STACK: usize = 64;

/// Largest leaf of [`Bvh4`] (the binary BVH's SAH leaf collapse stops there).
pub(super) const BVH4_LEAF_MAX: u32 = 2;

/// woven's 4-wide BVH (see [`BvhKind::Bvh4`]); node 0 is the root.
pub(super) struct Bvh4 {
    nodes: Vec<Node4>,
}

/// Per-ray constants of the box test: origin and (safe) reciprocal direction per axis,
/// splatted over the four lanes.
struct BoxRay {
    o: [Vec4; 3],
    inv: [Vec4; 3],
}

impl BoxRay {
    #[inline(always)]
    fn new(o: Vec3A, d: Vec3A) -> BoxRay {
        // A finite huge reciprocal for zero components: (lo − o) · inv stays ±huge or 0, never
        // NaN (boxes are padded, so a ray in a box face plane cannot reach its triangle).
        let inv = Vec3A::select(
            d.abs().cmpgt(Vec3A::splat(1e-30)),
            Vec3A::ONE / d,
            Vec3A::splat(1e30).copysign(d),
        );
        BoxRay {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
        }
    }

    /// Entry distances of the four child boxes and the mask of those overlapping
    /// `(tmin, tmax)` (slab test; the exit distance is widened by a few ulps so that
    /// rounding cannot reject a box the ray touches, Ize 2013).
    #[inline(always)]
    fn test(&self, n: &Node4, tmin: f32, tmax: f32) -> (Vec4, u32) {
        let mut near = Vec4::splat(tmin);
        let mut far = Vec4::splat(tmax);
        for a in 0..3 {
            let t0 = (n.lo[a] - self.o[a]) * self.inv[a];
            let t1 = (n.hi[a] - self.o[a]) * self.inv[a];
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1));
        }
        let far = far * Vec4::splat(1.0 + 4.0 * f32::EPSILON);
        (near, near.cmple(far).bitmask() & n.mask)
    }
}

impl Bvh4 {
    /// Collapses obvhs' binary BVH: each node takes its two children and keeps opening the
    /// inner child with the largest surface area until it has four. `None` when a leaf does
    /// not fit a reference (more than 32 triangles, or slots beyond 2^26) or the traversal
    /// could need more than `STACK` stack entries.
    pub(super) fn from_bvh2(b: &Bvh2) -> Option<Bvh4> {
        if b.nodes.is_empty() || b.primitive_indices.len() > LEAF_MAX_FIRST {
            return None;
        }
        let mut nodes = Vec::with_capacity(b.nodes.len() / 2 + 1);
        let (_, need) = Bvh4::collapse(b, 0, &mut nodes)?;
        (need <= STACK).then_some(Bvh4 { nodes })
    }

    /// Builds the subtree of binary node `n2`: its index and its worst-case stack need.
    fn collapse(b: &Bvh2, n2: usize, out: &mut Vec<Node4>) -> Option<(u32, usize)> {
        let idx = out.len();
        out.push(Node4 {
            lo: [Vec4::ZERO; 3],
            hi: [Vec4::ZERO; 3],
            child: [0; 4],
            mask: 0,
        });
        let root = &b.nodes[n2];
        let mut ch = [0usize; 4];
        let mut n = 0;
        if root.is_leaf() {
            ch[0] = n2;
            n = 1;
        } else {
            ch[0] = root.first_index as usize;
            ch[1] = ch[0] + 1;
            n = n.max(2);
            while n < 4 {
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
        let mut node = out[idx];
        node.mask = (1u32 << n) - 1;
        for (lane, &c2) in ch.iter().enumerate() {
            // Unused lanes: an empty box (masked off anyway).
            let (mn, mx) = if lane < n {
                let c = &b.nodes[c2];
                (c.aabb().min, c.aabb().max)
            } else {
                (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY))
            };
            for a in 0..3 {
                node.lo[a][lane] = mn[a];
                node.hi[a][lane] = mx[a];
            }
        }
        let mut child_need = 0;
        for (lane, &c2) in ch.iter().enumerate().take(n) {
            let c = &b.nodes[c2];
            node.child[lane] = if c.is_leaf() {
                let (first, count) = (c.first_index as usize, c.prim_count);
                if count == 0 || count > LEAF_MAX_COUNT || first > LEAF_MAX_FIRST {
                    return None;
                }
                LEAF | (first as u32) << LEAF_COUNT_BITS | (count - 1)
            } else {
                let (i, need) = Bvh4::collapse(b, c2, out)?;
                if need > STACK {
                    return None;
                }
                child_need = child_need.max(need);
                i
            };
        }
        out[idx] = node;
        Some((idx as u32, n - 1 + child_need))
    }

    /// Closest hit ([`traverse::closest`] with the two-child fast path).
    #[inline(always)]
    pub(super) fn closest(
        &self,
        tris: &[SoaTri],
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        best: &mut (f32, f32, f32, u32),
        skip: u32,
    ) {
        let ray = BoxRay::new(org, dir);
        traverse::closest::<_, STACK, 4, true>(tris, org, dir, tmin, best, skip, |r, t0, t1| {
            let n = &self.nodes[r as usize];
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        });
    }

    /// Any hit in `(tmin, tmax)` other than slot `skip` ([`traverse::occluded`]).
    #[inline(always)]
    pub(super) fn occluded(
        &self,
        tris: &[SoaTri],
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        tmax: f32,
        skip: u32,
    ) -> bool {
        let ray = BoxRay::new(org, dir);
        traverse::occluded::<_, STACK, 4>(tris, org, dir, tmin, tmax, skip, |r, t0, t1| {
            let n = &self.nodes[r as usize];
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        })
    }
}
