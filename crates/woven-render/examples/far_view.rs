//! Far views (paper §7.2, Fig. 11, Table 2; docs/model.md §4.6, §10.1).
//!
//! One cloth seen from far away through a narrow lens, at pattern densities from a close-up
//! (1/32 of a pattern tile per pixel: a yarn spans 8 pixels) to a far view (64 tiles, 256 yarns
//! per family, per pixel row). Only the tiling changes between the densities: camera, lights
//! and cloth footprint are the same, and the model is scale-free (radii, heights and twists are
//! relative to the yarn spacing), so the converged images should have the same mean and differ
//! only in how the pattern is integrated over each pixel. For every density the example prints
//!
//! 1. time per sample (interleaved over the densities, 2 threads);
//! 2. noise: relative RMSE against the density's own converged image on an spp ladder, the
//!    per-sample noise `σ₁` (1 spp), the noise at an equal time budget, spp and seconds to 10 %
//!    and 5 %;
//! 3. aliasing: (a) the error of the 4×4-box-downsampled image relative to the white-noise
//!    prediction (RMSE / 4): 1 means the error is uncorrelated pixel noise, above 1 means error
//!    at low spatial frequencies (structured: moiré, blotches); (b) the structure left in the
//!    *converged* image below 9 pixels (RMSE against its own 9×9 box blur, residual noise
//!    removed): for ≥ 1 tile per pixel every such structure is aliasing (the pattern is above
//!    the Nyquist rate), since the ideal image of a uniform cloth is smooth there;
//! 4. the variance budget: how much of the 1-spp variance comes from the pattern varying inside
//!    the pixel (the 1-spp variance minus the close-up's), against the close-up's spatial
//!    variance of the converged image (the variance of the pattern's mean radiance over
//!    positions, which a jittered pixel sample draws from); this is the part a footprint-
//!    prefiltered model (docs/model.md §4.6) would remove;
//! 5. storage of an explicit-yarn reference at each density (measured bytes per crossing of
//!    `ExplicitYarnCloth` × crossings), to say why there is no explicit far-view reference;
//! 6. pictures `docs/images/far_*.png` (the quick run writes them to the temp dir).
//!
//! Scene: a 2/2 twill, warp red and weft cream, thin yarns (radii 0.4 / 0.36 of the spacing,
//! so light passes through the gaps), on a 3×3 quad filling the frame; camera 20 units away at
//! 40° from the normal, vertical fov 4°; a front sun, a back light below the cloth (seen in
//! transmission) and a constant environment (seen through the gaps). 96×72 px (quick: 48×36).
//!
//! `cargo run --release -p woven-render --example far_view -- [quick]`
//! (full: 5.5 minutes at load 7–8 on 2 cores; quick: under 30 s).

#[allow(dead_code)]
#[path = "support/measure.rs"]
mod measure;
#[allow(dead_code)]
#[path = "support/pictures.rs"]
mod pictures;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{Affine3A, Vec2, Vec3};
use woven_core::WeaveParams;
use woven_core::{Face, WeavePattern};
use woven_core::{Preset, WovenMaterial, WovenParams};
use woven_render::*;

use measure::{Converged, Image, converged, mean, median, mse, rel_rmse_corrected, spp_for};
use pictures::Picture;

/// Side of the square cloth (world units), centred at the origin, normal `+z`.
const SIZE: f32 = 3.0;
/// Camera distance from the cloth centre, angle from the normal, vertical fov (degrees).
const DIST: f32 = 20.0;
const VIEW_DEGREES: f32 = 40.0;
const FOV: f32 = 4.0;
const THREADS: usize = 2;
/// Downsampling factor of the low-frequency error measure, and the blur of the structure one.
const DOWN: usize = 4;
const BLUR: usize = 9;
/// Relative-RMSE targets.
const TARGETS: [f64; 2] = [0.10, 0.05];

/// Run sizes.
struct Config {
    width: u32,
    height: u32,
    /// Pattern tiles per pixel along an image row at the image centre.
    densities: Vec<f64>,
    ref_spp: u32,
    ladder_max: u32,
    timing_spp: u32,
    timing_reps: u32,
    /// spp of the "equal time" picture panel.
    picture_spp: u32,
}

fn eye() -> Vec3 {
    let v = VIEW_DEGREES.to_radians();
    Vec3::new(0.0, -v.sin(), v.cos()) * DIST
}

/// World size of one pixel along a row at the image centre (square pixels).
fn pixel_footprint(height: u32) -> f32 {
    2.0 * DIST * (0.5 * FOV.to_radians()).tan() / height as f32
}

