//! The harness's external energy reference (`testing::albedo`) on woven's configurations of
//! known albedo, and its negative control: `eval` and the sample weight both scaled by 1.03 pass
//! every sampling check of a coloured material, and the albedo check alone fails.
//!
//! Known albedos: a white, non-absorbing body pair (`β = 0`, every colour 1, σ = 0, AO floors 1)
//! returns exactly 1 at every resolved point, whatever the fibre frame's tilt, `m_r` and fibre
//! detail (docs/model.md §5.4, §5.8); a coloured body pair returns
//! `m_r A_x + (1 − m_r) ρ_y`, with `A_x` the body reflection's directional albedo
//! (`max(R_d, α'/8)`, the same for every `wo`).

use crate::bsdf::{Bsdf, BsdfSample};
use crate::bysdf::params::YarnAppearance;
use crate::testing::{AlbedoConfig, ChiSquareConfig, FurnaceConfig, Pcg32};
use crate::testing::{albedo, chi_square, furnace};
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::{Face, WeavePattern};
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::{Resolved, YarnPoint};
use glam::{Vec2, Vec3};

/// A BSDF with `eval` and the sample weight multiplied by `k` (pdf and directions unchanged):
/// self-consistent, so only an external reference can tell.
struct Scaled<B>(B, f32);

impl<B: Bsdf> Bsdf for Scaled<B> {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.0.eval(wo, wi) * self.1
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.0.pdf(wo, wi)
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.0.sample(wo, uc, u).map(|s| BsdfSample {
            weight: s.weight * self.1,
            ..s
        })
    }
}

/// A body-only yarn appearance (`β = 0`) of colour `rho`, σ = 0, AO floors 1.
fn body_only(rho: Vec3, m_r: f32) -> YarnAppearance {
    YarnAppearance {
        spec_colour: Vec3::ONE,
        trans_colour: Vec3::ONE,
        body_reflection: rho,
        body_transmission: rho,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ao_floor_ply: 1.0,
        ao_floor_fibre: 1.0,
        beta: 0.0,
        m_r,
        ..YarnAppearance::default()
    }
}

fn material(pattern: WeavePattern, a: YarnAppearance, detail: bool) -> WovenMaterial {
    let mut p = WovenParams::new(pattern, 4.0, 4.0);
    p.shadowing = false;
    p.fibre_detail = detail;
    p.warp.appearance = a;
    p.weft.appearance = a;
    p.warp.fibre.resolution = 128;
    p.weft.fibre.resolution = 128;
    p.warp.fibre.ao_rays = 16;
    p.weft.fibre.ao_rays = 16;
    WovenMaterial::new(p).expect("valid parameters")
}

/// `count` resolved yarn points with their `wo` (both sides of the cloth, down to 6° above it).
fn points(m: &WovenMaterial, seed: u64, count: usize) -> Vec<(YarnPoint<'_>, Vec3)> {
    let mut rng = Pcg32::new(seed, 4);
    let mut out = Vec::new();
    while out.len() < count {
        let wo = rng.sphere();
        if wo.z.abs() < 0.1 {
            continue;
        }
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        if let Resolved::Yarn(y) = m.resolve(&p, wo) {
            out.push((y, wo));
        }
    }
    out
}

const CFG: AlbedoConfig = AlbedoConfig {
    samples: 100_000,
    seed: 3,
    sigmas: 4.0,
};

/// Woven's lossless configurations: white body pairs on several patterns, every `m_r` split,
/// with and without fibre detail: the mean weight is 1 within 4 standard errors at every point,
/// and the scaled copy fails at every point.
#[test]
fn lossless_configurations_return_albedo_one_and_the_scaled_copy_fails() {
    let mut checked = 0;
    for (i, pattern) in [
        WeavePattern::plain(),
        WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        WeavePattern::satin(5, 2, Face::Weft).unwrap(),
    ]
    .into_iter()
    .enumerate()
    {
        for (m_r, detail) in [(0.0, true), (1.0, false), (0.5, true), (0.7, false)] {
            let m = material(pattern.clone(), body_only(Vec3::ONE, m_r), detail);
            for (y, wo) in points(&m, i as u64 * 10 + checked as u64, 4) {
                let r = albedo(&y, wo, Vec3::ONE, &CFG);
                assert!(r.passed(), "m_r {m_r}, detail {detail}: {r}");
                let bad = albedo(&Scaled(y, 1.03), wo, Vec3::ONE, &CFG);
                assert!(!bad.passed(), "the 1.03 scaling went unnoticed: {bad}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 48);
}

/// The blind spot and how the albedo check covers it: a coloured body pair scaled by 1.03 passes
/// chi-square and the furnace (its mean weight stays below 1), and fails the albedo check with
/// the known albedo `m_r A_x + (1 − m_r) ρ_y`, which the unscaled material passes.
#[test]
fn a_self_consistent_three_percent_error_needs_the_external_reference() {
    let rho = Vec3::new(0.7, 0.45, 0.2);
    let m_r = 0.6;
    let m = material(WeavePattern::plain(), body_only(rho, m_r), false);
    let lobes = crate::bysdf::family::FamilyLobes::new(
        &body_only(rho, m_r),
        crate::bysdf::params::CombineMode::Normalized,
    )
    .unwrap();
    let known = lobes.body_x.albedo() * m_r + rho * (1.0 - m_r);
    for (k, (y, wo)) in points(&m, 9, 3).into_iter().enumerate() {
        let scaled = Scaled(y, 1.03);
        let chi = chi_square(
            &scaled,
            wo,
            &ChiSquareConfig {
                samples: 300_000,
                cos_bins: 20,
                phi_bins: 40,
                tests: 3,
                seed: 40 + k as u64,
                ..ChiSquareConfig::default()
            },
        );
        assert!(chi.passed(), "{chi}");
        let f = furnace(&scaled, wo, &FurnaceConfig::default());
        assert!(f.passed(), "{f}");
        let good = albedo(&y, wo, known, &CFG);
        assert!(good.passed(), "{good}");
        let bad = albedo(&scaled, wo, known, &CFG);
        assert!(!bad.passed(), "the 1.03 scaling went unnoticed: {bad}");
    }
}
