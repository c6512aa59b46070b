//! The bias of the surface model against the faithful explicit reference, decomposed (the
//! close-up of `surface_vs_explicit` in plain, twill 2/2, basket 2×2 or satin 5, one light).
//!
//! Ingredients are switched on in one fixed cumulative order, each in the model(s) that have
//! it, starting from the simplest matched pair (surface model with the smooth cylinder frame,
//! no AO, shadowing, parallax or double layer, against the smooth tubes with direct light
//! only):
//!
//! 1. fibre detail — the ply/fibre frame in both models (`fibre_detail = true`, AO floors 1
//!    so that the AO factor is exactly 1);
//! 2. AO — the AO floors back to the preset's (both models);
//! 3. shadowing (surface model);
//! 4. parallax (surface model);
//! 5. double layer (surface model);
//! 6. path depth — the explicit reference from depth 1 to 8 (the surface model on a flat quad
//!    gives the same image at any depth);
//! 7. multiple scattering — the surface model's multiple-scattering lobe (docs/model.md §5.12).
//!
//! Per step: the relative mean difference (surface − explicit) / explicit and the relative RMSE
//! per pixel and on images box-filtered to one pattern cell (both with the images' noise
//! removed; per-pixel RMSE mostly measures misregistration). Then each ingredient alone from
//! the base (AO: on top of the fibre frame, which it needs in both models), and the
//! interaction residual: the total change minus the sum of the solo changes.
//!
//! `cargo run --release -p woven-render --example bias_decomposition --
//! [plain|twill|basket|satin] [point|grazing|back] [thin] [quick]` (plain, twill and basket: 16
//! yarns per family on the footprint; satin 5: 15, whole tiles). The light, with a black
//! environment for `point` and `grazing`: `point` (default) a point light near the camera;
//! `grazing` a directional light 15° above the cloth from the side; `back` the cloth seen in
//! transmission against a uniform back hemisphere (an environment of radiance 1 in every
//! direction behind the cloth, 0 in front): an extended light that paths refracted through the
//! tubes reach as they leave the cloth, and that the camera sees directly through the gaps.
//! `thin`: yarn radii 0.35 of the spacing (gaps), else touching yarns. `clear`: no extinction
//! inside the yarns (`sigma_spec_r = sigma_body_r = 0` in both models): a check that the
//! back-lit tubes' image follows the yarns' transparency, i.e. that paths through the tubes do
//! reach the light.
//! `ms`: only the last three steps (the paper's model with everything on, the same with the
//! multiple-scattering lobe, the explicit reference at depth 1 and 8), one table row.

#[allow(dead_code)]
#[path = "support/measure.rs"]
mod measure;

use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use woven_core::{
    Face, ParallaxMode, Preset, WeaveParams, WeavePattern, WovenMaterial, WovenParams,
};
use woven_render::*;

use measure::{Converged, Image, mean, mse, rel_rmse_corrected};

const SIZE: f32 = 2.0;
const FOV: f32 = 28.0;

/// The light of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
enum LightCase {
    Point,
    Grazing,
    Back,
}

/// The light, whether the yarns are thin and whether they are clear (no extinction), set once
/// from the command line.
static CASE: std::sync::OnceLock<(LightCase, bool, bool)> = std::sync::OnceLock::new();

fn case() -> (LightCase, bool, bool) {
    *CASE.get().unwrap_or(&(LightCase::Point, false, false))
}

/// The switches of one configuration.
#[derive(Clone, Copy, Debug)]
struct Config {
    /// 0 plain, 1 twill 2/2, 2 satin 5, 3 basket 2×2.
    pattern: usize,
    fibre: bool,
    ao: bool,
    shadowing: bool,
    parallax: bool,
    double_layer: bool,
    /// Explicit reference at depth 8 (else 1).
    deep: bool,
    /// The surface model's multiple-scattering lobe.
    ms: bool,
}

