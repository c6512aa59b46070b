//! `resolve` and the shadow test allocate nothing (a counting global allocator; own binary).

use glam::{Vec2, Vec3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use woven_core::PatternResult;
use woven_core::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
use woven_core::weave::parallax::{ParallaxMode, TwoStepReading, YarnTop};
use woven_core::weave::pattern::WeavePattern;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Count only on the measuring thread (the test harness allocates on its own threads).
    static TRACK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if TRACK.with(|t| t.get()) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn resolve_and_shadow_allocate_nothing() {
    let pattern = WeavePattern::from_fn(300, 200, |i, j| (i * 31 + j * 17) % 7 < 3).unwrap();
    let modes = [
        ParallaxMode::DEFAULT,
        ParallaxMode::Off,
        ParallaxMode::FixedPoint { n: 3 },
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
    ];
    let geoms: Vec<WeaveGeometry> = modes
        .iter()
        .flat_map(|&m| {
            [YarnTop::Envelope1, YarnTop::Exact, YarnTop::Corrected].map(|t| {
                let mut prm = WeaveParams::new(pattern.clone(), 2.0, 3.0);
                prm.parallax = m;
                prm.yarn_top = t;
                prm.radius_weft = 0.4;
                WeaveGeometry::new(prm).unwrap()
            })
        })
        .collect();
    let mut state = 1u32;
    let mut f = move || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32
    };
    // Negative control: the counter sees an allocation made on this thread.
    TRACK.with(|t| t.set(true));
    let v = std::hint::black_box(vec![1u8; 3]);
    TRACK.with(|t| t.set(false));
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 1);
    drop(v);
    let before = ALLOCS.load(Ordering::SeqCst);
    TRACK.with(|t| t.set(true));
    let mut yarns = 0usize;
    let mut lit = 0usize;
    for g in &geoms {
        for _ in 0..500 {
            let p = MeshPoint {
                uv: Vec2::new(f() * 4.0 - 2.0, f() * 4.0 - 2.0),
                dpdu: Vec3::new(1.0, 0.1 * f(), 0.05),
                dpdv: Vec3::new(0.2 * f(), 1.3, -0.02),
                ng: Vec3::new(0.05, 0.0, 1.0).normalize(),
            };
            let wo = Vec3::new(f() - 0.5, f() - 0.5, f() * 2.0 - 0.8).normalize();
            let wi = Vec3::new(f() - 0.5, f() - 0.5, f()).normalize();
            if let PatternResult::Yarn(h) = g.resolve(&p, wo) {
                yarns += 1;
                lit += g.visible(&p, wo, &h, wi) as usize;
                if let Some(q) = g.shadow_query(&p, wo, &h) {
                    lit += g.visible_at(&q, wi) as usize;
                    let mut out = [false; 2];
                    g.visible_all(&q, &[wi, -wi], &mut out);
                    lit += out[0] as usize;
                }
            }
        }
    }
    TRACK.with(|t| t.set(false));
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "allocations in resolve/visible/visible_at"
    );
    assert!(yarns > 1000 && lit > 0);
}
