//! Unit tests of the geometry stage's solver internals: the walk's bounds, the walk order of the
//! two families and the analytic slope of the Envelope1 top.

use crate::testing::Pcg32;
use crate::weave::context::Ctx;
use crate::weave::hit::MeshPoint;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::WeavePattern;
use crate::weave::shadow::crossed_above;
use crate::weave::walk::point_above;
use crate::weave::window::Window;
use glam::{Vec2, Vec3};

/// Random rays through random points of a few patterns and radii (`R` up to the cell
/// size, where the window test of the bounds still holds, and beyond it).
fn random_cases(mut f: impl FnMut(&WeaveGeometry, &Ctx, &mut dyn FnMut() -> f64)) {
    let pats = [
        WeavePattern::plain(),
        WeavePattern::from_fn(4, 4, |i, j| (i + j) % 4 < 2).unwrap(),
        WeavePattern::from_fn(5, 5, |i, j| (2 * i + j) % 5 == 0).unwrap(),
    ];
    let mut rng = Pcg32::new(11, 0);
    let mut rnd = move || rng.f64();
    for pat in pats {
        for (r, h0) in [(0.5, 0.0), (0.35, 0.0), (0.45, 0.5), (1.0, -0.3)] {
            let mut prm = WeaveParams::new(pat.clone(), 2.0, 2.0);
            prm.radius_warp = r;
            prm.radius_weft = r;
            prm.h0 = h0;
            let g = WeaveGeometry::new(prm).unwrap();
            for _ in 0..400 {
                let (e, a) = (0.1 + 1.45 * rnd(), core::f64::consts::TAU * rnd());
                let w = Vec3::new(
                    (e.cos() * a.cos()) as f32,
                    (e.cos() * a.sin()) as f32,
                    e.sin() as f32,
                );
                let p = MeshPoint::flat(Vec2::new(rnd() as f32, rnd() as f32), 1.0, 1.3);
                let ctx = g.context(&p, w).unwrap();
                f(&g, &ctx, &mut rnd);
            }
        }
    }
}

/// The point bound of the shadow walk is conservative: wherever it claims `g > 0`, the
/// evaluated gap is positive (zero exceptions), and it decides a fair share of samples.
#[test]
fn point_bound_never_claims_a_crossing_away() {
    let (mut claimed, mut n) = (0u32, 0u32);
    random_cases(|g, ctx, rnd| {
        let pat = &g.params.pattern;
        for fam in [&ctx.warp, &ctx.weft] {
            let ext = fam.amp + fam.r;
            for _ in 0..8 {
                let d = ctx.h0m + (2.0 * rnd() - 1.0) * 1.1 * ext;
                let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
                if s.abs() > 1.0 {
                    continue;
                }
                let win = Window::new(pat, fam, band, fam.along0 + d * fam.g_along);
                n += 1;
                if point_above(fam, band, d, ctx.h0m, g.tops().centre_bound(fam, &win)) {
                    claimed += 1;
                    let gap = ctx.h0m - d - g.tops().in_window(fam, band, &win, d);
                    assert!(gap > 0.0, "bound claims g > 0, gap {gap} at d {d}");
                }
            }
        }
    });
    assert!(claimed > n / 20 && claimed < n, "{claimed} of {n}");
}

/// The shadow walk with the point bound gives exactly the answers of the walk that evaluates
/// every sample (thresholds over the whole layer), and the threshold shortcut of
/// `visible_at` only fires where that walk is empty.
#[test]
fn bounded_shadow_walk_equals_full_walk() {
    let (mut n, mut crossed, mut short) = (0u32, 0u32, 0u32);
    random_cases(|g, ctx, rnd| {
        for fam in [&ctx.warp, &ctx.weft] {
            let ext = fam.amp + fam.r;
            let t = ctx.h0m + (2.0 * rnd() - 1.0) * 1.05 * ext;
            let full = crossed_above::<false>(&g.tops(), ctx, fam, true, t);
            let fast = crossed_above::<true>(&g.tops(), ctx, fam, true, t);
            assert_eq!(full, fast, "t {t}");
            let nomid = crossed_above::<false>(&g.tops(), ctx, fam, false, t);
            assert_eq!(nomid, crossed_above::<true>(&g.tops(), ctx, fam, false, t));
            n += 1;
            crossed += full as u32;
            if t < ctx.h0m - ext * (1.0 + 1e-5) {
                short += 1;
                assert!(!full);
            }
        }
    });
    assert!(crossed > n / 5 && crossed < n - n / 5, "{crossed} of {n}");
    assert!(short > n / 50, "{short} of {n}");
}

