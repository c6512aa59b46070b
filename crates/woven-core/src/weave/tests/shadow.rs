//! Inter-yarn shadowing (docs/model.md §8, §10.3).

use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::hit::YarnFamily;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::WeaveParams;
use crate::weave::params::YarnTop;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

use super::dir;
use crate::testing::Pcg32;
use crate::weave::shadow;
use crate::weave::shadow::ShadowQuery;

fn geometry(pattern: WeavePattern, r: f32) -> WeaveGeometry {
    let mut prm = WeaveParams::new(pattern, 1.0, 1.0);
    prm.radius_warp = r;
    prm.radius_weft = r;
    WeaveGeometry::new(prm).unwrap()
}

#[test]
fn a_flat_yarn_is_never_self_shadowed() {
    // All-ones pattern: straight warps. Light along the yarn, at any elevation, and light from
    // any azimuth at >= 30° on the crest region |s| <= 0.5 (a neighbour tube cannot reach it: the
    // light ray's distance to the neighbour axis is >= 0.75 cells > R), is never blocked. Run
    // with a near-zero ε_sh (1e-3·R, far stricter than the default 0.25) so that any false
    // self-shadowing of the straight yarn shows.
    let mut prm = WeaveParams::new(WeavePattern::from_fn(4, 4, |_, _| true).unwrap(), 1.0, 1.0);
    prm.radius_warp = 0.5;
    prm.radius_weft = 0.5;
    prm.shadow_eps = 1e-3;
    let g = WeaveGeometry::new(prm).unwrap();
    let mut rng = Pcg32::new(1, 0);
    let mut tested = 0;
    for _ in 0..3000 {
        let uv = Vec2::new(rng.f32(), rng.f32());
        let p = MeshPoint::flat(uv, 4.0, 4.0);
        let wo = dir(45.0 + 45.0 * rng.f32(), 360.0 * rng.f32());
        let PatternResult::Yarn(hit) = g.resolve(&p, wo) else {
            continue;
        };
        assert_eq!(hit.family, YarnFamily::Warp);
        for k in 0..8 {
            let along = dir(5.0 + 80.0 * rng.f32(), if k % 2 == 0 { 0.0 } else { 180.0 });
            assert!(
                shadow::visible(&g, &p, wo, &hit, along),
                "light along the yarn shadowed: {hit:?}"
            );
            if hit.s.abs() <= 0.5 {
                let any = dir(30.0 + 60.0 * rng.f32(), 360.0 * rng.f32());
                assert!(
                    shadow::visible(&g, &p, wo, &hit, any),
                    "crest shadowed by {any:?}: {hit:?}"
                );
                tested += 1;
            }
        }
    }
    assert!(tested > 5000);
}

/// Light-ray occlusion by marching the model's own heightfield (both families, `Exact` top):
/// from the camera-side point `P_Y` (top of the hit yarn) towards the light, is any yarn top
/// above the ray by more than `tol`?
fn marched_occlusion(
    exact: &WeaveGeometry,
    p: &MeshPoint,
    uv_hit: Vec2,
    z_hit: f32,
    wi: Vec3,
) -> bool {
    let size = Vec2::new(p.dpdu.x, p.dpdv.y);
    let steps = 400;
    let t_max = (1.05 - z_hit).max(0.0) / wi.z; // until the ray is above every top (A + R = 1)
    for k in 1..=steps {
        let t = t_max * k as f32 / steps as f32;
        let q = Vec2::new(wi.x, wi.y) * t;
        let uv = uv_hit + q / size;
        let z = z_hit + wi.z * t;
        for fam in [YarnFamily::Warp, YarnFamily::Weft] {
            if let Some(top) = exact.yarn_top_at(p, Vec3::Z, fam, uv)
                && top as f32 > z + 2e-3
            {
                return true;
            }
        }
    }
    false
}

