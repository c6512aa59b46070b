//! The BVH and its traversals: nodes of up to eight child boxes over leaves of triangles stored
//! in slot order, walked with an explicit stack.

use std::mem::MaybeUninit;

use glam::Vec3A;

use super::child::{LEAF, leaf_slots};
use super::node::{Node, NodeTest};
use super::stack::{STACK, Stack};
use super::triangle::{SoaTri, WoopRay};

/// The BVH: its nodes (node 0 is the root; inner-node references index them), the triangles in
/// slot order, and the most entries a traversal can push (its worst root-to-leaf path).
pub(super) struct Bvh {
    pub(super) nodes: Vec<Node>,
    pub(super) tris: Vec<SoaTri>,
    pub(super) stack_need: usize,
}

/// A ray query: origin, direction (no `−0.0` components), the least distance, and the slot it
/// skips (the triangle the ray leaves; `u32::MAX` for none).
#[derive(Clone, Copy)]
pub(super) struct Query {
    pub(super) org: Vec3A,
    pub(super) dir: Vec3A,
    pub(super) tmin: f32,
    pub(super) skip: u32,
}

/// Evaluates `$walk` with `$stack` bound to a stack that holds the worst case of a tree needing
/// `$need` entries: on the call stack, or for a tree deeper than that allows, on the heap. (A
/// macro, not a function taking a closure: the walk must be compiled inside the function that
/// uses it, with that function's target features.)
macro_rules! with_stack {
    ($need:expr, $stack:ident => $walk:expr) => {
        if $need <= STACK {
            let mut items = [const { MaybeUninit::uninit() }; STACK];
            let $stack = Stack::new(&mut items);
            $walk
        } else {
            let mut items = vec![MaybeUninit::uninit(); $need];
            let $stack = Stack::new(&mut items);
            $walk
        }
    };
}

