//! Surface model vs explicit yarns (paper §7.1, Table 1, Fig. 12).
//!
//! For plain, twill 2/2, basket 2×2 and satin 5 close-ups under the same lights (a point light near the
//! camera, a sharp directional light, a dim constant environment) and the same camera, renders
//! the texture-free surface model (`Material::Woven` on a quad) and the explicit-yarn reference
//! (`ExplicitYarnCloth`, tessellated tubes on the same footprint; the tubes are swept along the
//! model's own centrelines, radii and mesh height, and carry the surface model's ply and fibre
//! detail: the faithful reference; the smooth tubes, `fibre_detail = false`, where stated) and
//! prints Markdown tables of
//!
//! 1. time per sample (same process, interleaved, 2 threads), and the reference's own cost
//!    (faithful and smooth tubes: µs per sample, rays per second);
//! 2. spp and seconds to reach 10 %, 5 % and 2 % relative RMSE against each model's *own*
//!    converged image, and the speed-up (explicit seconds / surface seconds at equal noise),
//!    both at the same depth (8 / 8) and with the paper's Table 1 protocol (paper §7.1, text
//!    after Table 1; docs/model.md §10.1): the surface model with a single cloth bounce (max
//!    depth 1) against the explicit yarns at depth 8, which need 2–4 bounces to leave the cloth;
//! 3. the bias between the two converged images (relative mean difference, relative RMSE) for
//!    both protocols, plus, for plain: both models with the fibre detail off (smooth cylinder
//!    frame and smooth tubes), the surface model against the smooth tubes, and each pair with
//!    direct lighting only;
//! 4. storage: pattern bits + textures vs the tube meshes;
//! 5. the Fig. 12 ablation on plain: parallax on/off × shadowing on/off (fibre detail on) and
//!    the model without fibre detail, against the converged faithful reference, for a point
//!    light at the camera, a sharp directional light and a grazing view (cloth tilted);
//! 6. pictures `docs/images/sve_{plain,twill,basket,satin}.png` (surface | explicit | error map
//!    of the converged images; the quick run writes them to the temp dir instead).
//!
//! Image size 96×72 (quick: 48×36). Yarns per family: 16 (satin 5: 15, whole tiles).
//!
//! `cargo run --release -p woven-render --example surface_vs_explicit -- [plain] [twill]
//! [basket] [satin] [quick]`: the patterns named (all four when none is); the plain-only rows of
//! §3 and the ablation of §5 need `plain` among them.
//!
//! Error measures: see `support/measure.rs` (relative RMSE against two-seed converged images,
//! the references' own noise removed in quadrature).

#[path = "support/measure.rs"]
mod measure;
#[allow(dead_code)]
#[path = "support/pictures.rs"]
mod pictures;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{Affine3A, Vec3};
use woven_core::ParallaxMode;
use woven_core::WeaveParams;
use woven_core::{Face, WeavePattern};
use woven_core::{Preset, WovenMaterial, WovenParams};
use woven_render::*;

use measure::{Converged, Image, mean, median, rel_rmse_corrected, spp_for};
use pictures::Picture;

/// Footprint side (world units) of the square cloth, centred at the origin, normal `+z`.
const SIZE: f32 = 2.0;
/// Yarns per family across the footprint (rounded down to whole tiles).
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

/// The render settings of `cfg` (spp and seed are set per render).
fn base(cfg: &Config) -> RenderSettings {
    RenderSettings {
        width: cfg.width,
        height: cfg.height,
        threads: Some(THREADS),
        max_depth: cfg.max_depth,
        ..RenderSettings::default()
    }
}

fn render_img(scene: &Scene, cfg: &Config, spp: u32, seed: u64) -> (Image, f64, f64) {
    measure::render_img(scene, &base(cfg), spp, seed)
}

