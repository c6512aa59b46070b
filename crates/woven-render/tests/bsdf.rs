//! The renderer's BSDFs against woven-core's statistical harness: chi-square of `sample`
//! against `pdf`, white furnace, pdf integral, `weight == eval/pdf`, reciprocity.

use glam::Vec3;
use woven_core::testing::ChiSquareConfig;
use woven_core::testing::FurnaceConfig;
use woven_core::testing::chi_square;
use woven_core::testing::furnace;
use woven_core::testing::reciprocity;
use woven_render::HitBsdf;
use woven_render::Metal;
use woven_render::bsdf::{ConductorBsdf, DielectricBsdf, ThinDielectricBsdf};

fn cases() -> Vec<(&'static str, HitBsdf<'static>)> {
    let (eta, k) = Metal::Gold.eta_k();
    vec![
        (
            "conductor a=0.3",
            HitBsdf::Conductor(ConductorBsdf { eta, k, alpha: 0.3 }),
        ),
        (
            "conductor a=0.05",
            HitBsdf::Conductor(ConductorBsdf {
                eta,
                k,
                alpha: 0.05,
            }),
        ),
        (
            "dielectric a=0.3",
            HitBsdf::Dielectric(DielectricBsdf {
                eta: 1.5,
                alpha: 0.3,
            }),
        ),
        (
            "dielectric a=0.6",
            HitBsdf::Dielectric(DielectricBsdf {
                eta: 1.33,
                alpha: 0.6,
            }),
        ),
        (
            "smooth dielectric",
            HitBsdf::Dielectric(DielectricBsdf {
                eta: 1.5,
                alpha: 0.0,
            }),
        ),
        (
            "thin dielectric",
            HitBsdf::ThinDielectric(ThinDielectricBsdf { eta: 1.5 }),
        ),
    ]
}

fn wos() -> [Vec3; 3] {
    [
        Vec3::new(0.3, 0.2, 0.93).normalize(),
        Vec3::new(-0.8, 0.1, 0.25).normalize(),
        Vec3::new(0.4, -0.3, -0.6).normalize(),
    ]
}

#[test]
fn chi_square_sample_matches_pdf() {
    let cs = cases();
    let tests = cs.len() * wos().len();
    for (name, b) in &cs {
        for wo in wos() {
            let cfg = ChiSquareConfig {
                tests,
                samples: 1_000_000,
                ..ChiSquareConfig::default()
            };
            let r = chi_square(b, wo, &cfg);
            assert!(r.passed(), "{name} wo={wo}: {r}");
        }
    }
}

#[test]
fn chi_square_detects_a_wrong_pdf() {
    // Negative control: report a GGX pdf of a different roughness than the sampler uses.
    struct Wrong(ConductorBsdf, ConductorBsdf);
    impl woven_core::Bsdf for Wrong {
        fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
            self.0.eval(wo, wi)
        }
        fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
            self.1.pdf(wo, wi)
        }
        fn sample(&self, wo: Vec3, uc: f32, u: glam::Vec2) -> Option<woven_core::BsdfSample> {
            self.0.sample(wo, uc, u)
        }
    }
    let (eta, k) = Metal::Silver.eta_k();
    let w = Wrong(
        ConductorBsdf { eta, k, alpha: 0.3 },
        ConductorBsdf {
            eta,
            k,
            alpha: 0.36,
        },
    );
    let r = chi_square(&w, wos()[0], &ChiSquareConfig::default());
    assert!(!r.passed(), "the test cannot fail: {r}");
}

#[test]
fn furnace_energy_and_consistency() {
    for (name, b) in cases() {
        for wo in wos() {
            let r = furnace(&b, wo, &FurnaceConfig::default());
            // Radiance transport through a dielectric from inside gains η² (pbrt's radiance
            // scaling), so energy is bounded by 1 only from outside there.
            let refracts = matches!(b, HitBsdf::Dielectric(_));
            if refracts && wo.z < 0.0 {
                assert!(r.consistent() && r.pdf_integral_ok(), "{name} wo={wo}: {r}");
                let eta2 = match b {
                    HitBsdf::Dielectric(d) => d.eta * d.eta,
                    _ => 1.0,
                };
                assert!(
                    r.mean_weight[0] <= eta2 as f64 * (1.0 + 4.0 * r.sigma[0]),
                    "{r}"
                );
            } else {
                assert!(r.passed(), "{name} wo={wo}: {r}");
            }
        }
    }
    // A dielectric with the same IOR on both sides (no refraction, little reflection) and a
    // white conductor lose almost nothing at low roughness: the furnace mean is close to 1.
    let white = HitBsdf::Conductor(ConductorBsdf {
        eta: Vec3::splat(1e-4),
        k: Vec3::splat(1e3),
        alpha: 0.05,
    });
    let r = furnace(&white, wos()[0], &FurnaceConfig::default());
    assert!(r.mean_weight[0] > 0.97 && r.passed(), "{r}");
}

#[test]
fn reciprocity_of_reflection() {
    let (eta, k) = Metal::Copper.eta_k();
    let c = HitBsdf::Conductor(ConductorBsdf {
        eta,
        k,
        alpha: 0.25,
    });
    let r = reciprocity(&c, 20_000, 3, 1e-3);
    assert!(r.passed(), "{r:?}");
}

/// Lobe choice on the closed interval: `uc = 1` and `uc = 0` give a direction whenever the
/// BSDF has one to give; under total internal reflection every `uc` reflects.
#[test]
fn lobe_choice_is_defined_at_both_ends_of_uc() {
    use woven_core::Bsdf;
    let inside_grazing = Vec3::new(0.95, 0.0, -0.3122).normalize(); // beyond the critical angle
    for (name, b) in cases() {
        for wo in wos().into_iter().chain([inside_grazing]) {
            for uc in [0.0, 1.0, 1.0 - f32::EPSILON / 2.0] {
                for u in [glam::Vec2::new(0.5, 0.5), glam::Vec2::new(0.25, 0.75)] {
                    if let Some(s) = b.sample(wo, uc, u) {
                        assert!(
                            s.pdf > 0.0 && s.weight.is_finite(),
                            "{name} {wo} {uc}: {s:?}"
                        );
                    } else {
                        assert!(
                            !matches!(b, HitBsdf::Dielectric(DielectricBsdf { alpha: 0.0, .. })),
                            "{name} {wo} {uc}: a smooth dielectric always has a direction"
                        );
                    }
                }
            }
        }
    }
    // Under total internal reflection the smooth dielectric reflects even at `uc = 1`.
    let smooth = DielectricBsdf {
        eta: 1.5,
        alpha: 0.0,
    };
    let s = smooth
        .sample(inside_grazing, 1.0, glam::Vec2::ZERO)
        .unwrap();
    assert_eq!(
        s.wi,
        Vec3::new(-inside_grazing.x, -inside_grazing.y, inside_grazing.z)
    );
}
