//! Paper Fig. 4 as a measurement (docs/model.md §10.2, Appendix A.1–A.3): the pattern mapping with
//! and without parallax against explicit swept tubes (`woven_core::reference`), orthographic
//! rays, no shading.
//!
//! For plain, twill 2/1, twill 2/2, basket 2×2 and satin 5, touching (`R = 0.5 Δ`) and thin
//! (`R = 0.35 Δ`) yarns, elevations 90°, 60°, 45°, 30° with 12 azimuths `15° + 30° k` (A.1), each
//! ray's tube hit (class warp / weft / gap, normal, UV) is compared with `WeaveGeometry::resolve`
//! at the ray's crossing with the mesh plane `z = H0` (`H0 = 0` unless marked ᵗ: `H0 = A + R`).
//! Metrics: mean `|N − N_ref|²` and mean UV error (cells) over rays where both report a yarn,
//! and the share of rays with the wrong class (warp / weft / gap; agreement = 100 − wrong).
//!
//! Run `cargo test --release -p woven-core --test fig4 -- --nocapture` to see the tables.
//! Asserted: the default (`Bracketed{4, midpoint}` on `Envelope1`) beats no parallax on every
//! metric at every oblique elevation and is no worse at 90°, and stays within the spec's measured
//! A.3.2 values (plain, twill 2/2) plus a margin.

use crate::reference::TubeHit;
use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::hit::YarnFamily;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::ParallaxMode;
use crate::weave::params::TwoStepReading;
use crate::weave::params::WeaveParams;
use crate::weave::params::YarnTop;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};
use std::time::Instant;

/// Rays per (pattern, radius, elevation): 12 azimuths × this many (override with the
/// environment variable `FIG4_RAYS_PER_AZIMUTH` for a more precise, slower run).
const RAYS_PER_AZIMUTH: usize = 250;

fn rays_per_azimuth() -> usize {
    std::env::var("FIG4_RAYS_PER_AZIMUTH")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n: &usize| n > 0)
        .unwrap_or(RAYS_PER_AZIMUTH)
}
const ELEVATIONS: [f32; 4] = [90.0, 60.0, 45.0, 30.0];

/// A method under test: label, solver, yarn top, mesh height (fraction of `A + R`).
struct Method {
    label: &'static str,
    parallax: ParallaxMode,
    yarn_top: YarnTop,
    h0: f32,
}

fn methods() -> Vec<Method> {
    use ParallaxMode::*;
    use YarnTop::*;
    // The shipped default, whatever it is (BracketedNewton{5, midpoint} on Envelope1 since
    // 15 Dec; docs/model.md §7.3 names Bracketed{4, midpoint}).
    let shipped = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0);
    let m = |label, parallax, yarn_top, h0| Method {
        label,
        parallax,
        yarn_top,
        h0,
    };
    let a = PaperTwoStep {
        reading: TwoStepReading::A,
    };
    let b = PaperTwoStep {
        reading: TwoStepReading::B,
    };
    vec![
        m("Off", Off, Envelope1, 0.0),
        m("Off/C", Off, Corrected, 0.0),
        m("Off/Cᵗ", Off, Corrected, 1.0),
        m("A", a, Centreline, 0.0),
        m("B", b, Centreline, 0.0),
        m("A/C", a, Corrected, 0.0),
        m("B/C", b, Corrected, 0.0),
        m("FP2/C", FixedPoint { n: 2 }, Corrected, 0.0),
        m("FP2/E", FixedPoint { n: 2 }, Envelope1, 0.0),
        m(
            "RF2/C",
            Bracketed {
                iters: 2,
                midpoint: false,
            },
            Corrected,
            0.0,
        ),
        m("default", shipped.parallax, shipped.yarn_top, shipped.h0),
        m("exact", shipped.parallax, Exact, shipped.h0),
    ]
}
const OFF: usize = 0;
const DEFAULT: usize = 10;

#[derive(Clone, Copy, Default)]
struct Acc {
    both: usize,
    wrong: usize,
    /// Truth a yarn, method a gap.
    missed: usize,
    /// Truth a gap, method a yarn.
    false_hit: usize,
    /// Either reports a yarn (coverage union).
    either: usize,
    normal_err: f64,
    uv_err: f64,
}

