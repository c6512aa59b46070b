//! The explicit-yarn shading (`reference::shading`, docs/model.md §5.11, §5.5 explicit version)
//! through the woven-core BSDF harness: chi-square of `sample` against `pdf`, white furnace
//! (energy ≤ 1 with absorption off), `∫ pdf` = accepted fraction, `weight = eval/pdf`, for entry
//! (`wo_z > 0`) and exit (`wo_z < 0`) vertices over random parameters and directions; the
//! smooth-interface limits (Fresnel, total internal reflection); Beer–Lambert per exit lobe;
//! reciprocity of the reflection lobes and the generalised relation of the refraction; the
//! tangents stored in the tube mesh; a slab traced end to end with entry and exit vertices.

use crate::bsdf::Bsdf;
use crate::bsdf::BsdfSample;
use crate::bysdf::fresnel::fresnel_dielectric;
use crate::bysdf::params::YarnAppearance;
use crate::reference::TubeParams;
use crate::reference::TubeSet;
use crate::reference::shading::ExplicitYarnShading;
use crate::reference::shading::tube_frame;
use crate::testing::ChiSquareConfig;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::chi_square;
use crate::testing::furnace;
use crate::testing::reciprocity;
use crate::weave::hit::YarnFamily;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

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

/// The refraction pdf jumps to 0 where the generalised half vector `η_o wo + η_i wi` becomes
/// horizontal (beyond it the microfacet would face down): at `wi_z = −wo_z/η` for an entry,
/// `wi_z = η |wo_z|` for an exit (when `< 1`). A real discontinuity of the pdf.
fn refraction_edge(wo: Vec3, eta: f32) -> f32 {
    if wo.z > 0.0 { -wo.z / eta } else { eta * -wo.z }
}

/// `cos θ` cell count (≥ 50) that puts `edge` at least a quarter cell from a cell boundary: the
/// harness's adaptive quadrature does not resolve a jump lying in a sliver ~1e-3 wide next to a
/// boundary (measured: 3.3e-4 of pdf mass missed, p = 1e-54 with 4e6 samples at 50 cells, p ≥ 0.39
/// at 49, 51 and 53 cells for the same wo). Even inside a cell the jump costs some accuracy: at
/// one grazing entry here the harness integrates the refraction pdf to 0.87879, a 4000 × 2000
/// midpoint grid to 0.87737, and 8e6 samples give 0.87752 (the smallest p-value of this test,
/// 1.7e-3, comes from that excess in the failure bin).
/// Even counts only, so that the reflection / transmission boundary `z = 0` stays a cell edge.
fn cos_bins_clear_of(edge: f32) -> usize {
    (50..=70)
        .step_by(2)
        .find(|&n| {
            let x = (edge as f64 + 1.0) * 0.5 * n as f64;
            let f = x - x.floor();
            f.min(1.0 - f) > 0.25
        })
        .unwrap_or(50)
}

#[test]
fn chi_square_entry_and_exit() {
    let mut rng = Pcg32::new(2024, 5);
    let tests = 2 * CHI_PER_SIDE;
    let mut worst_p = 1.0f64;
    for i in 0..tests {
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        let p = random_appearance(&mut rng, i % 3 == 0);
        let radius = rng.range(0.1, 2.0);
        let sh = ExplicitYarnShading::new(&p, radius).unwrap();
        let d = rng.range(0.0, 2.0 * radius);
        let bsdf = sh.at(d);
        let wo = random_dir(&mut rng, side, i / 2);
        let cfg = ChiSquareConfig {
            tests,
            seed: 100 + i as u64,
            cos_bins: cos_bins_clear_of(refraction_edge(wo, p.eta)),
            ..ChiSquareConfig::default()
        };
        let r = chi_square(&bsdf, wo, &cfg);
        eprintln!("{} {r}", if side > 0.0 { "entry" } else { "exit " });
        assert!(r.passed(), "{p:?}\nd = {d}, R = {radius}\n{r}");
        worst_p = worst_p.min(r.p_value);
    }
    eprintln!("{tests} chi-square tests, smallest p-value {worst_p:.3e}");
}

