//! Render-level check of the texture quantisation (docs/model.md §4.3 storage, paper §4.2): the
//! difference between the `f32` and the quantised render must stay below a quarter of the Monte
//! Carlo noise.
//!
//! Scene: a close-up of a plain weave (two yarns across the frame, 48 × 48 pixels, fibre detail
//! on, ply/fibre AO on) under a low directional light (34° elevation), so that the fibre
//! normals and the AO show. Renders, all with the same settings:
//! * `Q`: quantised textures (the default, 16-bit `δ`, 8-bit AO), seed `s₀`;
//! * `F₀ … F₇`: `f32` textures, seeds `s₀ … s₇` (`F₀` uses the same random numbers as `Q`).
//!
//! Criterion, with `d_p = Q_p − F₀,p` the per-pixel difference and `σ_p` the sample standard
//! deviation of pixel `p` (luminance) over the eight independent renders `F_k` (the Monte Carlo
//! noise of one render in that pixel), and `σ_mean` the standard deviation of the image-mean
//! luminance over the `F_k` (the noise of one render's mean):
//! 1. **RMS**: `sqrt(mean_p (d_p / σ_p)²) < 0.25` over pixels with `σ_p > 0` (pixels with
//!    `σ_p = 0` must have `d_p = 0` to within 1e-6 · the image mean);
//! 2. **mean**: `|mean_p d_p| < 0.25 σ_mean` (no systematic shift of the brightness).
//!
//! `σ_p` from eight renders scatters by ≈ 25 % and `E[1/σ̂²] ≈ 1.4/σ²` for seven degrees of
//! freedom, so criterion 1 errs on the strict side.
//!
//! The check can fail: the same criterion applied to a deliberately coarse quantisation (4-bit
//! `δ`, 4-bit AO) must fail. The test also prints the criterion for 10-, 8- and 6-bit `δ`.

use glam::{Affine3A, Vec3};
use std::sync::Arc;
use woven_core::TexturePrecision;
use woven_core::WeavePattern;
use woven_core::{WovenMaterial, WovenParams};
use woven_render::*;

const W: u32 = 48;
const SPP: u32 = 8;
const RUNS: usize = 8;

fn scene(precision: TexturePrecision) -> Scene {
    let mut p = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
    p.weave.radius_warp = 0.45;
    p.weave.radius_weft = 0.45;
    p.warp.fibre.precision = precision;
    p.weft.fibre.precision = precision;
    // Cheaper AO bake (the test is about the lookup, not the AO estimate).
    p.warp.fibre.ao_rays = 64;
    p.weft.fibre.ao_rays = 64;
    let cloth = Arc::new(WovenMaterial::new(p).expect("woven params"));
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(2.0, 2.0, 1, 1).unwrap());
    let m = b.add_material(Material::Woven(cloth));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    b.add_light(Light::Directional {
        to_light: Vec3::new(0.75, 0.3, 0.55),
        irradiance: Vec3::splat(4.0),
        angular_radius_degrees: 0.0,
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.05)));
    // Two yarn spacings (2 / 16 each) across, seen from 30° off the normal.
    b.set_camera(Camera::Orthographic {
        look_at: LookAt {
            eye: Vec3::new(0.0, -1.5, 2.6),
            target: Vec3::new(0.03, 0.02, 0.0),
            up: Vec3::Y,
        },
        height: 0.25,
    });
    b.build().unwrap()
}

fn luminance(scene: &Scene, seed: u64) -> Vec<f64> {
    let s = RenderSettings {
        width: W,
        height: W,
        spp: SPP,
        max_depth: 3,
        seed,
        threads: Some(2),
        ..RenderSettings::default()
    };
    let out = render(scene, &s, &RenderControl::default()).unwrap();
    out.film
        .beauty
        .iter()
        .map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64)
        .collect()
}

