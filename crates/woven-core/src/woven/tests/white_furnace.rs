//! A white, non-absorbing yarn looks white (docs/model.md §5.4, §5.7, §5.8; `crate::bysdf` docs).
//!
//! With every colour 1, σ = 0 and AO 1, the energy-normalised BYSDF should return (almost) all
//! the light it receives: the body pair exactly (its albedo does not depend on how far the fibre
//! normal is tilted from the geometric normal), the specular pair up to the slack of its
//! conservative energy bounds. What the tests guard against: body lobes cut by the fibre-frame
//! hemisphere test, the single-scattering GGX loss of `f_y^S` at α = 0.9 left unreturned, and a
//! body reflection whose blend keeps only 0.39 at μ = 0.8 — together 0.36 on the flat
//! plain-weave furnace scene below.

use crate::bsdf::Bsdf;
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::params::CombineMode;
use crate::bysdf::params::YarnAppearance;
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::furnace;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::Resolved;
use glam::{Vec2, Vec3};

fn white() -> YarnAppearance {
    YarnAppearance {
        spec_colour: Vec3::ONE,
        trans_colour: Vec3::ONE,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ao_floor_ply: 1.0,
        ao_floor_fibre: 1.0,
        ..YarnAppearance::default()
    }
}

pub(super) fn dir(cos_theta: f32, phi: f32) -> Vec3 {
    let s = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), cos_theta)
}

/// Mean sample weight (channel 0) of `n` samples: the directional albedo.
pub(super) fn albedo<B: Bsdf>(b: &B, wo: Vec3, rng: &mut Pcg32, n: usize) -> f64 {
    let mut acc = 0.0;
    for _ in 0..n {
        if let Some(s) = b.sample(wo, rng.f32(), rng.vec2()) {
            acc += s.weight.x as f64;
        }
    }
    acc / n as f64
}

/// The scene of the renderer's furnace test (`woven-render/tests/woven.rs`): flat plain weave, R = 0.45,
/// white yarns, shadowing off, viewed at 53° elevation. Per-lobe albedos averaged over resolved
/// yarn points, with and without fibre detail.
#[test]
fn white_plain_weave_at_53_degrees_returns_almost_everything() {
    let wo = Vec3::new(0.0, 0.6, 0.8);
    for detail in [true, false] {
        let mut p = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
        p.weave.radius_warp = 0.45;
        p.weave.radius_weft = 0.45;
        p.shadowing = false;
        p.fibre_detail = detail;
        p.warp.appearance = white();
        p.weft.appearance = white();
        let m = WovenMaterial::new(p).unwrap();
        let a = white();
        // β = 1 isolates the specular pair, β = 0 with m_r = 1 / 0 one body lobe; the default
        // (β = m_r = 0.5) is their mixture.
        let variants = [
            a,
            YarnAppearance { beta: 1.0, ..a },
            YarnAppearance {
                beta: 0.0,
                m_r: 1.0,
                ..a
            },
            YarnAppearance {
                beta: 0.0,
                m_r: 0.0,
                ..a
            },
        ];
        let lobes: Vec<FamilyLobes> = variants
            .iter()
            .map(|v| FamilyLobes::new(v, CombineMode::Normalized).unwrap())
            .collect();
        let mut sums = [0.0f64; 4];
        let (mut points, mut away) = (0usize, 0usize);
        let mut rng = Pcg32::new(1, 1);
        while points < 300 {
            let uv = rng.vec2();
            let mp = MeshPoint {
                uv,
                dpdu: Vec3::X * 2.0,
                dpdv: Vec3::Y * 2.0,
                ng: Vec3::Z,
            };
            let Resolved::Yarn(y) = m.resolve(&mp, wo) else {
                continue;
            };
            points += 1;
            let n = y.frame().n;
            away += (n.dot(wo) * n.z.signum() <= 0.0) as usize;
            for (k, l) in lobes.iter().enumerate() {
                let b = YarnBsdf {
                    lobes: l,
                    frame: y.frame(),
                    ng: Vec3::Z,
                    tau_s: y.attenuation(),
                    tau_b: y.body_attenuation(),
                    ao: y.ao(),
                };
                sums[k] += albedo(&b, wo, &mut rng, 2000);
            }
        }
        let [all, spec, bx, by] = sums.map(|s| s / points as f64);
        eprintln!(
            "detail {detail}: {points} points ({away} with the fibre normal facing away from the \
             viewer): albedo {all:.4} = spec pair {spec:.4}, body refl {bx:.4}, body trans {by:.4}"
        );
        // 600k samples per mean: σ ≲ 1e-3 for the body lobes (weights ≈ 1), ≲ 2e-3 overall.
        assert!(
            (bx - 1.0).abs() < 0.005 && (by - 1.0).abs() < 0.005,
            "{bx} {by}"
        );
        assert!(spec > 0.9 && spec < 1.0 + 0.01, "{spec}");
        assert!(all > 0.93 && all < 1.0 + 0.005, "{all}");
        // The mixture is linear in the lobes.
        assert!((all - (0.5 * spec + 0.25 * (bx + by))).abs() < 0.02);
    }
}

