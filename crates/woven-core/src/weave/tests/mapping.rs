//! Pattern mapping against explicit geometry (docs/model.md §3, §10.3): frames, lateral phase, gap
//! fraction, sheared and mirrored UV layouts, back side.

use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::hit::YarnFamily;
use crate::weave::hit::YarnHit;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::ParallaxMode;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

fn geometry(pattern: WeavePattern, rw: f32, rf: f32, mode: ParallaxMode) -> WeaveGeometry {
    let mut prm = WeaveParams::new(pattern, 1.0, 1.0);
    prm.radius_warp = rw;
    prm.radius_weft = rf;
    prm.parallax = mode;
    WeaveGeometry::new(prm).unwrap()
}

fn check_frame(h: &YarnHit, back: bool) {
    let eps = 2e-5;
    for v in [h.tangent, h.ref_normal, h.lateral, h.normal] {
        assert!((v.length() - 1.0).abs() < eps, "{h:?}");
    }
    assert!(h.tangent.dot(h.ref_normal).abs() < eps);
    assert!(h.tangent.dot(h.lateral).abs() < eps);
    assert!(h.lateral.dot(h.ref_normal).abs() < eps);
    // (X, Y, Z) = (L, N_ref, T) right-handed.
    assert!(
        (h.lateral.cross(h.ref_normal) - h.tangent).length() < eps,
        "{h:?}"
    );
    assert!(h.normal.dot(h.tangent).abs() < eps);
    assert!(h.s.abs() <= 1.0);
    let c = (1.0 - h.s * h.s).max(0.0).sqrt();
    let sign = if back { -1.0 } else { 1.0 };
    assert!((h.normal - (h.lateral * h.s + h.ref_normal * c * sign)).length() < 1e-4);
    assert!((h.psi.sin() - h.s).abs() < 1e-4);
    assert!((h.psi.cos() - sign * c).abs() < 1e-3);
    // N_ref is the mesh normal without its tangent part: it faces the front.
    assert!(h.ref_normal.z > 0.0);
}

#[test]
fn frames_are_orthonormal_right_handed_on_both_sides() {
    let g = geometry(
        WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        0.5,
        0.5,
        ParallaxMode::Off,
    );
    let mut r = Pcg32::new(1, 0);
    let (mut warps, mut wefts) = (0, 0);
    for k in 0..20_000 {
        let p = MeshPoint::flat(
            Vec2::new(r.f32() * 3.0 - 1.0, r.f32() * 3.0 - 1.0),
            2.0,
            1.5,
        );
        let back = k % 2 == 1;
        let w = if back { -Vec3::Z } else { Vec3::Z };
        if let PatternResult::Yarn(h) = g.map(&p, w) {
            check_frame(&h, back);
            match h.family {
                YarnFamily::Warp => warps += 1,
                YarnFamily::Weft => wefts += 1,
            }
        }
    }
    assert!(warps > 5000 && wefts > 5000);
}

