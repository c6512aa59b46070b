//! Criterion benchmarks of the woven material's geometry stage through its public entry points:
//! pattern mapping, parallax + mapping and the inter-yarn shadow test, per call, over one fixed
//! stream of random UVs and directions, for 2x2, 1024x1024 and 16384x16384 random patterns (the
//! cost must not grow with the pattern beyond cache effects). Fibre detail is off, so `resolve`
//! is the geometry stage plus the yarn point's attenuation and view terms; `occludes` is the
//! parallax depth search alone. Throughput is reported per call (1024 calls per iteration).
//!
//! `cargo bench --bench geometry -- --warm-up-time 1 --measurement-time 2`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use std::hint::black_box;
use woven_core::{MeshPoint, ParallaxMode, Resolved, WeavePattern, WovenMaterial, WovenParams};

const BATCH: usize = 1024;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn random_pattern(n: usize) -> WeavePattern {
    WeavePattern::from_fn(n, n, |i, j| mix((i as u64) << 32 | j as u64) & 1 == 1).unwrap()
}

struct Sample {
    p: MeshPoint,
    wo: Vec3,
    wi: Vec3,
}

fn stream() -> Vec<Sample> {
    let mut s = 7u64;
    let mut f = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (mix(s) >> 40) as f32 / (1u64 << 24) as f32
    };
    let dir = |e: f32, a: f32| Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
    (0..BATCH)
        .map(|_| Sample {
            p: MeshPoint::flat(Vec2::new(f(), f()), 1.0, 1.0),
            wo: dir(0.3 + 1.2 * f(), std::f32::consts::TAU * f()),
            wi: dir(0.2 + 1.3 * f(), std::f32::consts::TAU * f()),
        })
        .collect()
}

fn material(pattern: WeavePattern, mode: ParallaxMode) -> WovenMaterial {
    // Square cells of size 1/n in UV on a unit mesh: the same yarn size for every pattern.
    let mut prm = WovenParams::new(pattern, 1.0, 1.0);
    prm.weave.parallax = mode;
    prm.weave.radius_warp = 0.45;
    prm.weave.radius_weft = 0.45;
    prm.fibre_detail = false;
    WovenMaterial::new(prm).unwrap()
}

fn resolve_all(m: &WovenMaterial, samples: &[Sample]) {
    for s in samples {
        black_box(matches!(
            m.resolve(black_box(&s.p), s.wo),
            Resolved::Yarn(_)
        ));
    }
}

fn bench(c: &mut Criterion) {
    let samples = stream();
    let sizes = [2usize, 1024, 16384];
    let patterns: Vec<WeavePattern> = sizes.iter().map(|&n| random_pattern(n)).collect();
    let mut group = c.benchmark_group("geometry");
    group.throughput(Throughput::Elements(BATCH as u64));
    for (n, pat) in sizes.iter().zip(&patterns) {
        let off = material(pat.clone(), ParallaxMode::Off);
        let def = material(pat.clone(), ParallaxMode::DEFAULT);
        let fp2 = material(pat.clone(), ParallaxMode::FixedPoint { n: 2 });
        let ill = material(
            pat.clone(),
            ParallaxMode::Bracketed {
                iters: 4,
                midpoint: true,
            },
        );
        // Without parallax: the pattern mapping at the mesh UV.
        group.bench_with_input(BenchmarkId::new("map", n), &off, |b, m| {
            b.iter(|| resolve_all(m, &samples))
        });
        // The default (BracketedNewton{5}) and the Illinois refinement of the same walk.
        group.bench_with_input(BenchmarkId::new("resolve_default", n), &def, |b, m| {
            b.iter(|| resolve_all(m, &samples))
        });
        group.bench_with_input(BenchmarkId::new("resolve_bracketed4", n), &ill, |b, m| {
            b.iter(|| resolve_all(m, &samples))
        });
        group.bench_with_input(BenchmarkId::new("resolve_fixedpoint2", n), &fp2, |b, m| {
            b.iter(|| resolve_all(m, &samples))
        });
        group.bench_with_input(BenchmarkId::new("occludes_default", n), &def, |b, m| {
            b.iter(|| {
                for s in &samples {
                    black_box(m.occludes(black_box(&s.p), s.wo));
                }
            })
        });
        let hits: Vec<_> = samples
            .iter()
            .filter_map(|s| match def.resolve(&s.p, s.wo) {
                Resolved::Yarn(y) => Some((s, y)),
                Resolved::Gap => None,
            })
            .collect();
        group.bench_with_input(BenchmarkId::new("shadow", n), &def, |b, m| {
            b.iter(|| {
                for (s, y) in hits.iter().cycle().take(BATCH) {
                    black_box(m.shadow(y, black_box(&s.p), s.wo, s.wi));
                }
            })
        });
        // Four lights per vertex through one `shadow_query` (per light: BATCH / 4 vertices).
        group.bench_with_input(BenchmarkId::new("shadow_query4", n), &def, |b, m| {
            b.iter(|| {
                let mut k = 0usize;
                for (s, y) in hits.iter().cycle().take(BATCH / 4) {
                    let q = m.shadow_query(y, black_box(&s.p), s.wo);
                    for _ in 0..4 {
                        black_box(m.shadow_with(&q, samples[k % BATCH].wi));
                        k += 1;
                    }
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
