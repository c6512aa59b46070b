//! The stack traversals shared by woven's wide BVHs ([`super::bvh4::Bvh4`] and the 8-wide
//! [`super::bvh8::Bvh8`]): leaf tests, descent order and culling written once. Each layout
//! passes its box test as a closure `node(reference, tmin, tmax) -> (entry distances, hit
//! mask, child references)`, so the 8-wide test stays inside its AVX2 function (a closure
//! inherits its function's target features) and both inline into one loop.

use core::ops::Index;

use glam::Vec3A;

use super::child::{LEAF, leaf_slots};
use super::stack::{Stack, stack_items};
use super::triangle::{SoaTri, WoopRay};

/// Pushes the children of a closest-hit node visit (entry distances `near`, hit `mask`, child
/// references `child`) and returns the nearest one to descend into, or `None` when no child
/// box is hit: the nearest child first, the others pushed with the nearer of each pushed pair
/// on top. With `PAIR_FAST` the first two children are ordered by one comparison and the
/// farther one pushed as is.
#[inline(always)]
fn descend<D, const S: usize, const W: usize, const PAIR_FAST: bool>(
    stack: &mut Stack<'_, (u32, f32), S>,
    near: D,
    mut mask: u32,
    child: &[u32; W],
) -> Option<u32>
where
    D: Index<usize, Output = f32>,
{
    if mask == 0 {
        return None;
    }
    let i0 = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    let mut nearest = (child[i0], near[i0]);
    if PAIR_FAST {
        if mask == 0 {
            return Some(nearest.0);
        }
        let i1 = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let b = (child[i1], near[i1]);
        let far = if nearest.1 <= b.1 {
            b
        } else {
            core::mem::replace(&mut nearest, b)
        };
        stack.push(far);
    }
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
fn pop_within<const S: usize>(stack: &mut Stack<'_, (u32, f32), S>, tmax: f32) -> Option<u32> {
    loop {
        let (r, t) = stack.pop()?;
        if t <= tmax {
            return Some(r);
        }
    }
}

/// Closest hit below `best.0` other than slot `skip`, written to `best` as `(t, b1, b2, slot)`:
/// descends into the nearest child box first, pushes the others with the nearer of each pushed
/// pair on top, and skips popped entries farther than the closest hit so far. With
/// `PAIR_FAST` the first two children are ordered by one comparison and the farther one pushed
/// as is (the 4-wide BVH's measured fast path for its common two-child case; the 8-wide
/// traversal measured 0.9 % slower with it).
///
/// The triangle test's per-ray constants ([`WoopRay::new`] of `org`, `dir`) are set up when the
/// first leaf is reached: the walk down to it is a loop of its own (the same visits in the same
/// order), since about half the closest-hit queries of the cross-check scenes reach no leaf.
/// (Set up lazily inside one loop instead, the compiler hoisted most of it back in front.)
#[inline(always)]
pub(super) fn closest<'n, D, const S: usize, const W: usize, const PAIR_FAST: bool>(
    tris: &[SoaTri],
    org: Vec3A,
    dir: Vec3A,
    tmin: f32,
    best: &mut (f32, f32, f32, u32),
    skip: u32,
    mut node: impl FnMut(u32, f32, f32) -> (D, u32, &'n [u32; W]),
) where
    D: Index<usize, Output = f32>,
{
    let mut items = stack_items::<(u32, f32), S>();
    let mut stack = Stack::new(&mut items);
    let mut cur = 0u32;
    // Boxes only, until the first leaf (`best.0` cannot change before it).
    while cur & LEAF == 0 {
        let (near, mask, child) = node(cur, tmin, best.0);
        cur = match descend::<D, S, W, PAIR_FAST>(&mut stack, near, mask, child) {
            Some(c) => c,
            None => match pop_within(&mut stack, best.0) {
                Some(c) => c,
                None => return,
            },
        };
    }
    let woop = WoopRay::new(org, dir);
    loop {
        if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            for (k, tri) in tris[first..first + count].iter().enumerate() {
                let slot = (first + k) as u32;
                if slot == skip {
                    continue;
                }
                if let Some((t, b1, b2)) = woop.intersect_soa(tri, tmin, best.0) {
                    *best = (t, b1, b2, slot);
                }
            }
        } else {
            let (near, mask, child) = node(cur, tmin, best.0);
            if let Some(c) = descend::<D, S, W, PAIR_FAST>(&mut stack, near, mask, child) {
                cur = c;
                continue;
            }
        }
        // Pop the next entry still nearer than the closest hit.
        match pop_within(&mut stack, best.0) {
            Some(c) => cur = c,
            None => return,
        }
    }
}

/// Pushes the hit children of an any-hit node visit but the first, which it returns (`None`
/// when no child box is hit).
#[inline(always)]
fn descend_any<const S: usize, const W: usize>(
    stack: &mut Stack<'_, u32, S>,
    mut mask: u32,
    child: &[u32; W],
) -> Option<u32> {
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

/// Whether anything other than slot `skip` lies in `(tmin, tmax)`: unordered descent, stops
/// at the first hit. The triangle test is set up at the first leaf, as in [`closest`] (about
/// 70 % of the shadow queries of the cross-check scenes reach no leaf).
#[inline(always)]
pub(super) fn occluded<'n, D, const S: usize, const W: usize>(
    tris: &[SoaTri],
    org: Vec3A,
    dir: Vec3A,
    tmin: f32,
    tmax: f32,
    skip: u32,
    mut node: impl FnMut(u32, f32, f32) -> (D, u32, &'n [u32; W]),
) -> bool {
    let mut items = stack_items::<u32, S>();
    let mut stack = Stack::new(&mut items);
    let mut cur = 0u32;
    while cur & LEAF == 0 {
        let (_, mask, child) = node(cur, tmin, tmax);
        cur = match descend_any(&mut stack, mask, child) {
            Some(c) => c,
            None => match stack.pop() {
                Some(c) => c,
                None => return false,
            },
        };
    }
    let woop = WoopRay::new(org, dir);
    loop {
        if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            for (k, tri) in tris[first..first + count].iter().enumerate() {
                if (first + k) as u32 != skip && woop.intersect_soa(tri, tmin, tmax).is_some() {
                    return true;
                }
            }
        } else {
            let (_, mask, child) = node(cur, tmin, tmax);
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