#[test]
fn lateral_phase_matches_explicit_distance_on_sheared_and_mirrored_layouts() {
    // Flat plane, P(u, v) = u·dpdu + v·dpdv (local frame = world here). The warp axis of band I
    // is the line through v = (I + ½)/(nV H) along dpdu; s·R must be the signed distance along
    // L = n × e_U, and L·(P − axis) must have the sign of s. Likewise for wefts.
    let pat = WeavePattern::plain();
    for (dpdu, dpdv) in [
        (Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 1.5, 0.0)),
        (Vec3::new(2.0, 0.3, 0.0), Vec3::new(0.6, 1.5, 0.0)),
        (Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, -1.5, 0.0)),
        (Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.2, 1.0, 0.0)),
    ] {
        let mut prm = WeaveParams::new(pat.clone(), 3.0, 2.0);
        prm.parallax = ParallaxMode::Off;
        prm.radius_warp = 0.4;
        prm.radius_weft = 0.3;
        let g = WeaveGeometry::new(prm).unwrap();
        let (cu_per, cv_per) = (3.0 * 2.0, 2.0 * 2.0);
        let mut r = Pcg32::new(7, 0);
        let mut n_hits = 0;
        for _ in 0..5000 {
            let uv = Vec2::new(r.f32(), r.f32());
            let p = MeshPoint {
                uv,
                dpdu,
                dpdv,
                ng: Vec3::Z,
            };
            let PatternResult::Yarn(h) = g.map(&p, Vec3::Z) else {
                continue;
            };
            n_hits += 1;
            let pos = dpdu * uv.x + dpdv * uv.y;
            let (axis_point, axis_dir) = match h.family {
                YarnFamily::Warp => (dpdv * ((h.yarn_id as f32 + 0.5) / cv_per), dpdu.normalize()),
                YarnFamily::Weft => (dpdu * ((h.yarn_id as f32 + 0.5) / cu_per), dpdv.normalize()),
            };
            let l = Vec3::Z.cross(axis_dir);
            let dist = (pos - axis_point).dot(l);
            assert!(
                (h.s * h.radius - dist).abs() < 1e-4,
                "{:?}: {} vs {dist}",
                h.family,
                h.s * h.radius
            );
            assert!((h.lateral - l).length() < 1e-4);
            // The normal tilts away from the axis.
            if h.s.abs() > 0.05 {
                assert!(h.normal.dot(l) * dist > 0.0);
            }
            check_frame(&h, false);
            let expect_r = match h.family {
                YarnFamily::Warp => 0.4 * dpdv.length() / cv_per,
                YarnFamily::Weft => 0.3 * dpdu.length() / cu_per,
            };
            assert!((h.radius - expect_r).abs() < 1e-5);
        }
        assert!(n_hits > 3000);
    }
}

#[test]
fn s_changes_sign_across_the_axis_and_normal_equals_reference_on_it() {
    let g = geometry(WeavePattern::plain(), 0.5, 0.5, ParallaxMode::Off);
    // Warp 0 on top at cell (0, 0): centre uv = (0.25, 0.25); step across V.
    let at = |v: f32| match g.map(&MeshPoint::flat(Vec2::new(0.25, v), 1.0, 1.0), Vec3::Z) {
        PatternResult::Yarn(h) => h,
        PatternResult::Gap => panic!("gap"),
    };
    let a = at(0.2);
    let b = at(0.3);
    assert_eq!((a.family, b.family), (YarnFamily::Warp, YarnFamily::Warp));
    assert!(a.s < 0.0 && b.s > 0.0);
    let c = at(0.25);
    assert!(c.s.abs() < 1e-6);
    assert!((c.normal - c.ref_normal).length() < 1e-6);
    // At the cell centre the warp is on its crest: height A, tangent along U.
    assert!((c.centre_height - 0.25).abs() < 1e-6);
    assert!((c.tangent - Vec3::X).length() < 1e-6);
}

#[test]
fn gap_fraction_at_normal_incidence() {
    for (rw, rf, mode) in [
        (0.35, 0.35, ParallaxMode::Off),
        (0.35, 0.35, ParallaxMode::DEFAULT),
        (0.35, 0.22, ParallaxMode::Off),
        (0.2, 0.45, ParallaxMode::DEFAULT),
    ] {
        let g = geometry(
            WeavePattern::twill(2, 1, 1, Face::Warp).unwrap(),
            rw,
            rf,
            mode,
        );
        let mut r = Pcg32::new(2, 0);
        let n = 200_000;
        let mut gaps = 0;
        for _ in 0..n {
            let p = MeshPoint::flat(Vec2::new(r.f32(), r.f32()), 1.0, 1.0);
            if g.resolve(&p, Vec3::Z) == PatternResult::Gap {
                gaps += 1;
            }
        }
        let expect = (1.0 - 2.0 * rw as f64) * (1.0 - 2.0 * rf as f64);
        let frac = gaps as f64 / n as f64;
        let sigma = (expect * (1.0 - expect) / n as f64).sqrt();
        assert!(
            (frac - expect).abs() < 3.0 * sigma,
            "{rw} {rf}: {frac} vs {expect}"
        );
    }
}

