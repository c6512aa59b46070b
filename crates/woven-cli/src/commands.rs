//! The subcommands: `render`, `validate`, `pattern`, `yarns`, `cloth`.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use woven_core::WeavePattern;
use woven_core::reference::{TubeParams, TubeSet};
use woven_render::{RenderControl, RenderOutput, RenderSettings, render};

use crate::args::{ClothArgs, PatternArgs, RenderArgs, ValidateArgs, YarnsArgs};
use crate::convert::{self, Overrides};
use crate::image_io::{Layer, OutputImage, write_exr_to, write_png_to, write_png8_to};
use crate::image_pattern::{GreyImage, ImagePatternOptions, pattern_from_image};
use crate::outputs::{self, Format};
use crate::part::{self, Provenance};
use crate::user_error::UserError;
use crate::weaves;
use crate::wif::Wif;
use crate::{budget, note, say, term};

/// A render stopped by a signal, its image written: exit with `code` (128 + the signal) after
/// printing `message`.
#[derive(Debug)]
pub struct Stopped {
    /// The exit code.
    pub code: u8,
    /// What was written where.
    pub message: String,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Stopped {}

/// What `render` and `validate` decide from the description alone, before building anything:
/// the settings, the output files (checked and reserved) and the memory estimate (checked).
struct Prepared {
    settings: RenderSettings,
    options: convert::OutputOptions,
    estimate: budget::Estimate,
    warnings: Vec<String>,
}

/// Parse the scene and decide everything that needs no building; `outputs` makes the output
/// requests from the output options. `Err` with every problem of the file when it has any.
fn prepare<'a>(
    scene: &Path,
    ov: &Overrides,
    max_memory: Option<u64>,
    outputs: impl FnOnce(&convert::OutputOptions) -> Vec<outputs::Request<'a>>,
) -> Result<(Prepared, Vec<outputs::Output>, convert::Parsed)> {
    let parsed = convert::parse(scene).map_err(UserError::from)?;
    let (settings, options) = match convert::settings(&parsed, ov) {
        Ok(x) if parsed.diags.is_empty() => x,
        _ => {
            // The file has problems: converting reports all of them.
            return Err(match convert::build(parsed, ov) {
                Err(d) => UserError::from(d).into(),
                Ok(_) => anyhow!("internal error: a scene with problems converted"),
            });
        }
    };
    let reqs = outputs(&options);
    let outs = outputs::plan(&reqs, &convert::input_files(&parsed))?;
    let estimate = budget::estimate(&parsed, &settings);
    budget::check(scene, &estimate, max_memory)?;
    let warnings = scene_warnings(&parsed.desc);
    Ok((
        Prepared {
            settings,
            options,
            estimate,
            warnings,
        },
        outs,
        parsed,
    ))
}

const CAMERA_SEES_NOTHING: &str = "the camera sees no surface (none of a 64x48 grid of its rays hits a shape): the image \
     shows only the environment";

/// What makes a scene render black or empty: no shapes, nothing that emits light.
fn scene_warnings(desc: &crate::scene_file::SceneDesc) -> Vec<String> {
    use crate::scene_file::material::MaterialKind;
    let mut w = Vec::new();
    if desc.shapes.is_empty() {
        w.push("the scene has no [[shape]]: the image shows only the environment".to_string());
    }
    let emits = desc
        .materials
        .iter()
        .any(|(_, m)| matches!(m.get_ref().kind, MaterialKind::Emission(..)));
    if desc.lights.is_empty() && !emits && desc.environment.is_none() {
        w.push(
            "the scene has no [[light]], no emission material and no [environment]: \
             the image will be black"
                .to_string(),
        );
    }
    w
}

