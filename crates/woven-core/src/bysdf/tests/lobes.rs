//! Every BYSDF lobe alone through the harness (docs/model.md §5.3–§5.6, §10.3), over random
//! parameters in range and `wo` from normal to grazing (cos 0.05) on both sides; the dipole
//! inversion against the KZP*24 code's table (§5.4).

use crate::bsdf::Bsdf;
use crate::bysdf::fresnel::CODE_ALPHA_PRIME_TABLE;
use crate::bysdf::fresnel::dipole_albedo;
use crate::bysdf::fresnel::invert_dipole_albedo;
use crate::bysdf::ggx::Ggx;
use crate::bysdf::lobe::BodyReflection;
use crate::bysdf::lobe::BodyTransmission;
use crate::bysdf::lobe::SpecularReflection;
use crate::bysdf::lobe::SpecularTransmission;
use crate::testing::ChiSquareConfig;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::chi_square;
use crate::testing::furnace;
use crate::testing::reciprocity;
use glam::{Vec2, Vec3};

/// Configurations per lobe; the first `FULL` of them with 1e6 samples, the rest 2e5.
const PER_LOBE: usize = 26;
const FULL: usize = 4;
/// Chi-square tests in this file (Šidák).
const TESTS: usize = 4 * PER_LOBE;

#[derive(Clone, Copy, Debug)]
enum Lobe {
    Sx(SpecularReflection),
    Sy(SpecularTransmission),
    Bx(BodyReflection),
    By(BodyTransmission),
}

impl Bsdf for Lobe {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            Lobe::Sx(l) => l.eval(wo, wi),
            Lobe::Sy(l) => l.eval(wo, wi),
            Lobe::Bx(l) => l.eval(wo, wi),
            Lobe::By(l) => l.eval(wo, wi),
        }
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Lobe::Sx(l) => l.pdf(wo, wi),
            Lobe::Sy(l) => l.pdf(wo, wi),
            Lobe::Bx(l) => l.pdf(wo, wi),
            Lobe::By(l) => l.pdf(wo, wi),
        }
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<crate::bsdf::BsdfSample> {
        match self {
            Lobe::Sx(l) => l.sample(wo, uc, u),
            Lobe::Sy(l) => l.sample(wo, uc, u),
            Lobe::Bx(l) => l.sample(wo, uc, u),
            Lobe::By(l) => l.sample(wo, uc, u),
        }
    }
}

fn random_lobe(kind: usize, rng: &mut Pcg32, white: bool) -> Lobe {
    let col = |rng: &mut Pcg32| {
        if white {
            Vec3::ONE
        } else {
            Vec3::new(rng.f32(), rng.f32(), rng.f32())
        }
    };
    let eta = rng.range(1.0, 3.0);
    match kind {
        0 => Lobe::Sx(SpecularReflection {
            k: col(rng),
            ggx: Ggx {
                alpha: Vec2::new(rng.range(0.05, 1.0), rng.range(0.05, 1.0)),
            },
            eta,
        }),
        1 => {
            let a = rng.range(0.05, 1.0);
            Lobe::Sy(SpecularTransmission {
                k: col(rng),
                ggx: Ggx {
                    alpha: Vec2::splat(a),
                },
                eta,
            })
        }
        2 => Lobe::Bx(BodyReflection::from_albedo(col(rng), eta)),
        _ => Lobe::By(BodyTransmission { rho: col(rng) }),
    }
}

/// `wo` with `|cos θ|` in [0.05, 1] (the first few fixed: normal, grazing), either side.
fn random_wo(i: usize, rng: &mut Pcg32) -> Vec3 {
    let c = match i {
        0 => 0.999,
        1 => 0.05,
        _ => rng.range(0.05, 1.0),
    };
    let c = if i % 3 == 2 { -c } else { c };
    let s = (1.0 - c * c).sqrt();
    let phi = rng.range(0.0, std::f32::consts::TAU);
    Vec3::new(s * phi.cos(), s * phi.sin(), c)
}