#[test]
fn front_sees_the_upper_yarn_back_sees_the_lower() {
    let g = geometry(WeavePattern::plain(), 0.5, 0.5, ParallaxMode::Off);
    // Cell (0, 0): P = 1, warp over; cell (0, 1): P = 0, weft over.
    for (uv, front, back) in [
        (Vec2::new(0.25, 0.25), YarnFamily::Warp, YarnFamily::Weft),
        (Vec2::new(0.75, 0.25), YarnFamily::Weft, YarnFamily::Warp),
    ] {
        let p = MeshPoint::flat(uv, 1.0, 1.0);
        let PatternResult::Yarn(f) = g.map(&p, Vec3::Z) else {
            panic!()
        };
        let PatternResult::Yarn(b) = g.map(&p, -Vec3::Z) else {
            panic!()
        };
        assert_eq!((f.family, b.family), (front, back));
        assert!(f.centre_height > 0.0 && b.centre_height < 0.0);
        assert!(b.normal.z < 0.0 && f.normal.z > 0.0);
        check_frame(&b, true);
        assert!(f.other_present && b.other_present);
    }
}

#[test]
fn global_ids_cells_and_tiling() {
    let mut prm = WeaveParams::new(WeavePattern::twill(3, 1, 1, Face::Warp).unwrap(), 2.0, 3.0);
    prm.parallax = ParallaxMode::Off;
    let g = WeaveGeometry::new(prm).unwrap();
    let mut r = Pcg32::new(11, 0);
    for _ in 0..2000 {
        let uv = Vec2::new(r.f32() * 8.0 - 4.0, r.f32() * 8.0 - 4.0);
        let a = g.map(&MeshPoint::flat(uv, 1.0, 1.0), Vec3::Z);
        let b = g.map(
            &MeshPoint::flat(uv + Vec2::new(0.5, 1.0 / 3.0), 1.0, 1.0),
            Vec3::Z,
        );
        match (a, b) {
            (PatternResult::Yarn(a), PatternResult::Yarn(b)) => {
                assert_eq!(a.family, b.family);
                assert_eq!(a.cell, b.cell);
                let (cu, cv) = (uv.x as f64 * 8.0, uv.y as f64 * 12.0);
                let id = match a.family {
                    YarnFamily::Warp => cv.floor() as i64,
                    YarnFamily::Weft => cu.floor() as i64,
                };
                assert_eq!(a.yarn_id, id);
                let shift = match a.family {
                    YarnFamily::Warp => 4,
                    YarnFamily::Weft => 4,
                };
                assert_eq!(b.yarn_id - a.yarn_id, shift);
                assert!((a.s - b.s).abs() < 1e-3);
                assert_eq!(a.cell.0 as i64, cv.floor().rem_euclid(4.0) as i64);
            }
            (PatternResult::Gap, PatternResult::Gap) => {}
            _ => {}
        }
    }
}

/// A resolved point on a plain weave is a yarn with `|s| ≤ 1` or a gap, and the shadow test runs
/// on it (the worked example of the geometry stage).
#[test]
fn a_resolved_point_is_a_yarn_or_a_gap_and_can_be_shadowed() {
    let geometry = WeaveGeometry::new(WeaveParams::new(WeavePattern::plain(), 8.0, 8.0)).unwrap();
    let p = MeshPoint::flat(Vec2::new(0.3, 0.7), 1.0, 1.0);
    let wo = Vec3::new(0.3, 0.1, 0.95).normalize();
    match geometry.resolve(&p, wo) {
        PatternResult::Yarn(hit) => {
            assert!(hit.s.abs() <= 1.0);
            let wi = Vec3::new(-0.5, 0.0, 0.87).normalize();
            let _lit = crate::weave::shadow::visible(&geometry, &p, wo, &hit, wi);
        }
        PatternResult::Gap => {}
    }
}
