//! Geometric ply/fibre AO (docs/model.md §4.3 "physical variant"; `AoModel::Geometric`): the
//! cosine-weighted fraction of the outward half-plane at each boundary texel that no other
//! circle of the same cross-section blocks. Checked against a brute-force ray estimate and
//! against configurations with a known answer; and its effect on a white cloth's directional
//! albedo measured against the code's AO.

use crate::bsdf::Bsdf;
use crate::bysdf::params::YarnAppearance;
use crate::fibre::detail::FibreParams;
use crate::fibre::xsection::AoModel;
use crate::fibre::xsection::Circle;
use crate::fibre::xsection::CrossSection;
use crate::fibre::xsection::Generator;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::Resolved;
use glam::{Vec2, Vec3};

/// Brute force: `n` cosine-weighted directions in the half-plane about `normal` (2-D: angle
/// `θ = asin(2u − 1)` from the normal has density `cos θ / 2`), each traced as an unbounded ray
/// from `q` against every other circle. Returns the unblocked fraction.
fn brute_force(
    cs: &CrossSection,
    own: usize,
    q: Vec2,
    normal: Vec2,
    n: usize,
    rng: &mut Pcg32,
) -> f64 {
    let perp = Vec2::new(-normal.y, normal.x);
    let mut open = 0usize;
    for _ in 0..n {
        let th = (2.0 * rng.f32() - 1.0).asin();
        let d = normal * th.cos() + perp * th.sin();
        let blocked = cs.circles().iter().enumerate().any(|(k, c)| {
            if k == own {
                return false;
            }
            let oc = q - c.centre;
            let b = oc.dot(d);
            let cc = oc.length_squared() - c.radius * c.radius;
            let disc = b * b - cc;
            disc >= 0.0 && -b + disc.sqrt() > 1e-6
        });
        open += (!blocked) as usize;
    }
    open as f64 / n as f64
}

fn sections() -> Vec<(&'static str, CrossSection)> {
    let g = |g: Generator| CrossSection::generate(&g).unwrap();
    vec![
        (
            "3 plies, r 0.45",
            g(Generator::Ring {
                count: 3,
                radius: Some(0.45),
                jitter: 0.0,
                seed: 1,
            }),
        ),
        (
            "40-fibre ring",
            g(Generator::Ring {
                count: 40,
                radius: None,
                jitter: 0.0,
                seed: 2,
            }),
        ),
        (
            "jittered ring",
            g(Generator::Ring {
                count: 30,
                radius: None,
                jitter: 1.0,
                seed: 5,
            }),
        ),
        (
            "dart 120 / 0.35",
            g(Generator::DartThrowing {
                count: 120,
                packing: 0.35,
                seed: 11,
            }),
        ),
        (
            "density 40",
            g(Generator::Density {
                count: 40,
                fibre_radius: 0.07,
                epsilon: 0.5,
                beta: 0.5,
                seed: 9,
            }),
        ),
    ]
}

#[test]
fn geometric_ao_matches_brute_force_rays() {
    let mut rng = Pcg32::new(4, 4);
    let n = 20_000;
    for (name, cs) in sections() {
        let mut worst = 0.0f64;
        let mut sum = 0.0f64;
        for _ in 0..40 {
            let psi = std::f32::consts::TAU * rng.f32();
            let (i, normal, q, _) = cs.radial_hit(psi);
            let exact = cs.geometric_ao(i, q, normal) as f64;
            let mc = brute_force(&cs, i, q, normal, n, &mut rng);
            let sigma = (mc * (1.0 - mc) / n as f64).sqrt();
            let z = (exact - mc).abs() / (sigma + 1e-4);
            assert!(
                (exact - mc).abs() <= 4.0 * sigma + 2e-3,
                "{name}: ψ {psi}: exact {exact} vs brute force {mc} ± {sigma}"
            );
            worst = worst.max(z);
            sum += exact;
        }
        eprintln!(
            "{name}: mean AO {:.3}, worst |exact − MC| {worst:.2} σ",
            sum / 40.0
        );
    }
}

