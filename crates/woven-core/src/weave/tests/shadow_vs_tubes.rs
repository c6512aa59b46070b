//! Accuracy of the four-step inter-yarn shadow test (docs/model.md §8, open question 23; paper §5.3,
//! §6.3) against true visibility through the explicit swept tubes of `woven_core::reference`.
//!
//! Per sample: an orthographic camera ray (elevation uniform in 45°–90°, random azimuth) through
//! a random point of the mesh plane `z = H0 = 0`; the tubes give the visible point `P` and its
//! normal `N`, the model (`WeaveGeometry::resolve`, default solver `Bracketed{4, midpoint}` on
//! `Envelope1`) gives its yarn hit at the same mesh point. A light direction `wi` at a fixed
//! elevation (60°, 30°, 15°) and random azimuth. Truth: lit iff the ray from `P + 1e-3·N`
//! (cells) towards `wi` meets no tube. Model: `WeaveGeometry::visible` (steps 2–4 on the flat
//! mesh) with `ε_sh ∈ {0, 1e-3, 1e-2, 5e-2, 0.1, 0.15, 0.2, 0.25, 0.35, 0.5}·R` (the first
//! four are the sweep of open question 23), and the baseline "no shadow test" (always lit).
//!
//! Counted: samples where both the tubes and the model see a yarn and the light is in front of
//! the tube surface (`N·wi > 0`; a light behind the yarn's own surface is the BSDF's business,
//! transmission through `τ`, not the shadow test's): false-shadow rate (truth lit, model
//! shadowed) and false-lit rate (truth shadowed, model lit), in % of those samples. The share
//! of samples with `N·wi ≤ 0` is reported.
//!
//! Asserted: at 15° light, for every pattern and radius, the default `ε_sh` has a lower total
//! error than always-lit, by more than three standard errors of the paired difference; every
//! case keeps at least a quarter of its samples (the exclusions cannot empty a case).
//!
//! Run `cargo test --release -p woven-core --test shadow_vs_tubes -- --nocapture` for the tables.

use super::dir;
use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use crate::weave::shadow;
use glam::Vec3;
use std::time::Instant;

/// Camera samples per (pattern, radius, light elevation).
const SAMPLES: usize = 3000;
/// `ε_sh` as fractions of `min(R_w, R_f)` (the first four are the sweep of open question 23).
const EPS: [f32; 10] = [0.0, 1e-3, 1e-2, 5e-2, 0.1, 0.15, 0.2, 0.25, 0.35, 0.5];
const LIGHT_ELEVATIONS: [f32; 3] = [60.0, 30.0, 15.0];
/// Offset of the truth shadow ray's origin along the tube normal (cells; the tube tracing
/// tolerance is 1e-4 cells).
const OFFSET: f32 = 1e-3;

/// Counts for one (pattern, radius, light elevation).
#[derive(Default, Clone)]
struct Bucket {
    /// Samples counted (both see a yarn, light in front of the tube surface).
    n: usize,
    /// Samples where both see a yarn but `N·wi ≤ 0`.
    self_facing: usize,
    /// Camera rays lost: tube gap or model gap.
    gaps: usize,
    /// Truth shadowed among the counted.
    shadowed: usize,
    /// Per ε: (false shadow, false lit).
    errors: Vec<(usize, usize)>,
    /// Counted samples where the model's camera-side yarn (family, id) differs from the tubes'.
    mismatch: usize,
    /// Per ε: false shadows on such mismatched samples.
    fs_mismatch: Vec<usize>,
    /// Sum of |model depth − tube depth| (cells) over counted samples.
    depth_err: f64,
    /// Sum of the signed model depth − tube depth (cells; > 0: the model's point lies deeper).
    depth_bias: f64,
    /// By light azimuth sector (0: within 22.5° of ±U, along the warps; 1: of ±V, along the
    /// wefts; 2: diagonal): counted, truth shadowed, total errors per ε.
    sectors: [(usize, usize, [usize; EPS.len()]); 3],
    /// Seconds spent tracing truth shadow rays.
    trace: f64,
}

impl Bucket {
    fn pct(&self, k: usize) -> f64 {
        100.0 * k as f64 / self.n.max(1) as f64
    }
    fn total(&self, e: usize) -> usize {
        self.errors[e].0 + self.errors[e].1
    }
}