/// The walk order of `solve_both` does not change its result (bit for bit), and the guess
/// of the family met first is right for most rays.
#[test]
fn walk_order_does_not_change_the_solution() {
    let (mut n, mut right) = (0u32, 0u32);
    random_cases(|g, ctx, _| {
        for newton in [false, true] {
            let x = g.parallax().solve_both_ordered(ctx, 5, true, newton, true);
            let y = g.parallax().solve_both_ordered(ctx, 5, true, newton, false);
            assert_eq!(x, y);
            if let (Some(a), Some(b)) = (x.0, x.1) {
                n += 1;
                right += ((a.1 <= b.1) == g.parallax().warp_likely_first(ctx)) as u32;
            } else if x.0.is_some() != x.1.is_some() {
                n += 1;
                right += (x.0.is_some() == g.parallax().warp_likely_first(ctx)) as u32;
            }
        }
    });
    assert!(n > 1000 && right > n / 2 + n / 10, "{right} of {n}");
}

/// The analytic slope of [`Window::envelope1_top_slope`] against central differences of
/// its own top, away from piece cuts (where `Y''` jumps).
#[test]
fn envelope1_slope_matches_central_differences() {
    let mut prm = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0);
    prm.radius_warp = 0.45;
    prm.radius_weft = 0.45;
    let g = WeaveGeometry::new(prm).unwrap();
    let pat = &g.params.pattern;
    let mut rng = Pcg32::new(3, 0);
    let mut f = move || rng.f64();
    let (mut n, mut worst) = (0, 0f64);
    for _ in 0..2000 {
        let (e, a) = (0.3 + 1.2 * f(), core::f64::consts::TAU * f());
        let w = Vec3::new(
            (e.cos() * a.cos()) as f32,
            (e.cos() * a.sin()) as f32,
            e.sin() as f32,
        );
        let p = MeshPoint::flat(Vec2::new(f() as f32, f() as f32), 1.0, 1.0);
        let ctx = g.context(&p, w).unwrap();
        for fam in [&ctx.warp, &ctx.weft] {
            let d = (2.0 * f() - 1.0) * (fam.amp + fam.r);
            let (band, s) = fam.band_s(fam.lat0 + d * fam.g_lat);
            if s.abs() > 0.95 {
                continue;
            }
            let along = fam.along0 + d * fam.g_along;
            let win = Window::new(pat, fam, band, along);
            let (top, dtop, _, _) = win.envelope1_top_slope(pat, fam, band, d);
            let (t2, _) = win.envelope1_top_pv(pat, fam, band, d);
            assert_eq!(top, t2);
            let h = 1e-6;
            let tau = |d: f64| (fam.along0 + d * fam.g_along - 0.5).rem_euclid(1.0);
            if tau(d - h) > tau(d + h) || tau(d).min(1.0 - tau(d)) < 1e-3 {
                continue;
            }
            let (tp, _) = win.envelope1_top_pv(pat, fam, band, d + h);
            let (tm, _) = win.envelope1_top_pv(pat, fam, band, d - h);
            let num = (tp - tm) / (2.0 * h);
            let err = (num - dtop).abs() / (1.0 + dtop.abs());
            worst = worst.max(err);
            n += 1;
            assert!(err < 1e-4, "d {d} s {s}: analytic {dtop}, numeric {num}");
        }
    }
    assert!(n > 1000, "{n}");
    assert!(worst < 1e-4, "{worst}");
}