#[test]
fn geometric_ao_of_known_configurations() {
    // One circle: nothing else blocks, AO 1 everywhere.
    let one = CrossSection::from_circles(vec![Circle {
        centre: Vec2::ZERO,
        radius: 1.0,
        phase: 0.0,
    }])
    .unwrap();
    let b = one.bake_with(64, AoModel::Geometric, 0, 0).unwrap();
    assert!(b.ao.iter().all(|&a| a == 1.0));
    // Two touching circles of radius 1/2 at x = ±1/2. At the contact point, facing the other
    // circle, the half-plane is fully blocked; on the far side it is fully open; at the top of
    // the left circle the tangent line y = 1/2 grazes the right circle: open (up to measure 0).
    let two = CrossSection::from_circles(vec![
        Circle {
            centre: Vec2::new(-0.5, 0.0),
            radius: 0.5,
            phase: 0.0,
        },
        Circle {
            centre: Vec2::new(0.5, 0.0),
            radius: 0.5,
            phase: 0.0,
        },
    ])
    .unwrap();
    assert!(two.geometric_ao(0, Vec2::new(0.0, 0.0), Vec2::X) < 1e-6);
    assert_eq!(two.geometric_ao(0, Vec2::new(-1.0, 0.0), -Vec2::X), 1.0);
    assert!((two.geometric_ao(0, Vec2::new(-0.5, 0.5), Vec2::Y) - 1.0).abs() < 1e-6);
    // At 45° on the left circle the right circle blocks the directions from the normal's
    // clockwise horizon (−90°) up to the upper tangent from q to it, at angle −α from the
    // normal; in 2-D the cosine-weighted blocked fraction is (1 − sin α)/2, so AO = (1 + sin α)/2.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let (qx, qy) = (-0.5 + 0.5 * h, 0.5 * h);
    let (vx, vy) = (0.5 - qx, -qy);
    let dist = (vx * vx + vy * vy).sqrt();
    let tangent_angle = vy.atan2(vx) + (0.5 / dist).asin(); // upper tangent direction
    let alpha = std::f64::consts::FRAC_PI_4 - tangent_angle; // clockwise from the normal
    let expect = 0.5 * (1.0 + alpha.sin());
    let got = two.geometric_ao(0, Vec2::new(qx as f32, qy as f32), Vec2::splat(h as f32)) as f64;
    eprintln!("two circles at 45°: AO {got:.5}, tangent construction {expect:.5}");
    assert!((got - expect).abs() < 1e-5, "{got} vs {expect}");
    // A touching ring: the outermost texel of each circle (ψ = its phase) sees no other circle
    // over the whole half-plane only if its tangent line misses the neighbours, which for a
    // touching ring of n circles holds; the AO is 1 there and the bake keeps values, no rescale.
    let ring = CrossSection::generate(&Generator::Ring {
        count: 40,
        radius: None,
        jitter: 0.0,
        seed: 0,
    })
    .unwrap();
    let b = ring.bake_with(4000, AoModel::Geometric, 0, 0).unwrap();
    assert!((b.ao[0] - 1.0).abs() < 1e-6, "{}", b.ao[0]);
    let min = b.ao.iter().copied().fold(1.0f32, f32::min);
    let code = ring.bake(4000, 256, 1).unwrap();
    let mean = |v: &[f32]| v.iter().map(|&a| a as f64).sum::<f64>() / v.len() as f64;
    eprintln!(
        "40-fibre ring: geometric AO mean {:.3}, min {min:.3}; code AO mean {:.3}",
        mean(&b.ao),
        mean(&code.ao)
    );
    assert!(min >= 0.0 && b.ao.iter().all(|&a| a <= 1.0));
}

fn white() -> YarnAppearance {
    YarnAppearance {
        spec_colour: Vec3::ONE,
        trans_colour: Vec3::ONE,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ..YarnAppearance::default()
    }
}

