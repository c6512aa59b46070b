//! The harness itself: known-good BSDFs pass, near-miss BSDFs fail (negative controls).

use crate::bsdf::Bsdf;
use crate::bsdf::BsdfSample;
use crate::bysdf::ggx::Ggx;
use crate::bysdf::lobe::SpecularReflection;
use crate::lambert::Lambert;
use crate::testing::ChiSquareConfig;
use crate::testing::FurnaceConfig;
use crate::testing::Outcome;
use crate::testing::chi_square;
use crate::testing::furnace;
use crate::testing::reciprocity;
use glam::{Vec2, Vec3};

/// Tests of the chi-square kind in this file (Šidák correction).
const TESTS: usize = 9;

fn cfg(seed: u64) -> ChiSquareConfig {
    ChiSquareConfig {
        tests: TESTS,
        seed,
        ..ChiSquareConfig::default()
    }
}

fn wo_at(cos_theta: f32, phi: f32) -> Vec3 {
    let s = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), cos_theta)
}

/// Samples with one roughness, claims another in `pdf` and `eval/pdf` (a few-percent error).
struct Mismatched {
    sampler: SpecularReflection,
    claimed: SpecularReflection,
}

impl Bsdf for Mismatched {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.claimed.eval(wo, wi)
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.claimed.pdf(wo, wi)
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let s = self.sampler.sample(wo, uc, u)?;
        let pdf = self.claimed.pdf(wo, s.wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            pdf,
            weight: self.claimed.eval(wo, s.wi) / pdf,
            ..s
        })
    }
}

fn spec(alpha: f32) -> SpecularReflection {
    SpecularReflection {
        k: Vec3::ONE,
        ggx: Ggx {
            alpha: Vec2::splat(alpha),
        },
        eta: 1.5,
    }
}

/// A Lambert + perfect mirror mixture: the mirror is a delta lobe chosen with probability
/// `p_mirror`; `claimed` is the discrete probability it reports (equal for a correct BSDF).
struct MirrorMix {
    albedo: f32,
    p_mirror: f32,
    claimed: f32,
}

impl Bsdf for MirrorMix {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        Lambert {
            albedo: Vec3::splat(self.albedo * (1.0 - self.p_mirror)),
        }
        .eval(wo, wi)
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        (1.0 - self.p_mirror) * Lambert { albedo: Vec3::ONE }.pdf(wo, wi)
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if uc < self.p_mirror {
            return Some(BsdfSample {
                wi: Vec3::new(-wo.x, -wo.y, wo.z),
                weight: Vec3::splat(self.albedo * self.p_mirror / self.claimed),
                pdf: self.claimed,
                delta: true,
            });
        }
        let s = Lambert { albedo: Vec3::ONE }.sample(wo, uc, u)?;
        let pdf = self.pdf(wo, s.wi);
        Some(BsdfSample {
            pdf,
            weight: self.eval(wo, s.wi) / pdf,
            ..s
        })
    }
}

#[test]
fn lambert_passes_everything() {
    let l = Lambert {
        albedo: Vec3::new(0.9, 0.5, 0.1),
    };
    for (k, &c) in [0.95f32, 0.3, -0.6].iter().enumerate() {
        let wo = wo_at(c, 0.7);
        let r = chi_square(&l, wo, &cfg(10 + k as u64));
        assert!(r.passed(), "{r}");
        let f = furnace(&l, wo, &FurnaceConfig::default());
        assert!(f.passed(), "{f}");
        assert!((f.mean_weight[0] - 0.9).abs() < 1e-5, "{f}");
    }
    let rr = reciprocity(&l, 2000, 3, 1e-4);
    assert!(rr.passed(), "{rr}");
}

