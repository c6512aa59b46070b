//! Criterion benchmarks of the ply/fibre detail (docs/model.md §4.4) through the public entry
//! point: `WovenMaterial::resolve` per call over one fixed stream of random mesh points and
//! viewing directions (plain weave, 16 × 16 tiles, default fibre parameters), with the detail
//! looked up in the default 16-bit/8-bit textures (`resolve_quantised`), in the `f32` textures
//! (`resolve_f32`) and off (`resolve_detail_off`, the smooth yarn frame): the differences are
//! the lookup's cost. The lookup alone, its literal transcription and one texture fetch are
//! timed by the ignored unit test `fibre::tests::lookup::lookup_timing` in woven-core
//! (`cargo test -p woven-core --release lookup_timing -- --ignored --nocapture`).
//!
//! Throughput is per call (1024 calls per iteration).
//!
//! `cargo bench --bench fibre -- --warm-up-time 1 --measurement-time 2`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use std::hint::black_box;
use woven_core::{MeshPoint, Resolved, TexturePrecision, WeavePattern, WovenMaterial, WovenParams};

const BATCH: usize = 1024;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Mesh points and directions that all land on a yarn of `m`.
fn stream(m: &WovenMaterial) -> Vec<(MeshPoint, Vec3)> {
    let mut s = 17u64;
    let mut f = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (mix(s) >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut hits = Vec::with_capacity(BATCH);
    while hits.len() < BATCH {
        let p = MeshPoint::flat(Vec2::new(f(), f()), 1.0, 1.0);
        let (e, a) = (0.3 + 1.2 * f(), std::f32::consts::TAU * f());
        let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        if let Resolved::Yarn(_) = m.resolve(&p, wo) {
            hits.push((p, wo));
        }
    }
    hits
}

fn material(detail: bool, precision: TexturePrecision) -> WovenMaterial {
    let mut p = WovenParams::new(WeavePattern::plain(), 16.0, 16.0);
    p.fibre_detail = detail;
    p.warp.fibre.precision = precision;
    p.weft.fibre.precision = precision;
    WovenMaterial::new(p).unwrap()
}

fn bench(c: &mut Criterion) {
    let quantised = material(true, TexturePrecision::default());
    let f32_tex = material(true, TexturePrecision::F32);
    let off = material(false, TexturePrecision::default());
    let hits = stream(&quantised);
    let mut group = c.benchmark_group("fibre");
    group.throughput(Throughput::Elements(BATCH as u64));
    for (name, m) in [
        ("resolve_quantised", &quantised),
        ("resolve_f32", &f32_tex),
        ("resolve_detail_off", &off),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                for (p, wo) in &hits {
                    black_box(matches!(m.resolve(black_box(p), *wo), Resolved::Yarn(_)));
                }
            })
        });
    }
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
