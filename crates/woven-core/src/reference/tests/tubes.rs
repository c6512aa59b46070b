//! The swept-tube reference (`woven_core::reference`) against brute force and closed forms:
//! its centrelines against the model's `weave::profile` (shared by design) and a rule written
//! here from the pattern bits, its signed distance against a dense brute-force minimisation,
//! its ray hits against an independent tracer built on that brute-force distance, and the
//! closed forms at normal incidence (plateau heights, gap fraction).

use crate::reference::ReferenceError;
use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::testing::Pcg32;
use crate::weave::hit::YarnFamily;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use crate::weave::profile;
use glam::{Vec2, Vec3};

/// The C1 cosine rule (docs/model.md §3.2–3.3) written independently from the pattern bits:
/// height (world) of yarn `(family, id)` at `along` (world).
fn rule_height(
    p: &WeavePattern,
    params: &TubeParams,
    family: YarnFamily,
    id: i64,
    along: f64,
) -> f64 {
    let a = 0.5 * (params.radius_warp as f64 + params.radius_weft as f64);
    let spacing = match family {
        YarnFamily::Warp => params.spacing_u as f64,
        YarnFamily::Weft => params.spacing_v as f64,
    };
    let q = |k: i64| -> f64 {
        let over = match family {
            YarnFamily::Warp => p.get(id, k),
            YarnFamily::Weft => !p.get(k, id),
        };
        if over { 1.0 } else { -1.0 }
    };
    let x = along / spacing - 0.5;
    let k = x.floor();
    let tau = x - k;
    let (q0, q1) = (q(k as i64), q(k as i64 + 1));
    a * (0.5 * (q0 + q1) + 0.5 * (q0 - q1) * (std::f64::consts::PI * tau).cos())
}

/// Brute-force signed distance: every yarn within two bands, the centreline sampled every
/// 1e-3 world units over a window of `R + 0.3 Δ` around the point. Valid where the result is
/// below ~0.1 spacing. Returns `(distance, family, id)`.
fn brute_sd(p: &WeavePattern, params: &TubeParams, q: [f64; 3]) -> (f64, YarnFamily, i64) {
    let (du, dv) = (params.spacing_u as f64, params.spacing_v as f64);
    let mut best = (f64::INFINITY, YarnFamily::Warp, 0);
    for family in [YarnFamily::Warp, YarnFamily::Weft] {
        let (lat, along, lat_sp, along_sp, r) = match family {
            YarnFamily::Warp => (q[1], q[0], dv, du, params.radius_warp as f64),
            YarnFamily::Weft => (q[0], q[1], du, dv, params.radius_weft as f64),
        };
        let b0 = (lat / lat_sp).floor() as i64;
        for id in b0 - 2..=b0 + 2 {
            let dl = lat - (id as f64 + 0.5) * lat_sp;
            let w = r + 0.3 * along_sp.max(lat_sp);
            let n = (2.0 * w / 1e-3) as i64;
            let mut m2 = f64::INFINITY;
            for s in 0..=n {
                let xi = along - w + 2.0 * w * s as f64 / n as f64;
                let h = rule_height(p, params, family, id, xi);
                let d2 = (xi - along).powi(2) + (h - q[2]).powi(2);
                m2 = m2.min(d2);
            }
            let d = (dl * dl + m2).sqrt() - r;
            if d < best.0 {
                best = (d, family, id);
            }
        }
    }
    best
}

fn presets() -> Vec<(&'static str, WeavePattern)> {
    vec![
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
    ]
}

/// Unequal spacings and radii (still `R ≤ Δ/2` across each family).
fn odd_params() -> TubeParams {
    TubeParams {
        spacing_u: 1.3,
        spacing_v: 0.8,
        radius_warp: 0.35,
        radius_weft: 0.5,
        tiles_u: 2.0,
        tiles_v: 3.0,
    }
}