#[test]
fn ggx_pdf_off_by_ten_percent_roughness_is_rejected() {
    // Sampled with α = 0.20, pdf claims α = 0.22.
    let b = Mismatched {
        sampler: spec(0.20),
        claimed: spec(0.22),
    };
    let wo = wo_at(0.8, 0.3);
    let r = chi_square(&b, wo, &cfg(21));
    eprintln!("negative control (GGX 0.20 sampled, 0.22 in pdf): {r}");
    assert!(!r.passed(), "negative control accepted: {r}");
    // The same lobe with matching roughness is accepted.
    let ok = chi_square(&spec(0.20), wo, &cfg(22));
    assert!(ok.passed(), "{ok}");
}

#[test]
fn albedo_above_one_fails_the_furnace() {
    let l = Lambert {
        albedo: Vec3::splat(1.02),
    };
    let f = furnace(&l, wo_at(0.5, 1.0), &FurnaceConfig::default());
    eprintln!("negative control (albedo 1.02): {f}");
    assert!(!f.energy_ok(), "albedo 1.02 accepted: {f}");
    assert!(f.pdf_integral_ok() && f.consistent(), "{f}");
    let ok = Lambert {
        albedo: Vec3::splat(1.0),
    };
    assert!(furnace(&ok, wo_at(0.5, 1.0), &FurnaceConfig::default()).energy_ok());
}

#[test]
fn delta_lobes_are_discrete_outcomes() {
    let wo = wo_at(0.6, 2.0);
    let good = MirrorMix {
        albedo: 0.8,
        p_mirror: 0.3,
        claimed: 0.3,
    };
    let r = chi_square(&good, wo, &cfg(31));
    assert!(r.passed() && r.delta_atoms == 1, "{r}");
    let f = furnace(&good, wo, &FurnaceConfig::default());
    assert!(f.passed(), "{f}");
    assert!((f.delta_fraction - 0.3).abs() < 0.01, "{f}");
    // Reporting 0.33 for a lobe chosen 30 % of the time is caught.
    let bad = MirrorMix {
        albedo: 0.8,
        p_mirror: 0.3,
        claimed: 0.33,
    };
    let r = chi_square(&bad, wo, &cfg(32));
    eprintln!("negative control (delta probability 0.33 reported, 0.30 used): {r}");
    assert!(!r.passed(), "{r}");
}

#[test]
fn non_reciprocal_bsdf_is_caught() {
    // Scale f by (1 + wo_z): visibly not symmetric.
    struct Skewed;
    impl Bsdf for Skewed {
        fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
            if wo.z * wi.z > 0.0 {
                Vec3::splat((1.0 + 0.05 * wo.z.abs()) * wi.z.abs() / std::f32::consts::PI * 0.9)
            } else {
                Vec3::ZERO
            }
        }
        fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f32 {
            0.0
        }
        fn sample(&self, _wo: Vec3, _uc: f32, _u: Vec2) -> Option<BsdfSample> {
            None
        }
    }
    let r = reciprocity(&Skewed, 2000, 5, 1e-3);
    assert!(!r.passed(), "{r}");
}

/// A pdf with a jump on the cone `z = z_e`: density `a` below, `4a` above (normalised to 1).
struct Jump {
    z_e: f32,
}

impl Jump {
    fn a(&self) -> f64 {
        let ze = self.z_e as f64;
        1.0 / (2.0 * std::f64::consts::PI * ((ze + 1.0) + 4.0 * (1.0 - ze)))
    }
}

impl Bsdf for Jump {
    fn eval(&self, _wo: Vec3, wi: Vec3) -> Vec3 {
        Vec3::splat(self.pdf(Vec3::Z, wi))
    }
    fn pdf(&self, _wo: Vec3, wi: Vec3) -> f32 {
        let a = self.a() as f32;
        if wi.z > self.z_e { 4.0 * a } else { a }
    }
    fn sample(&self, _wo: Vec3, _uc: f32, _u: Vec2) -> Option<BsdfSample> {
        None
    }
}

