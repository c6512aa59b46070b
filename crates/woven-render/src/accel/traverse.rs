//! The stack traversals shared by woven's wide BVHs ([`super::Bvh4`] and the 8-wide
//! [`super::bvh8::Bvh8`]): leaf tests, descent order and culling written once. Each layout
//! passes its box test as a closure `node(reference, tmin, tmax) -> (entry distances, hit
//! mask, child references)`, so the 8-wide test stays inside its AVX2 function (a closure
//! inherits its function's target features) and both inline into one loop.

use core::ops::Index;

use glam::Vec3A;

use super::{LEAF, LEAF_COUNT_BITS, LEAF_MAX_COUNT, SoaTri, Stack, WoopRay};

/// First slot and length of the leaf behind reference `r` (`r & LEAF != 0`).
#[inline(always)]
fn leaf_slots(r: u32) -> (usize, usize) {
    let first = ((r & !LEAF) >> LEAF_COUNT_BITS) as usize;
    (first, (r & (LEAF_MAX_COUNT - 1)) as usize + 1)
}

/// Closest hit below `best.0` other than slot `skip`, written to `best` as `(t, b1, b2, slot)`:
/// descends into the nearest child box first, pushes the others with the nearer of each pushed
/// pair on top, and skips popped entries farther than the closest hit so far. With
/// `PAIR_FAST` the first two children are ordered by one comparison and the farther one pushed
/// as is (the 4-wide BVH's measured fast path for its common two-child case; the 8-wide
/// traversal measured 0.9 % slower with it).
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
    let mut stack = Stack::<(u32, f32), S>::new();
    let mut cur = 0u32;
    let mut woop = None;
    loop {
        if cur & LEAF != 0 {
            let woop = woop.get_or_insert_with(|| WoopRay::new(org, dir));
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
            let (near, mut mask, child) = node(cur, tmin, best.0);
            if mask != 0 {
                let i0 = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let mut nearest = (child[i0], near[i0]);
                if PAIR_FAST {
                    if mask == 0 {
                        cur = nearest.0;
                        continue;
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
                cur = nearest.0;
                continue;
            }
        }
        // Pop the next entry still nearer than the closest hit.
        loop {
            let Some((r, t)) = stack.pop() else {
                return;
            };
            if t <= best.0 {
                cur = r;
                break;
            }
        }
    }
}

/// Whether anything other than slot `skip` lies in `(tmin, tmax)`: unordered descent, stops
/// at the first hit.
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
    let mut stack = Stack::<u32, S>::new();
    let mut cur = 0u32;
    let mut woop = None;
    loop {
        if cur & LEAF != 0 {
            let woop = woop.get_or_insert_with(|| WoopRay::new(org, dir));
            let (first, count) = leaf_slots(cur);
            for (k, tri) in tris[first..first + count].iter().enumerate() {
                if (first + k) as u32 != skip && woop.intersect_soa(tri, tmin, tmax).is_some() {
                    return true;
                }
            }
        } else {
            let (_, mut mask, child) = node(cur, tmin, tmax);
            if mask != 0 {
                let i0 = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    stack.push(child[i]);
                }
                cur = child[i0];
                continue;
            }
        }
        match stack.pop() {
            Some(c) => cur = c,
            None => return false,
        }
    }
}