/// Touching plain weave seen from straight above, light at 15° along ±U, warp points with
/// `|s| ≤ 0.5`: (near-crossing points with the light on the dip side, shadowed by the test,
/// shadowed by the march, disagreements; crest points shadowed by the test, crest points).
fn grazing_stats(top: YarnTop, eps: f32) -> [usize; 6] {
    let mut prm = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0);
    prm.yarn_top = top;
    prm.shadow_eps = eps;
    let g = WeaveGeometry::new(prm.clone()).unwrap();
    prm.yarn_top = YarnTop::Exact;
    let exact = WeaveGeometry::new(prm).unwrap();
    let a = 0.5f32; // A = R = 0.5 cells, cells of world size 1
    let mut rng = Pcg32::new(4, 0);
    let mut out = [0usize; 6];
    for _ in 0..6_000 {
        let p = MeshPoint::flat(Vec2::new(rng.f32(), rng.f32()), 2.0, 2.0);
        let PatternResult::Yarn(hit) = g.resolve(&p, Vec3::Z) else {
            continue;
        };
        if hit.family != YarnFamily::Warp || hit.s.abs() > 0.5 {
            continue;
        }
        let wi = dir(15.0, if rng.f32() < 0.5 { 0.0 } else { 180.0 });
        // The light comes from the side where the warp descends towards its crossing under
        // the next weft.
        let towards_dip = hit.tangent.z * wi.x < 0.0;
        let lit = shadow::visible(&g, &p, Vec3::Z, &hit, wi);
        if hit.centre_height < 0.35 * a && towards_dip {
            let z_hit = exact
                .yarn_top_at(&p, Vec3::Z, YarnFamily::Warp, p.uv)
                .unwrap() as f32;
            let occluded = marched_occlusion(&exact, &p, p.uv, z_hit, wi);
            out[0] += 1;
            out[1] += (!lit) as usize;
            out[2] += occluded as usize;
            out[3] += (occluded == lit) as usize;
        } else if hit.centre_height > 0.95 * a {
            out[4] += (!lit) as usize;
            out[5] += 1;
        }
    }
    out
}

#[test]
fn grazing_light_shadows_the_lower_yarn_near_crossings() {
    // The four-step test against a march of the model's own heightfield (exact tube tops): near
    // a crossing the lower warp is shadowed by the weft rising towards the light; crests are
    // not. The default Envelope1 top under-estimates the top beside a crest (a lower bound,
    // docs/model.md §7.2), which shows up as false self-shadowing there unless ε_sh is large (open
    // question 23): printed for the report, bounded loosely.
    for (top, eps, max_disagree, crest_max) in [
        (YarnTop::Exact, 1e-3, 0.15, 0),
        (YarnTop::Envelope1, 1e-3, 0.3, usize::MAX),
        (YarnTop::Envelope1, 1e-2, 0.3, usize::MAX),
        (YarnTop::Envelope1, 5e-2, 0.3, usize::MAX),
    ] {
        let [n, test_sh, march_sh, disagree, crest_sh, crest_n] = grazing_stats(top, eps);
        println!(
            "{top:?} eps {eps}: near-crossing {n}: test {test_sh} shadowed, march {march_sh}, \
             disagree {disagree}; crest shadowed {crest_sh}/{crest_n}"
        );
        assert!(n > 100 && crest_n > 100);
        assert!(
            march_sh as f64 > 0.5 * n as f64,
            "the set-up must have shadows"
        );
        assert!(
            (disagree as f64) <= max_disagree * n as f64,
            "{top:?} {eps}: {disagree}/{n}"
        );
        assert!(
            crest_sh <= crest_max,
            "{top:?} eps {eps}: {crest_sh} crest points shadowed"
        );
    }
}

#[test]
fn lights_behind_the_cloth_and_gaps_are_lit() {
    let g = geometry(WeavePattern::plain(), 0.35);
    let mut rng = Pcg32::new(8, 0);
    let mut gap_paths = 0;
    for _ in 0..5000 {
        let p = MeshPoint::flat(Vec2::new(rng.f32(), rng.f32()), 2.0, 2.0);
        let wo = dir(30.0 + 60.0 * rng.f32(), 360.0 * rng.f32());
        let PatternResult::Yarn(hit) = g.resolve(&p, wo) else {
            continue;
        };
        let behind = dir(-10.0 - 80.0 * rng.f32(), 360.0 * rng.f32());
        assert!(shadow::visible(&g, &p, wo, &hit, behind));
        // Light straight down the camera ray's mirror through a gap column: P' lands where the
        // light ray meets no yarn → lit. Checked through visible_from on a gap point.
        let gap_point = MeshPoint::flat(Vec2::new(0.5, 0.5), 2.0, 2.0); // cell corner: a gap
        if g.resolve(&gap_point, Vec3::Z) == PatternResult::Gap {
            assert!(shadow::visible_from(&g, &gap_point, Vec3::Z, &hit));
            gap_paths += 1;
        }
    }
    assert!(gap_paths > 0);
}

