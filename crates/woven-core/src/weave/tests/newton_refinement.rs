//! The safeguarded Newton refinement (`ParallaxMode::BracketedNewton`, docs/model.md §7.3 step 4′)
//! against the Illinois refinement of `Bracketed{4, midpoint}` and a dense march of the same
//! Envelope1 gap function (docs/model.md A.3.5): agreement at least the Illinois solver's, the
//! same root as a fully converged Illinois solve (more often within 1e-3 cells than the Illinois
//! solver), at most one yarn-top evaluation more per solve than it (the walk is shared; the
//! refinement is bounded by `iters + 1 = 6` against Illinois' 5), at least one fewer on average,
//! and finite results below and at the grazing guard and on the back side.

use crate::weave::hit::MeshPoint;
use crate::weave::hit::YarnFamily;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::ParallaxMode;
use crate::weave::params::WeaveParams;
use crate::weave::params::YarnTop;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

use super::{dense_root, dir};
use crate::testing::Pcg32;

/// The default's bound on Newton evaluations (one more than the Illinois steps).
const NEWTON_ITERS: u32 = 5;
const ILLINOIS: ParallaxMode = ParallaxMode::Bracketed {
    iters: 4,
    midpoint: true,
};
const NEWTON: ParallaxMode = ParallaxMode::BracketedNewton {
    iters: NEWTON_ITERS,
    midpoint: true,
};

/// Cells of world size 1 (the mesh is `W × H` world units for one tile), Envelope1 top.
fn geometry(pattern: WeavePattern, r: f32, mode: ParallaxMode) -> WeaveGeometry {
    let mut prm = WeaveParams::new(pattern, 1.0, 1.0);
    prm.radius_warp = r;
    prm.radius_weft = r;
    prm.parallax = mode;
    prm.yarn_top = YarnTop::Envelope1;
    WeaveGeometry::new(prm).unwrap()
}

fn point(g: &WeaveGeometry, cu: f32, cv: f32) -> MeshPoint {
    let (w, h) = (g.pattern().width() as f32, g.pattern().height() as f32);
    MeshPoint::flat(Vec2::new(cu / w, cv / h), w, h)
}

/// World lateral offset per unit depth of a direction (the cells-per-depth rate of the UV).
fn lateral(w: Vec3) -> f64 {
    (w.x * w.x + w.y * w.y).sqrt() as f64 / w.z.abs().max(0.05) as f64
}

fn patterns() -> Vec<(&'static str, WeavePattern, f32)> {
    vec![
        ("plain", WeavePattern::plain(), 0.5),
        ("plain", WeavePattern::plain(), 0.35),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
            0.5,
        ),
        (
            "satin 5",
            WeavePattern::satin(5, 2, Face::Warp).unwrap(),
            0.45,
        ),
    ]
}

#[test]
fn newton_agrees_with_a_dense_march_at_least_as_often_as_illinois() {
    // What is measured here is the shipped default.
    assert_eq!(ParallaxMode::DEFAULT, NEWTON);
    assert_eq!(
        WeaveParams::new(WeavePattern::plain(), 1.0, 1.0).parallax,
        NEWTON
    );
    for (name, pat, r) in patterns() {
        let old = geometry(pat.clone(), r, ILLINOIS);
        let new = geometry(pat.clone(), r, NEWTON);
        let mut rng = Pcg32::new(31, 0);
        for elev in [60.0f32, 45.0, 30.0, 15.0] {
            let (mut n, mut agree_old, mut agree_new) = (0usize, 0usize, 0usize);
            for k in 0..6 {
                let w = dir(elev, 15.0 + 60.0 * k as f32);
                let lat = lateral(w);
                for _ in 0..40 {
                    let (cu, cv) = (rng.f32() * 4.0, rng.f32() * 4.0);
                    let p = point(&old, cu, cv);
                    for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                        n += 1;
                        let dense = dense_root(&old, &p, w, fam);
                        let ok = |s: Option<super::FamilySolution>| match (s, dense) {
                            (None, None) => true,
                            (Some(s), Some(d)) => (s.ray_depth - d).abs() * lat < 1e-3,
                            _ => false,
                        };
                        let (so, sn) = (old.solve_family(&p, w, fam), new.solve_family(&p, w, fam));
                        if ok(so) && !ok(sn) {
                            println!(
                                "DBG {name} {r} {elev} {cu} {cv} {w:?} {fam:?} dense {dense:?} old {so:?} new {sn:?}"
                            );
                        }
                        agree_old += ok(so) as usize;
                        agree_new += ok(sn) as usize;
                    }
                }
            }
            let (ro, rn) = (agree_old as f64 / n as f64, agree_new as f64 / n as f64);
            println!("{name} R {r} el {elev}: agreement Illinois {ro:.4}, Newton {rn:.4} ({n})");
            assert!(
                rn >= ro,
                "{name} R {r} el {elev}: Newton {rn} < Illinois {ro}"
            );
            assert!(rn >= 0.92, "{name} R {r} el {elev}: Newton {rn}");
        }
    }
}