#[test]
fn furnace_energy_pdf_and_weights() {
    let mut rng = Pcg32::new(77, 1);
    let cfg = |seed| FurnaceConfig {
        samples: 40_000,
        seed,
        cos_bins: 20,
        phi_bins: 40,
    };
    let (mut max_entry, mut max_exit) = (0.0f64, 0.0f64);
    for i in 0..80 {
        let white = i % 2 == 0;
        let p = random_appearance(&mut rng, white);
        let sh = ExplicitYarnShading::new(&p, rng.range(0.1, 2.0)).unwrap();
        let bsdf = sh.at(rng.range(0.0, 3.0));
        for side in [1.0f32, -1.0] {
            let wo = random_dir(&mut rng, side, i);
            let f = furnace(&bsdf, wo, &cfg(i as u64));
            assert!(f.passed(), "{p:?}\n{f}");
            if white {
                let m = f.mean_weight.iter().cloned().fold(0.0, f64::max);
                if side > 0.0 {
                    max_entry = max_entry.max(m);
                } else {
                    max_exit = max_exit.max(m);
                }
            }
        }
    }
    eprintln!(
        "80 random parameter sets × 2 sides: max white albedo entry {max_entry:.4}, exit {max_exit:.4}"
    );
}

/// Mean weight of the samples landing on each side: `(reflected, transmitted)` albedos.
fn split_albedo<B: Bsdf>(b: &B, wo: Vec3, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Pcg32::new(seed, 3);
    let (mut r, mut t) = (0.0f64, 0.0f64);
    for _ in 0..n {
        if let Some(BsdfSample { wi, weight, .. }) = b.sample(wo, rng.f32(), rng.vec2()) {
            if wi.z * wo.z > 0.0 {
                r += weight.x as f64;
            } else {
                t += weight.x as f64;
            }
        }
    }
    (r / n as f64, t / n as f64)
}

fn glass(alpha: f32, eta: f32) -> YarnAppearance {
    YarnAppearance {
        eta,
        spec_colour: Vec3::ONE,
        spec_roughness: Vec2::splat(alpha),
        trans_colour: Vec3::ONE,
        trans_roughness: alpha,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        m_r: 0.5,
        beta: 1.0,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ..YarnAppearance::default()
    }
}

/// Near-smooth (`α = 0.05`), pure specular (`β = 1`): the entry splits as `F : 1 − F`, the exit
/// from inside as `F(1/η) : 1 − F(1/η)` with total internal reflection beyond the critical
/// angle (the importance-form refraction keeps no `η²` factor, see the module docs).
#[test]
fn smooth_limit_fresnel_and_total_internal_reflection() {
    let eta = 1.5;
    let sh = ExplicitYarnShading::new(&glass(0.05, eta), 1.0).unwrap();
    let b = sh.at(0.7);
    // Exit angles stay clear of the critical angle (41.8°), where the rough lobe straddles it.
    for (k, &deg) in [0.0f32, 15.0, 30.0, 55.0, 70.0].iter().enumerate() {
        let th = deg.to_radians();
        for side in [1.0f32, -1.0] {
            let wo = Vec3::new(th.sin(), 0.0, side * th.cos());
            let (r, t) = split_albedo(&b, wo, 200_000, k as u64);
            let f = fresnel_dielectric(th.cos(), if side > 0.0 { eta } else { 1.0 / eta });
            eprintln!(
                "{} θ = {deg:>4}°: reflected {r:.4} (F = {f:.4}), transmitted {t:.4} (1 − F = {:.4})",
                if side > 0.0 { "entry" } else { "exit " },
                1.0 - f
            );
            // Rough-surface shadowing costs a little near grazing; otherwise the split is Fresnel's.
            let tol = 0.02 + 0.03 * (deg as f64 / 75.0);
            assert!((r - f as f64).abs() < tol, "{side} {deg}: {r} vs F {f}");
            assert!(
                (t - (1.0 - f) as f64).abs() < tol,
                "{side} {deg}: {t} vs {}",
                1.0 - f
            );
        }
    }
    // Well beyond the critical angle (41.8°) only the GGX tail leaves.
    let th = 70f32.to_radians();
    let (r, t) = split_albedo(&b, Vec3::new(th.sin(), 0.0, -th.cos()), 100_000, 9);
    assert!(
        t < 5e-3 && r > 0.97,
        "TIR at 70°: reflected {r}, transmitted {t}"
    );
}