impl Bvh {
    /// The node behind inner-node reference `r`, tested against `ray`: entry distances, hit
    /// mask and child references.
    #[inline(always)]
    fn visit<'n, R: NodeTest>(
        &'n self,
        ray: &R,
        r: u32,
        tmin: f32,
        tmax: f32,
    ) -> ([f32; 8], u32, &'n [u32; 8]) {
        // SAFETY: inner-node references are indices into `nodes`, written by the build (which
        // pushes a node before it hands out its index); `nodes` never changes after the build.
        let n = unsafe { self.nodes.get_unchecked(r as usize) };
        let (near, mask) = ray.test(n, tmin, tmax);
        (near, mask, &n.child)
    }

    /// Closest hit of `q` below `best.0`, written to `best` as `(t, b1, b2, slot)`: descends
    /// into the nearest child box first, pushes the others with the nearer of each pushed pair
    /// on top, and skips popped entries farther than the closest hit so far.
    ///
    /// The triangle test's per-ray constants ([`WoopRay::new`]) are set up when the first leaf
    /// is reached: the walk down to it is a loop of its own (the same visits in the same
    /// order), since many queries (rays leaving the scene) reach no leaf. Set up lazily inside
    /// one loop instead, the compiler hoists it back in front.
    #[inline(always)]
    pub(super) fn closest<R: NodeTest>(&self, q: &Query, best: &mut (f32, f32, f32, u32)) {
        with_stack!(self.stack_need, stack => self.closest_in::<R>(stack, q, best))
    }

    /// [`Bvh::closest`] with `stack`.
    #[inline(always)]
    fn closest_in<R: NodeTest>(
        &self,
        mut stack: Stack<'_, (u32, f32)>,
        q: &Query,
        best: &mut (f32, f32, f32, u32),
    ) {
        let ray = R::new(q.org, q.dir);
        let mut cur = 0;
        // Boxes only, until the first leaf (`best.0` cannot change before it).
        while cur & LEAF == 0 {
            let (near, mask, child) = self.visit(&ray, cur, q.tmin, best.0);
            cur = match descend(&mut stack, near, mask, child) {
                Some(c) => c,
                None => match pop_within(&mut stack, best.0) {
                    Some(c) => c,
                    None => return,
                },
            };
        }
        let woop = WoopRay::new(q.org, q.dir);
        loop {
            if cur & LEAF != 0 {
                let (first, count) = leaf_slots(cur);
                for (k, tri) in self.tris[first..first + count].iter().enumerate() {
                    let slot = (first + k) as u32;
                    if slot == q.skip {
                        continue;
                    }
                    if let Some((t, b1, b2)) = woop.intersect_soa(tri, q.tmin, best.0) {
                        *best = (t, b1, b2, slot);
                    }
                }
            } else {
                let (near, mask, child) = self.visit(&ray, cur, q.tmin, best.0);
                if let Some(c) = descend(&mut stack, near, mask, child) {
                    cur = c;
                    continue;
                }
            }
            // The next entry still nearer than the closest hit.
            match pop_within(&mut stack, best.0) {
                Some(c) => cur = c,
                None => return,
            }
        }
    }

    /// Whether anything other than slot `q.skip` lies in `(q.tmin, tmax)`: unordered descent,
    /// stopping at the first hit; the triangle test is set up at the first leaf, as in
    /// [`Bvh::closest`].
    #[inline(always)]
    pub(super) fn occluded<R: NodeTest>(&self, q: &Query, tmax: f32) -> bool {
        with_stack!(self.stack_need, stack => self.occluded_in::<R>(stack, q, tmax))
    }

    /// [`Bvh::occluded`] with `stack`.
    #[inline(always)]
    fn occluded_in<R: NodeTest>(&self, mut stack: Stack<'_, u32>, q: &Query, tmax: f32) -> bool {
        let ray = R::new(q.org, q.dir);
        let mut cur = 0;
        while cur & LEAF == 0 {
            let (_, mask, child) = self.visit(&ray, cur, q.tmin, tmax);
            cur = match descend_any(&mut stack, mask, child) {
                Some(c) => c,
                None => match stack.pop() {
                    Some(c) => c,
                    None => return false,
                },
            };
        }
        let woop = WoopRay::new(q.org, q.dir);
        loop {
            if cur & LEAF != 0 {
                let (first, count) = leaf_slots(cur);
                for (k, tri) in self.tris[first..first + count].iter().enumerate() {
                    if (first + k) as u32 != q.skip
                        && woop.intersect_soa(tri, q.tmin, tmax).is_some()
                    {
                        return true;
                    }
                }
            } else {
                let (_, mask, child) = self.visit(&ray, cur, q.tmin, tmax);
                if let Some(c) = descend_any(&mut stack, mask, child) {
                    cur = c;
                    continue;
                }
            }
            match stack.pop() {
                Some(c) => cur = c,
                None => return false,
            }
        }
    }
}

/// Pushes the children of a closest-hit node visit (entry distances `near`, hit `mask`, child
/// references `child`) and returns the nearest one to descend into, or `None` when no child
/// box is hit: the nearest child first, the others pushed with the nearer of each pushed pair
/// on top.
#[inline(always)]
fn descend(
    stack: &mut Stack<'_, (u32, f32)>,
    near: [f32; 8],
    mut mask: u32,
    child: &[u32; 8],
) -> Option<u32> {
    if mask == 0 {
        return None;
    }
    let i0 = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    let mut nearest = (child[i0], near[i0]);
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let c = (child[i], near[i]);
        let pushed = if c.1 < nearest.1 {
            core::mem::replace(&mut nearest, c)
        } else {
            c
        };
        stack.push_nearer_on_top(pushed);
    }
    Some(nearest.0)
}

/// Pops the next entry not farther than `tmax` (`None` when the stack runs out).
#[inline(always)]
fn pop_within(stack: &mut Stack<'_, (u32, f32)>, tmax: f32) -> Option<u32> {
    loop {
        let (r, t) = stack.pop()?;
        if t <= tmax {
            return Some(r);
        }
    }
}

/// Pushes the hit children of an any-hit node visit but the first, which it returns (`None`
/// when no child box is hit).
#[inline(always)]
fn descend_any(stack: &mut Stack<'_, u32>, mut mask: u32, child: &[u32; 8]) -> Option<u32> {
    if mask == 0 {
        return None;
    }
    let i0 = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        stack.push(child[i]);
    }
    Some(child[i0])
}