/// The cloth at `tiles` pattern repeats across the footprint (2/2 twill: 4 yarns per tile).
fn cloth_params(tiles: f32) -> WovenParams {
    let pattern = WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill");
    let mut p = WovenParams::preset(Preset::CottonPlain, tiles, tiles);
    let mut w = WeaveParams::new(pattern, tiles, tiles);
    w.radius_warp = 0.4;
    w.radius_weft = 0.36;
    p.weave = w;
    let red = Vec3::new(0.55, 0.08, 0.06);
    let cream = Vec3::new(0.78, 0.72, 0.6);
    p.warp.appearance.body_reflection = red;
    p.warp.appearance.body_transmission = red;
    p.warp.appearance.spec_roughness = Vec2::new(0.3, 0.4);
    p.weft.appearance.body_reflection = cream;
    p.weft.appearance.body_transmission = cream;
    p
}

fn scene(tiles: f32) -> Scene {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).expect("quad"));
    let m = b.add_material(Material::Woven(Arc::new(
        WovenMaterial::new(cloth_params(tiles)).expect("woven material"),
    )));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    // Front sun on the camera side, a back light below the cloth, a constant environment.
    b.add_light(Light::Directional {
        to_light: Vec3::new(0.35, -0.55, 0.76),
        irradiance: Vec3::splat(2.5),
        angular_radius_degrees: 0.0,
    });
    b.add_light(Light::Directional {
        to_light: Vec3::new(-0.2, 0.45, -0.87),
        irradiance: Vec3::splat(3.0),
        angular_radius_degrees: 0.0,
    });
    b.set_environment(Environment::Constant(Vec3::splat(0.4)));
    b.set_camera(Camera::Perspective {
        look_at: LookAt {
            eye: eye(),
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees: FOV,
    });
    b.build().expect("scene")
}

/// `K×K` box average of the `w × h` image (the last partial blocks dropped).
fn downsample(a: &[[f64; 3]], w: usize, h: usize, k: usize) -> Vec<[f64; 3]> {
    let (dw, dh) = (w / k, h / k);
    let mut out = vec![[0.0; 3]; dw * dh];
    for y in 0..dh * k {
        for x in 0..dw * k {
            let o = &mut out[(y / k) * dw + x / k];
            for c in 0..3 {
                o[c] += a[y * w + x][c] / (k * k) as f64;
            }
        }
    }
    out
}

fn diff(a: &[[f32; 3]], b: &[[f32; 3]]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(x, y)| [0, 1, 2].map(|c| x[c] as f64 - y[c] as f64))
        .collect()
}

fn mean_sq(a: &[[f64; 3]]) -> f64 {
    a.iter().flatten().map(|x| x * x).sum::<f64>() / (3 * a.len()) as f64
}

/// Low-frequency error ratio of `img` against `r`: `K · RMSE(downsampled error) / RMSE(error)`,
/// each with the reference's residual noise removed (white: `noise / K²` after downsampling).
fn low_freq_ratio(img: &[[f32; 3]], r: &Converged, w: usize, h: usize) -> f64 {
    let e = diff(img, &r.img);
    let full = (mean_sq(&e) - r.noise_mse).max(1e-30);
    let down = (mean_sq(&downsample(&e, w, h, DOWN)) - r.noise_mse / (DOWN * DOWN) as f64).max(0.0);
    DOWN as f64 * (down / full).sqrt()
}

/// Structure of the converged image below `BLUR` pixels: relative RMSE against its own
/// `BLUR × BLUR` box blur over the interior, the residual noise (white, `σ²(1 − 1/BLUR²)`)
/// removed.
fn fine_structure(r: &Converged, w: usize, h: usize) -> f64 {
    let k = BLUR / 2;
    let (mut acc, mut n) = (0.0, 0usize);
    for y in k..h - k {
        for x in k..w - k {
            for c in 0..3 {
                let mut b = 0.0;
                for yy in y - k..=y + k {
                    for xx in x - k..=x + k {
                        b += r.img[yy * w + xx][c] as f64;
                    }
                }
                b /= (BLUR * BLUR) as f64;
                acc += (r.img[y * w + x][c] as f64 - b).powi(2);
                n += 1;
            }
        }
    }
    let noise = r.noise_mse * (1.0 - 1.0 / (BLUR * BLUR) as f64);
    (acc / n as f64 - noise).max(0.0).sqrt() / mean(&r.img)
}

