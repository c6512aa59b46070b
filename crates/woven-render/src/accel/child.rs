//! Child references of the BVH nodes: an inner node's index, or a leaf's first slot and
//! triangle count packed behind the [`LEAF`] bit.

/// Marks a leaf reference: `LEAF | first_slot << LEAF_COUNT_BITS | (count − 1)`.
pub(super) const LEAF: u32 = 1 << 31;
/// Bits of a leaf reference holding `count − 1` (the build's leaves hold at most two triangles).
pub(super) const LEAF_COUNT_BITS: u32 = 2;
/// Largest leaf size a reference can hold.
pub(super) const LEAF_MAX_COUNT: usize = 1 << LEAF_COUNT_BITS;
/// Largest first slot a leaf reference can hold.
pub(super) const LEAF_MAX_FIRST: usize = (1 << (31 - LEAF_COUNT_BITS)) - 1;

/// The reference of the leaf of `count` triangles from slot `first` (`1 ≤ count ≤
/// LEAF_MAX_COUNT`, `first ≤ LEAF_MAX_FIRST`).
#[inline]
pub(super) fn leaf(first: usize, count: usize) -> u32 {
    assert!((1..=LEAF_MAX_COUNT).contains(&count) && first <= LEAF_MAX_FIRST);
    LEAF | (first as u32) << LEAF_COUNT_BITS | (count as u32 - 1)
}

/// First slot and length of the leaf behind reference `r` (`r & LEAF != 0`).
#[inline(always)]
pub(super) fn leaf_slots(r: u32) -> (usize, usize) {
    let first = ((r & !LEAF) >> LEAF_COUNT_BITS) as usize;
    (first, (r as usize & (LEAF_MAX_COUNT - 1)) + 1)
}