fn run_lobe(kind: usize) {
    let mut rng = Pcg32::new(1000 + kind as u64, 1);
    for i in 0..PER_LOBE {
        let lobe = random_lobe(kind, &mut rng, false);
        let wo = random_wo(i, &mut rng);
        let cfg = ChiSquareConfig {
            samples: if i < FULL { 1_000_000 } else { 200_000 },
            tests: TESTS,
            seed: (kind * 1000 + i) as u64,
            ..ChiSquareConfig::default()
        };
        let r = chi_square(&lobe, wo, &cfg);
        assert!(r.passed(), "{lobe:?}\n{r}");
        let f = furnace(
            &lobe,
            wo,
            &FurnaceConfig {
                samples: 50_000,
                seed: i as u64,
                ..FurnaceConfig::default()
            },
        );
        assert!(f.passed(), "{lobe:?}\n{f}");
        let rr = reciprocity(&lobe, 500, i as u64, 2e-3);
        assert!(rr.passed(), "{lobe:?}\n{rr}");
        // White versions of the same kind: energy ≤ 1.
        let white = random_lobe(kind, &mut rng, true);
        let fw = furnace(
            &white,
            wo,
            &FurnaceConfig {
                samples: 50_000,
                seed: 77 + i as u64,
                ..FurnaceConfig::default()
            },
        );
        assert!(fw.energy_ok(), "{white:?}\n{fw}");
    }
}

#[test]
fn specular_reflection_passes_harness() {
    run_lobe(0);
}

#[test]
fn specular_transmission_passes_harness() {
    run_lobe(1);
}

#[test]
fn body_reflection_passes_harness() {
    run_lobe(2);
}

#[test]
fn body_transmission_passes_harness() {
    run_lobe(3);
}

#[test]
fn dipole_inversion_matches_code_table() {
    // docs/model.md §5.4 / A.5: bisection inverse vs the code's table at ρ = j/15.99, j = 0…15,
    // within 0.02 in α' (entry 16 lies above R_d(1) = 1).
    let mut worst = 0.0f32;
    for (j, &a) in CODE_ALPHA_PRIME_TABLE.iter().enumerate().take(16) {
        let inv = invert_dipole_albedo(j as f32 / 15.99, 1.5);
        worst = worst.max((inv - a).abs());
        // And the forward map reproduces ρ.
        assert!((dipole_albedo(inv, 1.5) - j as f32 / 15.99).abs() < 1e-4);
    }
    assert!(worst < 0.02, "max |Δα'| = {worst}");
    // A.5's measured dipole albedos of the table entries j = 1, 8, 15.
    for (j, rd) in [(1, 0.067f32), (8, 0.516), (15, 0.940)] {
        let got = dipole_albedo(CODE_ALPHA_PRIME_TABLE[j], 1.5);
        assert!((got - rd).abs() < 1e-3, "j={j}: {got}");
    }
}

#[test]
fn mirrored_transmission_albedo_is_below_its_colour() {
    // docs/model.md §5.5: albedo ≤ k_Sy; with k = 1 the mean weight is ∫ (1 − F)² ... ≤ 1 and the
    // straight-through direction is the peak.
    let l = SpecularTransmission {
        k: Vec3::ONE,
        ggx: Ggx {
            alpha: Vec2::splat(0.3),
        },
        eta: 1.5,
    };
    let wo = Vec3::new(0.3, 0.1, 0.9487).normalize();
    let peak = l.eval(wo, -wo).x / wo.z;
    let wi_off = Vec3::new(0.6, 0.3, -0.74).normalize();
    let off = l.eval(wo, wi_off).x / wi_off.z.abs();
    assert!(peak > 5.0 * off, "{peak} vs {off}");
    let f = furnace(&l, wo, &FurnaceConfig::default());
    assert!(f.mean_weight[0] < 1.0 && f.passed(), "{f}");
}
