//! The faithful reference's fibre detail: a tube point's yarn coordinates (`TubePoint`) against
//! the surface model's mapping at the same place, and the fibre frame and AO of both models
//! through the one lookup.

use crate::frame::Frame;
use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::reference::shading::ExplicitYarnShading;
use crate::testing::Pcg32;
use crate::weave::hit::{MeshPoint, PatternResult, YarnFamily, YarnHit};
use crate::weave::pattern::{Face, WeavePattern};
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use glam::{Vec2, Vec3};

/// Side of the flat cloth's UV square (world units).
const SIZE: f32 = 2.0;

fn bits(f: &Frame) -> [u32; 9] {
    let v = [f.t, f.b, f.n];
    core::array::from_fn(|k| v[k / 3][k % 3].to_bits())
}

/// A cloth of `pattern` with 16 yarns per family on the `SIZE` square and radius `r`
/// (fraction of the spacing), its surface material, its tubes and each family's faithful
/// tube shading.
struct Setup {
    material: WovenMaterial,
    tubes: TubeSet,
    warp: ExplicitYarnShading,
    weft: ExplicitYarnShading,
}

fn setup(pattern: WeavePattern, r: f32) -> Setup {
    let tiles = (16 / pattern.width()) as f32;
    let mut p = WovenParams::new(pattern, tiles, tiles);
    p.weave.radius_warp = r;
    p.weave.radius_weft = r;
    let tubes = TubeSet::new(
        &p.weave.pattern,
        TubeParams::from_weave(&p.weave, SIZE, SIZE),
    )
    .expect("tubes");
    let shading = |f: &crate::woven::params::FamilyParams, family| {
        ExplicitYarnShading::with_fibre_detail(&f.appearance, &f.fibre, tubes.radius(family))
            .expect("shading")
    };
    let warp = shading(&p.warp, YarnFamily::Warp);
    let weft = shading(&p.weft, YarnFamily::Weft);
    Setup {
        material: WovenMaterial::new(p).expect("material"),
        tubes,
        warp,
        weft,
    }
}

/// The surface model's yarn hit at `uv` of the flat cloth seen from `+z` (`front`) or `−z`,
/// without parallax (the mapping at the mesh UV).
fn surface_hit(s: &Setup, uv: Vec2, front: bool) -> Option<(MeshPoint, YarnHit)> {
    let mp = MeshPoint::flat(uv, SIZE, SIZE);
    let w = if front { Vec3::Z } else { -Vec3::Z };
    match s.material.geometry().map(&mp, w) {
        PatternResult::Yarn(h) => Some((mp, h)),
        PatternResult::Gap => None,
    }
}