fn measure(pattern: &WeavePattern, radius: f32, light_elev: f32, rng: &mut Pcg32) -> Bucket {
    let (h, w) = (pattern.height(), pattern.width());
    let tubes = TubeSet::new(pattern, TubeParams::unit_cells(radius)).unwrap();
    let geoms: Vec<WeaveGeometry> = EPS
        .iter()
        .map(|&e| {
            let mut p = WeaveParams::new(pattern.clone(), 1.0, 1.0);
            p.radius_warp = radius;
            p.radius_weft = radius;
            p.shadow_eps = e;
            WeaveGeometry::new(p).unwrap()
        })
        .collect();
    let hh = tubes.half_height();
    let mut b = Bucket {
        errors: vec![(0, 0); EPS.len()],
        fs_mismatch: vec![0; EPS.len()],
        ..Bucket::default()
    };
    for _ in 0..SAMPLES {
        let wo = dir(45.0 + 45.0 * rng.f32(), 360.0 * rng.f32());
        let p0 = Vec3::new(rng.f32() * w as f32, rng.f32() * h as f32, 0.0);
        let az = 360.0 * rng.f32();
        let wi = dir(light_elev, az);
        let (ca, sa) = (az.to_radians().cos().abs(), az.to_radians().sin().abs());
        let cos_sector = 22.5f32.to_radians().cos();
        let sector = if ca >= cos_sector {
            0
        } else if sa >= cos_sector {
            1
        } else {
            2
        };
        let origin = p0 + wo * ((hh + 1.0) / wo.z);
        let Some(truth) = tubes.intersect(origin, -wo, 1e3) else {
            b.gaps += 1;
            continue;
        };
        let mp = MeshPoint::flat(tubes.uv_of(p0), w as f32, h as f32);
        let PatternResult::Yarn(hit) = geoms[0].resolve(&mp, wo) else {
            b.gaps += 1;
            continue;
        };
        if truth.normal.dot(wi) <= 0.0 {
            b.self_facing += 1;
            continue;
        }
        let t0 = Instant::now();
        let lit = tubes
            .intersect(truth.point + truth.normal * OFFSET, wi, 1e3)
            .is_none();
        b.trace += t0.elapsed().as_secs_f64();
        b.n += 1;
        b.sectors[sector].0 += 1;
        b.sectors[sector].1 += (!lit) as usize;
        b.shadowed += (!lit) as usize;
        let mismatch = hit.family != truth.family || hit.yarn_id != truth.yarn_id;
        b.mismatch += mismatch as usize;
        // The tube point's depth below the mesh (H0 = 0): −z.
        b.depth_err += (hit.depth + truth.point.z).abs() as f64;
        b.depth_bias += (hit.depth + truth.point.z) as f64;
        for (e, g) in geoms.iter().enumerate() {
            let model_lit = shadow::visible(g, &mp, wo, &hit, wi);
            b.sectors[sector].2[e] += (lit != model_lit) as usize;
            match (lit, model_lit) {
                (true, false) => {
                    b.errors[e].0 += 1;
                    b.fs_mismatch[e] += mismatch as usize;
                }
                (false, true) => b.errors[e].1 += 1,
                _ => {}
            }
        }
    }
    b
}