/// Whether any of a 64 x 48 grid of camera rays (through pixel centres, pinhole for the lens
/// camera) hits a surface; `false` means the image shows only the environment.
fn camera_sees_a_surface(scene: &woven_render::Scene, s: &RenderSettings) -> bool {
    use glam::Vec3;
    use woven_render::Camera;
    let (look, fov, height) = match *scene.camera() {
        Camera::Perspective {
            look_at,
            fov_y_degrees,
        }
        | Camera::ThinLens {
            look_at,
            fov_y_degrees,
            ..
        } => (look_at, Some(fov_y_degrees), 0.0),
        Camera::Orthographic { look_at, height } => (look_at, None, height),
    };
    let forward = (look.target - look.eye).normalize_or_zero();
    let right = forward.cross(look.up).normalize_or_zero();
    let up = right.cross(forward);
    let aspect = s.width as f32 / s.height as f32;
    let (nx, ny) = (64, 48);
    (0..nx * ny).any(|k| {
        let x = ((k % nx) as f32 + 0.5) / nx as f32 * 2.0 - 1.0;
        let y = ((k / nx) as f32 + 0.5) / ny as f32 * 2.0 - 1.0;
        let (o, d) = match fov {
            Some(f) => {
                let t = (f.to_radians() * 0.5).tan();
                let d = forward + right * (x * t * aspect) + up * (y * t);
                (look.eye, d.normalize_or_zero())
            }
            None => {
                let h = height * 0.5;
                (look.eye + right * (x * h * aspect) + up * (y * h), forward)
            }
        };
        d != Vec3::ZERO && scene.hit_distance(o, d, f32::INFINITY).is_some()
    })
}