#[test]
fn centrelines_agree_with_the_rule_and_with_weave_profile() {
    let mut rng = Pcg32::new(7, 0);
    // Random patterns too: the rule must hold for any bits, not just presets.
    let mut patterns = presets();
    for n in [3usize, 7, 13] {
        let bits: Vec<bool> = (0..n * (n + 2)).map(|_| rng.next_u64() & 1 == 1).collect();
        let w = n + 2;
        patterns.push((
            "random",
            WeavePattern::from_fn(w, n, |i, j| bits[i * w + j]).unwrap(),
        ));
    }
    for (name, p) in &patterns {
        for params in [TubeParams::unit_cells(0.5), odd_params()] {
            let tubes = TubeSet::new(p, params).unwrap();
            let a = 0.5 * (params.radius_warp as f64 + params.radius_weft as f64);
            assert!((tubes.amplitude() as f64 - a).abs() < 1e-7);
            for _ in 0..2000 {
                let family = if rng.next_u64() & 1 == 0 {
                    YarnFamily::Warp
                } else {
                    YarnFamily::Weft
                };
                let id = (rng.next_u64() % 40) as i64 - 20;
                let along = (rng.f64() - 0.5) * 60.0;
                let (h, slope) = tubes.centreline(family, id, along);
                let spacing = match family {
                    YarnFamily::Warp => params.spacing_u as f64,
                    YarnFamily::Weft => params.spacing_v as f64,
                };
                let expect = rule_height(p, &params, family, id, along);
                assert!((h - expect).abs() < 1e-12, "{name}: h {h} vs rule {expect}");
                let pv = profile::centreline(p, family, id, along / spacing);
                assert!(
                    (h - a * pv.y).abs() < 1e-9,
                    "{name}: h {h} vs profile {}",
                    a * pv.y
                );
                assert!(
                    (slope - a * pv.dy / spacing).abs() < 1e-9,
                    "{name}: slope {slope} vs profile {}",
                    a * pv.dy / spacing
                );
                // The slope is the derivative of the height (central difference).
                let e = 1e-6;
                let fd = (tubes.centreline(family, id, along + e).0
                    - tubes.centreline(family, id, along - e).0)
                    / (2.0 * e);
                assert!(
                    (fd - slope).abs() < 1e-5,
                    "{name}: slope {slope} vs fd {fd}"
                );
            }
        }
    }
}

#[test]
fn signed_distance_matches_brute_force() {
    let mut rng = Pcg32::new(11, 0);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (name, p) in presets() {
        for params in [
            TubeParams::unit_cells(0.5),
            TubeParams::unit_cells(0.35),
            odd_params(),
        ] {
            let tubes = TubeSet::new(&p, params).unwrap();
            let hh = tubes.half_height() as f64;
            let (lx, ly) = (
                p.width() as f64 * params.spacing_u as f64,
                p.height() as f64 * params.spacing_v as f64,
            );
            for _ in 0..60 {
                let q = [
                    (rng.f64() * 3.0 - 1.0) * lx,
                    (rng.f64() * 3.0 - 1.0) * ly,
                    (rng.f64() * 2.0 - 1.0) * hh,
                ];
                let (bd, _, _) = brute_sd(&p, &params, q);
                let sd =
                    tubes.signed_distance(Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32)) as f64;
                // The f32 point differs from q by ~1e-7 relative.
                if bd.abs() < 0.1 {
                    compared += 1;
                    worst = worst.max((sd - bd).abs());
                    assert!(
                        (sd - bd).abs() < 2e-5,
                        "{name} {params:?} at {q:?}: {sd} vs brute {bd}"
                    );
                } else if bd > 0.0 {
                    // Far from every tube the distance is capped, never below the brute force.
                    assert!(sd >= 0.1 - 2e-5, "{name}: {sd} vs brute {bd}");
                }
                let inside = tubes.inside(Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32));
                if bd.abs() > 1e-4 {
                    assert_eq!(inside, bd < 0.0, "{name} at {q:?}: brute {bd}");
                }
            }
        }
    }
    assert!(compared > 200, "too few points near the tubes: {compared}");
    eprintln!("signed distance: worst |sd − brute| = {worst:.2e} over {compared} points");
}

