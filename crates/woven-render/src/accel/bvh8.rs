//! woven's 8-wide BVH for AVX2 CPUs: obvhs' binary BVH collapsed into nodes of up to eight
//! children whose boxes are tested at once in one 256-bit register per plane, by a traversal
//! compiled with `#[target_feature(enable = "avx2")]` and chosen once, when the scene is built
//! (x86-64 CPUs reporting AVX2; everything else keeps [`super::bvh4::Bvh4`]). The box test performs
//! the 4-wide test's operations lane for lane and the leaves are the same binary-BVH leaves
//! tested by the same watertight test, so hits are the 4-wide BVH's (only triangles at exactly
//! equal `t` may resolve differently, as between any two layouts).
//!
//! Which binary nodes become 8-wide nodes is chosen by dynamic programming (`Plan`: the least
//! summed surface area of wide nodes). Against the former greedy rule (open the largest inner
//! child until eight lanes), measured on the Mitsuba cross-check scenes (callgrind, 1 thread,
//! 128² × 16 spp): node visits per closest-hit query on the 200k-triangle sphere 2.90 → 2.82,
//! per shadow query 3.62 → 3.68 (the surface-area model counts rays from outside, shadow rays
//! start on the surface), instructions per sample 1704.9 → 1702.0 (sphere) and 1705.3 →
//! 1698.1 (rough gold sphere); images bit-identical.

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

#[cfg(target_arch = "x86_64")]
use glam::Vec3A;
use obvhs::bvh2::Bvh2;

use super::child::{LEAF, LEAF_COUNT_BITS, LEAF_MAX_COUNT, LEAF_MAX_FIRST};
#[cfg(target_arch = "x86_64")]
use super::{traverse, triangle::SoaTri};

/// A node: the boxes of up to eight children in SoA form (`bounds[axis]` holds the children's
/// minima along `axis`, `bounds[3 + axis]` their maxima; unused lanes hold empty boxes), and per
/// child a reference as in [`super::bvh4::Node4`].
///
/// 8-bit child boxes relative to the node (128-byte nodes, two cache lines instead of four)
/// were measured and dropped: on the 200k-triangle sphere they cost +278 instructions per
/// sample for the decoding (callgrind, 128² × 16 spp) and about 10 % more CPU time, with the
/// images unchanged; the nodes and triangles of that mesh (≈ 20 MB) stay in the last-level
/// cache here, so the smaller nodes saved no measurable time.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node8 {
    pub(super) bounds: [[f32; 8]; 6],
    pub(super) child: [u32; 8],
    /// Lanes `0..n` are children.
    pub(super) mask: u32,
}

/// Traversal stack size (a node pushes at most seven entries; the build bounds the worst case
/// by this, or keeps the 4-wide BVH). Left uninitialised, so its size costs nothing per ray.
pub(super) const STACK8: usize = 160;

/// The 8-wide BVH; node 0 is the root.
pub(super) struct Bvh8 {
    pub(super) nodes: Vec<Node8>,
}

impl Bvh8 {
    /// Collapses obvhs' binary BVH into nodes of up to eight children chosen by [`Plan`] (the
    /// binary leaves stay the leaves). `None` when a leaf does not fit a reference or the
    /// traversal could need more than the stack holds.
    pub fn from_bvh2(b: &Bvh2) -> Option<Bvh8> {
        if b.nodes.is_empty() || b.primitive_indices.len() > LEAF_MAX_FIRST {
            return None;
        }
        let plan = Plan::new(b);
        let mut nodes = Vec::with_capacity(b.nodes.len() / 4 + 1);
        let (_, need) = Bvh8::collapse(b, &plan, 0, &mut nodes)?;
        (need <= STACK8).then_some(Bvh8 { nodes })
    }

