//! Building the BVH: obvhs' binary BVH (PLOC, reinsertion, SAH leaf collapse) over padded
//! triangle boxes, collapsed into nodes of up to eight children. Which binary nodes become
//! 8-wide nodes is chosen by dynamic programming ([`Plan`]: the least summed surface area of
//! the wide nodes); the binary leaves stay the leaves.

use std::time::Duration;

use glam::Vec3A;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;

use super::bvh::Bvh;
use super::child::{LEAF_MAX_COUNT, LEAF_MAX_FIRST, leaf};
use super::node::Node;
use super::triangle::SoaTri;

/// Largest leaf of the binary BVH (its SAH leaf collapse stops there).
const BINARY_LEAF_MAX: u32 = 2;
const _: () = assert!(BINARY_LEAF_MAX as usize <= LEAF_MAX_COUNT);

/// The BVH over `tris` and its slot order (slot → index in `tris`).
pub(super) fn build(tris: &[[Vec3A; 3]]) -> (Bvh, Vec<u32>) {
    let (nodes, stack_need, slot_to_tri) = nodes(tris);
    let bvh = Bvh {
        nodes,
        tris: slot_to_tri
            .iter()
            .map(|&i| SoaTri::new(&tris[i as usize]))
            .collect(),
        stack_need,
    };
    (bvh, slot_to_tri)
}

/// The nodes over `tris`, their worst-case stack need and the slot order.
fn nodes(tris: &[[Vec3A; 3]]) -> (Vec<Node>, usize, Vec<u32>) {
    assert!(
        tris.len() <= LEAF_MAX_FIRST + 1,
        "more triangles than leaf references address"
    );
    if tris.is_empty() {
        // A root without children: every query ends at once.
        return (vec![Node::EMPTY], 0, Vec::new());
    }
    let b = binary(&padded_boxes(tris));
    let plan = Plan::new(&b);
    let mut nodes = Vec::with_capacity(b.nodes.len() / 4 + 1);
    let (_, stack_need) = collapse(&b, &plan, 0, &mut nodes);
    (nodes, stack_need, b.primitive_indices)
}

/// The triangles' bounding boxes, padded by a few ulps of the scene's extent: obvhs' slab test
/// is not conservative, so a ray crossing a flat (zero-thickness) box exactly on the boundary
/// between two leaves could miss both (Ize 2013 makes the same point for the traversal).
fn padded_boxes(tris: &[[Vec3A; 3]]) -> Vec<Aabb> {
    let extent = tris
        .iter()
        .flat_map(|t| t.iter())
        .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
    let pad = Vec3A::splat(4e-6 * (1.0 + extent));
    tris.iter()
        .map(|v| {
            let mn = v[0].min(v[1]).min(v[2]) - pad;
            let mx = v[0].max(v[1]).max(v[2]) + pad;
            Aabb::new(mn, mx)
        })
        .collect()
}

/// obvhs' binary BVH over `boxes`, leaves of at most [`BINARY_LEAF_MAX`] boxes.
fn binary(boxes: &[Aabb]) -> Bvh2 {
    let params = BvhBuildParams {
        max_prims_per_leaf: BINARY_LEAF_MAX,
        ..BvhBuildParams::medium_build()
    };
    obvhs::bvh2::builder::build_bvh2(boxes, params, &mut Duration::default())
}

/// Builds the subtree of binary node `n2` into `out`: its index and its worst-case stack need
/// (a node with `n` children pushes at most `n − 1` entries, so a subtree needs at most `n − 1`
/// plus its neediest child's need).
fn collapse(b: &Bvh2, plan: &Plan, n2: usize, out: &mut Vec<Node>) -> (u32, usize) {
    let idx = out.len();
    let mut node = Node::EMPTY;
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
            leaf(c.first_index as usize, c.prim_count as usize)
        } else {
            let (i, need) = collapse(b, plan, c2, out);
            child_need = child_need.max(need);
            i
        };
    }
    out[idx] = node;
    (idx as u32, n - 1 + child_need)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::child::LEAF;
    use crate::sampler::Sampler;

    /// obvhs' binary BVH of `n` random small boxes, built as the scene's is.
    fn random_binary(rng: &mut Sampler, n: usize) -> Bvh2 {
        let boxes: Vec<Aabb> = (0..n)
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
                Aabb::new(c - r, c + r)
            })
            .collect();
        binary(&boxes)
    }

    /// Summed half area of the wide nodes (each node's box: the union of its lanes).
    fn wide_area(nodes: &[Node]) -> f64 {
        nodes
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
        let mut rng = Sampler::new(17, 3, 0, 0);
        let mut checked = 0;
        for round in 0..200 {
            let b = random_binary(&mut rng, 12 + round % 26);
            let inner = b.nodes.iter().filter(|n| !n.is_leaf()).count();
            let mut nodes = Vec::new();
            collapse(&b, &Plan::new(&b), 0, &mut nodes);
            // Leaves: the binary ones, each once.
            let mut refs: Vec<u32> = nodes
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
                .map(|n| leaf(n.first_index as usize, n.prim_count as usize))
                .collect();
            leaves.sort_unstable();
            assert_eq!(refs, leaves);
            if inner <= 16 {
                let best = exhaustive_best(&b);
                let got = wide_area(&nodes);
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
