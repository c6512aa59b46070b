//! Surface model vs explicit yarns (issue "Measure it" §2 and the Fig. 12 part of §3).
//!
//! For plain, twill 2/2 and basket 2×2 close-ups under the same lights (a point light near the
//! camera, a sharp directional light, a dim constant environment) and the same camera, renders
//! the texture-free surface model (`Material::Woven` on a quad) and the explicit-yarn reference
//! (`ExplicitYarnCloth`, tessellated tubes on the same footprint; the tubes are swept along the
//! model's own centrelines, radii and mesh height) and prints Markdown tables of
//!
//! 1. time per sample (same process, interleaved, 2 threads);
//! 2. spp and seconds to reach 10 %, 5 % and 2 % relative RMSE against each model's *own*
//!    converged image, and the speed-up (explicit seconds / surface seconds at equal noise);
//! 3. the bias between the two converged images (relative mean difference, relative RMSE),
//!    plus, for plain, the surface model with the fibre detail off (the tubes are smooth) and
//!    both with direct lighting only;
//! 4. storage: pattern bits + textures vs the tube meshes;
//! 5. the Fig. 12 ablation on plain: parallax on/off × shadowing on/off (fibre detail off) and
//!    the full model, against the converged explicit reference, for a point light at the
//!    camera, a sharp directional light and a grazing view (cloth tilted).
//!
//! Image size 96×72 (quick: 48×36); the full run takes about 4–6 minutes on 2 busy cores, the
//! quick one under 20 s. No images are written.
//!
//! `cargo run --release -p woven-render --example surface_vs_explicit -- [quick]`
//!
//! Error measures: relative RMSE = `sqrt(mean over pixels and RGB of (a − b)²) / mean(b)`.
//! Every "converged" image is the average of two renders with different seeds; the noise left
//! in it is estimated from their difference (`MSE(h₁ − h₂) / 4`) and subtracted (in quadrature)
//! from the measured errors, which are otherwise inflated by the reference's own noise.

use std::sync::Arc;
use std::time::Instant;

use glam::{Affine3A, Vec3};
use woven_core::weave::mapping::WeaveParams;
use woven_core::weave::parallax::ParallaxMode;
use woven_core::weave::pattern::{Face, WeavePattern};
use woven_core::woven::{Preset, WovenMaterial, WovenParams};
use woven_render::*;

/// Footprint side (world units) of the square cloth, centred at the origin, normal `+z`.
const SIZE: f32 = 2.0;
/// Yarns per family across the footprint.
const YARNS: u32 = 16;
const THREADS: usize = 2;
/// Vertical field of view of the close-ups (degrees); the grazing view uses `GRAZING_FOV`
/// so that the tilted cloth still fills the frame.
const FOV: f32 = 28.0;
const GRAZING_FOV: f32 = 18.0;
/// Relative-RMSE targets of §2.
const TARGETS: [f64; 3] = [0.10, 0.05, 0.02];
/// Tilt of the cloth (away from the camera) in the grazing view.
const TILT_DEGREES: f32 = 32.0;

/// Run sizes.
#[derive(Clone)]
struct Config {
    width: u32,
    height: u32,
    /// Scattering bounces per path (the renderer's default 8; 1 = direct lighting only).
    max_depth: u32,
    /// spp of each converged image (two halves of `ref_spp / 2`).
    ref_spp: u32,
    /// Largest spp of the convergence ladder (powers of two from 1).
    ladder_max: u32,
    /// spp of one timing render, and how many per model (interleaved).
    timing_spp: u32,
    timing_reps: u32,
    /// spp of the explicit reference and of each surface variant in the ablation.
    abl_ref_spp: u32,
    abl_spp: u32,
}

/// Lights, environment, camera and cloth placement of one view.
#[derive(Clone)]
struct View {
    camera: Camera,
    eye: Vec3,
    lights: Vec<Light>,
    env: Vec3,
    to_world: Affine3A,
}

/// An image as linear RGB (alpha dropped).
type Image = Vec<[f32; 3]>;

