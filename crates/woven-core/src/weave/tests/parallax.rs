//! Parallax (docs/model.md §7, §10.3): zero offset at normal incidence, the corrected sign against an
//! explicit straight tube, the bracketed solver against a dense march of the same yarn top
//! (A.3.5), and the yarn-top models against each other and a brute-force maximisation.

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
use crate::weave::profile::centreline;
use glam::{Vec2, Vec3};

use super::{dense_root, dir};
use crate::testing::Pcg32;

/// Cells of world size 1: the mesh is `W × H` world units for one tile.
fn geometry(pattern: WeavePattern, r: f32, mode: ParallaxMode, top: YarnTop) -> WeaveGeometry {
    let mut prm = WeaveParams::new(pattern, 1.0, 1.0);
    prm.radius_warp = r;
    prm.radius_weft = r;
    prm.parallax = mode;
    prm.yarn_top = top;
    WeaveGeometry::new(prm).unwrap()
}

fn point(g: &WeaveGeometry, cu: f32, cv: f32) -> MeshPoint {
    let (w, h) = (g.pattern().width() as f32, g.pattern().height() as f32);
    MeshPoint::flat(Vec2::new(cu / w, cv / h), w, h)
}

#[test]
fn zero_offset_at_normal_incidence() {
    let modes = [
        ParallaxMode::Off,
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        ParallaxMode::FixedPoint { n: 3 },
        ParallaxMode::Bracketed {
            iters: 4,
            midpoint: true,
        },
        ParallaxMode::Bracketed {
            iters: 2,
            midpoint: false,
        },
    ];
    let mut r = Pcg32::new(2, 0);
    for mode in modes {
        for top in [YarnTop::Centreline, YarnTop::Corrected, YarnTop::Envelope1] {
            let g = geometry(
                WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
                0.45,
                mode,
                top,
            );
            for _ in 0..500 {
                let p = point(&g, r.f32() * 4.0, r.f32() * 4.0);
                for w in [Vec3::Z, -Vec3::Z] {
                    let a = g.resolve(&p, w);
                    let b = g.map(&p, w);
                    match (a, b) {
                        (PatternResult::Yarn(a), PatternResult::Yarn(b)) => {
                            assert!((a.uv - p.uv).length() < 1e-6, "{mode:?}");
                            assert_eq!(
                                (a.family, a.yarn_id),
                                (b.family, b.yarn_id),
                                "{mode:?} {top:?}"
                            );
                            assert!((a.depth - b.depth).abs() < 1e-5);
                        }
                        (PatternResult::Gap, PatternResult::Gap) => {}
                        (a, b) => panic!("{mode:?}: {a:?} vs {b:?}"),
                    }
                }
            }
        }
    }
}

/// First hit of the ray `P0 − w t` (any `t`, from far above) with horizontal cylinders along x
/// at `y = I + ½`, `z = z_axis`, radius `r`: `(x, y, normal_z)`.
fn cylinder_hit(p0: Vec3, w: Vec3, z_axis: f64, r: f64) -> Option<(f64, f64, f64)> {
    let (px, py, pz) = (p0.x as f64, p0.y as f64, p0.z as f64);
    let (wx, wy, wz) = (w.x as f64, w.y as f64, w.z as f64);
    let mut best: Option<(f64, f64, f64, f64)> = None;
    for i in -60i64..60 {
        let yc = i as f64 + 0.5;
        // (py − wy t − yc)² + (pz − wz t − z)² = r²
        let (a0, b0) = (py - yc, pz - z_axis);
        let qa = wy * wy + wz * wz;
        let qb = -2.0 * (a0 * wy + b0 * wz);
        let qc = a0 * a0 + b0 * b0 - r * r;
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            continue;
        }
        // The camera lies at t → −∞: the entry root is the smaller one, the first hit the
        // smallest over all tubes.
        let t = (-qb - disc.sqrt()) / (2.0 * qa);
        if best.is_none_or(|b| t < b.0) {
            let y = py - wy * t;
            let z = pz - wz * t;
            best = Some((t, px - wx * t, y, (z - z_axis) / r));
        }
    }
    best.map(|b| (b.1, b.2, b.3))
}