/// `exp(−σ_S d)` on the exit's specular lobe, `exp(−σ_B d)` on its body lobe; none at the entry.
#[test]
fn beer_lambert_per_exit_lobe() {
    let mut rng = Pcg32::new(5, 5);
    let radius = 0.4;
    for case in 0..3 {
        let mut p = random_appearance(&mut rng, false);
        p.sigma_spec_r = 8.0;
        p.sigma_body_r = 1.5;
        match case {
            0 => p.beta = 1.0,
            1 => {
                p.beta = 0.0;
                p.m_r = 0.0;
            }
            _ => {}
        }
        let sh = ExplicitYarnShading::new(&p, radius).unwrap();
        let (ss, sb) = sh.sigma();
        assert!((ss - 8.0 / radius).abs() < 1e-4 && (sb - 1.5 / radius).abs() < 1e-4);
        let d = 0.3f32;
        let (b0, bd) = (sh.at(0.0), sh.at(d));
        let (es, eb) = bd.attenuation();
        assert!((es - (-ss * d).exp()).abs() < 1e-6 && (eb - (-sb * d).exp()).abs() < 1e-6);
        for _ in 0..2000 {
            let wo = random_dir(&mut rng, -1.0, 2);
            let wi = rng.sphere();
            let (f0, fd) = (b0.eval(wo, wi), bd.eval(wo, wi));
            let expect = match case {
                0 => f0 * es,
                1 => f0 * eb,
                _ => continue,
            };
            assert!(
                (fd - expect).abs().max_element() <= 1e-5 * (1.0 + f0.max_element()),
                "case {case}: {fd} vs {expect}"
            );
            // Entry vertices ignore the distance.
            let wo_e = Vec3::new(wo.x, wo.y, -wo.z);
            assert_eq!(b0.eval(wo_e, wi), bd.eval(wo_e, wi));
        }
        if case == 2 {
            // Mixed: the attenuated albedo lies between the two pure attenuations.
            let wo = Vec3::new(0.3, 0.1, -0.95).normalize();
            let a0 = furnace(&b0, wo, &FurnaceConfig::default()).mean_weight[1];
            let ad = furnace(&bd, wo, &FurnaceConfig::default()).mean_weight[1];
            assert!(
                ad < a0 * eb as f64 + 1e-3 && ad > a0 * es as f64 - 1e-3,
                "{a0} {ad}"
            );
        }
    }
}

/// Only same-side pairs (reflection at the entry, internal reflection at the exit).
struct ReflectionOnly<B>(B);

impl<B: Bsdf> Bsdf for ReflectionOnly<B> {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z * wi.z > 0.0 {
            self.0.eval(wo, wi)
        } else {
            Vec3::ZERO
        }
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.0.pdf(wo, wi)
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.0.sample(wo, uc, u)
    }
}