/// An independent tracer on the brute-force distance: conservative steps (at least 1e-3), then
/// 40 bisections once inside. Returns `(t, family, id)`.
fn brute_trace(
    p: &WeavePattern,
    params: &TubeParams,
    o: [f64; 3],
    d: [f64; 3],
    t0: f64,
    t1: f64,
) -> Option<(f64, YarnFamily, i64)> {
    let at = |t: f64| [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
    let mut t = t0;
    let mut prev = t0;
    while t <= t1 {
        let (sd, _, _) = brute_sd(p, params, at(t));
        if sd <= 0.0 {
            let (mut lo, mut hi) = (prev, t);
            for _ in 0..40 {
                let m = 0.5 * (lo + hi);
                if brute_sd(p, params, at(m)).0 <= 0.0 {
                    hi = m
                } else {
                    lo = m
                }
            }
            let (_, f, id) = brute_sd(p, params, at(hi));
            return Some((hi, f, id));
        }
        prev = t;
        t += (0.9 * sd.min(0.1)).max(1e-3);
    }
    None
}

#[test]
fn ray_hits_match_an_independent_brute_force_tracer() {
    let mut rng = Pcg32::new(23, 0);
    let (mut rays, mut agree, mut hits) = (0, 0, 0);
    let mut worst_dt: f64 = 0.0;
    for (name, p) in presets().into_iter().step_by(2) {
        for params in [
            TubeParams::unit_cells(0.5),
            TubeParams::unit_cells(0.35),
            odd_params(),
        ] {
            let tubes = TubeSet::new(&p, params).unwrap();
            let hh = tubes.half_height() as f64;
            for k in 0..24 {
                let elev = [90.0f64, 60.0, 45.0, 30.0][k % 4].to_radians();
                let phi = rng.f64() * std::f64::consts::TAU;
                let wo = [elev.cos() * phi.cos(), elev.cos() * phi.sin(), elev.sin()];
                let target = [rng.f64() * 4.0, rng.f64() * 4.0, 0.0];
                let o = [
                    target[0] + 3.0 * wo[0],
                    target[1] + 3.0 * wo[1],
                    target[2] + 3.0 * wo[2],
                ];
                let d = [-wo[0], -wo[1], -wo[2]];
                // The slab |z| ≤ A + R along the ray.
                let (ta, tb) = (
                    (3.0 * wo[2] - hh - 1e-3) / wo[2],
                    (3.0 * wo[2] + hh + 1e-3) / wo[2],
                );
                let brute = brute_trace(&p, &params, o, d, ta, tb);
                let ours = tubes.intersect(
                    Vec3::new(o[0] as f32, o[1] as f32, o[2] as f32),
                    Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32),
                    10.0,
                );
                rays += 1;
                match (brute, ours) {
                    (None, None) => agree += 1,
                    (Some((tb, fb, ib)), Some(h)) => {
                        hits += 1;
                        let dt = (h.t as f64 - tb).abs();
                        worst_dt = worst_dt.max(dt);
                        if dt < 2e-3 && h.family == fb && h.yarn_id == ib {
                            agree += 1;
                        } else {
                            eprintln!(
                                "{name}: disagree t {} vs {tb}, {:?}/{} vs {fb:?}/{ib}",
                                h.t, h.family, h.yarn_id
                            );
                        }
                        // The reported point is on the surface and the normal is the distance
                        // gradient (one-sided finite difference of the brute force).
                        let q = [h.point.x as f64, h.point.y as f64, h.point.z as f64];
                        let (sd, _, _) = brute_sd(&p, &params, q);
                        assert!(sd.abs() < 2e-4, "{name}: hit point off the surface by {sd}");
                        let e = 1e-3;
                        let n = h.normal;
                        let q2 = [
                            q[0] + n.x as f64 * e,
                            q[1] + n.y as f64 * e,
                            q[2] + n.z as f64 * e,
                        ];
                        let (sd2, _, _) = brute_sd(&p, &params, q2);
                        assert!(
                            ((sd2 - sd) / e - 1.0).abs() < 0.05,
                            "{name}: normal not the gradient"
                        );
                        assert!(h.normal.dot(h.tangent).abs() < 1e-4);
                        assert!(h.tangent.dot(h.normal).abs() < 1e-4);
                    }
                    (b, o) => eprintln!("{name} {params:?}: brute {b:?} vs ours {o:?}"),
                }
            }
        }
    }
    eprintln!("rays {rays}, agree {agree}, both hit {hits}, worst |Δt| {worst_dt:.2e}");
    // Disagreement is only possible for rays grazing a tube within the tolerances.
    assert!(agree as f64 >= 0.98 * rays as f64, "{agree}/{rays}");
}