#[derive(Clone, Copy)]
struct Metrics {
    /// Mean |N − N_ref|² over rays both hit.
    normal: f64,
    /// Mean UV error (cells) over rays both hit.
    uv: f64,
    /// Wrong class, % of all rays.
    wrong: f64,
    /// Truth yarn, method gap, % of all rays.
    missed: f64,
    /// Truth gap, method yarn, % of all rays.
    false_hit: f64,
    /// Coverage IoU (yarn vs gap).
    iou: f64,
}

struct Row {
    pattern: &'static str,
    radius: f32,
    elevation: f32,
    see_through: f64,
    metrics: Vec<Metrics>,
}

fn class(r: &PatternResult) -> Option<YarnFamily> {
    match r {
        PatternResult::Yarn(h) => Some(h.family),
        PatternResult::Gap => None,
    }
}

/// The A.3.2 "default" column (UV error in cells, wrong %), `H0 = 0`.
fn spec_default(pattern: &str, radius: f32, elevation: f32) -> Option<(f64, f64)> {
    let table: &[(&str, f32, f32, f64, f64)] = &[
        ("plain", 0.5, 90.0, 0.000, 0.5),
        ("plain", 0.5, 60.0, 0.037, 3.0),
        ("plain", 0.5, 45.0, 0.067, 5.1),
        ("plain", 0.5, 30.0, 0.120, 10.6),
        ("plain", 0.35, 90.0, 0.000, 0.0),
        ("plain", 0.35, 60.0, 0.006, 5.7),
        ("plain", 0.35, 45.0, 0.013, 3.6),
        ("plain", 0.35, 30.0, 0.026, 4.0),
        ("twill 2/2", 0.5, 90.0, 0.000, 0.3),
        ("twill 2/2", 0.5, 60.0, 0.018, 2.1),
        ("twill 2/2", 0.5, 45.0, 0.032, 2.8),
        ("twill 2/2", 0.5, 30.0, 0.052, 4.0),
        ("twill 2/2", 0.35, 90.0, 0.000, 0.0),
        ("twill 2/2", 0.35, 60.0, 0.007, 5.4),
        ("twill 2/2", 0.35, 45.0, 0.018, 7.7),
        ("twill 2/2", 0.35, 30.0, 0.036, 7.6),
    ];
    table
        .iter()
        .find(|r| r.0 == pattern && r.1 == radius && r.2 == elevation)
        .map(|r| (r.3, r.4))
}