#[test]
fn reflection_is_reciprocal_refraction_obeys_the_eta_relation() {
    let mut rng = Pcg32::new(31, 7);
    let mut worst = 0.0f64;
    for i in 0..20 {
        let p = random_appearance(&mut rng, false);
        let sh = ExplicitYarnShading::new(&p, 1.0).unwrap();
        let r = reciprocity(&ReflectionOnly(sh.at(0.5)), 20_000, i, 2e-3);
        assert!(r.passed(), "{p:?}\n{r}");
        worst = worst.max(r.max_rel_error);
    }
    eprintln!("reflection lobes, 20 parameter sets: max reciprocity error {worst:.2e}");

    // Where the entry and exit refractions are the same dielectric (β = 1, colours 1, one
    // isotropic roughness, no absorption): f(wo, wi)/η_i² = f(wi, wo)/η_o², and so *not*
    // f(wo, wi) = f(wi, wo) (refraction is non-reciprocal, docs/model.md §5.5).
    let (mut worst, mut nonzero) = (0.0f64, 0);
    for i in 0..6 {
        let eta = rng.range(1.2, 2.0);
        let sh = ExplicitYarnShading::new(&glass(rng.range(0.1, 0.8), eta), 1.0).unwrap();
        let b = sh.at(0.0);
        for _ in 0..5000 {
            let wo = random_dir(&mut rng, 1.0, i + 2);
            let wi = random_dir(&mut rng, -1.0, i + 2);
            let a = b.eval(wo, wi) / wi.z.abs(); // η_o = 1, η_i = η
            let c = b.eval(wi, wo) / wo.z.abs();
            if a.x < 1e-4 && c.x < 1e-4 {
                continue;
            }
            nonzero += 1;
            let rel = ((a.x / (eta * eta)) as f64 - c.x as f64).abs() / (c.x as f64).max(1e-6);
            worst = worst.max(rel);
            assert!(
                ((a.x - c.x) / c.x).abs() > 0.1,
                "should not be reciprocal: {a} {c}"
            );
        }
    }
    eprintln!("refraction, {nonzero} pairs: max error of f/η_i² = f'/η_o²: {worst:.2e}");
    assert!(nonzero > 1000 && worst < 2e-3, "{worst}");
}

#[test]
fn mesh_tangents_give_tube_frames() {
    let tubes = TubeSet::new(&WeavePattern::plain(), TubeParams::unit_cells(0.4)).unwrap();
    let mesh = tubes.tessellate(1, 1, 6, 8).unwrap();
    assert_eq!(mesh.tangents.len(), mesh.positions.len());
    for (k, (&n, &t)) in mesh.normals.iter().zip(&mesh.tangents).enumerate() {
        assert!(
            (t.length() - 1.0).abs() < 1e-5 && t.dot(n).abs() < 1e-5,
            "{k}: {n} {t}"
        );
        let f = tube_frame(n, t);
        assert!(
            (f.n - n).length() < 1e-6 && f.b.dot(t).abs() > 1.0 - 1e-5,
            "{k}"
        );
    }
    // On the wall of the first tube (warp 0: 6 rings per cell + 1, 8 vertices each) the stored
    // tangent is the centreline's, (1, 0, h') normalised.
    let wall = (6 * 2 + 1) * 8;
    for k in 0..wall {
        let xi = (k / 8) as f64 / 6.0;
        let (_, slope) = tubes.centreline(YarnFamily::Warp, 0, xi);
        let t = Vec3::new(1.0, 0.0, slope as f32).normalize();
        assert!(
            mesh.tangents[k].dot(t) > 1.0 - 1e-5,
            "{k}: {} vs {t}",
            mesh.tangents[k]
        );
    }
    let hit = tubes
        .intersect(Vec3::new(0.3, 0.5, 3.0), Vec3::new(0.0, 0.0, -1.0), 10.0)
        .unwrap();
    let sh = ExplicitYarnShading::for_family(&YarnAppearance::default(), &tubes, hit.family);
    assert!(sh.is_ok());
}