/// The point of the (true) tube with the surface hit's yarn, centreline parameter and
/// cross-section position: `c(ξ) + R (s L ± sqrt(1 − s²) N_ref)` in f64, then the renderer's
/// f32.
fn tube_point_of(s: &Setup, h: &YarnHit, front: bool) -> Vec3 {
    let (du, dv) = (
        s.tubes.params().spacing_u as f64,
        s.tubes.params().spacing_v as f64,
    );
    let along = match h.family {
        YarnFamily::Warp => h.uv.x as f64 * SIZE as f64,
        YarnFamily::Weft => h.uv.y as f64 * SIZE as f64,
    };
    let (z, h1) = s.tubes.centreline(h.family, h.yarn_id, along);
    let r = s.tubes.radius(h.family) as f64;
    let n = (1.0 + h1 * h1).sqrt();
    let (sv, c) = (h.s as f64, (1.0 - (h.s as f64).powi(2)).max(0.0).sqrt());
    let c = if front { c } else { -c };
    // (lateral, along-plane normal) per family: L = +y (warp), −x (weft); N_ref = (−h', 1)/n
    // in the (along, z) plane.
    let (ax, az) = (-h1 / n * c * r, 1.0 / n * c * r);
    let p = match h.family {
        YarnFamily::Warp => [along + ax, (h.yarn_id as f64 + 0.5) * dv + sv * r, z + az],
        YarnFamily::Weft => [(h.yarn_id as f64 + 0.5) * du - sv * r, along + ax, z + az],
    };
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

#[test]
fn tube_and_surface_hits_share_coordinates_and_the_one_fibre_lookup() {
    let mut rng = Pcg32::new(16, 1);
    let (mut checked, mut close_frames, mut equal_ao) = (0usize, 0usize, 0usize);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for (pattern, r) in [
        (WeavePattern::plain(), 0.5),
        (
            WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill"),
            0.35,
        ),
        (WeavePattern::satin(5, 2, Face::Warp).expect("satin"), 0.45),
    ] {
        let s = setup(pattern, r);
        for i in 0..600 {
            let uv = Vec2::new(rng.f32(), rng.f32());
            let front = i % 3 != 0;
            let Some((mp, h)) = surface_hit(&s, uv, front) else {
                continue;
            };
            let shading = match h.family {
                YarnFamily::Warp => &s.warp,
                YarnFamily::Weft => &s.weft,
            };
            // 1. The same yarn hit gives bit-identical fibre frames and AO in both models: the
            //    surface material's own BYSDF and the tube shading's lookup.
            let y = s.material.yarn_point(&mp, h);
            let t = shading.fibre_of_hit(&h);
            assert_eq!(bits(&y.frame()), bits(&t.frame), "{h:?}");
            assert_eq!(y.ao().to_bits(), t.ao.to_bits(), "{h:?}");
            // 2. The tube's own route from a point on the tube at the same (family, id, ξ, s):
            //    the same yarn coordinates to the f32 rounding of the hit point.
            let p = tube_point_of(&s, &h, front);
            let tp = s.tubes.tube_point(h.family, p).expect("tube point");
            assert_eq!((tp.family, tp.yarn_id), (h.family, h.yarn_id), "{h:?}");
            let th = tp.yarn_hit(&s.tubes);
            let ds = (th.s - h.s).abs() as f64;
            let dl = (th.l - h.l).abs() / h.radius as f64;
            let dt = (th.tangent - h.tangent).length() as f64;
            worst = (worst.0.max(ds), worst.1.max(dl), worst.2.max(dt));
            assert!(ds < 5e-5, "s {} vs {} ({h:?})", th.s, h.s);
            assert!(dl < 1e-5, "l {} vs {} ({h:?})", th.l, h.l);
            assert!(dt < 1e-5, "tangent {} vs {}", th.tangent, h.tangent);
            assert!((th.lateral - h.lateral).length() < 1e-5);
            assert!((th.ref_normal - h.ref_normal).length() < 1e-5);
            assert!((th.radius - h.radius).abs() <= 1e-6 * h.radius);
            if h.s.abs() < 0.999 {
                assert_eq!(tp.front, front, "{h:?}");
                let dpsi = (th.psi - h.psi).abs();
                assert!(dpsi < 1e-3, "psi {} vs {}", th.psi, h.psi);
            }
            // Their fibre frames: equal wherever the rounding does not cross a texel edge of
            // the ply or fibre texture (where the frame jumps by design).
            let tf = s
                .tubes
                .tube_point(h.family, p)
                .map(|tp| shading.fibre_at(&s.tubes, &tp));
            let tf = tf.expect("tube point");
            checked += 1;
            if (tf.frame.n - t.frame.n).length() < 1e-3 && (tf.frame.b - t.frame.b).length() < 1e-3
            {
                close_frames += 1;
            }
            if (tf.ao - t.ao).abs() < 1e-3 {
                equal_ao += 1;
            }
        }
    }
    eprintln!(
        "{checked} hits: worst |Δs| {:.2e}, |Δl|/R {:.2e}, |ΔT| {:.2e}; tube route within 1e-3 of \
         the surface frame at {close_frames}, AO within 1e-3 at {equal_ao}",
        worst.0, worst.1, worst.2
    );
    assert!(checked > 1000);
    assert!(close_frames as f64 > 0.97 * checked as f64);
    assert!(equal_ao as f64 > 0.97 * checked as f64);
}

#[test]
fn points_off_the_tubes_and_non_finite_points_have_no_coordinates() {
    let s = setup(WeavePattern::plain(), 0.35);
    assert!(
        s.tubes
            .tube_point(YarnFamily::Warp, Vec3::splat(f32::NAN))
            .is_none()
    );
    // Far above the cloth: farther than the radius from every centreline.
    assert!(
        s.tubes
            .tube_point(YarnFamily::Warp, Vec3::new(0.3, 0.3, 1.0))
            .is_none()
    );
    // On a centreline itself there is no direction around it.
    let (h, _) = s.tubes.centreline(YarnFamily::Weft, 3, 0.7);
    let p = Vec3::new(3.5 * s.tubes.params().spacing_u, 0.7, h as f32);
    if let Some(tp) = s.tubes.tube_point(YarnFamily::Weft, p) {
        assert!(tp.distance < 1e-5 && tp.s.is_finite() && tp.psi.is_finite());
    }
}

#[test]
fn the_sampling_free_search_finds_the_closest_point_of_the_full_search() {
    // Points around the tubes at 0.9–1.02 R from their centreline, all around it (the folds
    // under the crests, where the squared distance has several minima, included): the
    // segmented Newton search (`Along::closest_fast`) finds the closest point of the sampled
    // search (`Along::closest`), to the rounding of a flat minimum.
    let mut rng = Pcg32::new(3, 9);
    let (mut n, mut fast) = (0usize, 0usize);
    for (pattern, r) in [
        (WeavePattern::plain(), 0.5),
        (WeavePattern::satin(5, 2, Face::Warp).expect("satin"), 0.3),
    ] {
        let s = setup(pattern, r);
        for family in [YarnFamily::Warp, YarnFamily::Weft] {
            let al = match family {
                YarnFamily::Warp => &s.tubes.warp,
                YarnFamily::Weft => &s.tubes.weft,
            };
            let radius = s.tubes.radius(family) as f64;
            for _ in 0..3000 {
                let id = (rng.f32() * 16.0) as i64;
                let xi = rng.f32() as f64 * SIZE as f64;
                let (h, h1) = s.tubes.centreline(family, id, xi);
                let psi = rng.f32() as f64 * core::f64::consts::TAU;
                let rho = radius * rng.range(0.9, 1.02) as f64;
                let nn = (1.0 + h1 * h1).sqrt();
                // In the yarn's plane (along, z) and across it.
                let (lat, up) = (rho * psi.sin(), rho * psi.cos());
                let (pa, pz) = (xi - h1 / nn * up, h + up / nn);
                let w2 = (1.02 * radius).powi(2) - lat * lat;
                if w2 <= 0.0 {
                    continue;
                }
                let w = w2.sqrt();
                let full = al.closest(&s.tubes.bits, family, id, pa, pz, w);
                let quick = al.closest_fast(&s.tubes.bits, family, id, pa, pz, w);
                n += 1;
                match (full, quick) {
                    (Some((d_full, x_full, _)), Some((d_quick, x_quick, _))) => {
                        if x_full != x_quick {
                            fast += 1;
                        }
                        assert!(
                            (d_quick - d_full).abs() <= 1e-10 * d_full + 1e-12 * radius * radius,
                            "D {d_quick} vs {d_full} at ξ {x_quick} vs {x_full}; {family:?} {id} pa {pa} pz {pz} w {w}"
                        );
                        assert!((x_quick - x_full).abs() < 1e-5 * radius);
                    }
                    (None, None) => {}
                    other => panic!("{other:?}"),
                }
            }
        }
    }
    eprintln!("{n} points, {fast} with a closest ξ not bit-identical to the full search's");
    assert!(n > 10_000);
}