#[test]
fn four_step_shadow_test_against_tube_visibility() {
    let start = Instant::now();
    let patterns: Vec<(&str, WeavePattern)> = vec![
        ("plain", WeavePattern::plain()),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        ),
        ("basket 2", WeavePattern::basket(2).unwrap()),
    ];
    let default_eps = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0).shadow_eps;
    let default_idx = EPS
        .iter()
        .position(|&e| e == default_eps)
        .expect("the shipped ε_sh is one of the swept values");
    let mut rng = Pcg32::new(0x5AAD_0023, 0);
    let mut rows: Vec<(&str, f32, f32, Bucket)> = Vec::new();
    let mut failures = Vec::new();
    for (name, p) in &patterns {
        for radius in [0.5f32, 0.35] {
            for &el in &LIGHT_ELEVATIONS {
                let b = measure(p, radius, el, &mut rng);
                rows.push((name, radius, el, b));
            }
        }
    }
    let traced: usize = rows.iter().map(|r| r.3.n).sum();
    let trace: f64 = rows.iter().map(|r| r.3.trace).sum();
    println!(
        "\nshadow test vs tubes: {} samples per case, {traced} shadow rays ({:.0} µs/ray), {:.1} s",
        SAMPLES,
        1e6 * trace / traced.max(1) as f64,
        start.elapsed().as_secs_f64()
    );
    println!(
        "per ε_sh (fraction of R): false shadow / false lit, % of counted samples; \
         lit = no shadow test; shd = truth shadowed %, self = N·wi ≤ 0 (excluded) %"
    );
    let mut head = format!(
        "{:<10} {:>4} {:>4} {:>5} {:>5} {:>5}",
        "pattern", "R/Δ", "lgt", "n", "shd%", "self%"
    );
    for e in EPS {
        head += &format!(" {:>11}", format!("ε={e}"));
    }
    head += &format!(" {:>6}", "lit");
    println!("{head}");
    for (name, radius, el, b) in &rows {
        let mut line = format!(
            "{:<10} {:>4.2} {:>3}° {:>5} {:>5.1} {:>5.1}",
            name,
            radius,
            *el as i32,
            b.n,
            b.pct(b.shadowed),
            100.0 * b.self_facing as f64 / (b.n + b.self_facing).max(1) as f64
        );
        for &(fs, fl) in &b.errors {
            line += &format!(" {:>11}", format!("{:.1}/{:.1}", b.pct(fs), b.pct(fl)));
        }
        line += &format!(" {:>6.1}", b.pct(b.shadowed));
        println!("{line}");
    }
    println!(
        "\ncamera side: yarn mismatch (model family/id ≠ tubes') % of counted, mean |depth error| \
         and mean signed depth error (model − tubes, cells; > 0 = model deeper), and the share of the default ε_sh's false shadows that fall on mismatched hits"
    );
    for (name, radius, el, b) in &rows {
        let fs = b.errors[default_idx].0;
        println!(
            "{:<10} {:>4.2} {:>3}°  mismatch {:>5.1} %  |Δdepth| {:.4}  Δdepth {:+.4}  false shadows on mismatch {:>5.1} %",
            name,
            radius,
            *el as i32,
            b.pct(b.mismatch),
            b.depth_err / b.n.max(1) as f64,
            b.depth_bias / b.n.max(1) as f64,
            100.0 * b.fs_mismatch[default_idx] as f64 / fs.max(1) as f64
        );
    }
    // By light azimuth (all patterns and radii pooled).
    println!(
        "\ntotal error % by light azimuth sector (pooled): along U (warps) / along V (wefts) / diagonal"
    );
    let mut head = format!("{:>4}", "lgt");
    for e in EPS {
        head += &format!(" {:>17}", format!("ε={e}"));
    }
    head += &format!(" {:>17}", "lit");
    println!("{head}");
    for &el in &LIGHT_ELEVATIONS {
        let sel: Vec<&Bucket> = rows.iter().filter(|r| r.2 == el).map(|r| &r.3).collect();
        let n = |k: usize| sel.iter().map(|b| b.sectors[k].0).sum::<usize>().max(1) as f64;
        let mut line = format!("{:>3}°", el as i32);
        for e in 0..EPS.len() {
            let v: Vec<String> = (0..3)
                .map(|k| {
                    let t: usize = sel.iter().map(|b| b.sectors[k].2[e]).sum();
                    format!("{:.1}", 100.0 * t as f64 / n(k))
                })
                .collect();
            line += &format!(" {:>17}", v.join("/"));
        }
        let v: Vec<String> = (0..3)
            .map(|k| {
                let t: usize = sel.iter().map(|b| b.sectors[k].1).sum();
                format!("{:.1}", 100.0 * t as f64 / n(k))
            })
            .collect();
        line += &format!(" {:>17}", v.join("/"));
        println!("{line}");
    }
    // Totals per light elevation (all patterns and radii pooled).
    println!("\ntotal error (false shadow + false lit), % — pooled over patterns and radii");
    let mut head = format!("{:>4} {:>6}", "lgt", "n");
    for e in EPS {
        head += &format!(" {:>8}", format!("ε={e}"));
    }
    head += &format!(" {:>6}", "lit");
    println!("{head}");
    for &el in &LIGHT_ELEVATIONS {
        let sel: Vec<&Bucket> = rows.iter().filter(|r| r.2 == el).map(|r| &r.3).collect();
        let n: usize = sel.iter().map(|b| b.n).sum();
        let mut line = format!("{:>3}° {:>6}", el as i32, n);
        for e in 0..EPS.len() {
            let t: usize = sel.iter().map(|b| b.total(e)).sum();
            line += &format!(" {:>8.2}", 100.0 * t as f64 / n as f64);
        }
        let s: usize = sel.iter().map(|b| b.shadowed).sum();
        line += &format!(" {:>6.2}", 100.0 * s as f64 / n as f64);
        println!("{line}");
    }
    for (name, radius, el, b) in &rows {
        if b.n < SAMPLES / 4 {
            failures.push(format!("{name} R {radius} {el}°: only {} samples", b.n));
        }
        if *el != 15.0 {
            continue;
        }
        // The paired difference (lit errors − default errors) per sample is in {−1, 0, 1}:
        // its standard error bounds the noise of the comparison.
        let n = b.n as f64;
        let (fs, fl) = b.errors[default_idx];
        let d_mean = (b.shadowed as f64 - (fs + fl) as f64) / n;
        // Samples where exactly one of the two is wrong: |difference| = 1.
        let disagree = (b.shadowed as i64 - fl as i64 + fs as i64) as f64;
        let var = (disagree / n - d_mean * d_mean).max(0.0);
        let se = (var / n).sqrt();
        if !(d_mean > 3.0 * se && d_mean > 0.0) {
            failures.push(format!(
                "{name} R {radius} 15°: default ε_sh total error {:.1} % not below always-lit \
                 {:.1} % by 3σ ({:.2} %)",
                b.pct(fs + fl),
                b.pct(b.shadowed),
                300.0 * se
            ));
        }
    }
    println!("\ntotal {:.1} s", start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
