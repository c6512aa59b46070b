//! The memory budget: the peak memory of a command, estimated from the scene description
//! before anything is built, tessellated or rendered, and the limit it must stay under.
//!
//! The estimate is the peak of two phases that do not overlap: building the scene (meshes and
//! the BVH build's temporaries) and rendering and writing (the film). What both phases hold
//! (meshes, BVH, pictures, the program) is added to the larger of the two. The constants below
//! were measured as the peak resident set of `woven render --threads 1` on scenes dominated by
//! one part, and are checked against fresh measurements by the integration test
//! `cli_budget::the_memory_estimate_is_within_the_measured_peak`:
//! - the film: per pixel the beauty and AOV accumulators (exact 40-byte sums, see
//!   `woven_render::film::ExactSum`), the resolved image, and the EXR and PNG copies while they
//!   are written (of the crop only, for `--crop`; with a `--samples` range also the sums as
//!   EXR channels);
//! - every mesh: per vertex and per triangle, kept for the render (positions, normals, UVs,
//!   tangents, the world-space copy, the BVH) and held only while building (the BVH build);
//!   built-in shapes count from their `segments`, OBJ files from their size;
//! - environment maps (from the picture header), generated skies, and pattern pictures;
//! - a fixed base (the program, its threads, the scene's small tables).
//!
//! The limit ([`available`]) is [`DEFAULT_FRACTION`] of the physical memory, or of the cgroup
//! memory limit when one is set and lower; `--max-memory` replaces it.

use std::path::Path;

use anyhow::Result;
use woven_render::RenderSettings;

use crate::convert::{Parsed, resolve};
use crate::scene_file::environment::EnvironmentKind;
use crate::scene_file::material::MaterialKind;
use crate::scene_file::shape::ShapeKind;
use crate::user_error::UserError;

/// The default budget as a fraction of the memory available to the process.
pub const DEFAULT_FRACTION: f64 = 0.75;

/// Fixed bytes of any run: the program, thread stacks, allocator slack.
const BASE: u64 = 13 << 20;
/// Film bytes per pixel with no AOV channel.
const FILM_PER_PIXEL: u64 = 176;
/// Film bytes per pixel per AOV channel.
const FILM_PER_CHANNEL: u64 = 52;
/// Extra film bytes per pixel per summed channel (beauty RGB and each AOV channel) of a part
/// with a sample range: the exact sums as `u32` planes for the EXR, beside the sums.
const PART_PER_CHANNEL: u64 = 41;
/// Mesh bytes per vertex kept for the render (position, normal, uv, tangents, world copy).
const MESH_PER_VERTEX: u64 = 120;
/// Mesh bytes per triangle kept for the render (indices, BVH nodes and primitives).
const MESH_PER_TRIANGLE: u64 = 130;
/// Mesh bytes per triangle held only while the BVH is built.
const BUILD_PER_TRIANGLE: u64 = 150;
/// OBJ bytes per triangle on disk (a typical `v`/`vt`/`vn`/`f` file).
const OBJ_BYTES_PER_TRIANGLE: u64 = 45;
/// Environment map bytes per pixel (decoded picture, RGB, sampling tables).
const ENV_PER_PIXEL: u64 = 40;
/// Pattern picture bytes per pixel (decoded and grey).
const PICTURE_PER_PIXEL: u64 = 8;

/// Explicit yarn mesh (`woven yarns`) bytes per vertex: position, normal, tangent, uv, and two
/// triangles' indices and yarn ids.
const TUBE_PER_VERTEX: u64 = 100;

/// The peak memory of `woven yarns` for a pattern of `rows` x `cols` cells repeated `repeat`
/// times each way, with `along` segments per cell and `around` around each tube: every warp
/// runs along every weft's cells and the other way round.
pub fn tube_estimate(rows: u64, cols: u64, repeat: u64, along: u64, around: u64) -> Estimate {
    let (warps, wefts) = (rows * repeat, cols * repeat);
    let rings = warps * (wefts * along + 3) + wefts * (warps * along + 3);
    Estimate {
        meshes: rings.saturating_mul(around).saturating_mul(TUBE_PER_VERTEX),
        base: BASE,
        ..Estimate::default()
    }
}

/// The estimate, by part, in bytes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Estimate {
    /// Film, AOVs, tiles and the written images.
    pub film: u64,
    /// Meshes with their BVH, as kept for the render.
    pub meshes: u64,
    /// The BVH build's temporaries (freed before rendering).
    pub build: u64,
    /// Environment maps, skies and pattern pictures.
    pub pictures: u64,
    /// The fixed base.
    pub base: u64,
}

impl Estimate {
    /// The whole estimate: what is kept, plus the larger of the build and render phases.
    pub fn total(&self) -> u64 {
        self.meshes + self.pictures + self.base + self.film.max(self.build)
    }