    /// Builds the subtree of binary node `n2`: its index and its worst-case stack need.
    fn collapse(b: &Bvh2, plan: &Plan, n2: usize, out: &mut Vec<Node8>) -> Option<(u32, usize)> {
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
            plan.children(b, n2, &mut ch, &mut n);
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
                let (i, need) = Bvh8::collapse(b, plan, c2, out)?;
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

/// The collapse of the binary BVH into 8-wide nodes chosen by dynamic programming (the
/// surface-area heuristic; Ylitie, Karras and Laine 2017 do the same for their compressed wide
/// BVH): the leaves stay the binary leaves, and which inner binary nodes become wide nodes is
/// chosen to minimise the summed surface area of the wide nodes (the expected number of node
/// visits of a random ray), each wide node taking a cut of at most eight subtrees of its binary
/// subtree.
struct Plan {
    /// Per binary node `n` and lane budget `k` (1 to 8, at `8 n + k − 1`): 0 when the subtree
    /// of `n` is one child lane, else the budget given to `n`'s first child (the second gets
    /// the rest).
    split: Vec<u8>,
    /// Per binary inner node: the first child's budget in the node's own cut into eight lanes.
    inner: Vec<u8>,
}

impl Plan {
    fn new(b: &Bvh2) -> Plan {
        let len = b.nodes.len();
        // cost[8 n + k − 1]: the least summed area of the wide nodes needed to represent the
        // subtree of `n` in at most `k` lanes.
        let mut cost = vec![0.0f64; 8 * len];
        let mut split = vec![0u8; 8 * len];
        let mut inner = vec![0u8; len];
        // Post-order (children before parents) from a pre-order walk.
        let mut order = Vec::with_capacity(len);
        let mut todo = vec![0usize];
        while let Some(n) = todo.pop() {
            order.push(n);
            let node = &b.nodes[n];
            if !node.is_leaf() {
                let l = node.first_index as usize;
                todo.push(l);
                todo.push(l + 1);
            }
        }
        for &n in order.iter().rev() {
            let node = &b.nodes[n];
            if node.is_leaf() {
                continue;
            }
            let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
            // Best cut of the two children into at most `k` lanes in total.
            let pair = |cost: &[f64], k: usize| {
                (1..k)
                    .map(|i| (cost[8 * l + i - 1] + cost[8 * r + k - i - 1], i))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .unwrap_or((f64::INFINITY, 0))
            };
            // As one lane: a wide node of its own with a cut of at most eight lanes.
            let (own, own_i) = pair(&cost, 8);
            inner[n] = own_i as u8;
            let whole = node.aabb().half_area() as f64 + own;
            for k in 1..=8 {
                let (c, i) = pair(&cost, k);
                let (c, i) = if c < whole { (c, i) } else { (whole, 0) };
                cost[8 * n + k - 1] = c;
                split[8 * n + k - 1] = i as u8;
            }
        }
        Plan { split, inner }
    }

    /// The children lanes of binary inner node `n` as a wide node (its best cut in eight).
    fn children(&self, b: &Bvh2, n: usize, ch: &mut [usize; 8], len: &mut usize) {
        let i = self.inner[n] as usize;
        let l = b.nodes[n].first_index as usize;
        self.expand(b, l, i, ch, len);
        self.expand(b, l + 1, 8 - i, ch, len);
    }

    fn expand(&self, b: &Bvh2, n: usize, k: usize, ch: &mut [usize; 8], len: &mut usize) {
        let i = if b.nodes[n].is_leaf() {
            0
        } else {
            self.split[8 * n + k - 1] as usize
        };
        if i == 0 {
            ch[*len] = n;
            *len += 1;
        } else {
            let l = b.nodes[n].first_index as usize;
            self.expand(b, l, i, ch, len);
            self.expand(b, l + 1, k - i, ch, len);
        }
    }
}

/// Per-ray constants of the 8-wide box test, as [`super::bvh4::BoxRay`].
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
    /// `(tmin, tmax)`: the operations of [`super::bvh4::BoxRay::test`] lane for lane (so the same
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
    /// Closest hit, as [`super::bvh4::Bvh4::closest`]: nearest child first, the others pushed with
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
        let ray = BoxRay8::new(org, dir);
        traverse::closest::<_, STACK8, 8, false>(tris, org, dir, tmin, best, skip, |r, t0, t1| {
            // SAFETY: inner-node references are indices into `nodes`, written by `collapse`
            // (which pushes the node before it returns its index); `nodes` is never changed
            // after the build.
            let n = unsafe { self.nodes.get_unchecked(r as usize) };
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        });
    }

