//! Inter-yarn shadowing (model.md §8, §10.3).

use glam::{Vec2, Vec3};
use woven_core::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
use woven_core::weave::pattern::WeavePattern;
use woven_core::{PatternResult, YarnFamily};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn dir(elev_deg: f32, az_deg: f32) -> Vec3 {
    let (e, a) = (elev_deg.to_radians(), az_deg.to_radians());
    Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
}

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
    // light ray's distance to the neighbour axis is >= 0.75 cells > R), is never blocked.
    let g = geometry(WeavePattern::from_fn(4, 4, |_, _| true).unwrap(), 0.5);
    let mut rng = Rng(1);
    let mut tested = 0;
    for _ in 0..3000 {
        let uv = Vec2::new(rng.f(), rng.f());
        let p = MeshPoint::flat(uv, 4.0, 4.0);
        let wo = dir(45.0 + 45.0 * rng.f(), 360.0 * rng.f());
        let PatternResult::Yarn(hit) = g.resolve(&p, wo) else {
            continue;
        };
        assert_eq!(hit.family, YarnFamily::Warp);
        for k in 0..8 {
            let along = dir(5.0 + 80.0 * rng.f(), if k % 2 == 0 { 0.0 } else { 180.0 });
            assert!(g.visible(&p, wo, &hit, along), "light along the yarn shadowed: {hit:?}");
            if hit.s.abs() <= 0.5 {
                let any = dir(30.0 + 60.0 * rng.f(), 360.0 * rng.f());
                assert!(g.visible(&p, wo, &hit, any), "crest shadowed by {any:?}: {hit:?}");
                tested += 1;
            }
        }
    }
    assert!(tested > 5000);
}

#[test]
fn grazing_light_shadows_the_lower_yarn_near_crossings() {
    // Plain weave, camera straight above, light at 15° along U. Points on a warp where it dips
    // under a weft (centreline height < −A/2) lie below the neighbouring weft tops on the light's
    // side; crest points (height > 0.9 A, |s| < 0.5) have nothing above them.
    let g = geometry(WeavePattern::plain(), 0.5);
    let a = 0.5f32; // A = R = 0.5 cells, cells of world size 1
    let mut rng = Rng(4);
    let (mut low, mut low_shadowed, mut crest, mut crest_shadowed) = (0, 0, 0, 0);
    for _ in 0..40_000 {
        let p = MeshPoint::flat(Vec2::new(rng.f(), rng.f()), 2.0, 2.0);
        let PatternResult::Yarn(hit) = g.resolve(&p, Vec3::Z) else {
            continue;
        };
        if hit.family != YarnFamily::Warp {
            continue;
        }
        let wi = dir(15.0, if rng.f() < 0.5 { 0.0 } else { 180.0 });
        // Only the side of the dip facing the light: the slope rises towards the light.
        let facing = hit.tangent.z * wi.x > 0.0;
        let lit = g.visible(&p, Vec3::Z, &hit, wi);
        if hit.centre_height < -0.5 * a && !facing {
            low += 1;
            low_shadowed += (!lit) as usize;
        } else if hit.centre_height > 0.9 * a && hit.s.abs() < 0.5 {
            crest += 1;
            crest_shadowed += (!lit) as usize;
        }
    }
    let low_frac = low_shadowed as f64 / low as f64;
    let crest_frac = crest_shadowed as f64 / crest as f64;
    println!("low: {low_shadowed}/{low} shadowed, crest: {crest_shadowed}/{crest}");
    assert!(low > 500 && crest > 500);
    assert!(low_frac > 0.9, "low points shadowed only {low_frac}");
    assert!(crest_frac < 0.01, "crest points shadowed {crest_frac}");
}

#[test]
fn lights_behind_the_cloth_and_gaps_are_lit() {
    let g = geometry(WeavePattern::plain(), 0.35);
    let mut rng = Rng(8);
    let mut gap_paths = 0;
    for _ in 0..5000 {
        let p = MeshPoint::flat(Vec2::new(rng.f(), rng.f()), 2.0, 2.0);
        let wo = dir(30.0 + 60.0 * rng.f(), 360.0 * rng.f());
        let PatternResult::Yarn(hit) = g.resolve(&p, wo) else {
            continue;
        };
        let behind = dir(-10.0 - 80.0 * rng.f(), 360.0 * rng.f());
        assert!(g.visible(&p, wo, &hit, behind));
        // Light straight down the camera ray's mirror through a gap column: P' lands where the
        // light ray meets no yarn → lit. Checked through visible_from on a gap point.
        let gap_point = MeshPoint::flat(Vec2::new(0.5, 0.5), 2.0, 2.0); // cell corner: a gap
        if g.resolve(&gap_point, Vec3::Z) == PatternResult::Gap {
            assert!(g.visible_from(&gap_point, Vec3::Z, &hit));
            gap_paths += 1;
        }
    }
    assert!(gap_paths > 0);
}
