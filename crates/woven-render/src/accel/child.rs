//! Child references of the wide BVH nodes: an inner node's index, or a leaf's first slot and
//! triangle count packed behind the [`LEAF`] bit.

pub(super) const LEAF: u32 = 1 << 31;
pub(super) const LEAF_COUNT_BITS: u32 = 5;
/// Largest slot index a leaf reference can hold.
pub(super) const LEAF_MAX_FIRST: usize = (1 << (31 - LEAF_COUNT_BITS)) - 1;
/// Largest leaf size a reference can hold.
pub(super) const LEAF_MAX_COUNT: u32 = 1 << LEAF_COUNT_BITS;

/// First slot and length of the leaf behind reference `r` (`r & LEAF != 0`).
#[inline(always)]
pub(super) fn leaf_slots(r: u32) -> (usize, usize) {
    let first = ((r & !LEAF) >> LEAF_COUNT_BITS) as usize;
    (first, (r & (LEAF_MAX_COUNT - 1)) as usize + 1)
}
