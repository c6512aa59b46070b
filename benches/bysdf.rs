//! Per-call cost of the woven BYSDF (via `WovenMaterial::resolve`) against `Lambert`, with and
//! without parallax and fibre detail; plus `resolve` and `shadow` per call.
//!
//! `cargo bench --bench bysdf` (short measurement times; numbers are per call).

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Vec2, Vec3};
use std::hint::black_box;
use std::time::Duration;
use woven_core::Bsdf;
use woven_core::Lambert;
use woven_core::MeshPoint;
use woven_core::ParallaxMode;
use woven_core::WeavePattern;
use woven_core::testing::Pcg32;
use woven_core::{Resolved, WovenMaterial, WovenParams, YarnPoint};

const N: usize = 1024;

struct Case {
    wo: Vec<Vec3>,
    wi: Vec<Vec3>,
    uc: Vec<f32>,
    u: Vec<Vec2>,
    mesh: Vec<MeshPoint>,
}

fn hemisphere(rng: &mut Pcg32) -> Vec3 {
    let mut w = rng.sphere();
    w.z = w.z.abs().max(0.05);
    w.normalize()
}

fn case(seed: u64) -> Case {
    let mut rng = Pcg32::new(seed, 9);
    Case {
        wo: (0..N).map(|_| hemisphere(&mut rng)).collect(),
        wi: (0..N).map(|_| hemisphere(&mut rng)).collect(),
        uc: (0..N).map(|_| rng.f32()).collect(),
        u: (0..N).map(|_| rng.vec2()).collect(),
        mesh: (0..N)
            .map(|_| MeshPoint::flat(rng.vec2(), 1.0, 1.0))
            .collect(),
    }
}

fn material(parallax: bool, detail: bool, ms: bool) -> WovenMaterial {
    let mut p = WovenParams::new(
        WeavePattern::twill(2, 2, 1, woven_core::Face::Warp).unwrap(),
        16.0,
        16.0,
    );
    if !parallax {
        p.weave.parallax = ParallaxMode::Off;
    }
    p.fibre_detail = detail;
    p.multiple_scattering = ms;
    WovenMaterial::new(p).unwrap()
}

/// Yarn points resolved at the case's UVs (gaps replaced by the next yarn found).
fn yarn_points<'a>(m: &'a WovenMaterial, c: &Case) -> Vec<(YarnPoint<'a>, usize)> {
    let mut out = Vec::with_capacity(N);
    let mut k = 0usize;
    while out.len() < N {
        let i = k % N;
        let mut p = c.mesh[i];
        p.uv += Vec2::splat(k as f32 * 1e-3);
        if let Resolved::Yarn(y) = m.resolve(&p, c.wo[i]) {
            out.push((y, i));
        }
        k += 1;
    }
    out
}

fn bench(cr: &mut Criterion) {
    let c = case(1);
    let lambert = Lambert {
        albedo: Vec3::splat(0.5),
    };
    let mut g = cr.benchmark_group("bysdf");
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    {
        let mut k = 0usize;
        g.bench_function("lambert/eval", |b| {
            b.iter(|| {
                k = (k + 1) % N;
                black_box(lambert.eval(c.wo[k], c.wi[k]))
            })
        });
        g.bench_function("lambert/pdf", |b| {
            b.iter(|| {
                k = (k + 1) % N;
                black_box(lambert.pdf(c.wo[k], c.wi[k]))
            })
        });
        g.bench_function("lambert/sample", |b| {
            b.iter(|| {
                k = (k + 1) % N;
                black_box(lambert.sample(c.wo[k], c.uc[k], c.u[k]))
            })
        });
    }
    let on_off = |b: bool| if b { "on" } else { "off" };
    for (parallax, detail, ms) in [
        (true, true, false),
        (true, true, true),
        (false, true, false),
        (true, false, false),
        (false, false, false),
    ] {
        let m = material(parallax, detail, ms);
        let tag = if ms {
            format!(
                "woven[parallax={},detail={},ms=on]",
                on_off(parallax),
                on_off(detail)
            )
        } else {
            format!(
                "woven[parallax={},detail={}]",
                on_off(parallax),
                on_off(detail)
            )
        };
        let pts = yarn_points(&m, &c);
        let mut k = 0usize;
        g.bench_function(format!("{tag}/eval"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                let (y, i) = &pts[k];
                black_box(y.eval(c.wo[*i], c.wi[k]))
            })
        });
        g.bench_function(format!("{tag}/pdf"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                let (y, i) = &pts[k];
                black_box(y.pdf(c.wo[*i], c.wi[k]))
            })
        });
        g.bench_function(format!("{tag}/sample"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                let (y, i) = &pts[k];
                black_box(y.sample(c.wo[*i], c.uc[k], c.u[k]))
            })
        });
        g.bench_function(format!("{tag}/resolve"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                black_box(matches!(m.resolve(&c.mesh[k], c.wo[k]), Resolved::Yarn(_)))
            })
        });
        g.bench_function(format!("{tag}/occludes (geometry only)"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                black_box(m.occludes(&c.mesh[k], c.wo[k]))
            })
        });
        g.bench_function(format!("{tag}/resolve+eval+sample"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                if let Resolved::Yarn(y) = m.resolve(&c.mesh[k], c.wo[k]) {
                    black_box(y.eval(c.wo[k], c.wi[k]));
                    black_box(y.sample(c.wo[k], c.uc[k], c.u[k]));
                }
            })
        });
        g.bench_function(format!("{tag}/shadow"), |b| {
            b.iter(|| {
                k = (k + 1) % N;
                let (y, i) = &pts[k];
                black_box(m.shadow(y, &c.mesh[*i], c.wo[*i], c.wi[k]))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
