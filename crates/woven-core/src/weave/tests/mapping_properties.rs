//! Property tests over random patterns, parameters, UVs and directions (docs/model.md §10.3):
//! finite results, `|s| ≤ 1`, unit right-handed frames, for every parallax mode and yarn top.

use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::ParallaxMode;
use crate::weave::params::TwoStepReading;
use crate::weave::params::WeaveParams;
use crate::weave::params::YarnTop;
use crate::weave::pattern::WeavePattern;
use crate::weave::shadow;
use glam::{Vec2, Vec3};
use proptest::prelude::*;

fn mode(k: u8) -> ParallaxMode {
    match k % 6 {
        0 => ParallaxMode::Off,
        1 => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        2 => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        3 => ParallaxMode::FixedPoint { n: 2 },
        4 => ParallaxMode::Bracketed {
            iters: 4,
            midpoint: true,
        },
        _ => ParallaxMode::Bracketed {
            iters: 2,
            midpoint: false,
        },
    }
}

fn top(k: u8) -> YarnTop {
    [
        YarnTop::Centreline,
        YarnTop::Corrected,
        YarnTop::Envelope1,
        YarnTop::Exact,
    ][k as usize % 4]
}

fn unit(v: (f32, f32, f32)) -> Option<Vec3> {
    let v = Vec3::new(v.0, v.1, v.2);
    (v.length() > 1e-3).then(|| v.normalize())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn resolve_is_finite_and_frames_are_unit(
        w in 1usize..9, h in 1usize..9, bits in proptest::collection::vec(any::<bool>(), 81),
        rw in 0.05f32..1.0, rf in 0.05f32..1.0, h0 in -1.0f32..1.0,
        mk in any::<u8>(), tk in any::<u8>(),
        uv in (-50.0f32..50.0, -50.0f32..50.0),
        wo in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        wi in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        shear in (-0.5f32..0.5, -0.5f32..0.5), scale in (0.1f32..10.0, 0.1f32..10.0),
        tilt in (-0.3f32..0.3, -0.3f32..0.3),
    ) {
        let pattern = WeavePattern::from_fn(w, h, |i, j| bits[i * 9 + j]).unwrap();
        let mut prm = WeaveParams::new(pattern, 3.0, 2.0);
        prm.radius_warp = rw;
        prm.radius_weft = rf;
        prm.h0 = h0;
        prm.parallax = mode(mk);
        prm.yarn_top = top(tk);
        let g = WeaveGeometry::new(prm).unwrap();
        let (Some(wo), Some(wi)) = (unit(wo), unit(wi)) else { return Ok(()); };
        let p = MeshPoint {
            uv: Vec2::new(uv.0, uv.1),
            dpdu: Vec3::new(scale.0, shear.0, tilt.0),
            dpdv: Vec3::new(shear.1, scale.1, tilt.1),
            ng: Vec3::new(tilt.0, tilt.1, 1.0).normalize(),
        };
        if let PatternResult::Yarn(hit) = g.resolve(&p, wo) {
            prop_assert!(hit.s.abs() <= 1.0 && hit.s_other.abs() <= 1.0);
            for v in [hit.tangent, hit.ref_normal, hit.lateral, hit.normal] {
                prop_assert!(v.is_finite() && (v.length() - 1.0).abs() < 1e-4, "{:?}", hit);
            }
            prop_assert!((hit.lateral.cross(hit.ref_normal) - hit.tangent).length() < 1e-4);
            prop_assert!(hit.normal.dot(hit.tangent).abs() < 1e-4);
            prop_assert!(hit.uv.is_finite() && hit.psi.is_finite() && hit.l.is_finite());
            prop_assert!(hit.depth.is_finite() && hit.centre_height.is_finite());
            prop_assert!(hit.radius > 0.0 && hit.radius_other > 0.0);
            let _ = shadow::visible(&g, &p, wo, &hit, wi);
            let o = shadow::shadow_origin(&g, &p, wo, &hit);
            prop_assert!(o.is_finite());
        }
    }
}