    /// Any hit in `(tmin, tmax)` other than slot `skip`, as [`super::bvh4::Bvh4::occluded`].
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
        let ray = BoxRay8::new(org, dir);
        traverse::occluded::<_, STACK8, 8>(tris, org, dir, tmin, tmax, skip, |r, t0, t1| {
            // SAFETY: inner-node references are indices into `nodes`, written by `collapse`
            // (which pushes the node before it returns its index); `nodes` is never changed
            // after the build.
            let n = unsafe { self.nodes.get_unchecked(r as usize) };
            let (near, mask) = ray.test(n, t0, t1);
            (near, mask, &n.child)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::PaddedTri;
    use crate::accel::bvh4::BVH4_LEAF_MAX;
    use glam::Vec3A;
    use obvhs::BvhBuildParams;
    use obvhs::aabb::Aabb;
    use woven_core::testing::Pcg32;

    /// obvhs' binary BVH of `n` random small triangles in a box, built as [`super::super::Accel`]
    /// builds it (leaves of at most two triangles).
    fn binary(rng: &mut Pcg32, n: usize) -> Bvh2 {
        let t: Vec<PaddedTri> = (0..n)
            .map(|_| {
                let c = Vec3A::new(
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                );
                let r = Vec3A::new(
                    rng.range(0.01, 0.4),
                    rng.range(0.01, 0.4),
                    rng.range(0.0, 0.3),
                );
                PaddedTri(Aabb::new(c - r, c + r))
            })
            .collect();
        let params = BvhBuildParams {
            max_prims_per_leaf: BVH4_LEAF_MAX,
            ..BvhBuildParams::medium_build()
        };
        obvhs::bvh2::builder::build_bvh2(&t, params, &mut std::time::Duration::default())
    }

    /// Summed half area of the wide nodes (each node's box: the union of its lanes).
    fn wide_area(b: &Bvh8) -> f64 {
        b.nodes
            .iter()
            .map(|n| {
                let lanes = n.mask.count_ones() as usize;
                let mut bx = Aabb::empty();
                for l in 0..lanes {
                    let lo = Vec3A::new(n.bounds[0][l], n.bounds[1][l], n.bounds[2][l]);
                    let hi = Vec3A::new(n.bounds[3][l], n.bounds[4][l], n.bounds[5][l]);
                    bx = bx.union(&Aabb::new(lo, hi));
                }
                bx.half_area() as f64
            })
            .sum()
    }

    /// The least summed half area of wide nodes over every choice of inner binary nodes made
    /// wide nodes (the root always), among the choices where no wide node has more than eight
    /// lanes: exhaustive search over the subsets.
    fn exhaustive_best(b: &Bvh2) -> f64 {
        let inner: Vec<usize> = (1..b.nodes.len())
            .filter(|&i| !b.nodes[i].is_leaf())
            .collect();
        assert!(inner.len() <= 16, "too many inner nodes for the search");
        // Lanes of wide node `w`: the nodes below it reached without crossing another wide node.
        fn lanes(b: &Bvh2, n: usize, wide: &dyn Fn(usize) -> bool) -> usize {
            let node = &b.nodes[n];
            let l = node.first_index as usize;
            [l, l + 1]
                .iter()
                .map(|&c| {
                    if b.nodes[c].is_leaf() || wide(c) {
                        1
                    } else {
                        lanes(b, c, wide)
                    }
                })
                .sum()
        }
        let mut best = f64::INFINITY;
        for set in 0u32..(1 << inner.len()) {
            let wide = |n: usize| {
                n == 0
                    || inner
                        .iter()
                        .position(|&i| i == n)
                        .is_some_and(|k| set & (1 << k) != 0)
            };
            let nodes: Vec<usize> = std::iter::once(0)
                .chain(inner.iter().copied().filter(|&n| wide(n)))
                .collect();
            if nodes.iter().all(|&w| lanes(b, w, &wide) <= 8) {
                let area: f64 = nodes
                    .iter()
                    .map(|&w| b.nodes[w].aabb().half_area() as f64)
                    .sum();
                best = best.min(area);
            }
        }
        best
    }

    /// The dynamic-programming collapse reaches the least summed wide-node area that any
    /// choice of wide nodes can (exhaustive search on small trees), and every binary leaf ends up
    /// in exactly one lane of a node of one to eight lanes.
    #[test]
    fn collapse_is_optimal_and_keeps_every_leaf_once() {
        let mut rng = Pcg32::new(17, 3);
        let mut checked = 0;
        for round in 0..200 {
            let b = binary(&mut rng, 12 + round % 26);
            let inner = b.nodes.iter().filter(|n| !n.is_leaf()).count();
            let w = Bvh8::from_bvh2(&b).expect("collapse");
            // Leaves: the binary ones, each once.
            let mut refs: Vec<u32> = w
                .nodes
                .iter()
                .flat_map(|n| {
                    let lanes = n.mask.count_ones() as usize;
                    assert!((1..=8).contains(&lanes) && n.mask == (1 << lanes) - 1);
                    n.child[..lanes].iter().copied().filter(|&c| c & LEAF != 0)
                })
                .collect();
            refs.sort_unstable();
            let mut leaves: Vec<u32> = b
                .nodes
                .iter()
                .filter(|n| n.is_leaf())
                .map(|n| LEAF | n.first_index << LEAF_COUNT_BITS | (n.prim_count - 1))
                .collect();
            leaves.sort_unstable();
            assert_eq!(refs, leaves);
            if inner <= 16 {
                let best = exhaustive_best(&b);
                let got = wide_area(&w);
                assert!(
                    (got - best).abs() <= 1e-6 * best,
                    "round {round}: collapse {got}, best {best}"
                );
                checked += 1;
            }
        }
        assert!(checked > 50, "{checked} trees small enough for the search");
    }
}
