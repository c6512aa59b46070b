//! Criterion benchmarks of the ply/fibre texture lookup (model.md §4.4), per call, over one
//! fixed stream of random yarn hits from the real pattern mapping (plain weave, 16 × 16 tiles,
//! random UVs and viewing directions, default fibre parameters):
//! * `lookup_quantised` — [`FibreDetail::lookup`] with the default 16-bit/8-bit textures;
//! * `lookup_f32` — the same algorithm on the `f32` textures;
//! * `lookup_reference` — the literal transcription of §4.4 (`f64` phases, libm trig, every
//!   vector renormalised; the session-1 algorithm), for the before/after ratio in one process;
//! * `detail_off` — the smooth yarn frame used when fibre detail is off;
//! * `fetch_quantised` / `fetch_f32` — one 1D texture fetch alone at a random angle.
//!
//! Throughput is per call (1024 calls per iteration).
//!
//! `cargo bench --bench fibre -- --warm-up-time 1 --measurement-time 2`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use std::hint::black_box;
use woven_core::PatternResult;
use woven_core::fibre::detail::{FibreDetail, FibreParams, yarn_frame};
use woven_core::fibre::texture::{Texture1D, TextureF32};
use woven_core::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
use woven_core::weave::pattern::WeavePattern;

const BATCH: usize = 1024;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn stream() -> Vec<woven_core::YarnHit> {
    let mut s = 17u64;
    let mut f = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (mix(s) >> 40) as f32 / (1u64 << 24) as f32
    };
    let geo = WeaveGeometry::new(WeaveParams::new(WeavePattern::plain(), 16.0, 16.0)).unwrap();
    let mut hits = Vec::with_capacity(BATCH);
    while hits.len() < BATCH {
        let p = MeshPoint::flat(Vec2::new(f(), f()), 1.0, 1.0);
        let (e, a) = (0.3 + 1.2 * f(), std::f32::consts::TAU * f());
        let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        if let PatternResult::Yarn(h) = geo.map(&p, wo) {
            hits.push(h);
        }
    }
    hits
}

fn bench(c: &mut Criterion) {
    let hits = stream();
    let det = FibreDetail::new(&FibreParams::default()).unwrap();
    let mut group = c.benchmark_group("fibre");
    group.throughput(Throughput::Elements(BATCH as u64));
    group.bench_function("lookup_quantised", |b| {
        b.iter(|| {
            for h in &hits {
                black_box(det.lookup(black_box(h)));
            }
        })
    });
    group.bench_function("lookup_f32", |b| {
        b.iter(|| {
            for h in &hits {
                black_box(det.lookup_f32(black_box(h)));
            }
        })
    });
    group.bench_function("lookup_reference", |b| {
        b.iter(|| {
            for h in &hits {
                black_box(det.lookup_reference(black_box(h)));
            }
        })
    });
    group.bench_function("detail_off", |b| {
        b.iter(|| {
            for h in &hits {
                black_box(yarn_frame(black_box(h)));
            }
        })
    });
    let (tq, tf) = (
        Texture1D::from_baked(&det.baked.1).unwrap(),
        TextureF32::from_baked(&det.baked.1).unwrap(),
    );
    let angles: Vec<f32> = (0..BATCH as u64)
        .map(|k| (mix(k) >> 40) as f32 / (1u64 << 24) as f32 * 40.0 - 20.0)
        .collect();
    group.bench_function("fetch_quantised", |b| {
        b.iter(|| {
            for &a in &angles {
                black_box(tq.lookup(black_box(a)));
            }
        })
    });
    group.bench_function("fetch_f32", |b| {
        b.iter(|| {
            for &a in &angles {
                black_box(tf.lookup(black_box(a)));
            }
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