/// `(RMS of d_p / σ_p, |mean d_p| / σ_mean, pixels with σ_p = 0 but d_p ≠ 0)`.
fn criterion(test: &[f64], same_seed: &[f64], sigma: &[f64], sigma_mean: f64) -> (f64, f64, usize) {
    let n = test.len() as f64;
    let mean_img = same_seed.iter().sum::<f64>() / n;
    let (mut z2, mut used, mut bad) = (0.0, 0usize, 0usize);
    let mut dsum = 0.0;
    for ((a, b), s) in test.iter().zip(same_seed).zip(sigma) {
        let d = a - b;
        dsum += d;
        if *s > 0.0 {
            z2 += (d / s).powi(2);
            used += 1;
        } else if d.abs() > 1e-6 * mean_img {
            bad += 1;
        }
    }
    (
        (z2 / used.max(1) as f64).sqrt(),
        (dsum / n).abs() / sigma_mean,
        bad,
    )
}

#[test]
fn quantised_and_f32_renders_differ_by_less_than_a_quarter_of_the_noise() {
    let seeds: Vec<u64> = (0..RUNS as u64).map(|k| 1000 + 7919 * k).collect();
    let f32_scene = scene(TexturePrecision::F32);
    let runs: Vec<Vec<f64>> = seeds.iter().map(|&s| luminance(&f32_scene, s)).collect();
    let npix = runs[0].len();
    let k = RUNS as f64;
    let sigma: Vec<f64> = (0..npix)
        .map(|p| {
            let m = runs.iter().map(|r| r[p]).sum::<f64>() / k;
            (runs.iter().map(|r| (r[p] - m).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
        })
        .collect();
    let means: Vec<f64> = runs
        .iter()
        .map(|r| r.iter().sum::<f64>() / npix as f64)
        .collect();
    let mm = means.iter().sum::<f64>() / k;
    let sigma_mean = (means.iter().map(|m| (m - mm).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    assert!(sigma_mean > 0.0 && mm > 0.0);
    let zero_sigma = sigma.iter().filter(|&&s| s == 0.0).count();

    let q = luminance(&scene(TexturePrecision::default()), seeds[0]);
    let (rms, mean, bad) = criterion(&q, &runs[0], &sigma, sigma_mean);
    let coarse_scene = scene(TexturePrecision::Quantised {
        delta_bits: 4,
        ao_bits: 4,
    });
    let c = luminance(&coarse_scene, seeds[0]);
    let (c_rms, c_mean, c_bad) = criterion(&c, &runs[0], &sigma, sigma_mean);
    let mean_sigma = sigma.iter().sum::<f64>() / npix as f64;
    eprintln!(
        "image mean {mm:.4}, σ_mean {sigma_mean:.2e}, mean σ_p {mean_sigma:.2e} ({zero_sigma} \
         pixels with σ_p = 0)\n16-bit: RMS d/σ {rms:.4}, |mean d|/σ_mean {mean:.4}, {bad} \
         zero-σ pixels changed\n 4-bit: RMS d/σ {c_rms:.4}, |mean d|/σ_mean {c_mean:.4}, \
         {c_bad} zero-σ pixels changed"
    );
    // Where the criterion starts to bite (printed only).
    for bits in [10u8, 8, 6] {
        let x = luminance(
            &scene(TexturePrecision::Quantised {
                delta_bits: bits,
                ao_bits: 8,
            }),
            seeds[0],
        );
        let (r, m, _) = criterion(&x, &runs[0], &sigma, sigma_mean);
        eprintln!("{bits:2}-bit δ, 8-bit AO: RMS d/σ {r:.4}, |mean d|/σ_mean {m:.4}");
    }
    assert!(
        rms < 0.25 && mean < 0.25 && bad == 0,
        "16-bit fails: {rms} {mean} {bad}"
    );
    assert!(
        !(c_rms < 0.25 && c_mean < 0.25 && c_bad == 0),
        "the criterion cannot tell a 4-bit quantisation: {c_rms} {c_mean} {c_bad}"
    );
}