/// `woven render`.
pub fn render_cmd(a: &RenderArgs) -> Result<()> {
    let ov = Overrides {
        spp: a.spp,
        time: a.time,
        threads: a.threads,
        seed: a.seed,
        resolution: a.resolution,
        aovs: a
            .aov
            .clone()
            .map(|v| v.into_iter().filter(|s| !s.is_empty()).collect()),
        camera: a.camera.clone(),
        crop: a.crop,
        samples: a.samples,
    };
    let t_load = Instant::now();
    let (prep, mut outs, parsed) = prepare(&a.scene, &ov, a.max_memory, |o| {
        let (flag, exr) = match (&a.output, &o.exr) {
            (Some(p), _) => ("-o", p.clone()),
            (None, Some(p)) => ("[render] output", p.clone()),
            (None, None) => (
                "the default output",
                PathBuf::from(a.scene.file_stem().unwrap_or_default()).with_extension("exr"),
            ),
        };
        let mut reqs = vec![outputs::Request {
            flag,
            path: exr.clone(),
            format: Format::Exr,
        }];
        if !a.no_png {
            reqs.push(match &a.png {
                Some(p) => outputs::Request {
                    flag: "--png",
                    path: p.clone(),
                    format: Format::Png,
                },
                None => outputs::Request {
                    flag: "the preview (the EXR path with .png)",
                    path: exr.with_extension("png"),
                    format: Format::Png,
                },
            });
        }
        reqs
    })?;
    for w in &prep.warnings {
        note!("warning: {}: {w}", a.scene.display());
    }
    // A part of a split render carries where it comes from (see `part`).
    let provenance = if a.crop.is_some() || a.samples.is_some() {
        Some(
            Provenance::of(&parsed, &prep.settings, a.camera.as_deref())
                .map_err(|e| UserError(format!("{e:#}")))?,
        )
    } else {
        None
    };
    // From here the first SIGINT/SIGTERM stops the render gently (see `term`).
    term::begin_render();
    let loaded = convert::build(parsed, &ov).map_err(UserError::from)?;
    if loaded.scene.triangle_count() > 0 && !camera_sees_a_surface(&loaded.scene, &prep.settings) {
        note!("warning: {}: {CAMERA_SEES_NOTHING}", a.scene.display());
    }
    for w in loaded.woven.iter().flat_map(|w| &w.warnings) {
        note!("warning: {}: {w}", a.scene.display());
    }
    let quiet = a.quiet || !std::io::stdout().is_terminal();
    let s = &prep.settings;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    if !quiet {
        note!(
            "{}: {}x{}, {} spp{}, about {} of memory, scene loaded in {:.2} s",
            a.scene.display(),
            s.width,
            s.height,
            s.spp,
            s.time_budget
                .map(|t| format!(", budget {:.0} s", t.as_secs_f64()))
                .unwrap_or_default(),
            budget::bytes(prep.estimate.total()),
            t_load.elapsed().as_secs_f64()
        );
    }
    let progress = |p: woven_render::Progress| {
        let target = p.samples_per_pixel_target.max(1) as f64;
        let pass = (p.samples_per_pixel_pass_end - p.samples_per_pixel_done) as f64;
        let frac = (p.samples_per_pixel_done as f64
            + pass * p.tiles_done as f64 / p.tiles_total.max(1) as f64)
            / target;
        bar.set_position((frac * 1000.0) as u64);
        bar.set_message(format!("{} spp", p.samples_per_pixel_done));
    };
    let control = RenderControl {
        cancel: Some(&term::CANCEL),
        progress: Some(&progress),
    };
    let mut out = render(&loaded.scene, s, &control)
        .map_err(|e| UserError(format!("{}: {e}", a.scene.display())))?;
    bar.finish_and_clear();
    // Nothing complete to show: keep an existing output and write a name that says so.
    let partial = out.samples_per_pixel_reached == 0;
    if partial {
        for o in &mut outs {
            let p = outputs::partial_name(o.path());
            o.rename_target(p);
        }
    }
    let mut img = output_image(&out, s.seed, s.spp, a.timings);
    if let Some(p) = &provenance {
        let with_sums = s.samples() != (0, s.spp);
        part::mark_part(&mut img, &mut out.film, s, p, with_sums);
    }
    let mut outs = outs.into_iter();
    let exr = outs
        .next()
        .ok_or_else(|| anyhow!("internal error: no EXR output"))?;
    let exr_path = exr.path().to_path_buf();
    // The preview first: the EXR writer takes the image.
    let png_path = match outs.next() {
        Some(png) => {
            let p = png.path().to_path_buf();
            let (exposure, tone) = (prep.options.exposure, prep.options.tone);
            png.commit(|t| write_png_to(t, &img, exposure, tone))?;
            Some(p)
        }
        None => None,
    };
    exr.commit(|t| write_exr_to(t, img))?;
    let st = &out.stats;
    let secs = st.time.as_secs_f64().max(1e-9);
    let samples = out.film.samples.iter().map(|&n| n as u64).sum::<u64>();
    let mut line = format!(
        "{}: {:.2} s, {} spp reached, {:.3} Msamples/s, {:.3} Mrays/s, {} non-finite dropped",
        exr_path.display(),
        secs,
        out.samples_per_pixel_reached,
        samples as f64 / secs / 1e6,
        (st.rays + st.shadow_rays) as f64 / secs / 1e6,
        st.non_finite_dropped
    );
    let signal = term::interrupted_by();
    if st.stopped_early {
        line.push_str(&match signal {
            Some(sig) => format!(" (stopped by {})", term::signal_name(sig)),
            None => " (time budget)".to_string(),
        });
    }
    if let Some(p) = &png_path {
        line.push_str(&format!(", preview {}", p.display()));
    }
    say!("{line}");
    term::end_render();
    // The name the outputs would have had, for the message about a partial image.
    let kept = if partial {
        format!(
            " (no full pass was done, so an existing {} is left as it was)",
            exr_path
                .file_name()
                .map(|n| n.to_string_lossy().replace(".partial", ""))
                .unwrap_or_default()
        )
    } else {
        String::new()
    };
    if let Some(sig) = signal {
        return Err(Stopped {
            code: (128 + sig).clamp(0, 255) as u8,
            message: format!(
                "{}: stopped by {}; the image rendered so far ({} spp) is in {}{kept}",
                a.scene.display(),
                term::signal_name(sig),
                out.samples_per_pixel_reached,
                exr_path.display()
            ),
        }
        .into());
    }
    if partial {
        return Err(UserError(format!(
            "{}: the time budget (--time / [render] time) ran out before one full pass; the \
             incomplete image is in {}{kept}",
            a.scene.display(),
            exr_path.display()
        ))
        .into());
    }
    Ok(())
}