fn measure(
    name: &'static str,
    pattern: &WeavePattern,
    radius: f32,
    rng: &mut Pcg32,
    methods: &[Method],
    trace_time: &mut f64,
) -> Vec<Row> {
    let (h, w) = (pattern.height(), pattern.width());
    let tubes = TubeSet::new(pattern, TubeParams::unit_cells(radius)).unwrap();
    let geoms: Vec<WeaveGeometry> = methods
        .iter()
        .map(|m| {
            let mut p = WeaveParams::new(pattern.clone(), 1.0, 1.0);
            p.radius_warp = radius;
            p.radius_weft = radius;
            p.h0 = m.h0;
            p.parallax = m.parallax;
            p.yarn_top = m.yarn_top;
            WeaveGeometry::new(p).unwrap()
        })
        .collect();
    let hh = tubes.half_height();
    let cells = Vec2::new(w as f32, h as f32);
    let mut rows = Vec::new();
    for &elev in &ELEVATIONS {
        let e = elev.to_radians();
        let mut acc = vec![Acc::default(); methods.len()];
        let mut gaps = 0usize;
        let mut rays = 0usize;
        for k in 0..12 {
            let phi = (15.0 + 30.0 * k as f32).to_radians();
            let wo = Vec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).normalize();
            let n = rays_per_azimuth();
            for r in 0..n {
                // Stratified in u, random in v: crossings of z = 0 over one tile.
                let p0 = Vec3::new(
                    (r as f32 + rng.f32()) / n as f32 * w as f32,
                    rng.f32() * h as f32,
                    0.0,
                );
                let origin = p0 + wo * ((hh + 1.0) / wo.z);
                let t0 = Instant::now();
                let truth: Option<TubeHit> = tubes.intersect(origin, -wo, 1e3);
                *trace_time += t0.elapsed().as_secs_f64();
                rays += 1;
                if truth.is_none() {
                    gaps += 1;
                }
                for (mi, (m, g)) in methods.iter().zip(&geoms).enumerate() {
                    // The mesh plane z = H0 (H0 = h0 · (A + R)).
                    let pm = p0 + wo * (m.h0 * hh / wo.z);
                    let mp = MeshPoint::flat(tubes.uv_of(pm), w as f32, h as f32);
                    let res = g.resolve(&mp, wo);
                    let a = &mut acc[mi];
                    let (ours, theirs) = (class(&res), truth.map(|t| t.family));
                    if ours != theirs {
                        a.wrong += 1;
                    }
                    match (ours.is_some(), theirs.is_some()) {
                        (false, true) => a.missed += 1,
                        (true, false) => a.false_hit += 1,
                        _ => {}
                    }
                    if ours.is_some() || theirs.is_some() {
                        a.either += 1;
                    }
                    if let (PatternResult::Yarn(y), Some(t)) = (res, truth) {
                        a.both += 1;
                        a.normal_err += (y.normal - t.normal).length_squared() as f64;
                        a.uv_err += ((y.uv - t.uv) * cells).length() as f64;
                    }
                }
            }
        }
        rows.push(Row {
            pattern: name,
            radius,
            elevation: elev,
            see_through: 100.0 * gaps as f64 / rays as f64,
            metrics: acc
                .iter()
                .map(|a| Metrics {
                    normal: a.normal_err / a.both.max(1) as f64,
                    uv: a.uv_err / a.both.max(1) as f64,
                    wrong: 100.0 * a.wrong as f64 / rays as f64,
                    missed: 100.0 * a.missed as f64 / rays as f64,
                    false_hit: 100.0 * a.false_hit as f64 / rays as f64,
                    iou: a.both as f64 / a.either.max(1) as f64,
                })
                .collect(),
        });
    }
    rows
}

fn print_table(title: &str, rows: &[Row], methods: &[Method], f: impl Fn(&Metrics) -> String) {
    println!("\n{title}");
    let mut head = format!("{:<10} {:>5} {:>4} {:>6}", "pattern", "R/Δ", "el.", "gap%");
    for m in methods {
        head += &format!(" {:>8}", m.label);
    }
    println!("{head}");
    for r in rows {
        let mut line = format!(
            "{:<10} {:>5.2} {:>3}° {:>6.1}",
            r.pattern, r.radius, r.elevation as i32, r.see_through
        );
        for m in &r.metrics {
            line += &format!(" {:>8}", f(m));
        }
        println!("{line}");
    }
}