fn close_up_eye() -> Vec3 {
    Vec3::new(0.0, -1.0, 1.2)
}

fn camera(eye: Vec3, fov_y_degrees: f32) -> Camera {
    Camera::Perspective {
        look_at: LookAt {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Z,
        },
        fov_y_degrees,
    }
}

fn point_near_camera(eye: Vec3) -> Light {
    Light::Point {
        position: eye + Vec3::new(0.25, 0.0, 0.15),
        intensity: Vec3::splat(2.0),
    }
}

fn sharp_sun() -> Light {
    Light::Directional {
        to_light: Vec3::new(0.7, 0.4, 0.46),
        irradiance: Vec3::splat(1.5),
        angular_radius_degrees: 0.0,
    }
}

/// The §2 view: both lights and the dim environment.
fn standard_view(to_world: Affine3A, fov: f32) -> View {
    let eye = close_up_eye();
    View {
        camera: camera(eye, fov),
        eye,
        lights: vec![point_near_camera(eye), sharp_sun()],
        env: Vec3::splat(0.05),
        to_world,
    }
}

/// The cotton preset's yarns (appearance, fibres) on `pattern`, `YARNS` yarns per family.
fn cloth_params(pattern: WeavePattern) -> WovenParams {
    let tiles = (YARNS as usize / pattern.width()) as f32;
    let mut p = WovenParams::preset(Preset::CottonPlain, tiles, tiles);
    p.weave = WeaveParams::new(pattern, tiles, tiles);
    p
}

fn surface_scene(p: &WovenParams, v: &View) -> Scene {
    let mut b = SceneBuilder::new();
    let quad = b.add_mesh(Mesh::rectangle(SIZE, SIZE, 1, 1).expect("quad"));
    let m = b.add_material(Material::Woven(Arc::new(
        WovenMaterial::new(p.clone()).expect("woven material"),
    )));
    b.add_instance(quad, m, v.to_world);
    finish(b, v)
}

fn explicit_scene(cloth: &ExplicitYarnCloth, v: &View) -> Scene {
    let mut b = SceneBuilder::new();
    cloth.add_to(&mut b, v.to_world);
    finish(b, v)
}

fn finish(mut b: SceneBuilder, v: &View) -> Scene {
    for l in &v.lights {
        b.add_light(*l);
    }
    b.set_environment(Environment::Constant(v.env));
    b.set_camera(v.camera);
    b.build().expect("scene")
}

/// One render: the image, seconds, and the mean alpha (cloth coverage of the frame).
fn render_img(scene: &Scene, cfg: &Config, spp: u32, seed: u64) -> (Image, f64, f64) {
    let s = RenderSettings {
        width: cfg.width,
        height: cfg.height,
        spp,
        seed,
        threads: Some(THREADS),
        max_depth: cfg.max_depth,
        ..RenderSettings::default()
    };
    let t0 = Instant::now();
    let out = render(scene, &s, &RenderControl::default()).expect("render");
    let secs = t0.elapsed().as_secs_f64();
    let n = out.film.beauty.len() as f64;
    let alpha = out.film.beauty.iter().map(|p| p[3] as f64).sum::<f64>() / n;
    let img = out.film.beauty.iter().map(|p| [p[0], p[1], p[2]]).collect();
    (img, secs, alpha)
}

fn mean(a: &Image) -> f64 {
    a.iter().flatten().map(|&x| x as f64).sum::<f64>() / (3 * a.len()) as f64
}

fn mse(a: &Image, b: &Image) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / (3 * a.len()) as f64
}

/// A converged image: the mean of two half renders, and the MSE of the noise left in it.
struct Converged {
    img: Image,
    noise_mse: f64,
    secs: f64,
    alpha: f64,
}

