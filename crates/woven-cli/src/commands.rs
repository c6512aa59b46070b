//! The subcommands: `render`, `validate`, `pattern`, `yarns`.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use woven_core::WeavePattern;
use woven_core::reference::{TubeParams, TubeSet};
use woven_render::{RenderControl, RenderOutput, render};

use crate::args::{PatternArgs, RenderArgs, YarnsArgs};
use crate::convert::{self, Overrides};
use crate::diag::Diagnostics;
use crate::image_io::{Layer, OutputImage, write_exr, write_png, write_png_rgb8};
use crate::image_pattern::{GreyImage, ImagePatternOptions, pattern_from_image};
use crate::weaves;
use crate::wif::Wif;

/// A user error (bad input): exit code 2.
#[derive(Debug)]
pub struct UserError(pub String);

impl std::fmt::Display for UserError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UserError {}

impl From<Diagnostics> for UserError {
    fn from(d: Diagnostics) -> Self {
        UserError(d.to_string())
    }
}

/// Set by Ctrl-C; the renderer finishes its current tiles and the image is written.
static CANCEL: AtomicBool = AtomicBool::new(false);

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
    };
    let t_load = Instant::now();
    let loaded = convert::load(&a.scene, &ov).map_err(UserError::from)?;
    let quiet = a.quiet || !std::io::stdout().is_terminal();
    let exr_path = a
        .output
        .clone()
        .or(loaded.output.exr.clone())
        .unwrap_or_else(|| {
            PathBuf::from(a.scene.file_stem().unwrap_or_default()).with_extension("exr")
        });
    let png_path = (!a.no_png).then(|| {
        a.png
            .clone()
            .unwrap_or_else(|| exr_path.with_extension("png"))
    });
    for p in std::iter::once(&exr_path).chain(png_path.as_ref()) {
        if let Some(d) = p.parent().filter(|d| !d.as_os_str().is_empty())
            && !d.is_dir()
        {
            return Err(UserError(format!(
                "cannot write {}: the directory {} does not exist",
                p.display(),
                d.display()
            ))
            .into());
        }
    }
    // Ctrl-C: one handler per process (a second registration fails; the first one stays).
    CANCEL.store(false, Ordering::SeqCst);
    let _ = ctrlc::set_handler(|| CANCEL.store(true, Ordering::SeqCst));

    let s = &loaded.settings;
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
        eprintln!(
            "{}: {}x{}, {} spp{}, scene loaded in {:.2} s",
            a.scene.display(),
            s.width,
            s.height,
            s.spp,
            s.time_budget
                .map(|t| format!(", budget {:.0} s", t.as_secs_f64()))
                .unwrap_or_default(),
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
        cancel: Some(&CANCEL),
        progress: Some(&progress),
    };
    let out = render(&loaded.scene, s, &control)
        .map_err(|e| UserError(format!("{}: {e}", a.scene.display())))?;
    bar.finish_and_clear();
    let img = output_image(&out, s.seed, s.spp);
    write_exr(&exr_path, &img)?;
    if let Some(p) = &png_path {
        write_png(p, &img, loaded.output.exposure, loaded.output.tone)?;
    }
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
    if st.stopped_early {
        line.push_str(if CANCEL.load(Ordering::SeqCst) {
            " (interrupted)"
        } else {
            " (time budget)"
        });
    }
    if let Some(p) = &png_path {
        line.push_str(&format!(", preview {}", p.display()));
    }
    println!("{line}");
    Ok(())
}

/// The EXR contents of a render: beauty RGBA, AOVs as `albedo.RGB`, `N.XYZ`, `Z`, metadata.
pub fn output_image(out: &RenderOutput, seed: u64, spp: u32) -> OutputImage {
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
    OutputImage {
        width: f.width as usize,
        height: f.height as usize,
        layers,
        metadata: vec![
            (
                "woven.samples".into(),
                out.samples_per_pixel_reached.to_string(),
            ),
            ("woven.spp_requested".into(), spp.to_string()),
            (
                "woven.seconds".into(),
                format!("{:.3}", out.stats.time.as_secs_f64()),
            ),
            ("woven.seed".into(), seed.to_string()),
            (
                "woven.stopped_early".into(),
                out.stats.stopped_early.to_string(),
            ),
            (
                "woven.non_finite_dropped".into(),
                out.stats.non_finite_dropped.to_string(),
            ),
        ],
    }
}

/// `woven validate`: every problem, no render.
pub fn validate_cmd(scene: &Path) -> Result<()> {
    let loaded = convert::load(scene, &Overrides::default()).map_err(UserError::from)?;
    let s = &loaded.settings;
    println!(
        "{}: valid ({}x{}, {} spp, {} triangles)",
        scene.display(),
        s.width,
        s.height,
        s.spp,
        loaded.scene.triangle_count()
    );
    for w in &loaded.woven {
        println!("material.{}:\n{}", w.name, indent(&w.report));
    }
    Ok(())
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
            eprintln!(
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
    write_png_rgb8(&a.output, iw, ih, &rgb)?;
    println!("{}", weaves::report(p, &p.weavability()));
    println!(
        "drawdown written to {} (U to the right, V up: warp 0 is the bottom row)",
        a.output.display()
    );
    Ok(())
}

/// `woven yarns`: explicit swept tubes (woven_core::reference) as an OBJ file.
pub fn yarns_cmd(a: &YarnsArgs) -> Result<()> {
    let is_scene = a.source.ends_with(".toml");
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
    let set =
        TubeSet::new(&pattern, params).map_err(|e| UserError(format!("{}: {e}", a.source)))?;
    let mesh = set
        .tessellate(a.repeat, a.repeat, 8, 12)
        .map_err(|e| UserError(format!("{}: {e}", a.source)))?;
    crate::image_io::write_atomically(&a.output, |tmp| {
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
    println!(
        "{}: {} triangles, {} vertices",
        a.output.display(),
        mesh.triangle_count(),
        mesh.positions.len()
    );
    Ok(())
}

/// Whether an error is the user's (exit code 2) rather than the program's.
pub fn is_user_error(e: &anyhow::Error) -> bool {
    e.downcast_ref::<UserError>().is_some()
}
