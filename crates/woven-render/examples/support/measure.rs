//! Error and convergence measures shared by the measurement examples (`surface_vs_explicit`,
//! `far_view`). Included with `#[path = "support/measure.rs"] mod measure;`.
//!
//! Relative RMSE = `sqrt(mean over pixels and RGB of (a − b)²) / mean(b)`. A "converged" image
//! is the average of two renders with different seeds; the noise left in it is estimated from
//! their difference (`MSE(h₁ − h₂) / 4`) and subtracted (in quadrature) from measured errors,
//! which are otherwise inflated by the reference's own noise.

use std::time::Instant;

use woven_render::{RenderControl, RenderSettings, Scene, render};

/// An image as linear RGB (alpha dropped), rows top to bottom.
pub type Image = Vec<[f32; 3]>;

/// One render with `base` but `spp` and `seed`: the image, seconds, and the mean alpha (the
/// fraction of the frame covered by geometry).
pub fn render_img(scene: &Scene, base: &RenderSettings, spp: u32, seed: u64) -> (Image, f64, f64) {
    let s = RenderSettings {
        spp,
        seed,
        ..base.clone()
    };
    let t0 = Instant::now();
    let out = render(scene, &s, &RenderControl::default()).expect("render");
    let secs = t0.elapsed().as_secs_f64();
    let n = out.film.beauty.len() as f64;
    let alpha = out.film.beauty.iter().map(|p| p[3] as f64).sum::<f64>() / n;
    let img = out.film.beauty.iter().map(|p| [p[0], p[1], p[2]]).collect();
    (img, secs, alpha)
}

/// Mean over pixels and channels.
pub fn mean(a: &[[f32; 3]]) -> f64 {
    a.iter().flatten().map(|&x| x as f64).sum::<f64>() / (3 * a.len()) as f64
}

/// Mean squared difference over pixels and channels.
pub fn mse(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / (3 * a.len()) as f64
}

/// A converged image: the mean of two half renders, and the MSE of the noise left in it.
pub struct Converged {
    /// The image.
    pub img: Image,
    /// Estimated MSE of its residual noise.
    pub noise_mse: f64,
    /// Seconds of both renders.
    pub secs: f64,
    /// Mean alpha.
    pub alpha: f64,
}

/// Renders `spp` in two halves with seeds `seed` and `seed + 1000`.
pub fn converged(scene: &Scene, base: &RenderSettings, spp: u32, seed: u64) -> Converged {
    let half = (spp / 2).max(1);
    let (a, ta, aa) = render_img(scene, base, half, seed);
    let (b, tb, ab) = render_img(scene, base, half, seed + 1000);
    let noise_mse = mse(&a, &b) / 4.0;
    let img = a
        .iter()
        .zip(&b)
        .map(|(x, y)| {
            [
                0.5 * (x[0] + y[0]),
                0.5 * (x[1] + y[1]),
                0.5 * (x[2] + y[2]),
            ]
        })
        .collect();
    Converged {
        img,
        noise_mse,
        secs: ta + tb,
        alpha: 0.5 * (aa + ab),
    }
}

/// Relative RMSE of `a` against `r`, with the noise MSEs of both removed (clamped at 0).
pub fn rel_rmse_corrected(a: &[[f32; 3]], a_noise: f64, r: &Converged) -> f64 {
    (mse(a, &r.img) - a_noise - r.noise_mse).max(0.0).sqrt() / mean(&r.img)
}

/// spp at which the ladder `(spp, relative RMSE)` first reaches `target` (log–log
/// interpolation between rungs; beyond the last rung, the `1/√spp` law from it: `false`).
pub fn spp_for(ladder: &[(u32, f64)], target: f64) -> (f64, bool) {
    let mut prev: Option<(u32, f64)> = None;
    for &(n, e) in ladder {
        if e <= target {
            return match prev {
                None => (n as f64, true),
                Some((n0, e0)) if e0 > e && e > 0.0 => {
                    let t = (e0 / target).ln() / (e0 / e).ln();
                    let ln = (n0 as f64).ln() + t * ((n as f64).ln() - (n0 as f64).ln());
                    (ln.exp(), true)
                }
                Some(_) => (n as f64, true),
            };
        }
        prev = Some((n, e));
    }
    let &(n, e) = ladder.last().expect("ladder");
    (n as f64 * (e / target).powi(2), false)
}

/// Median (mean of the middle two for an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Powers of two from 1 to at least `max`.
pub fn ladder(max: u32) -> Vec<u32> {
    let mut l = vec![1u32];
    while *l.last().expect("ladder") < max {
        let n = l.last().expect("ladder") * 2;
        l.push(n);
    }
    l
}