    /// `1.2 GiB (film 1.0 GiB, meshes 200 MiB + 100 MiB while built, pictures 0 B)`.
    pub fn describe(&self) -> String {
        format!(
            "{} (film {}, meshes {} + {} while built, pictures {})",
            bytes(self.total()),
            bytes(self.film),
            bytes(self.meshes),
            bytes(self.build),
            bytes(self.pictures)
        )
    }
}

/// A byte count for people: `512 B`, `3.4 MiB`, `11.2 GiB`.
pub fn bytes(n: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = n as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// Parse a `--max-memory` size: a number with an optional unit `K`, `M`, `G`, `T` (powers of
/// 1024; `KiB`, `MB`, ... accepted the same), e.g. `512M`, `1.5G`, `2000000000`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size (e.g. 512M, 4G)"))?;
    let unit = unit.trim().to_ascii_uppercase();
    let scale = match unit.trim_end_matches("IB").trim_end_matches('B') {
        "" => 1u64,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(format!("`{s}`: unknown unit (use K, M, G or T)")),
    };
    let b = v * scale as f64;
    if (1.0..1e19).contains(&b) {
        Ok(b as u64)
    } else {
        Err(format!("`{s}` is not a positive size"))
    }
}

/// The memory available to this process: the physical memory, or the cgroup limit when one is
/// set and lower. `None` when neither can be read.
pub fn available() -> Option<u64> {
    let physical = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemTotal:"))?
            .split_whitespace()
            .nth(1)?
            .parse::<u64>()
            .ok()
            .map(|kib| kib * 1024)
    });
    let cgroup = [
        "/sys/fs/cgroup/memory.max",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
    ]
    .iter()
    .filter_map(|p| std::fs::read_to_string(p).ok()?.trim().parse::<u64>().ok())
    .min();
    match (physical, cgroup) {
        (Some(p), Some(c)) => Some(p.min(c)),
        (p, c) => p.or(c),
    }
}

/// The budget: `--max-memory` if given, else [`DEFAULT_FRACTION`] of [`available`] (no limit
/// when the memory cannot be read). Returns the limit and how it was set.
pub fn limit(max_memory: Option<u64>) -> Option<(u64, String)> {
    match max_memory {
        Some(m) => Some((m, "--max-memory".into())),
        None => available().map(|a| {
            let l = (a as f64 * DEFAULT_FRACTION) as u64;
            (
                l,
                format!(
                    "the default budget, {:.0}% of the {} available",
                    DEFAULT_FRACTION * 100.0,
                    bytes(a)
                ),
            )
        }),
    }
}

/// Refuse `estimate` when it is over the budget, naming both and how to change either.
pub fn check(what: &Path, estimate: &Estimate, max_memory: Option<u64>) -> Result<()> {
    check_work(what, "the render", estimate, max_memory)
}

/// [`check`] for any `work` (`the render`, `the yarn mesh`).
pub fn check_work(
    what: &Path,
    work: &str,
    estimate: &Estimate,
    max_memory: Option<u64>,
) -> Result<()> {
    let Some((limit, how)) = limit(max_memory) else {
        return Ok(());
    };
    if estimate.total() > limit {
        return Err(UserError(format!(
            "{}: {work} would need about {} of memory, over {} ({}); lower \
             `[render] resolution`, the AOVs, the mesh `segments` or `--repeat`, or raise \
             --max-memory",
            what.display(),
            estimate.describe(),
            bytes(limit),
            how
        ))
        .into());
    }
    Ok(())
}