/// `(mean directional albedo over resolved yarn points, its standard error, mean AO factor)`.
fn white_cloth(ao: AoModel, floors: Option<(f32, f32)>, detail: bool, wo: Vec3) -> (f64, f64, f64) {
    let mut p = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
    p.fibre_detail = detail;
    for f in [&mut p.warp, &mut p.weft] {
        f.appearance = white();
        if let Some((fp, ff)) = floors {
            f.appearance.ao_floor_ply = fp;
            f.appearance.ao_floor_fibre = ff;
        }
        f.fibre = FibreParams {
            ao,
            ao_rays: 256,
            ..FibreParams::default()
        };
    }
    let m = WovenMaterial::new(p).unwrap();
    let mut rng = Pcg32::new(7, 3);
    let (mut points, mut sum, mut sum2, mut ao_sum) = (0usize, 0.0f64, 0.0f64, 0.0f64);
    while points < 1500 {
        let mp = MeshPoint::flat(rng.vec2(), 2.0, 2.0);
        let Resolved::Yarn(y) = m.resolve(&mp, wo) else {
            continue;
        };
        points += 1;
        ao_sum += y.ao() as f64;
        let k = 64;
        let mut a = 0.0f64;
        for _ in 0..k {
            if let Some(s) = y.sample(wo, rng.f32(), rng.vec2()) {
                a += s.weight.x as f64;
            }
        }
        a /= k as f64;
        sum += a;
        sum2 += a * a;
    }
    let n = points as f64;
    let mean = sum / n;
    let se = ((sum2 / n - mean * mean).max(0.0) / n).sqrt();
    (mean, se, ao_sum / n)
}

/// White cloth (every colour 1, σ = 0), plain weave, mean directional albedo over resolved
/// yarn points at `wo` 0° and 60°: the code AO (default) against the geometric AO, both with
/// the default floors (0.6 ply, 0.5 fibre) and with no floor, plus AO off (floors 1) and fibre
/// detail off. Same points and random numbers in every run. The AO scales the body lobes only
/// (`bysdf` module), so the albedo lost to AO is at most the body share times `1 − AO`:
/// `albedo(AO off) − albedo ≤ (1 − mean AO factor) · albedo(AO off)` up to noise, and more AO
/// (a larger factor) must mean a brighter cloth.
#[test]
fn geometric_ao_brightens_a_white_cloth() {
    for deg in [0.0f32, 60.0] {
        let r = deg.to_radians();
        let wo = Vec3::new(r.sin(), 0.0, r.cos());
        let off = white_cloth(AoModel::Code, Some((1.0, 1.0)), true, wo);
        let smooth = white_cloth(AoModel::Code, None, false, wo);
        let code = white_cloth(AoModel::Code, None, true, wo);
        let geo = white_cloth(AoModel::Geometric, None, true, wo);
        let code0 = white_cloth(AoModel::Code, Some((0.0, 0.0)), true, wo);
        let geo0 = white_cloth(AoModel::Geometric, Some((0.0, 0.0)), true, wo);
        eprintln!(
            "wo {deg}°: albedo (± s.e., mean AO factor): detail off {:.4} ± {:.4}; AO off {:.4} ± {:.4}; \
             code AO {:.4} ± {:.4} ({:.3}); geometric AO {:.4} ± {:.4} ({:.3}); \
             no floors: code {:.4} ({:.3}), geometric {:.4} ({:.3})",
            smooth.0,
            smooth.1,
            off.0,
            off.1,
            code.0,
            code.1,
            code.2,
            geo.0,
            geo.1,
            geo.2,
            code0.0,
            code0.2,
            geo0.0,
            geo0.2
        );
        for a in [code, geo, code0, geo0] {
            let lost = off.0 - a.0;
            assert!(
                lost > 0.0 && lost <= (1.0 - a.2) * off.0 + 4.0 * (a.1 + off.1),
                "{a:?} {off:?}"
            );
        }
        // The geometric AO darkens less than the code's rescaled AO, and the cloth is brighter.
        assert!(geo.2 > code.2 && geo0.2 > code0.2);
        assert!(geo.0 > code.0 + 4.0 * (geo.1 + code.1) && geo0.0 > code0.0);
    }
}
