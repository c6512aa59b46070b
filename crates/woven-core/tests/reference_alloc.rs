//! `TubeSet::intersect`, `inside` and `signed_distance` allocate nothing (a counting global
//! allocator that counts per thread, so the test harness's own threads do not interfere).

use glam::Vec3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use woven_core::reference::{TubeParams, TubeSet};
use woven_core::weave::pattern::{Face, WeavePattern};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Allocations made so far by the calling thread.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn queries_do_not_allocate() {
    let tubes = TubeSet::new(
        &WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        TubeParams::unit_cells(0.35),
    )
    .unwrap();
    let mut hits = 0usize;
    let mut inside = 0usize;
    let mut checksum = 0.0f32;
    let before = allocations();
    for k in 0..500 {
        let a = k as f32 * 0.618_034;
        let e = 0.5 + 0.5 * (a * 1.3).sin().abs();
        let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()).normalize();
        let target = Vec3::new((a * 7.1).fract() * 4.0, (a * 3.7).fract() * 4.0, 0.0);
        if let Some(h) = tubes.intersect(target + wo * 3.0, -wo, 10.0) {
            hits += 1;
            checksum += h.t;
        }
        let p = target + Vec3::new(0.0, 0.0, (a * 5.3).fract() - 0.5);
        inside += tubes.inside(p) as usize;
        checksum += tubes.signed_distance(p);
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "queries allocated {} times",
        after - before
    );
    // The loop did real work (most rays hit; some points are inside).
    assert!(
        hits > 300 && inside > 50 && checksum.is_finite(),
        "{hits} {inside}"
    );
    // Control: the counter does see allocations.
    let v = std::hint::black_box(vec![1u8; 64]);
    assert!(allocations() > after && v.len() == 64);
}