fn converged(scene: &Scene, cfg: &Config, spp: u32, seed: u64) -> Converged {
    measure::converged(scene, &base(cfg), spp, seed)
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

/// Where the pictures go: `docs/images/` of the repository (full run), the temp dir (quick).
fn picture_dir(quick: bool) -> PathBuf {
    if quick {
        std::env::temp_dir()
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/images")
    }
}

struct Case {
    name: &'static str,
    /// Picture file name.
    picture: &'static str,
    /// Yarns per family on the footprint.
    yarns: usize,
    params: WovenParams,
    /// The faithful tubes (ply and fibre detail).
    cloth: ExplicitYarnCloth,
    /// The smooth tubes (`fibre_detail = false`).
    smooth: ExplicitYarnCloth,
}

/// The plain-only images of §3: the smooth pair, and both pairs with direct light only.
struct PlainExtras {
    smooth_ref: Converged,
    smooth_tubes: Converged,
    explicit_direct: Converged,
    surface_direct: Converged,
    smooth_direct: Converged,
    smooth_tubes_direct: Converged,
}

/// Seconds and traced rays (camera-path and shadow rays) of one render.
fn render_cost(scene: &Scene, cfg: &Config, spp: u32, seed: u64) -> (f64, u64) {
    let s = RenderSettings {
        spp,
        seed,
        ..base(cfg)
    };
    let t0 = Instant::now();
    let out = render(scene, &s, &RenderControl::default()).expect("render");
    (
        t0.elapsed().as_secs_f64(),
        out.stats.rays + out.stats.shadow_rays,
    )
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
    let all = [
        ("plain", "plain", "sve_plain.png", WeavePattern::plain()),
        (
            "twill",
            "twill 2/2",
            "sve_twill.png",
            WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill"),
        ),
        (
            "basket",
            "basket 2x2",
            "sve_basket.png",
            WeavePattern::basket(2).expect("basket"),
        ),
        (
            "satin",
            "satin 5",
            "sve_satin.png",
            WeavePattern::satin(5, 2, Face::Warp).expect("satin"),
        ),
    ];
    let named = |key: &str| std::env::args().any(|a| a == key);
    let any_named = all.iter().any(|(key, ..)| named(key));
    let cases: Vec<Case> = all
        .into_iter()
        .filter(|(key, ..)| !any_named || named(key))
        .map(|(_, name, picture, pattern)| {
            let yarns = (YARNS as usize / pattern.width()) * pattern.width();
            let params = cloth_params(pattern);
            let cloth = ExplicitYarnCloth::new(&params, &layout).expect("explicit cloth");
            let mut sp = params.clone();
            sp.fibre_detail = false;
            let smooth = ExplicitYarnCloth::new(&sp, &layout).expect("explicit cloth");
            Case {
                name,
                picture,
                yarns,
                params,
                cloth,
                smooth,
            }
        })
        .collect();
    let view = standard_view(Affine3A::IDENTITY, FOV);

    println!(
        "# Surface model vs explicit yarns ({} mode)\n",
        if quick { "quick" } else { "full" }
    );
    println!(
        "{}×{} px, {YARNS}×{YARNS} yarns (satin 5: 15×15, whole tiles) on a {SIZE}×{SIZE} footprint, `Preset::CottonPlain` yarns \
         (appearance and fibres) with `WeaveParams::new` geometry (touching yarns, mesh at the mid-surface, default parallax, \
         shadowing on), max depth 8, MIS, {THREADS} threads. Camera at (0, −1, 1.2) looking at the \
         cloth centre (40° from the normal), vertical fov 28°. Lights: point light of intensity \
         2 at the camera + (0.25, 0, 0.15), delta directional light of irradiance 1.5 at 30° \
         elevation (to_light (0.7, 0.4, 0.46)), constant environment 0.05. The explicit tubes \
         are swept along the surface model's own centrelines (same pattern, tiling, radii, mesh \
         height; {} rings per cell, {} vertices per ring) and carry the surface model's ply and \
         fibre detail (the faithful reference) unless called smooth.\n",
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
    let smooth_scenes: Vec<Scene> = cases
        .iter()
        .map(|c| explicit_scene(&c.smooth, &view))
        .collect();
    // The paper's Table 1 protocol (paper §7.1, text after Table 1): the surface model with a
    // single cloth bounce (max depth 1: direct light at the first vertex, the BSDF-sampled
    // ray may still reach the environment), the explicit yarns with the depth they need.
    let cfg1 = Config {
        max_depth: 1,
        ..cfg.clone()
    };
    println!("## 1. Time per sample (camera path incl. all bounces and shadow rays)\n");
    println!(
        "{} spp per render, {} renders per model, interleaved surface / surface 1 bounce / \
         explicit; median.\n",
        cfg.timing_spp, cfg.timing_reps
    );
    println!(
        "| pattern | tube triangles | surface µs/sample | surface, 1 bounce µs/sample | explicit µs/sample | explicit smooth µs/sample | explicit / surface | explicit / surface 1 bounce |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut per_sample = Vec::new();
    let mut ray_rates = Vec::new();
    for ((c, (s, e)), es) in cases.iter().zip(&scenes).zip(&smooth_scenes) {
        let (mut ts, mut t1, mut te, mut tm) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut rays_e, mut rays_m) = (0u64, 0u64);
        // Untimed warm-up (thread pool, caches, page faults of the BVH).
        render_img(s, &cfg, 1, 99);
        render_img(e, &cfg, 1, 99);
        render_img(es, &cfg, 1, 99);
        for rep in 0..cfg.timing_reps {
            let seed = 100 + rep as u64;
            ts.push(render_img(s, &cfg, cfg.timing_spp, seed).1);
            t1.push(render_img(s, &cfg1, cfg.timing_spp, seed).1);
            let (t, r) = render_cost(e, &cfg, cfg.timing_spp, seed);
            te.push(t);
            rays_e += r;
            let (t, r) = render_cost(es, &cfg, cfg.timing_spp, seed);
            tm.push(t);
            rays_m += r;
        }
        let n = pixels * cfg.timing_spp as f64;
        let us = |t: &[f64]| median(t.to_vec()) / n * 1e6;
        let rate = |r: u64, t: &[f64]| r as f64 / t.iter().sum::<f64>() / 1e6;
        ray_rates.push((
            rate(rays_e, &te),
            rate(rays_m, &tm),
            rays_e as f64 / (n * cfg.timing_reps as f64),
            rays_m as f64 / (n * cfg.timing_reps as f64),
        ));
        let (us_s, us_1, us_e, us_m) = (us(&ts), us(&t1), us(&te), us(&tm));
        per_sample.push((us_s, us_1, us_e));
        println!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            c.name,
            c.cloth.triangle_count(),
            us_s,
            us_1,
            us_e,
            us_m,
            us_e / us_s,
            us_e / us_1
        );
    }
    println!(
        "\nThe reference's own cost (same renders): rays traced per second (camera-path and \
         shadow rays, 2 threads) and per sample.\n"
    );
    println!(
        "| pattern | faithful Mrays/s | faithful rays/sample | smooth Mrays/s | smooth rays/sample |"
    );
    println!("|---|---:|---:|---:|---:|");
    for (c, (re, rm, pe, pm)) in cases.iter().zip(&ray_rates) {
        println!("| {} | {re:.2} | {pe:.2} | {rm:.2} | {pm:.2} |", c.name);
    }

    // --- 2. and 3. convergence and bias ---
    // (surface, surface 1 bounce, explicit) converged images per pattern.
    let mut refs = Vec::new();
    for (s, e) in &scenes {
        refs.push((
            converged(s, &cfg, cfg.ref_spp, 1),
            converged(s, &cfg1, cfg.ref_spp, 1),
            converged(e, &cfg, cfg.ref_spp, 1),
        ));
    }
    let ladder = measure::ladder(cfg.ladder_max);
    // On a lone flat quad every path leaves the cloth after one scattering event, so the
    // 1-bounce images should equal the depth-8 ones; print how far apart they are.
    let max_diff = refs
        .iter()
        .flat_map(|(a, b, _)| a.img.iter().flatten().zip(b.img.iter().flatten()))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    println!("\n## 2. Time to a given noise level against each model's own converged image\n");
    println!(
        "Converged image: {} spp (two seeds). Ladder: {:?} spp (seed 7), relative RMSE with the \
         converged image's noise removed; spp to reach the target by log–log interpolation \
         between rungs (`*`: extrapolated by 1/√spp beyond the last rung); seconds = spp × \
         pixels × the §1 time per sample (the last column: the \
         ladder renders' own time per sample, not interleaved, for comparison). \"surface, 1 \
         bounce\" is the paper's Table 1 protocol (max depth 1 for the surface model; the \
         explicit yarns keep depth 8). Largest |difference| between the surface model's \
         converged images at depth 8 and at depth 1, over all pixels, channels and patterns: \
         {max_diff:e}.\n",
        cfg.ref_spp, ladder
    );
    println!(
        "| pattern | model | rel. RMSE at {} | at {} spp | spp @10% | s @10% | spp @5% | s @5% | spp @2% | s @2% | ladder µs/sample |",
        ladder[0],
        ladder.last().expect("ladder")
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut speedups = Vec::new();
    for ((c, (s, e)), ((rs, r1, re), &(us_s, us_1, us_e))) in
        cases.iter().zip(&scenes).zip(refs.iter().zip(&per_sample))
    {
        let mut secs_at = Vec::new();
        for (label, scene, r, us, conf) in [
            ("surface", s, rs, us_s, &cfg),
            ("surface, 1 bounce", s, r1, us_1, &cfg1),
            ("explicit", e, re, us_e, &cfg),
        ] {
            let mut ladder_secs = 0.0;
            let rungs: Vec<(u32, f64)> = ladder
                .iter()
                .map(|&n| {
                    let (img, t, _) = render_img(scene, conf, n, 7);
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
        let ratio = |k: usize| -> Vec<f64> {
            (0..TARGETS.len())
                .map(|t| secs_at[2][t] / secs_at[k][t])
                .collect()
        };
        speedups.push((c.name, ratio(0), ratio(1)));
    }
    println!(
        "\nSpeed-up of the surface model at equal noise (explicit seconds / surface seconds), \
         same depth (8 / 8) and the paper's protocol (surface 1 bounce / explicit 8):\n"
    );
    println!("| pattern | @10% | @5% | @2% | 1 bounce @10% | 1 bounce @5% | 1 bounce @2% |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (name, r, r1) in &speedups {
        println!(
            "| {name} | {:.2}× | {:.2}× | {:.2}× | {:.2}× | {:.2}× | {:.2}× |",
            r[0], r[1], r[2], r1[0], r1[1], r1[2]
        );
    }

    println!("\n## 3. Bias: surface model vs explicit tubes, converged images\n");
    println!(
        "Relative to the explicit image's mean. RMSE with both images' noise removed; the \
         noise floor is what was removed. Rows \"…, surface 1 bounce\": the surface model at max \
         depth 1 (the paper's Table 1 protocol) against the explicit tubes at depth 8. The last \
         four rows (plain only): both models with `fibre_detail = false` (smooth cylinder frame \
         and smooth tubes, AO 1), the full surface model against the smooth tubes, and the \
         faithful and the smooth pair with direct lighting only (max depth 1, half the \
         spp).\n"
    );
    println!(
        "| pattern | surface mean | explicit mean | rel. mean diff | rel. RMSE | noise floor | coverage s / e |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    let rows: Vec<(String, &Converged, &Converged)> = cases
        .iter()
        .zip(&refs)
        .map(|(c, (rs, _, re))| (c.name.to_string(), rs, re))
        .chain(
            cases
                .iter()
                .zip(&refs)
                .map(|(c, (_, r1, re))| (format!("{}, surface 1 bounce", c.name), r1, re)),
        )
        .collect();
    let plain_index = cases.iter().position(|c| c.name == "plain");
    // The plain cloth once more with the fibre detail off (smooth cylinder frame, AO 1: the
    // explicit tubes are smooth and carry no ply/fibre AO, docs/model.md §10.2), and both
    // pairs with direct lighting only (max depth 1), half the spp: separates the first-vertex
    // shading from the multiple scattering (inside the tubes, between yarns).
    let extras = plain_index.map(|pi| {
        let mut smooth = cases[pi].params.clone();
        smooth.fibre_detail = false;
        let direct = Config {
            max_depth: 1,
            ..cfg.clone()
        };
        let direct_spp = (cfg.ref_spp / 2).max(2);
        let smooth_surface = surface_scene(&smooth, &view);
        PlainExtras {
            smooth_ref: converged(&smooth_surface, &cfg, cfg.ref_spp, 1),
            smooth_tubes: converged(&smooth_scenes[pi], &cfg, cfg.ref_spp, 1),
            explicit_direct: converged(&scenes[pi].1, &direct, direct_spp, 1),
            surface_direct: converged(&scenes[pi].0, &direct, direct_spp, 1),
            smooth_direct: converged(&smooth_surface, &direct, direct_spp, 1),
            smooth_tubes_direct: converged(&smooth_scenes[pi], &direct, direct_spp, 1),
        }
    });
    let mut extra: Vec<(String, &Converged, &Converged)> = Vec::new();
    if let (Some(pi), Some(x)) = (plain_index, &extras) {
        extra.extend([
            (
                "plain, fibre detail off in both (smooth tubes)".to_string(),
                &x.smooth_ref,
                &x.smooth_tubes,
            ),
            (
                "plain, surface with fibre detail vs smooth tubes".to_string(),
                &refs[pi].0,
                &x.smooth_tubes,
            ),
            (
                "plain, direct only (max depth 1)".to_string(),
                &x.surface_direct,
                &x.explicit_direct,
            ),
            (
                "plain, fibre detail off in both, direct only".to_string(),
                &x.smooth_direct,
                &x.smooth_tubes_direct,
            ),
        ]);
    }
    let rows = rows.into_iter().chain(extra);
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

    // --- pictures: surface | explicit | error map, converged images, central crop ---
    let dir = picture_dir(quick);
    println!(
        "\nPictures (surface | explicit | error map; same exposure: the explicit mean at linear \
         0.3; error ramp black → red → yellow → white at 0 → 1 × the explicit mean, mean \
         |Δ| over RGB) in {}:\n",
        dir.display()
    );
    for (c, (rs, _, re)) in cases.iter().zip(&refs) {
        let file = c.picture;
        let (w, h) = (cfg.width as usize, cfg.height as usize);
        let m = mean(&re.img) as f32;
        let crop_w = w - w / 12;
        let x0 = (w - crop_w) / 2;
        let panels = [
            Picture::from_linear(&rs.img, w, h, 0.3 / m),
            Picture::from_linear(&re.img, w, h, 0.3 / m),
            Picture::error_map(&rs.img, &re.img, w, h, m),
        ]
        .map(|p| p.crop(x0, 0, crop_w, h));
        let path = dir.join(file);
        let bytes = Picture::hstack(&panels, 2)
            .write_png(&path)
            .expect("write png");
        println!("- {}: {} ({bytes} bytes)", c.name, path.display());
    }
    let ref_secs: f64 = refs.iter().map(|(a, b, c)| a.secs + b.secs + c.secs).sum();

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
            eb as f64 / (c.yarns * c.yarns) as f64,
            eb as f64 / (c.yarns * c.yarns) as f64 * 1e6 / (1u64 << 30) as f64,
        );
    }

    // --- 5. Fig. 12 ablation (plain) ---
    if let Some(pi) = plain_index {
        ablation(&cases[pi], &cfg);
    }
    println!(
        "\nTotal wall time {:.0} s (converged images of §2–3: {:.0} s).",
        t_start.elapsed().as_secs_f64(),
        ref_secs
    );
}

/// §5: the Fig. 12 ablation on `plain`.
fn ablation(plain: &Case, cfg: &Config) {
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
        let re = converged(&explicit_scene(&plain.cloth, v), cfg, cfg.abl_ref_spp, 11);
        let me = mean(&re.img);
        // Parallax × shadowing with the fibre detail on (the faithful tubes carry it too), then
        // the model without fibre detail for comparison.
        let variants = [
            (true, true, true),
            (true, false, true),
            (false, true, true),
            (false, false, true),
            (true, true, false),
        ];
        for (parallax, shadowing, fibre) in variants {
            let mut p = plain.params.clone();
            if !parallax {
                p.weave.parallax = ParallaxMode::Off;
            }
            p.shadowing = shadowing;
            p.fibre_detail = fibre;
            let rs = converged(&surface_scene(&p, v), cfg, cfg.abl_spp, 21);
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
}