#[test]
fn fig4_mapping_and_parallax_against_swept_tubes() {
    let start = Instant::now();
    let patterns: Vec<(&'static str, WeavePattern)> = vec![
        ("plain", WeavePattern::plain()),
        (
            "twill 2/1",
            WeavePattern::twill(2, 1, 1, Face::Warp).unwrap(),
        ),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        ),
        ("basket 2", WeavePattern::basket(2).unwrap()),
        ("satin 5", WeavePattern::satin(5, 2, Face::Warp).unwrap()),
    ];
    let methods = methods();
    assert_eq!(methods[OFF].label, "Off");
    assert_eq!(methods[DEFAULT].label, "default");
    let mut rng = Pcg32::new(0x5EED_F164, 0);
    let mut rows = Vec::new();
    let mut trace_time = 0.0;
    for (name, p) in &patterns {
        for radius in [0.5f32, 0.35] {
            rows.extend(measure(
                name,
                p,
                radius,
                &mut rng,
                &methods,
                &mut trace_time,
            ));
        }
    }
    let rays = rows.len() * 12 * rays_per_azimuth();
    println!(
        "\nFig. 4 vs swept tubes: {rays} rays ({} per case), {:.1} s total, tube tracing {:.1} µs/ray",
        12 * rays_per_azimuth(),
        start.elapsed().as_secs_f64(),
        1e6 * trace_time / rays as f64
    );
    println!(
        "methods: Off = no parallax (Envelope1 interlace); /C = Corrected top, /E = Envelope1; \
         A, B = PaperTwoStep on the centreline; FP2 = FixedPoint{{2}}; RF2 = Bracketed{{2}} \
         (spec); default = ParallaxMode::DEFAULT (BracketedNewton{{5, midpoint}}) on Envelope1; \
         exact = the same on Exact; \
         ᵗ = mesh on the crests (H0 = A + R), else H0 = 0. gap% = see-through of the tubes."
    );
    print_table(
        "mean |N − N_ref|² (rays both hit)",
        &rows,
        &methods,
        |m| format!("{:.4}", m.normal),
    );
    print_table(
        "mean UV error, cells (rays both hit)",
        &rows,
        &methods,
        |m| format!("{:.3}", m.uv),
    );
    print_table(
        "wrong class warp/weft/gap, % of rays",
        &rows,
        &methods,
        |m| format!("{:.1}", m.wrong),
    );
    print_table(
        "coverage: missed (yarn → gap) / false hits (gap → yarn), % of rays; IoU of the yarn coverage",
        &rows,
        &methods,
        |m| format!("{:.1}/{:.1}", m.missed, m.false_hit),
    );
    print_table("coverage IoU", &rows, &methods, |m| format!("{:.4}", m.iou));

    // Default vs spec A.3.2 (reported side by side, asserted with a margin).
    println!("\ndefault vs docs/model.md A.3.2 (UV cells / wrong %):");
    let mut failures = Vec::new();
    for r in &rows {
        let d = r.metrics[DEFAULT];
        let off = r.metrics[OFF];
        if let Some((suv, swrong)) = spec_default(r.pattern, r.radius, r.elevation) {
            println!(
                "  {:<10} R {:.2} {:>2}°: ours {:.3} / {:.1}   spec {:.3} / {:.1}",
                r.pattern, r.radius, r.elevation as i32, d.uv, d.wrong, suv, swrong
            );
            if d.uv > 1.5 * suv + 0.01 || d.wrong > 1.5 * swrong + 1.5 {
                failures.push(format!(
                    "{} R {} {}°: default {:.3}/{:.1} exceeds spec {:.3}/{:.1} + margin",
                    r.pattern, r.radius, r.elevation, d.uv, d.wrong, suv, swrong
                ));
            }
        }
        if r.elevation < 90.0 {
            if !(d.normal < off.normal && d.uv < off.uv && d.wrong < off.wrong) {
                failures.push(format!(
                    "{} R {} {}°: default {:.4}/{:.3}/{:.1} does not beat Off {:.4}/{:.3}/{:.1}",
                    r.pattern,
                    r.radius,
                    r.elevation,
                    d.normal,
                    d.uv,
                    d.wrong,
                    off.normal,
                    off.uv,
                    off.wrong
                ));
            }
        } else if d.normal > off.normal + 2e-3 || d.uv > off.uv + 1e-3 || d.wrong > off.wrong + 0.5
        {
            failures.push(format!(
                "{} R {} 90°: default {:.4}/{:.3}/{:.1} worse than Off {:.4}/{:.3}/{:.1}",
                r.pattern, r.radius, d.normal, d.uv, d.wrong, off.normal, off.uv, off.wrong
            ));
        }
    }
    // The reference itself: see-through at normal incidence is (1 − 2R/Δ)² (docs/model.md §3.7,
    // within 3σ of the binomial noise), and for thin yarns it falls with obliquity (§10.2).
    for r in &rows {
        let n = (12 * rays_per_azimuth()) as f64;
        if r.elevation == 90.0 {
            let p = (1.0 - 2.0 * r.radius as f64).powi(2);
            let sigma = 100.0 * (p * (1.0 - p) / n).sqrt();
            if (r.see_through - 100.0 * p).abs() > 3.0 * sigma + 1e-9 {
                failures.push(format!(
                    "{} R {}: tube see-through {:.2} % vs (1 − 2R)² = {:.2} %",
                    r.pattern,
                    r.radius,
                    r.see_through,
                    100.0 * p
                ));
            }
        }
    }
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.pattern == b.pattern && a.radius == b.radius && b.see_through > a.see_through + 0.5 {
            failures.push(format!(
                "{} R {}: see-through grows from {}° to {}°",
                a.pattern, a.radius, a.elevation, b.elevation
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
