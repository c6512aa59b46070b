//! `[render]`: render settings (with the command-line overrides) and output options.

use std::path::PathBuf;
use std::time::Duration;

use toml::Spanned;
use woven_render::{Aov, Filter, RenderSettings};

use super::{Cx, Overrides, resolve};
use crate::diag::{Diagnostic, suggest};
use crate::image_io::ToneCurve;
use crate::scene_file::SceneDesc;

/// Largest accepted image side (pixels).
pub const MAX_RESOLUTION: u32 = 16384;
/// Largest accepted image (pixels in all), the renderer's limit.
pub const MAX_PIXELS: u64 = woven_render::render::MAX_PIXELS;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;
/// Largest accepted bounce count.
pub const MAX_DEPTH: u32 = 1024;

/// What the scene asks for besides the render itself.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputOptions {
    /// The EXR path from `[render] output` (resolved), if given.
    pub exr: Option<PathBuf>,
    /// PNG exposure in stops.
    pub exposure: f32,
    /// PNG tone curve.
    pub tone: ToneCurve,
}

pub(super) fn render_settings(cx: &mut Cx<'_>, desc: &SceneDesc, ov: &Overrides) -> RenderSettings {
    let r = &desc.render;
    let mut s = RenderSettings {
        width: 640,
        height: 480,
        spp: 64,
        max_depth: 16,
        aovs: vec![Aov::Albedo, Aov::Normal, Aov::Depth],
        ..RenderSettings::default()
    };
    if let Some(res) = &r.resolution {
        match *res.get_ref().as_slice() {
            [w, h] if (1..=MAX_RESOLUTION).contains(&w) && (1..=MAX_RESOLUTION).contains(&h) => {
                (s.width, s.height) = (w, h);
            }
            [w, h] => cx.err(
                res,
                "render.resolution",
                format!("{w}x{h}: each side must be in 1..={MAX_RESOLUTION}"),
            ),
            ref v => cx.err(
                res,
                "render.resolution",
                format!("{} numbers given: expected [width, height]", v.len()),
            ),
        }
    }
    if let Some((w, h)) = ov.resolution {
        (s.width, s.height) = (w, h);
    }
    if s.width as u64 * s.height as u64 > MAX_PIXELS {
        let msg = format!(
            "{}x{} is {} pixels; at most {MAX_PIXELS} (2^26, e.g. 8192x8192) in all",
            s.width,
            s.height,
            s.width as u64 * s.height as u64
        );
        match (ov.resolution, &r.resolution) {
            (Some(_), _) | (None, None) => cx.diags.push(Diagnostic::file("--resolution", "", msg)),
            (None, Some(res)) => cx.err(res, "render.resolution", msg),
        }
        (s.width, s.height) = (640, 480);
    }
    if let Some(v) = &r.spp {
        let n = *v.get_ref();
        if n == 0 || n > MAX_SPP {
            cx.err(v, "render.spp", format!("{n} is outside 1..={MAX_SPP}"));
        } else {
            s.spp = n;
        }
    }
    if let Some(n) = ov.spp {
        s.spp = n;
    }
    if let Some(v) = &r.time {
        let t = *v.get_ref();
        if !(t.is_finite() && t > 0.0 && t <= 1e7) {
            cx.err(
                v,
                "render.time",
                format!("{t} seconds: must be in (0, 1e7]"),
            );
        } else {
            s.time_budget = Some(Duration::from_secs_f64(t));
        }
    }
    if let Some(t) = ov.time {
        s.time_budget = Some(Duration::from_secs_f64(t));
    }
    if let Some(v) = &r.max_depth {
        let n = *v.get_ref();
        if n > MAX_DEPTH {
            cx.err(v, "render.max_depth", format!("{n} is over {MAX_DEPTH}"));
        } else {
            s.max_depth = n;
        }
    }
    if let Some(v) = &r.seed {
        s.seed = *v.get_ref();
    }
    if let Some(seed) = ov.seed {
        s.seed = seed;
    }
    // Each filter with its default radius (box, tent) or sigma (gaussian), in pixels.
    type MakeFilter = fn(f32) -> Filter;
    let filters: [(&str, (f32, MakeFilter)); 3] = [
        ("box", (0.5, |radius| Filter::Box { radius })),
        ("tent", (1.0, |radius| Filter::Tent { radius })),
        ("gaussian", (0.5, |sigma| Filter::Gaussian { sigma })),
    ];
    let (default_radius, make) = cx.pick(&r.filter, "render.filter", &filters, filters[0].1);
    let radius = cx.range(
        &r.filter_radius,
        "render.filter_radius",
        0.01,
        64.0,
        default_radius,
    );
    s.filter = make(radius);
    let threads = match (&r.threads, ov.threads) {
        (_, Some(t)) => t,
        (Some(v), None) => {
            if *v.get_ref() > 1024 {
                cx.err(v, "render.threads", "at most 1024 threads");
                0
            } else {
                *v.get_ref()
            }
        }
        (None, None) => 0,
    };
    s.threads = (threads > 0).then_some(threads as usize);
    type AovList<'a> = Option<(Vec<String>, Option<&'a Spanned<Vec<String>>>)>;
    let aov_names: AovList<'_> = match (&ov.aovs, &r.aov) {
        (Some(list), _) => Some((list.clone(), None)),
        (None, Some(v)) => Some((v.get_ref().clone(), Some(v))),
        (None, None) => None,
    };
    if let Some((list, span)) = aov_names {
        let mut aovs = Vec::new();
        for a in &list {
            match parse_aov(a) {
                Some(x) if !aovs.contains(&x) => aovs.push(x),
                Some(_) => {}
                None => {
                    let msg = format!("unknown AOV `{a}`");
                    let help = suggest(a, &AOV_NAMES);
                    match span {
                        Some(sp) => cx.err_help(sp, "render.aov", msg, help),
                        None => cx
                            .diags
                            .push(Diagnostic::file("--aov", "", msg).with_help(help)),
                    }
                }
            }
        }
        s.aovs = aovs;
    }
    if let Some(c) = ov.crop {
        if c.x1 <= s.width && c.y1 <= s.height {
            s.crop = Some(c);
        } else {
            cx.diags.push(Diagnostic::file(
                "--crop",
                "",
                format!(
                    "{},{},{},{} reaches outside the {}x{} image",
                    c.x0, c.y0, c.x1, c.y1, s.width, s.height
                ),
            ));
        }
    }
    if let Some((a, b)) = ov.samples {
        if b <= s.spp {
            s.sample_range = Some((a, b));
        } else {
            cx.diags.push(Diagnostic::file(
                "--samples",
                "",
                format!("{a}..{b} reaches past the {} samples per pixel", s.spp),
            ));
        }
    }
    s
}

/// AOV names accepted by `[render] aov` and `--aov` (woven-render's [`Aov::key`]s).
pub const AOV_NAMES: [&str; Aov::ALL.len()] = {
    let mut names = [""; Aov::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = Aov::ALL[i].key();
        i += 1;
    }
    names
};

fn parse_aov(s: &str) -> Option<Aov> {
    Aov::from_key(s)
}

pub(super) fn output_options(cx: &mut Cx<'_>, desc: &SceneDesc) -> OutputOptions {
    let r = &desc.render;
    let tones = [("filmic", ToneCurve::Filmic), ("srgb", ToneCurve::Srgb)];
    let tone = cx.pick(&r.tonemap, "render.tonemap", &tones, ToneCurve::Filmic);
    OutputOptions {
        exr: r
            .output
            .as_ref()
            .map(|o| resolve(&cx.src.path, o.get_ref())),
        exposure: cx.range(&r.exposure, "render.exposure", -64.0, 64.0, 0.0),
        tone,
    }
}
