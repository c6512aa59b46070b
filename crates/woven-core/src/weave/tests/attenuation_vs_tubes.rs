//! Paper Fig. 7 as a measurement (docs/model.md §6, §10.2; paper §5.2, Eq. 4): the double-layer
//! attenuation `τ = τ_top · τ_other` of `weave::layer` against Beer–Lambert through the explicit
//! swept tubes of `woven_core::reference`, `exp(−σ · L)` with `L` the length of the ray inside the
//! tubes (`chord_w + chord_f`), measured by tracing entries and exits through the tube set.
//!
//! Set-up: a custom, weavable 8×8 pattern with floats of both families (lengths 1–4), one tile of
//! unit cells, a flat mesh, back light at normal incidence (rays straight down, `wo = wi = n`),
//! a dense stratified (jittered) grid of rays over the tile, touching (`R = 0.5 Δ`) and thin
//! (`R = 0.35 Δ`) yarns. Classes are geometric facts of the tubes at normal incidence: a
//! vertical ray crosses warp `i` iff `|y − y_i| < R_w` and weft `j` iff `|x − x_j| < R_f` (a
//! tube swept along a curve in the `xz` plane projects onto exactly that band), so "overlap" =
//! both, "single" = one.
//!
//! `L` is the length inside the *union* of the tubes (where a warp and a weft interpenetrate, near
//! steep transitions, the shared part counts once); it is `chord_w + chord_f` elsewhere.
//!
//! Reported (run with `-- --nocapture`): per `σR`, the Pearson correlation `r` of the model's `τ`
//! with the tubes' over all rays and over the rays that cross a yarn, the same `r'` with the
//! model's extinction scaled by `k = mean L / mean R·(G_top + G_other)` (one scalar matching the
//! mean optical depths: Eq. 4's `G` has a ~4× smaller mean than the chord, so equal σ cannot
//! match), per-class means (overlap centre, overlap edge, single-layer centre, single-layer
//! edge, gap) and the σ-independent correlation of the optical depths `R·(G_top + G_other)` vs
//! `L`.
//!
//! Asserted: gaps transmit 1 in both and no gap ray has a tube chord; model and tube classes
//! agree on ≥ 99.9 % of rays; overlaps are darker on average than single layers and edges
//! brighter than centres, in the model and in the tubes; `r'` over yarn rays > 0.8 for
//! `σR ≤ 2`; optical-depth correlation > 0.85 (floors justified at the assertions).

use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::testing::Pcg32;
use crate::weave::attenuation::double_layer;
use crate::weave::attenuation::path_factor;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::WeavePattern;
use glam::Vec3;
use std::time::Instant;

/// A custom 8×8 pattern (rows = warps, 1 = warp over weft): irregular, both families float
/// (runs of 1–4 in rows and columns), every row and column interlaces.
const CUSTOM: &str = "\
11110010
01001110
10011000
00110111
11000101
01101001
10111010
00010111
";

/// Rays per cell side (the grid has `8 · RAYS_PER_CELL` rays per tile side).
const RAYS_PER_CELL: usize = 16;

/// `σ R` values (extinction times radius) at which `τ` is compared.
const SIGMA_R: [f32; 5] = [0.3, 0.6, 1.0, 2.0, 4.0];

/// One ray of the grid.
struct Sample {
    /// Truth class: 0 gap, 1 single layer, 2 overlap (two tubes).
    class: u8,
    /// Analytic lateral phases `(y − y_i)/R_w`, `(x − x_j)/R_f` of the nearest warp and weft
    /// (a band is crossed iff its `|s| < 1`).
    s: (f32, f32),
    /// Length of the vertical ray inside the tubes (world).
    chord: f32,
    /// Sum of the straight-tube chords `2R sqrt(1 − s²)` of the bands crossed (world).
    straight_chord: f32,
    /// The model's mapping: `None` for a gap, else (the hit, class 1 or 2).
    model: Option<(crate::weave::hit::YarnHit, u8)>,
}

