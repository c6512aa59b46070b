//! Energy of the combined BYSDF (docs/model.md §5.8): the specular pair `f_x^S + f_y^S` exceeds 1
//! for unequal roughnesses, the default `Normalized` mode never does.

use crate::bysdf::family::FamilyLobes;
use crate::bysdf::ggx::Ggx;
use crate::bysdf::lobe::SpecularReflection;
use crate::bysdf::lobe::SpecularTransmission;
use crate::bysdf::params::CombineMode;
use crate::bysdf::params::YarnAppearance;
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::furnace;
use glam::{Vec2, Vec3};

fn dir(cos_theta: f32, phi: f32) -> Vec3 {
    let s = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), cos_theta)
}

fn white(ax: f32, ay: f32, a_y: f32, eta: f32, beta: f32, m_r: f32) -> YarnAppearance {
    YarnAppearance {
        eta,
        spec_colour: Vec3::ONE,
        spec_roughness: Vec2::new(ax, ay),
        trans_colour: Vec3::ONE,
        trans_roughness: a_y,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        m_r,
        beta,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ao_floor_ply: 1.0,
        ao_floor_fibre: 1.0,
    }
}

fn bsdf(l: &FamilyLobes) -> YarnBsdf<'_> {
    YarnBsdf {
        lobes: l,
        frame: Frame::IDENTITY,
        ng: Vec3::Z,
        tau_s: 1.0,
        tau_b: 1.0,
        ao: 1.0,
    }
}

const CFG: FurnaceConfig = FurnaceConfig {
    samples: 100_000,
    seed: 3,
    cos_bins: 20,
    phi_bins: 40,
};

#[test]
fn unequal_roughness_pair_exceeds_one_normalized_does_not() {
    let sx = SpecularReflection {
        k: Vec3::ONE,
        ggx: Ggx {
            alpha: Vec2::new(0.05, 0.4),
        },
        eta: 1.5,
    };
    let sy = SpecularTransmission {
        k: Vec3::ONE,
        ggx: Ggx {
            alpha: Vec2::splat(0.4),
        },
        eta: 1.5,
    };
    // Find the worst azimuth at 87°.
    let mut worst = (0.0f64, Vec3::Z);
    for k in 0..12 {
        let wo = dir(
            87f32.to_radians().cos(),
            k as f32 * std::f32::consts::PI / 12.0,
        );
        let a = furnace(&sx, wo, &CFG).mean_weight[0] + furnace(&sy, wo, &CFG).mean_weight[0];
        if a > worst.0 {
            worst = (a, wo);
        }
    }
    eprintln!(
        "raw f_x^S + f_y^S albedo at 87°: {:.4} (wo {:?})",
        worst.0, worst.1
    );
    assert!(
        worst.0 > 1.03,
        "the spec's counterexample should exceed 1: {}",
        worst.0
    );
    let l = FamilyLobes::new(
        &white(0.05, 0.4, 0.4, 1.5, 1.0, 0.5),
        CombineMode::Normalized,
    )
    .unwrap();
    let f = furnace(&bsdf(&l), worst.1, &CFG);
    eprintln!("normalised, beta = 1, same wo: {f}");
    assert!(f.energy_ok() && f.passed(), "{f}");
    // The correction removes no more than needed: the pair keeps most of its energy.
    assert!(f.mean_weight[0] > 0.8, "{f}");
}

#[test]
fn normalized_mode_is_energy_safe_over_random_parameters() {
    let mut rng = Pcg32::new(17, 2);
    let mut max = 0.0f64;
    for i in 0..200 {
        let p = white(
            rng.range(0.05, 1.0),
            rng.range(0.05, 1.0),
            rng.range(0.05, 1.0),
            rng.range(1.0, 3.0),
            if i % 2 == 0 { 1.0 } else { rng.f32() },
            rng.f32(),
        );
        let l = FamilyLobes::new(&p, CombineMode::Normalized).unwrap();
        let c = if i % 4 == 0 {
            0.05
        } else {
            rng.range(0.05, 1.0)
        };
        let wo = dir(c, rng.range(0.0, std::f32::consts::TAU));
        let f = furnace(
            &bsdf(&l),
            wo,
            &FurnaceConfig {
                samples: 20_000,
                seed: i,
                cos_bins: 8,
                phi_bins: 16,
            },
        );
        assert!(f.energy_ok(), "{p:?}\n{f}");
        max = max.max(f.mean_weight[0]);
    }
    eprintln!("normalised mode, 200 random white parameter sets: max albedo {max:.4}");
}