/// The body pair keeps albedo exactly ρ = 1 however far the fibre normal is tilted from the
/// geometric normal (`∫_{w·g>0} h(|w·n|) dω` does not depend on the angle between `g` and `n`).
#[test]
fn body_pair_albedo_does_not_depend_on_the_fibre_tilt() {
    let cfg = FurnaceConfig {
        samples: 40_000,
        seed: 5,
        cos_bins: 8,
        phi_bins: 16,
    };
    for m_r in [0.0, 1.0, 0.5] {
        let l = FamilyLobes::new(
            &YarnAppearance {
                beta: 0.0,
                m_r,
                ..white()
            },
            CombineMode::Normalized,
        )
        .unwrap();
        for tilt in [0.0f32, 30.0, 60.0, 85.0, 120.0] {
            let n = dir(tilt.to_radians().cos(), 0.7);
            let b = YarnBsdf {
                lobes: &l,
                frame: Frame::from_normal(n),
                ng: Vec3::Z,
                tau_s: 1.0,
                tau_b: 1.0,
                ao: 1.0,
            };
            for wo in [dir(0.8, 1.9), dir(0.2, -0.4), dir(-0.6, 2.5)] {
                let f = furnace(&b, wo, &cfg);
                let a = f.mean_weight[0];
                assert!(f.passed(), "m_r {m_r}, tilt {tilt}:\n{f}");
                assert!(
                    (a - 1.0).abs() < 4.0 * f.sigma[0] + 1e-4,
                    "m_r {m_r}, tilt {tilt}: {f}"
                );
            }
        }
    }
}

/// Random white materials (patterns, radii, roughnesses, η, β, m_r, fibre detail on/off),
/// random resolved points and views (both sides, down to 3° above the cloth): every point's
/// albedo lies in [0.8, 1] (the upper bound within 4σ).
#[test]
fn white_yarn_albedo_over_random_points_is_between_0_8_and_1() {
    let mut rng = Pcg32::new(2024, 7);
    let (mut lo, mut hi, mut sum, mut count) = (f64::MAX, 0.0f64, 0.0f64, 0usize);
    for mi in 0..24 {
        let pattern = match mi % 4 {
            0 => WeavePattern::plain(),
            1 => WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
            2 => WeavePattern::satin(5, 2, Face::Weft).unwrap(),
            _ => WeavePattern::basket(2).unwrap(),
        };
        let mut p = WovenParams::new(pattern, 3.0, 3.0);
        p.weave.radius_warp = rng.range(0.3, 0.5);
        p.weave.radius_weft = rng.range(0.3, 0.5);
        p.shadowing = false;
        p.fibre_detail = mi % 3 != 0;
        p.warp.fibre.ao_rays = 16;
        p.weft.fibre.ao_rays = 16;
        for a in [&mut p.warp.appearance, &mut p.weft.appearance] {
            *a = YarnAppearance {
                eta: rng.range(1.2, 2.0),
                spec_roughness: Vec2::new(rng.range(0.05, 1.0), rng.range(0.05, 1.0)),
                trans_roughness: rng.range(0.05, 1.0),
                m_r: rng.f32(),
                beta: rng.f32(),
                ..white()
            };
        }
        let m = WovenMaterial::new(p).unwrap();
        for k in 0..10 {
            let c = if k == 0 { 0.05 } else { rng.range(0.05, 1.0) };
            let c = if k % 3 == 2 { -c } else { c };
            let wo = dir(c, rng.range(0.0, std::f32::consts::TAU));
            let y = loop {
                let mp = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
                if let Resolved::Yarn(y) = m.resolve(&mp, wo) {
                    break y;
                }
            };
            let f = furnace(
                &y,
                wo,
                &FurnaceConfig {
                    samples: 8_000,
                    seed: (mi * 16 + k) as u64,
                    cos_bins: 6,
                    phi_bins: 12,
                },
            );
            let a = f.mean_weight[0];
            assert!(f.energy_ok(), "material {mi}, wo {k}:\n{f}");
            assert!(a >= 0.8, "material {mi}, wo {k}: albedo {a}\n{f}");
            lo = lo.min(a);
            hi = hi.max(a);
            sum += a;
            count += 1;
        }
    }
    eprintln!(
        "white yarn albedo over {count} random points: min {lo:.4}, mean {:.4}, max {hi:.4}",
        sum / count as f64
    );
}

