//! Centreline profile and arc length (docs/model.md §3.2, §3.6, §10.3).

use crate::testing::Pcg32;
use crate::weave::arc_length::ArcLength;
use crate::weave::arc_length::ArcTable;
use crate::weave::hit::YarnFamily;
use crate::weave::pattern::WeavePattern;
use crate::weave::profile::centreline;

fn random_pattern(w: usize, h: usize, seed: u64) -> WeavePattern {
    let mut r = Pcg32::new(seed, 0);
    let rows: Vec<Vec<u8>> = (0..h)
        .map(|_| (0..w).map(|_| (r.next_u64() & 1) as u8).collect())
        .collect();
    WeavePattern::from_rows(&rows).unwrap()
}

#[test]
fn eq1_is_reproduced() {
    // Warp sequence 0,0,1,0 along U, x = 4t (paper Eq. 1, corrected first interval).
    let p = WeavePattern::parse("0010").unwrap();
    let n = 400_000;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let y = centreline(&p, YarnFamily::Warp, 0, 4.0 * t).y;
        if (0.375..=0.875).contains(&t) {
            let e = (y - (4.0 * std::f64::consts::PI * t).sin()).abs();
            assert!(e <= 1e-12, "t = {t}: {y}");
        } else {
            assert!((y + 1.0).abs() <= 1e-12, "t = {t}: {y}");
        }
    }
}

#[test]
fn continuous_c1_periodic_at_centres_and_seams() {
    let p = random_pattern(7, 5, 1);
    let h = 1e-7;
    for fam in [YarnFamily::Warp, YarnFamily::Weft] {
        let n = if fam == YarnFamily::Warp { 7 } else { 5 };
        for yarn in -6i64..6 {
            for k in -2 * n..3 * n {
                // Cell centres (piece joints) and cell borders (tile seams at multiples of n).
                for x in [k as f64 + 0.5, k as f64] {
                    let a = centreline(&p, fam, yarn, x - h);
                    let b = centreline(&p, fam, yarn, x + h);
                    assert!((a.y - b.y).abs() < 4.0 * h * 2.0, "Y jump at {x}");
                    assert!((a.dy - b.dy).abs() < 1e-5, "Y' jump at {x}: {a:?} {b:?}");
                    let c = centreline(&p, fam, yarn, x);
                    assert!(c.y.abs() <= 1.0 + 1e-12);
                    // Period of the tile, along the yarn and across the yarns.
                    let yarn_period = if fam == YarnFamily::Warp { 5 } else { 7 };
                    let e = centreline(&p, fam, yarn + yarn_period, x - 2.0 * n as f64);
                    assert!((c.y - e.y).abs() < 1e-9 && (c.dy - e.dy).abs() < 1e-9);
                }
                // Y' = 0 at every centre.
                assert!(centreline(&p, fam, yarn, k as f64 + 0.5).dy.abs() < 1e-12);
            }
        }
    }
    // Analytic Y' against central differences.
    for i in 0..2000 {
        let x = -3.0 + i as f64 * 0.0071;
        let c = centreline(&p, YarnFamily::Warp, 2, x);
        let fd = (centreline(&p, YarnFamily::Warp, 2, x + 1e-6).y
            - centreline(&p, YarnFamily::Warp, 2, x - 1e-6).y)
            / 2e-6;
        assert!((c.dy - fd).abs() < 1e-5, "{x}: {} vs {fd}", c.dy);
    }
}

#[test]
fn constant_rows_are_flat() {
    let p = WeavePattern::from_fn(5, 3, |i, _| i != 1).unwrap();
    for k in 0..500 {
        let x = -10.0 + k as f64 * 0.05;
        let a = centreline(&p, YarnFamily::Warp, 0, x);
        assert_eq!((a.y, a.dy.abs()), (1.0, 0.0));
        let b = centreline(&p, YarnFamily::Warp, 1, x);
        assert_eq!((b.y, b.dy.abs()), (-1.0, 0.0));
    }
}