fn converged(scene: &Scene, cfg: &Config, spp: u32, seed: u64) -> Converged {
    let half = (spp / 2).max(1);
    let (a, ta, aa) = render_img(scene, cfg, half, seed);
    let (b, tb, ab) = render_img(scene, cfg, half, seed + 1000);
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
fn rel_rmse_corrected(a: &Image, a_noise: f64, r: &Converged) -> f64 {
    (mse(a, &r.img) - a_noise - r.noise_mse).max(0.0).sqrt() / mean(&r.img)
}

/// spp at which the ladder `(spp, relative RMSE)` first reaches `target` (log–log
/// interpolation between rungs; beyond the last rung, the `1/√spp` law from it).
fn spp_for(ladder: &[(u32, f64)], target: f64) -> (f64, bool) {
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn mesh_bytes(m: &Mesh) -> usize {
    m.positions.len() * 12
        + m.normals.as_ref().map_or(0, |n| n.len() * 12)
        + m.uvs.as_ref().map_or(0, |u| u.len() * 8)
        + m.indices.len() * 12
}

fn kib(b: usize) -> String {
    if b >= 1 << 20 {
        format!("{:.2} MiB", b as f64 / (1u64 << 20) as f64)
    } else {
        format!("{:.1} KiB", b as f64 / 1024.0)
    }
}

struct Case {
    name: &'static str,
    params: WovenParams,
    cloth: ExplicitYarnCloth,
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let cfg = if quick {
        Config {
            width: 48,
            height: 36,
            max_depth: 8,
            ref_spp: 64,
            ladder_max: 16,
            timing_spp: 4,
            timing_reps: 2,
            abl_ref_spp: 64,
            abl_spp: 16,
        }
    } else {
        Config {
            width: 96,
            height: 72,
            max_depth: 8,
            ref_spp: 768,
            ladder_max: 256,
            timing_spp: 8,
            timing_reps: 5,
            abl_ref_spp: 512,
            abl_spp: 128,
        }
    };
    let t_start = Instant::now();
    let pixels = (cfg.width * cfg.height) as f64;
    let layout = ClothLayout::new(SIZE, SIZE);
    let cases: Vec<Case> = [
        ("plain", WeavePattern::plain()),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill"),
        ),
        ("basket 2x2", WeavePattern::basket(2).expect("basket")),
    ]
    .into_iter()
    .map(|(name, pattern)| {
        let params = cloth_params(pattern);
        let cloth = ExplicitYarnCloth::new(&params, &layout).expect("explicit cloth");
        Case {
            name,
            params,
            cloth,
        }
    })
    .collect();
    let view = standard_view(Affine3A::IDENTITY, FOV);

    println!(
        "# Surface model vs explicit yarns ({} mode)\n",
        if quick { "quick" } else { "full" }
    );
    println!(
        "{}×{} px, {YARNS}×{YARNS} yarns on a {SIZE}×{SIZE} footprint, `Preset::CottonPlain` yarns \
         (appearance and fibres) with `WeaveParams::new` geometry (touching yarns, mesh at the mid-surface, default parallax, \
         shadowing on), max depth 8, MIS, {THREADS} threads. Camera at (0, −1, 1.2) looking at the \
         cloth centre (40° from the normal), vertical fov 28°. Lights: point light of intensity \
         2 at the camera + (0.25, 0, 0.15), delta directional light of irradiance 1.5 at 30° \
         elevation (to_light (0.7, 0.4, 0.46)), constant environment 0.05. The explicit tubes \
         are swept along the surface model's own centrelines (same pattern, tiling, radii, mesh \
         height; {} rings per cell, {} vertices per ring).\n",
        cfg.width, cfg.height, layout.segments_along_per_cell, layout.segments_around
    );

    // --- 1. time per sample, interleaved ---
    let scenes: Vec<(Scene, Scene)> = cases
        .iter()
        .map(|c| {
            (
                surface_scene(&c.params, &view),
                explicit_scene(&c.cloth, &view),
            )
        })
        .collect();
    println!("## 1. Time per sample (camera path incl. all bounces and shadow rays)\n");
    println!(
        "{} spp per render, {} renders per model, interleaved surface/explicit; median.\n",
        cfg.timing_spp, cfg.timing_reps
    );
    println!(
        "| pattern | tube triangles | surface µs/sample | explicit µs/sample | explicit / surface |"
    );
    println!("|---|---:|---:|---:|---:|");
    let mut per_sample = Vec::new();
    for (c, (s, e)) in cases.iter().zip(&scenes) {
        let (mut ts, mut te) = (Vec::new(), Vec::new());
        // Untimed warm-up (thread pool, caches, page faults of the BVH).
        render_img(s, &cfg, 1, 99);
        render_img(e, &cfg, 1, 99);
        for rep in 0..cfg.timing_reps {
            let seed = 100 + rep as u64;
            ts.push(render_img(s, &cfg, cfg.timing_spp, seed).1);
            te.push(render_img(e, &cfg, cfg.timing_spp, seed).1);
        }
        let n = pixels * cfg.timing_spp as f64;
        let (us_s, us_e) = (median(ts) / n * 1e6, median(te) / n * 1e6);
        per_sample.push((us_s, us_e));
        println!(
            "| {} | {} | {:.2} | {:.2} | {:.2} |",
            c.name,
            c.cloth.triangle_count(),
            us_s,
            us_e,
            us_e / us_s
        );
    }

    // --- 2. and 3. convergence and bias ---
    let mut refs = Vec::new();
    for (s, e) in &scenes {
        refs.push((
            converged(s, &cfg, cfg.ref_spp, 1),
            converged(e, &cfg, cfg.ref_spp, 1),
        ));
    }
    let mut ladder = vec![1u32];
    while *ladder.last().expect("ladder") < cfg.ladder_max {
        let n = ladder.last().expect("ladder") * 2;
        ladder.push(n);
    }
    println!("\n## 2. Time to a given noise level against each model's own converged image\n");
    println!(
        "Converged image: {} spp (two seeds). Ladder: {:?} spp (seed 7), relative RMSE with the \
         converged image's noise removed; spp to reach the target by log–log interpolation \
         between rungs (`*`: extrapolated by 1/√spp beyond the last rung); seconds = spp × \
         pixels × the §1 time per sample (the last column: the \
         ladder renders' own time per sample, not interleaved, for comparison).\n",
        cfg.ref_spp, ladder
    );
    println!(
        "| pattern | model | rel. RMSE at {} | at {} spp | spp @10% | s @10% | spp @5% | s @5% | spp @2% | s @2% | ladder µs/sample |",
        ladder[0],
        ladder.last().expect("ladder")
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut speedups = Vec::new();
    for ((c, (s, e)), ((rs, re), &(us_s, us_e))) in
        cases.iter().zip(&scenes).zip(refs.iter().zip(&per_sample))
    {
        let mut secs_at = Vec::new();
        for (label, scene, r, us) in [("surface", s, rs, us_s), ("explicit", e, re, us_e)] {
            let mut ladder_secs = 0.0;
            let rungs: Vec<(u32, f64)> = ladder
                .iter()
                .map(|&n| {
                    let (img, t, _) = render_img(scene, &cfg, n, 7);
                    ladder_secs += t;
                    (n, rel_rmse_corrected(&img, 0.0, r))
                })
                .collect();
            let ladder_us = ladder_secs / (pixels * ladder.iter().sum::<u32>() as f64) * 1e6;
            let mut cells = Vec::new();
            let mut secs = Vec::new();
            for target in TARGETS {
                let (spp, inside) = spp_for(&rungs, target);
                let t = spp * pixels * us * 1e-6;
                secs.push(t);
                let star = if inside { "" } else { "*" };
                cells.push(format!("{spp:.1}{star} | {t:.3}{star}"));
            }
            secs_at.push(secs);
            println!(
                "| {} | {} | {:.2}% | {:.2}% | {} | {} | {} | {:.2} |",
                c.name,
                label,
                100.0 * rungs[0].1,
                100.0 * rungs.last().expect("rungs").1,
                cells[0],
                cells[1],
                cells[2],
                ladder_us
            );
        }
        let ratio: Vec<f64> = (0..TARGETS.len())
            .map(|k| secs_at[1][k] / secs_at[0][k])
            .collect();
        speedups.push((c.name, ratio));
    }
    println!(
        "\nSpeed-up of the surface model at equal noise (explicit seconds / surface seconds):\n"
    );
    println!("| pattern | @10% | @5% | @2% |");
    println!("|---|---:|---:|---:|");
    for (name, r) in &speedups {
        println!("| {name} | {:.2}× | {:.2}× | {:.2}× |", r[0], r[1], r[2]);
    }

    println!("\n## 3. Bias: surface model vs explicit tubes, converged images\n");
    println!(
        "Relative to the explicit image's mean. RMSE with both images' noise removed; the \
         noise floor is what was removed. The last three rows (plain only): the surface model \
         with `fibre_detail = false` (smooth cylinder frame, AO 1; the tubes are smooth and have \
         no ply/fibre AO), and both models with direct lighting only (max depth 1, half the \
         spp).\n"
    );
    println!(
        "| pattern | surface mean | explicit mean | rel. mean diff | rel. RMSE | noise floor | coverage s / e |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    // The plain cloth once more with the fibre detail off (smooth cylinder frame, AO 1: the
    // explicit tubes are smooth and carry no ply/fibre AO, model.md §10.2).
    let mut smooth = cases[0].params.clone();
    smooth.fibre_detail = false;
    let smooth_ref = converged(&surface_scene(&smooth, &view), &cfg, cfg.ref_spp, 1);
    // Direct lighting only (max depth 1), half the spp: separates the first-vertex shading
    // from the multiple scattering (inside the tubes, between yarns).
    let direct = Config {
        max_depth: 1,
        ..cfg.clone()
    };
    let direct_spp = (cfg.ref_spp / 2).max(2);
    let explicit_direct = converged(&scenes[0].1, &direct, direct_spp, 1);
    let surface_direct = converged(&scenes[0].0, &direct, direct_spp, 1);
    let smooth_direct = converged(&surface_scene(&smooth, &view), &direct, direct_spp, 1);
    let rows = cases
        .iter()
        .zip(&refs)
        .map(|(c, (rs, re))| (c.name.to_string(), rs, re))
        .chain([
            (
                "plain, fibre detail off".to_string(),
                &smooth_ref,
                &refs[0].1,
            ),
            (
                "plain, direct only (max depth 1)".to_string(),
                &surface_direct,
                &explicit_direct,
            ),
            (
                "plain, fibre detail off, direct only".to_string(),
                &smooth_direct,
                &explicit_direct,
            ),
        ]);
    for (name, rs, re) in rows {
        let (ms, me) = (mean(&rs.img), mean(&re.img));
        println!(
            "| {} | {:.4} | {:.4} | {:+.1}% | {:.1}% | {:.1}% | {:.3} / {:.3} |",
            name,
            ms,
            me,
            100.0 * (ms - me) / me,
            100.0 * rel_rmse_corrected(&rs.img, rs.noise_mse, re),
            100.0 * (rs.noise_mse + re.noise_mse).sqrt() / me,
            rs.alpha,
            re.alpha
        );
    }
    let ref_secs: f64 = refs.iter().map(|(a, b)| a.secs + b.secs).sum();

    // --- 4. storage ---
    println!("\n## 4. Storage\n");
    println!(
        "Surface model: `WeavePattern::memory_bytes` (bits + transition counts) + \
         `WovenMaterial::texture_bytes` (both families' baked textures); the quad itself (4 \
         vertices) not counted. Explicit: the two render meshes as built by \
         `ExplicitYarnCloth` (un-indexed: position 12 B + normal 12 B + uv 8 B per corner, 12 B \
         per triangle), BVH not counted. The surface model's bytes do not grow with the yarn count; \
         the tubes' grow with the number of crossings (last column: this tessellation density \
         scaled to 1000×1000 yarns).\n"
    );
    println!(
        "| pattern | pattern bytes | texture bytes | surface total | tube triangles | tube mesh bytes | ratio | tube bytes / crossing | tubes at 1000×1000 yarns (linear) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for c in &cases {
        let pb = c.params.weave.pattern.memory_bytes();
        let tb = WovenMaterial::new(c.params.clone())
            .expect("woven material")
            .texture_bytes();
        let eb = mesh_bytes(&c.cloth.warp_mesh) + mesh_bytes(&c.cloth.weft_mesh);
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.0}× | {:.0} | {:.1} GiB |",
            c.name,
            pb,
            tb,
            kib(pb + tb),
            c.cloth.triangle_count(),
            kib(eb),
            eb as f64 / (pb + tb) as f64,
            eb as f64 / (YARNS * YARNS) as f64,
            eb as f64 / (YARNS * YARNS) as f64 * 1e6 / (1u64 << 30) as f64,
        );
    }

    // --- 5. Fig. 12 ablation (plain) ---
    let plain = &cases[0];
    let eye = close_up_eye();
    let tilt = Affine3A::from_rotation_x(-TILT_DEGREES.to_radians());
    let abl_views = [
        (
            "point light at the camera",
            View {
                camera: camera(eye, FOV),
                eye,
                lights: vec![Light::Point {
                    position: eye,
                    intensity: Vec3::splat(2.0),
                }],
                env: Vec3::ZERO,
                to_world: Affine3A::IDENTITY,
            },
        ),
        (
            "sharp directional light",
            View {
                camera: camera(eye, FOV),
                eye,
                lights: vec![sharp_sun()],
                env: Vec3::ZERO,
                to_world: Affine3A::IDENTITY,
            },
        ),
        (
            "grazing view (cloth tilted, §2 lights)",
            standard_view(tilt, GRAZING_FOV),
        ),
    ];
    println!(
        "\n## 5. Fig. 12 ablation (plain): surface variants vs the converged explicit reference\n"
    );
    println!(
        "Explicit reference {} spp, each surface variant {} spp (two seeds each); relative RMSE \
         with both images' noise removed; mean difference relative to the explicit mean.\n",
        cfg.abl_ref_spp, cfg.abl_spp
    );
    println!(
        "| view | view angle | parallax | shadowing | fibre detail | rel. RMSE | rel. mean diff | noise floor |"
    );
    println!("|---|---:|---|---|---|---:|---:|---:|");
    for (label, v) in &abl_views {
        let normal = v.to_world.transform_vector3(Vec3::Z);
        let angle = normal
            .dot((v.eye).normalize())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        let re = converged(&explicit_scene(&plain.cloth, v), &cfg, cfg.abl_ref_spp, 11);
        let me = mean(&re.img);
        // Parallax × shadowing with the fibre detail off (the tubes are smooth: no ply frame,
        // no fibre AO), then the full model (fibre detail on) for comparison.
        let variants = [
            (true, true, false),
            (true, false, false),
            (false, true, false),
            (false, false, false),
            (true, true, true),
        ];
        for (parallax, shadowing, fibre) in variants {
            let mut p = plain.params.clone();
            if !parallax {
                p.weave.parallax = ParallaxMode::Off;
            }
            p.shadowing = shadowing;
            p.fibre_detail = fibre;
            let rs = converged(&surface_scene(&p, v), &cfg, cfg.abl_spp, 21);
            let ms = mean(&rs.img);
            let on = |b: bool| if b { "on" } else { "off" };
            println!(
                "| {label} | {angle:.0}° | {} | {} | {} | {:.1}% | {:+.1}% | {:.1}% |",
                on(parallax),
                on(shadowing),
                on(fibre),
                100.0 * rel_rmse_corrected(&rs.img, rs.noise_mse, &re),
                100.0 * (ms - me) / me,
                100.0 * (rs.noise_mse + re.noise_mse).sqrt() / me,
            );
        }
        eprintln!("[{label}: explicit coverage {:.3}]", re.alpha);
    }
    println!(
        "\nTotal wall time {:.0} s (converged images of §2–3: {:.0} s).",
        t_start.elapsed().as_secs_f64(),
        ref_secs
    );
}