/// The presets' body budget at real resolved points (fibre detail, AO and `τ_B` as rendered):
/// with the specular colours set to 0 the albedo is exactly
/// `(1 − β) S (m_r A_x + (1 − m_r) τ_B ρ_y)` per channel, `A_x = max(R_d, α'/8)` the body
/// reflection's albedo, whatever the fibre normal's tilt. Also prints each preset's
/// white-light albedo at 53° elevation (the number its provenance note quotes).
#[test]
fn preset_body_budget_is_exact_at_resolved_points() {
    use crate::woven::preset::Preset;
    let wo53 = Vec3::new(0.0, 0.6, 0.8);
    for (pi, pr) in [
        Preset::CottonPlain,
        Preset::SilkSatin,
        Preset::PolyesterTwill,
        Preset::DenimTwill,
    ]
    .into_iter()
    .enumerate()
    {
        let full = WovenMaterial::new(WovenParams::preset(pr, 8.0, 8.0)).unwrap();
        let mut rng = Pcg32::new(40 + pi as u64, 1);
        let (mut total, mut n) = (Vec3::ZERO, 0usize);
        while n < 100 {
            let Resolved::Yarn(y) = full.resolve(&MeshPoint::flat(rng.vec2(), 2.0, 2.0), wo53)
            else {
                continue;
            };
            n += 1;
            for _ in 0..500 {
                if let Some(s) = y.sample(wo53, rng.f32(), rng.vec2()) {
                    total += s.weight;
                }
            }
        }
        eprintln!(
            "{pr:?}: white-light albedo at 53° {:.3?}",
            total / (n * 500) as f32
        );

        let mut p = WovenParams::preset(pr, 8.0, 8.0);
        p.warp.appearance.spec_colour = Vec3::ZERO;
        p.warp.appearance.trans_colour = Vec3::ZERO;
        p.weft.appearance.spec_colour = Vec3::ZERO;
        p.weft.appearance.trans_colour = Vec3::ZERO;
        let m = WovenMaterial::new(p.clone()).unwrap();
        for k in 0..12 {
            let c = rng.range(0.1, 1.0) * if k % 4 == 3 { -1.0 } else { 1.0 };
            let wo = dir(c, rng.range(0.0, std::f32::consts::TAU));
            let y = loop {
                if let Resolved::Yarn(y) = m.resolve(&MeshPoint::flat(rng.vec2(), 1.0, 1.0), wo) {
                    break y;
                }
            };
            let app = match y.family() {
                crate::weave::hit::YarnFamily::Warp => p.warp.appearance,
                crate::weave::hit::YarnFamily::Weft => p.weft.appearance,
            };
            let l = FamilyLobes::new(&app, CombineMode::Normalized).unwrap();
            let expect = (l.body_x.albedo() * app.m_r
                + app.body_transmission * ((1.0 - app.m_r) * y.body_attenuation()))
                * ((1.0 - app.beta) * y.ao());
            let f = furnace(
                &y,
                wo,
                &FurnaceConfig {
                    samples: 4_000,
                    seed: (pi * 100 + k) as u64,
                    cos_bins: 4,
                    phi_bins: 8,
                },
            );
            for ch in 0..3 {
                let (a, s) = (f.mean_weight[ch], f.sigma[ch]);
                assert!(
                    (a - expect[ch] as f64).abs() <= 4.0 * s + 1e-4,
                    "{pr:?} point {k} channel {ch}: albedo {a} ± {s}, expected {}",
                    expect[ch]
                );
            }
        }
    }
}