/// `ShadowQuery::new` + `ShadowQuery::visible` is `visible`, decision for decision: front and
/// back side, lights behind the cloth, sheared and tilted UV axes, several lights per vertex.
#[test]
fn shadow_query_reproduces_visible_for_many_lights() {
    let mut prm = WeaveParams::new(WeavePattern::twill(2, 1, 1, Face::Warp).unwrap(), 3.0, 2.0);
    prm.radius_weft = 0.35;
    let g = WeaveGeometry::new(prm).unwrap();
    let mut rng = Pcg32::new(21, 0);
    let (mut tests, mut shadowed) = (0usize, 0usize);
    for k in 0..3000 {
        let mut p = MeshPoint::flat(Vec2::new(rng.f32(), rng.f32()), 1.0, 1.3);
        if k % 2 == 0 {
            p.dpdu = Vec3::new(1.0, 0.2 * rng.f32() - 0.1, 0.3 * rng.f32() - 0.15);
            p.dpdv = Vec3::new(0.2 * rng.f32() - 0.1, 1.2, 0.1 * rng.f32());
        }
        let back = k % 3 == 0;
        let flip = |w: Vec3| if back { Vec3::new(w.x, w.y, -w.z) } else { w };
        let wo = flip(dir(20.0 + 70.0 * rng.f32(), 360.0 * rng.f32()));
        let PatternResult::Yarn(hit) = g.resolve(&p, wo) else {
            continue;
        };
        let wis: Vec<Vec3> = (0..4)
            .map(|j| {
                let w = flip(dir(5.0 + 80.0 * rng.f32(), 360.0 * rng.f32()));
                if j == 3 { Vec3::new(w.x, w.y, -w.z) } else { w }
            })
            .collect();
        let q = ShadowQuery::new(&g, &p, wo, &hit).expect("finite input");
        for wi in &wis {
            let lit = shadow::visible(&g, &p, wo, &hit, *wi);
            assert_eq!(lit, q.visible(&g, *wi));
            tests += 1;
            shadowed += (!lit) as usize;
        }
    }
    // The comparison covers both outcomes.
    assert!(tests > 5000 && shadowed > tests / 50, "{shadowed}/{tests}");
}

/// The shadow decision against a dense march of the model's own gap function `g(d)` along the
/// light ray from `P'` (both families, 1500 depths down to `r − ε_sh`): occluded iff the ray is
/// inside a yarn top somewhere above the threshold. The walk samples `g` at piece ends and
/// middles and at the threshold itself, so only rays that graze a top between samples can
/// differ. Measured on 6000 rays (default solver): 99.6 % agreement (plain, touching), 99.8 %
/// (plain, R = 0.35 Δ), 99.8 % (twill 2/2, touching), 99.2 % (twill 2/2, thin); the previous
/// test (refine the light-side root, compare) agreed 99.3 / 98.6 / 99.6 / 98.2 %. A wrong
/// decision rule falls far below the bounds.
#[test]
fn shadow_decision_agrees_with_a_dense_march_of_the_gap_function() {
    for (pattern, r, min_agree) in [
        (WeavePattern::plain(), 0.5, 0.985),
        (WeavePattern::plain(), 0.35, 0.97),
        (
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
            0.5,
            0.985,
        ),
    ] {
        let g = geometry(pattern, r);
        let mut rng = Pcg32::new(99, 0);
        let (mut n, mut agree, mut occluded) = (0usize, 0usize, 0usize);
        for _ in 0..1500 {
            let p = MeshPoint::flat(Vec2::new(rng.f32(), rng.f32()), 1.0, 1.0);
            let wo = dir(20.0 + 69.0 * rng.f32(), 360.0 * rng.f32());
            let wi = dir(9.0 + 69.0 * rng.f32(), 360.0 * rng.f32());
            let PatternResult::Yarn(h) = g.resolve(&p, wo) else {
                continue;
            };
            let lit = shadow::visible(&g, &p, wo, &h, wi);
            let depth = h.depth;
            let d = Vec2::new(
                -wo.x * depth / wo.z + wi.x * depth / wi.z,
                -wo.y * depth / wo.z + wi.y * depth / wi.z,
            );
            let p2 = MeshPoint { uv: p.uv + d, ..p };
            let thr = (depth - shadow::shadow_tolerance(g.params(), &h)) as f64;
            let mut occ = false;
            for fam in [YarnFamily::Warp, YarnFamily::Weft] {
                let (lo, _) = g.layer_range(&p2, wi, fam).unwrap();
                let steps = 1500;
                for k in 0..=steps {
                    let dd = lo + (thr - lo) * k as f64 / steps as f64;
                    if g.ray_gap(&p2, wi, fam, dd)
                        .is_some_and(|(gap, _)| gap <= 0.0)
                    {
                        occ = true;
                        break;
                    }
                }
            }
            n += 1;
            agree += (occ != lit) as usize;
            occluded += occ as usize;
        }
        let rate = agree as f64 / n as f64;
        println!(
            "R {r}: agreement {agree}/{n} ({:.2} %), {occluded} occluded",
            100.0 * rate
        );
        assert!(occluded > n / 20, "the set-up must have shadows");
        assert!(rate >= min_agree, "R {r}: {agree}/{n}");
    }
}