/// The EXR contents of a render: beauty RGBA, AOVs as `albedo.RGB`, `N.XYZ`, `Z`, metadata.
/// The render time (`woven.seconds`) is stored only with `timings`, so that by default the
/// same command writes the same bytes.
pub fn output_image(out: &RenderOutput, seed: u64, spp: u32, timings: bool) -> OutputImage {
    let f = &out.film;
    let mut layers = vec![Layer::new(
        "",
        &["R", "G", "B", "A"],
        f.beauty.iter().flatten().copied().collect(),
    )];
    for a in &f.aovs {
        // Layer and channel names come from woven-render (`albedo.R`, `N.X`, `Z`, `tau.V`, ...).
        layers.push(Layer::new(
            a.aov.name(),
            a.aov.channel_names(),
            a.data.clone(),
        ));
    }
    let mut metadata = vec![
        (
            "woven.samples".into(),
            out.samples_per_pixel_reached.to_string(),
        ),
        ("woven.spp_requested".into(), spp.to_string()),
        ("woven.seed".into(), seed.to_string()),
        (
            "woven.stopped_early".into(),
            out.stats.stopped_early.to_string(),
        ),
        (
            "woven.non_finite_dropped".into(),
            out.stats.non_finite_dropped.to_string(),
        ),
    ];
    if timings {
        metadata.push((
            "woven.seconds".into(),
            format!("{:.3}", out.stats.time.as_secs_f64()),
        ));
    }
    OutputImage {
        width: f.width as usize,
        height: f.height as usize,
        layers,
        metadata,
        ..OutputImage::default()
    }
}

/// `woven validate`: every problem, no render; the memory estimate and the warnings.
pub fn validate_cmd(a: &ValidateArgs) -> Result<()> {
    let ov = Overrides::default();
    let (prep, _, parsed) = prepare(&a.scene, &ov, a.max_memory, |_| Vec::new())?;
    let loaded = convert::build(parsed, &ov).map_err(UserError::from)?;
    let s = &prep.settings;
    say!(
        "{}: valid ({}x{}, {} spp, {} triangles)",
        a.scene.display(),
        s.width,
        s.height,
        s.spp,
        loaded.scene.triangle_count()
    );
    say!("memory estimate: {}", prep.estimate.describe());
    for w in &prep.warnings {
        say!("warning: {w}");
    }
    if loaded.scene.triangle_count() > 0 && !camera_sees_a_surface(&loaded.scene, s) {
        say!("warning: {CAMERA_SEES_NOTHING}");
    }
    for w in loaded.woven.iter().flat_map(|w| &w.warnings) {
        say!("warning: {w}");
    }
    for w in &loaded.woven {
        say!("material.{}:\n{}", w.name, indent(&w.report));
        say!("{}", indent(&colour_report(&w.material, &w.params)));
        if let Some(sp) = w.spacing {
            say!(
                "  yarn spacing: warp {:.4} mm, weft {:.4} mm ({:.1} ends/cm, {:.1} picks/cm)",
                sp.warp * 1e3,
                sp.weft * 1e3,
                0.01 / sp.warp,
                0.01 / sp.weft
            );
        }
        for f in &w.fits {
            say!("  {}", f.describe());
        }
    }
    Ok(())
}

