//! Per-sample code allocates nothing: the material's `resolve` and shadow test, and the tube
//! reference's queries, under a counting global allocator that counts only on the measuring
//! thread (the test harness allocates on its own threads).

use glam::{Vec2, Vec3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use woven_core::reference::shading::ExplicitYarnShading;
use woven_core::reference::{TubeParams, TubeSet};
use woven_core::testing::Pcg32;
use woven_core::{
    Face, MeshPoint, ParallaxMode, Resolved, TwoStepReading, WeavePattern, WovenMaterial,
    WovenParams, YarnTop,
};
use woven_core::{FibreParams, YarnAppearance};

/// Counts the allocations (and reallocations) made by the thread that switched counting on.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        }
    });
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

/// The allocations `f` makes on this thread.
fn allocations_in<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|on| on.set(true));
    let out = f();
    COUNTING.with(|on| on.set(false));
    (ALLOCATIONS.with(Cell::get) - before, out)
}

#[test]
fn the_counter_sees_allocations() {
    let (n, v) = allocations_in(|| std::hint::black_box(vec![1u8; 3]));
    assert_eq!((n, v.len()), (1, 3));
}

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
    let materials: Vec<WovenMaterial> = modes
        .iter()
        .flat_map(|&m| {
            [YarnTop::Envelope1, YarnTop::Exact, YarnTop::Corrected].map(|t| {
                let mut prm = WovenParams::new(pattern.clone(), 2.0, 3.0);
                prm.weave.parallax = m;
                prm.weave.yarn_top = t;
                prm.weave.radius_weft = 0.4;
                WovenMaterial::new(prm).unwrap()
            })
        })
        .collect();
    let mut rng = Pcg32::new(1, 0);
    let mut f = move || rng.f32();
    let (n, (yarns, lit)) = allocations_in(|| {
        let mut yarns = 0usize;
        let mut lit = 0.0f32;
        for m in &materials {
            for _ in 0..500 {
                let p = MeshPoint {
                    uv: Vec2::new(f() * 4.0 - 2.0, f() * 4.0 - 2.0),
                    dpdu: Vec3::new(1.0, 0.1 * f(), 0.05),
                    dpdv: Vec3::new(0.2 * f(), 1.3, -0.02),
                    ng: Vec3::new(0.05, 0.0, 1.0).normalize(),
                };
                let wo = Vec3::new(f() - 0.5, f() - 0.5, f() * 2.0 - 0.8).normalize();
                let wi = Vec3::new(f() - 0.5, f() - 0.5, f()).normalize();
                if let Resolved::Yarn(y) = m.resolve(&p, wo) {
                    yarns += 1;
                    lit += m.shadow(&y, &p, wo, wi);
                    let q = m.shadow_query(&y, &p, wo);
                    lit += m.shadow_with(&q, wi) + m.shadow_with(&q, -wi);
                    if let Some(ray) = m.shadow_ray(&y, &p, wo, wi) {
                        assert!(ray.reach > 0.0);
                        lit += m.shadow_from(&y, &p, wi);
                    }
                    lit += m.occludes(&p, -wi) as u32 as f32;
                }
            }
        }
        (yarns, lit)
    });
    assert_eq!(n, 0, "allocations in resolve and the shadow tests");
    assert!(yarns > 1000 && lit > 0.0);
}

#[test]
fn tube_queries_do_not_allocate() {
    let tubes = TubeSet::new(
        &WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        TubeParams::unit_cells(0.35),
    )
    .unwrap();
    let shading = ExplicitYarnShading::with_fibre_detail(
        &YarnAppearance::default(),
        &FibreParams::default(),
        0.35,
    )
    .unwrap();
    let mut hits = 0usize;
    let mut points = 0usize;
    let mut inside = 0usize;
    let mut checksum = 0.0f32;
    let (n, ()) = allocations_in(|| {
        for k in 0..500 {
            let a = k as f32 * 0.618_034;
            let e = 0.5 + 0.5 * (a * 1.3).sin().abs();
            let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()).normalize();
            let target = Vec3::new((a * 7.1).fract() * 4.0, (a * 3.7).fract() * 4.0, 0.0);
            if let Some(h) = tubes.intersect(target + wo * 3.0, -wo, 10.0) {
                hits += 1;
                checksum += h.t;
                // The faithful reference's per-hit coordinates and fibre lookup.
                if let Some(tp) = tubes.tube_point(h.family, h.point) {
                    points += 1;
                    let fs = shading.fibre_at(&tubes, &tp);
                    checksum += fs.ao + fs.frame.n.z;
                }
            }
            let p = target + Vec3::new(0.0, 0.0, (a * 5.3).fract() - 0.5);
            inside += tubes.inside(p) as usize;
            checksum += tubes.signed_distance(p);
        }
    });
    assert_eq!(n, 0, "queries allocated {n} times");
    // The loop did real work (most rays hit; some points are inside).
    assert!(
        hits > 300 && points == hits && inside > 50 && checksum.is_finite(),
        "{hits} {points} {inside}"
    );
}
