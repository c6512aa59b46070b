//! Whole-render benchmark of **the default scene** (`assets/scenes/default.toml`: a 2/2 twill
//! close-up under a low sun and a sky, above a grey floor), loaded through woven-cli's scene API
//! (`woven_cli::convert::load`, the same path as `woven render`) at a reduced size so that one
//! render takes a fraction of a second: 120×90 pixels, 4 spp, the scene's own depth (8), seed 1.
//!
//! Two measurements (issue "Measure it" §1):
//!
//! 1. criterion, samples/s (`Throughput::Elements` = pixels × spp) with 1 and with 2 render
//!    threads (`RenderSettings::threads`);
//! 2. when run as a benchmark (`cargo bench`, not `cargo test`), first an **interleaved**
//!    thread-scaling table on stderr: 1-thread and 2-thread renders alternate (`REPS` each,
//!    after one untimed warm-up of each), the medians and their ratio. On a shared machine this
//!    ratio is the number to quote; criterion's two groups run minutes apart. The table also
//!    gives the CPU time of the renders (`/proc/self/stat`, Linux): CPU / wall = the cores the
//!    renders actually got (a loaded machine caps the speed-up there), CPU(2) / CPU(1) = the
//!    work the second thread adds.
//!
//! `cargo bench --bench scene -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use woven_cli::convert::{Loaded, Overrides, load};
use woven_render::{RenderControl, RenderSettings, render};

/// Reduced resolution and spp of the bench renders.
const WIDTH: u32 = 120;
const HEIGHT: u32 = 90;
const SPP: u32 = 4;
/// Interleaved repetitions per thread count in the scaling table.
const REPS: usize = 7;

fn default_scene() -> Loaded {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.toml");
    let ov = Overrides {
        spp: Some(SPP),
        resolution: Some((WIDTH, HEIGHT)),
        seed: Some(1),
        ..Overrides::default()
    };
    match load(&path, &ov) {
        Ok(l) => l,
        Err(d) => panic!("{}: {d}", path.display()),
    }
}

fn settings(l: &Loaded, threads: usize) -> RenderSettings {
    RenderSettings {
        threads: Some(threads),
        ..l.settings.clone()
    }
}

/// CPU seconds (user + system, all threads) used by this process so far, from
/// `/proc/self/stat` (Linux; clock ticks of 1/100 s). `None` elsewhere.
fn cpu_secs() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// One render's wall time in seconds (the renderer's own clock: scene loading excluded) and
/// the process CPU seconds it took (`NaN` when unavailable).
fn secs(l: &Loaded, s: &RenderSettings) -> (f64, f64) {
    let c0 = cpu_secs();
    let out = render(&l.scene, s, &RenderControl::default()).expect("render");
    black_box(&out.film.beauty);
    let cpu = match (c0, cpu_secs()) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    (out.stats.time.as_secs_f64(), cpu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The interleaved 1-vs-2-thread table (stderr): wall time, and CPU time summed over the
/// renders (10 ms ticks, so only the sum is meaningful). CPU(2) / CPU(1) is the work added by
/// the second thread (contention, scheduling); CPU / wall the cores the renders actually got,
/// which on a loaded machine caps the wall-clock speed-up whatever the code does.
fn scaling_table(l: &Loaded) {
    let (s1, s2) = (settings(l, 1), settings(l, 2));
    secs(l, &s1);
    secs(l, &s2);
    let (mut t1, mut t2) = (Vec::new(), Vec::new());
    let (mut c1, mut c2) = (0.0, 0.0);
    let wall = Instant::now();
    for _ in 0..REPS {
        let (t, c) = secs(l, &s1);
        t1.push(t);
        c1 += c;
        let (t, c) = secs(l, &s2);
        t2.push(t);
        c2 += c;
    }
    let (w1, w2): (f64, f64) = (t1.iter().sum(), t2.iter().sum());
    let samples = (WIDTH * HEIGHT * SPP) as f64;
    let (m1, m2) = (median(t1), median(t2));
    eprintln!(
        "default scene {WIDTH}x{HEIGHT}, {SPP} spp, max depth {}: {REPS} interleaved renders \
         per thread count ({:.1} s)",
        l.settings.max_depth,
        wall.elapsed().as_secs_f64()
    );
    eprintln!("| threads | median s | Msamples/s | speed-up | CPU s (sum) | CPU / wall |");
    eprintln!("|---:|---:|---:|---:|---:|---:|");
    eprintln!(
        "| 1 | {m1:.4} | {:.3} | 1.00× | {c1:.2} | {:.2} |",
        samples / m1 / 1e6,
        c1 / w1
    );
    eprintln!(
        "| 2 | {m2:.4} | {:.3} | {:.2}× | {c2:.2} | {:.2} |",
        samples / m2 / 1e6,
        m1 / m2,
        c2 / w2
    );
    eprintln!(
        "work added by the second thread: CPU(2) / CPU(1) = {:.2}",
        c2 / c1
    );
}

fn default_scene_bench(c: &mut Criterion) {
    let l = default_scene();
    // Only under `cargo bench` (criterion's harness gets `--bench`); `cargo test --benches`
    // runs each benchmark once and should stay fast.
    if std::env::args().any(|a| a == "--bench") {
        scaling_table(&l);
    }
    let mut g = c.benchmark_group("scene_default");
    g.sample_size(10);
    g.throughput(Throughput::Elements((WIDTH * HEIGHT * SPP) as u64));
    for threads in [1usize, 2] {
        let s = settings(&l, threads);
        g.bench_with_input(BenchmarkId::new("threads", threads), &s, |b, s| {
            b.iter(|| render(&l.scene, s, &RenderControl::default()).expect("render"))
        });
    }
    g.finish();
}

criterion_group!(benches, default_scene_bench);
criterion_main!(benches);