/// Spatial variance of the converged image over pixels and channels, residual noise removed.
fn spatial_variance(r: &Converged) -> f64 {
    let m = mean(&r.img);
    let v = r
        .img
        .iter()
        .flatten()
        .map(|&x| (x as f64 - m).powi(2))
        .sum::<f64>()
        / (3 * r.img.len()) as f64;
    (v - r.noise_mse).max(0.0)
}

fn picture_dir(quick: bool) -> PathBuf {
    if quick {
        std::env::temp_dir()
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/images")
    }
}

fn density_label(d: f64) -> String {
    if d >= 1.0 {
        format!("{d:.0}")
    } else {
        format!("1/{:.0}", 1.0 / d)
    }
}

/// One density's results.
struct Row {
    density: f64,
    tiles: f32,
    us: f64,
    reference: Converged,
    /// (spp, relative RMSE, low-frequency ratio) per rung.
    rungs: Vec<(u32, f64, f64)>,
    /// The 1-spp image's absolute MSE against the reference (noise removed).
    var1: f64,
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let cfg = if quick {
        Config {
            width: 48,
            height: 36,
            densities: vec![1.0 / 16.0, 1.0, 64.0],
            ref_spp: 64,
            ladder_max: 16,
            timing_spp: 4,
            timing_reps: 2,
            picture_spp: 8,
        }
    } else {
        Config {
            width: 96,
            height: 72,
            densities: vec![1.0 / 32.0, 1.0 / 4.0, 1.0, 4.0, 64.0],
            ref_spp: 1024,
            ladder_max: 256,
            timing_spp: 8,
            timing_reps: 5,
            picture_spp: 16,
        }
    };
    let t_start = Instant::now();
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    let pixels = (w * h) as f64;
    let base = RenderSettings {
        width: cfg.width,
        height: cfg.height,
        threads: Some(THREADS),
        ..RenderSettings::default()
    };
    let foot = pixel_footprint(cfg.height);
    let scenes: Vec<(f64, f32, Scene)> = cfg
        .densities
        .iter()
        .map(|&d| {
            let tiles = (d as f32 * SIZE / foot).round().max(1.0);
            (d, tiles, scene(tiles))
        })
        .collect();

    println!(
        "# Far views ({} mode)\n",
        if quick { "quick" } else { "full" }
    );
    println!(
        "{w}×{h} px, max depth 8, MIS, box pixel filter, {THREADS} threads. 2/2 twill (warp \
         red, weft cream, radii 0.4 / 0.36 of the spacing), `Preset::CottonPlain` otherwise, on \
         a {SIZE}×{SIZE} quad filling the frame; camera {DIST} units away at {VIEW_DEGREES}° from \
         the normal, vertical fov {FOV}° (pixel footprint {foot:.5} units at the centre). Front \
         sun (to_light (0.35, −0.55, 0.76), irradiance 2.5), back light below the cloth \
         (to_light (−0.2, 0.45, −0.87), 3.0), constant environment 0.4. Density = pattern tiles \
         (4 yarns per family each) per pixel along a row at the image centre.\n"
    );

    // --- 1. time per sample, interleaved over the densities ---
    for (_, _, s) in &scenes {
        measure::render_img(s, &base, 1, 99);
    }
    let mut times = vec![Vec::new(); scenes.len()];
    for rep in 0..cfg.timing_reps {
        for (k, (_, _, s)) in scenes.iter().enumerate() {
            let t = measure::render_img(s, &base, cfg.timing_spp, 100 + rep as u64).1;
            times[k].push(t);
        }
    }

    // --- 2. convergence ---
    let ladder = measure::ladder(cfg.ladder_max);
    let mut rows = Vec::new();
    for ((d, tiles, s), t) in scenes.iter().zip(times) {
        let us = median(t) / (pixels * cfg.timing_spp as f64) * 1e6;
        let reference = converged(s, &base, cfg.ref_spp, 1);
        let mut var1 = 0.0;
        let rungs = ladder
            .iter()
            .map(|&n| {
                let img = measure::render_img(s, &base, n, 7).0;
                if n == 1 {
                    var1 = (mse(&img, &reference.img) - reference.noise_mse).max(0.0);
                }
                (
                    n,
                    rel_rmse_corrected(&img, 0.0, &reference),
                    low_freq_ratio(&img, &reference, w, h),
                )
            })
            .collect();
        rows.push(Row {
            density: *d,
            tiles: *tiles,
            us,
            reference,
            rungs,
            var1,
        });
    }
    let close = &rows[0];
    let us_max = rows.iter().map(|r| r.us).fold(0.0, f64::max);
    let budget_spp = 16.0;
    let budget = budget_spp * pixels * us_max * 1e-6;