#[test]
fn corrected_sign_lands_on_an_explicit_straight_tube() {
    // All-ones pattern: every warp is a straight tube at height +A (flat yarn, §3.2), which every
    // yarn-top model except Centreline describes exactly. Eq. 5's sign would miss by 2|r|cot(e).
    let r = 0.35f32;
    for top in [YarnTop::Corrected, YarnTop::Envelope1, YarnTop::Exact] {
        let g = geometry(
            WeavePattern::from_fn(4, 4, |_, _| true).unwrap(),
            r,
            ParallaxMode::DEFAULT,
            top,
        );
        let a = r as f64; // A = (Rw + Rf)/2
        let mut rng = Pcg32::new(5, 0);
        let (mut n, mut good, mut missed, mut far) = (0, 0, 0, 0);
        for elev in [60.0f32, 45.0, 30.0] {
            for k in 0..12 {
                let w = dir(elev, 15.0 + 30.0 * k as f32);
                for _ in 0..60 {
                    let (cu, cv) = (rng.f32() * 4.0, rng.f32() * 4.0);
                    let p = point(&g, cu, cv);
                    let truth = cylinder_hit(Vec3::new(cu, cv, 0.0), w, a, r as f64);
                    let sol = g.solve_family(&p, w, YarnFamily::Warp);
                    let Some((x, y, nz)) = truth else {
                        assert!(sol.is_none());
                        continue;
                    };
                    if nz < 0.0 {
                        continue; // entered below the tube's top: no top-surface model sees it
                    }
                    n += 1;
                    // Rays that skim a rounded top inside one piece may be missed (§7.3 step 3).
                    let Some(sol) = sol else {
                        missed += 1;
                        continue;
                    };
                    let e = ((sol.uv.x as f64 * 4.0 - x).powi(2)
                        + (sol.uv.y as f64 * 4.0 - y).powi(2))
                    .sqrt();
                    if e > 0.02 {
                        far += 1;
                    }
                    if e < 1e-3 {
                        good += 1;
                    }
                }
            }
        }
        let rate = good as f64 / n as f64;
        println!(
            "{top:?}: {n} top hits, {good} within 1e-3 cell, {far} beyond 0.02, {missed} missed"
        );
        assert!(rate > 0.97, "{top:?}: {rate}");
        assert!(missed as f64 <= 0.01 * n as f64 && far as f64 <= 0.01 * n as f64);
    }
}

#[test]
fn bracketed_solver_agrees_with_a_dense_march() {
    // Touching plain weave, default solver on Envelope1; A.3.5 measured 96.0–97.8 % agreement
    // (same hit/no-hit, |ΔUV| < 1e-3 cell) at 60°–30°; a 2-iteration solver only 46–72 %.
    for (iters, min_rate) in [(4u32, 0.94), (2, 0.0)] {
        let g = geometry(
            WeavePattern::plain(),
            0.5,
            ParallaxMode::Bracketed {
                iters,
                midpoint: true,
            },
            YarnTop::Envelope1,
        );
        let mut rng = Pcg32::new(9, 0);
        for elev in [60.0f32, 45.0, 30.0] {
            let (mut n, mut agree) = (0, 0);
            for k in 0..6 {
                let w = dir(elev, 15.0 + 60.0 * k as f32);
                let lat = (w.x * w.x + w.y * w.y).sqrt() as f64 / w.z as f64;
                for _ in 0..60 {
                    let p = point(&g, rng.f32() * 2.0, rng.f32() * 2.0);
                    for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                        n += 1;
                        let sol = g.solve_family(&p, w, fam);
                        let dense = dense_root(&g, &p, w, fam);
                        let ok = match (sol, dense) {
                            (None, None) => true,
                            (Some(s), Some(d)) => (s.ray_depth - d).abs() * lat < 1e-3,
                            _ => false,
                        };
                        agree += ok as usize;
                    }
                }
            }
            let rate = agree as f64 / n as f64;
            println!("iters {iters}, elevation {elev}: agreement {rate:.3} over {n}");
            assert!(rate >= min_rate, "iters {iters} elevation {elev}: {rate}");
            if iters == 2 {
                assert!(
                    rate < 0.94,
                    "2 iterations should not reach the 4-iteration rate"
                );
            }
        }
    }
}