/// Dense composite Simpson of `sqrt(1 + (A·Y')²)` along a yarn (cell units).
fn dense_length(p: &WeavePattern, fam: YarnFamily, yarn: i64, a: f64, x0: f64, x1: f64) -> f64 {
    let n = (((x1 - x0) * 4000.0).ceil() as usize).max(2) & !1;
    let h = (x1 - x0) / n as f64;
    let f = |x: f64| {
        let d = a * centreline(p, fam, yarn, x).dy;
        (1.0 + d * d).sqrt()
    };
    let mut s = f(x0) + f(x1);
    for k in 1..n {
        s += f(x0 + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn transition_length_matches_dense_quadrature() {
    let plain = WeavePattern::plain();
    for a_over_delta in [0.0, 0.1, 0.25, 0.35, 0.5, 0.75, 0.95] {
        let arc = ArcLength::new(a_over_delta);
        assert!(arc.transition() >= 1.0);
        assert_eq!(arc.transition() == 1.0, a_over_delta == 0.0);
        // A plain-weave warp: every piece is a transition, piece 0 spans x ∈ [0.5, 1.5].
        for k in 0..=20 {
            let tau = k as f64 / 20.0;
            let dense = dense_length(&plain, YarnFamily::Warp, 0, a_over_delta, 0.5, 0.5 + tau);
            let gl = arc.transition_partial(tau);
            let rel = (gl - dense).abs() / dense.max(1e-300);
            assert!(
                tau == 0.0 && gl.abs() < 1e-15 || rel < 1e-5,
                "A/Δ={a_over_delta} τ={tau}: {gl} vs {dense}"
            );
        }
    }
}

#[test]
fn arc_length_is_continuous_monotone_and_exact_across_seams() {
    let p = random_pattern(6, 4, 9);
    for fam in [YarnFamily::Warp, YarnFamily::Weft] {
        let arc = ArcLength::new(0.5);
        for yarn in [-5i64, 0, 3, 11] {
            let n = if fam == YarnFamily::Warp { 6.0 } else { 4.0 };
            let (x0, x1) = (-2.0 * n - 0.3, 2.0 * n + 0.7);
            let mut prev = arc.length(&p, fam, yarn, x0);
            let steps = 20_000;
            let step = (x1 - x0) / steps as f64;
            // dl/dx ≤ sqrt(1 + (Aπ/Δ)²).
            let max_rate = (1.0 + (0.5 * std::f64::consts::PI).powi(2)).sqrt();
            for k in 1..=steps {
                let x = x0 + k as f64 * step;
                let l = arc.length(&p, fam, yarn, x);
                assert!(l > prev, "not increasing at {x}");
                assert!(l - prev <= step * max_rate * (1.0 + 1e-6), "jump at {x}");
                prev = l;
            }
            let total = arc.length(&p, fam, yarn, x1) - arc.length(&p, fam, yarn, x0);
            let dense = dense_length(&p, fam, yarn, 0.5, x0, x1);
            assert!((total - dense).abs() / dense < 1e-5, "{total} vs {dense}");
        }
    }
}

#[test]
fn arc_length_counts_equal_brute_force_on_large_patterns() {
    let p = random_pattern(2500, 1900, 4);
    let arc = ArcLength::new(0.42);
    let lt = arc.transition();
    let mut r = Pcg32::new(8, 0);
    for _ in 0..200 {
        for fam in [YarnFamily::Warp, YarnFamily::Weft] {
            let (n, lines) = match fam {
                YarnFamily::Warp => (2500i64, 1900i64),
                YarnFamily::Weft => (1900, 2500),
            };
            let yarn = (r.next_u64() % (3 * lines as u64)) as i64 - lines;
            let x = (r.f64() * 3.0 - 1.0) * n as f64;
            // Brute force: sum over every piece from piece 0 (x = 0.5) of the tile of yarn.
            let over = |k: i64| match fam {
                YarnFamily::Warp => p.get(yarn, k),
                YarnFamily::Weft => !p.get(k, yarn),
            };
            let k_end = (x - 0.5).floor() as i64;
            let tau = x - 0.5 - k_end as f64;
            let mut brute = 0.0f64;
            let (lo, hi, sign) = if k_end >= 0 {
                (0, k_end, 1.0)
            } else {
                (k_end, 0, -1.0)
            };
            for k in lo..hi {
                brute += sign * if over(k) != over(k + 1) { lt } else { 1.0 };
            }
            brute += if over(k_end) != over(k_end + 1) {
                arc.transition_partial(tau)
            } else {
                tau
            };
            let fast = arc.length(&p, fam, yarn, x);
            assert!(
                (fast - brute).abs() < 1e-9 * brute.abs().max(1.0),
                "{fam:?} {yarn} {x}: {fast} vs {brute}"
            );
        }
    }
}

/// The tabulated partial transition length (`ArcTable`, used by the hits) agrees with the
/// Gauss–Legendre evaluation within 1e-9 cells over the whole piece for amplitude/cell ratios
/// up to 0.7 (measured 1e-10 at the default 0.5), 1e-8 up to 1 (measured 2.7e-9), and so does
/// the whole arc length along a yarn.
#[test]
fn arc_table_matches_gauss_legendre() {
    let p = random_pattern(6, 4, 9);
    for a_over_delta in [0.0, 0.05, 0.25, 0.5, 0.7, 1.0] {
        let (arc, table) = (ArcLength::new(a_over_delta), ArcTable::new(a_over_delta));
        let mut worst = 0f64;
        for k in 0..=4000 {
            let tau = k as f64 / 4000.0;
            worst = worst.max((table.transition_partial(tau) - arc.transition_partial(tau)).abs());
        }
        eprintln!("A/Δ={a_over_delta}: {worst:e}");
        let tol = if a_over_delta <= 0.7 { 1e-9 } else { 1e-8 };
        assert!(worst < tol, "A/Δ={a_over_delta}: {worst:e}");
        let mut rng = Pcg32::new(17, 0);
        for _ in 0..2000 {
            let fam = if rng.f64() < 0.5 {
                YarnFamily::Warp
            } else {
                YarnFamily::Weft
            };
            let yarn = (rng.f64() * 20.0) as i64 - 10;
            let x = (rng.f64() - 0.5) * 60.0;
            let (a, b) = (arc.length(&p, fam, yarn, x), table.length(&p, fam, yarn, x));
            assert!((a - b).abs() < tol, "A/Δ={a_over_delta} x={x}: {a} vs {b}");
        }
    }
}

/// Hits on a mesh with `|dP/dU| = |dP/dV| = 1` take the material's table, hits on a mesh scaled
/// by 3 compute their arc length per hit: the same yarn length within the table's tolerance.
#[test]
fn hit_length_from_the_table_matches_the_per_hit_arc_length() {
    use crate::weave::hit::MeshPoint;
    use crate::weave::hit::PatternResult;
    use crate::weave::mapping::WeaveGeometry;
    use crate::weave::params::WeaveParams;
    use glam::{Vec2, Vec3};
    let mut prm = WeaveParams::new(random_pattern(6, 4, 3), 2.0, 3.0);
    prm.radius_warp = 0.45;
    prm.radius_weft = 0.3;
    let g = WeaveGeometry::new(prm).unwrap();
    let mut rng = Pcg32::new(23, 0);
    let mut n = 0;
    for _ in 0..2000 {
        let uv = Vec2::new(rng.f32(), rng.f32());
        let (e, a) = (0.3 + 1.2 * rng.f64(), std::f64::consts::TAU * rng.f64());
        let w = Vec3::new(
            (e.cos() * a.cos()) as f32,
            (e.cos() * a.sin()) as f32,
            e.sin() as f32,
        );
        let (PatternResult::Yarn(h1), PatternResult::Yarn(h3)) = (
            g.map(&MeshPoint::flat(uv, 1.0, 1.0), w),
            g.map(&MeshPoint::flat(uv, 3.0, 3.0), w),
        ) else {
            continue;
        };
        assert_eq!((h1.family, h1.yarn_id), (h3.family, h3.yarn_id));
        // The table's 1e-9 cells (A/Δ = 0.375 here; cells of 1/12 on the unit mesh) plus the
        // rounding of the scaled mesh's cell coordinates.
        let (l1, l3) = (h1.l, h3.l / 3.0);
        let tol = 1e-9 / 12.0 + 1e-12 * l1.abs();
        assert!((l1 - l3).abs() <= tol, "{l1} vs {l3}");
        n += 1;
    }
    assert!(n > 1000, "{n}");
}