    println!("## 1.–2. Cost and noise\n");
    println!(
        "µs/sample: {} spp per render, {} renders per density, interleaved, median. Converged \
         image: {} spp (two seeds); ladder {:?} spp (seed 7); relative RMSE against the \
         density's own converged image, its residual noise removed. `σ₁` = relative RMSE at 1 \
         spp; \"equal time\" = the relative RMSE after {budget:.3} s (= {budget_spp} spp at the \
         slowest density), from `σ₁` and the density's µs/sample by 1/√spp; spp / s to a target \
         by log–log interpolation on the ladder (`*`: extrapolated beyond the last rung). Mean: \
         of the converged image, relative to the close-up's ({}).\n",
        cfg.timing_spp,
        cfg.timing_reps,
        cfg.ref_spp,
        ladder,
        density_label(close.density)
    );
    println!(
        "| tiles / px | yarns / px (per family) | tiles across | µs/sample | mean vs close-up | σ₁ | at {} spp | equal time | spp @10% | s @10% | spp @5% | s @5% |",
        ladder.last().expect("ladder")
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let m_close = mean(&close.reference.img);
    for r in &rows {
        let sigma1 = r.rungs[0].1;
        let at_budget = sigma1 / (budget / (pixels * r.us * 1e-6)).sqrt();
        let rung: Vec<(u32, f64)> = r.rungs.iter().map(|&(n, e, _)| (n, e)).collect();
        let mut cells = Vec::new();
        for target in TARGETS {
            let (spp, inside) = spp_for(&rung, target);
            let star = if inside { "" } else { "*" };
            cells.push(format!(
                "{spp:.1}{star} | {:.3}{star}",
                spp * pixels * r.us * 1e-6
            ));
        }
        println!(
            "| {} | {:.3} | {:.0} | {:.2} | {:+.2}% | {:.1}% | {:.2}% | {:.2}% | {} | {} |",
            density_label(r.density),
            4.0 * r.density,
            r.tiles,
            r.us,
            100.0 * (mean(&r.reference.img) / m_close - 1.0),
            100.0 * sigma1,
            100.0 * r.rungs.last().expect("rungs").1,
            100.0 * at_budget,
            cells[0],
            cells[1]
        );
    }

    // --- 3. aliasing ---
    println!("\n## 3. Aliasing\n");
    println!(
        "Low-frequency error ratio = {DOWN} × RMSE({DOWN}×{DOWN}-box-downsampled error) / \
         RMSE(error), the reference's residual noise removed from both (1 = white pixel noise; \
         > 1 = error concentrated at low spatial frequencies). Fine structure = relative RMSE \
         of the converged image against its own {BLUR}×{BLUR} box blur (interior pixels, \
         residual noise removed): real detail below 1 tile per pixel, aliasing (moiré) from 1 \
         tile per pixel up.\n"
    );
    let cols: Vec<usize> = [0usize, 4, 8]
        .into_iter()
        .filter(|&k| k < ladder.len())
        .collect();
    let head: Vec<String> = cols
        .iter()
        .map(|&k| format!("low-freq ratio at {} spp", ladder[k]))
        .collect();
    println!(
        "| tiles / px | {} | fine structure of the converged image | its noise floor |",
        head.join(" | ")
    );
    println!("|---:|{}---:|---:|", "---:|".repeat(cols.len()));
    for r in &rows {
        let cells: Vec<String> = cols
            .iter()
            .map(|&k| format!("{:.2}", r.rungs[k].2))
            .collect();
        println!(
            "| {} | {} | {:.2}% | {:.2}% |",
            density_label(r.density),
            cells.join(" | "),
            100.0 * fine_structure(&r.reference, w, h),
            100.0 * r.reference.noise_mse.sqrt() / mean(&r.reference.img)
        );
    }

    // --- 4. variance budget ---
    let vp = spatial_variance(&close.reference);
    println!("\n## 4. Variance budget of one sample\n");
    println!(
        "Absolute variances ×10⁴ (radiance², mean over RGB). `V₁` = 1-spp MSE against the \
         converged image (its noise removed); pattern share = (V₁ − V₁ of the close-up) / V₁; \
         bound = V₁ / V₁(close-up), the equal-cost speed-up of a model whose pixel sample no \
         longer sees the pattern vary (a footprint-prefiltered BSDF, if it cost the same and \
         kept the close-up's lighting noise). Check: the close-up's spatial variance of the \
         converged image (the pattern's variance over positions) = {:.3}.\n",
        vp * 1e4
    );
    println!("| tiles / px | V₁ | V₁ − V₁(close-up) | pattern share | bound |");
    println!("|---:|---:|---:|---:|---:|");
    for r in &rows {
        let extra = r.var1 - close.var1;
        println!(
            "| {} | {:.3} | {:.3} | {:.0}% | {:.2}× |",
            density_label(r.density),
            r.var1 * 1e4,
            extra * 1e4,
            100.0 * extra / r.var1,
            r.var1 / close.var1
        );
    }

    // --- 5. explicit storage ---
    let small = ExplicitYarnCloth::new(&cloth_params(2.0), &ClothLayout::new(SIZE, SIZE))
        .expect("explicit cloth");
    let bytes = |m: &Mesh| {
        m.positions.len() * 12
            + m.normals.as_ref().map_or(0, |n| n.len() * 12)
            + m.uvs.as_ref().map_or(0, |u| u.len() * 8)
            + m.indices.len() * 12
    };
    let per_crossing = (bytes(&small.warp_mesh) + bytes(&small.weft_mesh)) as f64 / 64.0;
    let tex = WovenMaterial::new(cloth_params(2.0))
        .expect("woven material")
        .texture_bytes();
    println!("\n## 5. Storage\n");
    println!(
        "Explicit tubes (`ExplicitYarnCloth`, default `ClothLayout`): {per_crossing:.0} bytes \
         per crossing, measured on 8×8 yarns, × (4 · tiles across)² crossings; the surface \
         model: textures {tex} bytes + the pattern's bits (constant).\n"
    );
    println!("| tiles / px | yarns per family | explicit tube mesh | surface model |");
    println!("|---:|---:|---:|---:|");
    for r in &rows {
        let n = 4.0 * r.tiles as f64;
        let pb = cloth_params(r.tiles).weave.pattern.memory_bytes();
        println!(
            "| {} | {:.0} | {:.3} GiB | {:.1} KiB |",
            density_label(r.density),
            n,
            per_crossing * n * n / (1u64 << 30) as f64,
            (tex + pb) as f64 / 1024.0
        );
    }

    // --- 6. pictures ---
    let dir = picture_dir(quick);
    println!(
        "\n## 6. Pictures ({})\n\nSame exposure everywhere (the close-up's mean at linear 0.3); \
         error ramp black → red → yellow → white at 0 → 0.5 × the mean.\n",
        dir.display()
    );
    let scale = 0.3 / m_close as f32;
    let strip_w = (w * 9 / 16).max(8);
    let strip: Vec<Picture> = rows
        .iter()
        .map(|r| {
            Picture::from_linear(&r.reference.img, w, h, scale).crop(
                (w - strip_w) / 2,
                0,
                strip_w,
                h,
            )
        })
        .collect();
    let path = dir.join("far_densities.png");
    let n = Picture::hstack(&strip, 2)
        .write_png(&path)
        .expect("write png");
    println!(
        "- converged images, densities {} tiles/px left to right: {} ({n} bytes)",
        rows.iter()
            .map(|r| density_label(r.density))
            .collect::<Vec<_>>()
            .join(", "),
        path.display()
    );
    for (r, (_, _, s)) in rows.iter().zip(&scenes).skip(1) {
        if !(r.density == 1.0 || r.density >= 64.0) {
            continue;
        }
        let img: Image = measure::render_img(s, &base, cfg.picture_spp, 5).0;
        let crop_w = w - w / 12;
        let x0 = (w - crop_w) / 2;
        let m = mean(&r.reference.img) as f32;
        let panels = [
            Picture::from_linear(&img, w, h, scale),
            Picture::from_linear(&r.reference.img, w, h, scale),
            Picture::error_map(&img, &r.reference.img, w, h, 0.5 * m),
        ]
        .map(|p| p.crop(x0, 0, crop_w, h));
        let path = dir.join(format!("far_{:.0}tiles.png", r.density));
        let n = Picture::hstack(&panels, 2)
            .write_png(&path)
            .expect("write png");
        println!(
            "- {} tiles/px: {} spp | converged | error map: {} ({n} bytes)",
            density_label(r.density),
            cfg.picture_spp,
            path.display()
        );
    }
    println!(
        "\nTotal wall time {:.0} s.",
        t_start.elapsed().as_secs_f64()
    );
}