/// Each family's colour at normal view: the reflectance, the range its body albedo can reach,
/// the diffuse transmittance and the albedo (docs/model.md §13).
fn colour_report(m: &woven_core::WovenMaterial, p: &woven_core::WovenParams) -> String {
    use crate::convert::rgb;
    use woven_core::YarnFamily;
    let r = m.reflectance();
    let mut out = Vec::new();
    for (i, (fam, name, fp)) in [
        (YarnFamily::Warp, "warp", &p.warp),
        (YarnFamily::Weft, "weft", &p.weft),
    ]
    .into_iter()
    .enumerate()
    {
        let f = &r[i];
        if f.coverage == 0.0 {
            out.push(format!("{name}: not seen from the front at normal view"));
            continue;
        }
        let albedo = m
            .colour_fit(fam)
            .map_or(fp.appearance.body_reflection, |c| c.albedo);
        let asked = match m.colour_fit(fam) {
            Some(c) if c.clamped => format!(" (colour {} out of range)", rgb(c.target)),
            Some(_) => " (= colour)".to_string(),
            None => String::new(),
        };
        out.push(format!(
            "{name}: reflectance {}{asked}, reachable {} .. {}, transmittance {}, body albedo {}, {:.0} % of the front",
            rgb(f.reflectance),
            rgb(f.range[0]),
            rgb(f.range[1]),
            rgb(f.transmittance),
            rgb(albedo),
            100.0 * f.coverage
        ));
    }
    out.join("\n")
}