/// Total length of the ray `o + t d` (unit `d`), `0 ≤ t ≤ tmax`, inside the tubes (unit cells):
/// alternate entry crossings (`intersect_range` from outside) and exit crossings
/// (`intersect_range` from inside finds where the ray leaves). Points within `SHELL` of the
/// surface are neither definitely inside nor outside: the ray steps through them (counting only
/// the points with a negative distance), so a graze or two touching tubes do not end, split or
/// lengthen a segment by the tracing tolerance alone.
fn inside_length(tubes: &TubeSet, o: Vec3, d: Vec3, tmax: f32) -> (f32, usize) {
    const STEP: f32 = 5e-4; // 5× the tracing tolerance of 1e-4 cells
    const SHELL: f32 = 2e-4;
    let mut t = 0.0f32;
    let mut since: Option<f32> = None;
    let mut last_surface = 0.0f32;
    let mut total = 0.0f32;
    let mut segments = 0usize;
    for _ in 0..4096 {
        if t >= tmax {
            break;
        }
        let sd = tubes.signed_distance(o + d * t);
        if sd < -SHELL {
            since.get_or_insert(t);
            let exit = tubes.intersect_range(o, d, t, tmax).map_or(tmax, |h| h.t);
            last_surface = exit;
            t = exit.max(t + STEP);
        } else if sd > SHELL {
            if let Some(s0) = since.take() {
                total += last_surface - s0;
                segments += 1;
            }
            match tubes.intersect_range(o, d, t, tmax) {
                Some(h) => {
                    since = Some(h.t);
                    last_surface = h.t;
                    t = h.t + STEP;
                }
                None => break,
            }
        } else {
            // On the surface: extend the segment only through points actually inside.
            if since.is_some() && sd <= 0.0 {
                last_surface = t;
            }
            t += STEP;
        }
    }
    if let Some(s0) = since {
        total += last_surface.min(tmax) - s0;
        segments += 1;
    }
    (total, segments)
}

/// `a > b`, false when either is NaN (a failed measurement must fail the check).
fn above(a: f64, b: f64) -> bool {
    a.partial_cmp(&b) == Some(std::cmp::Ordering::Greater)
}

