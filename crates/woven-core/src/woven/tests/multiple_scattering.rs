//! The multiple-scattering lobe (docs/model.md §5.12): the forward table bounds the forward
//! pair's albedo from below, the lobe returns what the double layer removes from white yarns
//! (and no more), and it is a material switch that leaves the paper's model untouched when off.
//! Chi-square, furnace, `∫ pdf` and reciprocity with the lobe on are in `resolved_bsdf.rs`
//! (half of its random materials have it).

use super::white_furnace::{albedo, dir};
use crate::bsdf::Bsdf;
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::params::{CombineMode, YarnAppearance};
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::pattern::{Face, WeavePattern};
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::Resolved;
use glam::{Vec2, Vec3};

/// `P̂(wo)` never exceeds the forward specular pair's albedo: the far-side albedo of a
/// BYSDF without body lobes (`β = 1`, or black body lobes in the additive mode, where the far
/// side carries `1 − m_r` of the pair) at `τ_S = 1` in the fibre frame, by 40 000 samples, over
/// random roughnesses, indices and both modes, at random `cos θ` and azimuths.
#[test]
fn forward_table_is_a_lower_bound() {
    let mut rng = Pcg32::new(0x5eed_0ff0, 1);
    let mut worst = f64::INFINITY;
    for case in 0..12 {
        let mode = if case % 3 == 2 {
            CombineMode::Additive
        } else {
            CombineMode::Normalized
        };
        let app = YarnAppearance {
            eta: rng.range(1.2, 2.0),
            spec_roughness: Vec2::new(rng.range(0.05, 1.0), rng.range(0.05, 1.0)),
            trans_roughness: rng.range(0.05, 1.0),
            spec_colour: Vec3::ONE,
            trans_colour: Vec3::ONE,
            body_reflection: Vec3::ZERO,
            body_transmission: Vec3::ZERO,
            beta: 1.0,
            ..YarnAppearance::default()
        };
        let share = match mode {
            CombineMode::Normalized => 1.0,
            CombineMode::Additive => 1.0 - app.m_r as f64,
        };
        let lobes = FamilyLobes::new(&app, mode).unwrap();
        let table = lobes.forward_table();
        let bsdf = YarnBsdf {
            lobes: &lobes,
            frame: Frame::from_normal(Vec3::Z),
            ng: Vec3::Z,
            tau_s: 1.0,
            tau_b: 1.0,
            ao: 1.0,
        };
        for _ in 0..4 {
            let wo = dir(rng.range(0.05, 1.0), rng.range(0.0, std::f32::consts::TAU));
            let n = 40_000;
            let mut far = 0.0f64;
            for _ in 0..n {
                if let Some(s) = bsdf.sample(wo, rng.f32(), rng.vec2())
                    && s.wi.z < 0.0
                {
                    far += s.weight.x as f64;
                }
            }
            let p = far / n as f64 / share;
            let lo = table.at(wo) as f64;
            // The sampled estimate's own noise (weights ≤ ~2 here) is below 0.01.
            assert!(
                lo <= p + 0.01,
                "case {case}: P̂ {lo:.4} > P {p:.4} at {wo:?}"
            );
            worst = worst.min(p - lo);
        }
    }
    eprintln!("smallest P − P̂ over 48 directions: {worst:.4}");
}