fn indent(s: &str) -> String {
    s.lines()
        .map(|l| format!("  {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A pattern (and optional per-yarn colours) from a name or a file.
pub struct PatternSource {
    /// The pattern.
    pub pattern: WeavePattern,
    /// Per warp colour (linear), if the source has them.
    pub warp_colours: Vec<Option<[f32; 3]>>,
    /// Per weft colour (linear).
    pub weft_colours: Vec<Option<[f32; 3]>>,
}

/// Read a pattern source: an existing file by extension (`.wif`, pictures, else text), else a
/// weave name.
pub fn pattern_source(source: &str) -> Result<PatternSource> {
    let path = Path::new(source);
    let plain = |pattern| PatternSource {
        pattern,
        warp_colours: Vec::new(),
        weft_colours: Vec::new(),
    };
    if !path.is_file() {
        return match weaves::named(source) {
            Ok(p) => Ok(plain(p)),
            Err(e) => {
                if source.contains('.') || source.contains('/') {
                    Err(UserError(format!(
                        "file not found: {source} (and it is not a weave name: {e})"
                    ))
                    .into())
                } else {
                    Err(UserError(e.to_string()).into())
                }
            }
        };
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "wif" => {
            let w = Wif::read(path).map_err(|e| UserError(e.to_string()))?;
            Ok(PatternSource {
                pattern: w
                    .pattern()
                    .map_err(|e| UserError(format!("{source}: {e}")))?,
                warp_colours: w.warp_colours,
                weft_colours: w.weft_colours,
            })
        }
        "png" | "jpg" | "jpeg" | "hdr" => {
            let img = GreyImage::read(path).map_err(|e| UserError(e.to_string()))?;
            let (p, st) = pattern_from_image(&img, &ImagePatternOptions::new())
                .map_err(|e| UserError(format!("{source}: {e}")))?;
            note!(
                "{source}: {} cells flipped to cap floats at {}",
                st.flipped,
                crate::image_pattern::DEFAULT_MAX_FLOAT
            );
            Ok(plain(p))
        }
        _ => {
            let text =
                std::fs::read_to_string(path).with_context(|| format!("cannot read {source}"))?;
            Ok(plain(
                WeavePattern::parse(&text).map_err(|e| UserError(format!("{source}: {e}")))?,
            ))
        }
    }
}

/// Default drawdown colours (sRGB 8-bit): light warp, dark weft.
const WARP_RGB: [u8; 3] = [236, 226, 198];
const WEFT_RGB: [u8; 3] = [52, 72, 128];

/// `woven pattern`: the drawdown as a PNG (as on the cloth: U to the right, V up, so warp 0 is
/// the bottom row; a cell shows the warp colour where the warp is over) + the weavability report.
pub fn pattern_cmd(a: &PatternArgs) -> Result<()> {
    let out = plan_one("-o", &a.output, Format::Png, &a.source, Vec::new())?;
    let src = pattern_source(&a.source)?;
    let p = &src.pattern;
    let (h, w) = (p.height(), p.width());
    let cell = a.cell as usize;
    let rep = a.repeat as usize;
    let (iw, ih) = (w * rep * cell, h * rep * cell);
    if iw > 16384 || ih > 16384 {
        return Err(UserError(format!("the picture would be {iw}x{ih} pixels; reduce --cell or --repeat (at most 16384 per side)")).into());
    }
    let enc = |c: [f32; 3]| {
        c.map(|v| (crate::image_io::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8)
    };
    let colour = |list: &[Option<[f32; 3]>], k: usize, default: [u8; 3]| {
        list.get(k).copied().flatten().map_or(default, enc)
    };
    let mut rgb = vec![0u8; iw * ih * 3];
    for y in 0..ih {
        let i = (h * rep - 1 - y / cell) % h;
        for x in 0..iw {
            let j = (x / cell) % w;
            let mut c = if p.get(i as i64, j as i64) {
                colour(&src.warp_colours, i, WARP_RGB)
            } else {
                colour(&src.weft_colours, j, WEFT_RGB)
            };
            if cell >= 4 && (x % cell == 0 || y % cell == 0) {
                c = c.map(|v| (v as u16 * 3 / 4) as u8);
            }
            rgb[(y * iw + x) * 3..][..3].copy_from_slice(&c);
        }
    }
    out.commit(|t| write_png8_to(t, iw, ih, &rgb, image::ExtendedColorType::Rgb8))?;
    say!("{}", weaves::report(p, &p.weavability()));
    say!(
        "drawdown written to {} (U to the right, V up: warp 0 is the bottom row)",
        a.output.display()
    );
    Ok(())
}

/// `woven yarns`: explicit swept tubes (woven_core::reference) as an OBJ file.
pub fn yarns_cmd(a: &YarnsArgs) -> Result<()> {
    let is_scene = a.source.ends_with(".toml");
    let out = if is_scene {
        // The scene's own inputs (a mesh it reads, say) are inputs of this command too.
        let parsed = convert::parse(Path::new(&a.source)).map_err(UserError::from)?;
        let inputs = convert::input_files(&parsed);
        plan_one("-o", &a.output, Format::Obj, &a.source, inputs)?
    } else {
        plan_one("-o", &a.output, Format::Obj, &a.source, Vec::new())?
    };
    let (pattern, params) = if is_scene {
        let loaded =
            convert::load(Path::new(&a.source), &Overrides::default()).map_err(UserError::from)?;
        let w = loaded
            .woven
            .first()
            .ok_or_else(|| UserError(format!("{}: the scene has no woven material", a.source)))?;
        let wp = &w.params.weave;
        let mut tp = TubeParams::unit_cells(0.5);
        tp.radius_warp = wp.radius_warp;
        tp.radius_weft = wp.radius_weft;
        (wp.pattern.clone(), tp)
    } else {
        if !(a.radius > 0.0 && a.radius <= 0.5) {
            return Err(UserError(format!("--radius {}: must be in (0, 0.5]", a.radius)).into());
        }
        (
            pattern_source(&a.source)?.pattern,
            TubeParams::unit_cells(a.radius),
        )
    };
    let (along, around) = (8, 12);
    let estimate = budget::tube_estimate(
        pattern.height() as u64,
        pattern.width() as u64,
        a.repeat as u64,
        along,
        around,
    );
    budget::check_work(
        Path::new(&a.source),
        "the yarn mesh",
        &estimate,
        a.max_memory,
    )?;
    let set =
        TubeSet::new(&pattern, params).map_err(|e| UserError(format!("{}: {e}", a.source)))?;
    let mesh = set
        .tessellate(a.repeat, a.repeat, along as u32, around as u32)
        .map_err(|e| UserError(format!("{}: {e}", a.source)))?;
    out.commit(|tmp| {
        let f = std::fs::File::create(tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        writeln!(
            w,
            "# woven yarns: {} ({} triangles)",
            a.source,
            mesh.triangle_count()
        )?;
        for p in &mesh.positions {
            writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
        }
        for t in &mesh.uvs {
            writeln!(w, "vt {} {}", t.x, t.y)?;
        }
        for n in &mesh.normals {
            writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
        }
        for t in &mesh.indices {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(w, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")?;
        }
        w.flush().map_err(|e| anyhow!(e))
    })?;
    say!(
        "{}: {} triangles, {} vertices",
        a.output.display(),
        mesh.triangle_count(),
        mesh.positions.len()
    );
    Ok(())
}

/// Check and reserve the one output of `pattern` or `yarns`; `source`, when it is a file, is
/// an input, and so is every file in `inputs`.
/// `woven cloth`: simulate a shape until it settles and write its OBJ; `--support` writes the
/// rigid body it settles on.
pub fn cloth_cmd(a: &ClothArgs) -> Result<()> {
    let mut reqs = Vec::new();
    if let Some(p) = &a.output {
        reqs.push(outputs::Request {
            flag: "-o",
            path: p.clone(),
            format: Format::Obj,
        });
    }
    if let Some(p) = &a.support {
        reqs.push(outputs::Request {
            flag: "--support",
            path: p.clone(),
            format: Format::Obj,
        });
    }
    let mut outs = outputs::plan(&reqs, &[])?.into_iter();
    if let Some(path) = &a.output {
        let out = outs.next().expect("one output per request");
        let (size, spacing) = a.shape.defaults();
        let (size, spacing) = (a.size.unwrap_or(size), a.spacing.unwrap_or(spacing));
        let g = crate::cloth::generate(a.shape, size, spacing)
            .map_err(|e| UserError(format!("woven cloth {}: {e}", a.shape.name())))?;
        out.commit(|tmp| {
            std::fs::write(tmp, &g.obj).with_context(|| format!("cannot write {}", tmp.display()))
        })?;
        say!(
            "{}: {} vertices, {} triangles; settled after {:.2} s simulated; max edge strain {:.2} %, \
             {} self-intersections, penetration {:.2} mm (cloth {:.1} mm thick)",
            path.display(),
            g.vertices,
            g.triangles,
            g.time,
            g.max_strain * 100.0,
            g.self_intersections,
            g.penetration * 1e3,
            g.thickness * 1e3
        );
    }
    if let Some(path) = &a.support {
        let out = outs.next().expect("one output per request");
        let (obj, triangles) = crate::cloth::support_obj(a.shape);
        out.commit(|tmp| {
            std::fs::write(tmp, &obj).with_context(|| format!("cannot write {}", tmp.display()))
        })?;
        say!("{}: the support, {} triangles", path.display(), triangles);
    }
    Ok(())
}

fn plan_one(
    flag: &str,
    path: &Path,
    format: Format,
    source: &str,
    mut inputs: Vec<outputs::InputFile>,
) -> Result<outputs::Output> {
    inputs.push(outputs::InputFile {
        path: PathBuf::from(source),
        named_at: "the source".into(),
    });
    let req = outputs::Request {
        flag,
        path: path.to_path_buf(),
        format,
    };
    Ok(outputs::plan(&[req], &inputs)?.remove(0))
}

/// Whether an error is the user's (exit code 2) rather than the program's.
pub fn is_user_error(e: &anyhow::Error) -> bool {
    e.downcast_ref::<UserError>().is_some()
}