/// The pattern and its tiles on the footprint (about 16 yarns per family, whole tiles).
fn pattern(k: usize) -> (WeavePattern, f32) {
    let p = match k {
        0 => WeavePattern::plain(),
        1 => WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill"),
        2 => WeavePattern::satin(5, 2, Face::Warp).expect("satin"),
        _ => WeavePattern::basket(2).expect("basket"),
    };
    let tiles = (16.0 / p.width() as f32).round();
    (p, tiles)
}

impl Config {
    fn base(pattern: usize) -> Config {
        Config {
            pattern,
            fibre: false,
            ao: false,
            shadowing: false,
            parallax: false,
            double_layer: false,
            deep: false,
            ms: false,
        }
    }

    fn params(&self) -> WovenParams {
        let (pat, tiles) = pattern(self.pattern);
        let mut p = WovenParams::preset(Preset::CottonPlain, tiles, tiles);
        p.weave = WeaveParams::new(pat, tiles, tiles);
        if case().1 {
            p.weave.radius_warp = 0.35;
            p.weave.radius_weft = 0.35;
        }
        p.fibre_detail = self.fibre;
        if case().2 {
            for f in [&mut p.warp, &mut p.weft] {
                f.appearance.sigma_spec_r = 0.0;
                f.appearance.sigma_body_r = 0.0;
            }
        }
        if !self.ao {
            for f in [&mut p.warp, &mut p.weft] {
                f.appearance.ao_floor_ply = 1.0;
                f.appearance.ao_floor_fibre = 1.0;
            }
        }
        p.shadowing = self.shadowing;
        if !self.parallax {
            p.weave.parallax = ParallaxMode::Off;
        }
        p.double_layer = self.double_layer;
        p.multiple_scattering = self.ms;
        p
    }
}

fn eye() -> Vec3 {
    Vec3::new(0.0, -1.0, 1.2)
}