/// White yarns that absorb nothing but lie in a double layer (`σ > 0`, so `τ < 1`): without the
/// lobe the yarn point loses the forward light the other layer takes; with it, most of that
/// light comes back, and never more than was lost: the albedo with the lobe lies between the
/// one without and the one of the same point with `τ = 1`, and returns at least 80 % of the
/// loss (what it cannot return is the slack of its lower bounds: `P̂`, and `R̄ + T̄ < 1` from
/// the specular pair's bounds).
#[test]
fn white_double_layer_loss_comes_back() {
    let white = YarnAppearance {
        spec_colour: Vec3::ONE,
        trans_colour: Vec3::ONE,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        sigma_spec_r: 6.0,
        sigma_body_r: 2.0,
        ao_floor_ply: 1.0,
        ao_floor_fibre: 1.0,
        ..YarnAppearance::default()
    };
    let build = |sigma: bool, ms: bool| {
        let mut p = WovenParams::new(WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(), 1.0, 1.0);
        let mut a = white;
        if !sigma {
            a.sigma_spec_r = 0.0;
            a.sigma_body_r = 0.0;
        }
        p.warp.appearance = a;
        p.weft.appearance = a;
        p.shadowing = false;
        p.multiple_scattering = ms;
        WovenMaterial::new(p).unwrap()
    };
    let (lossy, back, lossless) = (build(true, false), build(true, true), build(false, false));
    let mut rng = Pcg32::new(7, 1);
    let (mut lost, mut returned, mut points) = (0.0f64, 0.0f64, 0);
    for i in 0..24 {
        let uv = Vec2::new(rng.f32(), rng.f32());
        let wo = dir(
            [0.95, 0.6, 0.3][i % 3],
            rng.range(0.0, std::f32::consts::TAU),
        );
        let p = MeshPoint::flat(uv, 1.0, 1.0);
        let (Resolved::Yarn(a), Resolved::Yarn(b), Resolved::Yarn(c)) = (
            lossy.resolve(&p, wo),
            back.resolve(&p, wo),
            lossless.resolve(&p, wo),
        ) else {
            continue;
        };
        let n = 60_000;
        let (ea, eb, ec) = (
            albedo(&a, wo, &mut Pcg32::new(i as u64, 2), n),
            albedo(&b, wo, &mut Pcg32::new(i as u64, 3), n),
            albedo(&c, wo, &mut Pcg32::new(i as u64, 4), n),
        );
        let tol = 0.01;
        assert!(
            eb <= ec + tol,
            "point {i}: with the lobe {eb:.4} > lossless {ec:.4}"
        );
        assert!(
            eb + tol >= ea,
            "point {i}: with the lobe {eb:.4} < without {ea:.4}"
        );
        assert!(eb <= 1.0 + tol, "point {i}: albedo {eb:.4} > 1");
        lost += ec - ea;
        returned += eb - ea;
        points += 1;
    }
    assert!(points >= 16, "only {points} yarn points");
    let frac = returned / lost;
    eprintln!(
        "lost {lost:.3}, returned {returned:.3} ({:.1} %)",
        100.0 * frac
    );
    assert!(
        lost > 0.5,
        "the double layer removed only {lost:.3} over {points} points"
    );
    assert!(
        (0.8..=1.02).contains(&frac),
        "returned {:.1} % of the loss",
        100.0 * frac
    );
}

/// With the lobe on, a point without double-layer loss (`τ = 1`: σ = 0) evaluates bit for bit
/// as with it off; with loss (the default σ), no value decreases and most increase.
#[test]
fn without_loss_the_lobe_changes_nothing_and_with_loss_it_only_adds() {
    let mut p = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
    let off = WovenMaterial::new(p.clone()).unwrap();
    p.multiple_scattering = true;
    let on = WovenMaterial::new(p.clone()).unwrap();
    let mut p0 = p.clone();
    p0.warp.appearance.sigma_spec_r = 0.0;
    p0.warp.appearance.sigma_body_r = 0.0;
    p0.weft.appearance = p0.warp.appearance;
    let on0 = WovenMaterial::new(p0.clone()).unwrap();
    p0.multiple_scattering = false;
    let off0 = WovenMaterial::new(p0).unwrap();
    let mut rng = Pcg32::new(3, 1);
    let mut brighter = 0;
    for _ in 0..64 {
        let mp = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let wo = dir(rng.range(0.1, 1.0), rng.range(0.0, 6.0));
        let wi = dir(rng.range(-1.0, 1.0), rng.range(0.0, 6.0));
        if let (Resolved::Yarn(a), Resolved::Yarn(b)) =
            (off0.resolve(&mp, wo), on0.resolve(&mp, wo))
        {
            assert_eq!(a.eval(wo, wi).to_array(), b.eval(wo, wi).to_array());
            assert_eq!(a.pdf(wo, wi).to_bits(), b.pdf(wo, wi).to_bits());
        }
        if let (Resolved::Yarn(a), Resolved::Yarn(b)) = (off.resolve(&mp, wo), on.resolve(&mp, wo))
        {
            let (fa, fb) = (a.eval(wo, wi), b.eval(wo, wi));
            assert!(fb.cmpge(fa).all(), "{fb:?} < {fa:?}");
            if fb.x > fa.x {
                brighter += 1;
            }
        }
    }
    assert!(brighter > 16, "only {brighter} of 64 evaluations changed");
}