/// Estimate the peak memory of rendering `parsed` with `settings` (see the module docs).
pub fn estimate(parsed: &Parsed, settings: &RenderSettings) -> Estimate {
    let desc = &parsed.desc;
    let region = settings.region();
    let pixels = region.width() as u64 * region.height() as u64;
    let channels: u64 = settings.aovs.iter().map(|a| a.channels() as u64).sum();
    let mut film = pixels * (FILM_PER_PIXEL + FILM_PER_CHANNEL * channels);
    if settings.samples() != (0, settings.spp) {
        film += pixels * PART_PER_CHANNEL * (3 + channels);
    }
    let mut meshes = 0u64;
    let mut build = 0u64;
    for (_, s) in &desc.shapes {
        let (verts, tris) = match &s.get_ref().kind {
            ShapeKind::Obj(o) => {
                let size = o
                    .path
                    .as_ref()
                    .and_then(|p| std::fs::metadata(resolve(&parsed.src.path, p.get_ref())).ok())
                    .map_or(0, |m| m.len());
                let tris = size / OBJ_BYTES_PER_TRIANGLE;
                (tris / 2, tris)
            }
            ShapeKind::Rectangle(r) => grid(&r.segments, [1, 1], [1, 1]),
            ShapeKind::Cuboid(_) => (24, 12),
            ShapeKind::Sphere(sp) => grid(&sp.segments, [64, 32], [3, 2]),
            ShapeKind::Cylinder(c) => {
                let n = first(&c.segments, 64).max(3);
                (2 * (n + 1), 2 * n)
            }
            ShapeKind::Disk(d) => {
                let n = first(&d.segments, 64).max(3);
                (n + 1, n)
            }
        };
        meshes += verts * MESH_PER_VERTEX + tris * MESH_PER_TRIANGLE;
        build += tris * BUILD_PER_TRIANGLE;
    }
    let mut pictures = 0u64;
    if let Some(e) = &desc.environment {
        match &e.get_ref().kind {
            EnvironmentKind::Map(m, _) => {
                if let Some(p) = &m.path {
                    let (w, h) = picture_size(&resolve(&parsed.src.path, p.get_ref()));
                    pictures += w * h * ENV_PER_PIXEL;
                }
            }
            EnvironmentKind::Sky(s, _) => {
                let r = s.resolution.as_ref().map_or(512, |r| *r.get_ref() as u64);
                pictures += r * (r / 2).max(1) * ENV_PER_PIXEL;
            }
            EnvironmentKind::Constant(_) => {}
        }
    }
    for (_, m) in &desc.materials {
        if let MaterialKind::Woven(w, _) = &m.get_ref().kind
            && let Some(p) = &w.pattern
            && let Some(img) = &p.get_ref().image
        {
            let (w, h) = picture_size(&resolve(&parsed.src.path, img.get_ref()));
            pictures += w * h * PICTURE_PER_PIXEL;
        }
    }
    Estimate {
        film,
        meshes,
        build,
        pictures,
        base: BASE,
    }
}

/// Vertices and triangles of a `(u, v)` grid of `segments` (each at least `min`).
fn grid(v: &crate::scene_file::Opt<Vec<u32>>, default: [u32; 2], min: [u32; 2]) -> (u64, u64) {
    let [a, b] = match v.as_ref().map(|v| v.get_ref().as_slice()) {
        Some([n]) => [*n, *n],
        Some([a, b]) => [*a, *b],
        _ => default,
    };
    let (a, b) = (a.max(min[0]) as u64, b.max(min[1]) as u64);
    ((a + 1) * (b + 1), 2 * a * b)
}

fn first(v: &crate::scene_file::Opt<Vec<u32>>, default: u32) -> u64 {
    v.as_ref()
        .and_then(|v| v.get_ref().first().copied())
        .unwrap_or(default) as u64
}

/// A picture's size from its header only (0 x 0 when it cannot be read; the converter
/// reports that).
fn picture_size(path: &Path) -> (u64, u64) {
    let is_exr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if is_exr {
        if let Ok(meta) = exr::meta::MetaData::read_from_file(path, false)
            && let Some(h) = meta.headers.first()
        {
            return (h.layer_size.width() as u64, h.layer_size.height() as u64);
        }
        return (0, 0);
    }
    image::ImageReader::open(path)
        .ok()
        .and_then(|r| r.with_guessed_format().ok())
        .and_then(|r| r.into_dimensions().ok())
        .map_or((0, 0), |(w, h)| (w as u64, h as u64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5G"), Ok(3 << 29));
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("0").is_err());
        assert!(parse_size("3X").is_err());
        assert_eq!(bytes(512), "512 B");
        assert_eq!(bytes(3 << 30), "3.0 GiB");
    }

    #[test]
    fn the_default_budget_is_a_fraction_of_the_available_memory() {
        let a = available().expect("/proc/meminfo");
        let (l, how) = limit(None).unwrap();
        assert_eq!(l, (a as f64 * DEFAULT_FRACTION) as u64);
        assert!(how.contains("75%"), "{how}");
        assert_eq!(limit(Some(5)).unwrap(), (5, "--max-memory".to_string()));
    }

    #[test]
    fn the_film_grows_with_pixels_and_channels() {
        let src = crate::diag::SourceFile::new("s.toml", "[render]\nresolution = [100, 10]\n");
        let parsed = Parsed {
            desc: crate::scene_file::parse_scene_text(&src).unwrap(),
            src,
            diags: Default::default(),
        };
        let (mut s, _) =
            crate::convert::settings(&parsed, &crate::convert::Overrides::default()).unwrap();
        let with_aovs = estimate(&parsed, &s);
        s.aovs.clear();
        let without = estimate(&parsed, &s);
        assert_eq!(without.film, 1000 * FILM_PER_PIXEL);
        assert_eq!(with_aovs.film - without.film, 1000 * 7 * FILM_PER_CHANNEL);
        assert_eq!(with_aovs.meshes, 0);
    }
}