#[test]
fn envelope1_is_a_lower_bound_of_the_exact_top() {
    let pat = WeavePattern::twill(2, 1, 1, Face::Warp).unwrap();
    for r in [0.5f32, 0.35] {
        let env = geometry(pat.clone(), r, ParallaxMode::Off, YarnTop::Envelope1);
        let exact = geometry(pat.clone(), r, ParallaxMode::Off, YarnTop::Exact);
        let cen = geometry(pat.clone(), r, ParallaxMode::Off, YarnTop::Centreline);
        let mut rng = Pcg32::new(13, 0);
        for _ in 0..600 {
            let (cu, cv) = (rng.f32() * 3.0, rng.f32() * 3.0);
            let p = point(&env, cu, cv);
            for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                let e = env.yarn_top_at(&p, Vec3::Z, fam, p.uv);
                let x = exact.yarn_top_at(&p, Vec3::Z, fam, p.uv);
                let c = cen.yarn_top_at(&p, Vec3::Z, fam, p.uv);
                assert_eq!(e.is_some(), x.is_some());
                if let (Some(e), Some(x), Some(c)) = (e, x, c) {
                    assert!(e <= x + 1e-9, "{e} > {x}");
                    assert!(c <= e + 1e-9 && x <= (2.0 * r) as f64 + 1e-9);
                    // Brute force: max over ξ of h(ξ) + sqrt(ρ² − (x − ξ)²).
                    let (cu, cv) = (p.uv.x as f64 * 3.0, p.uv.y as f64 * 3.0);
                    let (along, lat, yarn) = match fam {
                        YarnFamily::Warp => (cu, cv, cv.floor() as i64),
                        YarnFamily::Weft => (cv, cu, cu.floor() as i64),
                    };
                    let s = (lat - yarn as f64 - 0.5) / r as f64;
                    let rho = r as f64 * (1.0 - s * s).max(0.0).sqrt();
                    let mut best = f64::MIN;
                    let n = 20_000;
                    for k in 0..=n {
                        let xi = along - rho + 2.0 * rho * k as f64 / n as f64;
                        let h = r as f64 * centreline(exact.pattern(), fam, yarn, xi).y;
                        best = best.max(h + (rho * rho - (xi - along).powi(2)).max(0.0).sqrt());
                    }
                    assert!((x - best).abs() < 1e-6, "exact {x} vs brute {best}");
                }
            }
        }
    }
}

/// `resolve` (both families walked and refined together, the deeper family's refinement cut
/// short once its bracket lies below the other's) against each family solved on its own
/// (`solve_family`, full refinement): the family met first along the ray wins, with exactly
/// its solution's depth, and the hit's centreline height and tangent are those of the
/// explicit profile at the hit's UV. Differences are only allowed at near-ties (the two tops
/// within 1e-3 R of each other), where the solutions' residuals decide.
#[test]
fn resolve_picks_the_family_met_first_with_its_own_solution() {
    for (pattern, r) in [
        (WeavePattern::plain(), 0.5f32),
        (WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(), 0.5),
        (WeavePattern::satin(5, 2, Face::Warp).unwrap(), 0.35),
    ] {
        let g = geometry(pattern, r, ParallaxMode::DEFAULT, YarnTop::Envelope1);
        let (w, h) = (g.pattern().width() as f32, g.pattern().height() as f32);
        let mut rng = Pcg32::new(77, 0);
        let (mut both, mut ties) = (0usize, 0usize);
        for _ in 0..3000 {
            let p = point(&g, rng.f32() * w, rng.f32() * h);
            let wo = dir(25.0 + 65.0 * rng.f32(), 360.0 * rng.f32());
            let sw = g.solve_family(&p, wo, YarnFamily::Warp);
            let sf = g.solve_family(&p, wo, YarnFamily::Weft);
            let expect = match (sw, sf) {
                (None, None) => None,
                (Some(a), None) => Some((YarnFamily::Warp, a)),
                (None, Some(b)) => Some((YarnFamily::Weft, b)),
                (Some(a), Some(b)) => {
                    both += 1;
                    if (a.top_depth - b.top_depth).abs() < 1e-3 * r as f64 {
                        ties += 1;
                        continue;
                    }
                    if a.top_depth <= b.top_depth {
                        Some((YarnFamily::Warp, a))
                    } else {
                        Some((YarnFamily::Weft, b))
                    }
                }
            };
            match (g.resolve(&p, wo), expect) {
                (PatternResult::Gap, None) => {}
                (PatternResult::Yarn(hit), Some((fam, sol))) => {
                    assert_eq!(hit.family, fam);
                    assert_eq!(hit.depth, sol.top_depth as f32);
                    assert_eq!(hit.uv, sol.uv);
                    let (cu, cv) = (hit.uv.x as f64 * w as f64, hit.uv.y as f64 * h as f64);
                    let along = if fam == YarnFamily::Warp { cu } else { cv };
                    let pv = centreline(g.pattern(), fam, hit.yarn_id, along);
                    let amp = r as f64; // A = (R_w + R_f)/2, cells of world size 1
                    assert!((hit.centre_height as f64 - amp * pv.y).abs() < 1e-4);
                    let e = if fam == YarnFamily::Warp {
                        Vec3::X
                    } else {
                        Vec3::Y
                    };
                    let t = (e + Vec3::Z * (amp * pv.dy) as f32).normalize();
                    assert!(
                        (hit.tangent - t).length() < 1e-4,
                        "{:?} vs {t:?}",
                        hit.tangent
                    );
                }
                (res, exp) => panic!("resolve {res:?}, expected {exp:?}"),
            }
        }
        // Both families are candidates on a good share of rays; near-ties are rare.
        assert!(both > 300 && ties * 100 < both, "{both} both, {ties} ties");
    }
}