/// End to end: a near-smooth slab of thickness 1 traced with entry and exit vertices (the
/// renderer recipe of the module docs: side from `wo·n`, distance = segment length, internal
/// reflections as further exits). At normal incidence the slab's reflectance and transmittance
/// with all internal bounces are `R = F + (1 − F)² F t² / (1 − F² t²)`, `T = (1 − F)² t / (1 − F² t²)`,
/// `t = exp(−σ)`: the importance-form refraction's missing `η²` factors cancel between entry and
/// exit, as claimed.
#[test]
fn slab_entry_exit_paths_match_the_closed_form() {
    let eta = 1.5;
    for sigma in [0.0f32, 0.7] {
        let p = YarnAppearance {
            sigma_spec_r: sigma,
            ..glass(0.05, eta)
        };
        let sh = ExplicitYarnShading::new(&p, 1.0).unwrap();
        let mut rng = Pcg32::new(11, 4);
        let n = 200_000;
        let (mut r_sum, mut t_sum) = (0.0f64, 0.0f64);
        for _ in 0..n {
            // World slab z ∈ [−1, 0]; top normal +z, bottom normal −z; camera ray going down.
            let mut dir = Vec3::new(0.0, 0.0, -1.0);
            let mut z = 0.0f32; // current vertex on the top face
            let mut dist = 0.0f32;
            let mut beta = 1.0f32;
            for _bounce in 0..64 {
                let n_out = if z == 0.0 { Vec3::Z } else { -Vec3::Z };
                let frame = tube_frame(n_out, Vec3::X);
                let wo = frame.to_local(-dir);
                let Some(s) = sh.at(dist).sample(wo, rng.f32(), rng.vec2()) else {
                    break;
                };
                beta *= s.weight.x;
                let wi = frame.to_world(s.wi);
                if s.wi.z > 0.0 {
                    // Leaves the slab through this face.
                    if z == 0.0 {
                        r_sum += beta as f64;
                    } else {
                        t_sum += beta as f64;
                    }
                    break;
                }
                // Inside: go to the other face.
                dist = 1.0 / wi.z.abs();
                z = if z == 0.0 { -1.0 } else { 0.0 };
                dir = wi;
            }
        }
        let (r, t) = (r_sum / n as f64, t_sum / n as f64);
        let f = fresnel_dielectric(1.0, eta) as f64;
        let a = (-sigma as f64).exp();
        let r_ref = f + (1.0 - f).powi(2) * f * a * a / (1.0 - f * f * a * a);
        let t_ref = (1.0 - f).powi(2) * a / (1.0 - f * f * a * a);
        eprintln!("slab σ = {sigma}: R {r:.4} (closed form {r_ref:.4}), T {t:.4} ({t_ref:.4})");
        assert!(
            (r - r_ref).abs() < 0.01 && (t - t_ref).abs() < 0.01,
            "{r} {t}"
        );
    }
}

#[test]
fn ao_scales_the_body_lobe_alone_and_keeps_the_harness() {
    // The faithful reference's AO factor multiplies the body lobe of each vertex (the entry's
    // body reflection, the exit's body transmission), a part of the BSDF: `eval` is affine in
    // it, `f(S) = f(0) + S (f(1) − f(0))`; the sampler keeps matching the pdf and the vertex
    // passes the furnace at any S.
    let mut rng = Pcg32::new(91, 4);
    let tests = 8;
    for i in 0..tests {
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        let p = random_appearance(&mut rng, i % 3 == 0);
        let radius = rng.range(0.1, 2.0);
        let sh = ExplicitYarnShading::new(&p, radius).unwrap();
        let d = rng.range(0.0, 2.0 * radius);
        let ao = rng.range(0.05, 1.0);
        let (b0, b1, bs) = (
            sh.at(d).with_ao(0.0),
            sh.at(d).with_ao(1.0),
            sh.at(d).with_ao(ao),
        );
        assert_eq!(bs.ao(), ao);
        let wo = random_dir(&mut rng, side, i);
        for k in 0..200 {
            let wi = random_dir(&mut rng, if k % 2 == 0 { 1.0 } else { -1.0 }, k);
            let (f0, f1, fs) = (b0.eval(wo, wi), b1.eval(wo, wi), bs.eval(wo, wi));
            let want = f0 + (f1 - f0) * ao;
            assert!(
                (fs - want).abs().max_element() <= 1e-5 * (1.0 + f1.max_element()),
                "S = {ao}: {fs} vs {want}"
            );
        }
        let cfg = ChiSquareConfig {
            tests,
            seed: 700 + i as u64,
            cos_bins: cos_bins_clear_of(refraction_edge(wo, p.eta)),
            ..ChiSquareConfig::default()
        };
        let r = chi_square(&bs, wo, &cfg);
        assert!(r.passed(), "S = {ao}\n{p:?}\n{r}");
        let f = furnace(
            &bs,
            wo,
            &FurnaceConfig {
                samples: 40_000,
                seed: 800 + i as u64,
                cos_bins: 20,
                phi_bins: 40,
            },
        );
        assert!(f.passed(), "S = {ao}\n{p:?}\n{f}");
    }
}