#[test]
fn vertical_rays_reproduce_closed_forms() {
    // Thin yarns, normal incidence: the tube top over a plateau is A·q + sqrt(R² − dy²), the
    // normal (0, dy, sqrt(R² − dy²))/R (warps), and the gap fraction is
    // (1 − 2R_w/Δ_V)(1 − 2R_f/Δ_U) (docs/model.md §3.7).
    let p = WeavePattern::satin(5, 2, Face::Warp).unwrap();
    let params = TubeParams {
        spacing_u: 1.0,
        spacing_v: 1.2,
        radius_warp: 0.3,
        radius_weft: 0.45,
        tiles_u: 1.0,
        tiles_v: 1.0,
    };
    let tubes = TubeSet::new(&p, params).unwrap();
    let a = tubes.amplitude() as f64;
    let n = 200;
    let (lx, ly) = (5.0f64, 6.0f64);
    let mut gaps = 0;
    let mut plateau_checks = 0;
    for iy in 0..n {
        for ix in 0..n {
            let x = (ix as f64 + 0.5) / n as f64 * lx;
            let y = (iy as f64 + 0.5) / n as f64 * ly;
            let hit = tubes.intersect(Vec3::new(x as f32, y as f32, 5.0), Vec3::NEG_Z, 20.0);
            let band_w = (y / 1.2 - (y / 1.2).floor() - 0.5).abs() * 1.2 <= 0.3;
            let band_f = (x - x.floor() - 0.5).abs() <= 0.45;
            match hit {
                None => {
                    gaps += 1;
                    assert!(!band_w && !band_f, "miss inside a band at ({x}, {y})");
                }
                Some(h) => {
                    assert!(band_w || band_f, "hit outside every band at ({x}, {y})");
                    assert_eq!(h.uv, tubes.uv_of(h.point));
                    assert!(
                        (h.point.x as f64 - x).abs() < 1e-5 && (h.point.y as f64 - y).abs() < 1e-5
                    );
                    // A warp-faced satin 5 has warp floats over 4 cells: away from the single
                    // interlacing, warp i is a plateau at +A.
                    let i = (y / 1.2).floor() as i64;
                    let cu = x;
                    let c = cu.floor() as i64;
                    let flat = (c - 1..=c + 1).all(|k| p.get(i, k));
                    if h.family == YarnFamily::Warp && flat {
                        let dy = y - (i as f64 + 0.5) * 1.2;
                        let top = a + (0.09 - dy * dy).sqrt();
                        assert!(
                            (h.point.z as f64 - top).abs() < 1e-5,
                            "{} vs {top}",
                            h.point.z
                        );
                        let nz = (0.09 - dy * dy).sqrt() / 0.3;
                        assert!((h.normal.z as f64 - nz).abs() < 1e-4);
                        assert!((h.normal.y as f64 - dy / 0.3).abs() < 1e-4);
                        assert!(h.normal.x.abs() < 1e-5);
                        plateau_checks += 1;
                    }
                }
            }
        }
    }
    let expect = (1.0 - 2.0 * 0.3 / 1.2) * (1.0 - 2.0 * 0.45 / 1.0);
    let frac = gaps as f64 / (n * n) as f64;
    assert!(
        (frac - expect).abs() < 0.01,
        "gap fraction {frac} vs {expect}"
    );
    assert!(plateau_checks > 1000);
}

#[test]
fn uv_follows_the_mapping_units() {
    let p = WeavePattern::twill(2, 1, 1, Face::Warp).unwrap();
    let tubes = TubeSet::new(&p, odd_params()).unwrap();
    // One tile = W·Δ_U world = 1/tiles_u UV units.
    let uv = tubes.uv_of(Vec3::new(3.0 * 1.3, 3.0 * 0.8, 0.2));
    assert!(
        (uv - Vec2::new(0.5, 1.0 / 3.0)).abs().max_element() < 1e-6,
        "{uv}"
    );
}