/// Radiance 1 from every direction behind the cloth (`z < 0`), 0 in front: a lat-long map
/// whose upper half emits, its pole turned to `−z` so that the horizon row boundary lies in
/// the cloth's plane.
fn back_hemisphere() -> Environment {
    let (width, height) = (8u32, 8u32);
    let texels = (0..width * height)
        .map(|i| {
            if i / width < height / 2 {
                Vec3::ONE
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    Environment::Map {
        map: EnvMap {
            width,
            height,
            texels,
        },
        scale: 1.0,
        // Map +y (the zenith row) → world −z.
        rotation: Mat3::from_rotation_x(-std::f32::consts::FRAC_PI_2),
    }
}

fn finish(mut b: SceneBuilder) -> Scene {
    match case().0 {
        LightCase::Point => {
            b.add_light(Light::Point {
                position: eye() + Vec3::new(0.25, 0.0, 0.15),
                intensity: Vec3::splat(2.0),
            });
            b.set_environment(Environment::Constant(Vec3::ZERO));
        }
        LightCase::Grazing => {
            // 15° above the cloth, from the camera's right.
            b.add_light(Light::Directional {
                to_light: Vec3::new(0.966, 0.0, 0.259),
                irradiance: Vec3::splat(3.0),
                angular_radius_degrees: 0.0,
            });
            b.set_environment(Environment::Constant(Vec3::ZERO));
        }
        LightCase::Back => {
            b.set_environment(back_hemisphere());
        }
    }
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

fn surface_scene(c: &Config) -> Scene {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).expect("quad"));
    let m = b.add_material(Material::Woven(Arc::new(
        WovenMaterial::new(c.params()).expect("material"),
    )));
    b.add_instance(quad, m, Affine3A::IDENTITY);
    finish(b)
}

fn explicit_scene(c: &Config) -> Scene {
    let mut b = SceneBuilder::new();
    let cloth = ExplicitYarnCloth::new(&c.params(), &ClothLayout::new(SIZE, SIZE)).expect("cloth");
    cloth.add_to(&mut b, Affine3A::IDENTITY);
    finish(b)
}

/// Box filter of side `k` pixels over every full window (mean per window and channel).
fn box_filter(img: &Image, w: usize, h: usize, k: usize) -> Image {
    let mut out = Vec::new();
    for y in 0..=h - k {
        for x in 0..=w - k {
            let mut s = [0.0f64; 3];
            for yy in y..y + k {
                for xx in x..x + k {
                    for c in 0..3 {
                        s[c] += img[yy * w + xx][c] as f64;
                    }
                }
            }
            let n = (k * k) as f64;
            out.push([(s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32]);
        }
    }
    out
}

/// Relative mean difference, relative RMSE per pixel and box-filtered (noise removed).
fn compare(s: &Converged, e: &Converged, w: usize, h: usize, k: usize) -> (f64, f64, f64) {
    let (ms, me) = (mean(&s.img), mean(&e.img));
    let pix = rel_rmse_corrected(&s.img, s.noise_mse, e);
    let (bs, be) = (box_filter(&s.img, w, h, k), box_filter(&e.img, w, h, k));
    // The noise of a k × k mean of independent pixels: the per-pixel noise / k².
    let noise = (s.noise_mse + e.noise_mse) / (k * k) as f64;
    let boxed = (mse(&bs, &be) - noise).max(0.0).sqrt() / me;
    ((ms - me) / me, pix, boxed)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let light = if std::env::args().any(|a| a == "grazing") {
        LightCase::Grazing
    } else if std::env::args().any(|a| a == "back") {
        LightCase::Back
    } else {
        LightCase::Point
    };
    let thin = std::env::args().any(|a| a == "thin");
    let clear = std::env::args().any(|a| a == "clear");
    CASE.set((light, thin, clear)).expect("set once");
    let pat = if std::env::args().any(|a| a == "satin") {
        2
    } else if std::env::args().any(|a| a == "twill") {
        1
    } else if std::env::args().any(|a| a == "basket") {
        3
    } else {
        0
    };
    let pat_name = ["plain", "twill 2/2", "satin 5", "basket 2×2"][pat];
    let (w, h, spp_s, spp_e) = if quick {
        (48u32, 36u32, 64u32, 64u32)
    } else {
        (96, 72, 512, 768)
    };
    let base_settings = RenderSettings {
        width: w,
        height: h,
        threads: Some(2),
        ..RenderSettings::default()
    };
    let depth = |deep: bool| RenderSettings {
        max_depth: if deep { 8 } else { 1 },
        ..base_settings.clone()
    };
    // One pattern cell (one tile) in pixels at the image centre: the focal length in pixels
    // over the camera distance.
    let focal = 0.5 * h as f32 / (0.5 * FOV.to_radians()).tan();
    let cell_px = (SIZE / pattern(pat).1 * focal / eye().length()).round() as usize;
    let k = cell_px.clamp(2, h as usize);
    let steps: [(&str, Config); 8] = {
        let mut c = Config::base(pat);
        let mut v = [("base (all off, explicit depth 1)", c); 8];
        c.fibre = true;
        v[1] = ("+ fibre detail", c);
        c.ao = true;
        v[2] = ("+ AO", c);
        c.shadowing = true;
        v[3] = ("+ shadowing", c);
        c.parallax = true;
        v[4] = ("+ parallax", c);
        c.double_layer = true;
        v[5] = ("+ double layer", c);
        c.deep = true;
        v[6] = ("+ path depth (explicit 1 → 8)", c);
        c.ms = true;
        v[7] = ("+ multiple scattering (surface)", c);
        v
    };
    let solo: [(&str, Config); 6] = [
        ("fibre detail", steps[1].1),
        (
            "AO (on the fibre frame)",
            Config {
                fibre: true,
                ao: true,
                ..Config::base(pat)
            },
        ),
        (
            "shadowing",
            Config {
                shadowing: true,
                ..Config::base(pat)
            },
        ),
        (
            "parallax",
            Config {
                parallax: true,
                ..Config::base(pat)
            },
        ),
        (
            "double layer",
            Config {
                double_layer: true,
                ..Config::base(pat)
            },
        ),
        (
            "path depth",
            Config {
                deep: true,
                ..Config::base(pat)
            },
        ),
    ];
    // Converged images, cached by the switches each model reads.
    let mut surf: Vec<(String, Converged)> = Vec::new();
    let mut expl: Vec<(String, Converged)> = Vec::new();
    let mut get = |c: &Config| -> (usize, usize) {
        let ks = format!(
            "{}{}{}{}{}{}",
            c.fibre, c.ao, c.shadowing, c.parallax, c.double_layer, c.ms
        );
        let ke = format!("{}{}{}", c.fibre, c.ao, c.deep);
        let is = match surf.iter().position(|(k, _)| *k == ks) {
            Some(i) => i,
            None => {
                let r = measure::converged(&surface_scene(c), &depth(true), spp_s, 1);
                surf.push((ks, r));
                surf.len() - 1
            }
        };
        let ie = match expl.iter().position(|(k, _)| *k == ke) {
            Some(i) => i,
            None => {
                let r = measure::converged(&explicit_scene(c), &depth(c.deep), spp_e, 1);
                expl.push((ke, r));
                expl.len() - 1
            }
        };
        (is, ie)
    };
    let t0 = std::time::Instant::now();
    let (wu, hu) = (w as usize, h as usize);
    if std::env::args().any(|a| a == "ms") {
        let idx: Vec<(usize, usize)> = steps[5..].iter().map(|(_, c)| get(c)).collect();
        let (off, on) = (idx[1], idx[2]);
        let (d0, p0, b0) = compare(&surf[off.0].1, &expl[off.1].1, wu, hu, k);
        let (d1, p1, b1) = compare(&surf[on.0].1, &expl[on.1].1, wu, hu, k);
        let gain = |a: &Converged, b: &Converged| 100.0 * (mean(&b.img) / mean(&a.img) - 1.0);
        let light_name = ["point", "grazing", "back"][light as usize];
        let yarns = if thin { "thin" } else { "touching" };
        println!(
            "| {pat_name} | {light_name} | {yarns} | {:+.1}% | {:+.1}% | {:.1} / {:.1}% | {:.1} / {:.1}% | {:+.1}% | {:+.1}% |",
            100.0 * d0,
            100.0 * d1,
            100.0 * p0,
            100.0 * b0,
            100.0 * p1,
            100.0 * b1,
            gain(&surf[off.0].1, &surf[on.0].1),
            gain(&expl[idx[0].1].1, &expl[off.1].1),
        );
        eprintln!("wall time {:.0} s", t0.elapsed().as_secs_f64());
        return;
    }
    let step_idx: Vec<(usize, usize)> = steps.iter().map(|(_, c)| get(c)).collect();
    let solo_idx: Vec<(usize, usize)> = solo.iter().map(|(_, c)| get(c)).collect();
    let yarns = match (thin, clear) {
        (false, false) => "touching",
        (true, false) => "thin (R = 0.35)",
        (false, true) => "touching, clear (no extinction)",
        (true, true) => "thin (R = 0.35), clear (no extinction)",
    };
    let light_text = match light {
        LightCase::Point => {
            "point light of intensity 2 at the camera + (0.25, 0, 0.15), black environment"
        }
        LightCase::Grazing => {
            "directional light of irradiance 3, 15° above the cloth from +x, black environment"
        }
        LightCase::Back => "uniform back hemisphere of radiance 1 (environment, 0 in front)",
    };
    println!(
        "# Bias decomposition, {pat_name} ({} mode)\n\n{w}×{h} px, {pat_name}, {yarns} cotton yarns \
         (`Preset::CottonPlain`), camera at (0, −1, 1.2) (40°), {light_text}. \
         Surface {spp_s} spp, explicit {spp_e} spp (two seeds each). Box filter: {k} × {k} px \
         (one pattern cell at the image centre), every full window.\n",
        if quick { "quick" } else { "full" }
    );
    println!(
        "| step | surface mean | explicit mean | rel. mean diff | Δ from previous step | rel. RMSE per pixel | rel. RMSE, box |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    let mut prev: Option<f64> = None;
    let mut diffs = Vec::new();
    let mut last_rmse = (0.0, 0.0);
    for ((name, _), &(is, ie)) in steps.iter().zip(&step_idx) {
        let (s, e) = (&surf[is].1, &expl[ie].1);
        let (d, pix, boxed) = compare(s, e, wu, hu, k);
        diffs.push(d);
        last_rmse = (pix, boxed);
        let delta = prev.map_or("—".to_string(), |p| format!("{:+.1}%", 100.0 * (d - p)));
        println!(
            "| {name} | {:.4} | {:.4} | {:+.1}% | {delta} | {:.1}% | {:.1}% |",
            mean(&s.img),
            mean(&e.img),
            100.0 * d,
            100.0 * pix,
            100.0 * boxed
        );
        prev = Some(d);
    }
    let base = diffs[0];
    let total = diffs[6] - base;
    println!(
        "\nEach ingredient alone from the base (AO on the fibre frame: its change from the \
         \"+ fibre detail\" row), change of the relative mean difference:\n"
    );
    println!(
        "| ingredient | rel. mean diff | change from base (solo) | change in the cumulative order |"
    );
    println!("|---|---:|---:|---:|");
    let mut solo_sum = 0.0;
    for (i, ((name, _), &(is, ie))) in solo.iter().zip(&solo_idx).enumerate() {
        let (d, _, _) = compare(&surf[is].1, &expl[ie].1, wu, hu, k);
        let from = if i == 1 { diffs[1] } else { base };
        let change = d - from;
        solo_sum += change;
        println!(
            "| {name} | {:+.1}% | {:+.1}% | {:+.1}% |",
            100.0 * d,
            100.0 * change,
            100.0 * (diffs[i + 1] - diffs[i])
        );
    }
    println!(
        "\nTotal change {:+.1}% (base {:+.1}% → full {:+.1}%), sum of the solo changes \
         {:+.1}%, interaction residual {:+.1}%. Wall time {:.0} s.",
        100.0 * total,
        100.0 * base,
        100.0 * diffs[6],
        100.0 * solo_sum,
        100.0 * (total - solo_sum),
        t0.elapsed().as_secs_f64()
    );
    // Under the back hemisphere every camera ray through a gap meets radiance 1, so 1 − coverage
    // is the part of the image mean seen directly through the gaps.
    let (is, ie) = step_idx[6];
    println!(
        "\nCoverage (mean alpha: the fraction of camera rays that meet a yarn) of the full pair: \
         surface {:.4}, explicit {:.4}.",
        surf[is].1.alpha, expl[ie].1.alpha
    );
    let light_name = match light {
        LightCase::Point => "point",
        LightCase::Grazing => "grazing",
        LightCase::Back => "back",
    };
    let cells: Vec<String> = diffs
        .iter()
        .map(|d| format!("{:+.1} %", 100.0 * d))
        .collect();
    println!(
        "\nSummary row:\n\n| {pat_name} | {light_name} | {} | {} | {:.1} % / {:.1} % | {:+.1} % | \
         {:+.1} % | {:+.1} % |",
        yarns,
        cells.join(" | "),
        100.0 * last_rmse.0,
        100.0 * last_rmse.1,
        100.0 * solo_sum,
        100.0 * total,
        100.0 * (total - solo_sum)
    );
    let gain = |a: &Converged, b: &Converged| 100.0 * (mean(&b.img) / mean(&a.img) - 1.0);
    println!(
        "\nMultiple scattering: the surface model's lobe adds {:+.1}% to its image; paths beyond \
         the first vertex add {:+.1}% to the explicit tubes' (depth 1 → 8).",
        gain(&surf[step_idx[6].0].1, &surf[step_idx[7].0].1),
        gain(&expl[step_idx[5].1].1, &expl[step_idx[6].1].1),
    );
}