fn pearson(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in xs.iter().zip(ys) {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
    }
    sxy / (sxx * syy).sqrt()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x;
        n += 1;
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn measure(pattern: &WeavePattern, radius: f32, rng: &mut Pcg32) -> Vec<Sample> {
    let (h, w) = (pattern.height(), pattern.width());
    let tubes = TubeSet::new(pattern, TubeParams::unit_cells(radius)).unwrap();
    let mut prm = WeaveParams::new(pattern.clone(), 1.0, 1.0);
    prm.radius_warp = radius;
    prm.radius_weft = radius;
    let geom = WeaveGeometry::new(prm).unwrap();
    let hh = tubes.half_height();
    let (nx, ny) = (w * RAYS_PER_CELL, h * RAYS_PER_CELL);
    let mut out = Vec::with_capacity(nx * ny);
    let down = Vec3::new(0.0, 0.0, -1.0);
    for iy in 0..ny {
        for ix in 0..nx {
            // Stratified: one jittered ray per grid square (a regular grid aliases with the band
            // edges and biases the class fractions).
            let x = (ix as f32 + rng.f32()) / RAYS_PER_CELL as f32;
            let y = (iy as f32 + rng.f32()) / RAYS_PER_CELL as f32;
            // Analytic bands (unit cells: axes at k + ½).
            let sw = (y - (y.floor() + 0.5)) / radius;
            let sf = (x - (x.floor() + 0.5)) / radius;
            let (in_w, in_f) = (sw.abs() < 1.0, sf.abs() < 1.0);
            let class = in_w as u8 + in_f as u8;
            let straight = |s: f32, inside: bool| {
                if inside {
                    2.0 * radius * (1.0 - s * s).max(0.0).sqrt()
                } else {
                    0.0
                }
            };
            let origin = Vec3::new(x, y, hh + 1.0);
            let (chord, _) = inside_length(&tubes, origin, down, 2.0 * hh + 2.0);
            let mp = MeshPoint::flat(tubes.uv_of(Vec3::new(x, y, 0.0)), w as f32, h as f32);
            let model = match geom.resolve(&mp, Vec3::Z) {
                PatternResult::Gap => None,
                PatternResult::Yarn(hit) => Some((hit, 1 + hit.other_present as u8)),
            };
            out.push(Sample {
                class,
                s: (sw, sf),
                chord,
                straight_chord: straight(sw, in_w) + straight(sf, in_f),
                model,
            });
        }
    }
    out
}

#[test]
fn fig7_double_layer_attenuation_against_tube_chords() {
    let start = Instant::now();
    let pattern = WeavePattern::parse(CUSTOM).unwrap();
    let report = pattern.weavability();
    assert!(report.is_weavable(), "{report:?}");
    assert!(report.longest_float_row >= 3 && report.longest_float_col >= 3);
    println!(
        "\nFig. 7: custom 8×8 pattern, longest floats rows {} / columns {}; {}×{} rays per tile",
        report.longest_float_row,
        report.longest_float_col,
        8 * RAYS_PER_CELL,
        8 * RAYS_PER_CELL
    );
    let mut failures = Vec::new();
    let mut rng = Pcg32::new(0xF167_0007, 0);
    for radius in [0.5f32, 0.35] {
        let t0 = Instant::now();
        let samples = measure(&pattern, radius, &mut rng);
        let n = samples.len();
        let agree = samples
            .iter()
            .filter(|s| s.model.map_or(0, |m| m.1) == s.class)
            .count();
        let agree_pct = 100.0 * agree as f64 / n as f64;
        let frac =
            |c: u8| 100.0 * samples.iter().filter(|s| s.class == c).count() as f64 / n as f64;
        println!(
            "\nR = {radius} Δ: {n} rays in {:.1} s; gap {:.1} %, single {:.1} %, overlap {:.1} %; \
             model/tube class agreement {agree_pct:.2} %",
            t0.elapsed().as_secs_f64(),
            frac(0),
            frac(1),
            frac(2)
        );
        if agree_pct < 99.9 {
            failures.push(format!(
                "R {radius}: class agreement {agree_pct:.2} % < 99.9 %"
            ));
        }
        // Tube chord vs straight-cylinder chord (slope lengthens vertical chords).
        let yarn: Vec<&Sample> = samples.iter().filter(|s| s.class > 0).collect();
        let ratio = mean(
            yarn.iter()
                .filter(|s| s.straight_chord > 0.2 * radius)
                .map(|s| (s.chord / s.straight_chord) as f64),
        );
        let chord_gap_max = samples
            .iter()
            .filter(|s| s.class == 0)
            .map(|s| s.chord)
            .fold(0.0f32, f32::max);
        println!(
            "  traced chord / straight 2R√(1−s²) sum: mean {ratio:.3}; max traced chord in gaps {chord_gap_max:.2e}"
        );
        if chord_gap_max > 1e-3 {
            failures.push(format!(
                "R {radius}: a gap ray has a tube chord {chord_gap_max}"
            ));
        }
        // σ-independent: optical depths R·ΣG vs L over yarn rays (both from the model's hit).
        let depth_model = |s: &Sample| -> f64 {
            s.model.map_or(0.0, |(hit, _)| {
                let mut g = hit.radius * path_factor(hit.s);
                if hit.other_present {
                    g += hit.radius_other * path_factor(hit.s_other);
                }
                g as f64
            })
        };
        let dm: Vec<f64> = yarn.iter().map(|s| depth_model(s)).collect();
        let dt: Vec<f64> = yarn.iter().map(|s| s.chord as f64).collect();
        let r_depth = pearson(&dm, &dt);
        let k = dt.iter().sum::<f64>() / dm.iter().sum::<f64>();
        println!(
            "  optical depth R·(G_top + G_other) vs tube chord L (yarn rays): Pearson {r_depth:.3}; \
             mean L / mean R·ΣG = {k:.2}"
        );
        println!(
            "  columns: r, r yarn = Pearson at equal σ (all rays / yarn rays); r', r' yrn = with \
             σ' = {k:.2} σ; class means m/m'/t = model at σ / model at σ' / tubes"
        );
        println!(
            "  {:>4} {:>6} {:>6} {:>6} {:>6} | {:>17} {:>17} {:>17} {:>17} {:>11}",
            "σR",
            "r",
            "r yarn",
            "r'",
            "r' yrn",
            "ov. centre m/m'/t",
            "ov. edge m/m'/t",
            "sg. centre m/m'/t",
            "sg. edge m/m'/t",
            "gap m/t"
        );
        let idx: Vec<usize> = (0..n).filter(|&i| samples[i].class > 0).collect();
        // Categories (truth bands): overlap centre = both |s| < 1/3; overlap edge = both
        // present, one |s| > 2/3; single centre |s| < 1/3; single edge |s| > 2/3; gap.
        let cat = |s: &Sample| -> Option<usize> {
            let (a, b) = (s.s.0.abs(), s.s.1.abs());
            let (lo, hi) = (a.min(b), a.max(b));
            match s.class {
                2 if hi < 1.0 / 3.0 => Some(0),
                2 if hi > 2.0 / 3.0 => Some(1),
                1 if lo < 1.0 / 3.0 => Some(2),
                1 if lo > 2.0 / 3.0 && lo < 1.0 => Some(3),
                0 => Some(4),
                _ => None,
            }
        };
        let cats: Vec<Option<usize>> = samples.iter().map(cat).collect();
        for &sr in &SIGMA_R {
            let sigma = sr / radius;
            // m: the model at the same σ; m': the model at σ' = k σ (mean optical depths
            // matched, one scalar fitted above); t: the tubes.
            let tau_model = |sig: f32| -> Vec<f64> {
                samples
                    .iter()
                    .map(|s| {
                        s.model
                            .map_or(1.0, |(hit, _)| double_layer(&hit, sig) as f64)
                    })
                    .collect()
            };
            let tau_m = tau_model(sigma);
            let tau_k = tau_model(sigma * k as f32);
            let tau_t: Vec<f64> = samples
                .iter()
                .map(|s| (-(sigma * s.chord) as f64).exp())
                .collect();
            let sub = |v: &[f64]| -> Vec<f64> { idx.iter().map(|&i| v[i]).collect() };
            let r_all = pearson(&tau_m, &tau_t);
            let r_yarn = pearson(&sub(&tau_m), &sub(&tau_t));
            let rk_all = pearson(&tau_k, &tau_t);
            let rk_yarn = pearson(&sub(&tau_k), &sub(&tau_t));
            let cmean =
                |c: usize, v: &[f64]| mean((0..n).filter(|&i| cats[i] == Some(c)).map(|i| v[i]));
            let cell = |c: usize| -> String {
                let (m, mk, t) = (cmean(c, &tau_m), cmean(c, &tau_k), cmean(c, &tau_t));
                if m.is_nan() {
                    "—".to_string()
                } else {
                    format!("{m:.3}/{mk:.3}/{t:.3}")
                }
            };
            let gap = if cmean(4, &tau_m).is_nan() {
                "—".to_string()
            } else {
                format!("{:.3}/{:.3}", cmean(4, &tau_m), cmean(4, &tau_t))
            };
            println!(
                "  {sr:>4.1} {r_all:>6.3} {r_yarn:>6.3} {rk_all:>6.3} {rk_yarn:>6.3} | {:>17} {:>17} {:>17} {:>17} {:>11}",
                cell(0),
                cell(1),
                cell(2),
                cell(3),
                gap
            );
            let tag = format!("R {radius} σR {sr}");
            // Gaps transmit exactly 1 in both (delta transmission, no tube on the ray).
            let gap_min = (0..n)
                .filter(|&i| samples[i].class == 0)
                .map(|i| tau_m[i].min(tau_t[i]))
                .fold(1.0f64, f64::min);
            if gap_min < 1.0 - 1e-6 {
                failures.push(format!("{tag}: a gap ray transmits {gap_min} < 1"));
            }
            // Overlaps darker than single layers; edges brighter than centres (each category
            // present in this set-up), in the model and in the tubes alike.
            for (v, who) in [(&tau_m, "model"), (&tau_t, "tubes")] {
                let single = mean((0..n).filter(|&i| samples[i].class == 1).map(|i| v[i]));
                let over = mean((0..n).filter(|&i| samples[i].class == 2).map(|i| v[i]));
                if !single.is_nan() && !above(single, over) {
                    failures.push(format!(
                        "{tag} {who}: overlap {over:.3} ≥ single {single:.3}"
                    ));
                }
                for (centre, edge) in [(0, 1), (2, 3)] {
                    let (c, e) = (cmean(centre, v), cmean(edge, v));
                    if !c.is_nan() && !above(e, c) {
                        failures.push(format!("{tag} {who}: edge {e:.3} ≤ centre {c:.3}"));
                    }
                }
            }
            // Correlation floor over the yarn rays with the extinction matched (the model's G is
            // a surrogate for the chord with a ~4× smaller mean, so at equal σ the two τ differ
            // by construction: r at equal σ is reported, not asserted). Measured r' over yarn
            // rays: 0.85–0.92 for σR ≤ 2 (docs/validation.md); the floor 0.8 is the brief's
            // "good, not perfect" threshold and leaves ~0.05 of margin. At σR = 4 both τ are ~0
            // except at the edges and r' (0.67–0.79) measures the edge shape only: reported.
            if sr <= 2.0 && !above(rk_yarn, 0.8) {
                failures.push(format!(
                    "{tag}: Pearson (σ matched) over yarn rays {rk_yarn:.3} ≤ 0.8"
                ));
            }
        }
        // σ-free: optical depths (measured 0.90–0.92; floor 0.85, sampling noise ~0.005).
        if !above(r_depth, 0.85) {
            failures.push(format!(
                "R {radius}: optical-depth Pearson {r_depth:.3} ≤ 0.85"
            ));
        }
    }
    println!("\nFig. 7 total {:.1} s", start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