#[test]
fn rays_from_inside_find_the_exit_and_misses_are_misses() {
    let p = WeavePattern::plain();
    let tubes = TubeSet::new(&p, TubeParams::unit_cells(0.35)).unwrap();
    // From the axis of warp 0 at a crossing where it is on top, straight up: leaves at z = A + R.
    let (h, _) = tubes.centreline(YarnFamily::Warp, 0, 0.5);
    let start = Vec3::new(0.5, 0.5, h as f32);
    assert!(tubes.inside(start));
    let hit = tubes.intersect(start, Vec3::Z, 10.0).expect("exit");
    assert!((hit.t - 0.35).abs() < 1e-5, "exit at {}", hit.t);
    assert!(hit.normal.dot(Vec3::Z) > 0.9999);
    // Rays above the slab going up, or parallel to it above the tubes, miss.
    assert!(
        tubes
            .intersect(Vec3::new(0.2, 0.3, 2.0), Vec3::Z, 100.0)
            .is_none()
    );
    assert!(
        tubes
            .intersect(Vec3::new(0.2, 0.3, 0.8), Vec3::X, 100.0)
            .is_none()
    );
    // tmax before the tubes: no hit.
    assert!(
        tubes
            .intersect(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z, 3.0)
            .is_none()
    );
    // Degenerate directions are refused quietly.
    assert!(
        tubes
            .intersect(Vec3::new(0.5, 0.5, 5.0), Vec3::ZERO, 10.0)
            .is_none()
    );
    assert!(
        tubes
            .intersect(Vec3::new(0.5, 0.5, 5.0), Vec3::splat(f32::NAN), 10.0)
            .is_none()
    );
    // Through the see-through gap at the cell corner, straight down: a miss.
    assert!(
        tubes
            .intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 10.0)
            .is_none()
    );
    // A long direction vector: t is in units of it.
    let a = tubes
        .intersect(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z, 10.0)
        .unwrap();
    let b = tubes
        .intersect(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z * 4.0, 10.0)
        .unwrap();
    assert!((a.t - 4.0 * b.t).abs() < 1e-5);
}

#[test]
fn invalid_parameters_are_refused() {
    let p = WeavePattern::plain();
    let mut params = TubeParams::unit_cells(0.5);
    params.radius_warp = 0.51;
    assert!(matches!(
        TubeSet::new(&p, params),
        Err(ReferenceError::RadiusTooLarge {
            family: YarnFamily::Warp,
            ..
        })
    ));
    let mut params = TubeParams::unit_cells(0.5);
    params.spacing_u = 0.9;
    assert!(matches!(
        TubeSet::new(&p, params),
        Err(ReferenceError::RadiusTooLarge {
            family: YarnFamily::Weft,
            ..
        })
    ));
    for field in 0..6 {
        for bad in [0.0f32, -1.0, f32::NAN, f32::INFINITY] {
            let mut params = TubeParams::unit_cells(0.25);
            match field {
                0 => params.spacing_u = bad,
                1 => params.spacing_v = bad,
                2 => params.radius_warp = bad,
                3 => params.radius_weft = bad,
                4 => params.tiles_u = bad,
                _ => params.tiles_v = bad,
            }
            let err = TubeSet::new(&p, params).unwrap_err();
            assert!(matches!(err, ReferenceError::NotPositive { .. }), "{err}");
            assert!(!err.to_string().is_empty());
        }
    }
}

#[test]
fn params_from_a_woven_material_match_its_cells() {
    use crate::weave::params::WeaveParams;
    let mut wp = WeaveParams::new(WeavePattern::twill(2, 1, 1, Face::Warp).unwrap(), 4.0, 2.0);
    wp.radius_warp = 0.35;
    wp.radius_weft = 0.5;
    // One UV unit = 6 × 3 world units: Δ_U = 6 / (4·3) = 0.5, Δ_V = 3 / (2·3) = 0.5.
    let tp = TubeParams::from_weave(&wp, 6.0, 3.0);
    assert!((tp.spacing_u - 0.5).abs() < 1e-6 && (tp.spacing_v - 0.5).abs() < 1e-6);
    assert!((tp.radius_warp - 0.175).abs() < 1e-6 && (tp.radius_weft - 0.25).abs() < 1e-6);
    let tubes = TubeSet::new(&wp.pattern, tp).unwrap();
    // A point one tile (3 cells) along x is u = 1/4.
    let uv = tubes.uv_of(Vec3::new(1.5, 0.0, 0.0));
    assert!((uv.x - 0.25).abs() < 1e-6, "{uv}");
}
