
use glam::{Vec2, Vec3};
use woven_core::bsdf::{Bsdf, BsdfSample};
use woven_core::bysdf::YarnAppearance;
use woven_core::bysdf::fresnel::fresnel_dielectric;
use woven_core::reference::shading::{ExplicitYarnShading, tube_frame};
use woven_core::reference::{TubeParams, TubeSet};
use woven_core::testing::{
    ChiSquareConfig, FurnaceConfig, Pcg32, chi_square, furnace, reciprocity,
};
use woven_core::weave::hit::YarnFamily;
use woven_core::weave::pattern::WeavePattern;

/// Chi-square configurations per side (entry, exit).
const CHI_PER_SIDE: usize = 8;

fn colour(rng: &mut Pcg32, white: bool) -> Vec3 {
    if white {
        Vec3::ONE
    } else {
        Vec3::new(rng.f32(), rng.f32(), rng.f32())
    }
}

/// Random parameters in range; `white`: colours 1 and no absorption.
fn random_appearance(rng: &mut Pcg32, white: bool) -> YarnAppearance {
    YarnAppearance {
        // η near MIN_ETA makes the refraction lobe nearly a delta, too sharp for the coarse
        // furnace quadrature of ∫ pdf (the weights stay exact); test from 1.2.
        eta: rng.range(1.2, 2.5),
        spec_colour: colour(rng, white),
        spec_roughness: Vec2::new(rng.range(0.05, 1.0), rng.range(0.05, 1.0)),
        trans_colour: colour(rng, white),
        trans_roughness: rng.range(0.05, 1.0),
        body_reflection: colour(rng, white),
        body_transmission: colour(rng, white),
        m_r: rng.f32(),
        beta: rng.f32(),
        sigma_spec_r: if white { 0.0 } else { rng.range(0.0, 20.0) },
        sigma_body_r: if white { 0.0 } else { rng.range(0.0, 3.0) },
        ..YarnAppearance::default()
    }
}

/// A random direction on the `+z` (`side > 0`) or `−z` side, from normal to grazing.
fn random_dir(rng: &mut Pcg32, side: f32, i: usize) -> Vec3 {
    let c = match i % 4 {
        0 => rng.range(0.03, 0.1),
        1 => rng.range(0.9, 1.0),
        _ => rng.range(0.03, 1.0),
    };
    let phi = rng.range(0.0, std::f32::consts::TAU);
    let s = (1.0 - c * c).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), c * side.signum())
}
fn refraction_edge(wo: Vec3, eta: f32) -> f32 {
    if wo.z > 0.0 { -wo.z / eta } else { eta * -wo.z }
}
#[test]
fn scratch_50_bins() {
    let mut rng = Pcg32::new(2024, 5);
    let tests = 2 * CHI_PER_SIDE;
    for i in 0..tests {
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        let p = random_appearance(&mut rng, i % 3 == 0);
        let radius = rng.range(0.1, 2.0);
        let sh = ExplicitYarnShading::new(&p, radius).unwrap();
        let d = rng.range(0.0, 2.0 * radius);
        let bsdf = sh.at(d);
        let wo = random_dir(&mut rng, side, i / 2);
        let e = refraction_edge(wo, p.eta) as f64;
        let x = (e + 1.0) * 25.0;
        let frac = x - x.floor();
        for samples in [1_000_000usize, 4_000_000] {
            let cfg = ChiSquareConfig { tests, seed: 100 + i as u64, cos_bins: 50, samples, ..ChiSquareConfig::default() };
            let t = std::time::Instant::now();
            let r = chi_square(&bsdf, wo, &cfg);
            eprintln!("{i}: edge frac {frac:.4} samples {samples} p {:.3e} passed {} ({:.2}s)", r.p_value, r.passed(), t.elapsed().as_secs_f32());
            if frac.min(1.0 - frac) > 0.05 { break; }
        }
    }
}
#[test]
fn scratch_edge_near_boundary() {
    let mut rng = Pcg32::new(7, 9);
    let mut worst = 1.0f64;
    for trial in 0..6 {
        let mut p = random_appearance(&mut rng, trial % 2 == 0);
        p.eta = 1.5;
        let sh = ExplicitYarnShading::new(&p, 1.0).unwrap();
        let bsdf = sh.at(rng.range(0.0, 2.0));
        for off in [-1e-3f32, -4e-4, -1e-4, 1e-4, 4e-4, 1e-3] {
            let edge = -0.04 + off;
            let c = -edge * 1.5;
            let phi = rng.range(0.0, 6.28);
            let s = (1.0 - c * c).sqrt();
            let wo = Vec3::new(s * phi.cos(), s * phi.sin(), c);
            let cfg = ChiSquareConfig { tests: 36, seed: trial as u64 * 10 + 1, cos_bins: 50, samples: 2_000_000, ..ChiSquareConfig::default() };
            let r = chi_square(&bsdf, wo, &cfg);
            worst = worst.min(r.p_value);
            if !r.passed() { eprintln!("trial {trial} off {off}: p {:.3e} FAILED", r.p_value); }
        }
    }
    eprintln!("edge-near-boundary worst p {worst:.3e}");
}