/// The pdf quadrature integrates a jump lying in a thin sliver next to a cell boundary (no
/// quadrature node of the cell reaches it; the edge probes do, and force refinement): without
/// them the whole sliver was missed (−2.34e-4 of mass at 4e-4 from the boundary, −5.86e-5 at
/// 1e-4), which is how a grazing rough-dielectric cut-off failed the chi-square at 50 `cos`
/// bins. What is left is the Gauss–Legendre error of a step inside the finest rectangle.
#[test]
fn pdf_quadrature_resolves_a_jump_next_to_a_cell_boundary() {
    // 50 cos bins: boundaries at z = −1 + 0.04 k; put the jump 4e-4 and 1e-4 on either side of
    // the boundary at z = −0.04, and one in the middle of a cell.
    for z_e in [-0.0404f32, -0.0401, -0.0399, -0.0396, -0.02] {
        let j = Jump { z_e };
        let cells = crate::testing::integrate_pdf_cells(&j, Vec3::Z, 50, 101, 4_000_000);
        let err = cells.iter().sum::<f64>() - 1.0;
        // Mass of the jump's sliver between z_e and the nearest cell boundary.
        let gap = (z_e as f64 - (z_e as f64 / 0.04).round() * 0.04).abs();
        let sliver = 3.0 * j.a() * std::f64::consts::TAU * gap;
        eprintln!("z_e {z_e}: ∫ pdf − 1 = {err:.2e} (sliver mass {sliver:.2e})");
        let bound = if gap > 0.01 {
            1e-6
        } else {
            0.25 * sliver + 1e-7
        };
        assert!(err.abs() <= bound, "z_e {z_e}: ∫ pdf − 1 = {err}");
    }
}

/// A Lambertian that returns no direction for `u_x < 0.1` although its pdf integrates to 1.
struct Dropping(Lambert);

impl Bsdf for Dropping {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.0.eval(wo, wi)
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.0.pdf(wo, wi)
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if u.x < 0.1 {
            None
        } else {
            self.0.sample(wo, uc, u)
        }
    }
}

/// Reports say what happened in words: samples that returned no direction where the pdf leaves
/// no room for failures are counted as such (not as zero-pdf hits), the verdict is printed, and
/// no outcome is printed as a sentinel number.
#[test]
fn reports_name_what_happened() {
    let b = Dropping(Lambert {
        albedo: Vec3::splat(0.5),
    });
    let wo = wo_at(0.7, 0.3);
    let r = chi_square(
        &b,
        wo,
        &ChiSquareConfig {
            samples: 100_000,
            tests: TESTS,
            ..ChiSquareConfig::default()
        },
    );
    let text = r.to_string();
    assert!(!r.passed(), "{text}");
    // ∫pdf rounds to just below 1: the failures are an outcome of (tiny) expected count, pooled.
    assert!(r.zero_pdf_hits == 0 && r.failures > 9_000, "{text}");
    assert!(
        matches!(
            r.worst_cell.0,
            Outcome::NoDirection | Outcome::Pool { no_direction: true }
        ),
        "{text}"
    );
    assert!(
        text.contains("FAILED") && text.contains("returned no direction"),
        "{text}"
    );
    assert!(!text.contains(&usize::MAX.to_string()), "{text}");
    assert!(!text.contains(&(usize::MAX - 1).to_string()), "{text}");
    assert_eq!(
        Outcome::Pool {
            no_direction: false
        }
        .to_string(),
        "pool of cells with fewer than 5 expected samples"
    );
    assert_eq!(
        Outcome::NoDirection.to_string(),
        "sample returned no direction"
    );
    // The furnace names each check's verdict: ∫pdf = 1 against 90 % of samples with a direction.
    let f = furnace(&b, wo, &FurnaceConfig::default());
    let text = f.to_string();
    assert!(
        !f.pdf_integral_ok() && f.energy_ok() && f.consistent(),
        "{text}"
    );
    assert!(
        text.contains("energy ok") && text.contains("pdf integral FAILED"),
        "{text}"
    );
    assert!(
        text.contains("consistency ok") && text.contains("returned no direction"),
        "{text}"
    );
}