#[test]
fn newton_finds_the_converged_illinois_root_with_fewer_evaluations() {
    // Illinois with 64 steps is converged to rounding in every bracket; Newton must find the
    // same root (same bracket, so same hit / no hit) within 1e-3 cells at least as often as
    // Bracketed{4}, with at most one evaluation more on any solve and fewer on average.
    let conv = ParallaxMode::Bracketed {
        iters: 64,
        midpoint: true,
    };
    for (name, pat, r) in patterns() {
        let reference = geometry(pat.clone(), r, conv);
        let old = geometry(pat.clone(), r, ILLINOIS);
        let new = geometry(pat.clone(), r, NEWTON);
        let mut rng = Pcg32::new(5, 0);
        let (mut n, mut e_old, mut e_new) = (0u64, 0u64, 0u64);
        let (mut far_old, mut far_new) = (0u64, 0u64);
        for _ in 0..1500 {
            let w = dir(10.0 + 80.0 * rng.f32(), 360.0 * rng.f32());
            let p = point(&old, rng.f32() * 8.0, rng.f32() * 8.0);
            let rate = lateral(w) + 1.0;
            for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                let (a, b, c) = (
                    reference.solve_family(&p, w, fam),
                    old.solve_family(&p, w, fam),
                    new.solve_family(&p, w, fam),
                );
                assert_eq!(a.is_some(), c.is_some(), "{name}: hit differs");
                assert_eq!(b.is_some(), c.is_some(), "{name}: hit differs");
                let (Some(a), Some(b), Some(c)) = (a, b, c) else {
                    continue;
                };
                n += 1;
                // Shared walk; refinement at most NEWTON_ITERS + 1 against Illinois' 4 + 1.
                assert!(
                    c.evals <= b.evals + NEWTON_ITERS - 4,
                    "{name}: {} > {}",
                    c.evals,
                    b.evals
                );
                assert!(c.evals < a.evals, "{name}: {} vs {}", c.evals, a.evals);
                e_old += b.evals as u64;
                e_new += c.evals as u64;
                far_old += ((b.ray_depth - a.ray_depth).abs() * rate > 1e-3) as u64;
                far_new += ((c.ray_depth - a.ray_depth).abs() * rate > 1e-3) as u64;
            }
        }
        let (mo, mn) = (e_old as f64 / n as f64, e_new as f64 / n as f64);
        println!(
            "{name} R {r}: evals per solved family Illinois {mo:.2}, Newton {mn:.2}; \
             beyond 1e-3 cells of the converged root: Illinois {far_old}, Newton {far_new} of {n}"
        );
        assert!(mn <= mo - 1.0, "{name}: {mn} vs {mo}");
        assert!(far_new <= far_old, "{name}: {far_new} vs {far_old} of {n}");
    }
}

#[test]
fn newton_is_finite_at_the_grazing_guard_and_on_the_back_side() {
    for (name, pat, r) in patterns() {
        let g = geometry(pat.clone(), r, NEWTON);
        let mut rng = Pcg32::new(77, 0);
        let (mut n, mut agree) = (0usize, 0usize);
        for _ in 0..300 {
            let az = 360.0 * rng.f32();
            // Below the guard (0.05), at it, and mirrored to the back side.
            for (elev, back) in [(1.0f32, false), (2.8, false), (30.0, true), (1.0, true)] {
                let mut w = dir(elev, az);
                if back {
                    w.z = -w.z;
                }
                let p = point(&g, rng.f32() * 8.0, rng.f32() * 8.0);
                for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                    let s = g.solve_family(&p, w, fam);
                    if let Some(s) = s {
                        assert!(
                            s.ray_depth.is_finite() && s.top_depth.is_finite(),
                            "{name}: {s:?}"
                        );
                        assert!(s.uv.is_finite(), "{name}: {s:?}");
                    }
                    n += 1;
                    let dense = dense_root(&g, &p, w, fam);
                    agree += match (s, dense) {
                        (None, None) => true,
                        (Some(s), Some(d)) => (s.ray_depth - d).abs() * lateral(w) < 1e-3,
                        _ => false,
                    } as usize;
                }
                let res = g.resolve(&p, w);
                if let crate::weave::hit::PatternResult::Yarn(h) = res {
                    assert!(h.uv.is_finite() && h.depth.is_finite() && h.normal.is_finite());
                }
            }
        }
        let rate = agree as f64 / n as f64;
        println!("{name} R {r}: grazing / back side agreement {rate:.4} ({n})");
        assert!(rate >= 0.9, "{name}: {rate}");
    }
}
